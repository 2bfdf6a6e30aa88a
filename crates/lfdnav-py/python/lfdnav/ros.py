"""An episode as a ROS 2 bag (``pip install 'lfdnav[ros]'``): :func:`write_bag` writes the
readings, the odometry and the velocity commands of a run with `rosbags`, in the standard
rosbag2 layout (a folder with ``metadata.yaml`` and an sqlite3 or mcap file), so that
``ros2 bag play`` replays it and ``ros2 bag info`` reads it. :func:`navigator_episode` makes such
a run without ROS: :class:`lfdnav.Navigator` on a simulator route, in metres. `rosbags` is
imported only when a bag is written.

The messages are standard types only:

* the readings as ``sensor_msgs/msg/LaserScan`` of 8 rays, ``d1`` along the heading and then
  every 45° to the left (``angle_min`` 0, ``angle_increment`` π/4): the ring the ``lfdnav-ros``
  node samples at its default ``--sonar-bearings``, so the node can drive from a replayed bag;
* the pose as ``nav_msgs/msg/Odometry`` (frame ``map``, child ``base_link``);
* the command as ``geometry_msgs/msg/Twist`` (``linear.x``, ``angular.z``).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Dict, Iterable, Mapping, Optional, Sequence, Tuple

#: The ring's bearings in a written scan: ``d1`` along the heading, then every 45° to the left.
SCAN_INCREMENT = math.pi / 4

#: The storages ``ros2 bag`` reads out of the box.
STORAGES = ("sqlite3", "mcap")


def _rosbags():
    """rosbags' writer, its storage plugins and a ROS 2 type store, or an ``ImportError`` saying
    what to install."""
    try:
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError as e:
        raise ImportError(f"lfdnav.ros needs rosbags: pip install 'lfdnav[ros]' ({e})") from e
    return Writer, StoragePlugin, get_typestore(Stores.ROS2_JAZZY)


def _check_tick(i: int, tick: Mapping[str, Any]) -> Tuple[float, Any, Any, Any]:
    """``(t, readings, pose, cmd)`` of tick ``i``, each checked; a ``ValueError`` naming the tick
    and the key otherwise."""
    def numbers(key: str, n: int):
        v = tick.get(key)
        if v is None:
            return None
        vals = [float(x) for x in v]
        if len(vals) != n or not all(math.isfinite(x) or (key == "readings" and x == math.inf) for x in vals):
            raise ValueError(f"ticks[{i}].{key}: expected {n} finite numbers, got {v!r}")
        return vals
    if "t" not in tick:
        raise ValueError(f"ticks[{i}]: no 't' (seconds)")
    t = float(tick["t"])
    if not (math.isfinite(t) and t >= 0):
        raise ValueError(f"ticks[{i}].t: {tick['t']!r} is not a time in seconds (≥ 0)")
    readings = numbers("readings", 8)
    if readings is not None and any(r < 0 for r in readings):
        raise ValueError(f"ticks[{i}].readings: a distance is negative: {readings}")
    return t, readings, numbers("pose", 3), numbers("cmd", 2)


def write_bag(path: Any, ticks: Iterable[Mapping[str, Any]], *, storage: str = "sqlite3",
              scan_topic: str = "/scan", odom_topic: str = "/odom", cmd_vel_topic: str = "/cmd_vel",
              range_max: float = 3.5, start_ns: int = 0) -> Dict[str, int]:
    """Writes a run as a ROS 2 bag at ``path`` (a new folder) and returns the message count per
    topic.

    ``ticks``: one mapping per control tick with ``t`` (seconds from the run's start) and any of
    ``readings`` (the 8 readings in metres, ``d1..d8``; ``inf`` for no echo), ``pose``
    (``(x, y, yaw)`` in the map frame, metres and radians) and ``cmd`` (``(linear, angular)``,
    m/s and rad/s) — each written as one message stamped ``start_ns + t``. ``storage``:
    ``"sqlite3"`` (the rosbag2 default) or ``"mcap"``. ``range_max``: the scan's ``range_max``
    (TurtleBot3's LDS: 3.5 m)."""
    if storage not in STORAGES:
        raise ValueError(f"storage must be one of {', '.join(STORAGES)}, not {storage!r}")
    if not (math.isfinite(range_max) and range_max > 0):
        raise ValueError(f"range_max: {range_max!r} is not a positive distance")
    rows = [_check_tick(i, tick) for i, tick in enumerate(ticks)]
    Writer, StoragePlugin, store = _rosbags()
    types = store.types
    Time, Header = types["builtin_interfaces/msg/Time"], types["std_msgs/msg/Header"]
    Vector3, Twist = types["geometry_msgs/msg/Vector3"], types["geometry_msgs/msg/Twist"]
    Point, Quaternion = types["geometry_msgs/msg/Point"], types["geometry_msgs/msg/Quaternion"]
    Pose, PoseCov = types["geometry_msgs/msg/Pose"], types["geometry_msgs/msg/PoseWithCovariance"]
    TwistCov, Odometry = types["geometry_msgs/msg/TwistWithCovariance"], types["nav_msgs/msg/Odometry"]
    LaserScan = types["sensor_msgs/msg/LaserScan"]
    import numpy as np

    plugin = StoragePlugin.SQLITE3 if storage == "sqlite3" else StoragePlugin.MCAP
    counts = {scan_topic: 0, odom_topic: 0, cmd_vel_topic: 0}
    with Writer(Path(path), version=8, storage_plugin=plugin) as writer:
        conns = {
            scan_topic: writer.add_connection(scan_topic, LaserScan.__msgtype__, typestore=store),
            odom_topic: writer.add_connection(odom_topic, Odometry.__msgtype__, typestore=store),
            cmd_vel_topic: writer.add_connection(cmd_vel_topic, Twist.__msgtype__, typestore=store),
        }

        def put(topic: str, ns: int, msg: Any) -> None:
            writer.write(conns[topic], ns, store.serialize_cdr(msg, msg.__msgtype__))
            counts[topic] += 1

        for t, readings, pose, cmd in rows:
            ns = int(start_ns) + int(round(t * 1e9))
            stamp = Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
            if readings is not None:
                put(scan_topic, ns, LaserScan(
                    header=Header(stamp=stamp, frame_id="base_link"), angle_min=0.0,
                    angle_max=7 * SCAN_INCREMENT, angle_increment=SCAN_INCREMENT, time_increment=0.0,
                    scan_time=0.0, range_min=0.0, range_max=float(range_max),
                    ranges=np.array(readings, dtype=np.float32), intensities=np.array([], dtype=np.float32)))
            if pose is not None:
                x, y, yaw = pose
                orientation = Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))
                still = Twist(linear=Vector3(x=0.0, y=0.0, z=0.0), angular=Vector3(x=0.0, y=0.0, z=0.0))
                put(odom_topic, ns, Odometry(
                    header=Header(stamp=stamp, frame_id="map"), child_frame_id="base_link",
                    pose=PoseCov(pose=Pose(position=Point(x=x, y=y, z=0.0), orientation=orientation),
                                 covariance=np.zeros(36)),
                    twist=TwistCov(twist=still, covariance=np.zeros(36))))
            if cmd is not None:
                put(cmd_vel_topic, ns, Twist(linear=Vector3(x=cmd[0], y=0.0, z=0.0),
                                             angular=Vector3(x=0.0, y=0.0, z=cmd[1])))
    return counts


