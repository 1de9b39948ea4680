"""One motor map optimised by evaluation (thesis 3.4, pseudocode 1-36); the motor level holds one
an owner (``cogarch.levels.motor_maps``)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from cogarch.core.deprecation import deprecated
from cogarch.core.errors import CheckpointError, NonFiniteError
from cogarch.core.fields import Fields, Stateful
from cogarch.core.params import Params, param
from cogarch.core.rng import RandomStream
from cogarch.levels.components import choose
from cogarch.levels.gain import Gain
from cogarch.levels.lag import Lag
from cogarch.levels.older_motor_keys import older_motor_keys
from cogarch.levels.slope import reading_param, slope_min_param
from cogarch.model.evaluation import GradientParams, GradientSmoother
from cogarch.model.exploration import ExplorationParams, Ranged
from cogarch.model.maps import EdgeParams, PrototypeMap
from cogarch.plugins import NoParams, registry
from cogarch.rules.base import Generalisation, Releasing, Specialisation
from cogarch.rules.decisions import apply_prune, apply_release, apply_successor
from cogarch.rules.generalisation import GeneralisationParams
from cogarch.rules.specialisation import SpecialisationParams

__all__ = ["DEFAULT_RULE", "MotorMap", "MotorParams", "MotorSettings"]

DEFAULT_RULE = "thesis"
"""The rule of a ``[levels.motor.specialisation]`` (or generalisation) table without ``kind``."""

_COMPONENTS = {
    "specialisation": DEFAULT_RULE,
    "generalisation": DEFAULT_RULE,
    "exploration": "thesis",
    "optimiser": "bidirectional",
    "lag": "thesis",
    "gain": "thesis",
}
"""The motor level's component tables and the component each selects by default."""

_RULES = ("specialisation", "generalisation")
_PARAMS_AS_ROLE = (*_RULES, "exploration")
"""The components whose parameters the settings hold under the role's own name."""


@dataclass(frozen=True)
class MotorParams(Params):
    """Constants of the motor level's optimisation loop."""

    prefix = "motor"

    dim: int = param(
        2, lo=2, hi=64,
        doc="motor dimensions: at least the two wheel commands a body reads (sanity limit 64)",
    )
    fac: float = param(
        10.0, lo=0.0, hi=1000.0,
        doc="step factor of the random optimisation (thesis 10; 0: no step; sanity limit: "
        "the step is clipped to the motor range long before 1000)",
    )
    optimise: bool = param(True, doc="optimise prototypes (false: the frozen baseline)")
    probe: str = param(
        "executed",
        choices=("executed", "stored"),
        doc="successor search with this cycle's executed activation or the stored one",
    )
    credit: str = param(
        "producer",
        choices=("active", "producer"),
        doc="optimise the node active after the transition (pseudocode) or the one that acted",
    )
    score: str = reading_param(
        "what a cycle and a handover are scored in: the change of evaluation (thesis), or "
        "the distance gained up the evaluation's slope (the change over the slope where the "
        "robot is, so a score does not depend on where in the arena it was earned)"
    )
    slope_min: float = slope_min_param(
        "slope scores: a cycle where the evaluation's slope is below this scores as no "
        "change (no way up to measure along)"
    )


