"""Nodes expanded per replan: D* Lite (navigation.replanner: dstar-lite) vs full replanning.

Usage: python benchmarks/bench_replanning.py [--worlds 0:300:2] [--episodes 20] [--side 200]
       [--costs both|lengths|graded]

Full replanning is a fresh search of the configured planner per replan (A* on BARN, with its
preferred-clearance margin search first). A node is a heap pop in both: A*'s pops (it never
re-opens a cell) and D* Lite's expansions; D* Lite's pops, which also count stale keys re-queued
after the start moved, are printed beside them. Neither count holds the inflation work (A* gets
the memoised inflation of the navigator's LiveMap, or a distance transform for the margin
radius; D* Lite's LiveMaps stamp the new cells) nor D* Lite's vertex updates at sensing time.
The initial plan is not a replan and is excluded. Measurements, all in one process:

1. BARN worlds (../shared/data/barn; skipped with a message when absent), three ways:

   a. *separate runs*: each world run with ``replanner: full`` and with ``dstar-lite``, nodes
      per replan from the runs' ``replan_expanded`` events. The two runs may drive (and so
      replan) differently: their paths are equally short but not the same cells.
   b. *identical queries, the navigator's trigger* (replan when the path is blocked): in the
      dstar-lite run every replan query is also answered by a fresh search on the same map from
      the same point (the replanner is swapped for an auditing subclass with ``mock.patch``);
      the costs are checked equal. This is the apples-to-apples ratio; D* Lite's expansions
      are split into the first replan (the first sensing, nothing to reuse) and the later ones,
      and into vertices raised (g too low, set to inf), reached (g = inf before: new ground or
      lowered again after a raise) and lowered (a finite g made smaller). For the first
      queries the fewest expansions any goal-rooted search (D* Lite) and any start-rooted one
      (A*) must make there are printed too (:func:`_must_expand`, a scipy oracle).
   c. *identical queries, a replan at every sensing event*: the full run's sensing is replayed
      (the obstacles first sensed at step k added, both replanners asked from the pose at step
      k); also with equal costs checked. This trigger suits D* Lite (a repair the change does
      not reach costs nothing) but makes many more queries than (b).

   Twice with ``--costs both`` (the default): on shortest paths (``global_planner.cost_weight:
   0``) and at the BARN defaults (graded costs, cost_weight 0.5; D* Lite then repairs the
   penalties of the cells within the inflation radius of each sensed cell too). Costs checked
   equal are the minimised (weighted) costs; the lower bounds of (b) are computed for the
   shortest-path model only.

2. subgoal-12x12 with ``global_planner.type: astar``, (a) and (b).
3. Identical queries on cluttered grids (``--side``^2 cells, 25 % random obstacles): a robot
   walks its path and, every few steps, the two cells just ahead become blocked; at each replan
   D* Lite repairs its search and a fresh A* plans from scratch on the same grid.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from dataclasses import dataclass, field
from unittest import mock

import numpy as np

from groundnav.errors import NoPathFound, PlanningError
from groundnav.grid import OccupancyGrid
from groundnav.navigation import navigator
from groundnav.navigation.build import build
from groundnav.navigation.navigator import run
from groundnav.navigation.replanning import IncrementalReplanner, plan_counted, replan_expansions
from groundnav.planning import AStar
from groundnav.planning.dstar_lite import DStarLite
from groundnav.scenarios import get_scenario

MODES = ("full", "dstar-lite")


@dataclass
class Tally:
    """Identical queries: per query D* Lite's and the fresh search's nodes, and D* Lite's
    split of its expansions."""

    dstar: list[int] = field(default_factory=list)
    fresh: list[int] = field(default_factory=list)
    first: list[bool] = field(default_factory=list)  # the first query of its run
    pops: int = 0
    raised: int = 0
    reached: int = 0
    expanded: int = 0  # D* Lite's own expansions (dstar also holds its full-search fallbacks)
    mismatches: int = 0
    # first queries answered by D* Lite: its expansions, the fewest any goal-rooted search
    # could make there, and the fewest any start-rooted one could (see _must_expand)
    first_dstar: int = 0
    first_bound: int = 0
    first_forward: int = 0
    t_dstar: list[float] = field(default_factory=list)
    t_fresh: list[float] = field(default_factory=list)


def _must_expand(occ: np.ndarray, start: tuple[int, int], goal: tuple[int, int],
                 before: int) -> tuple[int, int]:
    """Lower bounds on one query (8-connected, no corner cutting, unit cells; the BARN model).

    A best-first search with a consistent heuristic must expand every vertex s with
    g*(s) + h(s) below the optimum C* (for A*: Dechter & Pearl, JACM 1985). For D* Lite: on
    return no inconsistent vertex has a k1 below the start's (C*), and a vertex s with
    g* + h < C* and a wrong g would leave one on its shortest path to the goal (the first
    vertex with a wrong g there, or the lowest stale value it leads to, with k1 <= g* + h), so
    s's g was set by an expansion. Goal-rooted (D* Lite): g* = distance to the goal, h =
    octile distance to the start; the ``before`` vertices an earlier search of the same object
    gave a g may be right already, so they are subtracted. Start-rooted (A*): the mirror image.
    Distances from scipy.sparse.csgraph on the same inflated grid.
    """
    from scipy.sparse.csgraph import dijkstra

    from bench_planning import csgraph_graph

    rows, cols = occ.shape
    graph = csgraph_graph(occ)
    rr, cc = np.mgrid[0:rows, 0:cols]

    def octile(cell):
        dr, dc = np.abs(rr - cell[0]), np.abs(cc - cell[1])
        return np.maximum(dr, dc) + (np.sqrt(2.0) - 1.0) * np.minimum(dr, dc)

    to_goal = dijkstra(graph, indices=goal[0] * cols + goal[1]).reshape(rows, cols)
    to_start = dijkstra(graph, indices=start[0] * cols + start[1]).reshape(rows, cols)
    best = to_goal[start]
    tol = 1e-9 * max(best, 1.0)
    with np.errstate(invalid="ignore"):
        backward = int((to_goal + octile(start) < best - tol).sum())
        forward = int((to_start + octile(goal) < best - tol).sum())
    return max(backward - before, 0), forward


def _answer(planner, grid, xy, goal) -> tuple[float | None, int]:
    """A fresh search's cost (None when it fails) and nodes."""
    try:
        path, work = plan_counted(planner, grid, xy, goal)
    except PlanningError as exc:
        return None, int(getattr(exc, "expanded", 0) or 0)
    return path.weighted_cost, work


