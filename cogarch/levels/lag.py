"""How a motor map copes with wheels that lag its commands: the ``lag`` component kind.

The thesis's robot does each command at once, so a motor map credits every probe with
the next cycle's change of evaluation. A body with inertia (the DART wheels) does a
probe over several cycles: the change that follows a command is partly the last one's
doing. A lag component says what a motor map does about it, at four points:

- ``toward``: what the optimiser moves a prototype towards: the command sent, or what
  the body reports its actuators did (a body that reports nothing: the command);
- ``settled``: whether a map that took over may credit its own probes yet;
- ``holds``: whether to keep the last probe, with no new noise, while the wheels catch up;
- ``searches``: whether a decline may search for a successor now.

``thesis`` is the thesis's reading (the command; one cycle of settling; a new probe every
cycle; a search at every decline). ``follow`` waits for the wheels, each within its own
tolerance (``docs/model.md``, "Readings").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from cogarch.core.params import Params, param

__all__ = ["FollowLag", "Lag", "LagParams", "ThesisLag"]


@runtime_checkable
class Lag(Protocol):
    """What a motor map does about actuators that lag its commands.

    ``actuated`` is what the body's actuators did last cycle, or None for a body that
    reports nothing; ``probe`` the map's last command.
    """

    settle: int
    """Cycles a map runs after taking over before it credits its own probes."""
    hold_for: int
    """Most cycles in a row a probe is kept."""

    def toward(self, probe: Sequence[float], actuated: Sequence[float] | None
               ) -> Sequence[float]:
        """What the optimiser moves the credited prototype towards."""
        ...

    def settled(self, probe: Sequence[float], actuated: Sequence[float] | None) -> bool:
        """Whether settling may end now (asked from the second cycle after a takeover)."""
        ...

    def holds(self, probe: Sequence[float], actuated: Sequence[float] | None) -> bool:
        """Whether to keep the probe another cycle (asked while fewer than ``hold_for``)."""
        ...

    def searches(self, probe: Sequence[float], actuated: Sequence[float] | None) -> bool:
        """Whether a decline may search for a successor (switch or grow) now."""
        ...


@dataclass(frozen=True)
class LagParams(Params):
    """Tolerances of the ``follow`` lag (each 0: the thesis's reading of that point)."""

    prefix = "lag"

    toward: str = param(
        "actuated",
        choices=("executed", "actuated"),
        doc="optimise towards the command sent (thesis), or what the body reports its "
        "actuators did (a body that reports nothing: the command)",
    )
    settle: int = param(
        3, lo=1, hi=1000,
        doc="cycles a map runs after taking over before it credits its own probes (thesis 1)",
    )
    follow_within: float = param(
        0.2, lo=0.0, hi=2.0,
        doc="settling ends after the first cycle once the actuators are within this of the "
        "probe, in every motor dimension (0: always `settle` cycles; a body that reports "
        "nothing follows at once; sanity limit: the width of the motor range)",
    )
    hold_within: float = param(
        0.5, lo=0.0, hi=2.0,
        doc="keep the last probe, without new noise, while the same node fires and the "
        "actuators are farther than this from it in some motor dimension (0: a new probe "
        "every cycle, the thesis; a body that reports nothing never holds)",
    )
    hold_for: int = param(
        8, lo=1, hi=1000, doc="most cycles in a row a probe is kept (sanity limit 1000)"
    )
    search_within: float = param(
        0.3, lo=0.0, hi=2.0,
        doc="a decline searches for a successor (switch or grow) only once the actuators "
        "are within this of the last probe in every motor dimension (0: at every decline, "
        "the thesis; a body that reports nothing is always within)",
    )


THESIS = LagParams(toward="executed", settle=1, follow_within=0.0, hold_within=0.0,
                   hold_for=8, search_within=0.0)
"""The thesis's reading of every point: the ``thesis`` lag."""


def _apart(probe: Sequence[float], actuated: Sequence[float] | None, tol: float) -> bool:
    """Whether the actuators are farther than ``tol`` (not 0) from the probe somewhere."""
    if not tol or actuated is None:
        return False
    return any(abs(a - e) > tol for a, e in zip(actuated, probe, strict=False))


class FollowLag:
    """Wait for the wheels: credit, search and new probes once they do the probe."""

    def __init__(self, params: LagParams | None = None) -> None:
        self.params = params or LagParams()
        self.settle = self.params.settle
        self.hold_for = self.params.hold_for

    def toward(self, probe: Sequence[float], actuated: Sequence[float] | None
               ) -> Sequence[float]:
        """The actuated vector with ``toward = "actuated"`` where the body reports one."""
        if self.params.toward == "actuated" and actuated is not None:
            return actuated
        return probe

    def settled(self, probe: Sequence[float], actuated: Sequence[float] | None) -> bool:
        """Once the actuators are within ``follow_within`` of the probe (never with 0)."""
        tol = self.params.follow_within
        if not tol:
            return False
        if actuated is None:  # a body that reports nothing follows at once
            return True
        return all(abs(a - e) <= tol for a, e in zip(actuated, probe, strict=False))

    def holds(self, probe: Sequence[float], actuated: Sequence[float] | None) -> bool:
        """While the actuators are farther than ``hold_within`` from the probe."""
        return _apart(probe, actuated, self.params.hold_within)

    def searches(self, probe: Sequence[float], actuated: Sequence[float] | None) -> bool:
        """Unless the actuators are farther than ``search_within`` from the probe."""
        return not _apart(probe, actuated, self.params.search_within)


class ThesisLag(FollowLag):
    """The thesis's reading: the body does each command at once."""

    def __init__(self) -> None:
        super().__init__(THESIS)