@dataclass(frozen=True)
class MotorSettings:
    """Everything a motor level is built from: its own constants and its parts'.

    ``specialisation`` and ``generalisation`` hold the parameters of the rules
    named by ``specialisation_rule`` and ``generalisation_rule`` (registry ids).
    """

    motor: MotorParams = field(default_factory=MotorParams)
    gradient: GradientParams = field(default_factory=GradientParams)
    exploration: Params = field(default_factory=ExplorationParams)
    edges: EdgeParams = field(default_factory=EdgeParams)
    specialisation: Params = field(default_factory=SpecialisationParams)
    generalisation: Params = field(default_factory=GeneralisationParams)
    specialisation_rule: str = DEFAULT_RULE
    generalisation_rule: str = DEFAULT_RULE
    exploration_kind: str = "thesis"
    optimiser_kind: str = "bidirectional"
    optimiser_params: Params = field(default_factory=NoParams)
    lag_kind: str = "thesis"
    lag_params: Params = field(default_factory=NoParams)
    gain_kind: str = "thesis"
    gain_params: Params = field(default_factory=NoParams)

    @property
    def motor_range(self) -> tuple[float, float]:
        """Bounds of every motor dimension: the exploration's ``lo`` and ``hi`` ([-1, 1])."""
        if isinstance(self.exploration, Ranged):
            return float(self.exploration.lo), float(self.exploration.hi)
        return -1.0, 1.0

    def make_exploration(self) -> Callable[..., Sequence[float]]:
        """The exploration function: ``f(vector, evaluation, params, rng)``."""
        return registry().build("exploration", self.exploration_kind,
                                where="levels.motor.exploration")  # type: ignore[no-any-return]

    def make_optimiser(self) -> Callable[..., Sequence[float]]:
        """The optimiser function: ``f(stored, toward, gain, lo, hi)``."""
        return registry().build("optimiser", self.optimiser_kind,
                                where="levels.motor.optimiser")  # type: ignore[no-any-return]

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None, path: str = "motor") -> MotorSettings:
        """Build from a table whose sub-tables name the parts: ``[motor.gradient]`` etc.

        The component tables (specialisation, generalisation, exploration, optimiser)
        select their component with ``kind`` (default: the thesis's) beside its own
        parameters, which that component's parameter class validates.
        """
        data = older_motor_keys(dict(data or {}), path)
        parts: dict[str, type[Params]] = {
            "gradient": GradientParams,
            "edges": EdgeParams,
        }
        built: dict[str, Any] = {
            name: kind.from_mapping(data.pop(name, None), f"{path}.{name}")
            for name, kind in parts.items()
        }
        for role, default in _COMPONENTS.items():
            choice = choose(role, data.pop(role, None), f"{path}.{role}", default)
            built[role if role in _PARAMS_AS_ROLE else f"{role}_params"] = choice.params
            built[f"{role}_rule" if role in _RULES else f"{role}_kind"] = choice.id
        return cls(motor=MotorParams.from_mapping(data, path), **built)

    def make_lag(self) -> Lag:
        """A new lag component: ``lag_kind`` with its parameters."""
        return registry().build("lag", self.lag_kind, self.lag_params,  # type: ignore[no-any-return]
                                where="levels.motor.lag")

    def make_gain(self) -> Gain:
        """A new gain component: ``gain_kind`` with its parameters."""
        return registry().build("gain", self.gain_kind, self.gain_params,  # type: ignore[no-any-return]
                                where="levels.motor.gain")

    def make_specialisation(self) -> Specialisation:
        """A new specialisation rule object: ``specialisation_rule`` with its parameters."""
        return registry().build(
            "specialisation", self.specialisation_rule, self.specialisation,
            where="levels.motor.specialisation",
        )

    def make_generalisation(self) -> Generalisation:
        """A new generalisation rule object: ``generalisation_rule`` with its parameters."""
        return registry().build(
            "generalisation", self.generalisation_rule, self.generalisation,
            where="levels.motor.generalisation",
        )

    def frozen(self) -> MotorSettings:
        """The same settings with optimisation switched off (the ``frozen`` baseline)."""
        return dataclasses.replace(self, motor=self.motor.replace(optimise=False))

    def to_dict(self) -> dict[str, Any]:
        """Nested plain dict, the shape ``from_mapping`` reads."""
        out: dict[str, Any] = self.motor.to_dict()
        out["gradient"] = self.gradient.to_dict()
        out["edges"] = self.edges.to_dict()
        out["specialisation"] = {"kind": self.specialisation_rule, **self.specialisation.to_dict()}
        out["generalisation"] = {"kind": self.generalisation_rule, **self.generalisation.to_dict()}
        out["exploration"] = {"kind": self.exploration_kind, **self.exploration.to_dict()}
        out["optimiser"] = {"kind": self.optimiser_kind, **self.optimiser_params.to_dict()}
        out["lag"] = {"kind": self.lag_kind, **self.lag_params.to_dict()}
        out["gain"] = {"kind": self.gain_kind, **self.gain_params.to_dict()}
        return out


