"""Any-angle planners against octile A* on the MovingAI Dragon Age (dao) maps, in one process.

For every ``.scen`` problem of the maps in ``../shared/data/movingai/dao`` (N. R. Sturtevant,
"Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 2012; ``--sample K`` keeps every K-th), plan
with octile A* (optimal on the 8-connected grid without corner cutting), Theta* and Lazy Theta*
(no inflation: the maps' own cells) and report per planner:

* ``length/A*``: mean over problems of the path's Euclidean length / the octile A* length
  (below 1 = shorter; Theta* is any-angle, so 1 - this ratio is the length it saves);
* ``worst``: the largest ratio (above 1 would mean longer than A*);
* ``median ms`` per query and ``time/A*`` (median of the per-query time ratios);
* ``expanded/A*``: mean ratio of expanded nodes.

Each planner runs a warm-up query first, so numba's compile or cache load is not timed. The
exact, independent collision check of the paths lives in tests/test_anyangle.py.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
DEFAULT_DATA = REPO.parent / "shared" / "data" / "movingai" / "dao"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA, help="folder of dao .map/.scen")
    ap.add_argument("--sample", type=int, default=1, help="keep every K-th problem (default 1)")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(REPO / "src"))
    from groundnav.grid import OccupancyGrid
    from groundnav.maps.movingai import load_map, load_scenarios
    from groundnav.planning import AStar, LazyThetaStar, ThetaStar

    maps = sorted(args.data.glob("*.map"))
    if not maps:
        print(f"no .map files in {args.data}", file=sys.stderr)
        return 1
    planners = {"astar": AStar(), "theta*": ThetaStar(), "lazy-theta*": LazyThetaStar()}
    tiny = OccupancyGrid.from_ascii("....\n.#..\n....")
    for p in planners.values():
        p.plan_cells(tiny, (0, 0), (2, 3))
    rows: dict[str, list[tuple[float, float, float, float]]] = {n: [] for n in planners}
    for mp in maps:
        scen = mp.with_name(mp.name + ".scen")
        if not scen.is_file():
            continue
        grid = load_map(mp)
        grid.inflated(0.0)
        for q in load_scenarios(scen)[:: max(args.sample, 1)]:
            if q.start_cell == q.goal_cell:
                continue
            ref_len = ref_ms = ref_exp = 0.0
            for name, p in planners.items():
                t0 = time.perf_counter()
                path = p.plan_cells(grid, q.start_cell, q.goal_cell)
                ms = (time.perf_counter() - t0) * 1e3
                length = float(np.hypot(*np.diff(path.points, axis=0).T).sum())
                if name == "astar":
                    ref_len, ref_ms, ref_exp = length, ms, float(path.expanded)
                rows[name].append((length / ref_len, ms / ref_ms, path.expanded / ref_exp, ms))
        print(f"{mp.stem}: {len(rows['astar'])} problems so far", file=sys.stderr)
    n = len(rows["astar"])
    print(f"MovingAI dao, {len(maps)} maps, {n} problems (every {max(args.sample, 1)}-th)")
    print(f"{'planner':<12} {'length/A*':>10} {'worst':>7} {'median ms':>10} {'time/A*':>8} "
          f"{'expanded/A*':>12}")
    for name, r in rows.items():
        a = np.asarray(r, dtype=float)
        print(f"{name:<12} {a[:, 0].mean():>10.4f} {a[:, 0].max():>7.4f} "
              f"{statistics.median(a[:, 3]):>10.3f} {statistics.median(a[:, 1]):>8.2f} "
              f"{a[:, 2].mean():>12.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
