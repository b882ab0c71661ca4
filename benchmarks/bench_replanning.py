"""Nodes expanded per replan: D* Lite (navigation.replanner: dstar-lite) vs full replanning.

Usage: python benchmarks/bench_replanning.py [--worlds 0:300:10] [--episodes 20] [--side 200]

Three measurements, all in one process:

1. BARN worlds (../shared/data/barn; skipped with a message when absent): each world is run
   twice, ``replanner: full`` (a fresh A* per replan, the BARN default planner) and
   ``replanner: dstar-lite``; the nodes every replan expanded (failed searches included) come from
   the runs' ``replan_expanded`` events. The two runs may drive (and so replan) differently: the
   ratio compares the mean per replan, and the totals are printed too.
2. subgoal-12x12 with ``global_planner.type: astar``, the same two runs.
3. Identical queries on cluttered grids (``--side``^2 cells, 25 % random obstacles): a robot
   walks its path and, every few steps, the two cells just ahead become blocked; at each replan
   D* Lite repairs its search and a fresh A* plans from scratch on the same grid.

The initial plan is not a replan (D* Lite's first search is a full one) and is excluded.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from groundnav.errors import NoPathFound
from groundnav.grid import OccupancyGrid
from groundnav.navigation.navigator import run
from groundnav.navigation.replanning import replan_expansions
from groundnav.planning import AStar
from groundnav.planning.dstar_lite import DStarLite
from groundnav.scenarios import get_scenario

MODES = ("full", "dstar-lite")


def _runs(scenario) -> dict[str, tuple[list[int], str, float]]:
    """Per mode: nodes per replan, outcome, wall time (s)."""
    out = {}
    for mode in MODES:
        sc = scenario.with_overrides({"navigation.replanner": mode})
        t0 = time.perf_counter()
        trace = run(sc)
        wall = time.perf_counter() - t0
        out[mode] = (replan_expansions(trace), f"{trace.outcome.value}/{trace.metrics.collisions}",
                     wall)
    return out


def _report(label: str, rows: list[dict[str, tuple[list[int], str, float]]]) -> None:
    n = {m: sum(len(r[m][0]) for r in rows) for m in MODES}
    tot = {m: sum(sum(r[m][0]) for r in rows) for m in MODES}
    wall = {m: sum(r[m][2] for r in rows) for m in MODES}
    mean = {m: tot[m] / n[m] if n[m] else float("nan") for m in MODES}
    print(f"\n{label}: {len(rows)} run(s) per mode")
    print(f"  {'mode':<11} {'replans':>8} {'nodes':>10} {'per replan':>11} {'wall s':>8}")
    for m in MODES:
        print(f"  {m:<11} {n[m]:>8} {tot[m]:>10} {mean[m]:>11.1f} {wall[m]:>8.2f}")
    if n["full"] and n["dstar-lite"]:
        print(f"  dstar-lite / full: {mean['dstar-lite'] / mean['full']:.3f} per replan, "
              f"{tot['dstar-lite'] / tot['full']:.3f} in total")


def barn(worlds: str) -> None:
    try:
        from groundnav.experiments.barn import barn_scenario, load_barn
        from groundnav.experiments.values import parse_worlds

        data = load_barn(None)
    except Exception as exc:  # the data may be absent: report and go on
        print(f"BARN skipped: {exc}")
        return
    rows, outcomes = [], {m: {} for m in MODES}
    for w in parse_worlds(worlds):
        if w not in data.cylinders:
            continue
        r = _runs(barn_scenario(w, data.cylinders[w]))
        rows.append(r)
        for m in MODES:
            outcomes[m][r[m][1]] = outcomes[m].get(r[m][1], 0) + 1
    _report(f"BARN worlds {worlds}", rows)
    for m in MODES:
        print(f"  {m} outcomes (outcome/collisions): {dict(sorted(outcomes[m].items()))}")


def subgoal() -> None:
    sc = get_scenario("subgoal-12x12").with_overrides({"global_planner.type": "astar"})
    _report("subgoal-12x12 (astar)", [_runs(sc)])


def cluttered(episodes: int, side: int, seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    dstar, fresh, t_d, t_a = [], [], [], []
    goal = (side - 1, side - 1)
    for _ in range(episodes):
        occ = rng.random((side, side)) < 0.25
        occ[0, 0] = occ[goal] = False
        search = DStarLite(OccupancyGrid(occ.copy()), goal)
        try:
            path = search.plan((0, 0))
        except NoPathFound:
            continue
        for _ in range(10):
            if len(path.cells) < 8:
                break
            robot = tuple(int(v) for v in path.cells[4])
            ahead = path.cells[5:7]
            occ[ahead[:, 0], ahead[:, 1]] = True
            t0 = time.perf_counter()
            search.update(ahead, True)
            try:
                path = search.plan(robot)
            except NoPathFound:
                path = None
            t_d.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            try:
                ref = AStar().plan_cells(OccupancyGrid(occ.copy()), robot, goal)
            except NoPathFound:
                ref = None
            t_a.append(time.perf_counter() - t0)
            assert (path is None) == (ref is None)
            if path is None:
                break
            assert abs(path.cost - ref.cost) <= 1e-9 * ref.cost
            dstar.append(search.expanded)
            fresh.append(ref.expanded)
    print(f"\ncluttered {side}x{side}, 25 % obstacles: {len(dstar)} identical replans "
          f"(equal costs checked)")
    if dstar:
        # median times: on a loaded machine a preempted query distorts a mean
        ms_a, ms_d = 1e3 * statistics.median(t_a), 1e3 * statistics.median(t_d)
        print(f"  fresh A*   nodes per replan: mean {statistics.mean(fresh):.1f}, "
              f"median {statistics.median(fresh):.0f}; median {ms_a:.2f} ms")
        print(f"  D* Lite    nodes per replan: mean {statistics.mean(dstar):.1f}, "
              f"median {statistics.median(dstar):.0f}; median {ms_d:.2f} ms (update + plan)")
        print(f"  dstar-lite / fresh A*: {sum(dstar) / sum(fresh):.3f} nodes in total, "
              f"{ms_d / ms_a:.3f} median time")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", default="0:300:10")
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--side", type=int, default=200)
    args = ap.parse_args()
    with open("/proc/loadavg") if os.path.exists("/proc/loadavg") else open(os.devnull) as f:
        print(f"load average: {f.read().strip() or 'unknown'}; {os.cpu_count()} CPUs")
    # warm the compiled kernels so the first measured run does not include compiling them
    warm = DStarLite(OccupancyGrid(np.zeros((3, 3), dtype=bool)), (2, 2))
    warm.plan((0, 0))
    warm.update(np.array([[1, 1]]), True)
    warm.plan((0, 0))
    AStar().plan_cells(OccupancyGrid(np.zeros((3, 3), dtype=bool)), (0, 0), (2, 2))
    subgoal()
    barn(args.worlds)
    cluttered(args.episodes, args.side)


if __name__ == "__main__":
    main()
