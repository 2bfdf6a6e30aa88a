//! `lfdnav-ros`: a ROS 2 node driving a robot by a trained lfdnav policy (see `docs/ros2.md`).
//! Range readings (`sensor_msgs/LaserScan` on `/scan` and/or `sensor_msgs/Range` per sonar),
//! `nav_msgs/Odometry` and a `geometry_msgs/PoseStamped` goal in; `geometry_msgs/Twist` on
//! `/cmd_vel` out, every control tick. The logic is the library's `Pilot`; this file is the DDS
//! plumbing (`ros2-client`) and the flags.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{bail, Context as _, Result};
use clap::Parser;
use lfdnav::core::robotmap::{MapOptions, RobotMap};
use lfdnav::core::Length;
use lfdnav::prelude::{MapFrame, OccupancyGrid};
use lfdnav::Navigator;
use lfdnav_ros::msgs::{LaserScan, Odometry, PoseStamped, Range, Twist};
use lfdnav_ros::{Event, Input, Pilot, PilotConfig, SonarRing, StepController};
use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::qos::{Durability, History, Reliability};
use ros2_client::{Context, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile, Subscription};

/// The command line (defaults: a TurtleBot3 burger).
#[derive(Debug, Parser)]
#[command(
    name = "lfdnav-ros",
    version,
    about = "A ROS 2 navigator node: a trained lfdnav policy drives the robot"
)]
struct Args {
    /// The model file (`lfdnav train`, `lfdnav dagger`, ...).
    #[arg(long)]
    model: PathBuf,
    /// The map_server YAML of the map the robot drives on: its frame, and its obstacles to check
    /// goals and steps against. Without it, --cell-size, --origin, --width and --height.
    #[arg(long)]
    map: Option<PathBuf>,
    /// The robot's radius (cells, or metres with an `m`: `0.105m` for a burger): with --map, goals
    /// and steps within it of an obstacle are refused.
    #[arg(long, default_value = "0")]
    robot_radius: Length,
    /// Metres per navigator cell (without --map; with it, the map's resolution).
    #[arg(long, default_value_t = 0.05)]
    cell_size: f64,
    /// The map frame's origin `x,y` in metres (without --map).
    #[arg(long, value_delimiter = ',', num_args = 2, default_values_t = [0.0, 0.0])]
    origin: Vec<f64>,
    /// The map frame's width in cells (without --map).
    #[arg(long)]
    width: Option<usize>,
    /// The map frame's height in cells (without --map).
    #[arg(long)]
    height: Option<usize>,
    /// The LaserScan topic sampled at the sonar bearings ("" for none).
    #[arg(long, default_value = "/scan")]
    scan_topic: String,
    /// Eight sensor_msgs/Range topics, d1..d8 in order (e.g. /sonar_0,...,/sonar_7).
    #[arg(long, value_delimiter = ',')]
    sonar_topics: Vec<String>,
    /// The eight sonar bearings, degrees counter-clockwise from the robot's heading (d1..d8).
    #[arg(long, value_delimiter = ',', default_values_t = [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0])]
    sonar_bearings: Vec<f64>,
    /// A laser bearing reads the nearest echo within this many degrees either side.
    #[arg(long, default_value_t = 2.0)]
    beam_half_width: f64,
    /// The odometry topic (its pose taken in the map frame).
    #[arg(long, default_value = "/odom")]
    odom_topic: String,
    /// The goal topic (RViz's "2D Goal Pose").
    #[arg(long, default_value = "/goal_pose")]
    goal_topic: String,
    /// The velocity command topic.
    #[arg(long, default_value = "/cmd_vel")]
    cmd_vel_topic: String,
    /// Control ticks per second.
    #[arg(long, default_value_t = 20.0)]
    rate: f64,
    /// Readings older than this stop the robot, seconds.
    #[arg(long, default_value_t = 0.5)]
    reading_timeout: f64,
    /// Odometry older than this stops the robot, seconds.
    #[arg(long, default_value_t = 0.5)]
    odom_timeout: f64,
    /// Steps a trip may take before the robot is stopped.
    #[arg(long, default_value_t = 1000)]
    max_steps: usize,
    /// The fastest forward speed, m/s (TurtleBot3 burger: 0.22).
    #[arg(long, default_value_t = 0.22)]
    max_linear: f64,
    /// The fastest turn, rad/s (TurtleBot3 burger: 2.84).
    #[arg(long, default_value_t = 2.84)]
    max_angular: f64,
    /// The DDS domain (default: $ROS_DOMAIN_ID, else 0).
    #[arg(long)]
    domain_id: Option<u16>,
    /// Speak DDS on the loopback interface only (also with $ROS_LOCALHOST_ONLY=1).
    #[arg(long)]
    localhost_only: bool,
    /// The node's name.
    #[arg(long, default_value = "lfdnav_navigator")]
    node_name: String,
}

