"""Gymnasium environments on the Rust engine, registered under the ``BevyHydro`` namespace.

Every environment's action is the vehicle's controlled channels scaled to [-1, 1] (-1 is a
channel's lower limit, +1 its upper); an action of the wrong shape or outside [-1, 1] raises
``ValueError``. One environment step is ``frame_skip`` fixed physics steps, each advanced by
the ``integrator`` keyword's scheme (``gym.make(id, integrator="SemiImplicitEuler")`` for one
evaluation of the model per step instead of two; default ``"Midpoint"``). A divergence of the
simulation terminates the episode with a large negative reward. Domain randomisation
(``randomize=True``, the default) draws the vehicle's mass and buoyancy, one hydrodynamic
coefficient and the current from the episode's seed; each environment lists what it draws.

=============================  ======================================================  =======
id                             task                                                    actions
=============================  ======================================================  =======
BevyHydro/RemusDepth-v0        REMUS 100 holds a target depth 2-8 m from its start      stern plane
BevyHydro/RemusWaypoints-v0    REMUS 100 steers through three waypoints (depth held)    rudder
BevyHydro/RovStation-v0        the RRC ROV holds its station in a 0.3 m/s current       4 thrusters
=============================  ======================================================  =======
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._hydro import DivergedError, Simulator

NAMESPACE = "BevyHydro"

# reward of a step in which the simulation diverged (NaN or runaway speed)
DIVERGED_REWARD = -100.0


def integrator_overrides(integrator: str) -> list[str]:
    """The scenario override that steps the physics by ``integrator``: ``"Midpoint"`` (the
    default: the explicit midpoint rule, two evaluations of the model per physics step, the one
    the validation holds to), ``"SemiImplicitEuler"`` (one evaluation: first order, for
    training that trades accuracy for speed) or ``"Rk4"`` (four evaluations, fourth order).
    Another name raises ``ValueError`` when the simulation loads."""
    return [] if integrator == "Midpoint" else [f"integrator={integrator}"]


def wrap(a: float) -> float:
    """An angle wrapped to (-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))


