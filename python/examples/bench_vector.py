"""Environment steps per second of BevyHydro/RemusDepth-v0 with random actions (one
environment step is 10 physics steps), side by side in one run:

- the single environment (`gym.make`) and the vector environment (`gym.make_vec`, N
  sub-environments on one Rust arena, autoreset included), as they are now;
- the engine they stood on before (issue 27): one Bevy world per simulation
  (`VectorSimulator(..., engine="bevy")`), the observation and reward computed in numpy as the
  old vector environment did, without its resets (each reloaded the scenario and built a Bevy
  app: this baseline is the old path's best case).

    python python/examples/bench_vector.py [--seconds 5] [--envs 1 16 256 1024]
        [--bevy 1 16] [--integrator NAME]

Build the wheel as a user does (`pip install ./python`: the release profile) for figures to
quote; the dev-profile wheel of `python/scripts/test.sh` runs about half as fast.
"""

import argparse
import time

import gymnasium as gym
import numpy as np

import bevy_hydro
from bevy_hydro import STATE_LEN, Simulator, VectorSimulator


def rate_of(step, seconds: float, per_call: int) -> float:
    """Calls `step` for `seconds` (after one warm-up call); environment steps per second."""
    step()
    calls, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        step()
        calls += 1
    return calls * per_call / (time.perf_counter() - start)


def single(seconds: float, integrator: str) -> float:
    env = gym.make("BevyHydro/RemusDepth-v0", integrator=integrator)
    env.reset(seed=0)
    rng = np.random.default_rng(0)

    def step():
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 1).astype(np.float32))
        if term or trunc:
            env.reset()

    return rate_of(step, seconds, 1)


def vector(n: int, seconds: float, integrator: str) -> float:
    envs = gym.make_vec(
        "BevyHydro/RemusDepth-v0",
        num_envs=n,
        vectorization_mode="vector_entry_point",
        integrator=integrator,
    )
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    return rate_of(lambda: envs.step(rng.uniform(-1, 1, (n, 1)).astype(np.float32)), seconds, n)


def _observe(states, sensors, targets, high):
    """The old numpy observation and reward of RemusDepth (its per-step cost)."""
    depth = np.where(np.isfinite(sensors[:, 0]), sensors[:, 0], states[:, 2])
    obs = np.stack(
        [depth - targets, 10 * states[:, 4], 10 * states[:, 10], 10 * states[:, 8], states[:, 6] - 1.5],
        axis=1,
    )
    e = states[:, 2] - targets
    reward = -(e * e + 2.0 * states[:, 4] ** 2) / 10.0
    return np.clip(obs.astype(np.float32), -10, 10), reward, np.abs(e) > 15.0


def bevy_worlds(n: int, seconds: float, integrator: str) -> float:
    """The old engine: `n` Bevy worlds stepped in parallel (`VectorSimulator`)."""
    overrides = [] if integrator == "Midpoint" else [f"integrator={integrator}"]
    path = str(bevy_hydro.scenario_path("gym_remus_depth.ron"))
    vec = VectorSimulator(path, n, overrides, ["stern_plane"], 0, engine="bevy")
    states = np.zeros((n, STATE_LEN))
    sensors = np.zeros((n, len(vec.sensor_columns)))
    actions = np.zeros((n, 1))
    low, high = vec.low, vec.high
    targets = np.full(n, 14.0)
    rng = np.random.default_rng(0)

    def step():
        a = rng.uniform(-1, 1, (n, 1)).astype(np.float32).astype(np.float64)
        actions[:] = low + (a + 1.0) * 0.5 * (high - low)
        vec.step(actions, states, 10)
        vec.sensors_into(sensors)
        _observe(states, sensors, targets, high)

    return rate_of(step, seconds, n)


def bevy_single(seconds: float, integrator: str) -> float:
    """The old single environment's engine: one Bevy world (`Simulator`)."""
    overrides = [] if integrator == "Midpoint" else [f"integrator={integrator}"]
    path = str(bevy_hydro.scenario_path("gym_remus_depth.ron"))
    sim = Simulator(path, overrides, ["stern_plane"], engine="bevy")
    low, high = sim.low, sim.high
    rng = np.random.default_rng(0)

    def step():
        a = float(rng.uniform(-1, 1, 1).astype(np.float32)[0])
        sim.step(low + (a + 1.0) * 0.5 * (high - low), 10)
        state, sensors = sim.state(), sim.sensors()
        _observe(state[None, :], sensors[None, :], np.array([14.0]), high)

    return rate_of(step, seconds, 1)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--envs", type=int, nargs="+", default=[1, 16, 256, 1024])
    parser.add_argument("--bevy", type=int, nargs="*", default=[1, 16])
    # the engine refuses an unknown integrator itself, naming the ones it has
    parser.add_argument("--integrator", default="Midpoint")
    args = parser.parse_args()
    rows = [("arena: single env", single(args.seconds, args.integrator))]
    rows += [(f"arena: vector x{n}", vector(n, args.seconds, args.integrator)) for n in args.envs]
    rows.append(("bevy world: single", bevy_single(args.seconds, args.integrator)))
    rows += [(f"bevy worlds: vector x{n}", bevy_worlds(n, args.seconds, args.integrator)) for n in args.bevy]
    for name, rate in rows:
        print(f"{name:<26}: {rate:10.0f} env steps/s ({10 * rate:11.0f} physics steps/s)")


if __name__ == "__main__":
    main()