def _audit(tally: Tally, rep: IncrementalReplanner, xy, first: bool, ask):
    """``ask()`` (a D* Lite query of ``rep``, timed with any sensing update it makes) and a
    fresh search of the same query on the same map; records both and D* Lite's split, and
    returns ``ask()``'s path or raises its PlanningError."""
    before = [(s.total_expanded, s) for s in rep.searches]
    seen: list[tuple[int, int, int, bool, DStarLite]] = []
    for s in rep.searches:  # collect each search's split of the plans this query makes
        def counted(*a, _p=s.plan, _s=s, **k):
            ok = False
            try:
                out = _p(*a, **k)
                ok = True
                return out
            finally:
                seen.append((_s.pops, _s.raised, _s.reached, ok, _s))

        s.plan = counted
    error: PlanningError | None = None
    t0 = time.perf_counter()
    try:
        path = ask()
    except PlanningError as exc:
        path, error = None, exc
    finally:
        t_d = time.perf_counter() - t0
        for s in rep.searches:
            del s.plan
    t0 = time.perf_counter()
    ref, work = _answer(rep.planner, rep.grid, xy, rep.goal)
    tally.t_fresh.append(time.perf_counter() - t0)
    tally.t_dstar.append(t_d)
    cost = None if path is None else path.weighted_cost
    if (cost is None) != (ref is None) or (cost is not None and abs(cost - ref) > 1e-9 * ref):
        tally.mismatches += 1
    tally.dstar.append(rep.last_expanded)
    tally.fresh.append(work)
    tally.first.append(first)
    tally.expanded += sum(s.total_expanded - n for n, s in before)
    for pops, raised, reached, _, _ in seen:
        tally.pops += pops
        tally.raised += raised
        tally.reached += reached
    model = rep.connectivity == 8 and not rep.corner_cutting and not rep.costs
    if first and model and len(seen) == 1 and seen[0][3]:  # one D* Lite search answered
        search = seen[0][4]
        i = rep.searches.index(search)
        cell = rep.grid.world_to_cell(*xy)
        earlier = next(n for n, s in before if s is search)
        bound, fwd = _must_expand(rep.maps[i].inflated.occupied, (int(cell[0]), int(cell[1])),
                                  search.goal_cell, earlier)
        tally.first_dstar += search.expanded
        tally.first_bound += bound
        tally.first_forward += fwd
    if error is not None:
        raise error
    return path


