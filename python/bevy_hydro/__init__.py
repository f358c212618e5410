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

import hashlib
import os
import shutil
import tempfile
from pathlib import Path

from ._hydro import (
    STATE_LEN,
    DivergedError,
    FleetSimulator,
    Simulator,
    TaskEnvs,
    VectorSimulator,
    build_assets_dir,
    embedded_assets,
)

from .checks import CheckReport, CheckResult, assert_scenario, check  # noqa: E402
from .onnx import OnnxPolicy  # noqa: E402

__all__ = [
    "STATE_LEN",
    "CheckReport",
    "CheckResult",
    "assert_scenario",
    "check",
    "DivergedError",
    "FleetSimulator",
    "OnnxPolicy",
    "Simulator",
    "TaskEnvs",
    "VectorSimulator",
    "assets_dir",
    "carried_assets_dir",
    "scenario_path",
]


def assets_dir() -> Path:
    """The project's ``assets/`` folder: ``$BEVY_HYDRO_ASSETS`` if set, else the repository the
    package was built from while it is there, else the copy the wheel carries (written once to
    ``$XDG_CACHE_HOME/bevy_hydro``, by default ``~/.cache/bevy_hydro``)."""
    if "BEVY_HYDRO_ASSETS" in os.environ:
        return Path(os.environ["BEVY_HYDRO_ASSETS"])
    built = Path(build_assets_dir())
    if (built / "scenarios").is_dir():
        return built
    return carried_assets_dir()


def carried_assets_dir() -> Path:
    """The wheel's own copy of ``assets/``, written out on first use to a folder named after
    its contents (so two versions of the package never share one)."""
    files = embedded_assets()
    digest = hashlib.sha256()
    for name, data in files:
        digest.update(name.encode() + b"\0" + data)
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "bevy_hydro"
    target = cache / f"assets-{digest.hexdigest()[:16]}"
    if not target.is_dir():
        cache.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(dir=cache, prefix=".assets-"))
        for name, data in files:
            (staging / name).parent.mkdir(parents=True, exist_ok=True)
            (staging / name).write_bytes(data)
        try:
            staging.rename(target)
        except OSError:  # another process wrote it first: the same contents
            shutil.rmtree(staging, ignore_errors=True)
    return target


def scenario_path(name: str) -> Path:
    """A shipped scenario's path (``"remus_turn_10.ron"``)."""
    path = assets_dir() / "scenarios" / name
    if not path.is_file():
        raise FileNotFoundError(f"no scenario {path} (set BEVY_HYDRO_ASSETS to the assets folder)")
    return path


from . import envs as _envs  # noqa: E402  (registers the environments)

_envs.register_all()