def navigator_episode(navigator: Any, route: int, *, resolution: float = 0.05, step_time: float = 1.0,
                      maps: Any = None, sonar_range: Optional[float] = None) -> Dict[str, Any]:
    """A run of ``navigator`` (an :class:`lfdnav.Navigator` made with this ``resolution`` and the
    map's size) on ``route`` of ``maps`` (default: the validation set) in the simulator, as the
    ticks :func:`write_bag` takes: one tick per step, ``step_time`` seconds apart, with the
    readings in metres, the pose in the map frame and the command that moves the robot to the
    next pose in ``step_time`` (the turn and the drive as one twist). Returns ``{"ticks",
    "outcome", "steps"}``."""
    from .env import NavEnv

    env = NavEnv(maps, sonar_range=sonar_range) if sonar_range is not None else NavEnv(maps)
    obs, info = env.reset(seed=0, options={"route": int(route)})
    height = env.mapset.map(info["map"]).shape[0]

    def metres(pose: Sequence[int]) -> Tuple[float, float, float]:
        x, y, h = pose
        return ((x + 0.5) * resolution, (height - y - 0.5) * resolution, h * math.pi / 4)

    navigator.reset(tuple(info["pose"]), tuple(info["goal"]))
    ticks, t, outcome = [], 0.0, None
    while outcome is None:
        pose, readings = tuple(info["pose"]), [float(d) for d in obs[:8]]
        action = navigator.act(readings, pose)
        obs, _, terminated, truncated, info = env.step(action)
        (x0, y0, yaw0), (x1, y1, yaw1) = metres(pose), metres(info["pose"])
        turn = math.remainder(yaw1 - yaw0, 2 * math.pi)
        ticks.append({"t": t, "readings": [d * resolution for d in readings], "pose": (x0, y0, yaw0),
                      "cmd": (math.hypot(x1 - x0, y1 - y0) / step_time, turn / step_time)})
        t += step_time
        if terminated or truncated:
            outcome = info["outcome"] or "truncated"
    ticks.append({"t": t, "readings": [float(d) * resolution for d in obs[:8]], "pose": metres(info["pose"]),
                  "cmd": (0.0, 0.0)})
    return {"ticks": ticks, "outcome": outcome, "steps": len(ticks) - 1}
