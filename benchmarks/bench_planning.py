"""Time groundnav's grid planners against peers, in one process, on the same grids.

Grids: random 20 % obstacles (fixed seed) at 256^2, 1024^2, 2048^2 (``--quick``: 64^2, 256^2),
plus MovingAI ``street/Boston_0_512`` and a Dragon Age map read from ``../shared/data/movingai``
(N. R. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 2012); the MovingAI query
is the scenario file's last (longest-bucket) problem. Start and goal of the random grids lie far
apart in one 4-connected component (so they are connected under every model used here).

Peers (imported lazily; a missing one is skipped with a message):

* pyastar2d ``astar_path(weights, start, goal, allow_diagonal=True)`` with float32 weights, 1 on
  free cells and ``np.inf`` on obstacles. Its C++ kernel (hjweide/pyastar2d, src/cpp/astar.cpp)
  charges the weight of the entered cell for every move, diagonal or not, and allows corner
  cutting; it is compared with groundnav A* ``corner_cutting=True`` and its path's octile length
  is reported as its cost.
* scipy.sparse.csgraph ``dijkstra`` (single source, no early exit) on a CSR grid graph of the
  default model; the graph build is included in its time. Compared with groundnav Dijkstra
  run to exhaustion (all cells), and the point-to-point Dijkstra row is shown too.
* scikit-image ``graph.MCP_Geometric(costs, fully_connected=True).find_costs([start], [goal])``
  (scikit-image.org, skimage.graph API docs): diagonal moves cost sqrt(2) times the mean of the
  two cells' costs, obstacles are ``inf``, corners may be cut; object construction included.
* networkx ``astar_path`` with an octile heuristic on an explicit grid graph (only grids up to
  256^2; graph build not included).

Times are medians over ``--repeat`` queries; "expanded" is the number of nodes taken off the
open list where the method reports it; "ns/exp" is the groundnav row's time per expansion (the
whole ``plan_cells`` call, validation and result included); "ratio" = method time / the matching
groundnav row's time (pyastar2d and MCP: A* with corner cutting; csgraph: Dijkstra over all
cells; networkx: A*), so ratio > 1 means groundnav is faster. A summary after each grid gives
A* and Dijkstra in ns per expansion and pyastar2d's time over groundnav A*'s, with and without
corner cutting, from the fastest of ``2 * repeat`` rounds that call the four in turn (so that
a change of load on a shared machine hits them alike). The groundnav queries do not record
the explored cells (the library default); one row shows ``record_explored=True`` and one the
graded costmap cost (``cost_weight=3``; the costmap is built once and kept with the grid, so
the row times the search).

Memory (``--memory``, skipped by ``--quick`` unless given): the peak resident memory one query
adds (Linux ``VmHWM`` after resetting it through ``/proc/self/clear_refs``, minus the resident
size before the query), each method in a fresh child process on the same random grid, with
glibc's ``MALLOC_MMAP_THRESHOLD_`` fixed so that freed arrays go back to the system and
cannot hide new ones. The grid (and pyastar2d's float32 weights) exist before the measurement;
groundnav's padded copy and work buffers, pyastar2d's flattened copy and its own arrays are
counted. Times are in this process, memory in children: the peaks do not disturb the timings.
The numba first-call time (compile, or load from numba's on-disk cache) is reported separately.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import importlib.util
import math
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from scipy import ndimage

REPO = Path(__file__).resolve().parents[1]
DEFAULT_DATA = REPO.parent / "shared" / "data"
SQRT2 = math.sqrt(2.0)


def octile_length(cells: np.ndarray) -> float:
    """Grid length of a cell path (straight 1, diagonal sqrt(2))."""
    d = np.abs(np.diff(np.asarray(cells, dtype=np.int64), axis=0))
    diagonal = (d[:, 0] > 0) & (d[:, 1] > 0)
    return float(np.count_nonzero(~diagonal) + SQRT2 * np.count_nonzero(diagonal))


def random_grid(n: int, seed: int) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    """20 % random obstacles; start/goal near opposite corners in the largest 4-component."""
    occ = np.random.default_rng(seed).random((n, n)) < 0.2
    labels, count = ndimage.label(~occ)
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    comp = labels == int(np.argmax(sizes))
    rr, cc = np.nonzero(comp)
    start = int(np.argmin(rr + cc))
    goal = int(np.argmax(rr + cc))
    return occ, (int(rr[start]), int(cc[start])), (int(rr[goal]), int(cc[goal]))


def movingai_case(
    data: Path, rel: str
) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]] | None:
    """Occupancy and the longest-bucket problem of a MovingAI map, or None when absent."""
    path = data / "movingai" / rel
    scen = path.with_name(path.name + ".scen")
    if not (path.is_file() and scen.is_file()):
        print(f"skipping MovingAI {rel}: {path} or its .scen not found", file=sys.stderr)
        return None
    from groundnav.maps.movingai import load_map, load_scenarios

    grid = load_map(path)
    prob = load_scenarios(scen)[-1]
    return np.array(grid.occupied), prob.start_cell, prob.goal_cell


def median_ms(fn: Callable[[], object], repeat: int) -> tuple[float, object]:
    """Median wall time (ms) of ``repeat`` calls after one warm-up call; last result."""
    out = fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times), out


def interleaved_ms(fns: dict[str, Callable[[], object]], repeat: int) -> dict[str, float]:
    """Shortest wall time (ms) of each function over ``repeat`` rounds that call every function
    once in turn (after one warm-up round), so a change of machine load hits all alike; the
    minimum, as Python's ``timeit`` advises, because other processes only ever add time."""
    for fn in fns.values():
        fn()
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeat):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[k].append((time.perf_counter() - t0) * 1e3)
    return {k: min(v) for k, v in times.items()}


