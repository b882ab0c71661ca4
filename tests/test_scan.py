"""The laser scan (sim/scan.py): hand-checked geometry, a ray-marching oracle, and agreement
with the range sensor over a recorded run."""

from __future__ import annotations

import math

import numpy as np
import pytest

import groundnav as gn
from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid
from groundnav.navigation.navigator import Navigator
from groundnav.sim.scan import ScanGeometry, cast_scan


def _march(geometry, pose, discs, radius, boxes, half, step=1e-3):
    """Oracle: walk every beam in small steps; the first point inside an obstacle."""
    out = np.full(geometry.beams, np.inf)
    s = np.arange(0.0, geometry.range_max + step, step)
    for b, a in enumerate(pose[2] + geometry.angles()):
        px, py = pose[0] + s * math.cos(a), pose[1] + s * math.sin(a)
        inside = np.zeros(len(s), dtype=bool)
        for cx, cy in discs:
            inside |= np.hypot(px - cx, py - cy) <= radius
        for cx, cy in boxes:
            inside |= (np.abs(px - cx) <= half) & (np.abs(py - cy) <= half)
        if inside.any():
            out[b] = s[np.argmax(inside)]
    return out


def test_hand_checked_returns() -> None:
    g = ScanGeometry.full_circle(8, 5.0)
    assert g.angles()[4] == 0.0 and math.isclose(g.angle_increment, math.pi / 4)
    # a disc of radius 0.5 at 3 m ahead: the forward beam enters it at 2.5 m
    r = cast_scan(g, (1.0, 1.0, 0.0), np.array([[4.0, 1.0]]), 0.5)
    assert r[4] == pytest.approx(2.5) and np.isinf(np.delete(r, 4)).all()
    # a wall y = 3 from x = -2 to 6 ahead of a robot at (2, 0) turned by pi/2
    r = cast_scan(g, (2.0, 0.0, math.pi / 2), np.zeros((0, 2)), segments=np.array(
        [[-2.0, 3.0, 6.0, 3.0]]))
    assert r[4] == pytest.approx(3.0)
    # the beams 45 degrees either side meet it at 3 sqrt(2) = 4.24 m (< range 5)
    assert r[3] == pytest.approx(3 * math.sqrt(2)) and r[5] == pytest.approx(3 * math.sqrt(2))
    assert np.isinf(r[[0, 1, 7]]).all()


def test_occlusion_nearest_return_wins() -> None:
    g = ScanGeometry.full_circle(4, 10.0)
    pts = np.array([[2.0, 0.0], [6.0, 0.0]])
    assert cast_scan(g, (0.0, 0.0, 0.0), pts, 0.3)[2] == pytest.approx(1.7)
    assert cast_scan(g, (0.0, 0.0, 0.0), pts)[2] == pytest.approx(2.0)  # bare points too


def test_beyond_range_is_inf_and_inside_is_zero() -> None:
    g = ScanGeometry.full_circle(4, 3.0)
    assert np.isinf(cast_scan(g, (0.0, 0.0, 0.0), np.array([[3.6, 0.0]]), 0.5)).all()
    assert (cast_scan(g, (0.0, 0.0, 0.0), np.array([[0.1, 0.0]]), 0.5) == 0.0).all()


def test_matches_a_ray_marching_oracle() -> None:
    rng = np.random.default_rng(3)
    grid = OccupancyGrid.from_array(rng.random((12, 12)) < 0.15, resolution=0.5)
    discs = rng.uniform(0.0, 6.0, size=(15, 2))
    pose = (3.1, 2.9, 0.4)
    grid = OccupancyGrid.from_array(grid.occupied & ~_cell_near(grid, pose[:2], 0.5), 0.5)
    discs = discs[np.hypot(*(discs - pose[:2]).T) > 0.4]
    g = ScanGeometry.full_circle(90, 4.0)
    got = cast_scan(g, pose, discs, 0.2, grid=grid)
    want = _march(g, pose, discs, 0.2, grid.occupied_points(), 0.25)
    assert np.isfinite(got).sum() > 30
    np.testing.assert_array_equal(np.isinf(got), np.isinf(want))
    fin = np.isfinite(got)
    np.testing.assert_allclose(got[fin], want[fin], atol=2e-3)


def _cell_near(grid: OccupancyGrid, xy, radius: float) -> np.ndarray:
    pts = grid.occupied_points()
    near = np.zeros_like(grid.occupied)
    for x, y in pts[np.hypot(*(pts - np.asarray(xy)).T) < radius + 0.5]:
        near[grid.world_to_cell(x, y)] = True
    return near


def test_bad_beam_count_is_refused() -> None:
    with pytest.raises(ConfigError, match="scan beams"):
        ScanGeometry.full_circle(0, 3.0)


def test_recorded_scans_agree_with_the_range_sensor() -> None:
    sc = gn.get_scenario("subgoal-12x12")
    nav = Navigator(sc, record_scan=True, scan_beams=180)
    trace = nav.run()
    geom = trace.scan_geometry
    assert len(trace.scans) == trace.steps > 0
    assert geom.range_max == sc.sensor.range
    p = nav.parts
    world = np.vstack([p.known, p.unknown])
    checked = 0
    for k in range(0, trace.steps, 7):
        pose, ranges = trace.poses[k], trace.scans[k]
        seen = p.sensor.visible(pose[:2], p.unknown, occluders=p.world.points)
        rel = p.unknown - pose[:2]
        dist = np.hypot(*rel.T)
        beam = geom.beam_of(np.arctan2(rel[:, 1], rel[:, 0]) - pose[2])
        for i in np.flatnonzero(seen):  # every seen obstacle returns on its beam (or nearer)
            assert ranges[beam[i]] <= dist[i] + 1e-9
            checked += 1
        fin = np.flatnonzero(np.isfinite(ranges))  # every return is a world point on its beam
        for b in fin:
            a = pose[2] + geom.angles()[b]
            hit = pose[:2] + ranges[b] * np.array([math.cos(a), math.sin(a)])
            gap = np.hypot(*(world - hit).T).min()
            assert gap <= ranges[b] * geom.angle_increment / 2 + 1e-9
    assert checked > 0
