//! The ROS 2 messages the node speaks, laid out field by field as their `.msg` files (so that
//! CDR, the serialisation DDS uses, reads and writes them as any ROS 2 node does): `Twist` out;
//! `Range`, `LaserScan`, `Odometry` and `PoseStamped` in.

use serde::de::{Error as _, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// `builtin_interfaces/Time`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds past `sec`.
    pub nanosec: u32,
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// When the data was taken.
    pub stamp: Time,
    /// The frame it is given in.
    pub frame_id: String,
}

/// `geometry_msgs/Vector3`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/Twist`: what `/cmd_vel` carries.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// Metres per second; a differential drive reads `linear.x`.
    pub linear: Vector3,
    /// Radians per second; a differential drive reads `angular.z`.
    pub angular: Vector3,
}

impl Twist {
    /// The twist of a planar robot: `linear` m/s forward, `angular` rad/s counter-clockwise.
    pub fn planar(linear: f64, angular: f64) -> Self {
        Twist {
            linear: Vector3 { x: linear, ..Vector3::default() },
            angular: Vector3 { z: angular, ..Vector3::default() },
        }
    }
}

/// `geometry_msgs/Point`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// z, metres.
    pub z: f64,
}

/// `geometry_msgs/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }
    }
}

impl Quaternion {
    /// The rotation about z by `yaw` radians.
    pub fn from_yaw(yaw: f64) -> Self {
        Quaternion { x: 0.0, y: 0.0, z: (yaw / 2.0).sin(), w: (yaw / 2.0).cos() }
    }

    /// The yaw (rotation about z) of this orientation, in radians.
    ///
    /// ```
    /// use lfdnav_ros::msgs::Quaternion;
    /// assert!((Quaternion::from_yaw(1.2).yaw() - 1.2).abs() < 1e-12);
    /// ```
    pub fn yaw(&self) -> f64 {
        let (x, y, z, w) = (self.x, self.y, self.z, self.w);
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
    }
}

/// `geometry_msgs/Pose`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position, metres.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// `geometry_msgs/PoseStamped`: what `/goal_pose` carries (RViz's "2D Goal Pose").
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The pose.
    pub pose: Pose,
}

/// A 6 × 6 row-major covariance (`float64[36]`), written as the fixed array CDR expects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Covariance(pub [f64; 36]);

impl Default for Covariance {
    fn default() -> Self {
        Covariance([0.0; 36])
    }
}

impl Serialize for Covariance {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut tuple = serializer.serialize_tuple(36)?;
        for v in &self.0 {
            tuple.serialize_element(v)?;
        }
        tuple.end()
    }
}

impl<'de> Deserialize<'de> for Covariance {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        /// Reads the 36 numbers.
        struct Numbers;
        impl<'de> Visitor<'de> for Numbers {
            type Value = Covariance;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("36 float64 values")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Covariance, A::Error> {
                let mut values = [0.0; 36];
                for (i, v) in values.iter_mut().enumerate() {
                    *v = seq.next_element()?.ok_or_else(|| A::Error::invalid_length(i, &self))?;
                }
                Ok(Covariance(values))
            }
        }
        deserializer.deserialize_tuple(36, Numbers)
    }
}

/// `geometry_msgs/PoseWithCovariance`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The pose.
    pub pose: Pose,
    /// Its covariance.
    pub covariance: Covariance,
}

/// `geometry_msgs/TwistWithCovariance`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The twist.
    pub twist: Twist,
    /// Its covariance.
    pub covariance: Covariance,
}

/// `nav_msgs/Odometry`: what `/odom` carries.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and the pose's frame.
    pub header: Header,
    /// The twist's frame.
    pub child_frame_id: String,
    /// The robot's pose.
    pub pose: PoseWithCovariance,
    /// The robot's velocity.
    pub twist: TwistWithCovariance,
}

/// `sensor_msgs/Range`: one sonar's reading.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Range {
    /// Stamp and the sonar's frame.
    pub header: Header,
    /// 0 ultrasound, 1 infrared.
    pub radiation_type: u8,
    /// The cone's full angle, radians.
    pub field_of_view: f32,
    /// The shortest distance it reports, metres.
    pub min_range: f32,
    /// The longest distance it reports, metres.
    pub max_range: f32,
    /// The distance, metres (+inf: nothing within `max_range`).
    pub range: f32,
}

/// `sensor_msgs/LaserScan`: what `/scan` carries.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LaserScan {
    /// Stamp and the scanner's frame.
    pub header: Header,
    /// The first ray's angle, radians.
    pub angle_min: f32,
    /// The last ray's angle, radians.
    pub angle_max: f32,
    /// The angle between rays, radians.
    pub angle_increment: f32,
    /// Seconds between rays.
    pub time_increment: f32,
    /// Seconds between scans.
    pub scan_time: f32,
    /// The shortest distance it reports, metres.
    pub range_min: f32,
    /// The longest distance it reports, metres.
    pub range_max: f32,
    /// One distance per ray, metres (+inf: nothing within `range_max`).
    pub ranges: Vec<f32>,
    /// Per ray (may be empty).
    pub intensities: Vec<f32>,
}
