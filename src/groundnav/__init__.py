"""groundnav: 2D ground-robot path planning and collision avoidance.

The curated public API: maps (``OccupancyGrid``, ``maps.load``), global planning (``plan``,
``Path``), the local planner (``DWAConfig``, ``DWAPlanner``, ``RobotModel``), navigation
(``Navigator``, ``SubgoalManager``, ``run``, ``simulate``) and scenarios.

Names are exported lazily (PEP 562): ``import groundnav`` loads none of the submodules, so it
neither compiles nor loads numba and scipy; ``groundnav.plan`` imports the planning module on
first use. ``from groundnav import X`` and ``dir(groundnav)`` work as for eager exports.
"""

from __future__ import annotations

import importlib
from typing import Any

from groundnav.version import __version__ as __version__

#: Public name -> the module that defines it (``groundnav.<name>`` itself for a submodule).
_EXPORTS: dict[str, str] = {
    "ConfigError": "groundnav.errors",
    "DWAConfig": "groundnav.control.dwa",
    "DWAPlanner": "groundnav.control.dwa",
    "Evaluation": "groundnav.control.dwa",
    "GoalOccupied": "groundnav.errors",
    "GroundnavError": "groundnav.errors",
    "KinematicLimits": "groundnav.robot",
    "MapError": "groundnav.errors",
    "Navigator": "groundnav.navigation.navigator",
    "NoPathFound": "groundnav.errors",
    "OccupancyGrid": "groundnav.grid",
    "OutOfBounds": "groundnav.errors",
    "Outcome": "groundnav.sim.trace",
    "Path": "groundnav.planning.path",
    "PlanningError": "groundnav.errors",
    "Pose": "groundnav.geometry",
    "RobotModel": "groundnav.robot",
    "Scenario": "groundnav.scenarios",
    "StartOccupied": "groundnav.errors",
    "SubgoalManager": "groundnav.navigation.subgoals",
    "Trace": "groundnav.sim.trace",
    "Twist": "groundnav.geometry",
    "World": "groundnav.sim.world",
    "get_scenario": "groundnav.scenarios",
    "load_scenario": "groundnav.scenarios",
    "maps": "groundnav.maps",
    "plan": "groundnav.planning",
    "plan_cells": "groundnav.planning",
    "run": "groundnav.navigation.navigator",
    "simulate": "groundnav.navigation.navigator",
    "wrap_angle": "groundnav.geometry",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    """Import the module behind a public name on first use and cache the name here."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'groundnav' has no attribute {name!r}")
    mod = importlib.import_module(module)
    value = mod if module == f"groundnav.{name}" else getattr(mod, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))

