"""The gymnasium environments: each passes gymnasium's own checker, is reproducible from its
seed, refuses bad actions, and the vector environment agrees with the single one."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import bevy_hydro  # noqa: F401  (registers the environments)
from bevy_hydro.envs import ENVIRONMENTS, RemusDepthEnv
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


def test_bad_actions_are_value_errors():
    env = gym.make("BevyHydro/RovStation-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3, dtype=np.float32))
    with pytest.raises(ValueError, match=r"outside \[-1, 1\]"):
        env.step(np.array([0, 0, 0, 1.5], dtype=np.float32))


def test_the_vector_environment_matches_the_single_one():
    n = 3
    vec = gym.make_vec("BevyHydro/RemusDepth-v0", num_envs=n, vectorization_mode="vector_entry_point")
    obs, _ = vec.reset(seed=10)
    singles = [gym.make("BevyHydro/RemusDepth-v0") for _ in range(n)]
    single_obs = [e.reset(seed=10 + i)[0] for i, e in enumerate(singles)]
    assert np.array_equal(obs, np.stack(single_obs))
    actions = np.array([[-0.5], [0.0], [0.5]], dtype=np.float32)
    for _ in range(10):
        obs, rewards, term, trunc, _ = vec.step(actions)
        expected = [e.step(actions[i]) for i, e in enumerate(singles)]
        assert np.array_equal(obs, np.stack([x[0] for x in expected]))
        assert np.allclose(rewards, [x[1] for x in expected], rtol=0, atol=0)
    with pytest.raises(ValueError, match=r"environment 1: .* outside \[-1, 1\]"):
        vec.step(np.array([[0.0], [1.5], [0.0]], dtype=np.float32))
    vec.close()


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
    # θ differs by ½ dt q ≈ 0.001 rad here, 0.01 in the observation's 10 θ (measured 0.0108)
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


class _NarrowPlanes(RemusDepthEnv):
    """RemusDepth whose odd episodes have stern planes of ±0.2 rad instead of ±0.5236."""

    def _randomisation(self, rng):
        narrow = rng.integers(2) == 1
        extra = ["vehicle.actuators[2].ControlSurface.range=[-0.2, 0.2]"] if narrow else []
        return super()._randomisation(rng) + extra


def test_a_reset_that_changes_a_range_rescales_the_actions(monkeypatch):
    """An episode whose overrides change a channel's range maps [-1, 1] onto that range, in
    the single environment and row by row in the vector one (before, both kept the range of
    the constructor's simulation: a policy's +1 was 0.5236 rad, refused by the narrower one)."""
    env = _NarrowPlanes()
    seen = set()
    for seed in range(6):
        _, info = env.reset(seed=seed)
        narrow = any("range" in o for o in info["overrides"])
        seen.add(narrow)
        expected = 0.2 if narrow else 0.5236
        assert env.command(np.array([1.0]))[0] == expected
        env.step(np.array([1.0], dtype=np.float32))  # within the range: no ValueError
    assert seen == {True, False}
    monkeypatch.setitem(ENVIRONMENTS, "Narrow-v0", _NarrowPlanes)
    vec = HydroVectorEnv(num_envs=6, env="Narrow-v0")
    vec.reset(seed=0)
    singles = [_NarrowPlanes() for _ in range(6)]
    for i, e in enumerate(singles):
        e.reset(seed=i)
    assert {float(h[0]) for h in vec._high} == {0.2, 0.5236}
    actions = np.ones((6, 1), dtype=np.float32)
    obs, rewards, *_ = vec.step(actions)
    expected = [e.step(actions[i]) for i, e in enumerate(singles)]
    assert np.array_equal(vec._actions[:, 0], [e._high[0] for e in singles])
    assert np.array_equal(obs, np.stack([x[0] for x in expected]))
    assert np.array_equal(rewards, [x[1] for x in expected])
    vec.close()
