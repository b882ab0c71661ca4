"""Jump Point Search against A* and pyastar2d on the large MovingAI maps, in one process.

Maps (read from ``../shared/data/movingai``; N. R. Sturtevant, "Benchmarks for Grid-Based
Pathfinding", IEEE TCIAIG 2012): dao ``lak100d``, ``arena2``, ``den011d``; street
``Boston_0_512``; maze ``maze512-1-0``; room ``16room_000``; and random ``random512-10-0`` for
contrast (clutter is JPS's worst case). Queries: the ``--queries`` longest problems of each
map's ``.scen`` file (its last rows), every one checked against the published optimal length.

Methods, each query timed ``--repeat`` times (median), interleaved query by query:

* groundnav ``planner="jps"`` and ``planner="astar"`` through ``plan_cells`` (8-connected, no
  corner cutting: the benchmark's model; same costs);
* pyastar2d ``astar_path(weights, start, goal, allow_diagonal=True)`` (hjweide/pyastar2d, C++),
  float32 weights 1 on free cells and ``inf`` on obstacles. It solves an easier problem (corner
  cutting, every move costs the entered cell's weight), the peer the issue names.

Reported per map: the median over queries of each method's time, ``pyastar2d / jps`` and
``astar / jps`` time ratios (> 1: JPS faster), and open-list operations. JPS counts its own
exactly (pushes + decrease-keys + pops); for A* the script uses the lower bound 2 x expanded
(every expanded node was pushed once and popped once; decrease-keys and nodes left open are not
counted), so ``ops ratio`` = A* lower bound / JPS ops understates JPS's advantage.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
DEFAULT_DATA = REPO.parent / "shared" / "data"
MAPS = (
    "dao/lak100d.map",
    "dao/arena2.map",
    "dao/den011d.map",
    "street/Boston_0_512.map",
    "maze/maze512-1-0.map",
    "room/16room_000.map",
    "random/random512-10-0.map",
)


def timed(fn, repeat: int) -> tuple[float, object]:
    """Median wall time (ms) of ``repeat`` calls of ``fn``; its last result."""
    times = []
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times), out


def bench_map(path: Path, queries: int, repeat: int, pyastar2d) -> dict | None:
    """One map's row: median ms per method, heap operations, optimality failures."""
    from groundnav.maps.movingai import load_map, load_scenarios
    from groundnav.planning import plan_cells
    from groundnav.planning._jps import jps_search, pad

    scen = path.with_name(path.name + ".scen")
    if not (path.is_file() and scen.is_file()):
        print(f"skipping {path}: map or .scen not found", file=sys.stderr)
        return None
    grid = load_map(path)
    rows, cols = grid.shape
    padded = pad(grid.occupied)
    weights = np.where(grid.occupied, np.inf, 1.0).astype(np.float32)
    problems = load_scenarios(scen)[-queries:]
    t_jps, t_astar, t_py = [], [], []
    jps_ops = astar_lb = 0
    wrong = 0
    for q in problems:
        s, g = q.start_cell, q.goal_cell
        ms, jp = timed(lambda s=s, g=g: plan_cells(grid, s, g, planner="jps"), repeat)
        t_jps.append(ms)
        ms, ap = timed(lambda s=s, g=g: plan_cells(grid, s, g, planner="astar"), repeat)
        t_astar.append(ms)
        if pyastar2d is not None:
            ms, _ = timed(lambda s=s, g=g: pyastar2d.astar_path(weights, s, g,
                                                                allow_diagonal=True), repeat)
            t_py.append(ms)
        wrong += abs(jp.cost - q.optimal_length) > 1e-2 or abs(jp.cost - ap.cost) > 1e-9
        jps_ops += jps_search(padded, rows, cols, s[0] * cols + s[1],
                              g[0] * cols + g[1]).heap_ops
        astar_lb += 2 * ap.expanded
    jps_ms = statistics.median(t_jps)
    return {
        "map": path.stem, "queries": len(problems), "wrong": wrong,
        "jps_ms": jps_ms, "astar_ms": statistics.median(t_astar),
        "pyastar2d_ms": statistics.median(t_py) if t_py else float("nan"),
        "jps_ops": jps_ops / len(problems), "astar_ops_lb": astar_lb / len(problems),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--queries", type=int, default=40, help="longest problems per map")
    ap.add_argument("--repeat", type=int, default=3, help="timed calls per query and method")
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA, help="shared data folder")
    ap.add_argument("--quick", action="store_true", help="5 queries per map, 1 repeat")
    args = ap.parse_args(argv)
    if args.quick:
        args.queries, args.repeat = 5, 1
    try:
        import pyastar2d
    except ImportError:
        print("skipping pyastar2d: not installed", file=sys.stderr)
        pyastar2d = None

    from groundnav.grid import OccupancyGrid
    from groundnav.planning import plan_cells

    tiny = OccupancyGrid(np.zeros((4, 4), dtype=bool))
    for name in ("jps", "astar"):  # numba compile / cache load outside the timed queries
        plan_cells(tiny, (0, 0), (3, 3), planner=name)

    print("| map | queries | wrong | jps ms | astar ms | pyastar2d ms | pyastar2d / jps "
          "| astar / jps | jps heap ops | astar heap ops (>=) | ops ratio |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for rel in MAPS:
        row = bench_map(args.data / "movingai" / rel, args.queries, args.repeat, pyastar2d)
        if row is None:
            continue
        r = row
        print(f"| {r['map']} | {r['queries']} | {r['wrong']} | {r['jps_ms']:.3f} "
              f"| {r['astar_ms']:.3f} | {r['pyastar2d_ms']:.3f} "
              f"| {r['pyastar2d_ms'] / r['jps_ms']:.2f} | {r['astar_ms'] / r['jps_ms']:.2f} "
              f"| {r['jps_ops']:.0f} | {r['astar_ops_lb']:.0f} "
              f"| {r['astar_ops_lb'] / r['jps_ops']:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
