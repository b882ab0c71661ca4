"""Time per DWA control step for every objective vs a per-sample Python-loop reference, one
process.

Run: ``python benchmarks/bench_dwa.py``. DWAConfig defaults (405 samples x 30 steps) with each
objective (pythonrobotics, fox1997, ros); obstacle sets: the 15 dwa-field points, 1,000 and
10,000 random points in a 40 m x 40 m square around the robot, and 1,000 within 6 m of it
(most of them inside the reachable horizon), none within 2.5 m of the robot. The reference is
the PythonRobotics-style loop of ``reference_dwa.py`` (pythonrobotics objective), timed once per
obstacle set; the ratio is its time over groundnav's. The last row of each set is the
Regulated Pure Pursuit controller (``rpp``, same robot) following the straight path to the goal,
for its step time beside DWA's.
"""

from __future__ import annotations

import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

from groundnav.control import DWAConfig, DWAPlanner  # noqa: E402
from groundnav.control.obstacles import PointObstacles  # noqa: E402
from groundnav.control.rpp import RPPConfig, RPPPlanner  # noqa: E402
from groundnav.geometry import Pose, Twist  # noqa: E402
from reference_dwa import dwa_control  # noqa: E402

DWA_FIELD = np.array([(-1, -1), (0, 2), (4, 2), (5, 4), (5, 5), (5, 6), (5, 9), (8, 9), (7, 9),
                      (8, 10), (9, 11), (12, 13), (12, 12), (15, 15), (13, 13)], float)


def random_points(n: int, seed: int = 0, half: float = 20.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-half, half, size=(4 * n, 2))
    pts = pts[np.hypot(pts[:, 0], pts[:, 1]) > 2.5]
    return pts[:n]


def best_of(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    pose, twist, goal = Pose(0.0, 0.0, math.pi / 8), Twist(0.5, 0.1), (10.0, 10.0)
    state = pose.as_array()
    sets = [("dwa-field (15)", DWA_FIELD), ("1,000 random", random_points(1000)),
            ("1,000 within 6 m", random_points(1000, half=6.0)),
            ("10,000 random", random_points(10_000))]
    objectives = ("pythonrobotics", "fox1997", "ros")
    planners = {name: DWAPlanner(DWAConfig(objective=name)) for name in objectives}
    ref_cfg = DWAConfig()
    rpp = RPPPlanner(RPPConfig(robot=ref_cfg.robot_model, dt=ref_cfg.window.dt))
    path = np.array([[pose.x, pose.y], goal])
    print(f"load average: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print("| obstacles | objective | groundnav ms/step | reference ms/step | speed-up |")
    print("| --- | --- | ---: | ---: | ---: |")
    for label, pts in sets:
        obs = PointObstacles(pts)
        r = best_of(lambda pts=pts: dwa_control(state, twist.v, twist.omega, goal, pts, ref_cfg),
                    1 if len(pts) > 5000 else 3)
        for name, planner in planners.items():
            planner.command(pose, twist, goal, obs)
            g = best_of(lambda p=planner, obs=obs: p.command(pose, twist, goal, obs), 30)
            print(f"| {label} | {name} | {g * 1e3:.3f} | {r * 1e3:.1f} | {r / g:.0f}x |",
                  flush=True)
        g = best_of(lambda obs=obs: rpp.command(pose, twist, goal, obs, path), 30)
        print(f"| {label} | rpp | {g * 1e3:.3f} | {r * 1e3:.1f} | {r / g:.0f}x |", flush=True)
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
