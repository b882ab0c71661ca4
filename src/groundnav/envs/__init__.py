"""Gymnasium environments on groundnav's navigator (optional extra ``gym``).

Importing this package registers ``groundnav/Navigation-v0`` (:class:`NavigationEnv`: the agent
commands (v, omega)) and ``groundnav/DWATuning-v0`` (:class:`DWATuningEnv`: the agent sets DWA
parameters for the next interval). ``gymnasium.make("groundnav.envs:groundnav/Navigation-v0")``
imports it for you.
"""

from __future__ import annotations

from groundnav.errors import ConfigError

try:
    import gymnasium as _gym
except ImportError:  # pragma: no cover - exercised without the extra
    raise ConfigError("groundnav.envs needs the optional extra gym: pip install "
                      "'groundnav[gym]'") from None

from groundnav.envs.navigation import NavigationEnv
from groundnav.envs.tuning import DWATuningEnv

__all__ = ["DWATuningEnv", "NavigationEnv", "register"]

IDS = {"groundnav/Navigation-v0": "groundnav.envs.navigation:NavigationEnv",
       "groundnav/DWATuning-v0": "groundnav.envs.tuning:DWATuningEnv"}


def register() -> None:
    """Register the environments with gymnasium (once; importing this package does it)."""
    for env_id, entry in IDS.items():
        if env_id not in _gym.registry:
            _gym.register(id=env_id, entry_point=entry)


register()
