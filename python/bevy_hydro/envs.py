"""Gymnasium environments on the Rust engine, registered under the ``BevyHydro`` namespace.

Every environment's action is the vehicle's controlled channels scaled to [-1, 1] (-1 is a
channel's lower limit, +1 its upper); an action of the wrong shape, outside [-1, 1] or not a
number raises ``ValueError`` (a dtype other than float32 or float64 ``TypeError``). One
environment step is ``frame_skip`` fixed physics steps, each advanced by the ``integrator``
keyword's scheme (``gym.make(id, integrator="SemiImplicitEuler")`` for one evaluation of the
model per step instead of two; default ``"Midpoint"``). A divergence of the simulation
terminates the episode with a large negative reward. Domain randomisation (``randomize=True``,
the default) draws the vehicle's mass, buoyancy, one hydrodynamic coefficient and the current
from the episode's seed; each environment lists what it draws.

The tasks live in Rust (``hydro_scenario::tasks``, one implementation): the vehicle steps in
an arena core with no Bevy world, and its observations, rewards, draws and autoreset are
computed there; the same episode flies to the bit through Bevy + Rapier (tested in
``tests/tests/tasks.rs``). ``reset(seed=s)`` draws the episode from SplitMix64 stream ``s`` (``info["overrides"]`` lists
the draw as scenario overrides: a ``Simulator`` of the scenario with them flies the episode to
the bit; ``info["goal"]`` is the episode's goal as an override of a scenario's ``policy.goal`` writes it,
JSON); ``reset(options={"overrides": [...]})`` adds scenario overrides for the episode it
starts and every one after it, a later call's replacing them (refused with ``ValueError``
where they take away a channel the task commands). The single environment truncates through
gymnasium's ``TimeLimit`` (``gym.make(id, max_episode_steps=N)``; the task's own by default).

=============================  ======================================================  =======
id                             task                                                    actions
=============================  ======================================================  =======
BevyHydro/RemusDepth-v0        REMUS 100 holds a target depth 2-8 m from its start      stern plane
BevyHydro/RemusWaypoints-v0    REMUS 100 steers through three waypoints (depth held)    rudder
BevyHydro/RovStation-v0        the RRC ROV holds its station in a 0.3 m/s current       4 thrusters
=============================  ======================================================  =======
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._hydro import TaskEnvs

NAMESPACE = "BevyHydro"

# reward of a step in which the simulation diverged (NaN or runaway speed)
DIVERGED_REWARD = -100.0

# the bound of every observation's values
OBSERVATION_BOUND = 10.0


def task_envs(
    env_id: str,
    num_envs: int,
    randomize: bool,
    integrator: str,
    autoreset_mode: str,
    threads: int = 0,
    max_steps: int | None = None,
) -> TaskEnvs:
    """The Rust sub-environments of the task ``env_id`` (``"RemusDepth-v0"``) on one arena,
    truncating episodes after ``max_steps`` (default: the task's), the physics stepped by
    ``integrator``: ``"Midpoint"`` (the explicit midpoint rule, two evaluations of the model
    per physics step, the one the validation holds to), ``"SemiImplicitEuler"`` (one
    evaluation: first order, for training that trades accuracy for speed) or ``"Rk4"`` (four
    evaluations, fourth order); another name raises ``ValueError`` naming the choices."""
    from . import scenario_path

    if env_id not in ENVIRONMENTS:
        raise ValueError(f"no environment {env_id!r}; there are {', '.join(ENVIRONMENTS)}")
    cls = ENVIRONMENTS[env_id]
    return TaskEnvs(
        env_id,
        str(scenario_path(cls.scenario)),
        num_envs,
        randomize,
        integrator,
        autoreset_mode,
        threads,
        [],
        max_steps,
    )


class HydroEnv(gym.Env):
    """A training task of the Rust engine (one sub-environment of ``TaskEnvs``), with its
    controlled channels as actions. Subclasses name the task (``env_id``) and document it;
    everything else is the task's, in Rust."""

    metadata = {"render_modes": []}
    env_id: str = ""
    scenario: str = ""
    channels: list[str] = []
    frame_skip: int = 10
    max_steps: int = 300
    observation_space: spaces.Box

    def __init__(
        self, randomize: bool = True, render_mode: str | None = None, integrator: str = "Midpoint"
    ):
        if render_mode is not None:
            raise ValueError("these environments do not render; use the demo app to watch a run")
        self.randomize = randomize
        # truncated by gym.make's TimeLimit (max_episode_steps), not by the task
        self.core = task_envs(
            self.env_id, 1, randomize, integrator, "disabled", threads=1, max_steps=2**32 - 1
        )
        n = len(self.core.channels)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float32)

    def command(self, action: np.ndarray) -> np.ndarray:
        """The channels' commands for an action in [-1, 1] (this episode's ranges)."""
        low, high = self.core.limits(0)
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        return low + (a + 1.0) * 0.5 * (high - low)

    def state(self) -> np.ndarray:
        """The vehicle's eta and nu now (x, y, z, phi, theta, psi, u, v, w, p, q, r)."""
        return self.core.state(0)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        overrides = (options or {}).get("overrides")
        obs = self.core.reset(seed=seed, overrides=overrides)
        info = {"overrides": self.core.episode_overrides(0), "goal": self.core.episode_goal(0)}
        return obs[0], info

    def step(self, action):
        obs, rewards, terminated, truncated, _ = self.core.step(np.asarray(action))
        info = {}
        why = self.core.diverged(0) if terminated[0] else None
        if why is not None:
            info["diverged"] = why
        return obs[0], float(rewards[0]), bool(terminated[0]), bool(truncated[0]), info