/// Checks a positive finite number, naming its flag.
fn positive(flag: &str, v: f64) -> Result<f64> {
    if !(v.is_finite() && v > 0.0) {
        bail!("--{flag}: {v} is not a positive number");
    }
    Ok(v)
}

/// The navigator's frame and the map's obstacles.
fn frame_and_map(args: &Args) -> Result<(MapFrame, Option<OccupancyGrid>)> {
    match &args.map {
        Some(path) => {
            let options = MapOptions { robot_radius: args.robot_radius, ..MapOptions::default() };
            let loaded =
                RobotMap::load(path, &options).with_context(|| format!("--map {}", path.display()))?;
            let frame = loaded
                .frame
                .with_context(|| format!("--map {}: not a map_server YAML (no frame)", path.display()))?;
            // The configuration space: the cells the robot's centre may stand on.
            Ok((frame, Some(loaded.space)))
        }
        None => {
            let (Some(w), Some(h)) = (args.width, args.height) else {
                bail!("--width and --height (cells) are needed without --map");
            };
            let cell = positive("cell-size", args.cell_size)?;
            let frame = MapFrame::new(cell, [args.origin[0], args.origin[1], 0.0], w, h)
                .context("--origin/--cell-size")?;
            Ok((frame, None))
        }
    }
}

/// The pilot the flags describe.
fn pilot(args: &Args) -> Result<Pilot> {
    let (frame, map) = frame_and_map(args)?;
    let navigator =
        Navigator::from_file(&args.model).with_context(|| format!("--model {}", args.model.display()))?;
    let navigator = navigator.with_frame(frame);
    let bearings: [f64; 8] =
        args.sonar_bearings.iter().map(|d| d.to_radians()).collect::<Vec<_>>().try_into().map_err(
            |b: Vec<f64>| {
                anyhow::anyhow!("--sonar-bearings: the model reads 8 sonars (d1..d8), got {}", b.len())
            },
        )?;
    if !args.sonar_topics.is_empty() && args.sonar_topics.len() != 8 {
        bail!("--sonar-topics: the model reads 8 sonars (d1..d8), got {} topics", args.sonar_topics.len());
    }
    if args.scan_topic.is_empty() && args.sonar_topics.is_empty() {
        bail!("--scan-topic is empty and no --sonar-topics: the node would have no readings");
    }
    let range = frame.metres(navigator.sonar_range() as f64);
    let ring = SonarRing::new(bearings, args.beam_half_width.to_radians(), range);
    let mut sources: Vec<&str> = args.sonar_topics.iter().map(String::as_str).collect();
    if !args.scan_topic.is_empty() {
        sources.insert(0, &args.scan_topic);
    }
    let config = PilotConfig {
        controller: StepController::for_cell(
            frame.resolution(),
            positive("max-linear", args.max_linear)?,
            positive("max-angular", args.max_angular)?,
        ),
        reading_timeout: positive("reading-timeout", args.reading_timeout)?,
        odometry_timeout: positive("odom-timeout", args.odom_timeout)?,
        max_steps: args.max_steps,
        readings_source: sources.join(","),
        odometry_source: args.odom_topic.clone(),
    };
    eprintln!(
        "lfdnav-ros: model {} ({:?} features, sonar range {} cells = {range:.3} m), frame {} x {} cells of {:.3} m",
        args.model.display(),
        navigator.features(),
        navigator.sonar_range(),
        frame.width(),
        frame.height(),
        frame.resolution()
    );
    Ok(Pilot::new(navigator, map, ring, config))
}

