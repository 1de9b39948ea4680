"""``replay_html``: recorded frames turned into a meshcat animation in one self-contained page."""

from __future__ import annotations

import bisect
import dataclasses
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import meshcat
import numpy as np

from cogarch.viz.drawing import ROOT
from cogarch.viz.frame import PINNED, Frame, MapFrame, Placement, placement_matrix
from cogarch.viz.offline import OfflineWindow
from cogarch.viz.scene import Scene

if TYPE_CHECKING:
    from cogarch.viz.replay import ReplayParams

__all__ = ["replay_html"]


class _Track:
    """One animated property, keyed only where its value changes (three.js interpolates between)."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self.times: list[int] = []
        self.values: list[Any] = []

    def add(self, frame: int, value: Any) -> None:
        """Key ``value`` at ``frame`` if it differs from the last key."""
        if self.values and self.values[-1] == value:
            return
        self.times.append(frame)
        self.values.append(value)

    def lower(self, name: str, last: int) -> dict[str, Any]:
        """The track as three.js parses it, held to frame ``last``."""
        times, values = list(self.times), list(self.values)
        if times[-1] < last:
            times.append(last)
            values.append(values[-1])
        flat = values if self.kind == "bool" else [v for value in values for v in value]
        return {"name": name, "type": self.kind, "times": times, "values": flat}


class _SetAnimation:
    """meshcat's set_animation command with compact typed-array tracks."""

    def __init__(self, clips: dict[str, list[dict[str, Any]]], fps: int) -> None:
        self.clips = clips
        self.fps = fps

    def lower(self) -> dict[str, Any]:
        """The command as meshcat's viewer reads it (tracks as flat times and values)."""
        return {
            "type": "set_animation",
            "path": "",
            "options": {"play": True, "repetitions": 1},
            "animations": [
                {"path": f"/meshcat/{ROOT}/{path}",
                 "clip": {"fps": self.fps, "name": "default", "tracks": tracks}}
                for path, tracks in self.clips.items()
            ],
        }


def _thin(items: Sequence[Any], most: int) -> list[Any]:
    """At most ``most`` items, evenly spread, first and last kept."""
    if len(items) <= most:
        return list(items)
    idx = np.unique(np.linspace(0, len(items) - 1, most).round().astype(int))
    return [items[i] for i in idx]


def _with_maps(frame: Frame, maps: dict[str, list[tuple[int, MapFrame]]],
               cycles: dict[str, list[int]]) -> Frame:
    """``frame`` with the latest copy, at or before it, of every pinned map and running map."""
    running = {name for _, name in frame.active}
    attached = []
    for name, kept in maps.items():
        if kept[0][1].space not in PINNED and name not in running:
            continue
        i = bisect.bisect_right(cycles[name], frame.cycle) - 1
        if i >= 0:
            attached.append(kept[i][1])
    return dataclasses.replace(frame, maps=tuple(attached))


def replay_html(scene: Scene, samples: Sequence[Frame],
                maps: dict[str, list[tuple[int, MapFrame]]], params: ReplayParams) -> str:
    """Build the scene and its animation from recorded samples; return the page."""
    window = OfflineWindow()
    vis = meshcat.Visualizer(window=window)
    scene.build(vis)
    cycles = {name: [c for c, _ in kept] for name, kept in maps.items()}
    frames = [_with_maps(s, maps, cycles) for s in _thin(samples, params.frames)]
    tracks: dict[str, dict[str, _Track]] = {}

    def track(path: str, prop: str, kind: str) -> _Track:
        props = tracks.setdefault(path, {})
        if prop not in props:
            props[prop] = _Track(kind)
        return props[prop]

    for f, frame in enumerate(frames):
        scene.require(vis, frame)  # slots follow the maps frame by frame, as live
        places, visible = scene.state(frame)
        for path, p in places.items():
            track(path, ".position", "vector3").add(f, p.position)
            track(path, ".quaternion", "quaternion").add(f, p.quaternion)
            track(path, ".scale", "vector3").add(f, p.scale)
        for path, on in visible.items():
            shown = track(path, ".visible", "bool")
            if not shown.times and f > 0:  # built after the first frame: hidden until then
                shown.add(0, False)
            shown.add(f, on)
    root = vis[ROOT]
    for path, props in tracks.items():  # the scene as at the first frame, animated or not
        if ".position" in props:
            first = Placement(*(props[k].values[0] for k in (".position", ".quaternion", ".scale")))
            root[path].set_transform(placement_matrix(first))
        if ".visible" in props:
            root[path].set_property("visible", props[".visible"].values[0])
    if params.trail_frames:
        _trail(scene, vis, samples, frames, params, track)
    last = len(frames) - 1
    if last > 0:
        clips = {
            path: [t.lower(name, last) for name, t in props.items()]
            for path, props in tracks.items()
            if any(len(t.times) > 1 for t in props.values())
        }
        window.send(_SetAnimation(clips, params.fps))
    return window.html(params.fps)


def _trail(scene: Scene, vis: meshcat.Visualizer, samples: Sequence[Frame],
           frames: Sequence[Frame], params: ReplayParams,
           track: Callable[[str, str, str], _Track]) -> None:
    """Trail pieces drawn from every sample, each shown from its last frame for a while."""
    cycles = [s.cycle for s in samples]
    step = max(1, -(-len(frames) // params.trail_pieces))
    for k, start in enumerate(range(0, len(frames) - 1, step)):
        end = min(start + step, len(frames) - 1)
        lo = bisect.bisect_left(cycles, frames[start].cycle)
        hi = bisect.bisect_right(cycles, frames[end].cycle)
        points = [(s.pose[0], s.pose[1]) for s in samples[lo:hi]]
        if len(points) < 2:
            continue
        scene.trail_piece(vis, k, points)
        path = f"world/trail/{k}"
        vis[ROOT][path].set_property("visible", False)
        t = track(path, ".visible", "bool")
        t.add(0, False)
        t.add(end, True)
        if end + params.trail_frames < len(frames) - 1:
            t.add(end + params.trail_frames, False)
