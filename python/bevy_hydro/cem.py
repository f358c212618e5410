"""A numpy-only learner: the cross-entropy method over a linear policy a = tanh(W o + b)
(Rubinstein 1999; Szita & Lorincz 2006 for control). Small and dependency-free, so that CI can
show learning without torch; ``examples/train_ppo.py`` trains with Stable-Baselines3's PPO.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np


def linear_policy(params: np.ndarray, obs_dim: int, act_dim: int):
    """The policy of a flat parameter vector: W (act x obs) then b (act)."""
    w = params[: act_dim * obs_dim].reshape(act_dim, obs_dim)
    b = params[act_dim * obs_dim :]
    return lambda obs: np.tanh(w @ obs + b).astype(np.float32)


def episode_return(env: gym.Env, policy, seed: int) -> float:
    """The undiscounted return of one episode from ``seed``."""
    obs, _ = env.reset(seed=seed)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, _ = env.step(policy(obs))
        total += reward
        done = terminated or truncated
    return total


def mean_return(env: gym.Env, policy, seeds) -> float:
    """The mean return over episodes from ``seeds``."""
    return float(np.mean([episode_return(env, policy, s) for s in seeds]))


def cross_entropy(
    env: gym.Env,
    iterations: int = 6,
    population: int = 16,
    elite: int = 4,
    seeds=(0, 1),
    init_std: float = 1.0,
    rng_seed: int = 0,
) -> tuple[np.ndarray, list[float]]:
    """Trains a linear policy; returns its parameters and the best mean return per iteration."""
    obs_dim = env.observation_space.shape[0]
    act_dim = env.action_space.shape[0]
    n = act_dim * (obs_dim + 1)
    rng = np.random.default_rng(rng_seed)
    mean, std = np.zeros(n), np.full(n, init_std)
    history = []
    for _ in range(iterations):
        candidates = mean + std * rng.standard_normal((population, n))
        scores = np.array(
            [mean_return(env, linear_policy(c, obs_dim, act_dim), seeds) for c in candidates]
        )
        best = candidates[np.argsort(scores)[-elite:]]
        mean, std = best.mean(axis=0), best.std(axis=0) + 0.05
        history.append(float(scores.max()))
    return mean, history
