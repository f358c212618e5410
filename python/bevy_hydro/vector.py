"""Gymnasium vector environments whose sub-environments step together in one Rust arena (no
Bevy world; ``TaskEnvs``): actions in, observations, rewards, ends and autoreset computed in
Rust in parallel on every core with the GIL released, the state arrays kept there.

    envs = gym.make_vec("BevyHydro/RemusDepth-v0", num_envs=1024, vectorization_mode="vector_entry_point")

Sub-environment ``i`` is seeded ``seed + i`` by ``reset(seed=seed)`` and flies as the single
environment seeded so would (tested). Autoreset follows gymnasium 1.x's ``autoreset_mode``:
``NEXT_STEP`` (the default: the step after an episode ends returns the new episode's first
observation with reward 0 and ignores that sub-environment's action), ``SAME_STEP`` (the step
that ends it returns the new episode's first observation, the last one in
``info["final_obs"]``) or ``DISABLED`` (``reset(options={"reset_mask": mask})`` restarts the
ones the mask selects).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .envs import ENVIRONMENTS, HydroEnv, task_envs


def _mode_name(mode: AutoresetMode | str) -> str:
    return mode.value if isinstance(mode, AutoresetMode) else str(mode)


class HydroVectorEnv(VectorEnv):
    """``num_envs`` sub-environments of a ``BevyHydro`` task (``env``, default
    ``RemusDepth-v0``) on one arena."""

    env_id = "RemusDepth-v0"

    def __init__(
        self,
        num_envs: int = 4,
        env: str | None = None,
        randomize: bool = True,
        threads: int = 0,
        max_episode_steps: int | None = None,
        integrator: str = "Midpoint",
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
    ):
        env_id = env or self.env_id
        if env_id not in ENVIRONMENTS:
            raise ValueError(f"no environment {env_id!r}; there are {', '.join(ENVIRONMENTS)}")
        cls: type[HydroEnv] = ENVIRONMENTS[env_id]
        mode = AutoresetMode(_mode_name(autoreset_mode))
        self.metadata = {"autoreset_mode": mode}
        self.num_envs = num_envs
        self.core = task_envs(
            env_id, num_envs, randomize, integrator, mode.value, threads, max_episode_steps
        )
        self.max_episode_steps = self.core.max_steps
        width = len(self.core.channels)
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(width,), dtype=np.float32)
        self.single_observation_space = cls.observation_space
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.observation_space = batch_space(self.single_observation_space, num_envs)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        options = options or {}
        mask = options.get("reset_mask")
        if mask is not None:
            mask = np.asarray(mask, dtype=bool)
        obs = self.core.reset(seed=seed, mask=mask, overrides=options.get("overrides"))
        return obs, {}

    def step(self, actions):
        obs, rewards, terminated, truncated, final = self.core.step(np.asarray(actions))
        infos = {}
        if final is not None and final[1].any():
            last, finished = final
            boxed = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(finished):
                boxed[i] = last[i]
            infos = {
                "final_obs": boxed,
                "_final_obs": finished,
                "final_info": {},
                "_final_info": finished,
            }
        return obs, rewards, terminated, truncated, infos

    def limits(self, index: int) -> tuple[np.ndarray, np.ndarray]:
        """Sub-environment ``index``'s channel ranges this episode (its commands span them)."""
        return self.core.limits(index)


class RemusDepthVectorEnv(HydroVectorEnv):
    """``BevyHydro/RemusDepth-v0``'s vector environment."""

    env_id = "RemusDepth-v0"


class RemusWaypointVectorEnv(HydroVectorEnv):
    """``BevyHydro/RemusWaypoints-v0``'s vector environment."""

    env_id = "RemusWaypoints-v0"


class RovStationVectorEnv(HydroVectorEnv):
    """``BevyHydro/RovStation-v0``'s vector environment."""

    env_id = "RovStation-v0"


VECTOR_ENVIRONMENTS = {
    "RemusDepth-v0": RemusDepthVectorEnv,
    "RemusWaypoints-v0": RemusWaypointVectorEnv,
    "RovStation-v0": RovStationVectorEnv,
}
