"""rosbag2 (MCAP) export of a run, with the ``rosbags`` library (optional extra ``ros``).

:func:`write_bag` turns a :class:`~groundnav.sim.trace.Trace` into the topics a ROS navigation
stack publishes (names as Nav2's defaults), stamped with simulation time:

==================  =================================  ==========================================
topic               type                               messages
==================  =================================  ==========================================
/map                nav_msgs/msg/OccupancyGrid         one, at t = 0 (runs with a grid map)
/global_costmap     nav_msgs/msg/OccupancyGrid         one, when a costmap is given
/plan               nav_msgs/msg/Path                  the initial plan and every replan
/cmd_vel            geometry_msgs/msg/Twist            one per step: the command chosen
/odom               nav_msgs/msg/Odometry              one per step: the state it started from
/tf                 tf2_msgs/msg/TFMessage             one per step: map -> odom -> base_link
/scan               sensor_msgs/msg/LaserScan          one per step (when the run recorded scans)
/local_plan         nav_msgs/msg/Path                  one per step: the chosen trajectory
/candidates         visualization_msgs/msg/MarkerArray one per step (when samples were recorded)
==================  =================================  ==========================================

Step k is stamped ``k * dt``: the robot was at ``poses[k]`` moving with ``twists[k]``, sensed
``scans[k]``, chose ``predicted[k]`` and commanded ``twists[k + 1]``. The file is a single
``.mcap`` file (Foxglove opens it; ``rosbags.rosbag2.Reader`` reads it back). The message
definitions are those of ROS 2 Humble in rosbags' type store (rosbags docs: "Serialization",
"Rosbag2 writer").
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path as FsPath
from typing import Any

import numpy as np

from groundnav.costmap import Costmap
from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid
from groundnav.ros import messages as m
from groundnav.sim.trace import Trace

#: Every topic the bag may hold and its message type.
TOPICS: dict[str, str] = {
    "/map": "nav_msgs/msg/OccupancyGrid",
    "/global_costmap": "nav_msgs/msg/OccupancyGrid",
    "/plan": "nav_msgs/msg/Path",
    "/cmd_vel": "geometry_msgs/msg/Twist",
    "/odom": "nav_msgs/msg/Odometry",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/scan": "sensor_msgs/msg/LaserScan",
    "/local_plan": "nav_msgs/msg/Path",
    "/candidates": "visualization_msgs/msg/MarkerArray",
}

MISSING_EXTRA = "writing a ROS bag needs the optional extra ros: pip install 'groundnav[ros]'"


def require_rosbags() -> Any:
    """The rosbags type store (ROS 2 Humble); ConfigError naming the extra when missing."""
    try:
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise ConfigError(MISSING_EXTRA) from None
    return get_typestore(Stores.ROS2_HUMBLE)


def bag_messages(trace: Trace, costmap: Costmap | None = None) -> list[tuple[str, int, dict]]:
    """The (topic, time in ns, message dict) of every message the bag of ``trace`` holds."""
    out: list[tuple[str, int, dict]] = []

    def add(topic: str, t: float, msg: dict) -> None:
        out.append((topic, m.stamp_ns(m.stamp(t)), msg))

    if isinstance(trace.grid, OccupancyGrid):
        add("/map", 0.0, m.occupancy_grid_msg(trace.grid))
    if costmap is not None:
        add("/global_costmap", 0.0, m.costmap_msg(costmap))
    for step, pts in trace.global_paths:
        add("/plan", step * trace.dt, m.path_msg(pts, step * trace.dt))
    samples = trace.samples if len(trace.samples) == trace.steps else None
    for k in range(trace.steps):
        t = k * trace.dt
        add("/cmd_vel", t, m.twist_msg(tuple(trace.twists[k + 1])))
        add("/odom", t, m.odometry_msg(tuple(trace.poses[k]), tuple(trace.twists[k]), t))
        add("/tf", t, m.tf_msg(tuple(trace.poses[k]), t))
        if trace.scan_geometry is not None and k < len(trace.scans):
            add("/scan", t, m.laser_scan_msg(trace.scan_geometry, trace.scans[k], t, trace.dt))
        if k < len(trace.predicted):
            add("/local_plan", t, m.path_msg(np.asarray(trace.predicted[k]), t, m.ODOM_FRAME))
        if samples is not None and samples[k] is not None:
            traj, cost = samples[k]
            add("/candidates", t, m.candidates_msg(traj, cost, t, trace.dt))
    return out


def write_bag(trace: Trace, path: str | FsPath, costmap: Costmap | None = None) -> FsPath:
    """Write ``trace`` as a single-file rosbag2 MCAP bag at ``path`` (see the module docstring).

    An existing file at ``path`` is replaced. Raises ConfigError when rosbags is missing.
    """
    store = require_rosbags()
    from rosbags.rosbag2 import StoragePlugin, Writer

    target = FsPath(path)
    msgs = bag_messages(trace, costmap)
    tmp = FsPath(tempfile.mkdtemp(prefix=".bag-", dir=target.parent))
    try:
        folder = tmp / target.stem
        writer = Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.open()
        conns = {}
        for topic in dict.fromkeys(t for t, _, _ in msgs):
            conns[topic] = writer.add_connection(topic, TOPICS[topic], typestore=store)
        for topic, ns, msg in sorted(msgs, key=lambda x: x[1]):
            kind = TOPICS[topic]
            writer.write(conns[topic], ns, store.serialize_cdr(build(store, kind, msg), kind))
        writer.close()
        (folder / f"{folder.name}.mcap").replace(target)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return target


# --------------------------------------------------------------------------- dicts <-> rosbags
_NUMPY = {"bool": np.bool_, "int8": np.int8, "uint8": np.uint8, "int16": np.int16,
          "uint16": np.uint16, "int32": np.int32, "uint32": np.uint32, "int64": np.int64,
          "uint64": np.uint64, "float32": np.float32, "float64": np.float64,
          "byte": np.uint8, "char": np.uint8, "octet": np.uint8}


def build(store: Any, msgtype: str, data: dict) -> Any:
    """A rosbags message object of ``msgtype`` from a dict (missing fields get ROS defaults).

    Walks the type store's field definitions (``Typestore.fielddefs``): nested messages from
    nested dicts, sequences of messages from lists, numeric arrays from numpy arrays.
    """
    _, fields = store.fielddefs[msgtype]
    kwargs = {}
    for name, (node, desc) in fields:
        value = data.get(name) if isinstance(data, dict) else None
        kwargs[name] = _value(store, node, desc, value)
    return store.types[msgtype](**kwargs)


def _value(store: Any, node: int, desc: Any, value: Any) -> Any:
    node = int(node)
    if node == 1:  # a base type
        kind = desc[0]
        if kind == "string":
            return "" if value is None else str(value)
        if kind == "bool":
            return bool(value) if value is not None else False
        return _NUMPY[kind](0 if value is None else value).item()
    if node == 2:  # a nested message
        return build(store, desc, value or {})
    (sub_node, sub_desc), size = desc  # 3: a fixed array, 4: a sequence
    n = size if node == 3 else (0 if value is None else len(value))
    if int(sub_node) == 1 and sub_desc[0] != "string":
        arr = np.zeros(n, dtype=_NUMPY[sub_desc[0]]) if value is None else np.asarray(
            value, dtype=_NUMPY[sub_desc[0]])
        return arr.reshape(-1)
    items = list(value) if value is not None else [None] * n
    return [_value(store, int(sub_node), sub_desc, v) for v in items]


def to_dict(msg: Any) -> Any:
    """A rosbags message object as nested dicts (the inverse of :func:`build`)."""
    if hasattr(msg, "__dataclass_fields__"):
        return {k: to_dict(getattr(msg, k)) for k in msg.__dataclass_fields__
                if k != "__msgtype__"}
    if isinstance(msg, list):
        return [to_dict(v) for v in msg]
    return msg


def read_bag(path: str | FsPath) -> dict[str, list[tuple[int, dict]]]:
    """Every message of a bag, per topic: ``{topic: [(time ns, message dict), ...]}``."""
    store = require_rosbags()
    from rosbags.rosbag2 import Reader

    out: dict[str, list[tuple[int, dict]]] = {}
    with Reader(FsPath(path)) as reader:
        for conn, ns, raw in reader.messages():
            msg = store.deserialize_cdr(raw, conn.msgtype)
            out.setdefault(conn.topic, []).append((ns, to_dict(msg)))
    return out
