"""bevy_hydrodynamics from Python.

The Rust engine (``bevy_hydro._hydro``) steps the project's scenarios exactly as
``hydro-headless`` does; ``bevy_hydro.envs`` wraps them as gymnasium environments, registered
under the ``BevyHydro`` namespace::

    import gymnasium as gym
    import bevy_hydro  # registers the environments
    env = gym.make("BevyHydro/RemusDepth-v0")

Units are SI throughout; states are earth NED positions and Euler angles and body FRD
velocities: (x, y, z, phi, theta, psi, u, v, w, p, q, r).
"""

import os
from pathlib import Path

from ._hydro import (
    STATE_LEN,
    DivergedError,
    FleetSimulator,
    Simulator,
    VectorSimulator,
    build_assets_dir,
)

__all__ = [
    "STATE_LEN",
    "DivergedError",
    "FleetSimulator",
    "Simulator",
    "VectorSimulator",
    "assets_dir",
    "scenario_path",
]


def assets_dir() -> Path:
    """The project's ``assets/`` folder: ``$BEVY_HYDRO_ASSETS`` if set, else the repository the
    package was built from."""
    return Path(os.environ.get("BEVY_HYDRO_ASSETS", build_assets_dir()))


def scenario_path(name: str) -> Path:
    """A shipped scenario's path (``"remus_turn_10.ron"``)."""
    path = assets_dir() / "scenarios" / name
    if not path.is_file():
        raise FileNotFoundError(f"no scenario {path} (set BEVY_HYDRO_ASSETS to the assets folder)")
    return path


from . import envs as _envs  # noqa: E402  (registers the environments)

_envs.register_all()