def csgraph_graph(occ: np.ndarray):
    """CSR graph of the default model: 8-connected, diagonal sqrt(2), no corner cutting."""
    from scipy.sparse import csr_matrix

    rows, cols = occ.shape
    free = ~occ
    idx = np.arange(rows * cols).reshape(rows, cols)
    src, dst, wts = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        r0, r1 = max(0, -dr), rows - max(0, dr)
        c0, c1 = max(0, -dc), cols - max(0, dc)
        a = (slice(r0, r1), slice(c0, c1))
        b = (slice(r0 + dr, r1 + dr), slice(c0 + dc, c1 + dc))
        ok = free[a] & free[b]
        if dr and dc:
            ok &= free[r0 + dr : r1 + dr, c0:c1] & free[r0:r1, c0 + dc : c1 + dc]
        src.append(idx[a][ok])
        dst.append(idx[b][ok])
        wts.append(np.full(int(ok.sum()), SQRT2 if dr and dc else 1.0))
    s, d, w = np.concatenate(src), np.concatenate(dst), np.concatenate(wts)
    n = rows * cols
    return csr_matrix(
        (np.concatenate([w, w]), (np.concatenate([s, d]), np.concatenate([d, s]))), shape=(n, n)
    )


def optional(name: str):
    """Import a peer module or return None with a message."""
    try:
        return importlib.import_module(name)
    except ImportError:
        print(f"skipping {name}: not installed", file=sys.stderr)
        return None


