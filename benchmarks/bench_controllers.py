"""Every controller on the BARN worlds: DWA with each objective, MPPI and RPP, both robots.

For each robot (circle, rectangle) and controller, runs ``bench_barn`` on the same worlds and
reports success, collisions, timeouts, mean time of the reached runs over t_opt, the mean BARN
score and the mean control-step time; writes ``docs/controllers.md`` and
``docs/controllers.png``. Step times are wall clock in worker processes: compare them within one
run of this script (same machine, same load), not across machines.

    python benchmarks/bench_controllers.py [--worlds 0:300:10] [--workers 2] [--out docs]
"""

from __future__ import annotations

import argparse
import math
import os
import time
from pathlib import Path

from groundnav.experiments.barn import bench_barn
from groundnav.experiments.data import shared_data_dir

CONTROLLERS = (("dwa", "pythonrobotics"), ("dwa", "fox1997"), ("dwa", "ros"),
               ("mppi", "ros"), ("rpp", "ros"))
COLUMNS = ("robot", "controller", "reached", "collisions", "timeouts", "time/t_opt", "score",
           "step ms")


def _label(controller: str, objective: str) -> str:
    return f"dwa ({objective})" if controller == "dwa" else controller


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", default="0:300:10")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=Path(__file__).parent.parent / "docs")
    args = ap.parse_args()
    data = shared_data_dir()
    if data is None or not (data / "barn").is_dir():
        raise SystemExit("BARN data not found: set GROUNDNAV_SHARED_DATA or put ../shared/data "
                         "beside the checkout")
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    rows = []
    for robot in ("circle", "rectangle"):
        for controller, objective in CONTROLLERS:
            res = bench_barn(args.worlds, data / "barn", robot, workers=args.workers,
                             objective=objective,
                             overrides={"local_planner.type": controller})
            reached = [r for r in res.per_world if r.success]
            ratio = (sum(r.time / r.t_opt for r in reached) / len(reached)) if reached \
                else math.nan
            rows.append({"robot": robot, "controller": _label(controller, objective),
                         "reached": f"{res.successes}/{res.worlds}",
                         "collisions": res.collisions, "timeouts": res.timeouts,
                         "time/t_opt": f"{ratio:.2f}", "score": f"{res.mean_score:.3f}",
                         "step ms": f"{res.mean_step_ms:.2f}",
                         "_score": res.mean_score})
            print(" | ".join(str(rows[-1][c]) for c in COLUMNS), flush=True)
    minutes = (time.perf_counter() - t0) / 60
    load1 = os.getloadavg()[0]
    where = (f"{os.cpu_count()} cores, load {load0:.1f} at the start and {load1:.1f} at the "
             f"end, {minutes:.0f} min, {args.workers} workers")
    args.out.mkdir(parents=True, exist_ok=True)
    head = "| " + " | ".join(COLUMNS) + " |\n|" + "---|" * len(COLUMNS) + "\n"
    body = "".join("| " + " | ".join(str(r[c]) for c in COLUMNS) + " |\n" for r in rows)
    (args.out / "controllers.md").write_text(
        f"# Controllers on BARN (worlds {args.worlds})\n\n"
        f"`python benchmarks/bench_controllers.py --worlds {args.worlds}`; {where}. The score "
        "is success * t_opt / clip(t, 2 t_opt, 8 t_opt) (0.5 at best); time/t_opt is over the "
        "reached runs.\n\n" + head + body, encoding="utf-8")
    from groundnav.viz.plot import plot_controller_comparison, save_figure

    save_figure(plot_controller_comparison(rows), args.out / "controllers.png")
    print(f"wrote {args.out / 'controllers.md'} and controllers.png ({where})")


if __name__ == "__main__":
    main()
