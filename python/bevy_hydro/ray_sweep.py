"""Sweeps beyond one machine: a ``hydro-headless`` sweep file sharded into Ray tasks, one per
run, each running in a worker's own ``bevy_hydro`` (the wheel must be installed on every node;
see the README), gathered into the same ``results.csv`` the CLI writes.

    python -m bevy_hydro.ray_sweep assets/sweeps/remus_turning_diameter.ron --out out/ray_sweep
    python -m bevy_hydro.ray_sweep SWEEP.ron --address ray://head-node:10001

A run already in ``OUT/runs/NNNNNN/result.json`` with the same overrides is not run again, as
with the CLI. Telemetry is not kept (workers on other nodes would write it there).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ._hydro import sweep_previous, sweep_save, sweep_size, sweep_table


def _run(sweep: str, k: int) -> str:
    """One run, in a Ray worker (which imports its own bevy_hydro)."""
    from bevy_hydro._hydro import sweep_run as run

    return run(sweep, k)


def run_sweep(sweep: str | Path, out: str | Path, address: str | None = None, num_cpus: int | None = None) -> Path:
    """Runs the sweep on Ray (a local instance with ``num_cpus`` unless ``address`` names a
    cluster); returns the path of ``results.csv``."""
    import ray

    sweep, out = str(Path(sweep).resolve()), Path(out)
    n = sweep_size(sweep)
    started_here = not ray.is_initialized()
    if started_here:
        ray.init(address=address, num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
    try:
        task = ray.remote(_run)
        results: dict[int, str] = {}
        pending = {}
        for k, previous in enumerate(sweep_previous(sweep, str(out))):
            if previous is not None:
                results[k] = previous
            else:
                pending[task.remote(sweep, k)] = k
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            k = pending.pop(ready[0])
            results[k] = ray.get(ready[0])
            sweep_save(str(out), results[k])
    finally:
        if started_here:
            ray.shutdown()
    table = out / "results.csv"
    out.mkdir(parents=True, exist_ok=True)
    table.write_text(sweep_table(sweep, [results[k] for k in range(n)]))
    return table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("sweep", help="sweep file (RON)")
    parser.add_argument("--out", default="out/ray_sweep", help="output folder")
    parser.add_argument("--address", default=None, help="a Ray cluster (ray://host:10001); default: a local instance")
    parser.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local instance")
    args = parser.parse_args()
    print(run_sweep(args.sweep, args.out, args.address, args.num_cpus))


if __name__ == "__main__":
    main()
