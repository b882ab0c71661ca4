"""Objectives as presets: each built-in objective is a factory of critics (with their gains)
and selectors, registered by name in :data:`groundnav.registry.OBJECTIVES`.

A factory takes the :class:`~groundnav.control.config.DWAConfig` and returns either a
:class:`Preset` or a plain sequence of critics; :class:`~groundnav.control.dwa.DWAPlanner`
calls it once per planner (critics keep per-run memory, so every planner gets its own).
Users add objectives with :func:`register_objective`.

``"pythonrobotics"``
    A. Sakai et al., PythonRobotics ``PathPlanning/DynamicWindowApproach/
    dynamic_window_approach.py``: to_goal_cost_gain * final heading error + speed_cost_gain *
    (max_speed - v) + obstacle_cost_gain * r / (clearance + r), r the footprint radius (= 1 /
    centre distance for PythonRobotics' 1 m disc), inf on collision; the stuck fix as a
    selector.
``"fox1997"``
    D. Fox, W. Burgard, S. Thrun, "The Dynamic Window Approach to Collision Avoidance", IEEE
    Robotics & Automation Magazine 4(1):23-33, 1997: admissible velocities (a hard critic) and
    heading + dist + velocity terms normalised by their fixed ranges.
``"ros"``
    ROS ``dwa_local_planner`` (wiki.ros.org/dwa_local_planner): occdist_scale * obstacle cost,
    oscillation suppression (hard, relaxable), path_distance_bias * path distance,
    goal_distance_bias * goal distance, and the forward-point alignment and goal-front terms
    (weighted by the path and goal biases); no sample below ``min_vel_x`` (default for a
    circle 0: no backward motion) while a faster one keeps clear.

Examples
--------
>>> from groundnav.control.config import DWAConfig
>>> preset = fox1997(DWAConfig(objective="fox1997"))
>>> [(c.name, c.weight) for c in preset.critics]  # doctest: +NORMALIZE_WHITESPACE
[('fox_admissible', 1.0), ('fox_heading', 0.15), ('fox_distance', 0.2),
 ('fox_velocity', 1.0)]
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from groundnav.control.config import DWAConfig
from groundnav.control.critics import (
    AlignmentCritic,
    Critic,
    FoxAdmissibilityCritic,
    FoxDistanceCritic,
    FoxHeadingCritic,
    FoxVelocityCritic,
    GoalDistanceCritic,
    GoalFrontCritic,
    MinVelocityCritic,
    ObstacleCritic,
    OccDistCritic,
    OscillationCritic,
    PathDistanceCritic,
    Selector,
    SpeedCritic,
    StuckTurnSelector,
    ToGoalHeadingCritic,
)
from groundnav.errors import ConfigError
from groundnav.registry import OBJECTIVES


@dataclass(frozen=True)
class Preset:
    """An objective: the critics whose weighted sum is minimised, then the selectors.

    Parameters
    ----------
    critics : tuple of Critic
        Scored in order (hard critics first in effect); names must be unique.
    selectors : tuple of Selector
        Applied in order to the argmin.
    """

    critics: tuple[Critic, ...]
    selectors: tuple[Selector, ...] = ()


def pythonrobotics(config: DWAConfig) -> Preset:
    """PythonRobotics' objective: heading, speed, obstacle critics and the stuck fix.

    Parameters
    ----------
    config : DWAConfig
        Gains from ``config.pythonrobotics``; ``goal_radius`` and ``safety_margin`` from
        ``config.window``; the obstacle offset is the robot's footprint radius.

    Returns
    -------
    Preset
        ``to_goal`` (to_goal_cost_gain), ``speed`` (speed_cost_gain), ``obstacle``
        (obstacle_cost_gain * footprint radius) and the ``stuck_turn`` selector (stuck_speed).

    Notes
    -----
    The obstacle term is ``gain * r / (clearance + r)``, r the footprint radius: the same as
    PythonRobotics' ``gain / (centre distance)`` for its 1 m robot, and dimensionless, so it
    weighs clearance relative to the robot's size. The plain ``1 / (clearance + r)`` grows as
    1/r: for a 0.1 m robot its slope, times the clearance a faster rollout gives up over the
    horizon, outweighs the speed term whenever the rollout heads even slightly towards an
    obstacle, and the robot creeps at a few cm/s in open space.
    """
    g, w = config.pythonrobotics, config.window
    r = config.robot_model.footprint_radius
    return Preset(
        (
            ToGoalHeadingCritic(g.to_goal_cost_gain, w.goal_radius),
            SpeedCritic(g.speed_cost_gain),
            # weight gain * r: the term is r / (clearance + r), dimensionless (see the docstring)
            ObstacleCritic(g.obstacle_cost_gain * r, w.safety_margin, r),
        ),
        (StuckTurnSelector(g.stuck_speed),),
    )


def fox1997(config: DWAConfig) -> Preset:
    """Fox et al. 1997: admissibility and the normalised heading, dist and velocity terms.

    Parameters
    ----------
    config : DWAConfig
        Gains from ``config.fox1997`` (the brakes default to ``max_accel`` and
        ``max_delta_yaw_rate``); ``goal_radius`` and ``safety_margin`` from ``config.window``.

    Returns
    -------
    Preset
        ``fox_admissible`` (hard), ``fox_heading`` (heading_gain), ``fox_distance``
        (distance_gain, capped at distance_cap), ``fox_velocity`` (velocity_gain).
    """
    g, w, lim = config.fox1997, config.window, config.robot_model.limits
    vb = lim.max_accel if g.brake_decel is None else g.brake_decel
    wb = lim.max_delta_yaw_rate if g.brake_yaw_decel is None else g.brake_yaw_decel
    return Preset((
        FoxAdmissibilityCritic(vb, wb, w.safety_margin, g.distance_cap),
        # past an intermediate sub-goal: aim along the path as far as the fastest rollout goes
        FoxHeadingCritic(g.heading_gain, w.goal_radius, lim.max_speed * w.predict_time),
        FoxDistanceCritic(g.distance_gain, g.distance_cap),
        FoxVelocityCritic(g.velocity_gain),
    ))


def ros(config: DWAConfig) -> Preset:
    """ROS dwa_local_planner: obstacle, oscillation, path, goal, alignment, goal-front,
    min_vel_x.

    Parameters
    ----------
    config : DWAConfig
        Gains from ``config.ros``; ``safety_margin`` from ``config.window``.

    Returns
    -------
    Preset
        ``occdist`` (occdist_scale), ``oscillation`` (hard, relaxable), ``path_distance`` and
        ``alignment`` (path_distance_bias), ``goal_distance`` and ``goal_front``
        (goal_distance_bias, measured to the local goal max_speed * predict_time m along the
        path), ``min_vel_x`` (hard: :class:`~groundnav.control.critics.MinVelocityCritic`;
        by default for a circle only, see :class:`~groundnav.control.config.RosGains`).
    """
    g, w = config.ros, config.window
    fpd = g.forward_point_distance
    # the local goal: as far along the path as the fastest rollout reaches (ROS: the end of
    # the plan cropped to the local costmap), never a sub-goal the horizon overshoots
    reach = config.robot_model.limits.max_speed * w.predict_time
    min_vel = g.min_vel_x
    if min_vel is None and config.robot_model.shape == "circle":
        min_vel = 0.0
    return Preset((
        OccDistCritic(g.occdist_scale, g.cost_scaling_factor, g.inflation_clearance,
                      w.safety_margin),
        OscillationCritic(g.oscillation_reset_dist, g.oscillation_reset_angle),
        PathDistanceCritic(g.path_distance_bias),
        GoalDistanceCritic(g.goal_distance_bias, reach),
        AlignmentCritic(g.path_distance_bias, fpd),
        GoalFrontCritic(g.goal_distance_bias, fpd, reach),
        *([MinVelocityCritic(min_vel, w.safety_margin)] if min_vel is not None else []),
    ))


def register_objective(name: str, factory: Callable[[DWAConfig], Preset | Sequence[Critic]],
                       *, replace: bool = False) -> None:
    """Make ``objective=NAME`` (in a DWAConfig or a scenario) use ``factory(config)``.

    Parameters
    ----------
    name : str
        The objective name.
    factory : callable
        ``factory(config) -> Preset`` or a sequence of critics; called once per planner, so
        it must return new critic objects each time.
    replace : bool
        Allow replacing an existing name.

    Raises
    ------
    ConfigError
        When the name is taken (without ``replace``), empty, or the factory is not callable.

    Examples
    --------
    >>> from groundnav.control.config import DWAConfig
    >>> from groundnav.control.critics import GoalDistanceCritic, ObstacleCritic
    >>> register_objective("greedy", lambda cfg: [ObstacleCritic(1.0, 0.1),
    ...                                           GoalDistanceCritic(5.0)])
    >>> [c.name for c in make_preset(DWAConfig(objective="greedy")).critics]
    ['obstacle', 'goal_distance']
    >>> OBJECTIVES.unregister("greedy")
    """
    OBJECTIVES.register(name, factory, replace=replace)


def make_preset(config: DWAConfig) -> Preset:
    """The preset of ``config.objective`` (its registered factory applied to ``config``).

    Raises
    ------
    ConfigError
        When the objective is unknown, or its factory returns something that is not a Preset
        or a sequence of critics, or two critics share a name.
    """
    name = config.objective
    out: Any = OBJECTIVES.get(name)(config)
    if not isinstance(out, Preset):
        if not isinstance(out, Sequence):
            raise ConfigError(f"objective {name!r}: the factory must return a Preset or a list "
                              f"of critics, got {type(out).__name__}")
        out = Preset(tuple(out))
    for c in out.critics:
        if not isinstance(c, Critic):
            raise ConfigError(f"objective {name!r}: {c!r} is not a Critic (it needs name, "
                              "weight, hard, relaxable, prepare, score, debrief and reset)")
    for s in out.selectors:
        if not isinstance(s, Selector):
            raise ConfigError(f"objective {name!r}: {s!r} is not a Selector (it needs name "
                              "and select)")
    names = [c.name for c in out.critics]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ConfigError(f"objective {name!r}: critic names must be unique, repeated: {dup}")
    return out
