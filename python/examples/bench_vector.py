"""Steps per second of the single environment against the vector environment (N simulations
stepped inside Rust in parallel, the GIL released), on BevyHydro/RemusDepth-v0 with random
actions; one environment step is 10 physics steps. `--integrator SemiImplicitEuler` evaluates
the model once per physics step instead of twice (the environments' `integrator` keyword).

    python python/examples/bench_vector.py [--seconds 5] [--envs 1 2 4 8] [--integrator NAME]
"""

import argparse
import time

import gymnasium as gym
import numpy as np

import bevy_hydro  # noqa: F401


def single(seconds: float, integrator: str) -> float:
    env = gym.make("BevyHydro/RemusDepth-v0", integrator=integrator)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 1).astype(np.float32))
        steps += 1
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - start)


def vector(n: int, seconds: float, integrator: str) -> float:
    envs = gym.make_vec(
        "BevyHydro/RemusDepth-v0",
        num_envs=n,
        vectorization_mode="vector_entry_point",
        integrator=integrator,
    )
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        envs.step(rng.uniform(-1, 1, (n, 1)).astype(np.float32))
        steps += n
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--envs", type=int, nargs="+", default=[1, 2, 4, 8])
    # the engine refuses an unknown integrator itself, naming the ones it has
    parser.add_argument("--integrator", default="Midpoint")
    args = parser.parse_args()
    rate = single(args.seconds, args.integrator)
    print(f"single env : {rate:8.0f} env steps/s ({10 * rate:8.0f} physics steps/s)")
    for n in args.envs:
        rate = vector(n, args.seconds, args.integrator)
        print(f"vector x{n:<3}: {rate:8.0f} env steps/s ({10 * rate:8.0f} physics steps/s)")


if __name__ == "__main__":
    main()
