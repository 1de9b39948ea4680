"""One context's evaluated points: supplied, or memorised on feedback it did not expect.

The thesis extrapolates its evaluation from evaluated sensor points (XI) and means the
agent to memorise a point itself when feedback comes unexpected (3.4.2). Before the
first feedback such an evaluation is flat, so nothing drives the motor maps but their
noise. The ``novelty`` search (beyond the thesis) fills that gap: while a context knows
no point of positive value (``search = "first"``; ``"phase"``: within each of its phases),
it counts the cycles spent in each cell of sensor space and
adds to its evaluation ``-novelty`` times each count, spread over a Gaussian of the
cells' width around the cell's centre. The field is local, so the evaluation rises
towards the nearest ground less covered (an evaluation extrapolated like XI over many
marks would rise only away from their mass, towards the walls). The counts go once a
positive point is learned ("first") or whenever a phase of the context ends ("phase").
The default, ``"auto"``, is resolved by the level that owns the memory
(:meth:`MemoryParams.for_world`): a search in a bounded world, none on the open plane;
left unresolved it searches nothing.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from cogarch.core.errors import CheckpointError
from cogarch.core.fields import Fields
from cogarch.core.params import LENGTH_LIMIT, Params, param
from cogarch.worlds.base import World
from cogarch.worlds.facts import facts_of

__all__ = ["MemoryParams", "PointMemory"]

Extrapolate = Callable[[Sequence[float], Sequence[Sequence[float]], Sequence[float]], Any]
"""An evaluation component (or its gradient) over a context's points and values."""


@dataclass(frozen=True)
class MemoryParams(Params):
    """How a context gets its evaluated points, and how it searches before it has any."""

    prefix = "context"

    points: str = param(
        "supplied",
        choices=("supplied", "learned"),
        doc="evaluated points given beforehand by the world (thesis) or memorised on "
        "unexpected feedback",
    )
    learn_tolerance: float = param(
        0.5, lo=0.0, hi=LENGTH_LIMIT,
        doc="learned points: feedback within this distance of a known point is expected",
    )
    refine: float = param(
        0.0, lo=0.0, hi=1.0,
        doc="learned points: feedback a known point explains moves the nearest such point this "
        "share of the way to where it came (0: points stay where first learned, thesis)",
    )
    search: str = param(
        "auto",
        choices=("auto", "first", "phase", "none"),
        doc="learned points: visited cells lower the evaluation until the context knows a "
        "positive point (first), or in every phase, forgotten when one of the context's phases "
        "ends (phase), or never: flat until the first feedback (none, thesis); auto: phase in "
        "a bounded world, none on the unbounded plane",
    )
    novelty: float = param(
        0.001, lo=0.0, lo_open=True, hi=1.0,
        doc="fall of the evaluation at a cell's centre per cycle spent in it (sanity limit: 1, "
        "the value of a target, per cycle)",
    )
    spacing: float = param(
        1.0, lo=0.0, lo_open=True, hi=LENGTH_LIMIT,
        doc="width of the cells of sensor space that novelty counts, and of their Gaussian",
    )


    def for_world(self, world: World) -> MemoryParams:
        """The readings with ``auto`` resolved: a search in a bounded world, none on the open
        plane, where there is always fresh ground further out (docs/model.md)."""
        if self.search != "auto":
            return self
        return self.replace(search="phase" if facts_of(world).bounded else "none")


