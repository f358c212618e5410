"""Trains PPO (Stable-Baselines3) on BevyHydro/RemusDepth-v0 and compares it with the zero
action on unseen seeds. Needs torch: `pip install "./python[train]"` (a large download).

    python python/examples/train_ppo.py [--steps 50000]
"""

import argparse
import time

import gymnasium as gym
import numpy as np

import bevy_hydro  # noqa: F401
from bevy_hydro.cem import mean_return


def main() -> None:
    from stable_baselines3 import PPO

    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=50_000)
    args = parser.parse_args()
    env = gym.make("BevyHydro/RemusDepth-v0", max_episode_steps=100)
    model = PPO("MlpPolicy", env, seed=0, verbose=0)
    start = time.perf_counter()
    model.learn(total_timesteps=args.steps)
    elapsed = time.perf_counter() - start
    policy = lambda obs: model.predict(obs, deterministic=True)[0]  # noqa: E731
    zero = lambda obs: np.zeros(1, dtype=np.float32)  # noqa: E731
    unseen = (100, 101, 102, 103, 104)
    print(f"PPO, {args.steps} steps in {elapsed:.0f} s")
    print(f"mean return on unseen seeds: PPO {mean_return(env, policy, unseen):.1f}, zero action {mean_return(env, zero, unseen):.1f}")


if __name__ == "__main__":
    main()
