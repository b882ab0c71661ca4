"""Time whole navigation runs: subgoal-12x12 (no animation) and a few BARN worlds.

Usage: python benchmarks/bench_navigation.py [--repeats 5] [--worlds 0:20:2]

Prints, per run, the median wall-clock time after one warm-up run (numba caches loaded), the
simulated time, the control steps and the mean time per step. BARN worlds are read from
../shared/data/barn and skipped with a message when the data is absent.
"""

from __future__ import annotations

import argparse
import statistics
import time

from groundnav.navigation.navigator import run
from groundnav.scenarios import get_scenario


def timed(sc, repeats: int) -> tuple[float, object]:
    run(sc)  # warm-up
    times, trace = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        trace = run(sc)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), trace


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--worlds", default="0:20:2")
    args = ap.parse_args()

    rows = []
    base = get_scenario("subgoal-12x12")
    for label, over in [
        ("subgoal-12x12 follow", {}),
        ("subgoal-12x12 stride 3", {"navigation.waypoint_stride": 3}),
        ("subgoal-12x12 lookahead", {"navigation.subgoal_mode": "lookahead"}),
        ("subgoal-12x12 no-follow", {"navigation.follow_global": False}),
        ("dwa-field", None),
    ]:
        sc = get_scenario("dwa-field") if over is None else base.with_overrides(over)
        wall, tr = timed(sc, args.repeats)
        rows.append((label, wall, tr))

    try:
        from groundnav.experiments.barn import barn_scenario, load_barn
        from groundnav.experiments.values import parse_worlds

        cylinders, _ = load_barn(None)
        for w in parse_worlds(args.worlds):
            if w in cylinders:
                wall, tr = timed(barn_scenario(w, cylinders[w]), max(1, args.repeats // 2))
                rows.append((f"BARN world {w}", wall, tr))
    except Exception as exc:  # the data may be absent: report and go on
        print(f"BARN skipped: {exc}")

    print("| run | outcome | wall time (s) | sim time (s) | steps | ms/step |")
    print("| --- | --- | --- | --- | --- | --- |")
    for label, wall, tr in rows:
        m = tr.metrics
        print(f"| {label} | {m.outcome} | {wall:.3f} | {m.time:.1f} | {m.steps} | "
              f"{1e3 * wall / max(m.steps, 1):.2f} |")


if __name__ == "__main__":
    main()
