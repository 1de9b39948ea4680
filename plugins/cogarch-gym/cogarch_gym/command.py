"""The ``cogarch bench peers`` command (entry point ``bench.peers``); SB3 is imported on run."""

from __future__ import annotations

import json
from pathlib import Path

import click

DEFAULT_STEPS = 20_000
"""Cycles per controller and seed by default: ppo,sac x 3 seeds in about 20 minutes of one
core (SAC's ~55 steps/s dominates; docs/peers.md has the measurements)."""


@click.command("peers")
@click.option("--algos", default="ppo,sac", show_default=True,
              help="Comma-separated Stable-Baselines3 learners: ppo, sac ('' for none).")
@click.option("--steps", type=click.IntRange(100, 10_000_000), default=DEFAULT_STEPS,
              show_default=True, help="Cycles (env steps) per controller and seed.")
@click.option("--seeds", type=click.IntRange(1, 100), default=3, show_default=True,
              help="Number of seeds (0..K-1).")
@click.option("--reward", type=click.Choice(["sparse", "shaped"]), default="sparse",
              show_default=True,
              help="RL reward: the discrete feedback, or plus the decrease in distance to the "
              "goal.")
@click.option("--body", type=click.Choice(["kinematic", "dart"]), default="kinematic",
              show_default=True, help="Body of every controller.")
@click.option("--world", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="TOML file whose [world] table replaces the default agent's.")
@click.option("--observation", type=click.Choice(["position", "egocentric"]),
              default="position", show_default=True,
              help="What the RL learners observe: the position, heading and task, or the "
              "sensors of --agent and the task.")
@click.option("--agent", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Agent file run beside as the row 'agent'; its [[body.sensors]] are what "
              "--observation egocentric reads.")
@click.option("--json", "as_json", is_flag=True,
              help="Print one JSON object on stdout (progress stays on stderr).")
@click.option("--plot", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also draw iterations completed against cycles spent into this PNG file.")
def peers(algos: str, steps: int, seeds: int, reward: str, body: str, world: Path | None,
          observation: str, agent: Path | None, as_json: bool, plot: Path | None) -> None:
    """RL peers: SB3 PPO and SAC beside the cogarch agent, oracle and random, same metric.

    Each runs STEPS cycles on each seed of the same world and body; an RL learner's
    iterations are those its stream completes while it learns. Needs the extra:
    pip install cogarch-gym[peers]. One line per controller and seed goes to stderr.

    \b
    Examples:
      cogarch bench peers --algos ppo --steps 300000 --reward shaped --json
      cogarch bench peers --steps 5000 --seeds 1 --plot peers.png
      cogarch bench peers --algos ppo --observation egocentric --agent AGENT.toml \
          --world examples/world-looks.toml --reward shaped
    """
    from cogarch_gym.peers import peers_benchmark, text_report

    report = peers_benchmark(
        algos=[a for a in algos.split(",") if a], steps=steps, seeds=seeds, reward=reward,
        body=body, world=world, observation=observation, agent=agent, progress=True,
    )
    if plot is not None:
        from cogarch_gym.plot import plot_peers

        plot_peers(report, plot)
    click.echo(json.dumps(report, indent=2) if as_json else text_report(report))
