"""``cogarch bench peers``: SB3 learners beside cogarch's agent and references, same metric.

Every controller gets the same world, body, seeds and budget of cycles (one step of
:class:`~cogarch_gym.arena_env.ArenaEnv` is one cycle of ``cogarch run``). An RL learner's
iterations are those its stream completes while it learns (its learning curve, no separate
evaluation); cogarch's controllers run through ``cogarch.bench.learning.run_controller``.
With the egocentric observation the learners sense through the sensors an agent file
declares, and that agent runs beside them.
"""

from __future__ import annotations

import functools
import math
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium

from cogarch.bench.baselines import OracleController, RandomController, misfit
from cogarch.bench.learning import run_controller
from cogarch.compose.build import build_body
from cogarch.compose.config import AgentConfig
from cogarch.compose.session import prepare_config
from cogarch.core.errors import CogarchError, ValidationError
from cogarch.run import metrics
from cogarch_gym.arena_env import OBSERVATIONS, ArenaEnv

__all__ = ["ALGOS", "LEARNED", "Iteration", "figures", "peers_benchmark", "text_report"]

ALGOS = ("ppo", "sac")
"""The Stable-Baselines3 learners, each with SB3's default hyperparameters and MlpPolicy."""

LEARNED = Path(__file__).resolve().parents[3] / "examples" / "learned.toml"
"""The learned agent's file in a source checkout; it runs beside the default when it exists."""

EGOCENTRIC = LEARNED.with_name("egocentric.toml")
"""The agent file whose sensors the egocentric observation reads when no ``--agent`` is given
(in a source checkout, where it exists)."""

EXTRA = "pip install cogarch-gym[peers]"


class MissingExtraError(CogarchError):
    """Stable-Baselines3 or torch is not installed."""


@dataclass(frozen=True)
class Iteration:
    """One completed iteration: its cycles, the straight-line limit, the cycle it ended at."""

    cycles: int
    optimal_cycles: float
    end: int


class _Recorder(gymnasium.Wrapper):  # type: ignore[type-arg]
    """Records the iterations the wrapped env's stream completes within ``limit`` steps."""

    def __init__(self, env: gymnasium.Env, limit: int) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        self.limit = limit
        self.steps = 0
        self.curve: list[Iteration] = []

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        if "iteration_cycles" in info and self.steps <= self.limit:
            self.curve.append(
                Iteration(int(info["iteration_cycles"]), float(info["optimal_cycles"]), self.steps)
            )
        return obs, float(reward), terminated, truncated, info


def sb3() -> tuple[Any, dict[str, Any]]:
    """(torch, {algo: SB3 class}), or a one-line error saying how to install them."""
    try:
        import torch
        from stable_baselines3 import PPO, SAC
    except ImportError as exc:
        raise MissingExtraError(
            f"cogarch bench peers needs Stable-Baselines3 and torch ({exc.name or exc} is "
            f"missing): {EXTRA}"
        ) from None
    return torch, {"ppo": PPO, "sac": SAC}


def run_learner(algo: str, seed: int, steps: int, env_kwargs: dict[str, Any]) -> list[Iteration]:
    """``algo`` learning on a fresh ArenaEnv for ``steps`` steps, seeded ``seed``, one thread."""
    torch, classes = sb3()
    torch.set_num_threads(1)
    env = _Recorder(ArenaEnv(**env_kwargs, max_steps=steps), steps)
    model = classes[algo]("MlpPolicy", env, seed=seed, device="cpu", verbose=0)
    model.learn(total_timesteps=steps)
    return env.curve


def run_cogarch(config: AgentConfig, kind: str, seed: int, steps: int) -> list[Iteration]:
    """One of cogarch's controllers for exactly ``steps`` cycles (no iteration target)."""
    result = run_controller(kind, config, seed, iterations=steps, max_cycles=steps)
    curve, end = [], 0
    for it in result.iterations:
        end += it.cycles
        curve.append(Iteration(it.cycles, it.optimal_cycles, end))
    return curve