class _Audited(IncrementalReplanner):
    """The dstar-lite replanner, also answering every replan query with a fresh search."""

    tally: Tally

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.queries = 0

    def plan(self, grid, xy):
        self.queries += 1
        if self.queries == 1:  # the initial plan: not a replan
            return super().plan(grid, xy)
        return _audit(self.tally, self, xy, self.queries == 2,
                      lambda: IncrementalReplanner.plan(self, grid, xy))


def _runs(scenario, tally: Tally) -> tuple[dict[str, tuple[list[int], str]], object]:
    """Separate runs per mode (nodes per replan, outcome), the dstar-lite run audited into
    ``tally``; and the full run's trace."""
    out, traces = {}, {}
    for mode in MODES:
        sc = scenario.with_overrides({"navigation.replanner": mode})
        if mode == "dstar-lite":
            audited = type("_A", (_Audited,), {"tally": tally})
            with mock.patch.object(navigator, "IncrementalReplanner", audited):
                trace = run(sc)
        else:
            trace = run(sc)
        traces[mode] = trace
        out[mode] = (replan_expansions(trace), f"{trace.outcome.value}/{trace.metrics.collisions}")
    return out, traces["full"]


def _replay(scenario, trace, tally: Tally) -> None:
    """(c): the full run's sensing replayed, both replanners asked at every sensing event."""
    parts = build(scenario)
    rep = IncrementalReplanner(parts.global_planner, parts.grid, scenario.goal)
    try:
        rep.plan(parts.grid, tuple(scenario.start[:2]))
    except PlanningError:
        return
    sensed = trace.unknown_sensed_step
    for i, k in enumerate(np.unique(sensed[sensed >= 0])):
        xy = (float(trace.poses[k][0]), float(trace.poses[k][1]))

        def ask(pts=parts.unknown[sensed == k], xy=xy):
            rep.add(pts)
            return rep.plan(rep.grid, xy)

        try:
            _audit(tally, rep, xy, i == 0, ask)
        except PlanningError:
            pass


def _report_runs(label: str, rows: list[dict[str, tuple[list[int], str]]]) -> None:
    n = {m: sum(len(r[m][0]) for r in rows) for m in MODES}
    tot = {m: sum(sum(r[m][0]) for r in rows) for m in MODES}
    mean = {m: tot[m] / n[m] if n[m] else float("nan") for m in MODES}
    print(f"\n{label} (a) separate runs: {len(rows)} run(s) per mode")
    print(f"  {'mode':<11} {'replans':>8} {'nodes':>10} {'per replan':>11}")
    for m in MODES:
        print(f"  {m:<11} {n[m]:>8} {tot[m]:>10} {mean[m]:>11.1f}")
    if n["full"] and n["dstar-lite"]:
        print(f"  dstar-lite / full: {mean['dstar-lite'] / mean['full']:.3f} per replan, "
              f"{tot['dstar-lite'] / tot['full']:.3f} in total")


