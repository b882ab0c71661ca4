"""The lean search kernel: optional exploration record, expansion order, buffer reuse.

Truth: scipy.sparse.csgraph distances (Dijkstra must expand cells in nondecreasing distance)
and the same query run with and without recording.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra as cs_dijkstra

from groundnav.grid import OccupancyGrid
from groundnav.planning import AStar, Dijkstra, plan, plan_cells
from groundnav.planning._search import clear_workspaces, lean_workspace

SQRT2 = math.sqrt(2.0)


def grid_distances(occ: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    """Shortest 8-connected no-corner-cutting distances from ``start`` (csgraph)."""
    rows, cols = occ.shape
    src, dst, wts = [], [], []
    for r, c in np.argwhere(~occ):
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                nr, nc = r + dr, c + dc
                if (dr, dc) == (0, 0) or not (0 <= nr < rows and 0 <= nc < cols):
                    continue
                if occ[nr, nc] or (dr and dc and (occ[nr, c] or occ[r, nc])):
                    continue
                src.append(r * cols + c)
                dst.append(nr * cols + nc)
                wts.append(SQRT2 if dr and dc else 1.0)
    g = coo_matrix((wts, (src, dst)), shape=(rows * cols,) * 2).tocsr()
    return cs_dijkstra(g, indices=start[0] * cols + start[1]).reshape(rows, cols)


def endpoints(occ: np.ndarray) -> tuple[tuple[int, int], tuple[int, int]]:
    labels, _ = ndimage.label(~occ)
    cells = np.argwhere(labels == np.bincount(labels[labels > 0]).argmax())
    return tuple(int(v) for v in cells[0]), tuple(int(v) for v in cells[-1])


@pytest.fixture
def random_case():
    occ = np.random.default_rng(21).random((70, 90)) < 0.25
    return OccupancyGrid(occ, resolution=0.5), *endpoints(occ)


@pytest.mark.parametrize("planner", ["astar", "dijkstra"])
def test_record_explored_changes_nothing_but_the_record(random_case, planner) -> None:
    grid, s, g = random_case
    off = plan_cells(grid, s, g, planner=planner)
    on = plan_cells(grid, s, g, planner=planner, record_explored=True)
    assert off.explored.shape == (0, 2) and off.explored.dtype == np.int64
    assert len(on.explored) == on.expanded == off.expanded
    assert on.cost == off.cost
    np.testing.assert_array_equal(on.cells, off.cells)
    # each cell expanded once, the start first and the goal last
    assert len({tuple(c) for c in on.explored}) == on.expanded
    assert tuple(on.explored[0]) == s and tuple(on.explored[-1]) == g
    assert not np.asarray(grid.occupied)[on.explored[:, 0], on.explored[:, 1]].any()


def test_dijkstra_expands_in_nondecreasing_distance(random_case) -> None:
    grid, s, g = random_case
    dist = grid_distances(np.asarray(grid.occupied), s)
    p = plan_cells(grid, s, g, planner="dijkstra", record_explored=True)
    d = dist[p.explored[:, 0], p.explored[:, 1]]
    assert np.all(np.diff(d) >= -1e-9)
    # it stops at the goal: every cell strictly nearer than the goal was expanded
    assert p.expanded == np.count_nonzero(dist < dist[g] - 1e-9) + np.count_nonzero(
        np.abs(dist[p.explored[:, 0], p.explored[:, 1]] - dist[g]) <= 1e-9)


def test_record_explored_reaches_zone_queries() -> None:
    occ = np.zeros((20, 20), dtype=bool)
    occ[10, 5:15] = True
    grid = OccupancyGrid(occ, resolution=0.1)
    kw = {"robot_radius": 0.25}
    start, goal = (1.0, 0.85), (1.0, 1.6)  # the start is 0.15 m from the wall: inside the zone
    off = plan(grid, start, goal, **kw)
    on = plan(grid, start, goal, record_explored=True, **kw)
    assert off.notes and off.explored.shape == (0, 2)
    assert len(on.explored) == on.expanded == off.expanded
    graded = plan(grid, start, goal, cost_weight=2.0, inflation_radius=0.6, **kw)
    assert graded.notes and graded.weighted_cost > graded.cost > 0


def test_planners_record_only_when_asked(random_case) -> None:
    grid, s, g = random_case
    assert AStar().plan_cells(grid, s, g).explored.size == 0
    assert Dijkstra(record_explored=True).plan_cells(grid, s, g).explored.size > 0
    assert "record_explored=True" in repr(AStar(record_explored=True))


def test_workspace_is_restored_after_every_kind_of_query(random_case) -> None:
    grid, s, g = random_case
    clear_workspaces()
    rows, cols = grid.shape
    first = plan_cells(grid, s, g)
    plan_cells(grid, s, g, planner="dijkstra", cost_weight=1.0, inflation_radius=1.0)
    again = plan_cells(grid, s, g)
    assert (first.cost, first.expanded) == (again.cost, again.expanded)
    ws = lean_workspace((rows + 2) * (cols + 2))
    assert np.all(ws.pos == -2)
