"""Vehicle-steps per second of N REMUS in one body of water (`FleetSimulator`: a grid of
`remus_fleet.ron`, its head-on pair colliding) in the arena core (one basin, the default) and in
one Bevy world (`engine="bevy"`, the per-body steps on every core), against N separate
simulations (`VectorSimulator` of `remus_turn_10.ron`, each an arena of one), all stepped 10
physics steps per call with the GIL released, side by side in one run.

    python python/examples/bench_fleet.py [--seconds 5] [--vehicles 16 64 256]
"""

import argparse
import math
import time

import numpy as np

from bevy_hydro import STATE_LEN, FleetSimulator, VectorSimulator, scenario_path

CRUISE = [25.0, 0.0, 0.0]


def grid(n: int) -> list:
    """Overrides making the fleet's grid hold n - 2 vehicles (the fleet has two more)."""
    rows = max(1, math.isqrt(n - 2))
    cols = max(1, (n - 2) // rows)
    return [f"fleet.grids[0].count=[{rows},{cols}]", "fleet.grids[0].spacing=[10.0,5.0]"]


def rate(step, vehicles: int, seconds: float) -> float:
    calls, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        step()
        calls += 1
    return 10 * calls * vehicles / (time.perf_counter() - start)


def fleet(n: int, seconds: float, engine: str) -> tuple:
    sim = FleetSimulator(str(scenario_path("remus_fleet.ron")), grid(n), engine=engine)
    assert sim.engine == engine
    actions = np.tile(CRUISE, (len(sim), 1))
    states = np.empty((len(sim), STATE_LEN))
    return len(sim), rate(lambda: sim.step(actions, states, 10), len(sim), seconds)


def worlds(n: int, seconds: float) -> float:
    sim = VectorSimulator(str(scenario_path("remus_turn_10.ron")), n)
    actions = np.tile(CRUISE, (n, 1))
    states = np.empty((n, STATE_LEN))
    return rate(lambda: sim.step(actions, states, 10), n, seconds)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--vehicles", type=int, nargs="+", default=[16, 64, 256])
    args = parser.parse_args()
    for n in args.vehicles:
        count, basin = fleet(n, args.seconds, "arena")
        _, world = fleet(n, args.seconds, "bevy")
        separate = worlds(count, args.seconds)
        print(
            f"{count:5} REMUS, vehicle-steps/s: one basin {basin:10.0f}, "
            f"one Bevy world {world:10.0f}, {count} simulations {separate:10.0f}"
        )


if __name__ == "__main__":
    main()
