"""Dynamic window and vectorised rollout of every (v, omega) sample.

The window (Fox et al. 1997, section 3.2) is the set of velocities reachable within one control
interval: the speed limits intersected with ``current +/- max_accel * dt``. Each axis is sampled
on its resolution from the lower end, and the upper end is always included, so both window ends
are candidates. When the current velocity lies outside the limits (the intersection is empty) the
window collapses to the reachable value closest to the limits.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from groundnav.robot import KinematicLimits


def kernel_array(a: object, dtype: type = np.float64) -> np.ndarray:
    """``a`` as a C-contiguous, writable array of ``dtype`` (copied only when needed), so each
    kernel is compiled for one array type: read-only or strided inputs would each compile
    another specialisation on their first call."""
    out = np.ascontiguousarray(a, dtype=dtype)
    return out if out.flags.writeable else out.copy()


def dynamic_window(
    limits: KinematicLimits, v: float, omega: float, dt: float
) -> tuple[float, float, float, float]:
    """(v_lo, v_hi, omega_lo, omega_hi) reachable from (v, omega) within ``dt``."""
    v_lo, v_hi = _intersect(limits.min_speed, limits.max_speed, v, limits.max_accel * dt)
    w_lo, w_hi = _intersect(
        -limits.max_yaw_rate, limits.max_yaw_rate, omega, limits.max_delta_yaw_rate * dt
    )
    return v_lo, v_hi, w_lo, w_hi


def _intersect(lo: float, hi: float, x: float, reach: float) -> tuple[float, float]:
    a, b = max(lo, x - reach), min(hi, x + reach)
    if a <= b:
        return a, b
    edge = x - reach if x > hi else x + reach
    return edge, edge


@njit(cache=True)
def _axis_samples(lo, hi, resolution):  # pragma: no cover - compiled
    span = hi - lo
    n = int(math.floor(span / resolution + 1e-9)) + 1
    extra = span - (n - 1) * resolution > 1e-9 * max(1.0, resolution)
    m = n + 1 if extra else n
    values = np.empty(m)
    for i in range(n):
        values[i] = lo + resolution * i
    if extra:
        values[n] = hi
    elif n > 1:
        values[n - 1] = hi
    for i in range(m):
        q = values[i] / resolution
        g = np.rint(q)
        if abs(q - g) < 1e-6:
            values[i] = g * resolution
    # sorted distinct values, as np.unique (which, with its sort, compiled for over a second): an
    # insertion sort (the values are already in order, so one pass), then drop repeats
    for i in range(1, m):
        x = values[i]
        j = i - 1
        while j >= 0 and values[j] > x:
            values[j + 1] = values[j]
            j -= 1
        values[j + 1] = x
    u = 1
    for i in range(1, m):
        if values[i] != values[i - 1]:
            values[u] = values[i]
            u += 1
    return values[:u]


@njit(cache=True)
def _sample_grid(v_lo, v_hi, v_res, w_lo, w_hi, w_res):  # pragma: no cover - compiled
    vs = _axis_samples(v_lo, v_hi, v_res)
    ws = _axis_samples(w_lo, w_hi, w_res)
    nw = ws.shape[0]
    out = np.empty(2 * vs.shape[0] * nw)  # flat (K, 2): a 2-D allocation compiles slower
    for a in range(vs.shape[0]):
        for b in range(nw):
            out[2 * (a * nw + b)] = vs[a]
            out[2 * (a * nw + b) + 1] = ws[b]
    return out


def axis_samples(lo: float, hi: float, resolution: float) -> np.ndarray:
    """``lo, lo + res, ...`` up to ``hi``, with ``hi`` itself always included (once).

    Values within 1e-6 resolutions of a multiple of the resolution are snapped onto it, so that
    repeated windows do not accumulate rounding drift (v = 0 stays exactly 0); snapping may merge
    two ends closer than 1e-6 resolutions.
    """
    return _sample_grid(float(lo), float(hi), float(resolution), 0.0, 0.0, 1.0)[::2].copy()


def sample_window(
    window: tuple[float, float, float, float], v_resolution: float, omega_resolution: float
) -> np.ndarray:
    """(K, 2) grid of (v, omega) samples, v-major (K = n_v * n_omega)."""
    v_lo, v_hi, w_lo, w_hi = (float(x) for x in window)
    flat = _sample_grid(v_lo, v_hi, float(v_resolution), w_lo, w_hi, float(omega_resolution))
    return flat.reshape(-1, 2)


def n_steps(predict_time: float, dt: float) -> int:
    """Number of rollout steps: ``round(predict_time / dt)`` (at least 1)."""
    return max(1, int(math.floor(predict_time / dt + 0.5)))


@njit(cache=True, inline="always")
def _start(yaw0, v, w, dt):  # pragma: no cover - compiled
    a = w * dt
    return a, v * dt, math.cos(a), math.sin(a), math.cos(yaw0 + a), math.sin(yaw0 + a)


@njit(cache=True, inline="always")
def _advance(out, i, t, x, y, yaw0, a, vdt, ca, sa, c, s):  # pragma: no cover - compiled
    x += vdt * c
    y += vdt * s
    out[i, t, 0] = x
    out[i, t, 1] = y
    out[i, t, 2] = yaw0 + a * (t + 1)
    return x, y, c * ca - s * sa, s * ca + c * sa


@njit(cache=True)
def _rollout(x0, y0, yaw0, samples, dt, steps):  # pragma: no cover - compiled
    k = samples.shape[0]
    out = np.empty((k, steps, 3))
    for i in range(0, k, 2):  # two samples per pass: their independent recurrences interleave
        j = min(i + 1, k - 1)  # an odd last sample runs in both lanes (same values, same row)
        a0, vdt0, ca0, sa0, c0, s0 = _start(yaw0, samples[i, 0], samples[i, 1], dt)
        a1, vdt1, ca1, sa1, c1, s1 = _start(yaw0, samples[j, 0], samples[j, 1], dt)
        xa, ya, xb, yb = x0, y0, x0, y0
        for t in range(steps):
            xa, ya, c0, s0 = _advance(out, i, t, xa, ya, yaw0, a0, vdt0, ca0, sa0, c0, s0)
            xb, yb, c1, s1 = _advance(out, j, t, xb, yb, yaw0, a1, vdt1, ca1, sa1, c1, s1)
    return out


def rollout(pose: np.ndarray, samples: np.ndarray, dt: float, steps: int) -> np.ndarray:
    """(K, T, 3) poses after steps 1..T of holding each sample (the ``robot.py`` Euler model).

    yaw_t = yaw0 + omega * t * dt and the position accumulates ``v * dt * (cos, sin)(yaw_t)``;
    one compiled pass with the angle-addition recurrence for cos/sin (no Python loop).
    """
    x0, y0, yaw0 = (float(c) for c in np.asarray(pose, dtype=float)[:3])
    s = kernel_array(samples).reshape(-1, 2)
    return _rollout(x0, y0, yaw0, s, float(dt), int(steps))


@njit(cache=True)
def _arrival_steps(traj, gx, gy, r2):  # pragma: no cover - compiled
    k, n_t = traj.shape[0], traj.shape[1]
    out = np.empty(k, dtype=np.int64)  # np.full here compiled ~0.1 s slower
    for i in range(k):
        out[i] = n_t
        for t in range(n_t):
            dx = traj[i, t, 0] - gx
            dy = traj[i, t, 1] - gy
            if dx * dx + dy * dy <= r2:
                out[i] = t + 1
                break
    return out


def arrival_steps(trajectories: np.ndarray, goal: np.ndarray, radius: float) -> np.ndarray:
    """(K,) number of poses of each (K, T, 3) trajectory up to and including the first within
    ``radius`` m of ``goal`` (x, y); T when none is."""
    traj = kernel_array(trajectories)
    gx, gy = (float(c) for c in np.asarray(goal, dtype=float).reshape(-1)[:2])
    return _arrival_steps(traj, gx, gy, float(radius) ** 2)


@njit(cache=True)
def _braking_tail(ends, samples, dt, accel, yaw_accel, steps, turns,
                  keep_curvature):  # pragma: no cover - compiled
    k = ends.shape[0]
    per = turns + 1
    out = np.empty((k, steps * per, 3))
    dv, dw = accel * dt, yaw_accel * dt
    for i in range(k):
        x, y, yaw = ends[i, 0], ends[i, 1], ends[i, 2]
        v, w = samples[i, 0], samples[i, 1]
        for t in range(steps):
            if keep_curvature:  # both scaled by one factor, each within its own limit
                r = 1.0
                if v != 0.0:
                    r = min(r, dv / abs(v))
                if w != 0.0:
                    r = min(r, dw / abs(w))
                v, w = v * (1.0 - r), w * (1.0 - r)
            else:
                v = max(v - dv, 0.0) if v > 0.0 else min(v + dv, 0.0)
                w = max(w - dw, 0.0) if w > 0.0 else min(w + dw, 0.0)
            for j in range(turns):  # headings of the turn in place, before the drive
                out[i, t * per + j, 0], out[i, t * per + j, 1] = x, y
                out[i, t * per + j, 2] = yaw + w * dt * (j + 1) / turns
            yaw += w * dt
            x += v * dt * math.cos(yaw)
            y += v * dt * math.sin(yaw)
            q = t * per + turns
            out[i, q, 0], out[i, q, 1], out[i, q, 2] = x, y, yaw
    return out


def braking_tail(trajectories: np.ndarray, samples: np.ndarray, dt: float, max_accel: float,
                 max_yaw_accel: float, turns: int = 0,
                 keep_curvature: bool = False) -> np.ndarray:
    """(K, S (turns + 1), 3) poses of braking to a stop after each rollout's last pose: speed
    and yaw rate fall by ``max_accel * dt`` and ``max_yaw_accel * dt`` per step (the
    ``robot.py`` model: turn, then drive), S steps being enough for the fastest sample to
    stand still. With ``turns > 0`` each step's turn in place is also sampled at ``turns``
    headings (at the step's start position, the last being the turned heading) before the
    step's end pose, so a rectangle's corners sweeping during the turn are seen and the drive
    is bracketed by two sampled poses. With ``keep_curvature`` speed and yaw rate fall by one
    common factor per step, as fast as the tighter of the two limits allows, so the robot
    brakes along its arc (Fox et al. 1997's braking, the curvature v / omega held) and stands
    when both reach 0, after at most S steps.

    Examples
    --------
    >>> traj = np.zeros((1, 1, 3))
    >>> tail = braking_tail(traj, np.array([[1.0, 0.0]]), 0.1, 2.0, 1.0)
    >>> tail.shape, round(float(tail[0, -1, 0]), 3)  # 0.08 + 0.06 + 0.04 + 0.02 + 0
    ((1, 5, 3), 0.2)
    >>> braking_tail(traj, np.array([[0.0, 1.0]]), 0.1, 2.0, 5.0, turns=1)[0, :2, 2].round(3)
    array([0.05, 0.05])
    """
    s = kernel_array(samples).reshape(-1, 2)
    ends = kernel_array(np.asarray(trajectories)[:, -1, :])
    t_stop = max(float(np.abs(s[:, 0]).max(initial=0.0)) / max_accel,
                 float(np.abs(s[:, 1]).max(initial=0.0)) / max_yaw_accel)
    steps = max(1, min(int(math.ceil(t_stop / dt - 1e-9)), 10_000))
    return _braking_tail(ends, s, float(dt), float(max_accel), float(max_yaw_accel), steps,
                         int(turns), bool(keep_curvature))
