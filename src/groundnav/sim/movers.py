"""Moving discs: where each is at any time, in closed form, and when its motion changes.

A mover is a disc moving at constant speed along a closed polyline (its waypoints, back to
the first; two waypoints make a back-and-forth crossing), or along a straight line for ever
(``start + velocity * t``). Positions are functions of time, not integrated state, so the
world, the sensor and the oracle agree exactly at any instant and the space-time collision
check can split a step where a mover turns a corner (:meth:`Movers.breaks`), keeping each
piece's relative motion linear.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from groundnav.control.obstacles import MovingObstacles
from groundnav.errors import ConfigError


class Movers:
    """The true moving discs of a world.

    Parameters
    ----------
    radii : sequence of float
        Disc radius (m) of each mover, > 0.
    paths : sequence of (N_i, 2) arrays or None
        Loop waypoints (m) per mover, or None for a straight mover.
    speeds : sequence of float
        Loop speed (m/s) per mover (ignored for straight movers).
    starts, velocities : sequence of (2,)
        Start (m) and velocity (m/s) of straight movers (ignored for loops).
    phases : sequence of float
        Seconds of motion already done at t = 0.

    Examples
    --------
    >>> m = Movers([0.1], [np.array([[0.0, 0.0], [2.0, 0.0]])], [1.0], [None], [None], [0.0])
    >>> m.positions(np.array([0.5, 1.5, 2.5]))[:, 0].tolist()  # out and back
    [[0.5, 0.0], [1.5, 0.0], [1.5, 0.0]]
    >>> m.velocities(2.5).tolist()
    [[-1.0, 0.0]]
    """

    def __init__(
        self,
        radii: Sequence[float],
        paths: Sequence[np.ndarray | None],
        speeds: Sequence[float | None],
        starts: Sequence[Any],
        velocities: Sequence[Any],
        phases: Sequence[float],
    ) -> None:
        n = len(radii)
        if not all(len(x) == n for x in (paths, speeds, starts, velocities, phases)):
            raise ConfigError("movers: radii, paths, speeds, starts, velocities and phases "
                              "must have one entry per mover")
        self.radii = np.asarray(radii, dtype=float).reshape(n)
        if n and not (np.all(np.isfinite(self.radii)) and self.radii.min() > 0):
            raise ConfigError(f"mover radii must be finite and > 0, got {self.radii.tolist()}")
        self._loops: list[tuple[np.ndarray, np.ndarray, float] | None] = []
        self._lines = np.zeros((n, 4))  # x0, y0, vx, vy (straight movers)
        self.phases = np.asarray(phases, dtype=float).reshape(n)
        for i in range(n):
            if paths[i] is None:
                self._loops.append(None)
                self._lines[i] = [*np.asarray(starts[i], float), *np.asarray(velocities[i], float)]
                continue
            w = np.asarray(paths[i], dtype=float).reshape(-1, 2)
            closed = np.vstack([w, w[:1]])
            cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(closed, axis=0).T))])
            speed = float(speeds[i])  # type: ignore[arg-type]
            if not (cum[-1] > 0 and speed > 0):
                raise ConfigError(f"mover {i}: a loop needs a positive length and speed, got "
                                  f"length {cum[-1]:g} m and speed {speed!r} m/s")
            self._loops.append((closed, cum, speed))

    @classmethod
    def from_scenario(cls, scenario: Any) -> Movers:
        """The movers a scenario's ``moving_obstacles`` describe."""
        specs = scenario.moving_obstacles
        return cls(
            [s.radius for s in specs],
            [None if s.waypoints is None else np.asarray(s.waypoints, float) for s in specs],
            [s.speed for s in specs],
            [s.start for s in specs],
            [s.velocity for s in specs],
            [s.phase for s in specs],
        )

    def __len__(self) -> int:
        return len(self.radii)

    def __repr__(self) -> str:
        return f"Movers({len(self)} discs)"

    def _arc(self, i: int, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position (T, 2) and velocity (T, 2) of loop mover ``i`` at times ``t``."""
        closed, cum, speed = self._loops[i]  # type: ignore[misc]
        s = np.mod(speed * (t + self.phases[i]), cum[-1])
        seg = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(cum) - 2)
        a, b = closed[seg], closed[seg + 1]
        length = np.maximum(cum[seg + 1] - cum[seg], 1e-300)
        u = ((s - cum[seg]) / length)[:, None]
        vel = (b - a) / length[:, None] * speed
        vel[cum[seg + 1] - cum[seg] <= 0] = 0.0
        return a + u * (b - a), vel

    def state(self, times: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities, each (T, M, 2), at ``times`` (s)."""
        t = np.atleast_1d(np.asarray(times, dtype=float))
        pos = np.zeros((len(t), len(self), 2))
        vel = np.zeros_like(pos)
        for i, loop in enumerate(self._loops):
            if loop is None:
                x0, y0, vx, vy = self._lines[i]
                tt = t + self.phases[i]
                pos[:, i, 0], pos[:, i, 1] = x0 + vx * tt, y0 + vy * tt
                vel[:, i] = (vx, vy)
            else:
                pos[:, i], vel[:, i] = self._arc(i, t)
        return pos, vel

    def positions(self, times: np.ndarray | float) -> np.ndarray:
        """(T, M, 2) centres (m) at ``times`` (s)."""
        return self.state(times)[0]

    def velocities(self, time: float) -> np.ndarray:
        """(M, 2) velocities (m/s) at ``time`` (s)."""
        return self.state(time)[1][0]

    def breaks(self, t0: float, t1: float) -> np.ndarray:
        """Sorted times in (t0, t1) where some loop mover passes a waypoint (its velocity
        changes); between consecutive breaks every mover moves in a straight line."""
        out: list[float] = []
        for i, loop in enumerate(self._loops):
            if loop is None:
                continue
            _, cum, speed = loop
            s0 = speed * (t0 + self.phases[i])
            s1 = speed * (t1 + self.phases[i])
            k0, k1 = int(np.floor(s0 / cum[-1])), int(np.floor(s1 / cum[-1]))
            for k in range(k0, k1 + 1):
                s = k * cum[-1] + cum[:-1]
                hit = s[(s > s0) & (s < s1)]
                out.extend((hit / speed - self.phases[i]).tolist())
        return np.unique(np.asarray(out, dtype=float))

    def oracle(self, time: float) -> MovingObstacles:
        """Ground truth at ``time`` as the controller's :class:`MovingObstacles` (each
        extrapolated at its current velocity, like a perfect tracker)."""
        pos, vel = self.state(time)
        return MovingObstacles(pos[0], vel[0], self.radii, time=time,
                               ids=np.arange(len(self)))