/// A ROS topic name, checked, naming its flag.
fn topic_name(flag: &str, name: &str) -> Result<Name> {
    Name::parse(name).map_err(|e| anyhow::anyhow!("--{flag} {name:?}: not a ROS topic name ({e:?})"))
}

/// A subscription to `name` of `pkg/ty` messages.
fn subscribe<M: 'static>(
    node: &mut Node,
    flag: &str,
    name: &str,
    pkg: &str,
    ty: &str,
    qos: &QosProfile,
) -> Result<Subscription<M>> {
    let topic = node
        .create_topic(&topic_name(flag, name)?, MessageTypeName::new(pkg, ty), qos)
        .map_err(|e| anyhow::anyhow!("--{flag} {name}: {e:?}"))?;
    node.create_subscription(&topic, None).map_err(|e| anyhow::anyhow!("--{flag} {name}: {e:?}"))
}

/// Takes every waiting message of `sub`, handing each to `each`; an undecodable one hands its
/// reason to `bad` and ends this round (the rest wait for the next tick).
fn drain<M: 'static + serde::de::DeserializeOwned>(
    sub: &Subscription<M>,
    mut each: impl FnMut(M),
    mut bad: impl FnMut(String),
) {
    loop {
        match sub.take() {
            Ok(Some((msg, _info))) => each(msg),
            Ok(None) => break,
            Err(e) => {
                bad(format!("{e:?}"));
                break;
            }
        }
    }
}

