"""Learning smoke test (numpy only): the cross-entropy method's linear policy holds depth
better than the zero action on episodes it has not trained on."""

import gymnasium as gym
import numpy as np

import bevy_hydro  # noqa: F401
from bevy_hydro.cem import cross_entropy, linear_policy, mean_return


def test_a_linear_policy_learned_by_cem_beats_the_zero_action():
    env = gym.make("BevyHydro/RemusDepth-v0", max_episode_steps=100)
    params, history = cross_entropy(env, iterations=5, population=12, elite=3, seeds=(0, 1))
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    learned = linear_policy(params, obs_dim, act_dim)
    zero = lambda obs: np.zeros(act_dim, dtype=np.float32)  # noqa: E731
    unseen = (100, 101, 102)
    r_learned, r_zero = mean_return(env, learned, unseen), mean_return(env, zero, unseen)
    print(f"CEM best per iteration {history}; unseen seeds: learned {r_learned:.2f}, zero {r_zero:.2f}")
    assert r_learned > r_zero + 0.25 * abs(r_zero), (r_learned, r_zero)
