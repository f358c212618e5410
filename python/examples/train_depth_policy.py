"""Trains the depth-keeping policy shipped in ``assets/policies/remus_depth.onnx`` and exports it
with its contract: the cross-entropy method (numpy, ``bevy_hydro.cem``) over a linear policy
a = tanh(W o + b) on ``BevyHydro/RemusDepth-v0`` (domain randomisation on), seeded, so that
the same command writes the same bytes::

    python python/examples/train_depth_policy.py --out assets/policies/remus_depth.onnx

It prints the learner's best mean return per iteration and, on ten episodes it never trained
on (seeds 1000-1009), the mean return of the learned policy and of the zero action.
``assets/scenarios/remus_depth_policy.ron`` flies the file (``hydro-headless run``, the demo's
``--policy``).
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import bevy_hydro  # noqa: F401  (registers the environments)
from bevy_hydro.cem import cross_entropy, mean_return
from bevy_hydro.onnx import OnnxPolicy, export_linear

ENV_ID = "BevyHydro/RemusDepth-v0"
UNSEEN = range(1000, 1010)


def arguments(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="assets/policies/remus_depth.onnx")
    p.add_argument("--seed", type=int, default=0, help="the learner's random stream")
    p.add_argument("--iterations", type=int, default=8)
    p.add_argument("--population", type=int, default=16)
    p.add_argument("--elite", type=int, default=4)
    p.add_argument("--episodes", type=int, default=3, help="training episodes per candidate (seeds 0..)")
    return p.parse_args(argv)


def command_line(a: argparse.Namespace) -> str:
    """The command that trains it, as the contract's ``trained_by`` records it."""
    return (
        f"python python/examples/train_depth_policy.py --seed {a.seed} --iterations {a.iterations} "
        f"--population {a.population} --elite {a.elite} --episodes {a.episodes}"
    )


def train(a: argparse.Namespace):
    """The learned parameters, the best mean return per iteration, and the environment."""
    env = gym.make(ENV_ID)
    params, history = cross_entropy(
        env,
        iterations=a.iterations,
        population=a.population,
        elite=a.elite,
        seeds=tuple(range(a.episodes)),
        rng_seed=a.seed,
    )
    return params, history, env


def main(argv=None) -> None:
    a = arguments(argv)
    params, history, env = train(a)
    path = export_linear(params, env, a.out, trained_by=command_line(a))
    policy = OnnxPolicy(path)
    act = lambda obs: np.clip(policy.act(obs), -1.0, 1.0)  # noqa: E731
    zero = lambda obs: np.zeros(1, dtype=np.float32)  # noqa: E731
    print("best mean return per iteration:", ", ".join(f"{h:.2f}" for h in history))
    print(f"unseen episodes (seeds {UNSEEN.start}-{UNSEEN.stop - 1}): "
          f"policy {mean_return(env, act, UNSEEN):.2f}, zero action {mean_return(env, zero, UNSEEN):.2f}")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
