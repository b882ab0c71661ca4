"""Costmap: ROS inflation-layer costs against a brute-force distance oracle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from groundnav.costmap import INSCRIBED, LETHAL, UNKNOWN, Costmap
from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid


def _brute_cost(occ: np.ndarray, res: float, r: float, infl: float, k: float) -> np.ndarray:
    """costmap_2d's computeCost, evaluated cell by cell with distances found by brute force."""
    rows, cols = occ.shape
    obst = [(i, j) for i in range(rows) for j in range(cols) if occ[i, j]]
    out = np.zeros(occ.shape, dtype=int)
    for i in range(rows):
        for j in range(cols):
            d = min(math.hypot(i - a, j - b) for a, b in obst) * res
            if d == 0:
                out[i, j] = 254
            elif d <= r:
                out[i, j] = 253
            elif d <= infl:
                out[i, j] = int(252 * math.exp(-k * (d - r)))
    return out


def test_costs_match_brute_force() -> None:
    rng = np.random.default_rng(3)
    occ = rng.random((12, 15)) < 0.08
    occ[0, 0] = True
    grid = OccupancyGrid(occ, resolution=0.1)
    cm = Costmap(grid, inscribed_radius=0.22, inflation_radius=0.7, cost_scaling_factor=4.0)
    assert np.array_equal(cm.costs, _brute_cost(occ, 0.1, 0.22, 0.7, 4.0))


def test_cost_falls_with_distance_and_unknown_kept_apart() -> None:
    occ = np.zeros((1, 20), dtype=bool)
    occ[0, 0] = True
    unknown = np.zeros_like(occ)
    unknown[0, 19] = True
    cm = Costmap(OccupancyGrid(occ, 0.05, unknown=unknown), 0.1, 0.8, 3.0)
    row = cm.costs[0].astype(int)
    assert row[0] == LETHAL and row[1] == INSCRIBED and row[2] == INSCRIBED
    assert row[19] == UNKNOWN
    assert np.all(np.diff(row[2:19]) <= 0)
    assert row[3] < INSCRIBED


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"inscribed_radius": -1.0}, "inscribed_radius"),
        ({"inscribed_radius": 0.5, "inflation_radius": 0.2}, "inflation_radius"),
        ({"inscribed_radius": 0.1, "cost_scaling_factor": 0.0}, "cost_scaling_factor"),
        ({"inscribed_radius": 0.1, "inflation_radius": float("nan")}, "inflation_radius"),
    ],
)
def test_bad_parameters_name_the_field(kwargs: dict, field: str) -> None:
    grid = OccupancyGrid(np.eye(3, dtype=bool))
    with pytest.raises(ConfigError, match=field):
        Costmap(grid, **kwargs)
