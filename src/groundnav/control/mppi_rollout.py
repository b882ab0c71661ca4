"""MPPI's compiled inner loop: clip K control sequences to the limits, roll them out, and give
every pose its exact footprint clearance from a spatial hash of the obstacles.

One pass per sample (optionally split over numba's threads; each sample writes only its own
rows, so the result does not depend on the thread count): the sequence is clipped step by step
to the speed, yaw-rate and acceleration limits (from the current twist), integrated with the
``robot.py`` Euler model (yaw first, then straight along the new heading; the heading's cosine
and sine after the first step are rotated by each step's turn with Taylor polynomials, whose
truncation error is below 1e-16 for turns up to ``SMALL_TURN``, instead of calling libm: the
poses stay within ~1e-15 m of ``robot.step``'s), and each pose's
clearance to the obstacle discs is computed exactly for a circle or a rectangle, up to a cutoff
(beyond it the clearance is reported as the cutoff).

Collision between poses (the simulator checks the continuous motion) is bounded, not sampled:

- circle: the centre moves along a chord of length L = |v| dt, so requiring
  ``chord_shortfall`` = r - sqrt(r^2 - (L/2)^2) more clearance at both ends covers the chord;
- rectangle: the straight part moves along the rectangle's own long axis, so (for L at most its
  length) the swept box is exactly the union of the two end boxes; the turn in place at the
  start of the step moves any footprint point by at most R |dyaw| / 2 from the nearer of its two
  end configurations (R the circumscribed radius), so the two end configurations of the turn,
  (x_t, yaw_t) and (x_t, yaw_t+1), must clear that much more.

A sample's ``slack`` is the smallest (clearance - required) over its poses: it is admissible
when the slack is positive. The current pose needs no safety margin (only the motion bound),
so a robot that is already closer than the margin can still drive away.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from groundnav.control.mppi_noise import ZF, ZX, candidate, next_word, rest, stream_state
from groundnav.control.mppi_sums import maximum, pairwise_sum
from groundnav.control.window import kernel_array

__all__ = ["ObstacleHash", "evaluate", "polyline_distance", "pursuit_sequences",
           "sample_evaluate"]


class ObstacleHash:
    """Obstacle discs (centres + one radius) bucketed in a uniform grid for range queries.

    Points are sorted by cell (row-major), so the cells of one grid row that a query touches
    are one contiguous slice. ``bounds`` (x_lo, y_lo, x_hi, y_hi) marks the region outside
    which every pose collides (a map's edge), infinite for free space.
    """

    def __init__(self, points: np.ndarray, radius: float, cell: float,
                 bounds: tuple[float, float, float, float] | None = None) -> None:
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        self.radius = float(radius)
        self.cell = float(cell)
        if len(pts):
            lo = pts.min(axis=0)
            n = np.floor((pts.max(axis=0) - lo) / cell).astype(np.int64) + 1
        else:
            lo, n = np.zeros(2), np.ones(2, dtype=np.int64)
        self.origin = lo
        self.nx, self.ny = int(n[0]), int(n[1])
        cx = np.floor((pts[:, 0] - lo[0]) / cell).astype(np.int64)
        cy = np.floor((pts[:, 1] - lo[1]) / cell).astype(np.int64)
        key = np.clip(cy, 0, self.ny - 1) * self.nx + np.clip(cx, 0, self.nx - 1)
        order = np.argsort(key, kind="stable")
        self.ox = kernel_array(pts[order, 0])
        self.oy = kernel_array(pts[order, 1])
        self.start = kernel_array(np.searchsorted(key[order], np.arange(self.nx * self.ny + 1)),
                                  np.int64)
        b = bounds if bounds is not None else (-math.inf, -math.inf, math.inf, math.inf)
        self.bounds = kernel_array(b)

    def __len__(self) -> int:
        return len(self.ox)

    def hash_params(self) -> np.ndarray:
        """(x_lo, y_lo, 1/cell, nx, ny) for the kernels."""
        return np.array([self.origin[0], self.origin[1], 1.0 / self.cell, self.nx, self.ny])


#: Largest |yaw change| per step (rad) rotated by the Taylor polynomials below (their
#: truncation error there is under 1e-16); larger turns call cos and sin.
SMALL_TURN = 0.5
_S3, _S5, _S7, _S9, _S11, _S13 = (-1.0 / 6, 1.0 / 120, -1.0 / 5040, 1.0 / 362880,
                                  -1.0 / 39916800, 1.0 / 6227020800)
_C2, _C4, _C6, _C8, _C10, _C12, _C14 = (-0.5, 1.0 / 24, -1.0 / 720, 1.0 / 40320,
                                        -1.0 / 3628800, 1.0 / 479001600, -1.0 / 87178291200)


@njit(cache=True, inline="always")
def _rect_distance(dx, dy, c, s, hl, hw):  # pragma: no cover - compiled
    """Signed distance (m) from a box (half sizes hl, hw, heading (c, s)) centred at the
    origin to the point (dx, dy)."""
    lx = abs(c * dx + s * dy) - hl
    ly = abs(-s * dx + c * dy) - hw
    if lx > 0.0 or ly > 0.0:
        return math.sqrt(max(lx, 0.0) ** 2 + max(ly, 0.0) ** 2)
    return max(lx, ly)


@njit(cache=True, inline="always")
def _clearance(px, py, c, s, ox, oy, start, hp, bounds, circle, rad, hl, hw, obs_r,
               reach, cutoff):  # pragma: no cover - compiled
    """Footprint clearance (m) of one pose to the hashed discs, at most ``cutoff``."""
    if px < bounds[0] or py < bounds[1] or px > bounds[2] or py > bounds[3]:
        return -np.inf
    x_lo, y_lo, inv, nx, ny = hp[0], hp[1], hp[2], int(hp[3]), int(hp[4])
    cx0 = max(int(math.floor((px - reach - x_lo) * inv)), 0)
    cx1 = min(int(math.floor((px + reach - x_lo) * inv)), nx - 1)
    cy0 = max(int(math.floor((py - reach - y_lo) * inv)), 0)
    cy1 = min(int(math.floor((py + reach - y_lo) * inv)), ny - 1)
    best = cutoff
    if cx0 > cx1:
        return best
    reach2 = reach * reach
    for cy in range(cy0, cy1 + 1):
        row = cy * nx
        for j in range(start[row + cx0], start[row + cx1 + 1]):
            dx = ox[j] - px
            dy = oy[j] - py
            d2 = dx * dx + dy * dy
            if d2 >= reach2:
                continue
            d = math.sqrt(d2) - rad if circle else _rect_distance(dx, dy, c, s, hl, hw)
            d -= obs_r
            if d < best:
                best = d
    return best


@njit(cache=True, inline="always")
def _clip(u, prev, lo, hi, step):  # pragma: no cover - compiled
    """``u`` clipped to [lo, hi] and to prev +- step; outside the limits, the reachable value
    nearest them (as the dynamic window)."""
    a = max(lo, prev - step)
    b = min(hi, prev + step)
    if a > b:
        return prev - step if prev > hi else prev + step
    return min(max(u, a), b)


@njit(cache=True, inline="always")
def _sample(k, state, raw, lim, dt, ox, oy, start, hp, bounds, geom, margin, goal, cutoff,
            c0, u, traj, clear, slack, hit, repulsion, sums, scratch):  # pragma: no cover
    """Clip, roll out and check sample ``k`` (see :func:`evaluate`), and make its sums
    (:func:`sample_evaluate`) in ``scratch`` (4 T).

    The controls are clipped one step ahead, so that for a rectangle the clearance after step
    t (heading yaw_t+1) and the one before the turn of step t+1 (same position, heading
    yaw_t+2) come from one pass over the hash."""
    n_t = raw.shape[1]
    circle = geom[0] == 0.0
    rad, hl, hw, fp_r, obs_r = geom[1], geom[2], geom[3], geom[4], geom[5]
    reach = fp_r + obs_r + cutoff
    reach2 = reach * reach
    x_lo, y_lo, inv, nx, ny = hp[0], hp[1], hp[2], int(hp[3]), int(hp[4])
    length = 2.0 * hl
    x, y, yaw = state[0], state[1], state[2]
    c_prev = c0
    m_prev = 0.0  # the current pose needs no safety margin
    worst = np.inf
    arrived = False
    first = n_t
    v = _clip(raw[k, 0, 0], state[3], lim[0], lim[1], lim[3] * dt)
    w = _clip(raw[k, 0, 1], state[4], -lim[2], lim[2], lim[4] * dt)
    yaw_new = yaw + w * dt
    cn, sn = math.cos(yaw_new), math.sin(yaw_new)
    ci = 0.0
    if not circle:
        ci = _clearance(x, y, cn, sn, ox, oy, start, hp, bounds, circle, rad, hl, hw, obs_r,
                        reach, cutoff)
    for t in range(n_t):
        u[k, t, 0] = v
        u[k, t, 1] = w
        scratch[n_t + t] = maximum(-v, 0.0)
        scratch[2 * n_t + 2 * t] = abs(raw[k, t, 0] - v)
        scratch[2 * n_t + 2 * t + 1] = abs(raw[k, t, 1] - w)
        if circle:
            half = 0.5 * abs(v) * dt
            short = rad - math.sqrt(rad * rad - half * half) if half < rad else half
            need_prev = m_prev + short
            need_new = margin + short
        else:
            rot = 0.5 * fp_r * abs(w) * dt
            need_prev = m_prev + rot
            need_new = margin if abs(v) * dt <= length else margin + 0.5 * abs(v) * dt
            if not arrived:
                worst = min(worst, ci - margin - rot)
        if not arrived:
            worst = min(worst, c_prev - need_prev)
        x += v * cn * dt
        y += v * sn * dt
        yaw = yaw_new
        more = t + 1 < n_t
        c_now, s_now = cn, sn
        if more:
            v = _clip(raw[k, t + 1, 0], v, lim[0], lim[1], lim[3] * dt)
            w = _clip(raw[k, t + 1, 1], w, -lim[2], lim[2], lim[4] * dt)
            turn = w * dt
            yaw_new = yaw + turn
            if abs(turn) <= SMALL_TURN:  # rotate (cn, sn) by the turn: no libm call
                t2 = turn * turn
                st = turn * (1.0 + t2 * (_S3 + t2 * (_S5 + t2 * (_S7 + t2 * (_S9 + t2 * (
                    _S11 + t2 * _S13))))))
                ct = 1.0 + t2 * (_C2 + t2 * (_C4 + t2 * (_C6 + t2 * (_C8 + t2 * (
                    _C10 + t2 * (_C12 + t2 * _C14))))))
                cn, sn = cn * ct - sn * st, sn * ct + cn * st
            else:
                cn, sn = math.cos(yaw_new), math.sin(yaw_new)
        # _clearance at (x, y) written out, for a rectangle with both headings (after this
        # step's turn, cc, and after the next one's, ci) in one pass: as an inlined call
        # (numba's inline="always", array arguments) it cost more than the rest of the pass
        cc = cutoff
        ci = cutoff
        two = more and not circle
        if x < bounds[0] or y < bounds[1] or x > bounds[2] or y > bounds[3]:
            cc = -np.inf
            ci = -np.inf
        else:
            cx0 = max(int(math.floor((x - reach - x_lo) * inv)), 0)
            cx1 = min(int(math.floor((x + reach - x_lo) * inv)), nx - 1)
            cy0 = max(int(math.floor((y - reach - y_lo) * inv)), 0)
            cy1 = min(int(math.floor((y + reach - y_lo) * inv)), ny - 1)
            if cx0 <= cx1:
                for cy in range(cy0, cy1 + 1):
                    row = cy * nx
                    for j in range(start[row + cx0], start[row + cx1 + 1]):
                        dx = ox[j] - x
                        dy = oy[j] - y
                        d2 = dx * dx + dy * dy
                        if d2 >= reach2:
                            continue
                        if circle:
                            d = math.sqrt(d2) - rad
                        else:
                            d = _rect_distance(dx, dy, c_now, s_now, hl, hw)
                            if two:
                                d_2 = _rect_distance(dx, dy, cn, sn, hl, hw) - obs_r
                                if d_2 < ci:
                                    ci = d_2
                        d -= obs_r
                        if d < cc:
                            cc = d
        traj[k, t, 0] = x
        traj[k, t, 1] = y
        traj[k, t, 2] = yaw
        clear[k, t] = cc
        scratch[t] = maximum(0.0, 1.0 - maximum(cc, 0.0) / repulsion)
        if not arrived:
            worst = min(worst, cc - need_new)
            dx, dy = x - goal[0], y - goal[1]
            if dx * dx + dy * dy <= goal[2]:
                arrived = True
        if first == n_t and worst <= 0.0:
            first = t
        c_prev, m_prev = cc, margin
    slack[k] = worst
    hit[k] = first
    sums[k, 0] = pairwise_sum(scratch, 0, n_t) / n_t
    sums[k, 1] = pairwise_sum(scratch, n_t, n_t)
    sums[k, 2] = pairwise_sum(scratch, 2 * n_t, 2 * n_t)


@njit(cache=True, inline="always")
def _start_clearance(state, ox, oy, start, hp, bounds, geom, cutoff):  # pragma: no cover
    reach = geom[4] + geom[5] + cutoff
    return _clearance(state[0], state[1], math.cos(state[2]), math.sin(state[2]), ox, oy,
                      start, hp, bounds, geom[0] == 0.0, geom[1], geom[2], geom[3], geom[5],
                      reach, cutoff)


@njit(cache=True)
def _draw(k, raw, mean, std, seed, zx, zf):  # pragma: no cover - compiled
    """raw[k] = mean + std * noise, the noise from sample k's stream of ``seed``
    (:mod:`groundnav.control.mppi_noise`; the common case of the ziggurat written out)."""
    s = stream_state(seed, k)
    for t in range(raw.shape[1]):
        for j in range(raw.shape[2]):
            s, word = next_word(s)
            i, x, neg = candidate(word, zx)
            if x < zx[i + 1]:
                z = -x if neg else x
            else:
                s, z = rest(s, i, x, neg, zx, zf)
            raw[k, t, j] = mean[t, j] + std[j] * z


@njit(cache=True)
def _evaluate_serial(state, raw, n_fixed, mean, std, seed, zx, zf, lim, dt, ox, oy, start,
                     hp, bounds, geom, margin, goal, cutoff, u, traj, clear, slack, hit,
                     repulsion, sums):  # pragma: no cover - compiled
    c0 = _start_clearance(state, ox, oy, start, hp, bounds, geom, cutoff)
    scratch = np.empty(4 * raw.shape[1])
    for k in range(raw.shape[0]):
        if k >= n_fixed:
            _draw(k, raw, mean, std, seed, zx, zf)
        _sample(k, state, raw, lim, dt, ox, oy, start, hp, bounds, geom, margin, goal, cutoff,
                c0, u, traj, clear, slack, hit, repulsion, sums, scratch)


@njit(cache=True, parallel=True)
def _evaluate_parallel(state, raw, n_fixed, mean, std, seed, zx, zf, lim, dt, ox, oy, start,
                       hp, bounds, geom, margin, goal, cutoff, u, traj, clear, slack, hit,
                       repulsion, sums):  # pragma: no cover - compiled
    c0 = _start_clearance(state, ox, oy, start, hp, bounds, geom, cutoff)
    for k in prange(raw.shape[0]):
        scratch = np.empty(4 * raw.shape[1])  # numba hoists it: one per thread
        if k >= n_fixed:
            _draw(k, raw, mean, std, seed, zx, zf)
        _sample(k, state, raw, lim, dt, ox, oy, start, hp, bounds, geom, margin, goal, cutoff,
                c0, u, traj, clear, slack, hit, repulsion, sums, scratch)


def _run(state, raw, n_fixed, mean, std, seed, limits, dt, obstacles, geom, margin, goal,
         cutoff, parallel, repulsion=1.0):
    k, n_t = raw.shape[0], raw.shape[1]
    sums = np.empty((k, 3))
    u = np.empty((k, n_t, 2))
    traj = np.empty((k, n_t, 3))
    clear = np.empty((k, n_t))
    slack = np.empty(k)
    hit = np.empty(k, dtype=np.int64)
    kernel = _evaluate_parallel if parallel else _evaluate_serial
    kernel(kernel_array(state), raw, int(n_fixed), kernel_array(mean), kernel_array(std),
           np.uint64(seed), ZX, ZF, kernel_array(limits), float(dt), obstacles.ox,
           obstacles.oy, obstacles.start, obstacles.hash_params(), obstacles.bounds,
           kernel_array(geom), float(margin), kernel_array(goal), float(cutoff),
           u, traj, clear, slack, hit, float(repulsion), sums)
    return u, traj, clear, slack, hit, sums


def evaluate(
    state: np.ndarray,
    raw: np.ndarray,
    limits: np.ndarray,
    dt: float,
    obstacles: ObstacleHash,
    geom: np.ndarray,
    margin: float,
    goal: np.ndarray,
    cutoff: float,
    parallel: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Clip, roll out and check K control sequences in one compiled pass.

    Parameters
    ----------
    state : (5,)
        x, y, yaw of the robot and its current v, omega.
    raw : (K, T, 2)
        Sampled (v, omega) sequences.
    limits : (5,)
        min_speed, max_speed, max_yaw_rate, max_accel, max_delta_yaw_rate.
    dt : float
        Step (s).
    obstacles : ObstacleHash
        The obstacle discs.
    geom : (6,)
        shape (0 circle, 1 rectangle), radius, half length, half width, circumscribed radius,
        obstacle disc radius.
    margin : float
        Clearance (m) every predicted pose must keep.
    goal : (3,)
        gx, gy and the squared arrival radius: poses after the first within it are not checked
        (the run ends there); 0 disables.
    cutoff : float
        Largest clearance reported (m).
    parallel : bool
        Split the samples over numba's threads (the same result; faster on idle cores, slower
        when the cores are oversubscribed).

    Returns
    -------
    u : (K, T, 2)
        The clipped sequences.
    traj : (K, T, 3)
        Poses after each step.
    clear : (K, T)
        Footprint clearance of each pose (at most ``cutoff``; -inf off the map).
    slack : (K,)
        Smallest clearance minus its requirement; > 0 means the rollout is collision-free.
    hit : (K,) int
        Index of the first step whose motion violates its requirement (T when none does).
    """
    r = kernel_array(raw)
    return _run(state, r, r.shape[0], np.zeros((r.shape[1], 2)), np.zeros(2), 0, limits, dt,
                obstacles, geom, margin, goal, cutoff, parallel)[:5]


def sample_evaluate(
    state: np.ndarray,
    fixed: np.ndarray,
    mean: np.ndarray,
    std: np.ndarray,
    seed: int,
    samples: int,
    limits: np.ndarray,
    dt: float,
    obstacles: ObstacleHash,
    geom: np.ndarray,
    margin: float,
    goal: np.ndarray,
    cutoff: float,
    parallel: bool = False,
    repulsion: float = 1.0,
) -> tuple[np.ndarray, ...]:
    """:func:`evaluate` of ``samples`` sequences drawn in the same pass: the first
    ``len(fixed)`` are ``fixed`` (F, T, 2), sample k beyond them is ``mean`` (T, 2) plus
    ``std`` (2,) times stream k of ``seed``
    (:func:`groundnav.control.mppi_noise.standard_normal` row k, reshaped (T, 2)).

    Returns ``raw`` (the sampled sequences), what :func:`evaluate` returns, and ``sums``
    (K, 3): each sample's mean of ``max(0, 1 - max(clear, 0) / repulsion)`` over its poses,
    its sum of ``max(-v, 0)`` and its sum of ``|raw - u|`` over both controls, in NumPy's
    pairwise order (:mod:`groundnav.control.mppi_sums`): what the obstacle, prefer-forward
    and constraint critics would compute from the arrays.
    """
    f = np.asarray(fixed, dtype=float)
    n_t = f.shape[1]
    raw = np.empty((int(samples), n_t, 2))
    n_fixed = min(len(f), len(raw))
    raw[:n_fixed] = f[:n_fixed]
    return (raw, *_run(state, raw, n_fixed, mean, std, seed, limits, dt, obstacles, geom,
                       margin, goal, cutoff, parallel, repulsion))


@njit(cache=True)
def _polyline_distance(traj, stride, seg):  # pragma: no cover - compiled
    k_n, n_t = traj.shape[0], traj.shape[1]
    n_s = (n_t + stride - 1) // stride
    out = np.empty((k_n, n_s))
    m = max(seg.shape[0] - 1, 1)
    ax = np.empty(m)
    ay = np.empty(m)
    ex = np.empty(m)
    ey = np.empty(m)
    inv = np.empty(m)
    for j in range(m):
        b = min(j + 1, seg.shape[0] - 1)
        ax[j], ay[j] = seg[j, 0], seg[j, 1]
        ex[j], ey[j] = seg[b, 0] - seg[j, 0], seg[b, 1] - seg[j, 1]
        ll = ex[j] * ex[j] + ey[j] * ey[j]
        inv[j] = 0.0 if ll <= 0.0 else 1.0 / ll
    px = np.empty(n_s)
    py = np.empty(n_s)
    best = np.empty(n_s)
    for k in range(k_n):
        for i in range(n_s):
            t = min(i * stride + stride - 1, n_t - 1)
            px[i], py[i] = traj[k, t, 0], traj[k, t, 1]
            best[i] = np.inf
        for j in range(m):  # segments outside, poses inside: the inner loop vectorises
            axj, ayj, exj, eyj, invj = ax[j], ay[j], ex[j], ey[j], inv[j]
            for i in range(n_s):
                qx, qy = px[i] - axj, py[i] - ayj
                f = min(max((qx * exj + qy * eyj) * invj, 0.0), 1.0)
                dx, dy = qx - f * exj, qy - f * eyj
                d2 = dx * dx + dy * dy
                best[i] = d2 if d2 < best[i] else best[i]
        for i in range(n_s):
            out[k, i] = math.sqrt(best[i])
    return out


def polyline_distance(trajectories: np.ndarray, polyline: np.ndarray,
                      stride: int = 1) -> np.ndarray:
    """(K, ceil(T / stride)) distance (m) of every ``stride``-th pose (the last of each group
    of ``stride``, so the final pose is always included) to the (M, 2) polyline."""
    seg = kernel_array(np.asarray(polyline, dtype=float).reshape(-1, 2))
    return _polyline_distance(kernel_array(trajectories), int(stride), seg)


@njit(cache=True)
def _pursuit(state, lim, dt, n_t, path, lookahead, gain, out):  # pragma: no cover - compiled
    n_p = path.shape[0]
    for k in range(lookahead.shape[0]):
        x, y, yaw, v, w = state[0], state[1], state[2], state[3], state[4]
        near = 0
        for t in range(n_t):
            best = np.inf
            for j in range(near, n_p):  # the nearest path point, never going back
                d2 = (path[j, 0] - x) ** 2 + (path[j, 1] - y) ** 2
                if d2 < best:
                    best, near = d2, j
            j = near
            while j < n_p - 1 and ((path[j, 0] - x) ** 2 + (path[j, 1] - y) ** 2
                                   < lookahead[k] ** 2):
                j += 1
            err = math.atan2(path[j, 1] - y, path[j, 0] - x) - yaw
            err = (err + math.pi) % (2.0 * math.pi) - math.pi
            w_goal = max(-lim[2], min(lim[2], gain * err))
            v_goal = lim[1] * max(math.cos(err), 0.0) ** 2
            v = _clip(v_goal, v, lim[0], lim[1], lim[3] * dt)
            w = _clip(w_goal, w, -lim[2], lim[2], lim[4] * dt)
            out[k, t, 0] = v
            out[k, t, 1] = w
            yaw += w * dt
            x += v * math.cos(yaw) * dt
            y += v * math.sin(yaw) * dt


def pursuit_sequences(state: np.ndarray, limits: np.ndarray, dt: float, steps: int,
                      path: np.ndarray, lookaheads: np.ndarray, gain: float = 3.0) -> np.ndarray:
    """(L, T, 2) control sequences that chase the point ``lookahead`` m ahead on ``path``, one
    per lookahead: yaw rate ``gain`` x heading error, speed max_speed x cos^2(heading error)
    (turn in place when the point is behind), within the acceleration limits.

    A pure-pursuit flavoured seed for the sampler (R. C. Coulter, "Implementation of the Pure
    Pursuit Path Tracking Algorithm", CMU-RI-TR-92-01, 1992, simplified to a heading
    controller): Gaussian noise around a stalled warm start rarely finds "turn, then go".
    """
    look = kernel_array(lookaheads)
    out = np.empty((len(look), int(steps), 2))
    _pursuit(kernel_array(state), kernel_array(limits), float(dt), int(steps),
             kernel_array(np.asarray(path, dtype=float).reshape(-1, 2)), look, float(gain), out)
    return out
