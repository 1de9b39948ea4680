"""The motor level of the stack: one optimised motor map per owner that the level above names."""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any, ClassVar

from cogarch.core.errors import CheckpointError
from cogarch.core.fields import Fields
from cogarch.core.rng import RandomStream
from cogarch.levels.base import Wiring
from cogarch.levels.motor import MotorMap, MotorSettings
from cogarch.levels.signal import Signal
from cogarch.levels.slope import slope_unit, slope_wiring
from cogarch.levels.snapshot import Detail, LevelView, map_view, wanted
from cogarch.worlds.base import World

__all__ = ["MotorMaps"]

class MotorMaps:
    """Motor maps by name; each cycle the one the level above names (``owner``) runs.

    The maps the level above announces (``owners()``) are built up front, others the
    first time they are named, or as a copy of another map when the level above says
    (``signal.copies``); maps named in ``signal.dropped`` go. A map that
    takes over from another starts afresh (``resume``); the one handing over is credited
    with the cycle's change plus what the handover is worth, when the level above says
    (``signal.handover``), and then released (``release``: its generalisation rule may fold it).
    Changes and worths are in evaluation, or with ``score = "slope"`` over the evaluation's
    slope where the robot is.
    """

    role: ClassVar[str] = "motor"
    needs: ClassVar[tuple[str, ...]] = ("evaluation", "delta")
    gives: ClassVar[tuple[str, ...]] = ("motor",)

    @classmethod
    def wiring(cls, params: MotorSettings | None) -> Wiring:
        """Its fields; scores up the slope need the slope too."""
        score = (params or MotorSettings()).motor.score
        return Wiring((*cls.needs, *slope_wiring(score)), cls.gives)

    def __init__(
        self,
        params: MotorSettings | None = None,
        *,
        name: str = "motor",
        world: World | None = None,
        owners: Sequence[str] = (),
    ) -> None:
        self.settings = params or MotorSettings()
        self.name = name
        self.maps: dict[str, MotorMap] = {}
        for owner in list(owners) or [name]:
            self._map(owner)
        self._running: MotorMap | None = None

    def _map(self, owner: str) -> MotorMap:
        level = self.maps.get(owner)
        if level is None:
            level = self.maps[owner] = MotorMap(self.settings, name=owner)
        return level

    def step(self, signal: Signal, rng: RandomStream) -> Signal:
        """Run the named motor map for one cycle; its probe is the command for the body."""
        if signal.copies:
            self._copy(signal.copies)
        motor = self._map(signal.owner or self.name)
        delta, handover = self._scores(signal)
        actuated = signal.percept.channel("actuated")
        previous = self._running
        if motor is not previous:
            if previous is not None:
                if handover is not None and delta != 0.0:
                    previous.actuated = actuated
                    previous.settle(delta + handover)
                previous.release()
            motor.resume()
            self._running = motor
        motor.actuated = actuated
        signal.motor = motor.step(delta, signal.evaluation or 0.0, rng)
        if signal.dropped:
            for owner in signal.dropped:
                if self.maps.get(owner) is not motor:  # the running map is never dropped
                    self.maps.pop(owner, None)
        return signal

    def _scores(self, signal: Signal) -> tuple[float, float | None]:
        """The cycle's change and the handover's worth, in the unit ``score`` reads."""
        p = self.settings.motor
        delta = signal.delta or 0.0
        if p.score == "change" or delta == 0.0:
            return delta, signal.handover
        unit = slope_unit(p.score, signal, p.slope_min, self.name, "score")
        if unit is None:
            return 0.0, None
        handover = signal.handover
        return delta / unit, None if handover is None else handover / unit

    def _copy(self, copies: dict[str, str]) -> None:
        """Build each new map of ``copies`` as a copy of the map it names, if that exists."""
        for new, source in copies.items():
            if new not in self.maps and source in self.maps:
                level = self.maps[new] = copy.deepcopy(self.maps[source])
                level.map.name = new

    @property
    def running(self) -> MotorMap | None:
        """The motor map that ran the last cycle (None before the first)."""
        return self._running

    @property
    def nodes(self) -> int:
        """Motor prototypes over all maps."""
        return sum(len(m.map) for m in self.maps.values())

    def snapshot(self, detail: Detail = "all") -> LevelView:
        """Every motor map (content as ``detail`` asks) and the one that ran."""
        running = self._running.map.name if self._running is not None else None
        maps = tuple(
            map_view(m.map, "motor", m.active, wanted(detail, name == running))
            for name, m in self.maps.items()
        )
        return LevelView(self.name, "motor", maps, running)

    def state(self) -> dict[str, Any]:
        """Each motor map's state and which ran the last cycle."""
        return {
            "maps": {name: m.state() for name, m in self.maps.items()},
            "running": self._running.map.name if self._running is not None else None,
        }

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state`: maps named there that this level lacks are made."""
        maps = f.sub("maps")
        missing = set(self.maps) - set(maps.data)
        if missing:
            raise CheckpointError(
                f"checkpoint {f.where}.maps: lacks this agent's motor maps {sorted(missing)}"
            )
        for name in maps.data:
            self._map(name).restore(maps.sub(name))
        running = f.optional_text("running")
        if running is not None and running not in self.maps:
            raise CheckpointError(f"checkpoint {f.where}.running: no motor map {running!r}")
        self._running = self.maps[running] if running is not None else None
