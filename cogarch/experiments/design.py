"""A sweep file (``[sweep]``) and the points of its design, each checked by the CLI's loader.

Three designs: ``[sweep.grid]`` (every combination), ``[sweep.random]`` (``n`` points drawn
uniformly or log-uniformly, seeded) and ``[sweep.one_at_a_time]`` (each parameter varied alone,
the others at the agent file's values). Every point is loaded through
:func:`cogarch.compose.session.prepare_config`, as ``cogarch run --set`` would, before anything
runs.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeGuard

import numpy as np

from cogarch.compose.config import AgentConfig
from cogarch.compose.session import prepare_config
from cogarch.core.errors import CogarchError, ConfigError, shown
from cogarch.core.inputs import SWEEP_FILE_LIMIT, read_input

__all__ = ["DESIGNS", "Point", "Sweep", "load_sweep", "toml_value"]

DESIGNS = ("grid", "random", "one_at_a_time")
_KEYS = {"agent", "body", "iterations", "seeds", "set", *DESIGNS}
_RANGE_KEYS = {"lo", "hi", "log"}
_MAX_POINTS = 100_000
"""Sanity limit on a design's size: a grid of that many points is a typo, not a study."""
_MAX_RUNS = 100_000
"""Sanity limit on points x seeds: ``results.csv`` is rewritten whole as each run ends."""

Value = bool | int | float | str


@dataclass(frozen=True)
class Point:
    """One point of a design: the parameters it sets (key path -> value)."""

    values: dict[str, Value]

    def overrides(self) -> list[str]:
        """The point as ``--set`` assignments."""
        return [f"{key}={toml_value(v)}" for key, v in self.values.items()]


