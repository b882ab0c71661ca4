"""Tracker: velocity estimates on straight movers, tracks through occlusion, birth and death;
the range sensor's view of moving discs."""

from __future__ import annotations

import numpy as np
import pytest

from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid
from groundnav.navigation.tracking import Tracker
from groundnav.sim.movers import Movers
from groundnav.sim.sensor import RangeSensor

DT = 0.1


def _straight(rng: np.random.Generator, n: int) -> Movers:
    """``n`` straight movers, far apart (rows of a 3 m lattice), 0.1-1 m/s in any direction."""
    starts = [(3.0 * i, 3.0 * (i % 2)) for i in range(n)]
    speed = rng.uniform(0.1, 1.0, n)
    heading = rng.uniform(-np.pi, np.pi, n)
    vel = np.column_stack([speed * np.cos(heading), speed * np.sin(heading)])
    return Movers(np.full(n, 0.2), [None] * n, [None] * n, starts, list(vel), [0.0] * n)


def _run(tracker: Tracker, movers: Movers, steps: int, rng=None, noise: float = 0.0,
         hidden=lambda k, i: False) -> None:
    for k in range(steps + 1):
        t = k * DT
        pos = movers.positions(t)[0]
        seen = np.array([not hidden(k, i) for i in range(len(movers))])
        z = pos[seen]
        if noise:
            z = z + rng.normal(0.0, noise, z.shape)
        tracker.update(t, z, movers.radii[seen])


def _match(mo, truth: np.ndarray) -> np.ndarray:
    """Index of the track nearest each true position."""
    d = np.hypot(*(mo.positions[:, None, :] - truth[None]).transpose(2, 0, 1))
    return d.argmin(axis=0)


def test_velocity_within_5cm_per_s_after_one_second_noise_free():
    rng = np.random.default_rng(0)
    movers = _straight(rng, 4)
    tracker = Tracker()
    _run(tracker, movers, 10)
    mo = tracker.obstacles(1.0)
    assert len(mo) == 4
    idx = _match(mo, movers.positions(1.0)[0])
    err = np.hypot(*(mo.velocities[idx] - movers.velocities(1.0)).T)
    assert err.max() < 0.05
    np.testing.assert_allclose(mo.radii, 0.2)


def test_velocity_within_5cm_per_s_after_one_second_with_5mm_detection_noise():
    errors = []
    for seed in range(40):
        rng = np.random.default_rng(seed)
        movers = _straight(rng, 3)
        tracker = Tracker(noise=0.005, accel_noise=0.3)
        _run(tracker, movers, 10, rng, noise=0.005)
        mo = tracker.obstacles(1.0)
        assert len(mo) == 3
        idx = _match(mo, movers.positions(1.0)[0])
        errors += np.hypot(*(mo.velocities[idx] - movers.velocities(1.0)).T).tolist()
    errors = np.asarray(errors)
    # 5 mm noise over 1 s at 10 Hz: the slope of 11 points has ~0.01 m/s spread per axis
    assert np.mean(errors < 0.05) >= 0.95
    assert np.median(errors) < 0.025


def test_a_track_survives_one_second_of_occlusion_and_keeps_its_id():
    movers = Movers([0.2], [None], [None], [(0.0, 0.0)], [(0.8, 0.3)], [0.0])
    tracker = Tracker()
    # seen for 1 s, hidden for the next 1 s (10 steps), then seen again
    _run(tracker, movers, 30, hidden=lambda k, i: 11 <= k <= 20)
    mo = tracker.obstacles(3.0)
    assert len(mo) == 1 and mo.ids.tolist() == [0]  # no second track was born
    np.testing.assert_allclose(mo.positions[0], movers.positions(3.0)[0, 0], atol=1e-6)
    np.testing.assert_allclose(mo.velocities[0], [0.8, 0.3], atol=1e-3)