def figures(curve: Sequence[Iteration], cycles: int) -> dict[str, Any]:
    """The metric of one run of ``cycles`` cycles (windows and ratios from cogarch.run.metrics).

    ``path_efficiency_last10`` is cogarch's (iterations 41-50, or the last ten of fewer);
    ``path_efficiency_final10`` is over the last ten iterations of the whole stream.
    """
    n = len(curve)
    final = metrics.Window(max(1, n - 9), n) if n else None
    return {
        "iterations": n,
        "cycles": cycles,
        "cycles_to_50": curve[49].end if n >= 50 else None,
        "path_efficiency_last10": _round(metrics.path_efficiency(curve, metrics.last10(n))),
        "path_efficiency_final10": _round(metrics.path_efficiency(curve, final)),
        "total_efficiency": _round(metrics.total_efficiency(curve, cycles)),
        "iteration_ends": [it.end for it in curve],
    }


MEDIAN_KEYS = (
    "iterations", "cycles_to_50", "path_efficiency_last10", "path_efficiency_final10",
    "total_efficiency",
)
_WORST = {"cycles_to_50": math.inf}
"""None ranks worst in a median: never reaching 50 is more cycles than any, no efficiency
less than any."""


def median_of(key: str, values: Sequence[float | None]) -> float | None:
    """The median over seeds, None ranking worst; None when the median lands on one."""
    worst = _WORST.get(key, -math.inf)
    m = statistics.median(worst if v is None else v for v in values) if values else None
    return None if m is None or math.isinf(m) or math.isnan(m) else round(float(m), 4)


def peers_benchmark(
    *,
    algos: Sequence[str] = ALGOS,
    steps: int,
    seeds: int,
    reward: str = "sparse",
    body: str = "kinematic",
    world: str | Path | None = None,
    observation: str = "position",
    agent: str | Path | None = None,
    progress: bool = False,
) -> dict[str, Any]:
    """Every controller on seeds ``0..seeds-1`` for ``steps`` cycles each; one report dict.

    ``agent``, an agent file, runs beside as the row ``agent``; with ``observation =
    "egocentric"`` the learners sense through its ``[[body.sensors]]`` (without ``agent``:
    :data:`EGOCENTRIC`), in its world unless ``world`` is given.
    """
    if observation not in OBSERVATIONS:
        raise ValidationError(
            f"--observation: must be one of {', '.join(OBSERVATIONS)} (got {observation!r})"
        )
    algos = list(dict.fromkeys(algos))  # a learner named twice runs once
    for algo in algos:
        if algo not in ALGOS:
            raise ValidationError(f"--algos: unknown learner {algo!r} (known: {', '.join(ALGOS)})")
    if algos:
        sb3()
    config = prepare_config(None, body=body, world=world, max_cycles=steps)
    if agent is None and observation == "egocentric":
        if not EGOCENTRIC.exists():
            raise ValidationError(
                "--observation egocentric: the learners sense through an agent file's "
                "[[body.sensors]]; give --agent FILE"
            )
        agent = EGOCENTRIC
    own = prepare_config(agent, body=body, world=world, max_cycles=steps) if agent else None
    env_kwargs = _env_kwargs(observation, own, agent, world, body, reward)
    runs: dict[str, Callable[[int], list[Iteration]]] = {
        algo: functools.partial(run_learner, algo, steps=steps, env_kwargs=env_kwargs)
        for algo in algos
    }
    runs["cogarch"] = lambda seed: run_cogarch(config, "agent", seed, steps)
    skipped: dict[str, str] = {}
    if LEARNED.exists():
        learned = prepare_config(LEARNED, body=body, world=world, max_cycles=steps)
        runs["learned"] = lambda seed: run_cogarch(learned, "agent", seed, steps)
    else:
        skipped["learned"] = f"skipped: {LEARNED.name} does not exist yet"
    if own is not None:
        if (why := _refusal(own)) is None:
            runs["agent"] = functools.partial(run_cogarch, own, "agent", steps=steps)
        else:
            skipped["agent"] = f"skipped: {why}"
    probe = build_body(config.body, config.body_params, config.sensor_offset)
    for kind, cls in (("oracle", OracleController), ("random", RandomController)):
        if (why := misfit(cls, probe)) is None:
            runs[kind] = functools.partial(run_cogarch, config, kind, steps=steps)
        else:
            skipped[kind] = f"skipped: {why}"
    for kind, note in skipped.items():
        _say(progress, f"{kind}: {note}")
    started = time.perf_counter()
    rows = {}
    for name, run in runs.items():
        per_seed = []
        for seed in range(seeds):
            t0 = time.perf_counter()
            row = {"seed": seed, **figures(run(seed), steps),
                   "wall_s": round(time.perf_counter() - t0, 1)}
            per_seed.append(row)
            _say(progress, f"{name} seed {seed}: {row['iterations']} iterations in {steps:,} "
                           f"cycles, {row['wall_s']} s")
        rows[name] = {
            "seeds": per_seed,
            "median": {k: median_of(k, [r[k] for r in per_seed]) for k in MEDIAN_KEYS},
            "wall_s": round(sum(r["wall_s"] for r in per_seed), 1),
        }
    return {
        "steps": steps,
        "seeds": seeds,
        "body": config.body,
        "world": str(world) if world is not None else "the default agent's",
        "reward": reward,
        "observation": observation,
        "agent": str(agent) if agent is not None else None,
        "rows": rows,
        "skipped": skipped,
        "wall_s": round(time.perf_counter() - started, 1),
    }