def bench_case(
    name: str, occ: np.ndarray, start, goal, repeat: int, small: bool
) -> tuple[list[tuple], dict[str, float]]:
    """All methods on one grid: rows of (map, method, ms, expanded, ns/exp, cost, ratio) and
    the summary (A* and Dijkstra ns per expansion, pyastar2d time / A* time)."""
    from groundnav.grid import OccupancyGrid
    from groundnav.planning import plan_cells
    from groundnav.planning._search import search_padded
    from groundnav.planning.planners import _padded

    grid = OccupancyGrid(occ)
    rows_out: list[tuple] = []
    rows, cols = occ.shape

    def add(method: str, ms: float, expanded, cost: float, base: float | None) -> None:
        ratio = f"{ms / base:.2f}" if base else "-"
        per = f"{ms * 1e6 / expanded:.0f}" if isinstance(expanded, int) and expanded else "-"
        rows_out.append((name, method, ms, expanded, per, cost, ratio))

    t_astar, p = median_ms(lambda: plan_cells(grid, start, goal), repeat)
    add("groundnav A*", t_astar, p.expanded, p.cost, None)
    t_rec, prec = median_ms(lambda: plan_cells(grid, start, goal, record_explored=True), repeat)
    add("groundnav A* record_explored", t_rec, prec.expanded, prec.cost, None)
    t_astar_cc, pcc = median_ms(lambda: plan_cells(grid, start, goal, corner_cutting=True), repeat)
    add("groundnav A* (corner cutting)", t_astar_cc, pcc.expanded, pcc.cost, None)
    t_w, pw = median_ms(lambda: plan_cells(grid, start, goal, weight=1.5), repeat)
    add("groundnav A* w=1.5", t_w, pw.expanded, pw.cost, None)
    t_cw, pcw = median_ms(
        lambda: plan_cells(grid, start, goal, cost_weight=3.0, inflation_radius=3.0), repeat
    )
    add("groundnav A* cost_weight=3 (length shown)", t_cw, pcw.expanded, pcw.cost, None)
    t_dij, pd = median_ms(lambda: plan_cells(grid, start, goal, planner="dijkstra"), repeat)
    add("groundnav Dijkstra (to goal)", t_dij, pd.expanded, pd.cost, None)
    head = {
        "A*": lambda: plan_cells(grid, start, goal),
        "A* (cc)": lambda: plan_cells(grid, start, goal, corner_cutting=True),
        "Dijkstra": lambda: plan_cells(grid, start, goal, planner="dijkstra"),
    }
    padded = _padded(grid, 0.0)
    s_flat = start[0] * cols + start[1]

    def all_cells():
        return search_padded(padded, rows, cols, s_flat, -1, 0.0, 8, False, 1.0, full=True)

    t_all, full = median_ms(all_cells, repeat)
    add(
        "groundnav Dijkstra (all cells)",
        t_all,
        full.expanded,
        float(full.costs[goal[0] * cols + goal[1]]),
        None,
    )

    pyastar2d = optional("pyastar2d")
    if pyastar2d is not None:
        weights = np.where(occ, np.inf, 1.0).astype(np.float32)
        t, path = median_ms(
            lambda: pyastar2d.astar_path(weights, start, goal, allow_diagonal=True), repeat
        )
        add(
            "pyastar2d (unit-cost diagonals, cuts corners)", t, "-", octile_length(path), t_astar_cc
        )
        head["pyastar2d"] = lambda: pyastar2d.astar_path(weights, start, goal, allow_diagonal=True)
    med = interleaved_ms(head, 2 * repeat)
    summary = {"A* ns/exp": med["A*"] * 1e6 / p.expanded,
               "Dijkstra ns/exp": med["Dijkstra"] * 1e6 / pd.expanded}
    if "pyastar2d" in med:
        summary["pyastar2d / A* (cc)"] = med["pyastar2d"] / med["A* (cc)"]
        summary["pyastar2d / A*"] = med["pyastar2d"] / med["A*"]

    if optional("scipy.sparse.csgraph") is not None:
        from scipy.sparse.csgraph import dijkstra

        def cs():
            return dijkstra(csgraph_graph(occ), directed=False, indices=s_flat)

        t, dist = median_ms(cs, max(1, min(repeat, 3)))
        add(
            "scipy csgraph dijkstra (+ graph build)",
            t,
            "-",
            float(dist[goal[0] * cols + goal[1]]),
            t_all,
        )

    skgraph = optional("skimage.graph")
    if skgraph is not None:
        costs = np.where(occ, np.inf, 1.0)

        def mcp():
            m = skgraph.MCP_Geometric(costs, fully_connected=True)
            cum, _ = m.find_costs([start], [goal])
            return cum

        t, cum = median_ms(mcp, max(1, min(repeat, 3)))
        add("skimage MCP_Geometric (cuts corners)", t, "-", float(cum[goal]), t_astar_cc)

    nx = optional("networkx") if small else None
    if nx is not None:
        g = nx.Graph()
        csr = csgraph_graph(occ).tocoo()
        g.add_weighted_edges_from(
            (int(a), int(b), float(w)) for a, b, w in zip(csr.row, csr.col, csr.data, strict=True)
        )

        def octile(a: int, b: int) -> float:
            dy, dx = abs(a // cols - b // cols), abs(a % cols - b % cols)
            return max(dx, dy) + (SQRT2 - 1.0) * min(dx, dy)

        goal_flat = goal[0] * cols + goal[1]
        t, npath = median_ms(
            lambda: nx.astar_path(g, s_flat, goal_flat, heuristic=octile, weight="weight"),
            max(1, min(repeat, 3)),
        )
        cells = np.column_stack(np.divmod(np.asarray(npath), cols))
        add("networkx astar_path", t, "-", octile_length(cells), t_astar)
    return rows_out, summary


MEMORY_METHODS = ("groundnav A*", "groundnav A* record_explored", "groundnav Dijkstra",
                  "pyastar2d")


def _status_bytes(key: str) -> int:
    with open("/proc/self/status", encoding="ascii") as f:
        for line in f:
            if line.startswith(key):
                return int(line.split()[1]) * 1024
    raise RuntimeError(f"{key} not in /proc/self/status")


def memory_child(n: int, method: str, seed: int) -> int:
    """Peak resident bytes one ``method`` query adds on the random ``n``^2 grid (this process)."""
    from groundnav.grid import OccupancyGrid
    from groundnav.planning import plan_cells

    occ, s, g = random_grid(n, seed)
    plan_cells(OccupancyGrid(np.zeros((4, 4), bool)), (0, 0), (3, 3))  # load the kernel
    if method == "pyastar2d":
        import pyastar2d

        weights = np.where(occ, np.inf, 1.0).astype(np.float32)
        pyastar2d.astar_path(np.ones((4, 4), np.float32), (0, 0), (3, 3), allow_diagonal=True)

        def query() -> None:
            pyastar2d.astar_path(weights, s, g, allow_diagonal=True)
    else:
        grid = OccupancyGrid(occ)
        opts = {"planner": "dijkstra" if "Dijkstra" in method else "astar",
                "record_explored": "record" in method}

        def query() -> None:
            plan_cells(grid, s, g, **opts)
    del occ
    gc.collect()
    with open("/proc/self/clear_refs", "w", encoding="ascii") as f:
        f.write("5")  # reset the peak resident size to the current one
    base = _status_bytes("VmRSS:")
    query()
    return _status_bytes("VmHWM:") - base


def memory_table(sizes: tuple[int, ...], seed: int) -> None:
    """Peak memory per method and size, each in a fresh child process (see the module doc)."""
    if importlib.util.find_spec("pyastar2d") is None or not os.path.exists("/proc/self/clear_refs"):
        print("skipping memory: needs pyastar2d and Linux /proc/self/clear_refs", file=sys.stderr)
        return
    env = dict(os.environ, MALLOC_MMAP_THRESHOLD_="131072")
    env["PYTHONPATH"] = os.pathsep.join(
        [str(REPO / "src"), *filter(None, [os.environ.get("PYTHONPATH")])]
    )
    print("\n| grid | method | peak MiB | bytes/cell | / pyastar2d |")
    print("| --- | --- | ---: | ---: | ---: |")
    for n in sizes:
        peaks = {}
        for method in MEMORY_METHODS:
            out = subprocess.run(
                [sys.executable, __file__, "--memory-child", str(n), method, "--seed", str(seed)],
                env=env, capture_output=True, text=True, check=True,
            )
            peaks[method] = int(out.stdout.split()[-1])
        for method, b in peaks.items():
            ratio = b / peaks["pyastar2d"]
            print(f"| random20 {n}^2 | {method} | {b / 2**20:.1f} | {b / n / n:.2f} | "
                  f"{ratio:.2f} |", flush=True)


def first_call_ms() -> float:
    """Time of the first planning call in this process (numba compile or cache load)."""
    from groundnav.grid import OccupancyGrid
    from groundnav.planning import plan_cells

    t0 = time.perf_counter()
    plan_cells(OccupancyGrid(np.zeros((4, 4), bool)), (0, 0), (3, 3))
    return (time.perf_counter() - t0) * 1e3


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small grids and few repeats")
    ap.add_argument("--repeat", type=int, default=None, help="timed queries per method")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA, help="shared data folder")
    ap.add_argument("--memory", action=argparse.BooleanOptionalAction, default=None,
                    help="measure peak memory in child processes (default: on unless --quick)")
    ap.add_argument("--memory-child", nargs=2, metavar=("N", "METHOD"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.memory_child:
        print(memory_child(int(args.memory_child[0]), args.memory_child[1], args.seed))
        return 0
    print(f"load average (1, 5, 15 min): {' '.join(f'{v:.2f}' for v in os.getloadavg())}, "
          f"{os.cpu_count()} CPUs")
    sizes = (64, 256) if args.quick else (256, 1024, 2048)
    repeat = args.repeat or (3 if args.quick else 7)

    first = first_call_ms()
    from groundnav.planning import _search

    stats = getattr(_search._best_first, "stats", None)
    hits = getattr(stats, "cache_hits", None)
    source = "n/a" if hits is None else ("loaded from cache" if sum(hits.values()) else "compiled")
    print(f"first planning call: {first:.0f} ms (numba kernel {source})\n")

    cases = []
    for n in sizes:
        occ, s, g = random_grid(n, args.seed)
        cases.append((f"random20 {n}^2", occ, s, g, n <= 256))
    for rel in ("street/Boston_0_512.map", "dao/lak100d.map"):
        case = movingai_case(args.data, rel)
        if case is not None:
            cases.append((rel.split("/")[-1].removesuffix(".map"), *case, False))

    print("| map | method | median ms | expanded | ns/exp | cost | ratio |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: |")
    summaries = []
    for name, occ, s, g, small in cases:
        rows, summary = bench_case(name, occ, s, g, repeat, small)
        summaries.append((name, summary))
        for m, meth, ms, exp, per, cost, ratio in rows:
            print(f"| {m} | {meth} | {ms:.2f} | {exp} | {per} | {cost:.3f} | {ratio} |",
                  flush=True)
    print()
    for name, summary in summaries:
        print(f"{name}: " + ", ".join(f"{k} {v:.2f}" if "/" in k else f"{k} {v:.0f}"
                                      for k, v in summary.items()))
    if args.memory or (args.memory is None and not args.quick):
        memory_table((256, 1024) if args.quick else (1024, 2048, 4096), args.seed)
    print(f"load average at the end: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