def _box(n: int) -> spaces.Box:
    return spaces.Box(-OBSERVATION_BOUND, OBSERVATION_BOUND, shape=(n,), dtype=np.float32)


class RemusDepthEnv(HydroEnv):
    """REMUS 100 holds a target depth with its stern planes (``gym_remus_depth.ron``).

    - Action: the stern plane, [-1, 1] = [-30 deg, +30 deg].
    - Observation (float32, clipped to +-10): the depth error z - z_d [m] as the pressure
      sensor reads it, 10 theta [rad], 10 q [rad/s], 10 w [m/s], u - 1.5 [m/s] (scaled so
      that a good linear policy has gains of order one).
    - Reward per step: -((z - z_d)^2 + 2 theta^2) / 10 (z in m, theta in rad) - 0.01 a^2.
    - Terminated: |z - z_d| > 15 m, or the simulation diverged; truncated after 200 steps
      (20 s of 0.1 s).
    - Randomised, in this order: a current up to 0.2 m/s in the horizontal plane; mass +-3 %;
      buoyancy 0-3 % above the episode's weight; Mqq +-20 %; then the target 2-8 m above or
      below the start.
    """

    env_id = "RemusDepth-v0"
    scenario = "gym_remus_depth.ron"
    channels = ["stern_plane"]
    frame_skip = 10
    max_steps = 200
    observation_space = _box(5)


class RemusWaypointEnv(HydroEnv):
    """REMUS 100 steers through three waypoints with its rudder, its depth held at 10 m by the
    autopilot (``gym_remus_waypoints.ron``).

    - Action: the rudder, [-1, 1] = [-30 deg, +30 deg].
    - Observation (float32, clipped to +-10): distance to the waypoint / 50 m, sin and cos of
      the bearing to it relative to the heading, r [rad/s], v [m/s], waypoints left / 3.
    - Reward per step: the distance gained towards the waypoint [m] - 0.01 a^2, +10 on
      reaching it (within 5 m).
    - Terminated: the last waypoint reached, or the simulation diverged; truncated after 600
      steps (60 s of 0.1 s).
    - Randomised, in this order: a current up to 0.2 m/s; mass +-3 %; buoyancy 0-3 % above the
      episode's weight; Nrr +-20 %; then the waypoints (40-70 m legs, turns up to 90 deg).
    """

    env_id = "RemusWaypoints-v0"
    scenario = "gym_remus_waypoints.ron"
    channels = ["rudder"]
    frame_skip = 10
    max_steps = 600
    observation_space = _box(6)


class RovStationEnv(HydroEnv):
    """The RRC ROV holds its start as a station in a current (``gym_rov_station.ron``).

    - Action: the four thrusters' shaft speeds (lateral port and starboard, vertical fore and
      aft), [-1, 1] = [-50, +50] rev/s.
    - Observation (float32, clipped to +-10): the station's position relative to the ROV in
      body axes (north, east, depth rotated by the heading) [m], the heading error [rad],
      u, v, w [m/s], r [rad/s].
    - Reward per step: -(horizontal distance^2 + depth error^2 + heading error^2) - 0.001 |a|^2.
    - Terminated: more than 10 m from the station, or the simulation diverged; truncated after
      300 steps (30 s of 0.1 s).
    - Randomised, in this order: the current 0.2-0.4 m/s from any direction; mass +-5 %;
      buoyancy +-1 % of the episode's weight; the quadratic damping +-20 % (one factor for all
      six).
    """

    env_id = "RovStation-v0"
    scenario = "gym_rov_station.ron"
    channels = ["lateral_port", "lateral_starboard", "vertical_fore", "vertical_aft"]
    frame_skip = 10
    max_steps = 300
    observation_space = _box(8)


ENVIRONMENTS = {
    "RemusDepth-v0": RemusDepthEnv,
    "RemusWaypoints-v0": RemusWaypointEnv,
    "RovStation-v0": RovStationEnv,
}


# each task's vector environment class in bevy_hydro.vector
VECTOR_CLASSES = {
    "RemusDepth-v0": "RemusDepthVectorEnv",
    "RemusWaypoints-v0": "RemusWaypointVectorEnv",
    "RovStation-v0": "RovStationVectorEnv",
}


def register_all() -> None:
    """Registers every environment under ``BevyHydro/`` (once)."""
    for name, cls in ENVIRONMENTS.items():
        env_id = f"{NAMESPACE}/{name}"
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point=f"{__name__}:{cls.__name__}",
                max_episode_steps=cls.max_steps,
                vector_entry_point=f"bevy_hydro.vector:{VECTOR_CLASSES[name]}",
            )
