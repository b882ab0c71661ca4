"""Trace: everything one simulated run recorded, its Outcome and its summary metrics."""

from __future__ import annotations

import enum
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path as FsPath

import numpy as np

from groundnav.geometry import point_to_polyline_distance
from groundnav.sim.scan import ScanGeometry


class Outcome(str, enum.Enum):
    """How a run ended; every run ends in exactly one of these.

    A ``str`` enum, so an outcome compares equal to its value and serialises as it.

    Examples
    --------
    >>> Outcome("reached") is Outcome.REACHED, Outcome.NO_PATH == "no_path"
    (True, True)
    """

    REACHED = "reached"
    COLLISION = "collision"
    TIMEOUT = "timeout"
    STUCK = "stuck"
    NO_PATH = "no_path"


@dataclass
class Event:
    """Something that happened during a run (replan, recovery, sensing, sub-goal reached).

    ``time`` is the sim time in s, ``kind`` a short tag, ``message`` one line for people.
    """

    time: float
    kind: str
    message: str


@dataclass
class Metrics:
    """Summary numbers of a run (SI units).

    ``mean_step_ms`` is the mean wall time of a control step (sense, plan, command, move)
    without the first one, which in a fresh process includes compiling the kernels.

    ``time`` is sim time (s); ``path_length``, ``min_clearance`` and ``max_path_deviation`` are
    in m; ``plan_cost`` is the initial global path's cost in m (None without a global planner).
    ``collision_kind`` is ``""`` without a collision, ``"robot_moving"`` when the robot drove
    into something, ``"robot_stopped"`` when a moving obstacle ran into the stopped robot.
    """

    outcome: str
    time: float
    steps: int
    path_length: float
    min_clearance: float
    collisions: int
    mean_step_ms: float
    replans: int = 0
    recoveries: int = 0
    subgoals_reached: int = 0
    sensed_unknown: int = 0
    max_path_deviation: float = 0.0
    plan_cost: float | None = None
    plan_expanded: int | None = None
    reason: str = ""
    collision_kind: str = ""

    def as_dict(self) -> dict:
        """The fields as a plain dict (non-finite floats kept; see :meth:`Trace.summary`)."""
        return asdict(self)


