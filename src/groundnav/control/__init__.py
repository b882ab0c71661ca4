"""Local planners (collision avoidance): the ``LocalPlanner`` contract and its registry.

A local planner (controller) turns the robot's state, a goal, the obstacles it knows and,
optionally, the global path into one velocity command per control step. Scenarios name theirs
with ``local_planner.type``; :func:`make_controller` builds a registered one (``"dwa"``,
anything added with :func:`register_controller` or an installed ``groundnav.controllers``
entry point).

DWA's objectives are presets of critics (:mod:`groundnav.control.presets`); add one with
:func:`register_objective` and name it in ``DWAConfig(objective=...)`` or a scenario's
``local_planner.objective``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

import numpy as np

from groundnav.control.config import (
    FoxGains,
    PredictionSettings,
    PythonRoboticsGains,
    RosGains,
    WindowSettings,
)
from groundnav.control.critics import BaseCritic, Critic, CriticContext, Selector
from groundnav.control.dwa import DWAConfig, DWAPlanner, Evaluation
from groundnav.control.obstacles import (
    GridObstacles,
    MovingObstacles,
    PointObstacles,
    as_obstacles,
    predicted_clearance,
)
from groundnav.control.presets import Preset, register_objective
from groundnav.geometry import Pose, Twist
from groundnav.registry import CONTROLLERS, OBJECTIVES

__all__ = [
    "CONTROLLERS",
    "OBJECTIVES",
    "BaseCritic",
    "Critic",
    "CriticContext",
    "DWAConfig",
    "DWAPlanner",
    "Evaluation",
    "FoxGains",
    "GridObstacles",
    "LocalPlanner",
    "MovingObstacles",
    "PointObstacles",
    "PredictionSettings",
    "Preset",
    "PythonRoboticsGains",
    "RosGains",
    "Selector",
    "WindowSettings",
    "as_obstacles",
    "make_controller",
    "predicted_clearance",
    "register_controller",
    "register_objective",
]


@runtime_checkable
class LocalPlanner(Protocol):
    """What the navigator drives with.

    ``reset()`` forgets state kept between calls (called once before a run). ``command`` returns
    the velocity for the next control period: a :class:`~groundnav.geometry.Twist`, or a
    ``(Twist, evaluation)`` pair whose evaluation (any object; DWA's
    :class:`~groundnav.control.dwa.Evaluation`) is recorded in the trace. ``goal`` is the
    current (sub-)goal (x, y) in metres, ``obstacles`` a
    :class:`~groundnav.control.obstacles.PointObstacles` or
    :class:`~groundnav.control.obstacles.GridObstacles` of what the robot knows, ``path`` the
    rest of the global path ((N, 2) metres) or None.

    Moving obstacles: a controller whose ``command`` takes a ``moving`` keyword receives, in
    scenarios with ``moving_obstacles``, ``moving=``
    :class:`~groundnav.control.obstacles.MovingObstacles` (tracked discs: ``positions`` (M, 2),
    ``velocities`` (M, 2), ``radii`` (M,), ``positions_at(times) -> (T, M, 2)`` seconds ahead,
    constant velocity) every step; :func:`~groundnav.control.obstacles.predicted_clearance`
    checks rollouts against it, each step at its own time. Settings:
    :class:`~groundnav.control.config.PredictionSettings` (``local_planner.params.prediction``,
    ``prediction_horizon``, ``prediction_inflation_rate``). Controllers without the keyword
    never see moving obstacles.
    """

    def reset(self) -> None:
        """Forget whatever the controller remembers between calls (called before each run)."""
        ...

    def command(
        self,
        pose: Pose,
        twist: Twist,
        goal: tuple[float, float] | np.ndarray,
        obstacles: Any,
        path: np.ndarray | None = None,
    ) -> Twist | tuple[Twist, Any]:
        """The velocity command (m/s, rad/s) for the next control period, optionally with an
        evaluation to record; see the class docstring for the arguments."""
        ...


def register_controller(name: str, factory: Callable[..., LocalPlanner], *,
                        replace: bool = False) -> None:
    """Make ``local_planner.type: NAME`` build ``factory(scenario)``.

    Parameters
    ----------
    name : str
        The name scenarios (and ``--set local_planner.type=NAME``) use.
    factory : callable
        ``factory(scenario) -> LocalPlanner``; settings of its own can come from
        ``scenario.local_planner.params``.
    replace : bool
        Allow replacing an existing name.
    """
    CONTROLLERS.register(name, factory, replace=replace)


def make_controller(name: str, scenario: Any) -> LocalPlanner:
    """The registered controller ``name`` configured from ``scenario`` (ConfigError if unknown).

    Examples
    --------
    >>> import groundnav as gn
    >>> from groundnav.control import make_controller
    >>> dwa = make_controller("dwa", gn.get_scenario("dwa-field"))
    >>> type(dwa).__name__, dwa.config.objective
    ('DWAPlanner', 'pythonrobotics')
    """
    return CONTROLLERS.make(name, scenario)
