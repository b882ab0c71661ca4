"""Model Predictive Path Integral control (MPPI), a registered local planner (``type: mppi``).

G. Williams, P. Drews, B. Goldfain, J. M. Rehg, E. A. Theodorou, "Information-Theoretic Model
Predictive Control: Theory and Applications to Autonomous Driving", IEEE T-RO 34(6), 2018
(ICRA 2017 "Information theoretic MPC for model-based reinforcement learning"); the design of
the critics, the warm start and the Savitzky-Golay smoothing follows Nav2's
``nav2_mppi_controller`` (ros-navigation/navigation2), re-implemented, not copied.

One control step:

1. warm start: the previous optimal (v, omega) sequence shifted by one step (its last control
   repeated);
2. sample K sequences around it with seeded Gaussian noise (``v_std``, ``omega_std`` per step),
   drawn inside the compiled pass of step 3 from one stream per sample
   (:mod:`groundnav.control.mppi_noise`); some samples are deterministic: the warm start
   itself, a coarse grid of constant (v, omega) commands (DWA's arcs: 5-6 speeds from min to
   max, braking included, x 9 yaw rates) and three sequences that chase the path (a heading
   controller towards a point 0.4, 0.8 and 1.5 m ahead,
   :func:`~groundnav.control.mppi_rollout.pursuit_sequences`). Gaussian noise around a slow
   warm start rarely holds a turn for long, so without these MPPI stalls in a pocket whose way
   out starts with a turn in place;
3. clip every sequence step by step to the robot's real limits (speed, yaw rate, acceleration,
   angular acceleration), roll out, and compute each pose's exact footprint clearance
   (:mod:`groundnav.control.mppi_rollout`, one compiled pass, which also sums what the
   obstacle, prefer-forward and constraint critics need);
4. score with the critics (:mod:`groundnav.control.mppi_critics`); a rollout whose first step
   comes within ``safety_margin`` of an obstacle costs ``inf``, a later violation
   ``collision_cost`` scaled by how soon it happens;
5. the new sequence is the softmax-weighted mean of the admissible samples,
   ``w_k ~ exp(-(cost_k - min cost) / temperature)``, smoothed with a Savitzky-Golay filter
   (the executed history in front) and clipped to the limits again;
6. safety: the mean's first control is executed only if braking right after it (v and omega
   to zero at the acceleration limits) keeps the margin; otherwise the cheapest of the best
   samples for which that holds; if none, the planner brakes along the braking sequence with
   the most clearance and says so (``stopped``). Braking is one of the next step's samples,
   so with unchanged obstacles there is always a clear way to stop.

The first control of the chosen sequence is the command. Randomness comes only from a NumPy
Generator seeded with the scenario's seed at ``reset()`` (one 64-bit word of it seeds each
step's noise streams), so a run is reproducible, serial or threaded.

Path use: the path critics follow ``path`` (the rest of the global path). When there is none
(a scenario without a global planner), the controller follows the straight line from the robot
to the goal, and the first evaluation's ``note`` says so (the navigator records it as an event).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from groundnav.control.config import PredictionSettings, prediction_settings
from groundnav.control.dwa import _check_goal_path, _check_state
from groundnav.control.mppi_critics import (
    ConstraintCritic,
    CostCritic,
    GoalAngleCritic,
    GoalCritic,
    MPPIContext,
    MPPICritic,
    ObstacleCritic,
    PathAlignCritic,
    PathFollowCritic,
    PreferForwardCritic,
)
from groundnav.control.mppi_rollout import (
    ObstacleHash,
    evaluate,
    pursuit_sequences,
    sample_evaluate,
)
from groundnav.control.obstacles import (
    GridObstacles,
    MovingObstacles,
    PointObstacles,
    as_obstacles,
    predicted_clearance,
)
from groundnav.costmap import Costmap
from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist
from groundnav.robot import KinematicLimits, RobotModel

__all__ = ["MPPIConfig", "MPPIEvaluation", "MPPIPlanner", "from_scenario", "path_ahead",
           "savgol_weights"]

#: Lookaheads (m) of the path-chasing seed samples (:func:`mppi_rollout.pursuit_sequences`).
PURSUIT_LOOKAHEADS = np.array([0.4, 0.8, 1.5])

#: How many of the cheapest samples are tried when braking after the mean's first step is not
#: clear.
SAFETY_CANDIDATES = 32

NO_PATH_NOTE = ("mppi: no global path; following the straight line from the robot to the goal")


def _int_in(name: str, value: object, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not (
            lo <= value <= hi):
        raise ConfigError(f"{name} must be an integer in {lo} .. {hi}, got {value!r}")
    return int(value)


def _float_in(name: str, value: object, lo: float, hi: float, *, open_lo: bool = False) -> float:
    ok = isinstance(value, (int, float, np.floating)) and not isinstance(value, bool)
    v = float(value) if ok else math.nan
    if not (lo < v <= hi if open_lo else lo <= v <= hi):
        low = f"> {lo:g}" if open_lo else f">= {lo:g}"
        raise ConfigError(f"{name} must be a number {low} and <= {hi:g}, got {value!r}")
    return v


@dataclass(frozen=True)
class MPPIConfig:
    """MPPI settings (every one settable through ``local_planner.params``).

    Parameters
    ----------
    robot : RobotModel
        Footprint and kinematic limits (the real ones: MPPI clips to them).
    dt : float
        Model and control step (s); the horizon is ``time_steps * dt``.
    batch_size : int
        Sampled sequences per step, K (3 .. 100000).
    time_steps : int
        Horizon steps, T (1 .. 500).
    temperature : float
        Softmax temperature (> 0); lower follows the best samples more greedily.
    v_std, omega_std : float
        Noise standard deviation per step (m/s, rad/s).
    safety_margin : float
        Footprint clearance (m) every predicted pose must keep.
    sg_window, sg_order : int
        Savitzky-Golay window (odd; 1 = no smoothing) and polynomial order (< window).
    repulsion_distance : float
        Clearance (m) below which the obstacle critic repels.
    collision_cost : float
        Obstacle-critic cost of a rollout that comes within the margin at step ``hit``, times
        ((T - hit) / T)^2 (the sooner the dearer; in the first step ``inf``), see
        :class:`~groundnav.control.mppi_critics.ObstacleCritic`.
    inflation_radius, cost_scaling_factor : float
        The graded cost (ROS inflation layer) of the cost critic.
    goal_threshold : float
        Distance (m) to the goal within which the goal critics replace the path critics.
    arrival_radius : float
        On the final goal, poses after the first within this radius are not collision-checked
        (the run ends there); 0 disables.
    lookahead : float
        Arc length (m) of the path-follow target; 0 = max_speed x horizon.
    path_align_stride : int
        Every how many poses the path-align critic measures.
    *_weight : float
        The critics' weights (0 .. 1e6).
    seed : int
        Seed of the noise generator (re-seeded at ``reset()``).
    parallel : bool
        Split the samples of the compiled pass over numba's threads: the same result, faster
        on idle cores, slower on oversubscribed ones (a shared machine, parallel sweeps).
    prediction : bool
        Check each rollout step against the tracked moving discs' constant-velocity
        predictions at that step's time (False: against where they are now, standing still).
    prediction_horizon : float
        Seconds ahead the predictions are trusted (s, > 0).
    prediction_inflation_rate : float
        Growth of a predicted disc's radius per second of prediction (m/s, >= 0).
    """

    robot: RobotModel = field(default_factory=RobotModel)
    dt: float = 0.1
    batch_size: int = 2000
    time_steps: int = 30
    temperature: float = 0.3
    v_std: float = 0.3
    omega_std: float = 0.6
    safety_margin: float = 0.02
    sg_window: int = 9
    sg_order: int = 3
    repulsion_distance: float = 0.3
    collision_cost: float = 20.0
    inflation_radius: float = 0.55
    cost_scaling_factor: float = 3.0
    goal_threshold: float = 1.4
    arrival_radius: float = 0.0
    lookahead: float = 0.0
    path_align_stride: int = 3
    obstacle_weight: float = 1.0
    cost_weight: float = 3.0
    path_follow_weight: float = 5.0
    path_align_weight: float = 3.0
    goal_weight: float = 5.0
    goal_angle_weight: float = 1.0
    prefer_forward_weight: float = 5.0
    constraint_weight: float = 2.0
    seed: int = 0
    parallel: bool = False
    prediction: bool = True
    prediction_horizon: float = 3.0
    prediction_inflation_rate: float = 0.1

    def __post_init__(self) -> None:
        if not isinstance(self.robot, RobotModel):
            raise ConfigError(f"robot must be a RobotModel, got {type(self.robot).__name__}")
        put = object.__setattr__
        put(self, "dt", _float_in("dt", self.dt, 0.0, 10.0, open_lo=True))
        put(self, "batch_size", _int_in("batch_size", self.batch_size, 3, 100_000))
        put(self, "time_steps", _int_in("time_steps", self.time_steps, 1, 500))
        put(self, "temperature", _float_in("temperature", self.temperature, 0.0, 1e6,
                                           open_lo=True))
        for name in ("v_std", "omega_std"):
            put(self, name, _float_in(name, getattr(self, name), 0.0, 100.0))
        for name in ("safety_margin", "arrival_radius", "lookahead", "collision_cost"):
            put(self, name, _float_in(name, getattr(self, name), 0.0, 1000.0))
        for name in ("repulsion_distance", "inflation_radius", "cost_scaling_factor",
                     "goal_threshold"):
            put(self, name, _float_in(name, getattr(self, name), 0.0, 1000.0, open_lo=True))
        window = _int_in("sg_window", self.sg_window, 1, 99)
        if window % 2 == 0:
            raise ConfigError(f"sg_window must be odd (1 = no smoothing), got {window}")
        put(self, "sg_order", _int_in("sg_order", self.sg_order, 0, max(window - 1, 0)))
        put(self, "path_align_stride", _int_in("path_align_stride", self.path_align_stride,
                                               1, 500))
        for name in WEIGHTS:
            put(self, name, _float_in(name, getattr(self, name), 0.0, 1e6))
        put(self, "seed", _int_in("seed", self.seed, 0, 2**63 - 1))
        if not isinstance(self.parallel, (bool, np.bool_)):
            raise ConfigError(f"parallel must be true or false, got {self.parallel!r}")
        pred = prediction_settings(self)  # validated where every controller's are
        put(self, "prediction_horizon", pred.prediction_horizon)
        put(self, "prediction_inflation_rate", pred.prediction_inflation_rate)

    @property
    def motion_prediction(self) -> PredictionSettings:
        """The ``prediction*`` fields as the shared :class:`PredictionSettings`."""
        return prediction_settings(self)

    @property
    def horizon(self) -> float:
        """Prediction horizon (s)."""
        return self.time_steps * self.dt


WEIGHTS = ("obstacle_weight", "cost_weight", "path_follow_weight", "path_align_weight",
           "goal_weight", "goal_angle_weight", "prefer_forward_weight", "constraint_weight")

#: The names ``local_planner.params`` may set for MPPI.
PARAM_NAMES = tuple(f.name for f in fields(MPPIConfig) if f.name not in ("robot", "dt"))


def path_ahead(xy: np.ndarray, path: np.ndarray, search: float) -> np.ndarray:
    """The path from the robot on: the robot's position, its projection on the nearest
    segment among the path's first ``search`` m, then the points after that segment.

    Examples
    --------
    >>> path_ahead(np.array([1.2, 0.5]), np.array([[0.0, 0], [1, 0], [2, 0], [3, 0]]), 10.0)
    array([[1.2, 0.5],
           [1.2, 0. ],
           [2. , 0. ],
           [3. , 0. ]])
    """
    seg = np.diff(path, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    n = max(int(np.searchsorted(np.cumsum(length), search)) + 1, 1)
    a, e = path[:-1][:n], seg[:n]
    ll = np.maximum((e * e).sum(axis=1), 1e-18)
    f = np.clip(((xy - a) * e).sum(axis=1) / ll, 0.0, 1.0)
    proj = a + f[:, None] * e
    j = int(np.argmin(np.hypot(*(proj - xy).T)))
    return np.vstack([xy, proj[j], path[j + 1:]])


def _cheapest(c: np.ndarray, n: int) -> np.ndarray:
    """Indices of the ``n`` smallest of ``c``, in the order of a stable argsort (ties by
    index), without sorting all of ``c``."""
    if len(c) <= n:
        return np.argsort(c, kind="stable")
    near = np.flatnonzero(c <= np.partition(c, n - 1)[n - 1])
    return near[np.argsort(c[near], kind="stable")][:n]


def savgol_weights(window: int, order: int) -> np.ndarray:
    """Savitzky-Golay smoothing weights: the least-squares polynomial of degree ``order``
    through ``window`` equally spaced samples, evaluated at the centre (A. Savitzky, M. J. E.
    Golay, Anal. Chem. 36(8), 1964).

    Examples
    --------
    >>> (savgol_weights(5, 2) * 35).round(6).tolist()  # the classic 5-point quadratic
    [-3.0, 12.0, 17.0, 12.0, -3.0]
    """
    m = window // 2
    a = np.vander(np.arange(-m, m + 1, dtype=float), order + 1, increasing=True)
    return np.linalg.pinv(a)[0]


@dataclass(frozen=True)
class MPPIEvaluation:
    """Why MPPI chose what it chose.

    Attributes
    ----------
    trajectories : (K, T, 3)
        Every sample's rollout.
    cost : (K,)
        Weighted critic sum (``inf`` inadmissible).
    scores : dict of str to (K,)
        Each critic's unweighted score.
    admissible : (K,) bool
        Finite cost.
    sequence : (T, 2)
        The chosen (v, omega) sequence (its first control is the command).
    best_trajectory : (T, 3)
        Its rollout.
    chosen : int
        -1 for the weighted mean, else the index of the sample used instead.
    stopped : bool
        Nothing was admissible; the planner brakes.
    reason : str
        How the sequence was chosen.
    note : str or None
        Something the run's events should record (the path fallback), once per run.
    """

    trajectories: np.ndarray
    cost: np.ndarray
    scores: dict[str, np.ndarray]
    admissible: np.ndarray
    sequence: np.ndarray
    best_trajectory: np.ndarray
    chosen: int
    stopped: bool = False
    reason: str = "softmax-weighted mean of the admissible samples"
    note: str | None = None


class MPPIPlanner:
    """The MPPI local planner (a :class:`~groundnav.control.LocalPlanner`); see the module doc.

    Examples
    --------
    >>> import groundnav as gn
    >>> mppi = MPPIPlanner(MPPIConfig(batch_size=200, time_steps=20))
    >>> twist, ev = mppi.command(gn.Pose(0, 0, 0), gn.Twist(0, 0), (5.0, 0.0), [[2.5, 2.0]])
    >>> ev.trajectories.shape, 0 < twist.v <= 0.2 + 1e-9, ev.note is not None
    ((200, 20, 3), True, True)
    """

    def __init__(self, config: MPPIConfig | None = None) -> None:
        cfg = MPPIConfig() if config is None else config
        if not isinstance(cfg, MPPIConfig):
            raise ConfigError(f"config must be an MPPIConfig, got {type(cfg).__name__}")
        self.config = cfg
        self.robot = cfg.robot
        lim = cfg.robot.limits
        self._limits = np.array([lim.min_speed, lim.max_speed, lim.max_yaw_rate,
                                 lim.max_accel, lim.max_delta_yaw_rate])
        r = cfg.robot
        self._geom = np.array([0.0 if r.shape == "circle" else 1.0, r.radius,
                               0.5 * r.length, 0.5 * r.width, r.footprint_radius, 0.0])
        self._cutoff = max(cfg.repulsion_distance,
                           cfg.inflation_radius - r.inscribed_radius, cfg.safety_margin) + 0.05
        lookahead = cfg.lookahead or lim.max_speed * cfg.horizon
        self.critics: tuple[MPPICritic, ...] = (
            ObstacleCritic(cfg.obstacle_weight, cfg.repulsion_distance, cfg.collision_cost),
            CostCritic(cfg.cost_weight, cfg.inflation_radius, cfg.cost_scaling_factor),
            PathFollowCritic(cfg.path_follow_weight, lookahead, cfg.goal_threshold),
            PathAlignCritic(cfg.path_align_weight, lookahead + 1.0, cfg.path_align_stride,
                            cfg.goal_threshold),
            GoalCritic(cfg.goal_weight, cfg.goal_threshold),
            GoalAngleCritic(cfg.goal_angle_weight, cfg.goal_threshold,
                            max(cfg.arrival_radius, 0.25)),
            PreferForwardCritic(cfg.prefer_forward_weight),
            ConstraintCritic(cfg.constraint_weight),
        )
        vs = np.unique(np.r_[np.linspace(lim.min_speed, lim.max_speed, 5), 0.0])
        ws = np.linspace(-lim.max_yaw_rate, lim.max_yaw_rate, 9)
        arcs = np.array([(v, w) for v in vs for w in ws])
        self._arcs = arcs[: max(cfg.batch_size - 1, 0)]
        self._std = np.array([cfg.v_std, cfg.omega_std])
        self._sg = savgol_weights(cfg.sg_window, min(cfg.sg_order, cfg.sg_window - 1))
        self._cache: tuple[object, ObstacleHash, Costmap | None] | None = None
        self.reset()

    def reset(self) -> None:
        """Re-seed the noise, forget the warm start, the history and the notes said."""
        cfg = self.config
        self._rng = np.random.default_rng(cfg.seed)
        self._mean: np.ndarray | None = None
        self._history = np.zeros((max(cfg.sg_window // 2, 1), 2))
        self._noted = False
        for c in self.critics:
            c.reset()

    # ------------------------------------------------------------------ obstacles
    def _obstacles(self, obs: object) -> tuple[ObstacleHash, Costmap | None]:
        """The hash (and costmap) of ``obs``, rebuilt only when the object changes."""
        if self._cache is not None and self._cache[0] is obs:
            return self._cache[1], self._cache[2]
        cell = max(self.robot.footprint_radius + self._cutoff, 0.05)
        costmap = None
        if isinstance(obs, GridObstacles):  # first: it is a PointObstacles too
            g = obs.grid
            blocked = g.occupied if g.unknown is None else (g.occupied | g.unknown)
            rows, cols = np.nonzero(blocked)
            xs, ys = g.cell_to_world(rows, cols)
            pts = np.column_stack([np.atleast_1d(xs), np.atleast_1d(ys)])
            x0, y0 = g.origin
            bounds = (x0, y0, x0 + g.cols * g.resolution, y0 + g.rows * g.resolution)
            h = ObstacleHash(pts, 0.5 * math.sqrt(2.0) * g.resolution, cell, bounds)
            costmap = Costmap(g, self.robot.inscribed_radius,
                              max(self.config.inflation_radius, self.robot.inscribed_radius),
                              self.config.cost_scaling_factor)
        elif isinstance(obs, PointObstacles):
            h = ObstacleHash(obs.points, obs.radius, cell)
        else:
            raise ConfigError("mppi needs PointObstacles, GridObstacles, an OccupancyGrid or "
                              f"(N, 2) points, got {type(obs).__name__}")
        self._cache = (obs, h, costmap)
        return h, costmap

    # ------------------------------------------------------------------ one step
    def command(
        self,
        pose: Pose,
        twist: Twist,
        goal: tuple[float, float] | np.ndarray,
        obstacles: object,
        path: np.ndarray | None = None,
        *,
        stop_at_goal: bool = False,
        moving: MovingObstacles | None = None,
    ) -> tuple[Twist, MPPIEvaluation]:
        """The next command and the evaluation behind it (see the module docstring).

        ``stop_at_goal`` (the navigator sets it on the final goal) enables ``arrival_radius``.
        ``moving``: tracked moving discs; a sample whose rollout comes within ``safety_margin``
        of their predictions (``prediction*`` settings) is inadmissible.
        Raises ConfigError (one line) for a non-finite or out-of-range pose, twist, goal or
        path, before any work.
        """
        _check_state(pose, twist)
        g, p = _check_goal_path(goal, path)
        cfg = self.config
        obs = as_obstacles(obstacles)
        hashed, costmap = self._obstacles(obs)
        xy = np.array([pose.x, pose.y])
        note = None
        if p is None or len(p) < 2:
            end = g if p is None or len(p) == 0 else p[-1]
            route = np.vstack([xy, end])
            if not self._noted:
                note, self._noted = NO_PATH_NOTE, True
        else:
            route = path_ahead(xy, p, 2.0 * self.robot.limits.max_speed * cfg.horizon + 1.0)
        state = np.array([pose.x, pose.y, pose.yaw, twist.v, twist.omega])
        arrive = cfg.arrival_radius if stop_at_goal else 0.0
        goal3 = np.array([route[-1, 0], route[-1, 1], arrive * arrive])

        mean = self._warm_start(twist)
        k, n_t = cfg.batch_size, cfg.time_steps
        fixed = [mean[None], np.broadcast_to(self._arcs[:, None, :], (len(self._arcs), n_t, 2))]
        if k >= 1 + len(self._arcs) + len(PURSUIT_LOOKAHEADS):
            fixed.append(pursuit_sequences(state, self._limits, cfg.dt, n_t, route,
                                           PURSUIT_LOOKAHEADS))
        raw, u, traj, clear, slack, hit, sums = sample_evaluate(
            state, np.concatenate(fixed), mean, self._std, self._rng.bit_generator.random_raw(),
            k, self._limits, cfg.dt, hashed, self._geom_of(hashed), cfg.safety_margin, goal3,
            self._cutoff, cfg.parallel, cfg.repulsion_distance)
        ctx = MPPIContext(state[:3].copy(), route[-1].copy(), route, raw, u, clear, slack, hit,
                          self.robot, cfg.dt, costmap, sums, cfg.repulsion_distance)
        scores, cost = self._score(ctx, traj)
        if moving is not None and len(moving):
            ahead = self._predicted(moving, state[:3], traj)
            scores["moving"] = ahead
            cost[ahead <= cfg.safety_margin] = np.inf
        admissible = np.isfinite(cost)
        seq, seq_traj, chosen = self._select(state, u, traj, cost, admissible, hashed, goal3)
        stopped = seq is None
        if stopped:
            seq, seq_traj = self._brake(state, twist, hashed, goal3)
            reason = ("no sample can take a step and still brake clear: braking along the "
                      "braking sequence with the most clearance")
        elif chosen < 0:
            reason = "softmax-weighted mean of the admissible samples"
        else:
            reason = (f"braking after the weighted mean's first step is not clear: sample "
                      f"{chosen} instead")
        self._mean = seq
        self._history = np.vstack([self._history[1:], seq[:1]])
        cmd = Twist(float(seq[0, 0]), float(seq[0, 1]))
        for c in self.critics:
            c.debrief(cmd)
        ev = MPPIEvaluation(traj, cost, scores, admissible, seq, seq_traj, chosen, stopped,
                            reason, note)
        return cmd, ev

    def _predicted(self, moving: MovingObstacles, pose: np.ndarray,
                   traj: np.ndarray) -> np.ndarray:
        """(K,) clearance of the rollouts against the moving discs' predictions (a snapshot
        of them standing still when ``prediction`` is off)."""
        cfg = self.config
        return predicted_clearance(moving, pose, traj, self.robot, cfg.dt,
                                   cfg.prediction_horizon, cfg.prediction_inflation_rate,
                                   predict=cfg.prediction)

    def _geom_of(self, hashed: ObstacleHash) -> np.ndarray:
        geom = self._geom.copy()
        geom[5] = hashed.radius
        return geom

    def _warm_start(self, twist: Twist) -> np.ndarray:
        """The previous sequence shifted by one step, or the current twist held."""
        n_t = self.config.time_steps
        if self._mean is None:
            self._history[:] = (twist.v, twist.omega)
            return np.tile([twist.v, twist.omega], (n_t, 1)).astype(float)
        return np.vstack([self._mean[1:], self._mean[-1:]])

    def _score(self, ctx: MPPIContext, traj: np.ndarray) -> tuple[dict, np.ndarray]:
        for c in self.critics:
            c.prepare(ctx)
        scores: dict[str, np.ndarray] = {}
        cost = np.zeros(len(traj))
        for c in self.critics:
            s = c.score(traj)
            scores[c.name] = s
            if c.weight != 0.0:
                cost += c.weight * s
            else:
                cost[np.isinf(s)] = np.inf
        return scores, cost

    def _smooth(self, seq: np.ndarray) -> np.ndarray:
        """Savitzky-Golay smoothing along time, the executed history padded in front and the
        last control repeated behind."""
        m = len(self._sg) // 2
        if m == 0:
            return seq
        pad = np.vstack([self._history[-m:], seq, np.repeat(seq[-1:], m, axis=0)])
        out = np.empty_like(seq)
        for j in range(2):
            out[:, j] = np.convolve(pad[:, j], self._sg[::-1], mode="valid")
        return out

    def _select(self, state: np.ndarray, u: np.ndarray, traj: np.ndarray, cost: np.ndarray,
                admissible: np.ndarray, hashed: ObstacleHash, goal3: np.ndarray
                ) -> tuple[np.ndarray | None, np.ndarray | None, int]:
        """The smoothed softmax mean if braking right after its first step stays clear, else
        the cheapest of the best ``SAFETY_CANDIDATES`` samples for which it does; (None, None,
        -1) when none does. Returns the (clipped) sequence, its rollout and -1 for the mean or
        the sample index.

        Braking (v and omega to 0 at the acceleration limits) is one of the next step's
        deterministic samples, so with the obstacles unchanged the next step always has an
        admissible way to stop: no executed step collides with what the robot knows.
        """
        cfg = self.config
        if not admissible.any():
            return None, None, -1
        idx = np.flatnonzero(admissible)
        c = cost[idx]
        w = np.exp(-(c - c.min()) / cfg.temperature)
        mean = self._smooth(np.tensordot(w / w.sum(), u if len(idx) == len(u) else u[idx],
                                         axes=1))
        best = idx[_cheapest(c, SAFETY_CANDIDATES)]
        cands = np.zeros((len(best) + 2, cfg.time_steps, 2))
        cands[0] = mean
        cands[1, 0] = mean[0]
        cands[2:, 0] = u[best, 0]
        cu, ctraj, _, slack, _ = evaluate(state, cands, self._limits, cfg.dt, hashed,
                                          self._geom_of(hashed), cfg.safety_margin, goal3,
                                          self._cutoff)
        if slack[1] > 0.0:
            return cu[0], ctraj[0], -1
        ok = np.flatnonzero(slack[2:] > 0.0)
        if ok.size == 0:
            return None, None, -1
        k = int(best[ok[0]])
        return u[k], traj[k], k

    def _brake(self, state: np.ndarray, twist: Twist, hashed: ObstacleHash,
               goal3: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Full braking of v with omega braked, held, or turned hard either way: the candidate
        whose rollout keeps the most clearance."""
        n_t, wmax = self.config.time_steps, self._limits[2]
        cands = np.zeros((4, n_t, 2))
        cands[1, :, 1] = twist.omega
        cands[2, :, 1] = wmax
        cands[3, :, 1] = -wmax
        u, traj, _, slack, _ = evaluate(state, cands, self._limits, self.config.dt, hashed,
                                        self._geom_of(hashed), 0.0, goal3, self._cutoff)
        best = int(np.argmax(slack))
        return u[best], traj[best]


