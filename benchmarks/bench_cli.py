"""Command-line start-up: wall time of quick commands against ``python -c "import numpy, typer"``.

Each command runs in a fresh interpreter (the way a user types it), ``--repeats`` times,
interleaved with the reference so that machine load hits both alike; the minimum of each is
reported, and the difference to the reference's minimum. The target (DESIGN.md, issue 8) is a
difference of at most 0.3 s for ``groundnav --help``, ``groundnav --version``,
``groundnav scenarios`` and ``python -m groundnav --help``: the command line must import
nothing heavy (numba, scipy, matplotlib, the navigator) before a command needs it.

``groundnav ...`` is run as its console script does (``from groundnav.cli import app; app()``)
with this interpreter, so it measures the groundnav that this interpreter imports (an installed
one, or ``PYTHONPATH=src``). Run: ``python benchmarks/bench_cli.py [--repeats 10] [--check]``
(``--check`` exits 1 when a command is over the budget).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

BUDGET_S = 0.3
REFERENCE = ("import numpy, typer", [sys.executable, "-c", "import numpy, typer"])
CONSOLE = "import sys; from groundnav.cli import app; sys.argv[0] = 'groundnav'; sys.exit(app())"


def commands() -> list[tuple[str, list[str], bool]]:
    """(label, argv, under the budget?) for every measured command."""
    script = [sys.executable, "-c", CONSOLE]
    return [
        ("python -c pass", [sys.executable, "-c", "pass"], False),
        ("import groundnav", [sys.executable, "-c", "import groundnav"], False),
        ("import groundnav.cli", [sys.executable, "-c", "import groundnav.cli"], False),
        ("groundnav --help", [*script, "--help"], True),
        ("groundnav --version", [*script, "--version"], True),
        ("groundnav scenarios", [*script, "scenarios"], True),
        ("python -m groundnav --help", [sys.executable, "-m", "groundnav", "--help"], True),
    ]


def wall_time(argv: list[str]) -> float:
    """Seconds from start to exit of ``argv`` (output discarded; a failure is an error)."""
    env = {**os.environ, "COLUMNS": "100"}
    t0 = time.perf_counter()
    subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True,
                   env=env)
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=10, help="runs per command (min is kept)")
    ap.add_argument("--check", action="store_true", help="exit 1 when over the budget")
    args = ap.parse_args()

    cmds = commands()
    ref: list[float] = []
    times: dict[str, list[float]] = {label: [] for label, _, _ in cmds}
    for argv in (REFERENCE[1], *(c[1] for c in cmds)):  # warm the OS file cache once
        wall_time(argv)
    for _ in range(args.repeats):
        for label, argv, _ in cmds:
            ref.append(wall_time(REFERENCE[1]))
            times[label].append(wall_time(argv))
    base = min(ref)
    print(f"python {sys.version.split()[0]}, {os.cpu_count()} CPUs, load "
          f"{os.getloadavg()[0]:.2f}, min of {args.repeats} fresh processes each")
    print(f"reference `{REFERENCE[0]}`: {base:.3f} s\n")
    print("| command | min (s) | minus reference (s) | budget 0.3 s |")
    print("| --- | --- | --- | --- |")
    over = []
    for label, _, budgeted in cmds:
        best = min(times[label])
        diff = best - base
        verdict = ("ok" if diff <= BUDGET_S else "OVER") if budgeted else ""
        if verdict == "OVER":
            over.append(label)
        print(f"| {label} | {best:.3f} | {diff:+.3f} | {verdict} |")
    if over:
        print(f"\nover the {BUDGET_S} s budget: {', '.join(over)}")
    return 1 if over and args.check else 0


if __name__ == "__main__":
    sys.exit(main())
