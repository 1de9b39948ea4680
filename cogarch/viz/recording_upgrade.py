"""Read a replay recording saved before the snapshot (checkpoint formats 2 and earlier) as today's.

The older recording was always of the thesis agent: a sample named its context, the
context's field by its number of points, the firing sensor prototype, and the running
motor map and its firing node; map copies were the motor maps'. These map onto the
frames of the levels ``sensor`` (maps ``<context>.sensor``) and ``motor``. Anything not
in the expected shape is left as it is, for the recorder's checks to name.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

__all__ = ["is_old_recording", "upgrade_recording"]


def is_old_recording(data: Mapping[str, Any]) -> bool:
    """Whether ``data`` is a recording in the older form (it names one running motor map)."""
    return "map_motor" in data


def _frame(sample: Any) -> Any:
    """An older sample as a frame's state (the thesis agent's levels and map names)."""
    if not isinstance(sample, dict):
        return sample
    context, motor = sample.get("context"), sample.get("motor")
    sensor = f"{context}.sensor" if isinstance(context, str) else None
    firing: dict[str, Any] = {}
    active: dict[str, Any] = {}
    if sensor is not None:
        active["sensor"] = sensor
        if sample.get("sensor") is not None:
            firing[sensor] = sample["sensor"]
    if isinstance(motor, str):
        active["motor"] = motor
        if sample.get("active") is not None:
            firing[motor] = sample["active"]
    field = sample.get("field")
    if isinstance(field, dict):
        field = {"name": field.get("context"), "version": field.get("points")}
    keep = {k: sample.get(k) for k in ("cycle", "pose", "links", "context")}
    return {**keep, "field": field, "firing": firing, "active": active}


def upgrade_recording(data: Mapping[str, Any]) -> dict[str, Any]:
    """Today's recorder state of an older one (checked afterwards by the recorder)."""
    samples = data.get("samples")
    frames = [_frame(s) for s in samples] if isinstance(samples, list) else samples
    maps = data.get("maps")
    if isinstance(maps, dict):
        maps = {
            name: [{"cycle": c.get("cycle"), "level": "motor", "space": "motor",
                    "nodes": c.get("nodes"), "edges": c.get("edges")} if isinstance(c, dict) else c
                   for c in kept] if isinstance(kept, list) else kept
            for name, kept in maps.items()
        }
    fields = data.get("fields")
    if isinstance(fields, list):
        fields = [{"name": g.get("context"), "version": g.get("points"), "values": g.get("values")}
                  if isinstance(g, dict) else g for g in fields]
    last = frames[-1] if isinstance(frames, list) and frames else None
    copied = last["active"] if isinstance(last, dict) else {}
    return {"every": data.get("every"), "left": data.get("left"),
            "next_map": data.get("next_map"), "copied": copied, "samples": frames,
            "maps": maps, "fields": fields}
