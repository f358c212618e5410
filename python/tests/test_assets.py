"""The wheel carries the scenario, vehicle and sweep files: it works once its clone is gone."""

from pathlib import Path

import numpy as np

from bevy_hydro import Simulator, build_assets_dir, carried_assets_dir


def _files(root: Path) -> dict:
    return {str(p.relative_to(root)): p.read_bytes() for p in root.rglob("*") if p.is_file()}


def test_the_carried_assets_are_the_repositorys_byte_for_byte(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    carried = carried_assets_dir()
    assert carried.is_relative_to(tmp_path)
    assert _files(carried) == _files(Path(build_assets_dir()))
    # written once: a second call finds the same folder
    assert carried_assets_dir() == carried


def test_a_scenario_from_the_carried_copy_flies_as_from_the_clone(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    states = []
    for root in (carried_assets_dir(), Path(build_assets_dir())):
        sim = Simulator(str(root / "scenarios" / "remus_turn_10.ron"), [], ["rudder"])
        sim.step(np.array([0.17]), 50)
        states.append(sim.state())
    assert np.array_equal(states[0], states[1])
