"""The prototype map: one structure for every level (thesis 3.3).

Nodes are prototypes: a vector (and an ``origin`` vector) stored as rows of numpy
arrays, plus arbitrary attributes (an evaluation, a child map). Edges live in a
networkx ``DiGraph`` and are learned by temporal Hebbian learning under local
pressure: the edge state ``s`` grows on confirmation, the other out-edges of the
source and in-edges of the target weaken, and an edge whose reliability drops
below ``thresh`` is removed.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any, cast

import networkx as nx
import numpy as np

from cogarch.core.errors import CheckpointError, NonFiniteError, ValidationError
from cogarch.core.fields import Fields
from cogarch.core.params import Params, param

__all__ = ["EdgeParams", "PrototypeMap", "Vector", "reliability"]

Vector = Sequence[float] | np.ndarray
"""A prototype vector as given to a map: a sequence of floats or a 1-D numpy array."""

_SMALL = 24
"""Up to this many planar nodes, nearest() loops in Python instead of calling numpy."""


@dataclass(frozen=True)
class EdgeParams(Params):
    """Constants of temporal Hebbian edges (thesis 3.3.1, I-III)."""

    prefix = "edges"

    s0: float = param(
        10.0, lo=-1000.0, hi=1000.0,
        doc="state of a new edge (reliability 0.5; sanity limit: states this far from centre "
        "have reliability 0 or 1)",
    )
    conf: float = param(
        1.0, lo=0.0, hi=1000.0, doc="state added on confirmation (II; sanity limit, as s0's)"
    )
    weak: float = param(
        0.05, lo=0.0, hi=1000.0, doc="state removed by local pressure (I; sanity limit, as s0's)"
    )
    slope: float = param(
        0.5, lo=0.0, lo_open=True, hi=100.0,
        doc="tanh slope of reliability (III; sanity limit: reliability is a step by then)",
    )
    centre: float = param(
        10.0, lo=-1000.0, hi=1000.0,
        doc="state at which reliability is 0.5 (III; sanity limit, as s0's)",
    )
    thresh: float = param(0.01, lo=0.0, hi=0.5, doc="edges below this reliability are removed")

    def conflict(self) -> tuple[str, str] | None:
        """A new edge must not start below the removal state: it would go at the next transition."""
        floor = _state_at(self.thresh, self)
        if self.s0 < floor:
            return "s0", (
                f"must be >= {floor:.6g}, the state of reliability thresh = {self.thresh}, "
                f"or every new edge goes at the next transition (got {self.s0})"
            )
        return None


def reliability(s: float, p: EdgeParams) -> float:
    """``0.5 tanh((s - centre) slope) + 0.5``, in [0, 1] (III)."""
    return 0.5 * math.tanh((s - p.centre) * p.slope) + 0.5


class PrototypeMap:
    """A directed graph of prototypes activated by nearest neighbour.

    ``graph`` is a networkx ``DiGraph`` whose nodes are integer ids and whose edges
    carry the state ``s``; vectors are rows of preallocated numpy arrays so that
    nearest-neighbour queries are one vectorised call.
    """

    def __init__(self, dim: int, edges: EdgeParams | None = None, *, name: str = "map") -> None:
        if dim < 1:
            raise ValidationError(f"PrototypeMap.dim: must be >= 1 (got {dim!r})")
        self.dim = dim
        self.name = name
        self.edge_params = edges or EdgeParams()
        self.graph: nx.DiGraph = nx.DiGraph()
        self._vec: np.ndarray = np.zeros((8, dim))
        self._origin: np.ndarray = np.zeros((8, dim))
        self._ids: list[int] = []
        self._row: dict[int, int] = {}
        self._next = 0
        self._floor = _state_at(self.edge_params.thresh, self.edge_params)  # state at thresh
        self.cuts = 0  # edges ever removed by local pressure: fragmentation needs one
        self.linked = 0  # edges ever created: with cuts and the nodes, a change of shape
        self._rows: dict[str, list[list[float]]] = {}  # vectors as lists, until one changes

    # -- nodes ------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self._ids)

    @property
    def added(self) -> int:
        """Nodes ever added to the map (ids are never reused)."""
        return self._next

    def __contains__(self, node: object) -> bool:
        return node in self._row

    def __iter__(self) -> Iterator[int]:
        return iter(list(self._ids))

    def add_node(
        self, vector: Vector, origin: Vector | None = None, **attrs: Any
    ) -> int:
        """Add a prototype at ``vector`` (``origin`` defaults to it) and return its id."""
        vec = self._finite(vector, "vector")
        org = vec if origin is None else self._finite(origin, "origin")
        n = len(self._ids)
        if n == len(self._vec):
            self._vec = np.concatenate([self._vec, np.zeros_like(self._vec)])
            self._origin = np.concatenate([self._origin, np.zeros_like(self._origin)])
        node = self._next
        self._next += 1
        self._rows.clear()
        self._vec[n] = vec
        self._origin[n] = org
        self._ids.append(node)
        self._row[node] = n
        self.graph.add_node(node, **attrs)
        return node

    def remove_node(self, node: int) -> None:
        """Remove a prototype and its edges."""
        row = self._row.pop(node)
        self._rows.clear()
        last = len(self._ids) - 1
        if row != last:
            moved = self._ids[last]
            self._vec[row] = self._vec[last]
            self._origin[row] = self._origin[last]
            self._ids[row] = moved
            self._row[moved] = row
        self._ids.pop()
        self.graph.remove_node(node)

    def vector(self, node: int) -> np.ndarray:
        """The prototype vector of ``node`` (a copy)."""
        row: np.ndarray = self._vec[self._row[node]]
        return row.copy()

    def vector_list(self, node: int) -> list[float]:
        """The prototype vector of ``node`` as a list of floats (cheap for small vectors)."""
        return cast(list[float], self._vec[self._row[node]].tolist())

    def origin(self, node: int) -> np.ndarray:
        """The ``origin`` of ``node``: the activation it was created (or last reached) from."""
        row: np.ndarray = self._origin[self._row[node]]
        return row.copy()

    def set_vector(self, node: int, vector: Vector) -> None:
        """Move the prototype of ``node`` to ``vector`` (must be finite)."""
        self._vec[self._row[node]] = self._finite(vector, "vector")
        self._rows.pop("vector", None)

    def set_origin(self, node: int, vector: Vector) -> None:
        """Set the ``origin`` vector of ``node`` (must be finite)."""
        self._origin[self._row[node]] = self._finite(vector, "origin")
        self._rows.pop("origin", None)

    def vectors(self) -> tuple[list[int], np.ndarray]:
        """Node ids and their vectors, row-aligned (the array is a copy)."""
        return list(self._ids), self._vec[: len(self._ids)].copy()

    def origins(self) -> tuple[list[int], np.ndarray]:
        """Node ids and their origin vectors, row-aligned (the array is a copy)."""
        return list(self._ids), self._origin[: len(self._ids)].copy()

    def nearest(self, x: Vector, *, key: str = "vector") -> int:
        """The node whose ``vector`` (or ``origin``) is nearest to ``x``: 1-NN activation."""
        n = len(self._ids)
        if n == 0:
            raise ValidationError(f"{self.name}: nearest() on an empty map")
        table = self._vec if key == "vector" else self._origin
        if n <= _SMALL and self.dim == 2:  # a plain loop beats numpy's set-up on small maps
            rows = self._rows.get(key)
            if rows is None:
                rows = self._rows[key] = table[:n].tolist()
            x0, x1 = x[0], x[1]
            best, best_d = 0, math.inf
            for i, (a, b) in enumerate(rows):
                d = (a - x0) * (a - x0) + (b - x1) * (b - x1)
                if d < best_d:
                    best, best_d = i, d
            return self._ids[best]
        d = table[:n] - np.asarray(x, dtype=float)
        return self._ids[int(np.argmin(np.einsum("ij,ij->i", d, d)))]

    def orphans(self) -> list[int]:
        """Nodes with neither incoming nor outgoing edges."""
        return [node for node, deg in self.graph.degree() if deg == 0]

    def components(self) -> list[set[int]]:
        """Weakly connected components: more than one means the map has fragmented."""
        return [set(c) for c in nx.weakly_connected_components(self.graph)]

    # -- edges ------------------------------------------------------------------
    def state(self, u: int, v: int) -> float | None:
        """State ``s`` of edge ``u -> v``, or None when there is no such edge."""
        data = self.graph.succ[u].get(v)
        return None if data is None else data["s"]

    def reliability(self, u: int, v: int) -> float:
        """Reliability of edge ``u -> v`` (0 when absent)."""
        s = self.state(u, v)
        return 0.0 if s is None else reliability(s, self.edge_params)

    def transition(self, u: int, v: int) -> list[tuple[int, int]]:
        """Learn that ``v`` fired after ``u``: create or confirm ``u -> v``, then local pressure.

        Returns the edges removed by local pressure. Self-loops are refused: there is
        no transition without a change of activation.
        """
        if u == v:
            raise ValidationError(f"{self.name}: no self-loop transitions (node {u})")
        if u not in self._row or v not in self._row:
            missing = u if u not in self._row else v
            raise ValidationError(f"{self.name}: transition {u} -> {v}: no node {missing}")
        p = self.edge_params
        out = self.graph.succ[u]
        if v in out:
            out[v]["s"] += p.conf  # II
        else:
            self.graph.add_edge(u, v, s=p.s0)
            self.linked += 1
        removed = []
        floor = self._floor
        weak = p.weak
        for w, data in out.items():  # I: the other out-edges of u ...
            if w != v:
                data["s"] -= weak
                if data["s"] < floor:
                    removed.append((u, w))
        for w, data in self.graph.pred[v].items():  # ... and the other in-edges of v
            if w != u:
                data["s"] -= weak
                if data["s"] < floor:
                    removed.append((w, v))
        if removed:
            self.graph.remove_edges_from(removed)
            self.cuts += len(removed)
        return removed

    def edges(self) -> Iterator[tuple[int, int, float]]:
        """Every edge as ``(u, v, reliability)``."""
        p = self.edge_params
        for u, v, s in self.graph.edges(data="s"):
            yield u, v, reliability(s, p)

    # -- checkpoints --------------------------------------------------------------
    def snapshot(self, exclude: Sequence[str] = ()) -> dict[str, Any]:
        """The whole map (``state`` is an edge's) for a checkpoint.

        Networkx node-link data (without the node attributes ``exclude``), the row order
        of the nodes, their vectors and origins, and the id, cut and edge counters.
        """
        graph = nx.DiGraph()
        graph.graph.update(self.graph.graph)
        graph.add_nodes_from(
            (n, {k: v for k, v in d.items() if k not in exclude})
            for n, d in self.graph.nodes(data=True)
        )
        graph.add_edges_from(self.graph.edges(data=True))
        ids, vectors = self.vectors()
        return {
            "name": self.name,
            "dim": self.dim,
            "ids": ids,
            "next": self._next,
            "cuts": self.cuts,
            "linked": self.linked,
            "node_link": nx.node_link_data(graph, edges="edges"),
            "vectors": vectors,
            "origins": self.origins()[1],
        }

    def restore(self, f: Fields) -> None:
        """Become the map of :meth:`snapshot`, read through checked ``f``.

        JSON has no tuples: list-valued attributes of the graph, its nodes and edges
        come back as tuples (the form old-style rules that keep state on the map store).
        """
        if f.integer("dim") != self.dim:
            raise CheckpointError(
                f"checkpoint {f.where}.dim: {f.data['dim']} is not this map's dimension {self.dim}"
            )
        ids = f.data.get("ids")
        if not isinstance(ids, list) or not all(
            isinstance(i, int) and not isinstance(i, bool) and i >= 0 for i in ids
        ) or len(set(ids)) != len(ids):
            raise CheckpointError(f"checkpoint {f.where}.ids: expected distinct node ids >= 0")
        n = len(ids)
        vectors, origins = f.array("vectors", (n, self.dim)), f.array("origins", (n, self.dim))
        nxt, cuts = f.integer("next", max(ids, default=-1) + 1), f.integer("cuts", 0)
        data = f.sub("node_link").data
        try:
            graph = nx.node_link_graph(data, edges="edges")
        except (KeyError, TypeError, ValueError, AttributeError, nx.NetworkXError) as exc:
            raise CheckpointError(
                f"checkpoint {f.where}.node_link: not networkx node-link data ({exc!r})"
            ) from None
        if not isinstance(graph, nx.DiGraph) or graph.is_multigraph():
            raise CheckpointError(f"checkpoint {f.where}.node_link: not a directed graph")
        if set(graph.nodes) != set(ids):
            raise CheckpointError(f"checkpoint {f.where}.node_link: nodes differ from its ids")
        for u, v, s in graph.edges(data="s"):
            if isinstance(s, bool) or not isinstance(s, int | float) or not math.isfinite(s):
                raise CheckpointError(
                    f"checkpoint {f.where}: edge {u} -> {v} has state {s!r}, not a finite number"
                )
        _tuples(graph.graph)
        for _, d in graph.nodes(data=True):
            _tuples(d)
        for _, _, d in graph.edges(data=True):
            _tuples(d)
        size = max(8, 2 * n)
        self._rows.clear()
        self._vec, self._origin = np.zeros((size, self.dim)), np.zeros((size, self.dim))
        self._vec[:n], self._origin[:n] = vectors, origins
        self._ids = list(ids)
        self._row = {node: row for row, node in enumerate(ids)}
        self._next, self.cuts = nxt, cuts
        # older checkpoints kept no count: the edges there are
        self.linked = f.integer("linked", 0) if "linked" in f.data else graph.number_of_edges()
        self.graph = graph

    def _finite(self, vector: Vector, what: str) -> Vector:
        if type(vector) is list and len(vector) == self.dim:  # the per-cycle path: no array
            try:
                finite = all(map(math.isfinite, vector))
            except TypeError:
                finite = None  # not numbers: let numpy name the problem below
            if finite:
                return vector
            if finite is False:
                raise NonFiniteError(f"{self.name}.{what}: must be finite (got {vector})")
        arr = np.asarray(vector, dtype=float)
        if arr.shape != (self.dim,):
            raise ValidationError(
                f"{self.name}.{what}: must have shape ({self.dim},) (got {arr.shape})"
            )
        if not np.isfinite(arr).all():
            raise NonFiniteError(f"{self.name}.{what}: must be finite (got {arr.tolist()})")
        return arr


def _tuples(attrs: dict[str, Any]) -> None:
    """Turn list values of ``attrs`` back into tuples, in place."""
    for key, value in attrs.items():
        if isinstance(value, list):
            attrs[key] = tuple(value)


def _state_at(rel: float, p: EdgeParams) -> float:
    """The state at which reliability equals ``rel`` (inverse of III); below it an edge goes."""
    if rel <= 0.0:
        return -math.inf
    return p.centre + math.atanh(2.0 * rel - 1.0) / p.slope