def mppi_config(scenario) -> MPPIConfig:  # noqa: ANN001 - a Scenario (kept import-light)
    """The MPPI configuration a scenario describes: limits and footprint from ``robot``,
    ``dt`` from ``local_planner.dt``, the seed from ``seed``, ``arrival_radius`` from
    ``navigation.goal_tolerance`` and everything else from ``local_planner.params``
    (:data:`PARAM_NAMES`). DWA's own fields (objective, resolutions, predict_time, gains) are
    not used.

    Raises
    ------
    ConfigError
        For an unknown ``params`` key or a value out of range (naming the field).
    """
    r, lp = scenario.robot, scenario.local_planner
    robot = RobotModel(
        limits=KinematicLimits(
            max_speed=r.max_speed, min_speed=r.min_speed,
            max_yaw_rate=math.radians(r.max_yaw_rate_deg), max_accel=r.max_accel,
            max_delta_yaw_rate=math.radians(r.max_delta_yaw_rate_deg)),
        shape=r.shape, radius=r.radius, length=r.length, width=r.width)
    unknown = sorted(set(lp.params) - set(PARAM_NAMES))
    if unknown:
        raise ConfigError(f"local_planner.params has unknown key(s) {unknown} for mppi; valid "
                          f"keys are: {sorted(PARAM_NAMES)}")
    kwargs = {"robot": robot, "dt": lp.dt, "seed": scenario.seed,
              "arrival_radius": 0.9 * scenario.navigation.goal_tolerance}
    kwargs.update(lp.params)
    try:
        return MPPIConfig(**kwargs)
    except ConfigError as exc:
        key = str(exc).split(" ", 1)[0]
        if key in lp.params:
            raise ConfigError(f"local_planner.params.{exc}") from None
        raise


def from_scenario(scenario) -> MPPIPlanner:  # noqa: ANN001 - a Scenario
    """The MPPI controller a scenario describes (the ``"mppi"`` controller factory).

    Examples
    --------
    >>> import groundnav as gn
    >>> from_scenario(gn.get_scenario("dwa-field")).config.batch_size
    2000
    """
    return MPPIPlanner(mppi_config(scenario))
