"""Dynamic BARN: the BARN worlds with moving cylinders crossing the field.

The static cylinders are BARN's (:mod:`groundnav.experiments.barn`); each world adds 2-5
cylinders of radius 0.075 m, each crossing the field in a straight line from one of four
directions (from the west, east, south or north) at a speed drawn from 0.1-1.0 m/s, back and
forth between the field's edges (a looping two-waypoint path), after the rules of the
DynaBARN benchmark (A. Nair, F. Jiang, K. Hou, Z. Xu, S. Li, X. Xiao, P. Stone, "DynaBARN:
Benchmarking Metric Ground Navigation in Dynamic Environments", IEEE SSRR 2022). The draw is
seeded per world: ``numpy.random.default_rng([seed, world])``. Movers do not interact with the
static cylinders (they pass through them, as DynaBARN's do not avoid anything either). Collisions
are split into those while the robot moves and those where a cylinder ran into the stopped
robot (:attr:`~groundnav.experiments.barn.BarnResult.stopped_collisions`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path as FsPath
from typing import Any

import numpy as np

from groundnav.errors import ConfigError
from groundnav.experiments.barn import (
    BARN_CYLINDER_RADIUS,
    BARN_DEFAULTS,
    BARN_START,
    BarnResult,
    bench_barn,
)

#: The crossing region (m): BARN's cylinder field in x, from past the start to before the goal
#: in y. Movers turn back 0.5 m beyond its edges.
FIELD_X = (-4.5, 0.0)
FIELD_Y = (4.0, 12.5)
MOVERS_PER_WORLD = (2, 5)
SPEED_RANGE = (0.1, 1.0)
#: No mover starts closer than this to the robot's start (m): a run does not begin in contact.
START_CLEARANCE = 1.0
DIRECTIONS = ("west", "east", "south", "north")


def dynbarn_movers(world: int, seed: int = 0) -> list[dict[str, Any]]:
    """The moving cylinders of one world: ``moving_obstacles`` entries (see the module doc).

    Examples
    --------
    >>> m = dynbarn_movers(0, seed=0)
    >>> 2 <= len(m) <= 5, {len(x["waypoints"]) for x in m}, m == dynbarn_movers(0, seed=0)
    (True, {2}, True)
    """
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ConfigError(f"--seed must be an integer >= 0, got {seed!r}")
    rng = np.random.default_rng([seed, world])
    n = int(rng.integers(MOVERS_PER_WORLD[0], MOVERS_PER_WORLD[1] + 1))
    (x0, x1), (y0, y1) = FIELD_X, FIELD_Y
    out = []
    start = np.asarray(BARN_START[:2])
    for _ in range(n):
        direction = DIRECTIONS[int(rng.integers(4))]
        speed = float(rng.uniform(*SPEED_RANGE))
        if direction in ("west", "east"):
            y = float(rng.uniform(y0, y1))
            a, b = [x0 - 0.5, y], [x1 + 0.5, y]
        else:
            x = float(rng.uniform(x0, x1))
            a, b = [x, y0 - 0.5], [x, y1 + 0.5]
        if direction in ("east", "north"):
            a, b = b, a
        loop = 2.0 * float(np.hypot(b[0] - a[0], b[1] - a[1]))
        for _ in range(100):  # a phase that does not start on the robot
            phase = float(rng.uniform(0.0, loop / speed))
            s = (phase * speed) % loop
            u = min(s, loop - s) / (0.5 * loop)
            p = np.asarray(a) + u * (np.asarray(b) - np.asarray(a))
            if float(np.hypot(*(p - start))) >= START_CLEARANCE:
                break
        out.append({"radius": BARN_CYLINDER_RADIUS, "waypoints": [a, b], "speed": speed,
                    "phase": round(phase, 6)})
    return out


def dynbarn_scenario(scenario: Any, seed: int = 0) -> Any:
    """A BARN world's scenario (:func:`~groundnav.experiments.barn.barn_scenario`) with its
    moving cylinders added (the world number is read from the scenario's name)."""
    world = int(scenario.name.rsplit("-", 1)[-1])
    return scenario.with_overrides({
        "name": f"dynbarn-{world}",
        "description": f"BARN world {world} with moving cylinders (seed {seed}).",
        "moving_obstacles": dynbarn_movers(world, seed),
    })


class _WithMovers:
    """A picklable ``scenario_fn`` for :func:`bench_barn` (workers may be processes)."""

    def __init__(self, seed: int) -> None:
        self.seed = seed

    def __call__(self, scenario: Any) -> Any:
        return dynbarn_scenario(scenario, self.seed)


def bench_dynbarn(
    worlds: str | Sequence[int] = "0:300:2",
    data_dir: str | FsPath | None = None,
    robot: str = "circle",
    seed: int = 0,
    sensor_range: float = 5.0,
    workers: int | None = None,
    executor: str = "local",
    scheduler: str | None = None,
    out: str | FsPath | None = None,
    objective: str = BARN_DEFAULTS["objective"],
    overrides: dict[str, Any] | None = None,
    progress: Callable[[int, int, dict], None] | None = None,
    note: Callable[[str], None] | None = None,
) -> BarnResult:
    """Run dynamic BARN (see the module doc); arguments as
    :func:`~groundnav.experiments.barn.bench_barn`, plus the mover ``seed``."""
    dynbarn_movers(0, seed)  # checks the seed before any work
    return bench_barn(worlds, data_dir, robot, sensor_range, workers, executor, scheduler, out,
                      objective, overrides, progress, note=note,
                      scenario_fn=_WithMovers(seed))