def _env_kwargs(observation: str, own: AgentConfig | None, agent: str | Path | None,
                world: str | Path | None, body: str, reward: str) -> dict[str, Any]:
    """The learners' ArenaEnv arguments; the egocentric ones sense as the agent ``own`` does."""
    kwargs: dict[str, Any] = {"world": world, "body": body, "reward": reward,
                              "observation": observation}
    if observation != "egocentric":
        return kwargs
    assert own is not None  # the caller gives the egocentric observation an agent file
    if not own.sensors:
        raise ValidationError(
            f"--agent: {agent} declares no [[body.sensors]], which the egocentric "
            "observation reads"
        )
    kwargs["sensors"] = [s.to_dict() for s in own.sensors]
    if world is None and "world" in own.raw:  # the agent's own world
        kwargs["world"] = own.raw["world"]
    return kwargs


def _refusal(config: AgentConfig) -> str | None:
    """Why the agent of ``config`` cannot run (what its first cycle refuses), or None."""
    try:
        run_controller("agent", config, 0, iterations=1, max_cycles=1)
    except ValidationError as exc:
        return str(exc)
    return None


def text_report(report: dict[str, Any]) -> str:
    """One line per controller: the medians over seeds, then the skipped ones."""
    lines = [
        f"body {report['body']}, world {report['world']}, {report['seeds']} seeds x "
        f"{report['steps']:,} cycles, RL reward {report['reward']}, observation "
        f"{report['observation']} ({report['wall_s']} s); medians over seeds",
        f"{'':10s}" + "".join(f"{k:>24s}" for k in MEDIAN_KEYS),
    ]
    for name, row in report["rows"].items():
        lines.append(f"{name:10s}" + "".join(f"{_fmt(row['median'][k]):>24s}"
                                             for k in MEDIAN_KEYS))
    lines += [f"{name}: {note}" for name, note in report["skipped"].items()]
    return "\n".join(lines)


def _round(value: float | None) -> float | None:
    return None if value is None else round(value, 4)


def _fmt(value: Any) -> str:
    return "-" if value is None else f"{value:.4g}" if isinstance(value, float) else str(value)


def _say(progress: bool, text: str) -> None:
    if progress:
        print(text, file=sys.stderr, flush=True)
