"""The ROS 2 node (`lfdnav-ros`) against a robot played over Cyclone DDS: the simulator gives
the readings (a LaserScan on rt/scan), a differential drive integrates the node's rt/cmd_vel,
odometry goes back on rt/odom, and the node must bring the robot to the goal of shipped
validation routes — the same steps the in-process navigator takes on them. Then the faults a
robot meets over the wire: readings that stop, a malformed message. Discovery on the loopback
interface only: unicast to 127.0.0.1 from both sides (no multicast on `lo` here)."""
import math
import os
import pathlib
import random
import signal
import subprocess
import time
from dataclasses import dataclass

import pytest

import lfdnav

cyclonedds = pytest.importorskip("cyclonedds", reason="the ROS 2 node test needs cyclonedds: pip install 'lfdnav[ros]'")

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.idl import IdlStruct  # noqa: E402
from cyclonedds.idl.types import array, float32, float64, int32, sequence, uint32  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[3]
CELL = 0.05  # metres per cell of the robot's map
#: The robot's speed limits in this test (faster than a TurtleBot3, to keep the test short).
MAX_LINEAR, MAX_ANGULAR = 0.6, 8.0


# --- The ROS 2 messages, as ROS 2 names them on DDS (package::msg::dds_::Type_).

@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64
    y: float64
    z: float64


