"""lfdnav.ros.write_bag: a navigator's episode as a ROS 2 bag (rosbag2: metadata.yaml and an
sqlite3 or mcap file, standard message types), read back with rosbags' own reader."""
import math

import numpy as np
import pytest

import lfdnav

pytest.importorskip("rosbags", reason="lfdnav.ros needs rosbags: pip install 'lfdnav[ros]'")
from rosbags.rosbag2 import Reader  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

from lfdnav import ros  # noqa: E402


@pytest.fixture(scope="module")
def episode(model_file):
    """The small forest's run on validation route 0, in metres (0.05 m cells)."""
    return ros.navigator_episode(lfdnav.Navigator(str(model_file)), 0, step_time=0.5)


def read(path):
    """Every message of the bag at ``path``: ``{topic: [(ns, msg), ...]}``, and its topics' types."""
    store = get_typestore(Stores.ROS2_JAZZY)
    out = {}
    with Reader(path) as reader:
        types = {t: info.msgtype for t, info in reader.topics.items()}
        for conn, ns, raw in reader.messages():
            out.setdefault(conn.topic, []).append((ns, store.deserialize_cdr(raw, conn.msgtype)))
    return out, types


@pytest.mark.parametrize("storage, suffix", [("sqlite3", ".db3"), ("mcap", ".mcap")])
def test_an_episode_is_written_and_read_back_message_for_message(episode, tmp_path, storage, suffix):
    ticks = episode["ticks"]
    assert episode["outcome"] == "success" and episode["steps"] == len(ticks) - 1
    counts = ros.write_bag(tmp_path / "run", ticks, storage=storage, start_ns=10**18)
    assert counts == {"/scan": len(ticks), "/odom": len(ticks), "/cmd_vel": len(ticks)}
    meta = (tmp_path / "run" / "metadata.yaml").read_text()
    assert f"storage_identifier: {storage}" in meta
    assert [p.suffix for p in (tmp_path / "run").iterdir() if p.name != "metadata.yaml"] == [suffix]
    msgs, types = read(tmp_path / "run")
    assert types == {"/scan": "sensor_msgs/msg/LaserScan", "/odom": "nav_msgs/msg/Odometry",
                     "/cmd_vel": "geometry_msgs/msg/Twist"}
    assert {t: len(m) for t, m in msgs.items()} == counts
    for tick, (ns, s), (_, o), (_, c) in zip(ticks, msgs["/scan"], msgs["/odom"], msgs["/cmd_vel"]):
        assert ns == 10**18 + round(tick["t"] * 1e9)
        assert (s.header.stamp.sec, s.header.stamp.nanosec) == divmod(ns, 10**9)
        assert s.angle_min == 0.0 and s.angle_increment == pytest.approx(math.pi / 4) and len(s.ranges) == 8
        np.testing.assert_allclose(s.ranges, tick["readings"], rtol=1e-6)
        p = o.pose.pose
        yaw = 2 * math.atan2(p.orientation.z, p.orientation.w)
        assert (p.position.x, p.position.y) == pytest.approx(tick["pose"][:2])
        assert math.remainder(yaw - tick["pose"][2], 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
        assert (c.linear.x, c.angular.z) == pytest.approx(tick["cmd"])
    # The run's last tick is the goal, standing still; a step is a cell (or a diagonal) per step time.
    assert (msgs["/cmd_vel"][-1][1].linear.x, msgs["/cmd_vel"][-1][1].angular.z) == (0.0, 0.0)
    speeds = {round(c.linear.x, 6) for _, c in msgs["/cmd_vel"][:-1]}
    assert speeds <= {round(0.05 / 0.5, 6), round(0.05 * math.sqrt(2) / 0.5, 6)}, speeds


def test_a_tick_may_carry_only_some_of_the_messages(tmp_path):
    ticks = [{"t": 0.0, "pose": (1.0, 2.0, 0.5)}, {"t": 0.1, "cmd": (0.2, -0.1)},
             {"t": 0.2, "readings": [0.1, 0.2, 0.3, 0.4, 0.5, math.inf, 0.5, 0.5]}]
    assert ros.write_bag(tmp_path / "b", ticks) == {"/scan": 1, "/odom": 1, "/cmd_vel": 1}
    msgs, _ = read(tmp_path / "b")
    assert msgs["/scan"][0][1].ranges[5] == math.inf


@pytest.mark.parametrize("ticks, message", [
    ([{"pose": (0, 0, 0)}], r"^ticks\[0\]: no 't'"),
    ([{"t": -1.0}], r"^ticks\[0\]\.t: -1.0 is not a time"),
    ([{"t": 0.0}, {"t": 1.0, "readings": [0.1] * 7}], r"^ticks\[1\]\.readings: expected 8 finite numbers"),
    ([{"t": 0.0, "readings": [0.1] * 7 + [-0.2]}], r"^ticks\[0\]\.readings: a distance is negative"),
    ([{"t": 0.0, "pose": (0.0, float("nan"), 0.0)}], r"^ticks\[0\]\.pose: expected 3 finite numbers"),
    ([{"t": 0.0, "cmd": (0.1,)}], r"^ticks\[0\]\.cmd: expected 2 finite numbers"),
])
def test_bad_ticks_are_value_errors_naming_the_tick(tmp_path, ticks, message):
    with pytest.raises(ValueError, match=message):
        ros.write_bag(tmp_path / "b", ticks)
    assert not (tmp_path / "b").exists(), "nothing written"


def test_bad_options_are_refused(tmp_path):
    with pytest.raises(ValueError, match="^storage must be one of sqlite3, mcap"):
        ros.write_bag(tmp_path / "b", [], storage="zip")
    with pytest.raises(ValueError, match="^range_max: "):
        ros.write_bag(tmp_path / "b", [], range_max=0.0)
    ros.write_bag(tmp_path / "b", [{"t": 0.0, "cmd": (0.0, 0.0)}])
    with pytest.raises(Exception, match="exists already"):
        ros.write_bag(tmp_path / "b", [{"t": 0.0, "cmd": (0.0, 0.0)}])