@dataclass
class Trace:
    """A run, step by step.

    Arrays are indexed by step ``k`` (``times[k]``, ``poses[k]`` = pose at that time). Obstacles are
    point sets in metres: ``known_obstacles`` were on the global map, ``unknown_obstacles`` only in
    the true world; ``unknown_sensed_step[i]`` is the first step at which unknown obstacle ``i`` was
    sensed (-1: never). ``global_paths`` lists ``(step, points)`` for the initial plan and every
    replan; ``subgoals[k]`` is the sub-goal DWA steered to at step k and ``subgoal_queue[k]`` the
    remaining ones. ``predicted[k]`` is DWA's chosen trajectory (T, 3); ``samples[k]``, when
    recorded, holds (trajectories (K, T, 3), total cost (K,)) of all sampled trajectories and
    ``sample_critics[k]`` why: ``{"chosen": i, "weights": {critic: w}, "scores": {critic: (K,)
    unweighted score}}`` (None for a step a recovery behaviour drove). ``scans[k]``, when
    recorded, is the laser scan (ranges in m, ``inf``: no return) taken at step k from
    ``poses[k]`` with the beams of ``scan_geometry``.
    recorded, holds (trajectories (K, T, 3), total cost (K,)) of all sampled trajectories.
    Moving discs: ``mover_radii`` (M,) m and ``mover_positions[k]`` (M, 2), their true centres
    at ``times[k]``; ``track_rows`` (R, 7) holds what the controller was told at each step, one
    row per track: step, track id, x, y (m), vx, vy (m/s), radius (m) (:meth:`tracks_at`).

    Header fields: ``dt`` (s), ``start`` (x, y, yaw) in m and rad, ``goal`` (m),
    ``goal_tolerance``, ``robot_radius`` and ``obstacle_radius`` (m), ``robot_rect`` (length,
    width) in m for rectangular robots, ``sensor_range`` (m, None: no sensor). Runs fill traces
    through a :class:`TraceRecorder`.
    """

    name: str
    outcome: Outcome
    reason: str
    dt: float
    start: tuple[float, float, float]
    goal: tuple[float, float]
    goal_tolerance: float
    robot_radius: float
    robot_rect: tuple[float, float] | None = None
    times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    poses: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    twists: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    clearances: np.ndarray = field(default_factory=lambda: np.zeros(0))
    known_obstacles: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    unknown_obstacles: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    obstacle_radius: float = 0.0
    unknown_sensed_step: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    sensor_range: float | None = None
    grid: object | None = None
    global_paths: list[tuple[int, np.ndarray]] = field(default_factory=list)
    subgoals: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    subgoal_queue: list[np.ndarray] = field(default_factory=list)
    predicted: list[np.ndarray] = field(default_factory=list)
    samples: list[tuple[np.ndarray, np.ndarray] | None] = field(default_factory=list)
    sample_critics: list[dict | None] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    metrics: Metrics | None = None
    step_ms: np.ndarray = field(default_factory=lambda: np.zeros(0))
    scan_geometry: ScanGeometry | None = None
    scans: list[np.ndarray] = field(default_factory=list)
    mover_radii: np.ndarray = field(default_factory=lambda: np.zeros(0))
    mover_positions: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 2)))
    track_rows: np.ndarray = field(default_factory=lambda: np.zeros((0, 7)))

    def tracks_at(self, step: int) -> np.ndarray:
        """(N, 6) rows id, x, y, vx, vy, radius of the tracks the controller had at ``step``."""
        rows = self.track_rows
        return rows[rows[:, 0] == step, 1:] if len(rows) else np.zeros((0, 6))

    @property
    def steps(self) -> int:
        """Number of control steps (one less than the recorded states)."""
        return max(len(self.times) - 1, 0)

    @property
    def initial_path(self) -> np.ndarray | None:
        """The first global path (N, 2) in m, or None when nothing was planned."""
        return self.global_paths[0][1] if self.global_paths else None

    def summary(self) -> dict:
        """The run summary as a JSON-ready dict (what ``--json`` prints).

        Non-finite numbers become ``None`` (JSON null): e.g. ``min_clearance`` of a run with no
        obstacles at all is infinite, which strict JSON cannot represent.

        Examples
        --------
        >>> import groundnav as gn
        >>> s = gn.run(gn.get_scenario("subgoal-12x12")).summary()
        >>> s["outcome"], s["collisions"], s["replans"] > 0
        ('reached', 0, True)
        """
        if not self.metrics:
            return {"outcome": self.outcome.value}
        return {
            k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in self.metrics.as_dict().items()
        }

    def to_bag(self, path: str | FsPath, costmap: object | None = None) -> FsPath:
        """Write the run as a rosbag2 MCAP file (see :func:`groundnav.ros.bag.write_bag`; needs
        the optional extra ``ros``). Record scans (``record_scan``) for ``/scan`` and samples
        for ``/candidates``."""
        from groundnav.registry import EXPORTERS

        # the ROS layer sits above the simulation: the core registry names its writer
        return EXPORTERS.get("bag")(self, path, costmap)

    def save(self, path: str | FsPath) -> None:
        """Write the trace to a compressed ``.npz`` (arrays) with a JSON header.

        Parameters
        ----------
        path : str or pathlib.Path
            Output file (numpy adds ``.npz`` when missing). Predictions, samples and the grid
            are not written.

        Raises
        ------
        OSError
            If the file cannot be written.

        Examples
        --------
        See :class:`TraceRecorder` for a save/load round trip.
        """
        header = {
            "name": self.name,
            "outcome": self.outcome.value,
            "reason": self.reason,
            "dt": self.dt,
            "start": list(self.start),
            "goal": list(self.goal),
            "goal_tolerance": self.goal_tolerance,
            "robot_radius": self.robot_radius,
            "robot_rect": list(self.robot_rect) if self.robot_rect else None,
            "obstacle_radius": self.obstacle_radius,
            "sensor_range": self.sensor_range,
            "metrics": self.metrics.as_dict() if self.metrics else None,
            "events": [asdict(e) for e in self.events],
            "global_path_steps": [int(s) for s, _ in self.global_paths],
        }
        arrays = {
            "times": self.times,
            "poses": self.poses,
            "twists": self.twists,
            "clearances": self.clearances,
            "known_obstacles": self.known_obstacles,
            "unknown_obstacles": self.unknown_obstacles,
            "unknown_sensed_step": self.unknown_sensed_step,
            "subgoals": self.subgoals,
            "mover_radii": self.mover_radii,
            "mover_positions": self.mover_positions,
            "track_rows": self.track_rows,
        }
        for i, (_, pts) in enumerate(self.global_paths):
            arrays[f"global_path_{i}"] = pts
        np.savez_compressed(path, header=np.array(json.dumps(header)), **arrays)

    @classmethod
    def load(cls, path: str | FsPath) -> Trace:
        """Read a trace written by :meth:`save` (predictions and samples are not stored).

        Parameters
        ----------
        path : str or pathlib.Path
            A file written by :meth:`save`.

        Returns
        -------
        Trace
        """
        with np.load(path, allow_pickle=False) as data:
            h = json.loads(str(data["header"]))
            paths = [
                (s, data[f"global_path_{i}"]) for i, s in enumerate(h["global_path_steps"])
            ]
            metrics = Metrics(**h["metrics"]) if h["metrics"] else None
            return cls(
                name=h["name"],
                outcome=Outcome(h["outcome"]),
                reason=h["reason"],
                dt=h["dt"],
                start=tuple(h["start"]),
                goal=tuple(h["goal"]),
                goal_tolerance=h["goal_tolerance"],
                robot_radius=h["robot_radius"],
                robot_rect=tuple(h["robot_rect"]) if h["robot_rect"] else None,
                obstacle_radius=h["obstacle_radius"],
                sensor_range=h["sensor_range"],
                times=data["times"],
                poses=data["poses"],
                twists=data["twists"],
                clearances=data["clearances"],
                known_obstacles=data["known_obstacles"],
                unknown_obstacles=data["unknown_obstacles"],
                unknown_sensed_step=data["unknown_sensed_step"],
                subgoals=data["subgoals"],
                global_paths=paths,
                events=[Event(**e) for e in h["events"]],
                metrics=metrics,
                **{k: data[k] for k in ("mover_radii", "mover_positions", "track_rows")
                   if k in data.files},
            )


