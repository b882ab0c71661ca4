"""ROS interoperability without ROS: message dicts (REP 103/105) and rosbag2 (MCAP) export.

:mod:`groundnav.ros.messages` converts grids, paths, poses, twists, scans and transforms to and
from dicts shaped like their ROS 2 messages (no dependency); :mod:`groundnav.ros.bag` writes a
run as an MCAP bag with the optional ``rosbags`` library (``pip install 'groundnav[ros]'``).
"""

from __future__ import annotations

from pathlib import Path

from groundnav.costmap import Costmap
from groundnav.ros.messages import (
    BASE_FRAME,
    MAP_FRAME,
    ODOM_FRAME,
    costmap_msg,
    from_laser_scan_msg,
    from_occupancy_grid_msg,
    from_odometry_msg,
    from_path_msg,
    from_pose_msg,
    from_tf_msg,
    from_twist_msg,
    laser_scan_msg,
    occupancy_grid_msg,
    odometry_msg,
    path_msg,
    pose_msg,
    quaternion_from_yaw,
    stamp,
    tf_msg,
    twist_msg,
    yaw_from_quaternion,
)
from groundnav.sim.trace import Trace

__all__ = [
    "BASE_FRAME", "MAP_FRAME", "ODOM_FRAME", "costmap_msg", "from_laser_scan_msg",
    "from_occupancy_grid_msg", "from_odometry_msg", "from_path_msg", "from_pose_msg",
    "from_tf_msg", "from_twist_msg", "laser_scan_msg", "occupancy_grid_msg", "odometry_msg",
    "path_msg", "pose_msg", "quaternion_from_yaw", "stamp", "tf_msg", "twist_msg",
    "write_bag", "yaw_from_quaternion",
]


def write_bag(trace: Trace, path: str | Path, costmap: Costmap | None = None) -> Path:
    """:func:`groundnav.ros.bag.write_bag` (rosbags is imported on first use)."""
    from groundnav.ros.bag import write_bag as _write

    return _write(trace, path, costmap)
