"""The Rust engine from Python: the same physics as hydro-headless, clear errors, parallel
vector stepping that gives the same states as one at a time."""

import numpy as np
import pytest

import bevy_hydro
from bevy_hydro import DivergedError, Simulator, VectorSimulator, scenario_path

TURN = str(scenario_path("remus_turn_10.ron"))


def test_a_scenario_steps_from_python_as_the_runner_steps_it():
    sim = Simulator(TURN)
    assert sim.channels == ["propeller", "rudder", "stern_plane"]
    assert sim.dt == 0.01
    start = sim.state()
    assert start.shape == (bevy_hydro.STATE_LEN,)
    # the schedule's commands: shaft at 25 rev/s, rudder +10 deg
    sim.step(np.array([25.0, 0.17453292519943295, 0.0]), 1000)
    s = sim.state()
    assert sim.time == pytest.approx(10.0)
    # turning to port (r < 0), slowed by the turn (0.79 m/s at 10 s in hydro-headless)
    assert s[11] < -0.05 and 0.5 < s[6] < 1.5
    # the same commands give the same bits
    again = Simulator(TURN)
    again.step(np.array([25.0, 0.17453292519943295, 0.0]), 1000)
    assert np.array_equal(again.state(), s)
    sim.reset()
    assert np.array_equal(sim.state(), start) and sim.time == 0.0


def test_controlled_channels_and_bad_actions_are_clear_errors():
    sim = Simulator(TURN, [], ["rudder"])
    assert sim.channels == ["rudder"]
    assert np.allclose(sim.low, [-0.5236]) and np.allclose(sim.high, [0.5236])
    with pytest.raises(ValueError, match="1 channels"):
        sim.step(np.array([0.1, 0.2]))
    with pytest.raises(ValueError, match="not a finite number"):
        sim.step(np.array([np.nan]))
    with pytest.raises(ValueError, match="not a finite number"):
        sim.step(np.array([np.inf]))
    with pytest.raises(ValueError, match="no channel `elevator`"):
        Simulator(TURN, [], ["elevator"])
    with pytest.raises(ValueError, match="buoyancy"):
        Simulator(TURN, ["vehicle.buoyancy.force=-1"])
    with pytest.raises(ValueError, match="no_such.ron|No such file"):
        Simulator("no_such.ron")


def test_a_divergence_raises_until_reset():
    sim = Simulator(TURN, ["divergence.max_speed=0.5"])
    with pytest.raises(DivergedError, match="exceeds the limit"):
        sim.step(np.array([25.0, 0.0, 0.0]))
    assert sim.diverged is not None
    with pytest.raises(DivergedError, match="reset"):
        sim.step(np.array([25.0, 0.0, 0.0]))
    sim.reset(["divergence.max_speed=50"])
    sim.step(np.array([25.0, 0.0, 0.0]))
    assert sim.diverged is None


def test_the_vector_steps_each_simulation_as_one_alone_would():
    n = 4
    vec = VectorSimulator(TURN, n, [], ["rudder"], 2)
    assert len(vec) == n
    actions = np.linspace(-0.4, 0.4, n).reshape(n, 1)
    states = np.zeros((n, bevy_hydro.STATE_LEN))
    for _ in range(5):
        diverged = vec.step(actions, states, 20)
    assert diverged == [False] * n
    for i in range(n):
        one = Simulator(TURN, [], ["rudder"])
        for _ in range(5):
            one.step(actions[i], 20)
        assert np.array_equal(one.state(), states[i]), i
        assert np.array_equal(vec.state(i), states[i])
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros((n, 2)), states)
    with pytest.raises(ValueError, match="simulation 2"):
        bad = actions.copy()
        bad[2, 0] = np.nan
        vec.step(bad, states)
    with pytest.raises(ValueError, match="out of range"):
        vec.reset(n)


def test_a_command_past_its_range_is_clamped_as_in_every_front_end():
    # the one rule: the actuators clamp a command to its channel's range (Rust, Bevy, the
    # runner and Python alike); 2 rad of rudder flies as the rudder's limit, 0.5236 rad
    over, at_limit = Simulator(TURN, [], ["rudder"]), Simulator(TURN, [], ["rudder"])
    over.step(np.array([2.0]), 200)
    at_limit.step(np.array([at_limit.high[0]]), 200)
    assert np.array_equal(over.state(), at_limit.state())
    within = Simulator(TURN, [], ["rudder"])
    within.step(np.array([0.1]), 200)
    assert not np.array_equal(within.state(), at_limit.state())


def test_reset_controls_the_same_channels_where_an_override_moves_them(tmp_path):
    # the propeller listed last: rudder and propeller at other places among the channels
    vehicles = scenario_path("remus_turn_10.ron").parent.parent / "vehicles"
    text = (vehicles / "remus100.ron").read_text()
    start = text.index("        Thruster(")
    end = text.index("        ),\n", start) + len("        ),\n")
    planes = text.index("\n", text.index('ControlSurface(name: "stern_plane"')) + 1
    moved = text[:start] + text[end:planes] + text[start:end] + text[planes:]
    (tmp_path / "reordered.ron").write_text(moved)
    reordered = f'vehicle="{tmp_path / "reordered.ron"}"'
    wanted = ["rudder", "propeller"]
    sim = Simulator(TURN, [], wanted)
    sim.reset([reordered])
    fresh = Simulator(TURN, [reordered], wanted)
    assert sim.channels == fresh.channels == wanted
    assert np.array_equal(sim.low, fresh.low) and np.array_equal(sim.high, fresh.high)
    # every channel (no `controlled`): the same names, in the constructor's order
    every = Simulator(TURN)
    names = every.channels
    every.reset([reordered])
    assert every.channels == names
    for k in range(3):
        action = np.array([0.1 * k, 25.0])
        sim.step(action, 50)
        fresh.step(action, 50)
    assert np.array_equal(sim.state(), fresh.state())


def test_a_scenario_the_arena_serves_flies_there_with_bevys_bits():
    # sensors with noise (the DVL locked on the seabed) and the depth autopilot: the arena
    # core by default, the same bits as a Bevy world; on the seabed too, its contacts the
    # arena's
    for file, overrides, steps in [
        ("remus_sensor_suite.ron", [], 80),
        ("remus_on_seabed.ron", ["initial.velocity=[1.0,0.0,0.3,0.0,0.0,0.2]"], 20),
    ]:
        path = str(scenario_path(file))
        arena = Simulator(path, overrides, ["rudder"])
        bevy = Simulator(path, overrides, ["rudder"], engine="bevy")
        assert (arena.engine, bevy.engine) == ("arena", "bevy")
        for k in range(steps):
            action = np.array([0.05 * (k % 3 - 1)])
            arena.step(action, 10)
            bevy.step(action, 10)
            assert np.array_equal(arena.state(), bevy.state()), (file, k)
            assert np.array_equal(arena.sensors(), bevy.sensors(), equal_nan=True), (file, k)
        assert arena.time == bevy.time
    with pytest.raises(ValueError, match="engine `gpu`"):
        Simulator(path, engine="gpu")
    vec = VectorSimulator(TURN, 2, [], ["rudder"])
    assert vec.engine == "arena"


def test_a_divergence_reads_the_same_in_both_engines():
    messages = []
    for engine in ("arena", "bevy"):
        sim = Simulator(TURN, ["divergence.max_speed=0.5"], engine=engine)
        with pytest.raises(DivergedError):
            sim.step(np.array([25.0, 0.0, 0.0]))
        messages.append(sim.diverged)
        assert np.isnan(sim.state()).all()
    assert messages[0] == messages[1], messages