class MotorMap:
    """One motor map and its optimisation state; ``step`` maps evaluation to the next command.

    Each cycle: update the smoothed gradient; when evaluation declines, move to a
    successor node (or grow one) and learn the transition; optimise the active
    prototype towards or away from the probe just executed; return a new noisy probe.
    ``actuated``, set before each cycle, is what the body's actuators did in the last one
    (``toward = "actuated"`` optimises towards it).
    """

    def __init__(
        self,
        settings: MotorSettings,
        *,
        specialisation: Specialisation | None = None,
        generalisation: Generalisation | None = None,
        name: str = "motor",
    ) -> None:
        self.settings = settings
        self.params = settings.motor
        self.map = PrototypeMap(self.params.dim, settings.edges, name=name)
        self.specialisation = specialisation or settings.make_specialisation()
        self.generalisation = generalisation or settings.make_generalisation()
        self._releasing = isinstance(self.generalisation, Releasing)  # declared, read once
        self.smoother = GradientSmoother(settings.gradient)
        zero = [0.0] * self.params.dim
        self.active = self.map.add_node(zero)
        self.executed: list[float] = zero
        self.clock = 0
        self.created = 0
        self.transitions = 0
        self.lag = settings.make_lag()
        self.gain = settings.make_gain()
        self.actuated: Sequence[float] | None = None  # set by the owner before each cycle
        self._explore = settings.make_exploration()
        self._optimiser = settings.make_optimiser()
        self._range = settings.motor_range
        self._change = 0.0  # the last change of evaluation credited to this level
        self._fresh = True
        self._wait = self.lag.settle
        # cycles the last probe has been kept (the lag's holds); hold_for: not a probe to keep
        self._held = self.lag.hold_for

    def resume(self) -> None:
        """Mark that this map takes over from another: the last command was not its own."""
        self._fresh = True
        self._wait = self.lag.settle
        self._held = self.lag.hold_for  # its last probe is long past: draw a new one

    def release(self) -> None:
        """Hand over to another level: a generalisation rule with ``release`` may fold the map."""
        if self._releasing:
            rule: Releasing = self.generalisation  # type: ignore[assignment]
            decision = rule.release(self.map, self.active, self.clock)
            self.active = apply_release(self.map, self.active, decision, rule=self.generalisation)

    def settle(self, change: float) -> None:
        """Credit this level's last probe with ``change`` as another level takes over.

        The change is the cycle's change of evaluation plus what the handover itself is
        worth (see the sensor level's ``handover``); a level still settling in gets none.
        """
        if self._fresh:
            return
        self.smoother.update(change)
        self._change = change
        self._optimise(*self._range)

    def step(self, delta_eval: float, evaluation: float, rng: RandomStream) -> list[float]:
        """One cycle of the pseudocode: returns the motor activation to execute next."""
        p = self.params
        lo, hi = self._range
        self.clock += 1
        smoother = self.smoother
        pmap = self.map
        drawn_at = self.active
        if self._fresh and self._followed():
            self._fresh, self._wait = False, 0
        if self._fresh:  # no credit for commands another level chose, until the body follows
            self._wait -= 1
            self._fresh = self._wait > 0
        else:
            gradient = smoother.update(delta_eval)
            self._change = delta_eval
            if gradient < 0.0 and smoother.value < 0.0:
                if p.credit == "producer":
                    self._optimise(lo, hi)
                if self.lag.searches(self.executed, self.actuated):
                    self._switch(pmap)
                if p.credit == "active":
                    self._optimise(lo, hi)
            else:
                self._optimise(lo, hi)
        self.generalisation.touch(pmap, self.active, self.clock)
        if self.active == drawn_at and self._holds():
            self._held += 1
        else:
            self._held = 0
            self.executed = self._explored(pmap.vector_list(self.active), evaluation, rng)
        return self.executed

    def _holds(self) -> bool:
        """Whether to keep the last probe: the body has not done it yet, and has had time left."""
        if self._fresh or self._held >= self.lag.hold_for:
            return False
        return self.lag.holds(self.executed, self.actuated)

    def _followed(self) -> bool:
        """Whether settling may end now: past the takeover cycle, the actuators did the probe."""
        return self._wait < self.lag.settle and self.lag.settled(self.executed, self.actuated)

    def _explored(self, vector: list[float], evaluation: float, rng: RandomStream) -> list[float]:
        """The exploration's probe around ``vector``, checked finite and clipped to the range."""
        out = self._explore(vector, evaluation, self.settings.exploration, rng)
        lo, hi = self._range
        if len(out) == len(vector):
            for x in out:
                if not lo <= x <= hi:  # out of range, or not a number
                    break
            else:
                return list(out)
        if len(out) != len(vector) or not all(math.isfinite(x) for x in out):
            raise NonFiniteError(
                f"levels.motor.exploration: {self.settings.exploration_kind!r} returned "
                f"{out!r} for a {len(vector)}-dimensional motor prototype"
            )
        return [hi if x > hi else lo if x < lo else float(x) for x in out]

    def state(self) -> dict[str, Any]:
        """Everything this level carries from one cycle to the next, its map included.

        A rule that carries state keeps it itself and offers ``state``/``restore``.
        """
        out: dict[str, Any] = {
            "map": self.map.snapshot(),
            "smoother": self.smoother.state(),
            "advantage": self.gain.state() if isinstance(self.gain, Stateful) else None,
            "active": self.active,
            "executed": list(self.executed),
            "clock": self.clock,
            "created": self.created,
            "transitions": self.transitions,
            "change": self._change,
            "fresh": self._fresh,
            "wait": self._wait,
            "held": self._held,
        }
        for role, rule in self._rules():
            if isinstance(rule, Stateful):
                out[role] = rule.state()
        return out

    def restore(self, f: Fields) -> None:
        """Take the state of :meth:`state`, read through checked ``f``."""
        self.map.restore(f.sub("map"))
        active = f.integer("active")
        if active not in self.map:
            raise CheckpointError(f"checkpoint {f.where}.active: no node {active} in its map")
        self.smoother.restore(f.sub("smoother"))
        if isinstance(self.gain, Stateful):
            self.gain.restore(f.sub("advantage"))
        self.active = active
        self.executed = f.numbers("executed", self.params.dim)
        self.clock, self.created = f.integer("clock", 0), f.integer("created", 0)
        self.transitions = f.integer("transitions", 0)
        self._change, self._fresh = f.number("change"), f.flag("fresh")
        self._wait = f.integer("wait")
        # format 2 had no hold: draw a new probe
        self._held = f.integer("held", 0) if "held" in f.data else self.lag.hold_for
        for role, rule in self._rules():
            if isinstance(rule, Stateful):
                rule.restore(f.sub(role))

    def _rules(self) -> tuple[tuple[str, object], ...]:
        """The map's rules by role."""
        return (("specialisation", self.specialisation), ("generalisation", self.generalisation))

    def _switch(self, pmap: PrototypeMap) -> None:
        probe = self.executed if self.params.probe == "executed" else pmap.vector(self.active)
        decision = self.specialisation.successor(pmap, self.active, probe)
        node, created = apply_successor(pmap, self.active, decision, rule=self.specialisation)
        if created:
            self.smoother.reset()
            self.created += 1
        self.transitions += 1
        self.active = node
        apply_prune(pmap, node, self.generalisation.prune(pmap, node, self.clock),
                    rule=self.generalisation)

    def _optimise(self, lo: float, hi: float) -> None:
        if not self.params.optimise:
            return
        gain = self.gain.gain(self._change, self.smoother.value, self.params.fac)
        toward = self.lag.toward(self.executed, self.actuated)
        stored = self.map.vector_list(self.active)
        self.map.set_vector(self.active, self._optimiser(stored, toward, gain, lo, hi))


def __getattr__(name: str) -> Any:
    """``MotorLevel``, this class's older name (it is one map, not the level), still loads."""
    if name == "MotorLevel":
        deprecated("cogarch.levels.motor.MotorLevel is now MotorMap (one motor map; the motor "
                   "level is cogarch.levels.motor_maps.MotorMaps)")
        return MotorMap
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
