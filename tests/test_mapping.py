"""The navigator's live map: local inflation updates equal a full re-inflation."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import groundnav as gn
from groundnav.grid import OccupancyGrid
from groundnav.navigation.mapping import LiveMap, disc_offsets


def test_disc_offsets_by_hand() -> None:
    # radius 1.5 cells: the 3x3 block (corners at 1.414) but not (0, 2)-type cells at 2
    d = {tuple(o) for o in disc_offsets(1.5, 1.0).tolist()}
    assert d == {(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1)}
    assert disc_offsets(0.0, 0.1).tolist() == [[0, 0]]
    assert len(disc_offsets(1.0, 0.1)) == 317  # lattice points in a radius-10 disc (Gauss)


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    resolution=st.sampled_from([0.05, 0.1, 0.3, 1.0]),
    radius=st.floats(0.0, 1.5),
)
def test_local_updates_equal_full_inflation(seed: int, resolution: float, radius: float) -> None:
    rng = np.random.default_rng(seed)
    grid = OccupancyGrid(rng.random((30, 40)) < 0.03, resolution, (-1.0, 2.0))
    live = LiveMap(grid, radius)
    for _ in range(4):
        pts = np.column_stack([rng.uniform(-2.0, -1.0 + 41 * resolution, 5),
                               rng.uniform(1.0, 2.0 + 31 * resolution, 5)])
        live.add(pts)
        full = OccupancyGrid(live.grid.occupied, resolution, (-1.0, 2.0)).inflated(radius)
        np.testing.assert_array_equal(live.inflated.occupied, full.occupied)
        if radius > 0 and live.grid.occupied.any():
            assert live.grid.inflated(radius) is live.inflated  # planners reuse it
    assert live.add(np.zeros((0, 2))) == 0


def test_a_local_planner_only_run_allocates_no_grid() -> None:
    # 15 km to the goal: a 1 m grid over that area would be 225 million cells
    trace = gn.simulate((0.0, 0.0, 0.0), (15000.0, 15000.0), [[2.0, 2.0]], max_time=1.0)
    assert trace.grid is None and trace.outcome is gn.Outcome.TIMEOUT
