"""OccupancyGrid against independent truth: hand-placed points, brute-force distances, floors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import groundnav as gn
from groundnav import grid as grid_module
from groundnav.errors import ConfigError, MapError, OutOfBounds, PlanningError, short_repr
from groundnav.grid import OccupancyGrid


def brute_distance(occ: np.ndarray, resolution: float) -> np.ndarray:
    """Distance from every cell centre to the nearest occupied cell centre, by enumeration."""
    rows, cols = occ.shape
    out = np.full(occ.shape, np.inf)
    pts = np.argwhere(occ)
    for r in range(rows):
        for c in range(cols):
            for pr, pc in pts:
                out[r, c] = min(out[r, c], math.hypot(r - pr, c - pc) * resolution)
    return out


def random_occupancy(seed: int, shape: tuple[int, int], density: float) -> np.ndarray:
    return np.random.default_rng(seed).random(shape) < density


# ----------------------------------------------------------------- construction
def test_from_points_cells_by_hand() -> None:
    grid = OccupancyGrid.from_points([0.0, 2.5, 5.0, 0.99], [0.0, 1.0, 5.0, 3.2], resolution=1.0)
    # bounds x, y in [0, 5]; cell centres on the lattice 0, 1, ..., 5 -> 6 cells per axis and
    # the origin (lower-left corner of cell (0, 0)) half a cell below: (-0.5, -0.5)
    assert grid.shape == (6, 6)
    assert grid.origin == (-0.5, -0.5)
    expected = np.zeros((6, 6), dtype=bool)
    expected[0, 0] = True  # (0, 0)
    expected[1, 3] = True  # (2.5, 1.0): nearest node x = 3 (a half rounds up), y = 1
    expected[5, 5] = True  # (5, 5) on the max bound still inside
    expected[3, 1] = True  # (0.99, 3.2): nodes x = 1, y = 3
    np.testing.assert_array_equal(grid.occupied, expected)
    # each occupied cell's centre is the lattice node nearest to its point
    np.testing.assert_allclose(grid.cell_to_world(3, 1), (1.0, 3.0))


def test_from_points_with_bounds_and_fine_resolution() -> None:
    grid = OccupancyGrid.from_points([0.26, -0.74], [0.74, 0.01], 0.5, bounds=(-1.0, 1.0, 0.0, 1.0))
    # lattice x = -1, -0.5, ..., 1 (5 nodes), y = 0, 0.5, 1 (3 nodes)
    assert grid.shape == (3, 5)
    assert grid.origin == (-1.25, -0.25)
    # (0.26, 0.74): nearest node (0.5, 0.5) = col 3, row 1
    # (-0.74, 0.01): nearest node (-0.5, 0.0) = col 1, row 0
    assert sorted(map(tuple, np.argwhere(grid.occupied).tolist())) == [(0, 1), (1, 3)]


def test_from_points_outside_bounds_is_refused() -> None:
    with pytest.raises(MapError, match=r"\(3, 0\).*outside"):
        OccupancyGrid.from_points([3.0], [0.0], 1.0, bounds=(0.0, 2.0, 0.0, 2.0))


def test_from_ascii_top_line_is_top_row() -> None:
    grid = OccupancyGrid.from_ascii("#..\n...\n..@\n", resolution=0.5, origin=(1.0, 1.0))
    assert grid.shape == (3, 3)
    assert grid.occupied[2, 0]  # top-left character
    assert grid.occupied[0, 2]  # bottom-right character
    assert grid.occupied.sum() == 2
    # top-left cell centre: x = 1 + 0.25, y = 1 + 2.5 * 0.5
    assert grid.is_occupied_at(1.25, 2.25)
    assert not grid.is_occupied_at(1.25, 1.25)


def test_from_array_top_row_first_flips() -> None:
    arr = np.array([[1, 0], [0, 0]])
    assert OccupancyGrid.from_array(arr).occupied[0, 0]
    assert OccupancyGrid.from_array(arr, top_row_first=True).occupied[1, 0]


def test_grid_is_immutable_copy() -> None:
    arr = np.zeros((2, 2), dtype=bool)
    grid = OccupancyGrid(arr)
    arr[0, 0] = True
    assert not grid.occupied[0, 0]
    with pytest.raises(ValueError):
        grid.occupied[0, 0] = True


# ----------------------------------------------------------------- geometry
def test_world_to_cell_floors() -> None:
    grid = OccupancyGrid(np.zeros((4, 5), dtype=bool), 0.5, (-1.0, 2.0))
    assert grid.world_to_cell(-1.0, 2.0) == (0, 0)  # lower-left corner
    assert grid.world_to_cell(-0.5, 2.5) == (1, 1)  # exactly on a cell boundary -> next cell
    assert grid.world_to_cell(-0.51, 2.49) == (0, 0)
    assert grid.world_to_cell(-1.01, 1.99) == (-1, -1)  # floor, not truncation toward zero
    assert grid.world_to_cell(1.49, 3.99) == (3, 4)
    assert not grid.in_bounds(*grid.world_to_cell(1.5, 3.0))
    assert grid.is_occupied_at(1.5, 3.0)  # outside the map counts as blocked


def test_cell_to_world_is_centre_and_round_trips() -> None:
    grid = OccupancyGrid(np.zeros((6, 7), dtype=bool), 0.3, (2.0, -1.0))
    assert grid.cell_to_world(0, 0) == pytest.approx((2.15, -0.85))
    assert grid.cell_to_world(5, 6) == pytest.approx((2.0 + 6.5 * 0.3, -1.0 + 5.5 * 0.3))
    rows, cols = np.meshgrid(np.arange(6), np.arange(7), indexing="ij")
    x, y = grid.cell_to_world(rows, cols)
    r, c = grid.world_to_cell(x, y)
    np.testing.assert_array_equal(r, rows)
    np.testing.assert_array_equal(c, cols)


def test_extent() -> None:
    grid = OccupancyGrid(np.zeros((4, 5), dtype=bool), 0.5, (-1.0, 2.0))
    assert grid.extent == (-1.0, 1.5, 2.0, 4.0)


# ----------------------------------------------------------------- derived grids
@pytest.mark.parametrize("seed", range(5))
def test_distance_field_matches_brute_force(seed: int) -> None:
    occ = random_occupancy(seed, (9, 12), 0.1)
    occ[4, 5] = True
    grid = OccupancyGrid(occ, 0.25)
    np.testing.assert_allclose(grid.distance_field(), brute_distance(occ, 0.25), atol=1e-12)


def test_distance_field_empty_grid_is_inf() -> None:
    assert np.all(np.isinf(OccupancyGrid(np.zeros((3, 3), dtype=bool)).distance_field()))


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("radius", [0.5, 1.0, math.sqrt(2.0), 2.0, 2.3, math.sqrt(5.0)])
def test_inflated_matches_brute_force(seed: int, radius: float) -> None:
    occ = random_occupancy(seed, (10, 11), 0.08)
    occ[0, 0] = True
    grid = OccupancyGrid(occ, 0.5)
    r_m = radius * 0.5
    # exact ties (radius = sqrt(k) cells) are included: "within" means distance <= radius
    rows, cols = occ.shape
    expected = np.zeros_like(occ)
    for r in range(rows):
        for c in range(cols):
            for pr, pc in np.argwhere(occ):
                if (r - pr) ** 2 + (c - pc) ** 2 <= radius**2 + 1e-9:
                    expected[r, c] = True
    np.testing.assert_array_equal(grid.inflated(r_m).occupied, expected)


def test_inflated_zero_radius_and_unknown_kept() -> None:
    unk = np.zeros((3, 3), dtype=bool)
    unk[2, 2] = True
    grid = OccupancyGrid(np.eye(3, dtype=bool), 1.0, (0.0, 0.0), unk)
    np.testing.assert_array_equal(grid.inflated(0.0).occupied, grid.occupied)
    big = grid.inflated(1.0)
    np.testing.assert_array_equal(big.unknown, unk)
    assert big.occupied.sum() == 9 - 2  # only (0, 2) and (2, 0) are sqrt(2) away
    assert not grid.occupied[0, 1]  # the original is untouched


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    shape=st.tuples(st.integers(1, 12), st.integers(1, 12)),
    resolution=st.floats(0.05, 2.0),
    r1=st.floats(0.0, 5.0),
    r2=st.floats(0.0, 5.0),
)
def test_inflation_is_monotone_in_radius(
    seed: int, shape: tuple[int, int], resolution: float, r1: float, r2: float
) -> None:
    small, large = sorted((r1, r2))
    grid = OccupancyGrid(random_occupancy(seed, shape, 0.15), resolution)
    a = grid.inflated(small).occupied
    b = grid.inflated(large).occupied
    assert np.all(grid.occupied <= a)
    assert np.all(a <= b)


# ----------------------------------------------------------------- bad inputs
@pytest.mark.parametrize("resolution", [float("nan"), -1.0, 0.0, float("inf"), "fine"])
def test_bad_resolution_names_field(resolution: object) -> None:
    with pytest.raises(ConfigError, match="resolution"):
        OccupancyGrid(np.zeros((2, 2), dtype=bool), resolution)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="resolution"):
        OccupancyGrid.from_points([0.0], [0.0], resolution)  # type: ignore[arg-type]


def test_bad_origin_names_field() -> None:
    with pytest.raises(ConfigError, match=r"origin\.y"):
        OccupancyGrid(np.zeros((2, 2), dtype=bool), 1.0, (0.0, float("nan")))


def test_negative_inflation_radius() -> None:
    grid = OccupancyGrid(np.eye(2, dtype=bool))
    with pytest.raises(ConfigError, match="radius"):
        grid.inflated(-0.1)


@pytest.mark.parametrize("shape", [(3,), (0, 3), (3, 0), (2, 2, 2)])
def test_bad_shapes(shape: tuple[int, ...]) -> None:
    with pytest.raises(MapError, match="occupied"):
        OccupancyGrid(np.zeros(shape, dtype=bool))


def test_unknown_mask_shape_must_match() -> None:
    with pytest.raises(MapError, match="unknown"):
        OccupancyGrid(np.zeros((2, 3), dtype=bool), unknown=np.zeros((3, 2), dtype=bool))


def test_from_points_mismatched_and_nonfinite() -> None:
    with pytest.raises(MapError, match="ox.*oy"):
        OccupancyGrid.from_points([0.0, 1.0], [0.0], 1.0)
    with pytest.raises(MapError, match="finite"):
        OccupancyGrid.from_points([0.0, float("nan")], [0.0, 1.0], 1.0)
    with pytest.raises(MapError, match="bounds"):
        OccupancyGrid.from_points([], [], 1.0, bounds=(1.0, 0.0, 0.0, 1.0))


def test_from_points_refuses_huge_grid() -> None:
    with pytest.raises(MapError, match="coarser resolution"):
        OccupancyGrid.from_points([0.0, 1e6], [0.0, 1e6], 0.01)


def test_from_ascii_errors_name_the_line() -> None:
    with pytest.raises(MapError, match="line 2 has length 2"):
        OccupancyGrid.from_ascii("...\n..\n")
    with pytest.raises(MapError, match=r"line 1.*\['x'\]"):
        OccupancyGrid.from_ascii("..x\n")
    with pytest.raises(MapError, match="empty"):
        OccupancyGrid.from_ascii("\n\n")


# ----------------------------------------------------------------- immutability and memoising
def test_arrays_are_private_and_stay_read_only() -> None:
    occ = random_occupancy(3, (6, 7), 0.3)
    grid = OccupancyGrid(occ, unknown=np.zeros_like(occ))
    occ[:] = ~occ  # the caller's array is copied, not shared
    assert not np.array_equal(grid.occupied, occ)
    for a in (grid.occupied, grid.unknown):
        with pytest.raises(ValueError):
            a[0, 0] = True
        with pytest.raises(ValueError):
            a.setflags(write=True)  # a view of a read-only base cannot be made writeable


def test_distance_field_and_inflated_are_memoised() -> None:
    grid = OccupancyGrid(random_occupancy(4, (9, 8), 0.2), resolution=0.5)
    field = grid.distance_field()
    assert grid.distance_field() is field
    np.testing.assert_allclose(field, brute_distance(grid.occupied, 0.5), atol=1e-12)
    with pytest.raises(ValueError):
        field.setflags(write=True)
    big = grid.inflated(1.0)
    assert grid.inflated(1.0) is big
    assert grid.inflated(0.5) is not big
    np.testing.assert_array_equal(big.occupied, field <= 1.0 + 1e-9)
    assert OccupancyGrid(grid.occupied, 0.5).inflated(1.0) is not big  # per grid object


def test_derived_is_bounded_and_keeps_the_first_value() -> None:
    from groundnav.grid import MAX_DERIVED

    grid = OccupancyGrid(np.zeros((2, 2), dtype=bool))
    calls: list[int] = []

    def make(i: int):
        calls.append(i)
        return object()

    first = grid.derived(0, lambda: make(0))
    assert grid.derived(0, lambda: make(99)) is first and calls == [0]
    for i in range(1, MAX_DERIVED + 1):
        grid.derived(i, lambda i=i: make(i))
    grid.derived(0, lambda: make(0))  # the oldest (key 0) was dropped: computed again
    assert calls == [0, *range(1, MAX_DERIVED + 1), 0]


def test_pickle_does_not_ship_memoised_values() -> None:
    import pickle

    grid = OccupancyGrid(random_occupancy(5, (40, 40), 0.1), resolution=0.25)
    size = len(pickle.dumps(grid))
    grid.distance_field()
    grid.inflated(0.5)
    assert len(pickle.dumps(grid)) == size
    copy = pickle.loads(pickle.dumps(grid))
    np.testing.assert_array_equal(copy.occupied, grid.occupied)
    np.testing.assert_array_equal(copy.distance_field(), grid.distance_field())
    assert copy.inflated(0.5) is copy.inflated(0.5)


def test_core_modules_import_neither_numba_nor_scipy() -> None:
    """grid, geometry and robot load without numba or scipy (checked without the package
    ``__init__``, which re-exports the algorithms)."""
    import subprocess
    import sys
    from pathlib import Path

    import groundnav.grid

    package = Path(groundnav.grid.__file__).parent
    code = (
        "import sys, types\n"
        "pkg = types.ModuleType('groundnav')\n"
        f"pkg.__path__ = [{str(package)!r}]\n"
        "sys.modules['groundnav'] = pkg\n"
        "import groundnav.errors, groundnav.geometry, groundnav.grid, groundnav.robot\n"
        "print(sorted(m for m in ('numba', 'scipy') if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


# ----------------------------------------------------------------- overflow and the cell budget
def one_line(exc: pytest.ExceptionInfo[BaseException]) -> str:
    msg = str(exc.value)
    assert "\n" not in msg and len(msg) <= 300, msg
    return msg


@pytest.mark.parametrize(
    ("bounds", "resolution"),
    [
        ((-1.7e308, 1.7e308, 0.0, 1.0), 1.0),  # xmax - xmin overflows to inf
        ((0.0, 1.0, -1.7e308, 1.7e308), 1e6),
        ((0.0, 1.0, 0.0, 1.0), 1e-9),  # 1e9 cells per axis
        ((0.0, 12.0, 0.0, 12.0), 0.001),  # 12,001^2 = 144M cells, finite but above the budget
    ],
)
def test_from_points_refuses_overflowing_or_oversized_grids_before_allocating(
    bounds: tuple[float, float, float, float], resolution: float
) -> None:
    with pytest.raises(MapError, match=r"bounds x \[.*at resolution .* cells \(grid.MAX_CELLS\)"
                       ) as info:
        OccupancyGrid.from_points([], [], resolution, bounds=bounds)
    assert f"{grid_module.MAX_CELLS:,}" in one_line(info)


def test_from_points_refuses_huge_point_extent() -> None:
    with pytest.raises(MapError, match="obstacle points spanning") as info:
        OccupancyGrid.from_points([-1.7e308, 1.7e308], [0.0, 0.0], 1.0)
    one_line(info)


def test_cell_budget_is_the_documented_constant() -> None:
    # 8192 x 8192 passes the size check exactly; one more row does not (checked without
    # building the grid: the count check comes before np.zeros)
    side = 8192
    assert grid_module.MAX_CELLS == side * side
    with pytest.raises(MapError, match="8193 x 8192"):
        OccupancyGrid(np.zeros((side + 1, side), dtype=bool))


def test_point_far_outside_given_bounds_is_named() -> None:
    with pytest.raises(MapError, match=r"obstacle point \(1e\+308, 0\) lies outside bounds"):
        OccupancyGrid.from_points([1e308], [0.0], 1.0, bounds=(0.0, 1.0, 0.0, 1.0))


@pytest.mark.parametrize("resolution", [1e308, 1.0000001e6, 1e-320, 9.9e-10])
def test_resolution_range_keeps_extents_and_distances_finite(resolution: float) -> None:
    # 1e308 gave an infinite extent, 1e154 overflowed the EDT's squares, 1e-320 cells per axis
    with pytest.raises(ConfigError, match=r"resolution must be in \[1e-09, 1e\+06\] m/cell"
                       ) as info:
        OccupancyGrid(np.zeros((2, 2), dtype=bool), resolution)
    assert short_repr(resolution) in one_line(info)
    with pytest.raises(ConfigError, match="resolution must be in"):
        OccupancyGrid.from_points([], [], resolution, bounds=(0.0, 1.0, 0.0, 1.0))


@pytest.mark.parametrize("resolution", [1e6, 1e-9])
def test_extreme_resolutions_still_give_exact_distances(resolution: float) -> None:
    occ = np.zeros((3, 4), dtype=bool)
    occ[0, 0] = True
    grid = OccupancyGrid(occ, resolution, (1.7e308, -1.7e308))
    assert all(math.isfinite(v) for v in grid.extent)
    assert grid.distance_field()[2, 3] == pytest.approx(math.hypot(2, 3) * resolution)



@pytest.mark.parametrize("x", [1e308, -1e308, float("inf"), -float("inf"), 1e19])
def test_world_to_cell_far_points_are_out_of_bounds_not_overflow(x: float) -> None:
    grid = OccupancyGrid(np.zeros((3, 4), dtype=bool), 0.5, (-1.0, 2.0))
    r, c = grid.world_to_cell(x, 2.25)
    assert r == 0 and not grid.in_bounds(r, c)
    assert abs(c) == grid_module.MAX_INDEX and math.copysign(1, c) == math.copysign(1, x)
    rows, cols = grid.world_to_cell(np.array([x, 0.0]), np.array([2.25, x]))
    assert rows.dtype == np.int64 and cols.dtype == np.int64
    assert (rows[0], cols[1]) == (0, 2)  # the ordinary coordinates keep their exact cells
    assert not grid.in_bounds(rows, cols).any()
    assert not grid.is_occupied_at(0.0, 2.25) and grid.is_occupied_at(x, 2.25)


def test_world_to_cell_nan_is_a_config_error() -> None:
    grid = OccupancyGrid(np.zeros((3, 4), dtype=bool))
    with pytest.raises(ConfigError, match="NaN"):
        grid.world_to_cell(float("nan"), 0.0)
    with pytest.raises(ConfigError, match="NaN"):
        grid.world_to_cell(np.array([0.0]), np.array([np.nan]))


@pytest.mark.parametrize("point", [(1e308, 0.0), (0.5, -1e308), (float("inf"), 0.5)])
def test_plan_with_huge_coordinates_is_out_of_bounds_naming_the_point(
    point: tuple[float, float],
) -> None:
    grid = OccupancyGrid.from_ascii("....\n....")
    finite = all(math.isfinite(v) for v in point)
    kind: type[Exception] = OutOfBounds if finite else ConfigError
    with pytest.raises(kind) as info:
        gn.plan(grid, point, (3.5, 1.5))
    msg = one_line(info)
    if finite:
        assert f"({point[0]:g}, {point[1]:g})" in msg and "outside the map" in msg
        assert issubclass(kind, PlanningError)
    with pytest.raises(kind):
        gn.plan(grid, (0.5, 0.5), point)


def test_integers_beyond_float_range_are_config_errors() -> None:
    # float(10**400) raises OverflowError; the require_* helpers turn it into a ConfigError
    with pytest.raises(ConfigError, match=r"resolution must be a finite number, got 1000"
                       ) as info:
        OccupancyGrid(np.zeros((2, 2), dtype=bool), 10**400)
    assert len(one_line(info)) < 150
    with pytest.raises(ConfigError, match=r"pose.x must be a finite number"):
        gn.Pose(10**400, 0.0)
