"""SubgoalManager: turns a global path into the goals DWA steers to, one at a time."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from groundnav.errors import ConfigError

MODES = ("stride", "lookahead", "final")


@dataclass
class SubgoalManager:
    """Hands out sub-goals along a global path.

    Modes: ``stride`` gives every ``stride``-th waypoint (the goal always kept), but no two
    closer than ``2 * tolerance`` along the path (:func:`_spaced`), and advances when the robot
    is within ``tolerance`` of the current one (or its projection on the path has passed it:
    missed sub-goals are pruned, not chased); ``lookahead`` picks the first path
    point more than ``lookahead`` metres (along the path) beyond the robot's projection on the
    path, pruning passed points; ``final`` (follow_global off) gives only the final goal.
    A sub-goal for which ``blocked(x, y)`` is true is skipped (never the final goal). In
    lookahead mode, ``update(..., sight=...)`` pulls the target back along the path to the
    farthest point the robot sees in a straight line (see :meth:`update`).

    Parameters
    ----------
    goal : tuple of float
        Final goal (x, y) in m.
    mode : str
        ``"stride"``, ``"lookahead"`` or ``"final"``.
    stride : int
        Waypoint spacing in path points (stride mode), >= 1.
    tolerance : float
        Distance in m at which a stride sub-goal counts as reached, > 0.
    lookahead : float
        Distance in m along the path to the lookahead target, > 0.
    path : numpy.ndarray
        (N, 2) global path in m (may be empty: the goal alone).

    Attributes
    ----------
    reached, skipped, passed : int
        Sub-goals reached, skipped (blocked or by recovery) and pruned as passed.

    Raises
    ------
    ConfigError
        If ``mode``, ``stride``, ``tolerance`` or ``lookahead`` is invalid.

    Examples
    --------
    >>> import numpy as np
    >>> path = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0]])
    >>> m = SubgoalManager(goal=(4.0, 0.0), stride=2, tolerance=0.3, path=path)
    >>> m.waypoints.tolist(), m.current().tolist()
    ([[2.0, 0.0], [4.0, 0.0]], [2.0, 0.0])
    >>> m.update((1.9, 0.1)), m.current().tolist(), m.done
    (1, [4.0, 0.0], True)
    """

    goal: tuple[float, float]
    mode: str = "stride"
    stride: int = 1
    tolerance: float = 0.5
    lookahead: float = 1.5
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    index: int = 0
    reached: int = 0
    skipped: int = 0
    passed: int = 0
    _progress: int = 0

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ConfigError(f"subgoal mode must be one of {', '.join(MODES)}, got {self.mode!r}")
        if int(self.stride) < 1:
            raise ConfigError(f"waypoint_stride must be >= 1, got {self.stride!r}")
        if not (self.tolerance > 0 and self.lookahead > 0):
            raise ConfigError(
                f"subgoal_tolerance and lookahead must be > 0, got {self.tolerance!r}, "
                f"{self.lookahead!r}"
            )
        self.set_path(self.path)

    # ------------------------------------------------------------------ path
    def set_path(self, path: np.ndarray | None) -> None:
        """Use a new global path (after planning or replanning); restarts from its beginning.

        Parameters
        ----------
        path : numpy.ndarray or None
            (N, 2) points in m; None or empty means the goal alone.
        """
        pts = np.zeros((0, 2)) if path is None else np.asarray(path, dtype=float).reshape(-1, 2)
        self.path = pts
        self.index = 0
        self._progress = 0
        self.waypoints = self._waypoints(pts)

    def _waypoints(self, pts: np.ndarray) -> np.ndarray:
        goal = np.asarray(self.goal, dtype=float)[None]
        if self.mode == "final" or len(pts) < 2:
            self._wp_index = np.zeros(1, dtype=int)
            return goal
        idx = _spaced(pts, np.arange(self.stride, len(pts), self.stride), 2.0 * self.tolerance)
        if idx.size == 0 or idx[-1] != len(pts) - 1:
            idx = np.append(idx, len(pts) - 1)
        sel = pts[idx]
        if not np.allclose(sel[-1], goal[0]):
            sel = np.vstack([sel, goal])
            idx = np.append(idx, len(pts) - 1)
        self._wp_index = idx
        return sel

    # ------------------------------------------------------------------ queries
    @property
    def done(self) -> bool:
        """True when only the final goal is left."""
        return self.index >= len(self.waypoints) - 1

    def current(self) -> np.ndarray:
        """The sub-goal (x, y) in m DWA should steer to now."""
        return self.waypoints[min(self.index, len(self.waypoints) - 1)]

    def queue(self) -> np.ndarray:
        """The remaining sub-goals after the current one."""
        return self.waypoints[self.index + 1 :]

    def remaining_path(self) -> np.ndarray:
        """The part of the global path not yet passed (for path-following critics)."""
        if len(self.path) == 0:
            return np.asarray(self.goal, dtype=float)[None]
        return self.path[self._progress :]

    def update(
        self,
        xy: tuple[float, float],
        blocked: Callable[[float, float], bool] | None = None,
        sight: Callable[[float, float], bool] | None = None,
    ) -> int:
        """Advance past reached (and blocked) sub-goals; returns how many were reached now.

        Parameters
        ----------
        xy : tuple of float
            Robot position (x, y) in m.
        blocked : callable or None
            ``blocked(x, y) -> bool``; sub-goals it flags are skipped (never the final goal).
        sight : callable or None
            Lookahead mode only: ``sight(x, y) -> bool``, whether the straight line from the
            robot to the path point (x, y) is free. The target is then the farthest path
            point within the lookahead that passes (the plain lookahead target when none
            does): where the path bends round an obstacle, a target behind the obstacle
            would pull a controller that measures straight-line distances (the ``ros``
            objective) against it.

        Returns
        -------
        int
            Sub-goals reached in this call (lookahead mode: path points passed).

        Examples
        --------
        >>> import numpy as np
        >>> path = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0]])
        >>> m = SubgoalManager(goal=(4.0, 0.0), mode="lookahead", lookahead=1.5, path=path)
        >>> m.update((0.0, 0.0)), m.current().tolist()
        (0, [2.0, 0.0])
        >>> m.update((1.2, 0.0)), m.current().tolist()
        (1, [3.0, 0.0])
        """
        p = np.asarray(xy, dtype=float)
        before = self._progress
        if len(self.path) >= 2:
            self._progress = self._project(p)
        if self.mode == "lookahead" and len(self.path) >= 2:
            self._update_lookahead(blocked, sight)
            passed = self._progress - before
            self.reached += passed
            return passed
        reached = 0
        while not self.done:
            wp = self.waypoints[self.index]
            if np.hypot(*(wp - p)) <= self.tolerance:
                self.index += 1
                reached += 1
            elif len(self.path) >= 2 and self._wp_index[self.index] <= self._progress:
                # the robot's projection on the path is already past this waypoint: prune it
                # rather than turn back for it (a DWA robot that missed a sub-goal otherwise
                # orbits it)
                self.index += 1
                self.passed += 1
            elif blocked is not None and blocked(float(wp[0]), float(wp[1])):
                self.index += 1
                self.skipped += 1
            else:
                break
        self.reached += reached
        return reached

    def skip_passed(self) -> bool:
        """Move past the current sub-goal as if the robot had passed it (not the final goal)."""
        if self.done:
            return False
        self.index += 1
        self.passed += 1
        return True

    def skip(self) -> bool:
        """Give up the current sub-goal (recovery); False when only the final goal is left.

        Examples
        --------
        >>> m = SubgoalManager(goal=(2.0, 0.0), path=[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
        >>> m.skip(), m.current().tolist(), m.skip(), m.skipped
        (True, [2.0, 0.0], False, 1)
        """
        if self.done:
            return False
        self.index += 1
        self.skipped += 1
        return True

    def _project(self, p: np.ndarray) -> int:
        """Index of the path segment on which the robot's projection lies (never moves back).

        Also stores the projection's fraction ``_t`` along that segment.
        """
        seg_a = self.path[self._progress : -1]
        seg_b = self.path[self._progress + 1 :]
        if len(seg_a) == 0:
            self._t = 0.0
            return self._progress
        ab = seg_b - seg_a
        denom = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-18)
        t = np.clip(np.einsum("ij,ij->i", p - seg_a, ab) / denom, 0.0, 1.0)
        d = np.hypot(*(seg_a + t[:, None] * ab - p).T)
        k = int(np.argmin(d))
        if t[k] >= 1.0:
            self._t = 0.0
            return self._progress + k + 1
        self._t = float(t[k])
        return self._progress + k

    def _update_lookahead(self, blocked: Callable[[float, float], bool] | None,
                          sight: Callable[[float, float], bool] | None = None) -> None:
        """Target = first path point more than ``lookahead`` m along the path from the robot's
        projection (with ``sight``: the farthest one up to there in straight view); points
        before the projection are pruned (never handed out again)."""
        pts = self.path
        k = self._progress
        seg = np.hypot(*np.diff(pts[k:], axis=0).T) if k < len(pts) - 1 else np.zeros(0)
        along = np.concatenate([[0.0], np.cumsum(seg)])
        if seg.size:
            along = along - getattr(self, "_t", 0.0) * seg[0]
        cand = np.flatnonzero(along > self.lookahead)
        j = len(pts) - 1 if cand.size == 0 else k + int(cand[0])
        if sight is not None:
            j = self._in_sight(j, sight)
        while blocked is not None and j < len(pts) - 1 and blocked(*map(float, pts[j])):
            j += 1
            self.skipped += 1
        target = pts[j]
        goal = np.asarray(self.goal, dtype=float)[None]
        self.waypoints = goal if np.allclose(target, goal[0]) else np.vstack([target[None], goal])
        self.index = 0

    def _in_sight(self, j: int, sight: Callable[[float, float], bool]) -> int:
        """The farthest path index in ``(progress, j]`` that ``sight`` passes, else ``j``."""
        for i in range(j, self._progress, -1):
            if sight(*map(float, self.path[i])):
                return i
        return j


def _spaced(pts: np.ndarray, idx: np.ndarray, spacing: float) -> np.ndarray:
    """The indices ``idx`` (increasing) of path points ``pts`` thinned so that each kept point
    lies at least ``spacing`` m along the path beyond the previous kept one (the first is kept).

    Why: stride waypoints of a fine grid (0.25 m cells, tolerance 0.5 m) lie inside each
    other's tolerance discs; the robot is then always within about a tolerance of its sub-goal,
    every rollout passes through it and DWA's heading term (zero for a trajectory through the
    goal, ``goal_radius``) no longer tells the samples apart, so the robot drifts off the path
    into open space or orbits a bend. Waypoints at least two tolerances apart (as on a 1 m grid
    with the default 0.5 m) are all kept.

    Examples
    --------
    >>> pts = np.column_stack([np.arange(9) * 0.25, np.zeros(9)])
    >>> _spaced(pts, np.arange(1, 9), 1.0).tolist()
    [1, 5]
    """
    if idx.size == 0:
        return idx
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    along = s[idx]
    keep = [0]
    while True:
        j = int(np.searchsorted(along, along[keep[-1]] + spacing - 1e-9))
        if j >= idx.size:
            return idx[keep]
        keep.append(j)
