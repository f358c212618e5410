"""The gymnasium environments: each passes gymnasium's own checker, is reproducible from its
seed, draws every quantity it lists, refuses bad input with clear exceptions, and the vector
environment (one arena in Rust) agrees with the single one in each autoreset mode."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode

import bevy_hydro
from bevy_hydro.envs import DIVERGED_REWARD, ENVIRONMENTS
from bevy_hydro.vector import HydroVectorEnv

IDS = [f"BevyHydro/{name}" for name in ENVIRONMENTS]


@pytest.mark.parametrize("env_id", IDS)
def test_each_environment_passes_the_gymnasium_checker(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize("env_id", IDS)
def test_an_episode_repeats_from_its_seed(env_id):
    def rollout(seed):
        env = gym.make(env_id)
        obs, info = env.reset(seed=seed)
        out = [obs]
        rng = np.random.default_rng(0)
        for _ in range(20):
            obs, reward, terminated, truncated, _ = env.step(
                rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
            )
            out.append(np.append(obs, reward))
            if terminated or truncated:
                break
        return info["overrides"], np.concatenate(out)

    a, b, c = rollout(3), rollout(3), rollout(4)
    assert a[0] == b[0] and np.array_equal(a[1], b[1])
    assert a[0] != c[0]


@pytest.mark.parametrize("env_id", IDS)
def test_each_episode_draws_mass_buoyancy_a_coefficient_and_the_current(env_id):
    env = gym.make(env_id)
    draws = [env.reset(seed=s)[1]["overrides"] for s in range(5)]
    paths = [[o.split("=")[0] for o in d] for d in draws]
    assert paths[0][0] == "vehicle.rigid_body.mass"
    assert paths[0][1] == "vehicle.buoyancy.force"
    assert paths[0][2].startswith("vehicle.hydrodynamics.")
    assert paths[0][3] == "environment.current"
    assert all(p == paths[0] for p in paths)
    # each draw differs from seed to seed
    for k in range(4):
        assert len({d[k] for d in draws}) == 5, [d[k] for d in draws]
    # without randomisation: the scenario's vehicle and water
    plain = gym.make(env_id, randomize=False)
    assert plain.reset(seed=0)[1]["overrides"] == [plain.unwrapped.core.episode_overrides(0)[-1]]


def test_bad_actions_are_clear_exceptions():
    env = gym.make("BevyHydro/RovStation-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \[3\]; expected \[1, 4\]"):
        env.step(np.zeros(3, dtype=np.float32))
    with pytest.raises(ValueError, match=r"action\[3\] = 1.5 is outside \[-1, 1\]"):
        env.step(np.array([0, 0, 0, 1.5], dtype=np.float32))
    with pytest.raises(ValueError, match=r"= NaN is outside"):
        env.step(np.array([0, np.nan, 0, 0], dtype=np.float32))
    with pytest.raises(TypeError, match="dtype int64.*float32 or float64"):
        env.step(np.zeros(4, dtype=np.int64))
    with pytest.raises(TypeError, match="numpy array"):
        env.unwrapped.core.step("full ahead")
    # the environment goes on after each refusal
    env.step(np.zeros(4, dtype=np.float32))


def test_too_many_environments_are_refused_before_allocating():
    with pytest.raises(ValueError, match=r"1099511627776 environments need about .* GB"):
        HydroVectorEnv(num_envs=2**40)
    with pytest.raises(ValueError, match="at least 1"):
        HydroVectorEnv(num_envs=0)
    with pytest.raises(ValueError, match="no environment 'RemusDepth-v9'"):
        HydroVectorEnv(num_envs=2, env="RemusDepth-v9")


@pytest.mark.parametrize("env_id", IDS)
def test_the_vector_environment_matches_the_single_one(env_id):
    n = 3
    vec = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
    obs, _ = vec.reset(seed=10)
    singles = [gym.make(env_id) for _ in range(n)]
    single_obs = [e.reset(seed=10 + i)[0] for i, e in enumerate(singles)]
    assert np.array_equal(obs, np.stack(single_obs))
    rng = np.random.default_rng(1)
    for _ in range(30):
        actions = rng.uniform(-1, 1, vec.action_space.shape).astype(np.float32)
        obs, rewards, term, trunc, _ = vec.step(actions)
        expected = [e.step(actions[i]) for i, e in enumerate(singles)]
        assert np.array_equal(obs, np.stack([x[0] for x in expected]))
        assert np.array_equal(rewards, [x[1] for x in expected])
        assert np.array_equal(term, [x[2] for x in expected])
    bad = np.zeros(vec.action_space.shape, dtype=np.float32)
    bad[1, 0] = 1.5
    with pytest.raises(ValueError, match=r"environment 1: .* outside \[-1, 1\]"):
        vec.step(bad)
    vec.close()


def test_autoreset_in_each_mode():
    """An episode truncated at 5 steps: NEXT_STEP returns the next episode's first observation
    one step later with reward 0; SAME_STEP returns it at once, the last one in
    info["final_obs"]; DISABLED goes on until reset with a mask."""

    def make(mode):
        v = HydroVectorEnv(num_envs=2, max_episode_steps=5, autoreset_mode=mode)
        v.reset(seed=0)
        return v

    a = np.zeros((2, 1), dtype=np.float32)
    nxt, same, off = (make(m) for m in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP, AutoresetMode.DISABLED))
    for _ in range(4):
        for v in (nxt, same, off):
            v.step(a)
    o_next, r_next, _, trunc_next, info_next = nxt.step(a)
    o_same, _, _, trunc_same, info_same = same.step(a)
    o_off, _, _, trunc_off, _ = off.step(a)
    assert trunc_next.all() and trunc_same.all() and trunc_off.all()
    assert "final_obs" not in info_next
    assert info_same["_final_obs"].all()
    assert np.array_equal(np.stack(info_same["final_obs"]), o_next)
    first, r, term, trunc, _ = nxt.step(a)
    assert np.array_equal(first, o_same) and not r.any() and not (term | trunc).any()
    off.step(a)
    assert off.core.episode_steps(0) == 6
    again, _ = off.reset(options={"reset_mask": np.array([True, False])})
    assert np.array_equal(again[0], o_same[0]) and off.core.episode_steps(1) == 6
    for v in (nxt, same, off):
        v.close()


def test_one_evaluation_per_step_is_a_keyword():
    """``integrator="SemiImplicitEuler"`` steps the physics by it, in the single environment and
    in the vector one alike: close to the midpoint rule's episode, not the same bits; an
    unknown integrator is a ValueError naming the choices."""

    def rollout(env):
        obs, _ = env.reset(seed=5)
        out = [obs]
        for _ in range(20):
            out.append(env.step(np.array([0.3], dtype=np.float32))[0])
        return np.stack(out)

    midpoint = rollout(gym.make("BevyHydro/RemusDepth-v0"))
    euler = rollout(gym.make("BevyHydro/RemusDepth-v0", integrator="SemiImplicitEuler"))
    assert not np.array_equal(midpoint, euler)
    # first order: semi-implicit Euler's pose leads the midpoint rule's by about half a step
    # (from rest under a constant q̇, θ after n steps is q̇ dt² n(n + 1)/2, not q̇ dt² n²/2), so
    # θ differs by ½ dt q ≈ 0.001 rad here, 0.01 in the observation's 10 θ
    assert np.allclose(midpoint, euler, rtol=0, atol=0.02), np.abs(midpoint - euler).max()
    vec = gym.make_vec(
        "BevyHydro/RemusDepth-v0",
        num_envs=1,
        vectorization_mode="vector_entry_point",
        integrator="SemiImplicitEuler",
    )
    obs, _ = vec.reset(seed=5)
    out = [obs[0]]
    for _ in range(20):
        out.append(vec.step(np.array([[0.3]], dtype=np.float32))[0][0])
    assert np.array_equal(np.stack(out), euler)
    vec.close()
    choices = "unknown variant `Rk45`, expected one of `Midpoint`, `SemiImplicitEuler`, `Rk4`"
    with pytest.raises(ValueError, match=choices):
        gym.make("BevyHydro/RemusDepth-v0", integrator="Rk45")


def test_overrides_at_a_reset_rescale_the_actions_or_are_refused():
    """Overrides given at a reset hold for every episode after it: stern planes of ±0.2 rad
    map [-1, 1] onto ±0.2 in the single environment and each row of the vector one; overrides
    that take away the channel the task commands are a ValueError, and nothing changes."""
    narrow = ["vehicle.actuators[2].ControlSurface.range=[-0.2, 0.2]"]
    env = gym.make("BevyHydro/RemusDepth-v0").unwrapped
    assert env.command(np.array([1.0]))[0] == 0.5236
    env.reset(seed=0, options={"overrides": narrow})
    assert env.command(np.array([1.0]))[0] == 0.2
    vec = HydroVectorEnv(num_envs=3)
    vec.reset(seed=0, options={"overrides": narrow})
    assert [float(vec.limits(i)[1][0]) for i in range(3)] == [0.2] * 3
    with pytest.raises(ValueError, match="do not fit this environment"):
        vec.reset(seed=0, options={"overrides": ["vehicle.actuators=[]"]})
    assert float(vec.limits(0)[1][0]) == 0.2
    vec.step(np.ones((3, 1), dtype=np.float32))
    vec.close()


def test_a_diverged_episode_terminates_with_the_large_negative_reward():
    core = bevy_hydro.TaskEnvs(
        "RemusDepth-v0",
        str(bevy_hydro.scenario_path("gym_remus_depth.ron")),
        2,
        overrides=["divergence.max_speed=1.0"],
    )
    obs, rewards, terminated, _, _ = core.step(np.zeros((2, 1), dtype=np.float32))
    assert (rewards == DIVERGED_REWARD).all() and terminated.all() and not obs.any()
    assert "speed" in core.diverged(0)


@pytest.mark.parametrize("env_id", IDS)
def test_an_episodes_draw_flies_the_same_in_a_simulator(env_id):
    """info["overrides"] is the episode's whole draw: a Simulator of the task's scenario with
    them (the arena by default, and a Bevy world alike) flies it to the bit."""
    env = gym.make(env_id).unwrapped
    _, info = env.reset(seed=7)
    cls = ENVIRONMENTS[env_id.split("/")[1]]
    path = str(bevy_hydro.scenario_path(cls.scenario))
    sims = [
        bevy_hydro.Simulator(path, info["overrides"], cls.channels, engine=engine)
        for engine in ("arena", "bevy")
    ]
    rng = np.random.default_rng(3)
    for _ in range(15):
        action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        command = env.command(action)
        env.step(action)
        for sim in sims:
            sim.step(command, cls.frame_skip)
            assert np.array_equal(sim.state(), env.state())


def test_a_reset_mask_keeps_the_others_observations():
    vec = HydroVectorEnv(num_envs=3, env="RovStation-v0", autoreset_mode=AutoresetMode.DISABLED)
    vec.reset(seed=0)
    for _ in range(3):
        obs, *_ = vec.step(np.full((3, 4), 0.2, dtype=np.float32))
    again, _ = vec.reset(options={"reset_mask": np.array([False, True, False])})
    assert np.array_equal(again[[0, 2]], obs[[0, 2]]) and not np.array_equal(again[1], obs[1])
    with pytest.raises(ValueError, match="mask of 2 values for 3"):
        vec.reset(options={"reset_mask": np.array([True, False])})
    with pytest.raises(ValueError, match="reset them all"):
        vec.reset(options={"reset_mask": np.ones(3, dtype=bool), "overrides": ["dt=0.02"]})