@dataclass
class Twist(IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vector3
    angular: Vector3


@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64
    y: float64
    z: float64


@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64
    y: float64
    z: float64
    w: float64


@dataclass
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point
    orientation: Quaternion


@dataclass
class PoseStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    header: Header
    pose: Pose


@dataclass
class PoseWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::PoseWithCovariance_"):
    pose: Pose
    covariance: array[float64, 36]


@dataclass
class TwistWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::TwistWithCovariance_"):
    twist: Twist
    covariance: array[float64, 36]


@dataclass
class Odometry(IdlStruct, typename="nav_msgs::msg::dds_::Odometry_"):
    header: Header
    child_frame_id: str
    pose: PoseWithCovariance
    twist: TwistWithCovariance


@dataclass
class LaserScan(IdlStruct, typename="sensor_msgs::msg::dds_::LaserScan_"):
    header: Header
    angle_min: float32
    angle_max: float32
    angle_increment: float32
    time_increment: float32
    scan_time: float32
    range_min: float32
    range_max: float32
    ranges: sequence[float32]
    intensities: sequence[float32]


@dataclass
class BrokenScan(IdlStruct, typename="sensor_msgs::msg::dds_::LaserScan_"):
    """A LaserScan cut short after its header: what a node cannot decode."""
    header: Header


def _stamp(t: float) -> Header:
    return Header(stamp=Time(sec=int(t), nanosec=int((t % 1) * 1e9)), frame_id="map")


def _zero_cov():
    return [0.0] * 36


def odometry(t: float, x: float, y: float, yaw: float) -> Odometry:
    orientation = Quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    return Odometry(_stamp(t), "base_link", PoseWithCovariance(Pose(Point(x, y, 0.0), orientation), _zero_cov()),
                    TwistWithCovariance(Twist(Vector3(0, 0, 0), Vector3(0, 0, 0)), _zero_cov()))


def scan(t: float, readings_m) -> LaserScan:
    """A 360-ray scan (1° apart from the heading, counter-clockwise) whose ray at bearing b reads
    the sonar whose 45° sector holds b: what the node samples at its eight bearings."""
    ranges = [float(readings_m[int(((i + 22.5) // 45) % 8)]) for i in range(360)]
    inc = math.radians(1.0)
    return LaserScan(_stamp(t), 0.0, 359 * inc, inc, 0.0, 0.05, 0.12, 3.5, ranges, [])


# --- The robot's world: the simulator on a validation route.

def cell_centre(height: int, x: int, y: int):
    return (x + 0.5) * CELL, (height - y - 0.5) * CELL


def after(pose, action):
    """The pose an action leads to (the grid's rule: turn by the action's offset, step one cell)."""
    offsets = {0: 0, 1: -1, 2: -2, 3: 2, 4: 1, 5: 3, 6: -3, 7: 4}
    heading = (pose[2] + offsets[action]) % 8
    dx = [1, 1, 0, -1, -1, -1, 0, 1][heading]
    dy = [0, -1, -1, -1, 0, 1, 1, 1][heading]
    return (pose[0] + dx, pose[1] + dy, heading)


def reference_run(model_path, route):
    """The in-process navigator on ``route`` (readings straight from the simulator): its poses and
    outcome, what the node must reproduce."""
    env = lfdnav.NavEnv()
    obs, info = env.reset(seed=0, options={"route": route})
    nav = lfdnav.Navigator(str(model_path))
    nav.reset(tuple(info["pose"]), tuple(info["goal"]))
    poses = [tuple(info["pose"])]
    while True:
        obs, _, terminated, truncated, info = env.step(nav.act([float(d) for d in obs[:8]], poses[-1]))
        poses.append(tuple(info["pose"]))
        if terminated or truncated:
            return poses, info["outcome"]


def node_binary() -> pathlib.Path:
    return pathlib.Path(os.environ.get("LFDNAV_ROS_BIN") or REPO / "target" / "release" / "lfdnav-ros")


CYCLONE_LOOPBACK = """<CycloneDDS><Domain id="any"><General>
<Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces><AllowMulticast>false</AllowMulticast>
</General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
<Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>"""


class Robot:
    """The robot over DDS: publishes rt/scan and rt/odom, integrates rt/cmd_vel."""

    def __init__(self, domain: int):
        self.dp = DomainParticipant(domain)
        best_effort = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(5))
        reliable = Qos(Policy.Reliability.Reliable(duration(milliseconds=200)), Policy.History.KeepLast(1))
        self.scan_w = DataWriter(self.dp, Topic(self.dp, "rt/scan", LaserScan), best_effort)
        self.odom_w = DataWriter(self.dp, Topic(self.dp, "rt/odom", Odometry), best_effort)
        self.goal_w = DataWriter(self.dp, Topic(self.dp, "rt/goal_pose", PoseStamped), reliable)
        self.cmd_r = DataReader(self.dp, Topic(self.dp, "rt/cmd_vel", Twist), reliable)
        self.twist = (0.0, 0.0)
        self.twists = 0

    def read_cmd(self):
        for s in self.cmd_r.take(N=100):
            self.twist = (s.linear.x, s.angular.z)
            self.twists += 1
        return self.twist

    def send_goal(self, t, x, y):
        self.goal_w.write(PoseStamped(_stamp(t), Pose(Point(x, y, 0.0), Quaternion(0.0, 0.0, 0.0, 1.0))))


class Node:
    """The node process, its log in a file; stopped (SIGTERM, then SIGKILL) on close."""

    def __init__(self, args, env, log_path):
        self.log_path = log_path
        self.log = open(log_path, "w")
        self.proc = subprocess.Popen(args, env=env, stdout=self.log, stderr=subprocess.STDOUT)

    def text(self) -> str:
        if not self.log.closed:
            self.log.flush()
        return pathlib.Path(self.log_path).read_text()

    def close(self) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        self.log.close()
        return self.proc.returncode


def wait_for(robot, condition, seconds, publish=None):
    """Polls ``robot``'s commands (publishing ``publish()`` each round) until ``condition()`` holds;
    False after ``seconds``."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        robot.read_cmd()
        if publish:
            publish()
        if condition():
            return True
        time.sleep(0.01)
    return False


class Trip:
    """One validation route driven by the node: the simulator in lock-step with the robot's grid
    pose (each time the robot reaches the cell and heading an action leads to, the simulator
    takes that action and gives the readings there)."""

    def __init__(self, robot, route):
        self.robot = robot
        self.env = lfdnav.NavEnv()
        obs, info = self.env.reset(seed=0, options={"route": route})
        self.height = self.env.mapset.map(info["map"]).shape[0]
        self.sim_pose = tuple(info["pose"])
        self.poses = [self.sim_pose]
        self.readings = [float(d) * CELL for d in obs[:8]]
        self.x, self.y = cell_centre(self.height, *self.sim_pose[:2])
        self.yaw = self.sim_pose[2] * math.pi / 4
        self.goal = cell_centre(self.height, *info["goal"])
        self.outcome = None
        self.ticks = []  # (t, readings, pose, cmd): the run, for a bag
        self.t0 = self.last = time.monotonic()
        self.scans = True

    def step(self):
        """One round: the node's command integrated, the simulator moved along, readings and
        odometry published."""
        now = time.monotonic()
        # The robot moves at most 20 ms of its command per round: a round that comes late (this
        # process starved of CPU, as when the suite runs on several workers) slows the robot's
        # clock, and cannot carry it past a cell or a heading in one jump.
        dt, self.last = min(now - self.last, 0.02), now
        v, w = self.robot.read_cmd()
        self.yaw += w * dt
        self.x += v * math.cos(self.yaw) * dt
        self.y += v * math.sin(self.yaw) * dt
        # The robot's grid pose: its cell and the heading nearest its yaw (a diagonal drive
        # grazes the cells beside its corner, with a diagonal heading no action leads to).
        grid = (math.floor(self.x / CELL), self.height - 1 - math.floor(self.y / CELL),
                round(self.yaw / (math.pi / 4)) % 8)
        if self.outcome is None and grid[:2] != self.sim_pose[:2]:
            for a in range(8):
                if after(self.sim_pose, a) == grid:
                    obs, _, terminated, truncated, info = self.env.step(a)
                    self.sim_pose = tuple(info["pose"])
                    self.poses.append(self.sim_pose)
                    self.readings = [float(d) * CELL for d in obs[:8]]
                    if terminated or truncated:
                        self.outcome = info["outcome"] or "truncated"
        t = now - self.t0
        if self.scans:
            self.robot.scan_w.write(scan(t, self.readings))
        self.robot.odom_w.write(odometry(t, self.x, self.y, self.yaw))
        self.ticks.append({"t": t, "readings": list(self.readings) if self.scans else None,
                           "pose": (self.x, self.y, self.yaw), "cmd": (v, w)})

    def run(self, seconds, until):
        """Rounds every 10 ms until ``until()`` holds; False after ``seconds``."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.step()
            if until():
                return True
            time.sleep(0.01)
        return False

    def start(self):
        """Shows the node the robot at the start, then sends the goal until the robot moves."""
        self.run(0.5, lambda: False)
        for _ in range(10):
            self.robot.send_goal(time.monotonic() - self.t0, *self.goal)
            if self.run(1.0, lambda: self.robot.twist != (0.0, 0.0)):
                return
        raise AssertionError("the node never moved the robot after the goal was sent")


def start_node(model_file, domain, tmp_path, *extra):
    binary = node_binary()
    if not binary.exists():
        pytest.skip(f"the lfdnav-ros node is not built ({binary}): cargo build --release -p lfdnav-ros, "
                    "or set LFDNAV_ROS_BIN")
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    args = [str(binary), "--model", str(model_file), "--localhost-only", "--rate", "50",
            "--max-linear", str(MAX_LINEAR), "--max-angular", str(MAX_ANGULAR), *extra]
    return Node(args, env, tmp_path / "node.log")


@pytest.fixture(scope="module")
def domain():
    """A DDS domain of this run (the loopback only; another run on the machine picks another),
    Cyclone configured for it while this module's tests run."""
    before = os.environ.get("CYCLONEDDS_URI")
    os.environ["CYCLONEDDS_URI"] = CYCLONE_LOOPBACK
    yield random.Random(os.getpid() ^ time.time_ns()).randrange(1, 200)
    if before is None:
        del os.environ["CYCLONEDDS_URI"]
    else:
        os.environ["CYCLONEDDS_URI"] = before


@pytest.fixture(scope="module")
def routes(model_file):
    """Three shipped validation routes the in-process navigator completes — an easy, a medium and
    a hard map's, each the one with the most turns (of at most 70 steps) — with its poses on each."""
    maps = lfdnav.validation_maps()
    chosen = []
    for kind in ("easy", "medium", "hard"):
        runs = [(r, *reference_run(model_file, r)) for r, (name, _, _) in enumerate(maps.routes)
                if name.startswith(kind)]
        turns = lambda poses: sum(a[2] != b[2] for a, b in zip(poses, poses[1:]))  # noqa: E731
        done = [(-turns(p), len(p), r, p) for r, p, outcome in runs if outcome == "success" and len(p) <= 71]
        assert done, f"the test forest completes no {kind} validation route in 70 steps"
        _, _, r, p = min(done)
        chosen.append((r, p))
    return chosen


def test_the_node_brings_the_robot_to_the_goal_on_validation_routes(model_file, domain, routes, tmp_path):
    node = start_node(model_file, domain, tmp_path, "--width", "53", "--height", "53", "--cell-size", str(CELL))
    robot = Robot(domain)
    runs = []
    try:
        for route, reference in routes:
            trip = Trip(robot, route)
            trip.start()
            assert trip.run(10 + 0.5 * len(reference), lambda: trip.outcome is not None), \
                f"route {route}: no outcome in time; poses {trip.poses}\n{node.text()}"
            assert trip.outcome == "success", f"route {route}: {trip.outcome}\n{node.text()}"
            assert trip.poses == reference, f"route {route}: the node's steps differ from the navigator's"
            # At the goal the node stops the robot and keeps it stopped.
            assert trip.run(2.0, lambda: robot.twist == (0.0, 0.0)), node.text()
            n = robot.twists
            trip.run(0.3, lambda: False)
            assert robot.twists > n and robot.twist == (0.0, 0.0)
            runs.append(trip.ticks)
        log = node.text()
        assert log.count("arrived at the goal after") == len(routes), log
        assert "STOPPED" not in log and "HOLD" not in log, log
    finally:
        rc = node.close()
    assert rc == 0, node.text()
    assert "stopped by a signal; zero twist sent" in node.text()
    # The first run over the wire, as a bag: every round's scan, odometry and command.
    from lfdnav import ros
    from rosbags.rosbag2 import Reader
    counts = ros.write_bag(tmp_path / "run", runs[0])
    assert counts == {"/scan": len(runs[0]), "/odom": len(runs[0]), "/cmd_vel": len(runs[0])}
    with Reader(tmp_path / "run") as reader:
        assert {t: i.msgcount for t, i in reader.topics.items()} == counts


def test_readings_that_stop_or_break_stop_the_robot_with_a_logged_reason(model_file, domain, routes, tmp_path):
    node = start_node(model_file, domain, tmp_path, "--width", "53", "--height", "53")
    robot = Robot(domain)
    broken_dp = DomainParticipant(domain)
    broken = DataWriter(broken_dp, Topic(broken_dp, "rt/scan", BrokenScan),
                        Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(5)))
    try:
        route, _ = routes[-1]
        trip = Trip(robot, route)
        trip.start()
        trip.run(0.5, lambda: False)
        # The scans stop: within the 0.5 s timeout (and a tick) the robot is stopped, and stays.
        trip.scans = False
        assert trip.run(2.0, lambda: "HOLD (zero twist): /scan: none for" in node.text()), node.text()
        assert trip.run(0.5, lambda: robot.twist == (0.0, 0.0))
        pose = (trip.x, trip.y)
        trip.run(0.5, lambda: False)
        assert robot.twist == (0.0, 0.0) and (trip.x, trip.y) == pose
        # They come back: the robot goes on.
        trip.scans = True
        assert trip.run(3.0, lambda: robot.twist != (0.0, 0.0)), node.text()
        assert "resumed" in node.text()
        # A scan the node cannot decode: a logged reason and a stop until good scans come.
        trip.scans = False
        broken.write(BrokenScan(_stamp(0.0)))
        assert trip.run(2.0, lambda: "/scan: malformed message" in node.text()), node.text()
        assert trip.run(1.0, lambda: robot.twist == (0.0, 0.0))
        trip.scans = True
        assert trip.run(3.0, lambda: robot.twist != (0.0, 0.0)), node.text()
        assert node.proc.poll() is None, "the node is still running"
    finally:
        rc = node.close()
    assert rc == 0, node.text()


def test_an_unreachable_goal_is_refused_and_the_robot_stays(model_file, domain, routes, tmp_path):
    route, _ = routes[0]
    maps = lfdnav.validation_maps()
    name, start, _ = maps.routes[route]
    grid = maps.map(name).to_numpy()
    # A walled box in the corner far from the start: its 3 × 3 inside free (room for the robot's
    # radius), but closed in.
    cx = 0 if start[0] > grid.shape[1] // 2 else grid.shape[1] - 7
    cy = 0 if start[1] > grid.shape[0] // 2 else grid.shape[0] - 7
    grid[cy:cy + 7, cx:cx + 7] = True
    grid[cy + 2:cy + 5, cx + 2:cx + 5] = False
    lfdnav.Map.from_numpy(grid).save(str(tmp_path / "walled.png"))
    (tmp_path / "walled.yaml").write_text(f"image: walled.png\nresolution: {CELL}\norigin: [0.0, 0.0, 0.0]\n")
    node = start_node(model_file, domain, tmp_path, "--map", str(tmp_path / "walled.yaml"), "--robot-radius", "0.05m")
    robot = Robot(domain)
    try:
        trip = Trip(robot, route)
        trip.run(0.5, lambda: False)
        height = grid.shape[0]
        trip.robot.send_goal(0.0, *cell_centre(height, cx + 3, cy + 3))
        assert trip.run(3.0, lambda: "STOPPED: goal unreachable" in node.text()), node.text()
        assert "has no path to it from the robot's cell on the map" in node.text()
        trip.run(0.5, lambda: False)
        assert robot.twist == (0.0, 0.0) and trip.poses == [trip.sim_pose]
        # A free cell beside a wall: within the robot's radius (one cell) of it.
        beside = next((x, y) for y in range(1, height - 1) for x in range(1, grid.shape[1] - 1)
                      if not grid[y, x] and grid[y, x + 1] and not grid[y - 1:y + 2, x - 1:x + 1].any())
        trip.robot.send_goal(0.0, *cell_centre(height, *beside))
        assert trip.run(3.0, lambda: "within the robot's radius of one" in node.text()), node.text()
        # Outside the map: refused too.
        trip.robot.send_goal(0.0, 10.0, 10.0)
        assert trip.run(3.0, lambda: "STOPPED: goal refused: goal: (10 m, 10 m) is outside the map frame" in node.text()), \
            node.text()
    finally:
        rc = node.close()
    assert rc == 0, node.text()


def test_a_model_that_does_not_fit_and_bad_flags_are_clear_errors(model_file, tmp_path):
    binary = node_binary()
    if not binary.exists():
        pytest.skip(f"the lfdnav-ros node is not built ({binary})")
    def run(*args):
        p = subprocess.run([str(binary), *args], capture_output=True, text=True, timeout=30)
        return p.returncode, p.stderr
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    rc, err = run("--model", str(bad), "--width", "10", "--height", "10")
    assert rc != 0 and f"--model {bad}" in err and "panicked" not in err, err
    rc, err = run("--model", str(model_file), "--width", "10", "--height", "10", "--sonar-bearings", "0,90,180,270")
    assert rc != 0 and "--sonar-bearings: the model reads 8 sonars (d1..d8), got 4" in err, err
    rc, err = run("--model", str(model_file))
    assert rc != 0 and "--width and --height (cells) are needed without --map" in err, err
    rc, err = run("--model", str(model_file), "--map", str(tmp_path / "none.yaml"))
    assert rc != 0 and f"--map {tmp_path / 'none.yaml'}" in err, err