@dataclass(frozen=True)
class Sweep:
    """A parsed sweep file: what to run (agent, body, iterations, seeds) and the design's points.

    ``configs[i]`` is the validated configuration of ``points[i]``; ``log_keys`` are the
    parameters drawn log-uniformly (plotted on a log axis).
    """

    source: str
    agent: str | None
    body: str | None
    iterations: int
    seeds: tuple[int, ...]
    fixed: tuple[str, ...]
    design: str
    keys: tuple[str, ...]
    log_keys: frozenset[str]
    points: tuple[Point, ...]
    configs: tuple[AgentConfig, ...]

    def run_key(self, point: Point, seed: int) -> str:
        """A short stable id of one run: agent, body, iterations, fixed overrides, point, seed."""
        text = json.dumps(
            {"agent": self.agent, "body": self.body, "iterations": self.iterations,
             "set": list(self.fixed), "point": point.values, "seed": seed},
            sort_keys=True,
        )
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def toml_value(value: Value) -> str:
    """``value`` written in TOML syntax, as ``--set`` reads it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    return repr(value)


def load_sweep(path: str | Path) -> Sweep:
    """Read and check a sweep file; every point is validated before this returns."""
    p = Path(path)
    data = read_input(
        p, SWEEP_FILE_LIMIT, lambda why: ConfigError(f"{p}: cannot read sweep file ({why})")
    )
    try:
        doc = tomllib.loads(data.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise ConfigError(f"{p}: not UTF-8 text; TOML files are UTF-8") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: not valid TOML ({exc})") from None
    table = doc.get("sweep")
    if set(doc) != {"sweep"} or not isinstance(table, dict):
        raise ConfigError(f"{p}: a sweep file holds one [sweep] table (got {sorted(doc)})")
    for key in table:
        if key not in _KEYS:
            raise ConfigError(f"{p}: sweep.{key}: unknown key (known: {', '.join(sorted(_KEYS))})")
    agent = _optional_str(table, "agent", p)
    body = _optional_str(table, "body", p)
    iterations = table.get("iterations", 50)
    if not _is_int(iterations) or not 1 <= iterations <= 1_000_000:
        raise ConfigError(
            f"{p}: sweep.iterations: must be an integer from 1 to 1000000 (got {shown(iterations)})"
        )
    seeds = table.get("seeds", [0])
    if (not isinstance(seeds, list) or not seeds or not all(_is_int(s) and s >= 0 for s in seeds)
            or len(set(seeds)) != len(seeds)):
        raise ConfigError(
            f"{p}: sweep.seeds: must be a list of distinct integers >= 0 (got {shown(seeds)})"
        )
    fixed = table.get("set", [])
    if not isinstance(fixed, list) or not all(isinstance(s, str) for s in fixed):
        raise ConfigError(
            f"{p}: sweep.set: must be a list of key=value strings (got {shown(fixed)})"
        )
    present = [d for d in DESIGNS if d in table]
    if len(present) != 1:
        raise ConfigError(
            f"{p}: needs exactly one design table, [sweep.grid], [sweep.random] or "
            f"[sweep.one_at_a_time] (got {', '.join(present) or 'none'})"
        )
    design = present[0]
    spec = table[design]
    if not isinstance(spec, dict):
        raise ConfigError(f"{p}: sweep.{design}: must be a table (got {shown(spec)})")
    where = f"{p}: sweep.{design}"
    if design == "random":
        points, log_keys = _random_points(spec, where)
    else:
        points, log_keys = _listed_points(spec, where, design), frozenset()
    if len(points) * len(seeds) > _MAX_RUNS:
        raise ConfigError(
            f"{p}: {len(points)} points x {len(seeds)} seeds = {len(points) * len(seeds)} runs, "
            f"more than the limit {_MAX_RUNS}"
        )
    keys = tuple(dict.fromkeys(k for pt in points for k in pt.values))
    configs = tuple(_check(pt, agent, body, fixed, iterations, where) for pt in points)
    if design == "random":
        for key, r in spec.items():
            if key not in ("n", "seed"):  # the whole range is allowed, not only the points drawn
                for end in ("lo", "hi"):
                    _check(Point({key: r[end]}), agent, body, fixed, iterations,
                           f"{where}.{key}.{end}")
    return Sweep(
        source=str(p), agent=agent, body=body, iterations=iterations, seeds=tuple(seeds),
        fixed=tuple(fixed), design=design, keys=keys, log_keys=log_keys, points=tuple(points),
        configs=configs,
    )


def _is_int(value: Any) -> TypeGuard[int]:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _optional_str(table: Mapping[str, Any], key: str, p: Path) -> str | None:
    value = table.get(key)
    if value is not None and not isinstance(value, str):
        raise ConfigError(f"{p}: sweep.{key}: must be a string (got {shown(value)})")
    return value


def _values(spec: Mapping[str, Any], where: str) -> dict[str, list[Value]]:
    out = {}
    for key, values in spec.items():
        if (not isinstance(values, list) or not values
                or not all(isinstance(v, (bool, int, float, str)) for v in values)):
            raise ConfigError(
                f"{where}: {key!r}: must be a non-empty list of values (got {shown(values)})"
            )
        out[key] = values
    if not out:
        raise ConfigError(f"{where}: names no parameter")
    return out


def _listed_points(spec: Mapping[str, Any], where: str, design: str) -> list[Point]:
    values = _values(spec, where)
    sizes = [len(vs) for vs in values.values()]
    size = sum(sizes) if design == "one_at_a_time" else math.prod(sizes)
    if size > _MAX_POINTS:
        raise ConfigError(f"{where}: {size} points, more than the limit {_MAX_POINTS}")
    if design == "one_at_a_time":
        return [Point({k: v}) for k, vs in values.items() for v in vs]
    keys = list(values)
    return [Point(dict(zip(keys, combo, strict=True)))
            for combo in itertools.product(*values.values())]


def _random_points(spec: Mapping[str, Any], where: str) -> tuple[list[Point], frozenset[str]]:
    n = spec.get("n")
    if not _is_int(n) or not 1 <= n <= _MAX_POINTS:
        raise ConfigError(f"{where}.n: must be an integer from 1 to {_MAX_POINTS} (got {shown(n)})")
    seed = spec.get("seed", 0)
    if not _is_int(seed) or seed < 0:
        raise ConfigError(f"{where}.seed: must be an integer >= 0 (got {shown(seed)})")
    ranges = {k: v for k, v in spec.items() if k not in ("n", "seed")}
    if not ranges:
        raise ConfigError(f"{where}: names no parameter")
    for key, r in ranges.items():
        _check_range(key, r, where)
    rng = np.random.default_rng(seed)
    points = []
    for _ in range(n):
        values: dict[str, Value] = {}
        for key, r in ranges.items():
            lo, hi, log = r["lo"], r["hi"], r.get("log", False)
            integer = _is_int(lo) and _is_int(hi)  # integer bounds: an integer parameter
            if log:
                x = math.exp(rng.uniform(math.log(lo), math.log(hi)))
                values[key] = min(hi, max(lo, round(x) if integer else x))
            elif integer:
                values[key] = int(rng.integers(lo, hi + 1))
            else:
                values[key] = min(float(hi), max(float(lo), float(rng.uniform(lo, hi))))
        points.append(Point(values))
    return points, frozenset(k for k, r in ranges.items() if r.get("log", False))


def _check_range(key: str, r: Any, where: str) -> None:
    at = f"{where}.{key}"
    if not isinstance(r, dict) or not {"lo", "hi"} <= set(r) or set(r) - _RANGE_KEYS:
        raise ConfigError(f"{at}: must be {{ lo = ..., hi = ... [, log = true] }} (got {shown(r)})")
    lo, hi, log = r["lo"], r["hi"], r.get("log", False)
    if not _is_number(lo) or not _is_number(hi) or not lo < hi:
        raise ConfigError(
            f"{at}: lo and hi must be finite numbers with lo < hi (got {shown(lo)}, {shown(hi)})"
        )
    if not isinstance(log, bool):
        raise ConfigError(f"{at}.log: must be true or false (got {shown(log)})")
    if log and lo <= 0:
        raise ConfigError(f"{at}: log = true needs lo > 0 (got lo = {lo!r})")


def _check(
    point: Point,
    agent: str | None,
    body: str | None,
    fixed: Sequence[str],
    iterations: int,
    where: str,
) -> AgentConfig:
    """The point's configuration as ``cogarch run`` would load it; an error names the key."""
    try:
        return prepare_config(
            agent, body=body, overrides=[*fixed, *point.overrides()], iterations=iterations
        )
    except CogarchError as exc:  # a ConfigError, or a component's own parameter check
        raise ConfigError(f"{where}: {exc}") from None