class PointMemory:
    """A context's evaluated points and values, and the visited cells of its search."""

    def __init__(
        self,
        params: MemoryParams,
        points: Sequence[Sequence[float]] = (),
        values: Sequence[float] = (),
    ) -> None:
        self.params = params
        self.points = [tuple(map(float, p)) for p in points]
        self.values = [float(v) for v in values]
        self._version = len(self.points)
        self.cells: dict[tuple[int, ...], int] = {}  # cell -> its index in the arrays
        self._centres = np.zeros((0, 0))
        self._counts = np.zeros(0)

    @property
    def searching(self) -> bool:
        """Whether visited cells count: learned points, a search, and (``first``) no positive
        point yet."""
        p = self.params
        if p.points != "learned" or p.search in ("none", "auto"):
            return False
        return p.search == "phase" or not any(v > 0.0 for v in self.values)

    @property
    def version(self) -> int:
        """Changes whenever a point is added or moved (the number of points, plus the moves)."""
        return self._version

    def learn(self, vs: Sequence[float], value: float) -> bool:
        """A phase of the context ended at ``vs`` with ``value``: memorise it unless no points
        are learned or a known point explains it (that point then moves ``refine`` of the way
        to ``vs``). Returns whether a point was added.

        The visited cells go when a positive point is added (``first``) or at every phase end
        with feedback (``phase``).
        """
        p = self.params
        if p.points != "learned" or value == 0.0:
            return False
        if p.search == "phase":
            self._set_cells({}, np.zeros((0, 0)), np.zeros(0))
        tol2 = p.learn_tolerance * p.learn_tolerance
        near = [(sum((a - b) ** 2 for a, b in zip(q, vs, strict=True)), i)
                for i, q in enumerate(self.points)]
        explained = [(d2, i) for d2, i in near if d2 <= tol2]
        if explained:
            if p.refine > 0.0:
                i = min(explained)[1]
                q = self.points[i]
                self.points[i] = tuple(a + p.refine * (b - a) for a, b in zip(q, vs, strict=True))
                self._version += 1
            return False
        self.points.append(tuple(map(float, vs)))
        self.values.append(float(value))
        self._version += 1
        if value > 0.0:
            self._set_cells({}, np.zeros((0, 0)), np.zeros(0))
        return True

    def visit(self, vs: Sequence[float]) -> None:
        """One cycle sensed at ``vs``: its cell's count grows while the context searches."""
        if not self.searching:
            return
        s = self.params.spacing
        cell = tuple(math.floor(v / s) for v in vs)
        index = self.cells.get(cell)
        if index is None:
            centre = np.array([(i + 0.5) * s for i in cell])
            self.cells[cell] = len(self._counts)
            self._centres = (centre[None, :] if not len(self._counts)
                             else np.vstack([self._centres, centre]))
            self._counts = np.append(self._counts, 1.0)
        else:
            self._counts[index] += 1.0

    def _weights(self, vs: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        """Each cell's count times its Gaussian at ``vs``, and ``vs`` minus the centres."""
        diff = np.asarray(vs, dtype=float)[None, :] - self._centres
        s = self.params.spacing
        return self._counts * np.exp(-(diff * diff).sum(axis=1) / (2.0 * s * s)), diff

    def novelty(self, vs: Sequence[float]) -> float:
        """The search's part of the evaluation at ``vs`` (0 when no cell was visited)."""
        if not self.cells:
            return 0.0
        weights, _ = self._weights(vs)
        return -self.params.novelty * float(weights.sum())

    def novelty_gradient(self, vs: Sequence[float]) -> list[float]:
        """Where the search's part rises at ``vs``: away from the cells, the more counted."""
        if not self.cells:
            return [0.0] * len(vs)
        weights, diff = self._weights(vs)
        s = self.params.spacing
        return [float(g) for g in self.params.novelty * (weights @ diff) / (s * s)]

    def evaluate(self, evaluate: Extrapolate, vs: Sequence[float]) -> float:
        """The context's evaluation of ``vs``: ``evaluate`` over its points, plus the search's."""
        return float(evaluate(vs, self.points, self.values)) + self.novelty(vs)

    def gradient(self, gradient: Extrapolate, vs: Sequence[float]) -> list[float]:
        """Where that evaluation rises at ``vs``: ``gradient`` over the points, plus search."""
        return [a + b for a, b in zip(gradient(vs, self.points, self.values),
                                      self.novelty_gradient(vs), strict=True)]

    def state(self) -> dict[str, Any]:
        """Points, values and visited cells, as JSON data."""
        return {
            "points": [list(p) for p in self.points],
            "values": list(self.values),
            "version": self._version,
            "cells": [[*cell, int(self._counts[i])] for cell, i in self.cells.items()],
        }

    def restore(self, f: Fields, dim: int) -> None:
        """Take the state of :meth:`state` (``dim`` values a point); no ``cells``: none visited,
        no ``version``: as many as the points (a checkpoint from before either)."""
        values = f.numbers("values")
        raw = f.data.get("points")
        if not isinstance(raw, list) or len(raw) != len(values):
            raise CheckpointError(f"checkpoint {f.where}.points: expected one point a value")
        points = [
            tuple(Fields({"p": p}, f"{f.where}.points").numbers("p", dim)) for p in raw
        ]
        rows = f.data.get("cells", [])
        if not isinstance(rows, list):
            raise CheckpointError(f"checkpoint {f.where}.cells: expected a list of cells")
        cells: dict[tuple[int, ...], int] = {}
        counts: list[float] = []
        for row in rows:
            ints = Fields({"c": row}, f"{f.where}.cells").integers("c", dim + 1)
            if ints[-1] < 1 or tuple(ints[:-1]) in cells:
                raise CheckpointError(
                    f"checkpoint {f.where}.cells: each cell once, with a count of at least 1 "
                    f"(got {row})"
                )
            cells[tuple(ints[:-1])] = len(counts)
            counts.append(float(ints[-1]))
        s = self.params.spacing
        centres = np.array([[(i + 0.5) * s for i in cell] for cell in cells]).reshape(-1, dim)
        self.points, self.values = points, values
        self._version = f.integer("version", 0) if "version" in f.data else len(points)
        self._set_cells(cells, centres if cells else np.zeros((0, 0)), np.array(counts))

    def _set_cells(self, cells: dict[tuple[int, ...], int], centres: np.ndarray,
                   counts: np.ndarray) -> None:
        self.cells, self._centres, self._counts = cells, centres, counts
