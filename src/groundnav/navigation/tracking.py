"""Multi-target tracking of moving discs: nearest-neighbour association with a gate and a
constant-velocity Kalman filter per track.

Each control step the navigator hands the tracker the centres (and radii) the range sensor
detected. Tracks are predicted to the detection time, detections are assigned greedily in
order of increasing distance to the nearest predicted track within ``gate`` metres (global
nearest neighbour, greedy form), matched tracks get a Kalman update, unmatched detections
start tracks, and a track not updated for ``max_coast`` seconds is dropped, so a track coasts
on its velocity through a short occlusion. The filter is the textbook discrete
white-noise-acceleration model (Y. Bar-Shalom, X. R. Li, T. Kirubarajan, *Estimation with
Applications to Tracking and Navigation*, Wiley 2001, section 6.3.2): state (x, y, vx, vy),
process noise ``accel_noise`` (m/s^2, standard deviation), measurement noise ``noise`` (m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from groundnav.control.obstacles import MovingObstacles
from groundnav.errors import ConfigError

#: Least measurement standard deviation (m) the filter assumes, so noise-free detections do
#: not make the covariance singular.
MIN_NOISE = 1e-3
#: Initial velocity standard deviation (m/s) of a new track (nothing known about its motion).
INITIAL_SPEED_STD = 2.0


@dataclass
class Track:
    """One tracked disc: ``state`` (x, y, vx, vy) at ``time`` (s), its covariance ``cov``
    (4, 4), the disc ``radius`` (m), the last update time and the number of updates."""

    id: int
    state: np.ndarray
    cov: np.ndarray
    radius: float
    time: float
    last_update: float
    hits: int = 1


def _transition(dt: float, q: float) -> tuple[np.ndarray, np.ndarray]:
    """F and Q of the constant-velocity model over ``dt`` s (acceleration std ``q`` m/s^2)."""
    f = np.eye(4)
    f[0, 2] = f[1, 3] = dt
    g = np.array([[0.25 * dt**4, 0.5 * dt**3], [0.5 * dt**3, dt**2]]) * q * q
    qm = np.zeros((4, 4))
    qm[np.ix_([0, 2], [0, 2])] = g
    qm[np.ix_([1, 3], [1, 3])] = g
    return f, qm


class Tracker:
    """Tracks moving discs from detections; see the module docstring.

    Parameters
    ----------
    gate : float
        Largest distance (m) between a track's predicted centre and a detection it may take.
    max_coast : float
        A track not updated for longer than this (s) is dropped.
    noise : float
        Detection centre noise standard deviation (m); at least :data:`MIN_NOISE` is assumed.
    accel_noise : float
        Process noise: standard deviation of the unmodelled acceleration (m/s^2).

    Examples
    --------
    >>> tr = Tracker()
    >>> for k in range(11):
    ...     tr.update(0.1 * k, np.array([[0.5 * 0.1 * k, 1.0]]), np.array([0.2]))
    >>> mo = tr.obstacles(1.0)
    >>> len(mo), np.round(mo.velocities, 3).tolist()
    (1, [[0.5, 0.0]])
    """

    def __init__(self, gate: float = 0.75, max_coast: float = 1.5, noise: float = 0.0,
                 accel_noise: float = 1.0) -> None:
        for name, value, positive in (("gate", gate, True), ("max_coast", max_coast, True),
                                      ("noise", noise, False),
                                      ("accel_noise", accel_noise, True)):
            ok = isinstance(value, (int, float)) and math.isfinite(value) and (
                value > 0 if positive else value >= 0)
            if not ok:
                raise ConfigError(f"tracking.{name} must be a finite number "
                                  f"{'> 0' if positive else '>= 0'}, got {value!r}")
        self.gate, self.max_coast = float(gate), float(max_coast)
        self.noise = max(float(noise), MIN_NOISE)
        self.accel_noise = float(accel_noise)
        self.tracks: list[Track] = []
        self._next_id = 0

    def reset(self) -> None:
        """Forget every track."""
        self.tracks, self._next_id = [], 0

    def _predict(self, track: Track, t: float) -> None:
        dt = t - track.time
        if dt <= 0:
            return
        f, q = _transition(dt, self.accel_noise)
        track.state = f @ track.state
        track.cov = f @ track.cov @ f.T + q
        track.time = t

    def update(self, t: float, detections: np.ndarray, radii: np.ndarray) -> None:
        """Take the detections at time ``t`` (s): (N, 2) centres (m) and (N,) radii (m)."""
        z = np.asarray(detections, dtype=float).reshape(-1, 2)
        r = np.asarray(radii, dtype=float).reshape(len(z))
        for tr in self.tracks:
            self._predict(tr, t)
        used = np.zeros(len(z), dtype=bool)
        if self.tracks and len(z):
            pred = np.array([tr.state[:2] for tr in self.tracks])
            d = np.hypot(pred[:, None, 0] - z[None, :, 0], pred[:, None, 1] - z[None, :, 1])
            taken = np.zeros(len(self.tracks), dtype=bool)
            for flat in np.argsort(d, axis=None, kind="stable"):
                i, j = divmod(int(flat), len(z))
                if d[i, j] > self.gate:
                    break
                if taken[i] or used[j]:
                    continue
                taken[i] = used[j] = True
                self._correct(self.tracks[i], z[j], r[j], t)
        for j in np.flatnonzero(~used):
            cov = np.diag([self.noise**2, self.noise**2, INITIAL_SPEED_STD**2,
                           INITIAL_SPEED_STD**2])
            self.tracks.append(Track(self._next_id, np.array([z[j, 0], z[j, 1], 0.0, 0.0]),
                                     cov, float(r[j]), t, t))
            self._next_id += 1
        self.tracks = [tr for tr in self.tracks if t - tr.last_update <= self.max_coast]

    def _correct(self, track: Track, z: np.ndarray, radius: float, t: float) -> None:
        """Kalman update with a position measurement ``z``."""
        p = track.cov
        s = p[:2, :2] + np.eye(2) * self.noise**2
        k = p[:, :2] @ np.linalg.inv(s)
        track.state = track.state + k @ (z - track.state[:2])
        track.cov = (np.eye(4) - k @ np.eye(2, 4)) @ p
        track.radius = radius
        track.last_update = t
        track.hits += 1

    def obstacles(self, t: float) -> MovingObstacles:
        """Every live track predicted to time ``t`` (s), as :class:`MovingObstacles`."""
        for tr in self.tracks:
            self._predict(tr, t)
        if not self.tracks:
            return MovingObstacles.empty()
        st = np.array([tr.state for tr in self.tracks])
        return MovingObstacles(st[:, :2], st[:, 2:], [tr.radius for tr in self.tracks],
                               time=t, ids=[tr.id for tr in self.tracks])