def test_during_occlusion_the_track_coasts_at_its_velocity():
    movers = Movers([0.2], [None], [None], [(0.0, 0.0)], [(1.0, 0.0)], [0.0])
    tracker = Tracker()
    _run(tracker, movers, 20, hidden=lambda k, i: k > 10)
    mo = tracker.obstacles(2.0)
    np.testing.assert_allclose(mo.positions[0], [2.0, 0.0], atol=1e-4)


def test_tracks_die_after_max_coast_and_new_ones_are_born():
    tracker = Tracker(max_coast=0.5)
    tracker.update(0.0, np.array([[0.0, 0.0]]), np.array([0.1]))
    tracker.update(0.3, np.zeros((0, 2)), np.zeros(0))
    assert len(tracker.obstacles(0.3)) == 1
    tracker.update(0.6, np.zeros((0, 2)), np.zeros(0))
    assert len(tracker.obstacles(0.6)) == 0
    tracker.update(0.7, np.array([[5.0, 5.0], [0.0, 0.0]]), np.array([0.1, 0.3]))
    mo = tracker.obstacles(0.7)
    assert sorted(mo.ids.tolist()) == [1, 2] and sorted(mo.radii.tolist()) == [0.1, 0.3]


def test_a_detection_outside_the_gate_starts_a_new_track():
    tracker = Tracker(gate=0.5)
    tracker.update(0.0, np.array([[0.0, 0.0]]), np.array([0.1]))
    tracker.update(0.1, np.array([[0.6, 0.0]]), np.array([0.1]))
    assert len(tracker.obstacles(0.1)) == 2


@pytest.mark.parametrize("field,value", [("gate", 0.0), ("max_coast", -1.0),
                                         ("noise", float("nan")), ("accel_noise", 0.0)])
def test_bad_settings_are_one_line_errors(field, value):
    with pytest.raises(ConfigError, match=f"tracking.{field}"):
        Tracker(**{field: value})


def test_sensor_sees_moving_discs_with_occlusion_by_discs_points_and_cells():
    s = RangeSensor(5.0)
    centres = np.array([[2.0, 0.0], [4.0, 0.0], [0.0, 3.0], [0.0, -4.9], [6.0, 6.0]])
    radii = np.array([0.3, 0.2, 0.2, 0.2, 0.2])
    # [1] is behind [0]; [3] is in range by its near edge; [4] is out of range
    assert s.visible_discs((0, 0), centres, radii).tolist() == [True, False, True, True, False]
    # a static disc at (0, 1.5) hides [2]
    seen = s.visible_discs((0, 0), centres, radii, occluders=np.array([[0.0, 1.5]]),
                           occluder_radius=0.3)
    assert seen.tolist() == [True, False, False, True, False]
    # an occupied cell between the sensor and [0]
    rows = ["." * 12] * 12
    rows[5] = "." * 6 + "#" + "." * 5  # the cell x in [0.5, 1.5], y in [-0.5, 0.5]
    grid = OccupancyGrid.from_ascii(rows, origin=(-5.5, -6.5))
    assert grid.is_occupied_at(1.0, 0.0)
    seen = s.visible_discs((0, 0), centres, radii, grid=grid)
    assert not seen[0] and seen[2]


def test_occlusion_by_a_static_disc_lasting_over_a_second_is_bridged_by_the_tracker():
    """End to end through the sensor: a mover walks behind a static disc."""
    s = RangeSensor(6.0)
    movers = Movers([0.2], [None], [None], [(4.0, -2.0)], [(0.0, 1.0)], [0.0])
    occluder = np.array([[2.0, 0.0]])
    tracker = Tracker()
    hidden_steps = 0
    for k in range(41):
        t = k * DT
        pos = movers.positions(t)[0]
        seen = s.visible_discs((0.0, 0.0), pos, movers.radii, occluders=occluder,
                               occluder_radius=0.25)
        hidden_steps += int(not seen[0])
        tracker.update(t, pos[seen], movers.radii[seen])
    assert hidden_steps >= 10  # at least 1 s out of view
    mo = tracker.obstacles(4.0)
    assert mo.ids.tolist() == [0]
    np.testing.assert_allclose(mo.velocities[0], [0.0, 1.0], atol=1e-3)
