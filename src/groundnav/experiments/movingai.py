"""The MovingAI grid benchmark: plan every query of each map and compare with the optimum.

N. R. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2), 2012. Every
``.scen`` query is planned with each planner (8-connected, no corner cutting, as the benchmark's
optimal lengths assume) and compared with the published optimal length; the any-angle planners
(``theta*``, ``lazy-theta*``) report ratios below 1, their Euclidean length against the octile
optimum, and that is their point, not an error. Which map goes with which
``.scen`` file is decided by :func:`groundnav.maps.movingai.scenario_pairs`.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path as FsPath
from typing import Any

from groundnav.errors import ConfigError, GroundnavError
from groundnav.experiments.tables import formatted, markdown_table, write_csv

DEFAULT_PLANNERS: tuple[tuple[str, float], ...] = (("astar", 1.0), ("dijkstra", 0.0))

SUMMARY_COLS = ("map", "planner", "queries", "failed", "mean_ratio", "max_ratio",
                "mean_expanded", "total_ms")
QUERY_COLS = ("map", "query", "bucket", "planner", "optimal", "cost", "ratio", "expanded",
              "time_ms", "error")


def _map_label(mp: FsPath, scen: FsPath) -> str:
    """The map column of a result row: the map's stem, or the scenario's when it differs."""
    stem = scen.name[: -len(".scen")]
    return mp.stem if stem in (mp.name, mp.stem) else stem


def _sample(items: list, n: int | None) -> list:
    """``n`` evenly spaced items (all when ``n`` is None or >= len)."""
    if n is None or n >= len(items):
        return items
    if n < 1:
        raise ConfigError(f"sample must be an integer >= 1, got {n!r}")
    step = len(items) / n
    return [items[int(i * step)] for i in range(n)]


def _label(planner: str, weight: float) -> str:
    """``astar:W`` for A*, the planner's own name for the others (they take no weight)."""
    return f"astar:{weight:g}" if planner == "astar" else planner


def bench_movingai(
    paths: Sequence[str | FsPath],
    planners: Sequence[tuple[str, float]] = DEFAULT_PLANNERS,
    sample: int | None = None,
    out: str | FsPath | None = None,
    progress: Callable[[int, int, dict], None] | None = None,
) -> dict[str, Any]:
    """Plan every (sampled) query of each map with each planner.

    Returns ``{"rows": [...per query...], "maps": [...per map and planner...], "total": [...per
    planner...]}``; ``ratio`` is cost / optimal length (1 when both are 0). When ``out`` is given
    writes ``movingai.csv``, ``movingai_summary.csv``, ``movingai.md`` and ``movingai.png``.
    ``progress(done, total, {"map": ...})`` is called after each query (all planners); every map
    and scenario file is read and checked before its first call.
    """
    from groundnav.maps.movingai import load_map, load_scenarios, scenario_pairs
    from groundnav.planning import plan_cells

    if not planners:
        raise ConfigError("give at least one planner (dijkstra, astar, astar:W, jps, "
                          "dstar-lite, theta*, lazy-theta*)")
    jobs = []
    for mp, scen in scenario_pairs(paths):  # every file is read and checked before progress
        problems = _sample(load_scenarios(scen), sample)
        grid = load_map(mp)
        shape = tuple(grid.shape)
        bad = next((q for q in problems if (q.height, q.width) != shape), None)
        if bad is not None:
            raise ConfigError(
                f"{str(scen)!r} is for a {bad.width} x {bad.height} map but {str(mp)!r} is "
                f"{shape[1]} x {shape[0]} (width x height); pass the .scen of that map"
            )
        jobs.append((grid, _map_label(mp, scen), problems))
    total = sum(len(problems) for _, _, problems in jobs)
    done = 0
    if progress is not None:
        progress(done, total, {})
    rows: list[dict[str, Any]] = []
    warmed = False
    for grid, label, problems in jobs:
        if not warmed and problems:  # compile the search kernels outside the timed queries
            q = problems[0]
            for name in sorted({name for name, _ in planners} | {"astar"}):
                with contextlib.suppress(GroundnavError):
                    plan_cells(grid, q.start_cell, q.goal_cell, planner=name)
            warmed = True
        for i, q in enumerate(problems):
            for name, weight in planners:
                t0 = time.perf_counter()
                try:
                    path = plan_cells(grid, q.start_cell, q.goal_cell, planner=name, weight=weight)
                    cost, expanded, err = float(path.cost), int(path.expanded), ""
                except GroundnavError as exc:
                    cost, expanded, err = math.nan, 0, str(exc)
                ms = (time.perf_counter() - t0) * 1e3
                opt = q.optimal_length
                ratio = 1.0 if opt == 0 and cost == 0 else (cost / opt if opt > 0 else math.nan)
                rows.append({
                    "map": label, "query": i, "bucket": q.bucket, "planner": _label(name, weight),
                    "optimal": opt, "cost": cost, "ratio": ratio, "expanded": expanded,
                    "time_ms": ms, "error": err,
                })
            done += 1
            if progress is not None:
                progress(done, total, {"map": label})
    summary = _movingai_summary(rows)
    result = {"rows": rows, **summary}
    if out is not None:
        result["files"] = {k: str(v) for k, v in _write_movingai(FsPath(out), result).items()}
    return result


def _stats(rows: list[dict]) -> dict[str, Any]:
    ok = [r for r in rows if not r["error"]]
    ratios = [r["ratio"] for r in ok if math.isfinite(r["ratio"])]
    return {
        "queries": len(rows),
        "failed": len(rows) - len(ok),
        "mean_ratio": sum(ratios) / len(ratios) if ratios else math.nan,
        "max_ratio": max(ratios) if ratios else math.nan,
        "mean_expanded": sum(r["expanded"] for r in ok) / len(ok) if ok else math.nan,
        "total_ms": sum(r["time_ms"] for r in rows),
    }


def _movingai_summary(rows: list[dict]) -> dict[str, list[dict]]:
    maps = list(dict.fromkeys(r["map"] for r in rows))
    labels = list(dict.fromkeys(r["planner"] for r in rows))
    per_map = [
        {"map": m, "planner": lab,
         **_stats([r for r in rows if r["map"] == m and r["planner"] == lab])}
        for m in maps for lab in labels
    ]
    total = [{"map": "total", "planner": lab, **_stats([r for r in rows if r["planner"] == lab])}
             for lab in labels]
    return {"maps": per_map, "total": total}


def _write_movingai(out: FsPath, result: dict) -> dict[str, FsPath]:
    out.mkdir(parents=True, exist_ok=True)
    summary = formatted(SUMMARY_COLS, result["maps"] + result["total"])
    files = {
        "movingai.csv": write_csv(out / "movingai.csv", QUERY_COLS,
                                  formatted(QUERY_COLS, result["rows"])),
        "movingai_summary.csv": write_csv(out / "movingai_summary.csv", SUMMARY_COLS, summary),
    }
    (out / "movingai.md").write_text(
        "# MovingAI benchmark\n\nN. R. Sturtevant, \"Benchmarks for Grid-Based Pathfinding\", "
        "IEEE TCIAIG 4(2), 2012. ratio = cost / optimal length (8-connected, no corner "
        "cutting).\n\n" + markdown_table(SUMMARY_COLS, summary)
    )
    files["movingai.md"] = out / "movingai.md"
    rows = [r for r in result["rows"] if not r["error"]]
    if rows:
        from groundnav.viz.plot import plot_movingai, save_figure

        files["movingai.png"] = save_figure(plot_movingai(rows), out / "movingai.png")
    return files
