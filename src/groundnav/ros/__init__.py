"""ROS interoperability without ROS: message dicts (REP 103/105) and rosbag2 (MCAP) export.

:mod:`groundnav.ros.messages` converts grids, paths, poses, twists, scans and transforms to and
from dicts shaped like their ROS 2 messages (no dependency); :mod:`groundnav.ros.bag` writes a
run as an MCAP bag with the optional ``rosbags`` library (``pip install 'groundnav[ros]'``).
"""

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

__all__ = [
    "BASE_FRAME", "MAP_FRAME", "ODOM_FRAME", "costmap_msg", "from_laser_scan_msg",
    "from_occupancy_grid_msg", "from_odometry_msg", "from_path_msg", "from_pose_msg",
    "from_tf_msg", "from_twist_msg", "laser_scan_msg", "occupancy_grid_msg", "odometry_msg",
    "path_msg", "pose_msg", "quaternion_from_yaw", "stamp", "tf_msg", "twist_msg",
    "write_bag", "yaw_from_quaternion",
]


def write_bag(*args, **kwargs):  # noqa: ANN002, ANN003 - the signature is bag.write_bag's
    """:func:`groundnav.ros.bag.write_bag` (imported on first use)."""
    from groundnav.ros.bag import write_bag as _write

    return _write(*args, **kwargs)
