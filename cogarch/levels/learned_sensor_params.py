"""The learned sensor level's parameters: its readings, its activation and generalisation."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from cogarch.core.params import LENGTH_LIMIT, Params, param
from cogarch.levels.components import Choice, choose
from cogarch.levels.handover import (
    horizon_param,
    progress_param,
    progress_rate_param,
    progress_slope_min_param,
)

__all__ = ["LearnedSensorParams", "LearnedSensorReadings"]


@dataclass(frozen=True)
class LearnedSensorReadings(Params):
    """Readings of the learned sensor level (docs/model.md, "The learned sensor level")."""

    prefix = "sensor"

    place: str = param(
        "sensor", choices=("sensor", "bearing"),
        doc="what places a prototype: the sensor vector and the heading, or the bearing of the "
        "rising evaluation in the body's frame, bearing_weight x (cos, sin) (the recall and "
        "the trace, where weighted, follow either)",
    )
    bearing_weight: float = param(
        1.0, lo=0.0, lo_open=True, hi=100.0,
        doc="place = 'bearing': the radius of the bearing's circle, in the units of reach",
    )
    heading_weight: float = param(
        1.0, lo=0.0, hi=100.0,
        doc="weight of the heading's (cos, sin) beside the sensor vector (0: position only; "
        "sanity limit: heading would swamp any position by then)",
    )
    scope: str = param(
        "all",
        choices=("all", "successors"),
        doc="1-NN over every prototype, or over the active prototype and its successors",
    )
    reach: float = param(
        2.0, lo=0.0, lo_open=True, hi=LENGTH_LIMIT,
        doc="an input further than this from the active prototype, with no other prototype "
        "available, forces a new one (sensor-space distance)",
    )
    factual: str = param(
        "feedback",
        choices=("feedback", "context"),
        doc="the factual evaluation: the world's feedback when a phase ends, against the "
        "context's evaluation a cycle before; or the context's evaluation every cycle, "
        "against the firing prototype's own",
    )
    threshold: float = param(
        0.5, lo=0.0, hi=1e6,
        doc="a new prototype when expected and factual evaluation differ by more than this",
    )
    motor_start: str = param(
        "empty",
        choices=("empty", "copy"),
        doc="a new prototype's motor map starts empty, or as a copy of its nearest "
        "neighbour's",
    )
    hysteresis: float = param(
        0.6, lo=0.0, hi=LENGTH_LIMIT,
        doc="another prototype fires only when nearer than the firing one by this (without "
        "it two prototypes at one place, each turning the robot into the other, dither)",
    )
    handover: str = param(
        "progress",
        choices=("none", "progress"),
        doc="what a motor map earns when another prototype takes over: nothing (thesis), "
        "or horizon x the change in the prototypes' mean progress",
    )
    horizon: float = horizon_param()
    progress_rate: float = progress_rate_param()
    progress: str = progress_param()
    slope_min: float = progress_slope_min_param()
    maps: str = param(
        "per-context",
        choices=("per-context", "one"),
        doc="one sensor map per context of the level above, or one map for all, whose "
        "fragments a learned context level above reads as its contexts",
    )
    feedback_edge: str = param(
        "learn",
        choices=("learn", "cut", "enter"),
        doc="across a phase's feedback the transition is learned; or cut: the prototype "
        "after it (a surprise's, or the nearest) has no edge from the one before; or enter: "
        "no edge, and no surprise prototype: the nearest fires as on entering a map",
    )
    trace_weight: float = param(
        0.0, lo=0.0, hi=100.0,
        doc="weight of a decaying trace of the last feedback value, sensed after the heading "
        "(0: not sensed)",
    )
    trace_decay: float = param(0.999, lo=0.0, hi=1.0,
                               doc="factor of the feedback trace each cycle")
    recall_weight: float = param(
        0.0, lo=0.0, hi=100.0,
        doc="weight of the sensor vector where the last feedback came, sensed last (0: not "
        "sensed)",
    )


_GENERALISATION = {"kind": "thesis", "drop_fragments": False}
"""The generalisation of a level without a table: orphans go, fragments stay (they are
what a context level above may split off)."""


@dataclass(frozen=True)
class LearnedSensorParams:
    """The readings, the ``activation`` and the ``generalisation`` component tables."""

    readings: LearnedSensorReadings = field(default_factory=LearnedSensorReadings)
    activation: Choice | None = None
    generalisation: Choice | None = None

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None, path: str = "sensor"
                     ) -> LearnedSensorParams:
        """Build from the level's table (without ``kind``)."""
        data = dict(data or {})
        activation = choose("activation", data.pop("activation", None), f"{path}.activation",
                            "nearest")
        generalisation = choose("generalisation", data.pop("generalisation", _GENERALISATION),
                                f"{path}.generalisation", "thesis")
        return cls(LearnedSensorReadings.from_mapping(data, path), activation, generalisation)

    def to_dict(self) -> dict[str, Any]:
        """The table this is read from."""
        built = self.with_defaults()
        assert built.activation is not None and built.generalisation is not None
        return {**self.readings.to_dict(), "activation": built.activation.to_dict(),
                "generalisation": built.generalisation.to_dict()}

    def with_defaults(self) -> LearnedSensorParams:
        """The same, with the default components where none was chosen."""
        return LearnedSensorParams(
            self.readings,
            self.activation or choose("activation", None, "sensor.activation", "nearest"),
            self.generalisation or choose("generalisation", _GENERALISATION,
                                          "sensor.generalisation", "thesis"),
        )
