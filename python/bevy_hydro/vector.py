"""A gymnasium vector environment whose N simulations step inside Rust, in parallel on every
core with the GIL released (``VectorSimulator``); observations, rewards and resets are the
single environment's, per simulation.

    envs = gym.make_vec("BevyHydro/RemusDepth-v0", num_envs=8, vectorization_mode="vector_entry_point")

An environment class with ``observe_batch`` and ``reward_batch`` (``RemusDepth-v0``) has its
observations and rewards computed for all simulations at once in numpy; the others call each
environment's own. Autoreset is gymnasium's next-step mode: the step after an episode ends returns the new
episode's first observation with reward 0.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import scenario_path
from ._hydro import STATE_LEN, VectorSimulator
from .envs import DIVERGED_REWARD, ENVIRONMENTS, HydroEnv, integrator_overrides


class _View:
    """What an environment sees of its simulation inside the vector: its row of the states
    and its sensors; resets go to the vector."""

    def __init__(self, vec: VectorSimulator, index: int, states: np.ndarray):
        self.vec, self.index, self.states = vec, index, states

    def state(self) -> np.ndarray:
        return self.states[self.index].copy()

    def sensors(self) -> np.ndarray:
        return self.vec.sensors(self.index)

    def reset(self, overrides: list[str]) -> None:
        self.vec.reset(self.index, overrides)
        self.states[self.index] = self.vec.state(self.index)

    @property
    def low(self) -> np.ndarray:
        return self.vec.limits(self.index)[0]

    @property
    def high(self) -> np.ndarray:
        return self.vec.limits(self.index)[1]


class HydroVectorEnv(VectorEnv):
    """``num_envs`` copies of a ``BevyHydro`` environment (default ``RemusDepth-v0``)."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 4,
        env: str = "RemusDepth-v0",
        randomize: bool = True,
        threads: int = 0,
        max_episode_steps: int | None = None,
        integrator: str = "Midpoint",
    ):
        cls: type[HydroEnv] = ENVIRONMENTS[env]
        self.num_envs = num_envs
        self.max_episode_steps = max_episode_steps or cls.max_steps
        self.vec = VectorSimulator(
            str(scenario_path(cls.scenario)),
            num_envs,
            integrator_overrides(integrator),
            cls.channels,
            threads,
        )
        self.states = np.zeros((num_envs, STATE_LEN))
        self._sensors = np.zeros((num_envs, len(self.vec.sensor_columns)))
        self._actions = np.zeros((num_envs, len(cls.channels)))
        self.envs = []
        for i in range(num_envs):
            e = cls.__new__(cls)
            e.randomize = randomize
            e.sim = _View(self.vec, i, self.states)
            e._take_ranges()
            e.action_space = spaces.Box(-1.0, 1.0, shape=(len(cls.channels),), dtype=np.float32)
            e._steps = 0
            self.envs.append(e)
        self._low = np.stack([e._low for e in self.envs])
        self._high = np.stack([e._high for e in self.envs])
        self.single_action_space = self.envs[0].action_space
        self.single_observation_space = cls.observation_space
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self._done = np.zeros(num_envs, dtype=bool)

    def _reset_one(self, i: int, seed: int | None) -> np.ndarray:
        obs, _ = self.envs[i].reset(seed=seed)
        self._low[i], self._high[i] = self.envs[i]._low, self.envs[i]._high
        return obs

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        seeds = [None] * self.num_envs if seed is None else [seed + i for i in range(self.num_envs)]
        obs = np.stack([self._reset_one(i, seeds[i]) for i in range(self.num_envs)])
        self._done[:] = False
        return obs, {}

    def step(self, actions):
        actions = np.asarray(actions, dtype=np.float64)
        if actions.shape != self.action_space.shape:
            raise ValueError(f"actions of shape {actions.shape}; expected {self.action_space.shape}")
        if not (np.all(np.isfinite(actions)) and np.all(np.abs(actions) <= 1.0 + 1e-6)):
            bad = int(np.argmax(~(np.isfinite(actions).all(axis=1) & (np.abs(actions) <= 1.0 + 1e-6).all(axis=1))))
            raise ValueError(f"environment {bad}: action {actions[bad].tolist()} is outside [-1, 1]")
        # HydroEnv.command for every row at once (the same arithmetic, the same bits), each row
        # with its simulation's ranges (a reset's overrides may change them)
        low, high = self._low, self._high
        self._actions[:] = low + (np.clip(actions, -1.0, 1.0) + 1.0) * 0.5 * (high - low)
        cls = type(self.envs[0])
        diverged = self.vec.step(self._actions, self.states, cls.frame_skip)
        batched = hasattr(cls, "observe_batch")
        if batched:
            self.vec.sensors_into(self._sensors)
            all_obs = cls.observe_batch(self.envs, self.states, self._sensors)
            all_rewards, all_terminated = cls.reward_batch(self.envs, self.states, self._actions)
        obs, rewards = [], np.zeros(self.num_envs)
        terminated = np.zeros(self.num_envs, dtype=bool)
        truncated = np.zeros(self.num_envs, dtype=bool)
        for i, e in enumerate(self.envs):
            if self._done[i]:
                obs.append(self._reset_one(i, None))
                self._done[i] = False
                continue
            e._steps += 1
            if diverged[i]:
                obs.append(np.zeros(cls.observation_space.shape, dtype=np.float32))
                rewards[i], terminated[i] = DIVERGED_REWARD, True
            else:
                if batched:
                    rewards[i], terminated[i] = all_rewards[i], all_terminated[i]
                    obs.append(all_obs[i])
                else:
                    state = self.states[i].copy()
                    rewards[i], terminated[i] = e._reward(state, self._actions[i])
                    obs.append(e._observe(state))
                truncated[i] = not terminated[i] and e._steps >= self.max_episode_steps
            self._done[i] = terminated[i] or truncated[i]
        return np.stack(obs), rewards, terminated, truncated, {}
