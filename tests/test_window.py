"""Window sampling and trajectory helpers against plain NumPy oracles written independently."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from groundnav.control.window import arrival_steps, axis_samples, rollout, sample_window


def axis_oracle(lo: float, hi: float, res: float) -> np.ndarray:
    """The documented rule in NumPy: lattice from lo, hi appended, snapped, np.unique."""
    n = int(math.floor((hi - lo) / res + 1e-9)) + 1
    values = [lo + res * i for i in range(n)]
    if (hi - lo) - (n - 1) * res > 1e-9 * max(1.0, res):
        values.append(hi)
    elif n > 1:
        values[-1] = hi
    v = np.array(values)
    q = v / res
    snap = np.abs(q - np.rint(q)) < 1e-6
    v[snap] = np.rint(q[snap]) * res
    return np.unique(v)


ends = st.floats(-3.0, 3.0, allow_nan=False)
resolutions = st.sampled_from([0.01, 0.02, 0.05, 0.1, math.radians(0.1), math.radians(1.0)])


@settings(max_examples=200, deadline=None)
@given(ends, st.floats(0.0, 0.5), resolutions)
def test_axis_samples_match_the_numpy_oracle(lo, span, res):
    got = axis_samples(lo, lo + span, res)
    np.testing.assert_array_equal(got, axis_oracle(lo, lo + span, res))


def test_axis_samples_merge_ends_closer_than_the_snap_tolerance():
    # hi lies 1e-7 resolutions above the lattice value 3 * 0.1, far enough to be appended
    # (> 1e-9) but near enough to snap onto it (< 1e-6): the two become one value
    vs = axis_samples(0.0, 0.3 + 1e-8, 0.1)
    np.testing.assert_array_equal(vs, [0.0, 0.1, 0.2, 0.30000000000000004])
    assert axis_samples(0.25, 0.25, 0.1).tolist() == [0.25]


@settings(max_examples=50, deadline=None)
@given(ends, st.floats(0.0, 0.2), ends, st.floats(0.0, 0.5), resolutions)
def test_sample_window_is_the_v_major_product(v_lo, v_span, w_lo, w_span, res):
    window = (v_lo, v_lo + v_span, w_lo, w_lo + w_span)
    vs = axis_oracle(v_lo, v_lo + v_span, 0.01)
    ws = axis_oracle(w_lo, w_lo + w_span, res)
    got = sample_window(window, 0.01, res)
    assert got.shape == (len(vs) * len(ws), 2)
    np.testing.assert_array_equal(got[:, 0], np.repeat(vs, len(ws)))
    np.testing.assert_array_equal(got[:, 1], np.tile(ws, len(vs)))


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 40), st.floats(0.05, 2.0))
def test_arrival_steps_count_poses_up_to_the_first_inside(seed, steps, radius):
    rng = np.random.default_rng(seed)
    samples = np.column_stack([rng.uniform(-0.5, 1.0, 30), rng.uniform(-1.0, 1.0, 30)])
    traj = rollout(np.array([0.0, 0.0, rng.uniform(-3, 3)]), samples, 0.1, steps)
    goal = rng.uniform(-1.5, 1.5, 2)
    got = arrival_steps(traj, goal, radius)
    for i in range(len(traj)):
        inside = np.hypot(*(traj[i, :, :2] - goal).T) <= radius * (1 + 1e-12)
        first = int(np.argmax(inside)) + 1 if inside.any() else steps
        assert got[i] == first


def test_kernels_compile_one_specialisation_for_any_input_layout():
    """Read-only and strided inputs give the same results as plain ones and reuse the one
    compiled specialisation of each kernel (another would cost a compile on first use)."""
    from groundnav.control import obstacles, window
    from groundnav.control.obstacles import PointObstacles
    from groundnav.robot import KinematicLimits, RobotModel

    samples = sample_window((0.0, 0.5, -0.4, 0.4), 0.1, 0.1)
    traj = rollout(np.array([0.0, 0.0, 0.3]), samples, 0.1, 12)
    frozen = traj.copy()
    frozen.setflags(write=False)
    strided = np.repeat(traj, 2, axis=0)[::2]
    pts = np.array([[1.0, 0.2], [0.4, -0.5], [2.0, 1.0]])
    circle = RobotModel(KinematicLimits(1.0, -0.5, 1.0, 0.5, 1.0), "circle", 0.3)
    rect = RobotModel(KinematicLimits(1.0, -0.5, 1.0, 0.5, 1.0), "rectangle", 0.3, 0.6, 0.4)
    for one in (PointObstacles(pts), PointObstacles(pts[:1])):
        for robot in (circle, rect):
            want = one.min_clearance(traj, robot, 3.0)
            for t in (frozen, strided):
                np.testing.assert_array_equal(one.min_clearance(t, robot, 3.0), want)
            poses = frozen[:, 0]
            np.testing.assert_array_equal(one.clearance(poses, robot, 3.0),
                                          one.clearance(traj[:, 0].copy(), robot, 3.0))
            np.testing.assert_array_equal(one.clearance(frozen[:1, 0], robot),
                                          one.clearance(traj[:1, 0].copy(), robot))
    ro_samples = samples.copy()
    ro_samples.setflags(write=False)
    np.testing.assert_array_equal(rollout(np.zeros(3), ro_samples, 0.1, 5),
                                  rollout(np.zeros(3), samples, 0.1, 5))
    np.testing.assert_array_equal(arrival_steps(frozen, (0.3, 0.1), 0.2),
                                  arrival_steps(traj, (0.3, 0.1), 0.2))
    kernels = [window._rollout, window._arrival_steps, obstacles._gather_xy,
               obstacles._circle_min_d2, obstacles._circle_min_dist, obstacles._rect_min_dist,
               obstacles._row_min]
    for kernel in kernels:
        assert len(kernel.signatures) == 1, (kernel.__name__, kernel.signatures)
