"""First-run compile time of groundnav's numba kernels, in fresh processes.

Run: ``python benchmarks/bench_compile.py``. Each measurement starts a new Python process with an
empty numba cache (``NUMBA_CACHE_DIR`` pointing at a new temporary folder) and times, in order,
the first call of each public entry point that compiles kernels:

* ``plan``: ``groundnav.plan`` A* with a robot radius on a small grid (the README example);
* ``plan, start in the inflation zone``: the phase-product-graph kernel;
* ``DWA step``: ``DWAPlanner.command`` (objective fox1997, stop at the goal) among nearby point
  obstacles, for a circular robot;
* ``DWA step, rectangle``: the same for a rectangular footprint.

A second process then runs the same calls with the cache the first one filled ("cached"). Wall
time and CPU time (``time.process_time``; compiling is single-threaded, so CPU time is robust
when other processes share the machine) are medians over ``--repeat`` process pairs. The ratio
column is empty cache / cached.

``--read-only`` copies ``src`` into a folder without write permission and leaves
``NUMBA_CACHE_DIR`` unset, so numba cannot write ``__pycache__`` next to the sources and must use
its user-wide cache folder (``$XDG_CACHE_HOME/numba``, here pointed at a temporary folder): the
cached process must then load, not compile. numba picks the first usable of ``NUMBA_CACHE_DIR``,
a writable ``__pycache__`` next to the source and the user-wide cache directory
(``CacheImpl._locator_classes`` in numba/core/caching.py, numba 0.68; the user directory comes
from numba's bundled appdirs, ``~/.cache/numba`` or ``$XDG_CACHE_HOME/numba`` on Linux), so
groundnav needs no fallback of its own. Permission bits do not stop root, so when run as root the
child processes run as user ``nobody`` (``setpriv``); the source copy must stay free of cache
files.

``--src`` measures another checkout's ``src`` (for a before/after comparison).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import stat
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, time
clock = [time.perf_counter(), time.process_time()]
out = []
def lap(name):
    now = [time.perf_counter(), time.process_time()]
    out.append((name, now[0] - clock[0], now[1] - clock[1]))
    clock[:] = now
import numpy as np
import groundnav.planning as planning
from groundnav.control import DWAConfig, DWAPlanner
from groundnav.geometry import Pose, Twist
from groundnav.grid import OccupancyGrid
lap("import")
grid = OccupancyGrid.from_ascii('''
..........
....#.....
....#.....
..........
''', resolution=0.5)
planning.plan(grid, start=(0.2, 0.2), goal=(4.8, 1.8), planner="astar", robot_radius=0.25)
lap("plan")
wide = OccupancyGrid.from_points([3.0], [2.0], 0.5, bounds=(0.0, 6.0, 0.0, 4.0))
path = planning.plan(wide, start=(3.5, 2.0), goal=(5.5, 3.5), planner="astar", robot_radius=0.8)
assert path.notes, "the start should be inside the inflation zone"
lap("plan, start in the inflation zone")
obstacles = [[1.5, 0.4], [2.0, -0.6], [0.8, 1.2], [3.0, 0.0]]
DWAPlanner(DWAConfig(objective="fox1997")).command(
    Pose(0.0, 0.0, 0.2), Twist(0.3, 0.0), (2.5, 0.5), obstacles, stop_at_goal=True)
lap("DWA step")
rectangle = DWAConfig(objective="fox1997", robot_type="rectangle", robot_length=0.6,
                      robot_width=0.4)
DWAPlanner(rectangle).command(
    Pose(0.0, 0.0, 0.2), Twist(0.3, 0.0), (2.5, 0.5), obstacles, stop_at_goal=True)
lap("DWA step, rectangle")
print(json.dumps(out))
"""

STEPS = ("plan", "plan, start in the inflation zone", "DWA step", "DWA step, rectangle")


def child(env: dict[str, str], as_nobody: bool = False) -> dict[str, tuple[float, float]]:
    """Run one fresh process; {step: (wall s, cpu s)}."""
    cmd = [sys.executable, "-c", CHILD]
    if as_nobody:
        cmd = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", *cmd]
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False, cwd="/")
    if res.returncode != 0:
        raise SystemExit(f"child process failed:\n{res.stderr}")
    return {name: (wall, cpu) for name, wall, cpu in json.loads(res.stdout.splitlines()[-1])}


