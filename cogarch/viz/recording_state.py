"""A recording's frames and map copies as checkpoint data, read back with every field checked."""

from __future__ import annotations

from typing import Any

import numpy as np

from cogarch.core.errors import CheckpointError
from cogarch.core.fields import Fields
from cogarch.levels.snapshot import SPACES
from cogarch.viz.frame import Frame, MapFrame, Placement

__all__ = ["copy_from", "copy_state", "frame_from", "frame_state", "pairs"]


def frame_state(frame: Frame) -> dict[str, Any]:
    """A frame without map content as JSON-able data."""
    return {
        "cycle": frame.cycle,
        "pose": list(frame.pose),
        "links": None if frame.links is None else {
            name: {"position": list(p.position), "quaternion": list(p.quaternion),
                   "scale": list(p.scale)}
            for name, p in frame.links.items()
        },
        "context": frame.context,
        "field": None if frame.field is None else {"name": frame.field[0],
                                                  "version": frame.field[1]},
        "firing": dict(frame.firing),
        "active": dict(frame.active),
        "senses": list(frame.senses),
    }


def pairs(f: Fields, kind: str) -> tuple[tuple[str, Any], ...]:
    """A table of names to integers (``kind`` "integer") or to texts, in its order, checked."""
    read = f.integer if kind == "integer" else f.text
    return tuple((str(key), read(key)) for key in f.data)


def frame_from(f: Fields) -> Frame:
    """The frame :func:`frame_state` gave, every field checked."""
    links = None
    if f.given("links"):
        lf = f.sub("links")
        links = {}
        for name in lf.data:
            p = lf.sub(name)
            links[name] = Placement(tuple(p.numbers("position", 3)),
                                    tuple(p.numbers("quaternion", 4)), tuple(p.numbers("scale", 3)))
    field = None
    if f.given("field"):
        ff = f.sub("field")
        field = (ff.text("name"), ff.integer("version"))
    return Frame(
        cycle=f.integer("cycle", 0), pose=tuple(f.numbers("pose", 3)),  # type: ignore[arg-type]
        links=links, context=f.optional_text("context"), field=field,
        firing=pairs(f.sub("firing"), "integer"), active=pairs(f.sub("active"), "text"),
        senses=tuple(f.numbers("senses")) if "senses" in f.data else (),  # older recordings
    )


def copy_state(cycle: int, content: MapFrame) -> dict[str, Any]:
    """A map copy as JSON-able data: nodes (id, x, y) and edges (u, v, reliability) as arrays."""
    return {
        "cycle": cycle,
        "level": content.level,
        "space": content.space,
        "nodes": np.array(content.nodes, dtype=float).reshape(-1, 3),
        "edges": np.array(content.edges, dtype=float).reshape(-1, 3),
    }


def copy_from(f: Fields, name: str) -> tuple[int, MapFrame]:
    """The map copy :func:`copy_state` gave, every field checked."""
    n, e = f.array("nodes", (-1, 3)), f.array("edges", (-1, 3))
    for key, ids in (("nodes", n[:, :1]), ("edges", e[:, :2])):
        if not np.array_equal(ids, ids.round()):
            raise CheckpointError(f"checkpoint {f.where}.{key}: node ids are not integers")
    space = f.text("space")
    if space not in SPACES:
        raise CheckpointError(f"checkpoint {f.where}.space: {space!r} is none of {SPACES}")
    nodes = tuple((int(i), float(x), float(y)) for i, x, y in n)
    edges = tuple((int(u), int(v), float(w)) for u, v, w in e)
    return f.integer("cycle", 0), MapFrame(f.text("level"), name, space, nodes, edges)
