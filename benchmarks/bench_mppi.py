"""Time per MPPI control step against DWA's objectives, one process.

Run: ``python benchmarks/bench_mppi.py [--threads N]``. MPPI at its defaults (2,000 samples x
30 steps, dt 0.1 s; serial, and with ``parallel=True``) and the DWA objectives (the BARN
window: v resolution 0.1 m/s, yaw-rate resolution 5 deg/s, 30 steps) on the same random point
obstacles (100 / 1,000 / 10,000 in a 40 m x 40 m square, none within 2.5 m of the robot),
BARN-like limits (2 m/s), a straight 20 m path; best of 30 steps after a warm-up, for the
circle and the rectangle footprint. ``--threads`` sets numba's thread count (default: all
cores). The compiled pass alone (noise, clip, rollout, clearance and the critic sums it makes)
is printed for 1,000 obstacles.
"""

from __future__ import annotations

import argparse
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

from bench_dwa import best_of, random_points  # noqa: E402
from groundnav.control import DWAConfig, DWAPlanner  # noqa: E402
from groundnav.control.mppi import MPPIConfig, MPPIPlanner  # noqa: E402
from groundnav.control.mppi_rollout import sample_evaluate  # noqa: E402
from groundnav.control.obstacles import PointObstacles  # noqa: E402
from groundnav.geometry import Pose, Twist  # noqa: E402
from groundnav.robot import KinematicLimits, RobotModel  # noqa: E402

LIMITS = KinematicLimits(max_speed=2.0, min_speed=-0.3, max_yaw_rate=math.radians(120),
                         max_accel=1.0, max_delta_yaw_rate=math.radians(360))
ROBOTS = {"circle": RobotModel(LIMITS, radius=0.25),
          "rectangle": RobotModel(LIMITS, shape="rectangle", length=0.51, width=0.43)}


def dwa(objective: str, robot: RobotModel) -> DWAPlanner:
    lim = robot.limits
    return DWAPlanner(DWAConfig(objective=objective, max_speed=lim.max_speed,
                                min_speed=lim.min_speed, max_yaw_rate=lim.max_yaw_rate,
                                max_accel=lim.max_accel,
                                max_delta_yaw_rate=lim.max_delta_yaw_rate,
                                robot_type=robot.shape, robot_radius=robot.radius,
                                robot_length=robot.length, robot_width=robot.width,
                                v_resolution=0.1, yaw_rate_resolution=math.radians(5.0)))


def kernel_time(mppi: MPPIPlanner, obs: PointObstacles) -> float:
    """Best-of-30 time (s) of MPPI's compiled pass alone (K samples drawn around a 1 m/s
    warm start, clipped, rolled out, checked and summed)."""
    h, _ = mppi._obstacles(obs)
    cfg = mppi.config
    state = np.array([0.0, 0.0, 0.0, 1.0, 0.0])
    mean = np.tile([1.0, 0.0], (cfg.time_steps, 1))
    return best_of(lambda: sample_evaluate(
        state, mean[None], mean, mppi._std, 0, cfg.batch_size, mppi._limits, cfg.dt, h,
        mppi._geom_of(h), cfg.safety_margin, np.zeros(3), mppi._cutoff), 30)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=None)
    args = ap.parse_args()
    if args.threads:
        import numba

        numba.set_num_threads(args.threads)
    import numba

    pose, twist, goal = Pose(0.0, 0.0, 0.0), Twist(1.0, 0.0), (20.0, 0.0)
    path = np.column_stack([np.linspace(0.0, 20.0, 201), np.zeros(201)])
    print(f"numba threads: {numba.get_num_threads()}, load average: "
          f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print("| robot | obstacles | mppi ms/step | mppi parallel | dwa pythonrobotics | dwa ros | "
          "dwa fox1997 | mppi / dwa ros |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for shape, robot in ROBOTS.items():
        mppi = MPPIPlanner(MPPIConfig(robot=robot))
        peers = {"parallel": MPPIPlanner(MPPIConfig(robot=robot, parallel=True))}
        peers.update({o: dwa(o, robot) for o in ("pythonrobotics", "ros", "fox1997")})
        for n in (100, 1000, 10_000):
            obs = PointObstacles(random_points(n), radius=0.075)
            times = {}
            for name, planner in [("mppi", mppi), *peers.items()]:
                planner.command(pose, twist, goal, obs, path)
                times[name] = best_of(
                    lambda p=planner, o=obs: p.command(pose, twist, goal, o, path), 30) * 1e3
            print(f"| {shape} | {n:,} | {times['mppi']:.2f} | {times['parallel']:.2f} | "
                  f"{times['pythonrobotics']:.2f} | "
                  f"{times['ros']:.2f} | {times['fox1997']:.2f} | "
                  f"{times['mppi'] / times['ros']:.1f}x |")
        kernel = kernel_time(mppi, PointObstacles(random_points(1000), radius=0.075))
        print(f"  {shape}, 1,000 obstacles: compiled pass (noise, rollout, clearance, sums) "
              f"{kernel * 1e3:.2f} ms of the (serial) step")
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
