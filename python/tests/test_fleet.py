"""A fleet from Python: every vehicle in one world, colliding through Rapier, stepped with
each vehicle's commands; the same bits as a vehicle run alone when it is far from the others,
clear errors, and a diverged vehicle leaving the others running."""

import math

import numpy as np
import pytest

from bevy_hydro import STATE_LEN, FleetSimulator, Simulator, scenario_path

FLEET = str(scenario_path("remus_fleet.ron"))
# the fleet's schedule: shaft at 25 rev/s, rudder and stern planes amidships
CRUISE = [25.0, 0.0, 0.0]
REMUS_CHANNELS = ["propeller", "rudder", "stern_plane"]


def cruise(sim):
    return np.tile(CRUISE, (len(sim), 1))


def test_the_fleet_is_one_world_and_the_head_on_pair_collides():
    sim = FleetSimulator(FLEET)
    n = len(sim)
    # the named vehicles first, then the 2 × 3 grid
    assert sim.names[:2] == ["red", "blue"] and n == 8 and "grid_1_2" in sim.names
    assert sim.channels == [REMUS_CHANNELS] * n
    assert sim.offsets == list(range(0, 3 * n + 1, 3))
    assert sim.low.shape == (3 * n,) and sim.dt == 0.01
    states = np.empty((n, STATE_LEN))
    actions = cruise(sim)
    closest, slowest = math.inf, math.inf
    for _ in range(50):  # 5 s, 0.1 s at a time
        diverged = sim.step(actions, states, 10)
        red, blue = states[0], states[1]
        closest = min(closest, math.hypot(red[0] - blue[0], red[1] - blue[1]))
        if 2.5 <= sim.time <= 4.0:
            slowest = min(slowest, red[6], blue[6])
    assert diverged == [False] * n and sim.time == pytest.approx(5.0)
    # head on, their centrelines 0.1 m apart, for a hull 0.191 m across: without the contact
    # their paths cross 2 cm apart; the contact stops them (as in hydro-headless's fleet test)
    assert closest > 0.2, f"they passed through each other: {closest} m"
    assert slowest < 0.5, f"the contact did not stop them: {slowest} m/s"
    for i in range(n):
        assert np.array_equal(sim.state(i), states[i])
    # the grid runs on north (the one-vehicle run is compared in the next test)
    assert states[sim.names.index("grid_0_0"), 0] > 5.0


def test_a_lone_member_moves_as_the_same_vehicle_run_alone():
    fleet = FleetSimulator(FLEET)
    k = fleet.names.index("grid_0_0")
    alone = Simulator(str(scenario_path("remus_straight.ron")), ["initial.position[2]=20"])
    assert alone.channels == REMUS_CHANNELS
    states = np.empty((len(fleet), STATE_LEN))
    fleet.step(cruise(fleet), states, 300)
    alone.step(np.array(CRUISE), 300)
    assert np.array_equal(states[k], alone.state())


def test_flat_and_two_dimensional_actions_give_the_same_bits_and_reset_starts_again():
    a, b = FleetSimulator(FLEET), FleetSimulator(FLEET)
    n = len(a)
    start = np.array([a.state(i) for i in range(n)])
    rng = np.random.default_rng(3)
    sa, sb = np.empty((n, STATE_LEN)), np.empty((n, STATE_LEN))
    for _ in range(20):
        actions = rng.uniform(a.low, a.high)
        a.step(actions, sa, 5)
        b.step(actions.reshape(n, 3), sb, 5)
        assert np.array_equal(sa, sb)
    assert not np.array_equal(sa, start)
    a.reset()
    assert a.time == 0.0
    assert np.array_equal(np.array([a.state(i) for i in range(n)]), start)


