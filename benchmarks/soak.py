"""Seeded soak: random worlds run end to end, every trace re-checked independently.

Usage: python benchmarks/soak.py --episodes 300 --seed 0 [--start 0] [--workers 2] [--json]
[--dump DIR] [--no-stop-check]

Episode ``i`` of seed ``S`` is a random square world of 10-30 m with border walls, known and
unknown discs, known wall segments (``map.segments``) and unknown walls (rows of unknown
points), a circle or rectangle robot, one of the DWA objectives (pythonrobotics, fox1997, ros)
and one of the global planners (dijkstra, astar, none). It is built as a scenario dict, validated
with ``groundnav.scenarios.scenario.validate_dict`` and run with ``groundnav.run``. The trace is
then re-checked by ``soak_check`` (no groundnav geometry): the footprint's clearance over every
recorded step, and whether a path with 0.2 m of spare clearance exists.

Reported per episode: outcome, silent collisions (a penetration the run did not report),
stuck/timeout although a path exists, wall time, and a SHA-256 of the poses (same seed and
episode, same hash). ``--start I --episodes 1`` reruns episode I alone; ``--dump DIR`` writes the
scenario YAML of every flagged episode so ``groundnav run DIR/soak-S-I.yaml`` replays it.
``--workers N`` runs the episodes in N processes; records, hashes and output order are those of
one process (each episode depends only on the seed and its index).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from pathlib import Path

import numpy as np
import yaml
from scipy.spatial import cKDTree

import groundnav
from groundnav.scenarios.scenario import validate_dict
from soak_check import Footprint, euler_mismatch, path_exists, step_clearances

OBJECTIVES = ("pythonrobotics", "fox1997", "ros")
PLANNERS = ("dijkstra", "astar", "none")
SPARE = 0.2  # m of clearance beyond the inscribed radius a path must keep to count as existing
RESOLUTION = 0.25  # m: the map's cells and the spacing of wall points


def wall_points(x0: float, y0: float, x1: float, y1: float, step: float) -> np.ndarray:
    """Points from (x0, y0) to (x1, y1) inclusive, at most ``step`` apart."""
    n = max(math.ceil(math.hypot(x1 - x0, y1 - y0) / step), 1)
    t = np.linspace(0.0, 1.0, n + 1)[:, None]
    return np.column_stack([x0 + t[:, 0] * (x1 - x0), y0 + t[:, 0] * (y1 - y0)])


def _walls(rng: np.random.Generator, count: int, size: float) -> list[list[float]]:
    out = []
    for _ in range(count):
        x0, y0 = rng.uniform(1.0, size - 1.0, 2)
        heading, length = rng.uniform(-math.pi, math.pi), rng.uniform(1.0, 5.0)
        x1 = float(np.clip(x0 + length * math.cos(heading), 0.5, size - 0.5))
        y1 = float(np.clip(y0 + length * math.sin(heading), 0.5, size - 0.5))
        out.append([float(x0), float(y0), x1, y1])
    return out


def make_episode(seed: int, index: int) -> tuple[dict, np.ndarray, Footprint]:
    """(scenario dict, every true obstacle point, footprint) of episode ``index``."""
    rng = np.random.default_rng([seed, index])
    size = float(rng.uniform(10.0, 30.0))
    area = size * size
    radius = float(rng.choice([0.0, 0.1, 0.2]))
    known = rng.uniform(0.5, size - 0.5, (rng.poisson(0.015 * area), 2))
    unknown = rng.uniform(0.5, size - 0.5, (rng.poisson(0.015 * area), 2))
    known_walls = _walls(rng, int(rng.integers(0, 4)), size)
    unknown_walls = _walls(rng, int(rng.integers(0, 3)), size)
    unknown = np.vstack([unknown] + [wall_points(*w, RESOLUTION) for w in unknown_walls])
    border = [(0, 0, size, 0), (size, 0, size, size), (size, size, 0, size), (0, size, 0, 0)]
    truth = np.vstack([known, unknown] + [wall_points(*w, RESOLUTION) for w in border]
                      + [wall_points(*w, RESOLUTION) for w in known_walls])
    if rng.random() < 0.5:
        fp = Footprint("circle", radius=float(rng.uniform(0.2, 0.45)))
        robot = {"shape": "circle", "radius": fp.radius}
    else:
        length = float(rng.uniform(0.45, 0.9))
        fp = Footprint("rectangle", length=length, width=float(rng.uniform(0.3, min(0.6, length))))
        robot = {"shape": "rectangle", "length": fp.length, "width": fp.width}
    start, goal = _start_goal(rng, truth, size, fp.outer + radius + 0.5)
    distance = math.hypot(goal[0] - start[0], goal[1] - start[1])
    scenario = {
        "name": f"soak-{seed}-{index}",
        "map": {"bounds": [0.0, size, 0.0, size], "resolution": RESOLUTION, "walls": True,
                "obstacles": known.tolist(), "segments": known_walls, "obstacle_radius": radius},
        "unknown_obstacles": unknown.tolist(),
        "start": [*start, float(rng.uniform(-math.pi, math.pi))],
        "goal": list(goal),
        "robot": robot,
        "global_planner": {"type": str(rng.choice(PLANNERS))},
        "local_planner": {"objective": str(rng.choice(OBJECTIVES))},
        "navigation": {"max_time": round(min(80.0, 25.0 + 4.0 * distance), 1)},
        "sensor": {"range": round(float(rng.uniform(2.5, 5.0)), 2)},
        "seed": index,
    }
    return scenario, truth, fp


def _start_goal(rng: np.random.Generator, truth: np.ndarray, size: float, keep: float
                ) -> tuple[tuple[float, float], tuple[float, float]]:
    """A start and a goal 4-12 m apart, each more than ``keep`` from every obstacle point."""
    def free_point() -> tuple[float, float]:
        for _ in range(1000):
            p = rng.uniform(1.0, size - 1.0, 2)
            if np.hypot(*(truth - p).T).min() > keep:
                return float(p[0]), float(p[1])
        raise RuntimeError("no free point")  # a 10 m world at these densities always has one

    start = free_point()
    for _ in range(1000):
        goal = free_point()
        if 4.0 <= math.hypot(goal[0] - start[0], goal[1] - start[1]) <= 12.0:
            return start, goal
    return start, goal


def run_episode(seed: int, index: int, stop_check: bool = True) -> tuple[dict, dict]:
    """Run and re-check one episode; returns (record, scenario dict). ``stop_check`` False
    runs the classic DWA admissibility (``local_planner.stop_check: false``) in the same world."""
    data, truth, fp = make_episode(seed, index)
    if not stop_check:
        data["local_planner"]["stop_check"] = False
    scenario = validate_dict(data, source=data["name"])
    t0 = time.perf_counter()
    trace = groundnav.run(scenario)
    wall = time.perf_counter() - t0
    radius = data["map"]["obstacle_radius"]
    checked = step_clearances(trace.poses, truth, radius, fp)
    outcome = trace.outcome.value
    last = len(checked) - 1
    bad = np.flatnonzero(checked < -1e-9)
    silent = bad if outcome != "collision" else bad[bad < last]
    used = np.vstack([trace.known_obstacles, trace.unknown_obstacles])
    exists = path_exists(tuple(data["map"]["bounds"]), truth, fp.inner + SPARE + radius,
                         tuple(data["start"][:2]), tuple(data["goal"]))
    record = {
        "seed": seed, "episode": index, "shape": fp.shape, "planner":
        data["global_planner"]["type"], "objective": data["local_planner"]["objective"],
        "outcome": outcome, "reason": trace.reason, "steps": int(len(trace.poses) - 1),
        "wall_s": round(wall, 4), "path_exists": bool(exists),
        "travelled_m": round(float(np.hypot(*np.diff(trace.poses[:, :2], axis=0).T).sum()), 3),
        "goal_left_m": round(math.hypot(*(trace.poses[-1, :2] - np.asarray(data["goal"]))), 3),
        "silent_collisions": int(len(silent)),
        "deepest_silent_m": float(-checked[silent].min()) if len(silent) else 0.0,
        "first_silent_step": int(silent[0]) if len(silent) else None,
        "unconfirmed_collision": bool(outcome == "collision" and last >= 0
                                      and checked[last] > 1e-9),
        "min_clearance_checked": float(checked.min()) if len(checked) else None,
        "min_clearance_reported": float(trace.clearances.min()) if len(trace.clearances)
        else None,
        "obstacles_match": bool(_same_points(used, truth)),
        "euler_mismatch_m": euler_mismatch(trace.poses),
        "pose_hash": hashlib.sha256(np.ascontiguousarray(trace.poses, dtype=float).tobytes())
        .hexdigest(),
    }
    record["stuck_with_path"] = bool(outcome in ("stuck", "timeout") and exists)
    record["no_path_with_path"] = bool(outcome == "no_path" and exists)
    return record, data


def _same_points(a: np.ndarray, b: np.ndarray, tol: float = 1e-9) -> bool:
    """Whether the two point sets coincide (every point of each within ``tol`` of the other)."""
    if len(a) == 0 or len(b) == 0:
        return len(a) == len(b)
    return bool(cKDTree(b).query(a)[0].max() <= tol and cKDTree(a).query(b)[0].max() <= tol)


def flagged(record: dict) -> list[str]:
    """What is wrong with an episode (empty when nothing is)."""
    flags = []
    if record["silent_collisions"]:
        flags.append(f"silent collision ({record['deepest_silent_m'] * 1e3:.3f} mm at step "
                     f"{record['first_silent_step']})")
    if record["stuck_with_path"]:
        flags.append(f"{record['outcome']} although a path exists")
    if record["no_path_with_path"]:
        flags.append("no_path although a path exists")
    if record["unconfirmed_collision"]:
        flags.append("collision reported but not found by the re-check")
    if not record["obstacles_match"]:
        flags.append("the run's obstacles differ from the generated ones")
    if record["euler_mismatch_m"] > 1e-9:
        flags.append(f"motion is not turn-then-drive ({record['euler_mismatch_m']:.2e} m)")
    return flags


def summarise(records: list[dict]) -> dict:
    """Counts over all episodes, with the episodes behind every non-zero problem count."""
    outcomes: dict[str, int] = {}
    for r in records:
        outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
    walls = [r["wall_s"] for r in records]

    def which(key: str) -> list[int]:
        return [r["episode"] for r in records if r[key]]

    return {
        "episodes": len(records),
        "outcomes": dict(sorted(outcomes.items())),
        "silent_collision_episodes": which("silent_collisions"),
        "stuck_or_timeout_with_path": which("stuck_with_path"),
        "no_path_with_path": which("no_path_with_path"),
        "unconfirmed_collisions": which("unconfirmed_collision"),
        "obstacle_mismatches": [r["episode"] for r in records if not r["obstacles_match"]],
        "wall_s": {"total": round(sum(walls), 2), "mean": round(statistics.fmean(walls), 3),
                   "median": round(statistics.median(walls), 3), "max": round(max(walls), 3)},
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--start", type=int, default=0, help="index of the first episode")
    ap.add_argument("--json", action="store_true", help="print every record and the summary")
    ap.add_argument("--dump", type=Path, help="write flagged episodes' scenarios here (YAML)")
    ap.add_argument("--workers", type=int, default=1, help="processes (default 1)")
    ap.add_argument("--no-stop-check", action="store_true",
                    help="the classic DWA admissibility (local_planner.stop_check: false)")
    args = ap.parse_args(argv)
    if args.episodes < 1 or args.start < 0:
        ap.error(f"--episodes must be >= 1 and --start >= 0, got {args.episodes}, {args.start}")
    if not 1 <= args.workers <= 64:
        ap.error(f"--workers must be 1..64, got {args.workers}")
    records = []
    indices = range(args.start, args.start + args.episodes)
    with ProcessPoolExecutor(args.workers) if args.workers > 1 else nullcontext() as pool:
        stop = [not args.no_stop_check] * len(indices)
        runs = (pool.map(run_episode, [args.seed] * len(indices), indices, stop, chunksize=4)
                if pool is not None else map(run_episode, [args.seed] * len(indices), indices,
                                             stop))
        for index, (record, data) in zip(indices, runs, strict=True):
            _report(args, index, record, data, records)
    summary = summarise(records)
    if args.json:
        json.dump({"seed": args.seed, "records": records, "summary": summary}, sys.stdout,
                  indent=1)
        print()
    else:
        print(json.dumps(summary, indent=1))
    return 0


def _report(args: argparse.Namespace, index: int, record: dict, data: dict,
            records: list[dict]) -> None:
    """Keep one episode's record, dump its scenario when flagged, print its line."""
    records.append(record)
    flags = flagged(record)
    if flags and args.dump is not None:
        args.dump.mkdir(parents=True, exist_ok=True)
        (args.dump / f"{data['name']}.yaml").write_text(yaml.safe_dump(data))
    if not args.json:
        print(f"{index:5d} {record['shape']:9s} {record['planner']:8s} "
              f"{record['objective']:14s} {record['outcome']:9s} {record['steps']:5d} steps "
              f"{record['wall_s']:6.2f} s  {'; '.join(flags)}", flush=True)

if __name__ == "__main__":
    sys.exit(main())
