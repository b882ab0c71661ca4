"""ROS 2 message shapes as plain dicts, to and from groundnav's types, without ROS.

Each ``*_msg`` function returns a dict with the field names of the ROS 2 message it is named
after (nested messages as nested dicts, arrays as numpy arrays), and each ``from_*`` function
reads one back. The conventions are ROS's own:

- REP 103: SI units, ENU world frame (x east/right, y north/up), yaw counter-clockwise about
  +z; orientations are unit quaternions (x, y, z, w) of a rotation about z.
- REP 105: frames ``map`` -> ``odom`` -> ``base_link``. The simulation localises perfectly, so
  ``map`` -> ``odom`` is the identity and ``odom`` -> ``base_link`` is the robot's pose.
- Stamps are simulation time (``builtin_interfaces/Time``: ``sec``, ``nanosec``), from t = 0.
- ``nav_msgs/OccupancyGrid``: ``data`` is int8, row-major starting at the cell of
  ``info.origin`` (the lower-left corner: row 0 is the bottom, as in groundnav's grids),
  0 free, 100 occupied, -1 unknown; ``info.resolution`` in m/cell.
- ``sensor_msgs/LaserScan`` (REP 117): ``inf`` where a beam has no return within range.

Field layouts follow the message definitions in ros2/common_interfaces (nav_msgs,
geometry_msgs, sensor_msgs, visualization_msgs) and ros2/geometry2 (tf2_msgs).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from groundnav.costmap import Costmap
from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist
from groundnav.grid import OccupancyGrid
from groundnav.sim.scan import ScanGeometry

Msg = dict[str, Any]

MAP_FRAME, ODOM_FRAME, BASE_FRAME = "map", "odom", "base_link"
#: ``nav_msgs/OccupancyGrid`` values: free, occupied, unknown.
FREE, OCCUPIED, UNKNOWN = 0, 100, -1
#: The occupancy (0..100) at or above which a cell reads back as occupied (map_server's 0.65).
OCCUPIED_THRESHOLD = 65


# --------------------------------------------------------------------------- basics
def stamp(t: float) -> Msg:
    """``builtin_interfaces/Time`` of sim time ``t`` (s >= 0), rounded to the nanosecond.

    >>> stamp(1.25), stamp(0.1)
    ({'sec': 1, 'nanosec': 250000000}, {'sec': 0, 'nanosec': 100000000})
    """
    if not (math.isfinite(t) and t >= 0):
        raise ConfigError(f"stamp time must be a finite number >= 0 s, got {t!r}")
    ns = int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def stamp_ns(st: Msg) -> int:
    """A stamp as integer nanoseconds (the bag's time line)."""
    return int(st["sec"]) * 1_000_000_000 + int(st["nanosec"])


def time_of(st: Msg) -> float:
    """A stamp as seconds."""
    return stamp_ns(st) * 1e-9


def header(t: float, frame_id: str) -> Msg:
    """``std_msgs/Header``."""
    return {"stamp": stamp(t), "frame_id": frame_id}


def quaternion_from_yaw(yaw: float) -> Msg:
    """``geometry_msgs/Quaternion`` of a rotation by ``yaw`` (rad) about +z.

    >>> q = quaternion_from_yaw(math.pi / 2)
    >>> round(q["z"], 6), round(q["w"], 6)
    (0.707107, 0.707107)
    """
    return {"x": 0.0, "y": 0.0, "z": math.sin(0.5 * yaw), "w": math.cos(0.5 * yaw)}


def yaw_from_quaternion(q: Msg) -> float:
    """The yaw (rad, in (-pi, pi]) of a quaternion: its rotation's heading about +z."""
    x, y, z, w = (float(q[k]) for k in ("x", "y", "z", "w"))
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def pose_msg(pose: Pose | tuple[float, float, float]) -> Msg:
    """``geometry_msgs/Pose`` of a planar pose (z = 0)."""
    x, y, yaw = (float(v) for v in (pose.as_array() if isinstance(pose, Pose) else pose))
    return {"position": {"x": x, "y": y, "z": 0.0}, "orientation": quaternion_from_yaw(yaw)}


def from_pose_msg(msg: Msg) -> Pose:
    """The planar pose of a ``geometry_msgs/Pose`` (z and roll/pitch ignored)."""
    p = msg["position"]
    return Pose(float(p["x"]), float(p["y"]), yaw_from_quaternion(msg["orientation"]))


def twist_msg(twist: Twist | tuple[float, float]) -> Msg:
    """``geometry_msgs/Twist`` of a unicycle command: linear.x = v (m/s), angular.z = omega."""
    v, w = (twist.v, twist.omega) if isinstance(twist, Twist) else twist
    return {"linear": {"x": float(v), "y": 0.0, "z": 0.0},
            "angular": {"x": 0.0, "y": 0.0, "z": float(w)}}


def from_twist_msg(msg: Msg) -> Twist:
    """The unicycle command of a ``geometry_msgs/Twist``."""
    return Twist(float(msg["linear"]["x"]), float(msg["angular"]["z"]))


# --------------------------------------------------------------------------- maps
def occupancy_grid_msg(grid: OccupancyGrid, t: float = 0.0, frame_id: str = MAP_FRAME) -> Msg:
    """``nav_msgs/OccupancyGrid`` of a grid: 100 occupied, 0 free, -1 where ``grid.unknown``.

    Examples
    --------
    >>> g = OccupancyGrid.from_ascii(["#..", "..#"])  # the first string is the top row
    >>> m = occupancy_grid_msg(g)
    >>> m["info"]["width"], m["info"]["height"], m["data"].tolist()
    (3, 2, [0, 0, 100, 100, 0, 0])
    """
    data = np.where(grid.occupied, OCCUPIED, FREE).astype(np.int8)
    if grid.unknown is not None:
        data[grid.unknown] = UNKNOWN
    rows, cols = grid.occupied.shape
    ox, oy = grid.origin
    return {
        "header": header(t, frame_id),
        "info": {
            "map_load_time": stamp(t),
            "resolution": float(grid.resolution),
            "width": int(cols),
            "height": int(rows),
            "origin": pose_msg((float(ox), float(oy), 0.0)),
        },
        "data": data.reshape(-1),
    }


def from_occupancy_grid_msg(msg: Msg, *, unknown_is_free: bool = False,
                            threshold: int = OCCUPIED_THRESHOLD) -> OccupancyGrid:
    """The grid of a ``nav_msgs/OccupancyGrid`` (values >= ``threshold`` are occupied).

    Unknown cells (-1) are kept as ``unknown`` and count as occupied unless
    ``unknown_is_free``, as groundnav's map loaders do. Raises ConfigError for a rotated origin
    or data of the wrong length.
    """
    info = msg["info"]
    w, h = int(info["width"]), int(info["height"])
    data = np.asarray(msg["data"]).astype(np.int16).reshape(-1)
    if w < 1 or h < 1 or data.size != w * h:
        raise ConfigError(f"OccupancyGrid data has {data.size} values for width {w} x height "
                          f"{h}; it must have width * height values")
    origin = from_pose_msg(info["origin"])
    if abs(origin.yaw) > 1e-9:
        raise ConfigError(f"OccupancyGrid info.origin yaw {origin.yaw!r} rad: only maps aligned "
                          "with their frame (yaw 0) are supported")
    cells = data.reshape(h, w)
    unknown = cells < 0
    occupied = (cells >= threshold) | (unknown & (not unknown_is_free))
    return OccupancyGrid.from_array(occupied, float(info["resolution"]), (origin.x, origin.y),
                                    unknown=unknown if unknown.any() else None)


def costmap_msg(costmap: Costmap, t: float = 0.0, frame_id: str = MAP_FRAME) -> Msg:
    """``nav_msgs/OccupancyGrid`` of a costmap, as Nav2's costmap publisher scales it.

    Costs map to occupancy values the way nav2_costmap_2d's ``Costmap2DPublisher`` translation
    table does: free 0 -> 0, 1..252 -> 1..98 linearly, inscribed 253 -> 99, lethal 254 -> 100,
    unknown 255 -> -1.

    At 2 m from the wall the cost is floor(252 exp(-3 * 1)) = 12, published as
    1 + 97 * 11 // 251 = 5:

    >>> g = OccupancyGrid.from_ascii(["....#"])
    >>> costmap_msg(Costmap(g, inscribed_radius=1.0, inflation_radius=3.0))["data"].tolist()
    [0, 0, 5, 99, 100]
    """
    table = np.empty(256, dtype=np.int8)
    table[0] = 0
    table[1:253] = 1 + (97 * (np.arange(1, 253) - 1)) // 251
    table[253], table[254], table[255] = 99, 100, -1
    msg = occupancy_grid_msg(costmap.grid, t, frame_id)
    msg["data"] = table[np.asarray(costmap.costs, dtype=np.uint8)].reshape(-1)
    return msg


# --------------------------------------------------------------------------- paths, odometry
def path_msg(points: np.ndarray, t: float = 0.0, frame_id: str = MAP_FRAME) -> Msg:
    """``nav_msgs/Path`` of (N, 2) points (each pose heads to the next point, the last one
    keeps the previous heading) or of (N, 3) poses (x, y, yaw)."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ConfigError(f"path points must be (N, 2) or (N, 3), got shape {pts.shape}")
    if pts.shape[1] == 2:
        yaw = np.zeros(len(pts))
        if len(pts) > 1:
            d = np.diff(pts, axis=0)
            yaw[:-1] = np.arctan2(d[:, 1], d[:, 0])
            yaw[-1] = yaw[-2]
        pts = np.column_stack([pts, yaw])
    hdr = header(t, frame_id)
    return {"header": hdr,
            "poses": [{"header": dict(hdr), "pose": pose_msg(p)} for p in pts]}


def from_path_msg(msg: Msg) -> np.ndarray:
    """The (N, 3) poses (x, y, yaw) of a ``nav_msgs/Path``."""
    poses = [from_pose_msg(p["pose"]).as_array() for p in msg["poses"]]
    return np.array(poses, dtype=float).reshape(-1, 3)


def odometry_msg(pose: Pose | tuple[float, float, float], twist: Twist | tuple[float, float],
                 t: float) -> Msg:
    """``nav_msgs/Odometry``: pose in ``odom``, twist in ``base_link`` (REP 105)."""
    zeros = np.zeros(36)
    return {"header": header(t, ODOM_FRAME), "child_frame_id": BASE_FRAME,
            "pose": {"pose": pose_msg(pose), "covariance": zeros.copy()},
            "twist": {"twist": twist_msg(twist), "covariance": zeros.copy()}}


def from_odometry_msg(msg: Msg) -> tuple[Pose, Twist, float]:
    """Pose, twist and time (s) of a ``nav_msgs/Odometry``."""
    return (from_pose_msg(msg["pose"]["pose"]), from_twist_msg(msg["twist"]["twist"]),
            time_of(msg["header"]["stamp"]))


# --------------------------------------------------------------------------- transforms
def transform_stamped(parent: str, child: str, pose: Pose | tuple[float, float, float],
                      t: float) -> Msg:
    """``geometry_msgs/TransformStamped``: ``child``'s pose in ``parent``."""
    p = pose_msg(pose)
    return {"header": header(t, parent), "child_frame_id": child,
            "transform": {"translation": p["position"], "rotation": p["orientation"]}}


def tf_msg(pose: Pose | tuple[float, float, float], t: float) -> Msg:
    """``tf2_msgs/TFMessage`` of the REP 105 chain: map -> odom (identity) -> base_link."""
    return {"transforms": [transform_stamped(MAP_FRAME, ODOM_FRAME, (0.0, 0.0, 0.0), t),
                           transform_stamped(ODOM_FRAME, BASE_FRAME, pose, t)]}


def from_tf_msg(msg: Msg) -> dict[tuple[str, str], Pose]:
    """Each transform of a ``tf2_msgs/TFMessage`` as ``{(parent, child): pose}``."""
    out = {}
    for tr in msg["transforms"]:
        tf = tr["transform"]
        out[(tr["header"]["frame_id"], tr["child_frame_id"])] = from_pose_msg(
            {"position": tf["translation"], "orientation": tf["rotation"]})
    return out


def base_pose_in_map(msg: Msg) -> Pose:
    """``base_link``'s pose in ``map``, composing the chain of a TFMessage from tf_msg."""
    chain = from_tf_msg(msg)
    a, b = chain[(MAP_FRAME, ODOM_FRAME)], chain[(ODOM_FRAME, BASE_FRAME)]
    c, s = math.cos(a.yaw), math.sin(a.yaw)
    return Pose(a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y,
                math.atan2(math.sin(a.yaw + b.yaw), math.cos(a.yaw + b.yaw)))


# --------------------------------------------------------------------------- scans, markers
def laser_scan_msg(geometry: ScanGeometry, ranges: np.ndarray, t: float,
                   scan_time: float = 0.0, frame_id: str = BASE_FRAME) -> Msg:
    """``sensor_msgs/LaserScan`` of one scan (all beams at once: ``time_increment`` 0)."""
    r = np.asarray(ranges, dtype=np.float32).reshape(-1)
    if r.size != geometry.beams:
        raise ConfigError(f"scan has {r.size} ranges for {geometry.beams} beams")
    return {"header": header(t, frame_id),
            "angle_min": geometry.angle_min, "angle_max": geometry.angle_max,
            "angle_increment": geometry.angle_increment, "time_increment": 0.0,
            "scan_time": float(scan_time), "range_min": geometry.range_min,
            "range_max": geometry.range_max, "ranges": r,
            "intensities": np.zeros(0, dtype=np.float32)}


def from_laser_scan_msg(msg: Msg) -> tuple[ScanGeometry, np.ndarray]:
    """Beam layout and ranges (m) of a ``sensor_msgs/LaserScan``."""
    r = np.asarray(msg["ranges"], dtype=float).reshape(-1)
    geometry = ScanGeometry(len(r), float(msg["angle_min"]), float(msg["angle_increment"]),
                            float(msg["range_max"]), float(msg["range_min"]))
    return geometry, r


def line_strip_marker(points: np.ndarray, t: float, marker_id: int, rgba: tuple, *,
                      ns: str = "candidates", width: float = 0.02,
                      frame_id: str = MAP_FRAME) -> Msg:
    """``visualization_msgs/Marker``: a LINE_STRIP (type 4) through (T, 2+) points."""
    pts = np.asarray(points, dtype=float).reshape(len(points), -1)
    r, g, b, a = (float(c) for c in rgba)
    return {"header": header(t, frame_id), "ns": ns, "id": int(marker_id), "type": 4,
            "action": 0, "pose": pose_msg((0.0, 0.0, 0.0)),
            "scale": {"x": float(width), "y": 0.0, "z": 0.0},
            "color": {"r": r, "g": g, "b": b, "a": a},
            "points": [{"x": float(p[0]), "y": float(p[1]), "z": 0.0} for p in pts]}


def candidates_msg(trajectories: np.ndarray, cost: np.ndarray, t: float,
                   lifetime: float = 0.0) -> Msg:
    """``visualization_msgs/MarkerArray`` of sampled trajectories (K, T, 3), coloured by total
    cost from green (cheapest) to red (dearest); inadmissible (``inf``) ones grey."""
    cost = np.asarray(cost, dtype=float)
    fin = np.isfinite(cost)
    lo, hi = (cost[fin].min(), cost[fin].max()) if fin.any() else (0.0, 1.0)
    span = hi - lo if hi > lo else 1.0
    markers = []
    for k, traj in enumerate(np.asarray(trajectories, dtype=float)):
        if fin[k]:
            u = (cost[k] - lo) / span
            rgba = (u, 1.0 - u, 0.0, 0.8)
        else:
            rgba = (0.5, 0.5, 0.5, 0.3)
        m = line_strip_marker(traj[:, :2], t, k, rgba)
        m["lifetime"] = stamp(lifetime)
        markers.append(m)
    return {"markers": markers}