fn main() -> Result<()> {
    let args = Args::parse();
    let period = Duration::from_secs_f64(1.0 / positive("rate", args.rate)?);
    let mut pilot = pilot(&args)?;

    let domain = match args.domain_id {
        Some(d) => d,
        None => match std::env::var("ROS_DOMAIN_ID") {
            Ok(v) if !v.is_empty() => {
                v.parse().with_context(|| format!("$ROS_DOMAIN_ID {v:?} is not a domain id"))?
            }
            _ => 0,
        },
    };
    let localhost = args.localhost_only || std::env::var("ROS_LOCALHOST_ONLY").is_ok_and(|v| v == "1");
    let mut participant = DomainParticipantBuilder::new(domain);
    if localhost {
        participant = participant.with_only_networks([std::net::Ipv4Addr::LOCALHOST]);
    }
    let participant =
        participant.build().map_err(|e| anyhow::anyhow!("DDS participant (domain {domain}): {e:?}"))?;
    let context =
        Context::from_domain_participant(participant).map_err(|e| anyhow::anyhow!("ROS 2 context: {e:?}"))?;
    let node_name = NodeName::new("/", &args.node_name).map_err(|e| anyhow::anyhow!("--node-name: {e:?}"))?;
    let mut node =
        context.new_node(node_name, NodeOptions::new()).map_err(|e| anyhow::anyhow!("ROS 2 node: {e:?}"))?;

    // Sensors as ROS's sensor-data profile (best effort: matches reliable and best-effort
    // publishers); the goal and the command reliable.
    let sensor_qos = QosProfile::subscription_default()
        .reliability(Reliability::BestEffort)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 5 });
    let command_qos = QosProfile::publisher_default()
        .reliability_reliable(ros2_client::qos::WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 1 });
    let scan: Option<Subscription<LaserScan>> = match args.scan_topic.as_str() {
        "" => None,
        name => Some(subscribe(&mut node, "scan-topic", name, "sensor_msgs", "LaserScan", &sensor_qos)?),
    };
    let sonars: Vec<Subscription<Range>> = args
        .sonar_topics
        .iter()
        .map(|name| subscribe(&mut node, "sonar-topics", name, "sensor_msgs", "Range", &sensor_qos))
        .collect::<Result<_>>()?;
    let odom: Subscription<Odometry> =
        subscribe(&mut node, "odom-topic", &args.odom_topic, "nav_msgs", "Odometry", &sensor_qos)?;
    let goal: Subscription<PoseStamped> =
        subscribe(&mut node, "goal-topic", &args.goal_topic, "geometry_msgs", "PoseStamped", &command_qos)?;
    let cmd_topic = node
        .create_topic(
            &topic_name("cmd-vel-topic", &args.cmd_vel_topic)?,
            MessageTypeName::new("geometry_msgs", "Twist"),
            &command_qos,
        )
        .map_err(|e| anyhow::anyhow!("--cmd-vel-topic: {e:?}"))?;
    let cmd_vel = node
        .create_publisher::<Twist>(&cmd_topic, None)
        .map_err(|e| anyhow::anyhow!("--cmd-vel-topic: {e:?}"))?;

    let stop = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, Arc::clone(&stop)).context("installing the signal handler")?;
    }
    eprintln!(
        "lfdnav-ros: domain {domain}{}, readings {}, odometry {}, goal {}, commands {} at {} Hz",
        if localhost { " (localhost only)" } else { "" },
        if args.scan_topic.is_empty() { args.sonar_topics.join(",") } else { args.scan_topic.clone() },
        args.odom_topic,
        args.goal_topic,
        args.cmd_vel_topic,
        args.rate
    );
    let clock = Instant::now();
    let mut next = clock;
    while !stop.load(Ordering::Relaxed) {
        let now = clock.elapsed().as_secs_f64();
        if let Some(scan) = &scan {
            let topic = &args.scan_topic;
            let mut bad = Vec::new();
            drain(scan, |m| pilot.on_scan(topic, &m, now), |e| bad.push(e));
            bad.iter().for_each(|e| pilot.on_malformed(Input::Readings, topic, e));
        }
        for (index, (sub, topic)) in sonars.iter().zip(&args.sonar_topics).enumerate() {
            let mut bad = Vec::new();
            drain(sub, |m| pilot.on_range(index, topic, &m, now), |e| bad.push(e));
            bad.iter().for_each(|e| pilot.on_malformed(Input::Readings, topic, e));
        }
        let mut bad = Vec::new();
        drain(&odom, |m| pilot.on_odometry(&m, now), |e| bad.push(e));
        bad.iter().for_each(|e| pilot.on_malformed(Input::Odometry, &args.odom_topic, e));
        let mut bad = Vec::new();
        drain(&goal, |m| pilot.on_goal(&m), |e| bad.push(e));
        bad.iter().for_each(|e| pilot.on_malformed(Input::Goal, &args.goal_topic, e));

        let (velocity, events) = pilot.tick(now);
        for event in events {
            log(now, &event);
        }
        if let Err(e) = cmd_vel.publish(Twist::planar(velocity.linear, velocity.angular)) {
            eprintln!("[{now:9.3}] publishing on {}: {e:?}", args.cmd_vel_topic);
        }
        next += period;
        match next.checked_duration_since(Instant::now()) {
            Some(wait) => std::thread::sleep(wait),
            None => next = Instant::now(),
        }
    }
    // Leave the robot standing.
    for _ in 0..3 {
        let _ = cmd_vel.publish(Twist::planar(0.0, 0.0));
        std::thread::sleep(Duration::from_millis(20));
    }
    eprintln!("lfdnav-ros: stopped by a signal; zero twist sent");
    Ok(())
}

/// Writes one event to the log (stderr).
fn log(now: f64, event: &Event) {
    eprintln!("[{now:9.3}] {event}");
}
