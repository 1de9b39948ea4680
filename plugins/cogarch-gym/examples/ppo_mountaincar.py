"""PPO (SB3 defaults, one torch thread) on MountainCarContinuous-v0 for a budget of steps.

Usage: python ppo_mountaincar.py STEPS SEED. Prints one JSON line: the episodes, and the
successes (episodes that reach the flag, with a positive return). See docs/peers.md.
"""

import json
import sys
import time

import gymnasium as gym
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.monitor import Monitor

steps, seed = int(sys.argv[1]), int(sys.argv[2])
torch.set_num_threads(1)
env = Monitor(gym.make("MountainCarContinuous-v0"))
started = time.perf_counter()
PPO("MlpPolicy", env, seed=seed, device="cpu", verbose=0).learn(total_timesteps=steps)
returns, lengths = env.get_episode_rewards(), env.get_episode_lengths()
ends, total = [], 0
for n in lengths:
    total += n
    ends.append(total)
first = next((e for e, r in zip(ends, returns, strict=True) if r > 0), None)
print(json.dumps({
    "seed": seed, "steps": steps, "episodes": len(returns),
    "successes": sum(r > 0 for r in returns), "first_success_step": first,
    "wall_s": round(time.perf_counter() - started, 1),
}))