class TraceRecorder:
    """Collects a run step by step and ends it with exactly one :class:`Outcome`.

    The navigator calls :meth:`step` once per control step and :meth:`finish` once; a second
    ``finish`` raises, so no run can end twice or be reported half-written.

    Parameters
    ----------
    trace : Trace
        The trace to fill (its header fields already set).
    record_samples : bool
        Keep every step's sampled trajectories and costs (memory-hungry; for animations).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> trace = Trace("demo", Outcome.TIMEOUT, "", 0.1, (0.0, 0.0, 0.0), (1.0, 0.0), 0.2, 0.3)
    >>> rec = TraceRecorder(trace)
    >>> rec.state((0.0, 0.0, 0.0), (0.0, 0.0), 1.0)  # the start
    >>> for x, ms in ((0.05, 2.0), (0.15, 1.0)):
    ...     rec.step((x, 0.0, 0.0), (0.5, 0.0), 0.8, ms, (1.0, 0.0), np.zeros((0, 2)),
    ...              np.zeros((1, 3)))
    >>> tr = rec.finish(Outcome.TIMEOUT, "time limit", sensed_step=np.zeros(0, dtype=int),
    ...                 reference_path=None)
    >>> tr.steps, tr.metrics.path_length, tr.metrics.min_clearance, tr.metrics.mean_step_ms
    (2, 0.15, 0.8, 1.0)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     tr.save(pathlib.Path(d) / "run.npz")
    ...     back = Trace.load(pathlib.Path(d) / "run.npz")
    >>> back.outcome, back.poses[-1].tolist(), back.metrics == tr.metrics
    (<Outcome.TIMEOUT: 'timeout'>, [0.15, 0.0, 0.0], True)
    """

    def __init__(self, trace: Trace, record_samples: bool = False) -> None:
        self.trace = trace
        self.record_samples = record_samples
        self.poses: list[np.ndarray] = []
        self.twists: list[tuple[float, float]] = []
        self.clearances: list[float] = []
        self.step_ms: list[float] = []
        self.subgoals: list[np.ndarray] = []
        self.replans = 0
        self.recoveries = 0
        self.finished = False
        self._tracks: list[np.ndarray] = []

    def event(self, time: float, kind: str, message: str) -> None:
        """Record that something happened at sim time ``time`` (s)."""
        self.trace.events.append(Event(time, kind, message))

    def tracks(self, step: int, moving: object) -> None:
        """Record the moving obstacles (a :class:`~groundnav.control.obstacles.MovingObstacles`)
        the controller is given at ``step``."""
        n = len(moving)  # type: ignore[arg-type]
        if n:
            rows = np.column_stack([np.full(n, step), moving.ids, moving.positions,  # type: ignore[attr-defined]
                                    moving.velocities, moving.radii])  # type: ignore[attr-defined]
            self._tracks.append(rows)

    def global_path(self, step: int, points: np.ndarray) -> None:
        """Record a global path adopted at ``step`` (the first one is the initial plan)."""
        self.trace.global_paths.append((step, np.array(points, dtype=float, copy=True)))

    def scan(self, ranges: np.ndarray) -> None:
        """Record the laser scan of the current step (taken before it moves)."""
        self.trace.scans.append(np.asarray(ranges, dtype=float))

    def state(self, pose: np.ndarray, twist: tuple[float, float], clearance: float) -> None:
        """Record a pose (x, y, yaw), the twist (v, omega) that led to it and its clearance."""
        self.poses.append(np.asarray(pose, dtype=float))
        self.twists.append((float(twist[0]), float(twist[1])))
        self.clearances.append(float(clearance))

    def step(
        self,
        pose: np.ndarray,
        twist: tuple[float, float],
        clearance: float,
        step_ms: float,
        subgoal: np.ndarray,
        queue: np.ndarray,
        predicted: np.ndarray,
        samples: tuple[np.ndarray, np.ndarray] | None = None,
        critics: dict | None = None,
    ) -> None:
        """Record one control step: the new state, its wall time (ms) and what steered it
        (``samples`` and ``critics`` are kept only when recording samples)."""
        self.state(pose, twist, clearance)
        self.step_ms.append(float(step_ms))
        self.subgoals.append(np.asarray(subgoal, dtype=float))
        self.trace.subgoal_queue.append(np.array(queue, copy=True))
        self.trace.predicted.append(predicted)
        if self.record_samples:
            self.trace.samples.append(samples)
            self.trace.sample_critics.append(critics)

    def finish(
        self,
        outcome: Outcome,
        reason: str,
        *,
        sensed_step: np.ndarray,
        reference_path: np.ndarray | None,
        subgoals_reached: int = 0,
        plan_cost: float | None = None,
        plan_expanded: int | None = None,
        collision_kind: str = "",
        movers: object | None = None,
    ) -> Trace:
        """Fill the trace's arrays and metrics and return it (only once).

        ``reference_path`` (N, 2) is what ``max_path_deviation`` measures against (the initial
        global path, or the straight start-goal line).

        Parameters
        ----------
        outcome : Outcome
            How the run ended.
        reason : str
            One line saying why.
        sensed_step : numpy.ndarray
            First step each unknown obstacle was sensed (-1: never).
        reference_path : numpy.ndarray or None
            See above (m).
        subgoals_reached : int
            Sub-goals the run reached.
        plan_cost : float or None
            Initial global path cost (m).
        plan_expanded : int or None
            Nodes the initial global search expanded.
        collision_kind : str
            ``"robot_moving"`` or ``"robot_stopped"`` for a collision (see :class:`Metrics`).
        movers : Movers or None
            The moving discs, to record their true centres at every recorded time.

        Returns
        -------
        Trace

        Raises
        ------
        RuntimeError
            If the run was already finished (a programming error, not bad input).
        """
        if self.finished:
            raise RuntimeError(f"run {self.trace.name!r} already finished as "
                               f"{self.trace.outcome.value}")
        self.finished = True
        tr = self.trace
        poses = np.array(self.poses, dtype=float).reshape(-1, 3)
        n = len(poses)
        tr.times = np.arange(n) * tr.dt
        tr.poses = poses
        tr.twists = np.array(self.twists, dtype=float).reshape(-1, 2)
        tr.clearances = np.asarray(self.clearances, dtype=float)
        tr.step_ms = np.asarray(self.step_ms, dtype=float)
        tr.subgoals = np.array(self.subgoals, dtype=float).reshape(-1, 2)
        tr.unknown_sensed_step = sensed_step
        if movers is not None:
            tr.mover_positions = movers.positions(tr.times)  # type: ignore[attr-defined]
        if self._tracks:
            tr.track_rows = np.vstack(self._tracks)
        tr.outcome = outcome
        tr.reason = reason
        xy = poses[:, :2]
        length = float(np.hypot(*np.diff(xy, axis=0).T).sum()) if n > 1 else 0.0
        dev = 0.0
        if reference_path is not None and len(reference_path) >= 2 and n:
            dev = float(point_to_polyline_distance(xy, reference_path).max())
        tr.metrics = Metrics(
            outcome=outcome.value,
            time=round(float((n - 1) * tr.dt), 6),
            steps=n - 1,
            path_length=round(length, 6),
            min_clearance=round(float(tr.clearances.min()), 6) if len(self.clearances) else 0.0,
            collisions=int(outcome == Outcome.COLLISION),
            mean_step_ms=_mean_step_ms(self.step_ms),
            replans=self.replans,
            recoveries=self.recoveries,
            subgoals_reached=int(subgoals_reached),
            sensed_unknown=int((sensed_step >= 0).sum()),
            max_path_deviation=round(dev, 6),
            plan_cost=None if plan_cost is None else round(float(plan_cost), 6),
            plan_expanded=None if plan_expanded is None else int(plan_expanded),
            reason=reason,
            collision_kind=collision_kind,
        )
        return tr


def _mean_step_ms(step_ms: list[float]) -> float:
    """Mean step time (ms) without the first step (compile time in a fresh process)."""
    warm = step_ms[1:] if len(step_ms) > 1 else step_ms
    return round(float(np.mean(warm)), 4) if warm else 0.0