def readonly_copy(source: Path, dest: Path) -> Path:
    """``source`` copied into ``dest`` without write permission anywhere; returns its path."""
    src = dest / "src"
    shutil.copytree(source, src, ignore=shutil.ignore_patterns("__pycache__"))
    for path in [*src.rglob("*"), src]:
        path.chmod(path.stat().st_mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))
    return src


def measure(source: Path, read_only: bool) -> tuple[dict, dict, int, int]:
    """One (empty cache, cached) process pair; also the number of cache files written where
    they should be and (read-only mode) next to the sources."""
    as_nobody = read_only and os.geteuid() == 0
    if as_nobody and shutil.which("setpriv") is None:
        raise SystemExit("--read-only as root needs setpriv (util-linux) to drop to user nobody")
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ)
        cache_home = Path(tmp) / "cache-home"
        env["XDG_CACHE_HOME"] = str(cache_home)  # numba's user-wide fallback lives here
        if as_nobody:
            Path(tmp).chmod(0o755)
            cache_home.mkdir(mode=0o777)
            cache_home.chmod(0o777)
        if read_only:
            env.pop("NUMBA_CACHE_DIR", None)
            env["PYTHONPATH"] = str(readonly_copy(source, Path(tmp)))
            where = cache_home
        else:
            where = Path(tmp) / "numba-cache"
            env["NUMBA_CACHE_DIR"] = str(where)
            env["PYTHONPATH"] = str(source)
        try:
            first, cached = child(env, as_nobody), child(env, as_nobody)
            files = sum(1 for p in where.rglob("*.nb[ic]")) if where.exists() else 0
            stray = sum(1 for p in (Path(tmp) / "src").rglob("*.nb[ic]")) if read_only else 0
        finally:
            if read_only:  # give the copy its write permission back so it can be removed
                for path in (Path(tmp) / "src").rglob("*"):
                    path.chmod(path.stat().st_mode | stat.S_IWUSR)
                (Path(tmp) / "src").chmod(0o755)
    return first, cached, files, stray


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="process pairs (median)")
    ap.add_argument("--read-only", action="store_true",
                    help="sources in a read-only folder, NUMBA_CACHE_DIR unset")
    ap.add_argument("--src", type=Path, default=REPO / "src", help="the src folder to measure")
    args = ap.parse_args(argv)
    source = args.src.resolve()
    runs = [measure(source, args.read_only) for _ in range(max(1, args.repeat))]

    def med(which: int, step: str, col: int) -> float:
        return statistics.median(r[which][step][col] for r in runs)

    where = "read-only sources, user-wide cache" if args.read_only else "NUMBA_CACHE_DIR"
    print(f"First calls in fresh processes ({where}; median of {len(runs)}; seconds)\n")
    print("| call | empty cache wall | empty cache cpu | cached wall | cached cpu | ratio (cpu) |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    rows = [*STEPS, "import"]
    for step in rows:
        e, c = med(0, step, 1), med(1, step, 1)
        print(f"| {step} | {med(0, step, 0):.2f} | {e:.2f} | {med(1, step, 0):.2f} | {c:.2f} "
              f"| {e / c if c > 0 else float('inf'):.0f} |")
    for label, steps in (("plan + DWA step", ("plan", "DWA step")), ("all calls above", STEPS)):
        wall, cpu, cached_wall, cached_cpu = (
            statistics.median(sum(r[which][s][col] for s in steps) for r in runs)
            for which, col in ((0, 0), (0, 1), (1, 0), (1, 1))
        )
        print(f"| **{label}** | {wall:.2f} | {cpu:.2f} | {cached_wall:.2f} | {cached_cpu:.2f} "
              f"| {cpu / cached_cpu:.0f} |")
    folder = "the user-wide cache, $XDG_CACHE_HOME/numba" if args.read_only else "NUMBA_CACHE_DIR"
    print(f"\nnumba cache files written: {runs[-1][2]} (in {folder}); sources: {source}")
    if args.read_only:
        print(f"cache files next to the read-only sources: {runs[-1][3]} (must be 0)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
