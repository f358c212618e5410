"""A sweep sharded into Ray tasks on a local instance gives the table the runs give one by one,
and a second call reuses the results already written."""

from pathlib import Path

import pytest

from bevy_hydro import _hydro, assets_dir

ray = pytest.importorskip("ray")


def test_a_sweep_on_local_ray_gives_the_table_of_the_runs(tmp_path: Path):
    from bevy_hydro.ray_sweep import run_sweep

    scenario = assets_dir() / "scenarios" / "remus_turn_depth_held.ron"
    sweep = tmp_path / "sweep.ron"
    sweep.write_text(
        f'Sweep(scenario: "{scenario}", set: ["duration=5"], axes: [\n'
        '    (path: "inputs[0].commands.rudder", values: List([0.1, 0.2, 0.3])),\n'
        "])\n"
    )
    table = run_sweep(sweep, tmp_path / "out", num_cpus=2)
    text = table.read_text()
    one_by_one = _hydro.sweep_table(str(sweep), [_hydro.sweep_run(str(sweep), k) for k in range(3)])
    assert text == one_by_one
    assert text.startswith("run,inputs[0].commands.rudder,status,reason,")
    assert text.count(",ok,") == 3
    # resumed: every result is there, so no task runs (no Ray needed)
    (tmp_path / "out" / "results.csv").unlink()
    again = run_sweep(sweep, tmp_path / "out", num_cpus=2)
    assert again.read_text() == text