def _report_tally(label: str, t: Tally) -> None:
    n = len(t.dstar)
    print(f"\n{label}: {n} identical queries, {t.mismatches} cost mismatches")
    if not n:
        return
    d, f = np.asarray(t.dstar), np.asarray(t.fresh)
    first = np.asarray(t.first)
    print(f"  fresh search  nodes: total {f.sum()}, {f.mean():.1f} per query")
    print(f"  D* Lite       nodes: total {d.sum()}, {d.mean():.1f} per query "
          f"(its own expansions {t.expanded}, pops {t.pops}; raised {t.raised}, reached "
          f"{t.reached}, lowered {t.expanded - t.raised - t.reached}; "
          f"{int((d == 0).sum())} queries with no expansion)")
    print(f"  dstar-lite / fresh: {d.sum() / max(f.sum(), 1):.3f} nodes "
          f"(pops: {(d.sum() - t.expanded + t.pops) / max(f.sum(), 1):.3f})")
    for name, sel in (("first queries", first), ("later queries", ~first)):
        if sel.any():
            print(f"    {name:<13} {int(sel.sum()):>5}: D* Lite {d[sel].sum():>8}, fresh "
                  f"{f[sel].sum():>8}, ratio {d[sel].sum() / max(f[sel].sum(), 1):.3f}")
    if t.first_dstar:
        print(f"    first queries D* Lite answered alone: D* Lite {t.first_dstar} expansions; "
              f"any goal-rooted search must make {t.first_bound} (any start-rooted one "
              f"{t.first_forward}); that bound alone is {t.first_bound / max(f.sum(), 1):.3f} "
              f"of all the fresh nodes")
    ms_d, ms_f = 1e3 * statistics.median(t.t_dstar), 1e3 * statistics.median(t.t_fresh)
    print(f"  median time per query: D* Lite {ms_d:.2f} ms (sensing update + plan), fresh "
          f"{ms_f:.2f} ms (with its inflation)")


def barn(worlds: str, graded: bool) -> None:
    """Part 1 on shortest paths (``graded`` False) or at the BARN defaults (graded costs)."""
    try:
        from groundnav.experiments.barn import barn_scenario, load_barn
        from groundnav.experiments.values import parse_worlds

        data = load_barn(None)
    except Exception as exc:  # the data may be absent: report and go on
        print(f"BARN skipped: {exc}")
        return
    rows, outcomes = [], {m: {} for m in MODES}
    blocked, every = Tally(), Tally()
    label = f"BARN worlds {worlds} " + ("(graded: the defaults, cost_weight 0.5)" if graded
                                       else "(shortest paths, cost_weight 0)")
    for w in parse_worlds(worlds):
        if w not in data.cylinders:
            continue
        sc = barn_scenario(w, data.cylinders[w])
        if not graded:
            sc = sc.with_overrides({"global_planner.cost_weight": 0})
        r, full_trace = _runs(sc, blocked)
        _replay(sc, full_trace, every)
        rows.append(r)
        for m in MODES:
            outcomes[m][r[m][1]] = outcomes[m].get(r[m][1], 0) + 1
    _report_runs(label, rows)
    for m in MODES:
        print(f"  {m} outcomes (outcome/collisions): {dict(sorted(outcomes[m].items()))}")
    _report_tally(f"{label} (b) the navigator's trigger (path blocked)", blocked)
    _report_tally(f"{label} (c) a replan at every sensing event", every)


def subgoal() -> None:
    sc = get_scenario("subgoal-12x12").with_overrides({"global_planner.type": "astar"})
    tally = Tally()
    rows = [_runs(sc, tally)[0]]
    _report_runs("subgoal-12x12 (astar)", rows)
    _report_tally("subgoal-12x12 (astar) (b) the navigator's trigger", tally)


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
    ap.add_argument("--worlds", default="0:300:2")
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--side", type=int, default=200)
    ap.add_argument("--costs", choices=("both", "lengths", "graded"), default="both",
                    help="BARN on shortest paths, at its graded defaults, or both")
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
    for graded in {"both": (False, True), "lengths": (False,), "graded": (True,)}[args.costs]:
        barn(args.worlds, graded)
    cluttered(args.episodes, args.side)


if __name__ == "__main__":
    main()