def test_bad_fleets_and_actions_are_clear_errors():
    sim = FleetSimulator(FLEET, [], ["rudder"])
    n = len(sim)
    assert sim.channels == [["rudder"]] * n
    states = np.empty((n, STATE_LEN))
    with pytest.raises(ValueError, match=r"expected \[8\] or \[8, 1\]"):
        sim.step(np.zeros((n, 2)), states)
    bad = np.zeros(n)
    bad[3] = np.nan
    with pytest.raises(ValueError, match=r"vehicle 3 \(`grid_0_1`\).*not a finite number"):
        sim.step(bad, states)
    with pytest.raises(ValueError, match=r"states has shape \[8, 6\]"):
        sim.step(np.zeros(n), np.empty((n, 6)))
    with pytest.raises(ValueError, match="out of range for 8 vehicles"):
        sim.state(8)
    with pytest.raises(ValueError, match=r"change the fleet's vehicles or channels \(3 vehicles, not 8\)"):
        sim.reset(["fleet.grids[0].count=[1,1]"])
    # the same counts, but other vehicles or channels in the rows and columns: refused too
    with pytest.raises(ValueError, match=r"vehicle 2 is `row_0_0`, not `grid_0_0`"):
        sim.reset(['fleet.grids[0].each.name="row"'])
    assert len(sim) == n and sim.time == 0.0
    # with every channel: the flat index names its vehicle and channel
    full = FleetSimulator(FLEET)
    actions = cruise(full).ravel()
    actions[3 * 5 + 2] = np.nan
    wrong = r"vehicle 5 \(`grid_1_0`\): action\[2\] = NaN for `stern_plane`"
    with pytest.raises(ValueError, match=wrong):
        full.step(actions, np.empty((n, STATE_LEN)))
    helm = 'fleet.vehicles[0].vehicle_overrides=["actuators[1].ControlSurface.name=\\"helm\\""]'
    renamed = r"vehicle 0 \(`red`\) controls \[\"propeller\", \"helm\", \"stern_plane\"\], not"
    with pytest.raises(ValueError, match=renamed):
        full.reset(["fleet.vehicles[0].inputs=[]", helm])
    with pytest.raises(ValueError, match="no channel `elevator`"):
        FleetSimulator(FLEET, [], ["elevator"])
    with pytest.raises(ValueError, match="one vehicle.*Simulator"):
        FleetSimulator(str(scenario_path("remus_turn_10.ron")))
    with pytest.raises(ValueError, match="starts inside vehicle"):
        FleetSimulator(FLEET, ["fleet.vehicles[1].initial.position=[0.0,45.0,30.0]"])


def test_a_diverged_vehicle_leaves_and_the_others_go_on():
    # blue starts spinning at 60 rad/s, past the scenario's 50 rad/s limit
    sim = FleetSimulator(FLEET, ["fleet.vehicles[1].initial.velocity[3]=60"])
    n = len(sim)
    states = np.empty((n, STATE_LEN))
    diverged = sim.step(cruise(sim), states, 100)
    assert diverged == [False, True] + [False] * (n - 2)
    assert "blue" in sim.diverged[1] and sim.diverged[0] is None
    assert np.isnan(states[1]).all() and np.isfinite(np.delete(states, 1, axis=0)).all()
    # it stays out, the others keep going (red heads east)
    before = states[0, 1]
    assert sim.step(cruise(sim), states, 10)[1]
    assert states[0, 1] > before


def test_the_fleet_flies_in_the_arena_with_bevys_bits():
    # the arena core by default (one basin: red and blue collide there), the same bits as
    # the fleet's Bevy world, contacts included; a DVL in a fleet stays in Bevy
    arena, bevy = FleetSimulator(FLEET), FleetSimulator(FLEET, engine="bevy")
    assert (arena.engine, bevy.engine) == ("arena", "bevy")
    n = len(arena)
    sa, sb = np.empty((n, STATE_LEN)), np.empty((n, STATE_LEN))
    rng = np.random.default_rng(5)
    for k in range(50):  # 5 s: the collision at about 3 s
        actions = np.tile(CRUISE, (n, 1))
        actions[:, 1] = rng.uniform(-0.1, 0.1, n)
        assert arena.step(actions, sa, 10) == bevy.step(actions, sb, 10)
        assert np.array_equal(sa, sb), k
    dvl = 'sensors={"dvl":{"position":[0.3,0.0,0.05],"max_altitude":30.0}}'
    assert FleetSimulator(FLEET, [dvl]).engine == "bevy"
    with pytest.raises(ValueError, match="`sensors.dvl`"):
        FleetSimulator(FLEET, [dvl], engine="arena")