class HydroEnv(gym.Env):
    """A scenario stepped by the Rust engine, with its controlled channels as actions.

    Subclasses give the scenario, the channels, ``frame_skip``, ``max_steps``, the observation
    (``_observe``), the reward and termination (``_reward``) and the randomisation
    (``_randomisation``).
    """

    metadata = {"render_modes": []}
    scenario: str = ""
    channels: list[str] = []
    frame_skip: int = 10
    max_steps: int = 300
    observation_space: spaces.Box

    def __init__(
        self, randomize: bool = True, render_mode: str | None = None, integrator: str = "Midpoint"
    ):
        from . import scenario_path

        if render_mode is not None:
            raise ValueError("these environments do not render; use the demo app to watch a run")
        self.randomize = randomize
        overrides = integrator_overrides(integrator)
        self.sim = Simulator(str(scenario_path(self.scenario)), overrides, self.channels)
        self._take_ranges()
        n = len(self.channels)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float32)
        self._steps = 0

    # --- what subclasses give -------------------------------------------------------------
    def _randomisation(self, rng: np.random.Generator) -> list[str]:
        """``--set`` overrides for this episode."""
        return []

    def _start(self, rng: np.random.Generator) -> None:
        """Draws the episode's task (target depth, waypoints, ...)."""

    def _observe(self, state: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _reward(self, state: np.ndarray, command: np.ndarray) -> tuple[float, bool]:
        """The step's reward and whether the task ended (success or failure)."""
        raise NotImplementedError

    # --- gymnasium ------------------------------------------------------------------------
    def _take_ranges(self) -> None:
        """The controlled channels' ranges of the simulation as it now is, for ``command``."""
        self._low = np.asarray(self.sim.low, dtype=np.float64)
        self._high = np.asarray(self.sim.high, dtype=np.float64)

    def command(self, action: np.ndarray) -> np.ndarray:
        """The channels' commands for an action in [-1, 1]."""
        a = np.asarray(action, dtype=np.float64)
        if a.shape != self.action_space.shape:
            raise ValueError(
                f"an action of shape {a.shape}; {type(self).__name__} takes "
                f"{self.action_space.shape} ({', '.join(self.channels)})"
            )
        if not (np.all(np.isfinite(a)) and np.all(np.abs(a) <= 1.0 + 1e-6)):
            raise ValueError(f"action {a.tolist()} is outside [-1, 1]")
        a = np.clip(a, -1.0, 1.0)
        return self._low + (a + 1.0) * 0.5 * (self._high - self._low)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        overrides = self._randomisation(self.np_random) if self.randomize else []
        self.sim.reset(overrides)
        # the overrides may change a channel's range: [-1, 1] maps to the range this episode has
        self._take_ranges()
        self._start(self.np_random)
        self._steps = 0
        state = self.sim.state()
        return self._observe(state), {"overrides": overrides}

    def step(self, action):
        command = self.command(action)
        self._steps += 1
        try:
            self.sim.step(command, self.frame_skip)
        except DivergedError as e:
            obs = np.zeros(self.observation_space.shape, dtype=np.float32)
            return obs, DIVERGED_REWARD, True, False, {"diverged": str(e)}
        state = self.sim.state()
        reward, terminated = self._reward(state, command)
        truncated = not terminated and self._steps >= self.max_steps
        return self._observe(state), float(reward), terminated, truncated, {}


# REMUS 100's mass [kg] in remus100.ron (Prestero), the base of its randomised mass and weight
REMUS_MASS = 30.479102956167175
# the RRC ROV's mass [kg] in rrc_rov.ron
ROV_MASS = 115.0


def _scaled(path: str, nominal: float, rng: np.random.Generator, low: float, high: float) -> str:
    """An override setting ``path`` to ``nominal`` times a uniform draw from [low, high)."""
    return f"{path}={nominal * rng.uniform(low, high)!r}"


def _current(rng: np.random.Generator, low: float, high: float) -> str:
    """An override for a horizontal current of uniform speed in [low, high) m/s, from a
    uniform direction."""
    c = rng.uniform(low, high)
    heading = rng.uniform(-math.pi, math.pi)
    return f"environment.current=[{c * math.cos(heading)!r}, {c * math.sin(heading)!r}, 0.0]"


def _box(n: int, bound: float = 10.0) -> spaces.Box:
    return spaces.Box(-bound, bound, shape=(n,), dtype=np.float32)


def _clipped(values: list[float], bound: float = 10.0) -> np.ndarray:
    return np.clip(np.asarray(values, dtype=np.float32), -bound, bound)


class RemusDepthEnv(HydroEnv):
    """REMUS 100 holds a target depth with its stern planes (``gym_remus_depth.ron``).

    - Action: the stern plane, [-1, 1] = [-30 deg, +30 deg].
    - Observation (float32, clipped to +-10): the depth error z - z_d [m] as the pressure
      sensor reads it, 10 theta [rad], 10 q [rad/s], 10 w [m/s], u - 1.5 [m/s] (scaled so
      that a good linear policy has gains of order one).
    - Reward per step: -((z - z_d)^2 + 2 theta^2) / 10 (z in m, theta in rad) - 0.01 a^2.
    - Terminated: |z - z_d| > 15 m, or the simulation diverged; truncated after 200 steps
      (20 s of 0.1 s).
    - Randomised: the target 2-8 m above or below the start; mass +-3 %; buoyancy 0-3 % above
      the weight; Mqq +-20 %; a current up to 0.2 m/s in the horizontal plane.
    """

    scenario = "gym_remus_depth.ron"
    channels = ["stern_plane"]
    frame_skip = 10
    max_steps = 200
    observation_space = _box(5)

    def _randomisation(self, rng):
        # drawn in this order: current, mass, buoyancy, Mqq
        current = _current(rng, 0.0, 0.2)
        return [
            _scaled("vehicle.rigid_body.mass", REMUS_MASS, rng, 0.97, 1.03),
            _scaled("vehicle.buoyancy.force", REMUS_MASS * 9.81, rng, 1.0, 1.03),
            _scaled("vehicle.hydrodynamics.Coefficients.Mqq", -188.0, rng, 0.8, 1.2),
            current,
        ]

    def _start(self, rng):
        self.target = 10.0 + rng.choice([-1.0, 1.0]) * rng.uniform(2.0, 8.0)

    def _depth(self, state):
        sensors = self.sim.sensors()
        return sensors[0] if len(sensors) and math.isfinite(sensors[0]) else state[2]

    def _observe(self, state):
        e = self._depth(state) - self.target
        return _clipped([e, 10.0 * state[4], 10.0 * state[10], 10.0 * state[8], state[6] - 1.5])

    def _reward(self, state, command):
        e = state[2] - self.target
        a = command[0] / self._high[0]
        reward = -(e * e + 2.0 * state[4] ** 2) / 10.0 - 0.01 * a * a
        return reward, abs(e) > 15.0

    # The same for all the environments of a vector at once (numpy; the same bits as the
    # per-environment methods above, tested).
    @staticmethod
    def observe_batch(envs, states: np.ndarray, sensors: np.ndarray) -> np.ndarray:
        targets = np.array([e.target for e in envs])
        depth = sensors[:, 0] if sensors.shape[1] else states[:, 2]
        depth = np.where(np.isfinite(depth), depth, states[:, 2])
        obs = np.stack(
            [depth - targets, 10.0 * states[:, 4], 10.0 * states[:, 10], 10.0 * states[:, 8], states[:, 6] - 1.5],
            axis=1,
        )
        return np.clip(obs.astype(np.float32), -10.0, 10.0)

    @staticmethod
    def reward_batch(envs, states: np.ndarray, commands: np.ndarray):
        targets = np.array([e.target for e in envs])
        e = states[:, 2] - targets
        a = commands[:, 0] / np.array([e._high[0] for e in envs])
        reward = -(e * e + 2.0 * states[:, 4] ** 2) / 10.0 - 0.01 * a * a
        return reward, np.abs(e) > 15.0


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
    - Randomised: the waypoints (40-70 m legs, turns up to 90 deg); mass +-3 %; Nrr +-20 %; a
      current up to 0.2 m/s.
    """

    scenario = "gym_remus_waypoints.ron"
    channels = ["rudder"]
    frame_skip = 10
    max_steps = 600
    observation_space = _box(6)
    acceptance = 5.0

    def _randomisation(self, rng):
        current = _current(rng, 0.0, 0.2)
        return [
            _scaled("vehicle.rigid_body.mass", REMUS_MASS, rng, 0.97, 1.03),
            _scaled("vehicle.hydrodynamics.Coefficients.Nrr", -94.0, rng, 0.8, 1.2),
            current,
        ]

    def _start(self, rng):
        x, y, course = 0.0, 0.0, 0.0
        self.waypoints = []
        for _ in range(3):
            course += rng.uniform(-math.pi / 2, math.pi / 2)
            leg = rng.uniform(40.0, 70.0)
            x, y = x + leg * math.cos(course), y + leg * math.sin(course)
            self.waypoints.append((x, y))
        self.index = 0
        self._distance = self._to_waypoint(self.sim.state())[0]

    def _to_waypoint(self, state):
        wx, wy = self.waypoints[min(self.index, len(self.waypoints) - 1)]
        dx, dy = wx - state[0], wy - state[1]
        return math.hypot(dx, dy), wrap(math.atan2(dy, dx) - state[5])

    def _observe(self, state):
        d, b = self._to_waypoint(state)
        left = (len(self.waypoints) - self.index) / 3.0
        return _clipped([d / 50.0, math.sin(b), math.cos(b), state[11], state[7], left])

    def _reward(self, state, command):
        d, _ = self._to_waypoint(state)
        a = command[0] / self._high[0]
        reward = self._distance - d - 0.01 * a * a
        if d < self.acceptance:
            reward += 10.0
            self.index += 1
            if self.index < len(self.waypoints):
                d, _ = self._to_waypoint(state)
        self._distance = d
        return reward, self.index >= len(self.waypoints)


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
    - Randomised: the current 0.2-0.4 m/s from any direction; mass +-5 %; buoyancy +-1 % of the
      weight.
    """

    scenario = "gym_rov_station.ron"
    channels = ["lateral_port", "lateral_starboard", "vertical_fore", "vertical_aft"]
    frame_skip = 10
    max_steps = 300
    observation_space = _box(8)
    station = (0.0, 0.0, 20.0, 0.0)

    def _randomisation(self, rng):
        current = _current(rng, 0.2, 0.4)
        return [_scaled("vehicle.rigid_body.mass", ROV_MASS, rng, 0.95, 1.05), current]

    def _errors(self, state):
        n, e, z, psi = self.station
        dx, dy, dz = n - state[0], e - state[1], z - state[2]
        cs, sn = math.cos(state[5]), math.sin(state[5])
        return cs * dx + sn * dy, -sn * dx + cs * dy, dz, wrap(psi - state[5])

    def _observe(self, state):
        fx, fy, dz, dpsi = self._errors(state)
        return _clipped([fx, fy, dz, dpsi, state[6], state[7], state[8], state[11]])

    def _reward(self, state, command):
        fx, fy, dz, dpsi = self._errors(state)
        a = command / self._high
        reward = -(fx * fx + fy * fy + dz * dz + dpsi * dpsi) - 0.001 * float(a @ a)
        return reward, math.hypot(fx, fy) > 10.0


ENVIRONMENTS = {
    "RemusDepth-v0": RemusDepthEnv,
    "RemusWaypoints-v0": RemusWaypointEnv,
    "RovStation-v0": RovStationEnv,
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
                vector_entry_point="bevy_hydro.vector:HydroVectorEnv" if name == "RemusDepth-v0" else None,
            )
