//! [`SonarRing`]: the eight range readings the navigator needs, gathered from `sensor_msgs/Range`
//! messages (one per sonar) and/or a `sensor_msgs/LaserScan` sampled at the sonar bearings, each
//! with the time it arrived.
//!
//! Values follow REP 117: `+inf` (or anything beyond the sensor's `max_range`) is "no echo" and
//! reads as the model's sonar range; `-inf` (or below `min_range`) is "too close" and reads 0;
//! `NaN` is a malformed reading. A laser bearing is read as the nearest echo among the rays
//! within `half_width` of it (at least the ray nearest to it); rays that are `NaN` or exactly 0
//! (many lidar drivers, TurtleBot3's among them, write 0 for "no return") are skipped, and a
//! bearing with no valid ray reads as no echo. A ray below `range_min` but above 0 is taken as
//! it reads: an obstacle nearer than the sensor vouches for is still nearer than anything else.

use std::f64::consts::{PI, TAU};

use crate::msgs::{LaserScan, Range};

/// Why a range message was refused: each names the message's topic.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReadingError {
    /// A `Range` whose `range` is NaN, or whose limits are not numbers.
    #[error("{topic}: range {value} is not a distance (NaN, or its min_range/max_range are not numbers)")]
    NotADistance {
        /// The topic.
        topic: String,
        /// The value.
        value: f32,
    },
    /// A `LaserScan` whose angles and ray count do not describe a scan.
    #[error(
        "{topic}: not a scan: {rays} rays from {angle_min} rad by {angle_increment} rad to {angle_max} rad"
    )]
    BadScan {
        /// The topic.
        topic: String,
        /// How many ranges it has.
        rays: usize,
        /// Its first angle.
        angle_min: f32,
        /// Its last angle.
        angle_max: f32,
        /// Its step.
        angle_increment: f32,
    },
    /// A scan that does not cover one of the sonar bearings: the sensor layout does not fit.
    #[error(
        "{topic}: the scan covers {angle_min} to {angle_max} rad but sonar {index} looks at {bearing} rad \
         (--sonar-bearings)"
    )]
    BearingNotCovered {
        /// The topic.
        topic: String,
        /// The sonar (0-based).
        index: usize,
        /// Its bearing, radians.
        bearing: f64,
        /// The scan's first angle.
        angle_min: f32,
        /// The scan's last angle.
        angle_max: f32,
    },
    /// A sensor that sees less far than the model's sonars: "no echo" from it would be a lie.
    #[error(
        "{topic}: the sensor's max range {sensor} m is shorter than the model's sonar range {model} m; \
         the model does not fit this sensor (a model with a shorter range, or a coarser --cell-size)"
    )]
    TooShort {
        /// The topic.
        topic: String,
        /// The sensor's longest reading, metres.
        sensor: f32,
        /// The model's range, metres.
        model: f64,
    },
}

/// The latest reading of each of the eight sonars, in metres (clamped to the model's range),
/// and when each arrived (seconds on the caller's clock).
#[derive(Debug, Clone)]
pub struct SonarRing {
    bearings: [f64; 8],
    half_width: f64,
    range: f64,
    latest: [Option<(f64, f64)>; 8],
}

impl SonarRing {
    /// A ring of sonars at `bearings` (radians, counter-clockwise from the robot's heading: the
    /// model's `d1..d8`), reading up to `range` metres (the model's sonar range); laser bearings
    /// are read over `half_width` radians either side.
    pub fn new(bearings: [f64; 8], half_width: f64, range: f64) -> Self {
        SonarRing { bearings, half_width: half_width.max(0.0), range, latest: [None; 8] }
    }

    /// The model's sonar range, metres.
    pub fn range(&self) -> f64 {
        self.range
    }

    /// Forgets every reading (a malformed message makes the ring wait for fresh ones).
    pub fn clear(&mut self) {
        self.latest = [None; 8];
    }

    /// Records sonar `index`'s `Range` message from `topic`, arrived at `now`.
    pub fn record_range(
        &mut self,
        index: usize,
        topic: &str,
        msg: &Range,
        now: f64,
    ) -> Result<(), ReadingError> {
        let bad = || ReadingError::NotADistance { topic: topic.to_string(), value: msg.range };
        if msg.range.is_nan() || msg.min_range.is_nan() || msg.max_range.is_nan() {
            return Err(bad());
        }
        self.check_reach(topic, msg.max_range)?;
        let metres = if msg.range > msg.max_range {
            self.range
        } else if msg.range < msg.min_range {
            0.0
        } else {
            msg.range as f64
        };
        if let Some(slot) = self.latest.get_mut(index) {
            *slot = Some((metres.min(self.range), now));
        }
        Ok(())
    }

    /// Records the eight bearings of a `LaserScan` from `topic`, arrived at `now`.
    pub fn record_scan(&mut self, topic: &str, msg: &LaserScan, now: f64) -> Result<(), ReadingError> {
        let (min, inc, n) = (msg.angle_min as f64, msg.angle_increment as f64, msg.ranges.len());
        let expected = if inc != 0.0 { ((msg.angle_max as f64 - min) / inc).round() + 1.0 } else { 0.0 };
        let shaped =
            inc.is_finite() && inc > 0.0 && min.is_finite() && n > 0 && (expected - n as f64).abs() <= 1.0;
        if !shaped || msg.range_min.is_nan() || msg.range_max.is_nan() {
            return Err(ReadingError::BadScan {
                topic: topic.to_string(),
                rays: n,
                angle_min: msg.angle_min,
                angle_max: msg.angle_max,
                angle_increment: msg.angle_increment,
            });
        }
        self.check_reach(topic, msg.range_max)?;
        let full_circle = inc * n as f64 >= TAU - 1e-6;
        let mut metres = [0.0; 8];
        for (index, (&bearing, out)) in self.bearings.iter().zip(&mut metres).enumerate() {
            // The bearing's offset from angle_min, in [0, 2π).
            let offset = (bearing - min).rem_euclid(TAU);
            let nearest = (offset / inc).round();
            if !full_circle && nearest > (n - 1) as f64 + 0.5 {
                return Err(ReadingError::BearingNotCovered {
                    topic: topic.to_string(),
                    index,
                    bearing,
                    angle_min: msg.angle_min,
                    angle_max: msg.angle_max,
                });
            }
            let reach = (self.half_width / inc).floor() as i64;
            let centre = nearest as i64;
            let mut echo = self.range;
            for k in centre - reach..=centre + reach {
                let ray = if full_circle {
                    k.rem_euclid(n as i64) as usize
                } else if k < 0 || k >= n as i64 {
                    continue;
                } else {
                    k as usize
                };
                let r = msg.ranges[ray];
                if r.is_nan() || r == 0.0 {
                    continue;
                }
                let d = if r == f32::NEG_INFINITY {
                    0.0
                } else if r > msg.range_max {
                    self.range
                } else {
                    r as f64
                };
                echo = echo.min(d);
            }
            *out = echo.min(self.range);
        }
        for (slot, m) in self.latest.iter_mut().zip(metres) {
            *slot = Some((m, now));
        }
        Ok(())
    }

    /// The eight readings (metres) when every sonar has one, with the arrival time of the oldest.
    pub fn readings(&self) -> Option<([f64; 8], f64)> {
        let mut out = [0.0; 8];
        let mut oldest = f64::INFINITY;
        for (slot, o) in self.latest.iter().zip(&mut out) {
            let (m, at) = (*slot)?;
            *o = m;
            oldest = oldest.min(at);
        }
        Some((out, oldest))
    }

    /// Errors when a sensor reaching `max` metres sees less far than the model's range.
    fn check_reach(&self, topic: &str, max: f32) -> Result<(), ReadingError> {
        // A millimetre of slack: a sensor configured to the model's range to the printed digit.
        if (max as f64) + 1e-3 < self.range {
            return Err(ReadingError::TooShort { topic: topic.to_string(), sensor: max, model: self.range });
        }
        Ok(())
    }
}

/// The paper's sonar ring: `d1` along the heading, then every 45° to the left.
pub fn default_bearings() -> [f64; 8] {
    std::array::from_fn(|k| k as f64 * PI / 4.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan(n: usize, fill: f32) -> LaserScan {
        LaserScan {
            angle_min: 0.0,
            angle_increment: (TAU / n as f64) as f32,
            angle_max: (TAU / n as f64 * (n - 1) as f64) as f32,
            range_min: 0.12,
            range_max: 3.5,
            ranges: vec![fill; n],
            ..LaserScan::default()
        }
    }

    #[test]
    fn a_scan_is_read_at_the_bearings_with_the_nearest_echo_in_the_window() {
        let mut ring = SonarRing::new(default_bearings(), 0.05, 0.5);
        let mut s = scan(360, f32::INFINITY);
        s.ranges[90] = 0.3; // 90°: sonar 2 (d3)
        s.ranges[181] = 0.2; // one ray off 180°: inside the window of sonar 4
        s.ranges[10] = 0.1; // far from every bearing
        s.ranges[0] = 0.0; // 0: "no return", skipped
        s.ranges[272] = 0.05; // below range_min (0.12 m) but an echo: sonar 6 (d7, 270°)
        ring.record_scan("/scan", &s, 1.0).unwrap();
        let (r, at) = ring.readings().unwrap();
        assert_eq!(at, 1.0);
        assert_eq!(r[0], 0.5);
        assert!((r[2] - 0.3).abs() < 1e-6 && (r[4] - 0.2).abs() < 1e-6, "{r:?}");
        assert!((r[6] - 0.05).abs() < 1e-6, "{r:?}");
        assert_eq!([r[1], r[3], r[5], r[7]], [0.5; 4]);
    }

    #[test]
    fn a_scan_wraps_around_when_it_starts_at_minus_pi() {
        let mut ring = SonarRing::new(default_bearings(), 0.0, 1.0);
        let mut s = scan(8, 0.9);
        s.angle_min = -PI as f32;
        s.angle_max = (-PI + TAU * 7.0 / 8.0) as f32;
        s.ranges[0] = 0.25; // -180° = sonar 4's 180°
        ring.record_scan("/scan", &s, 0.0).unwrap();
        let (r, _) = ring.readings().unwrap();
        assert!((r[4] - 0.25).abs() < 1e-6 && (r[0] - 0.9).abs() < 1e-6, "{r:?}");
    }

    #[test]
    fn an_eight_ray_scan_as_lfdnav_ros_bags_write_it_is_the_ring_itself() {
        let mut ring = SonarRing::new(default_bearings(), 2f64.to_radians(), 0.5);
        let inc = std::f32::consts::FRAC_PI_4;
        let s = LaserScan {
            angle_increment: inc,
            angle_max: 7.0 * inc,
            range_max: 3.5,
            ranges: vec![0.1, 0.2, 0.3, 0.4, 0.45, f32::INFINITY, 0.05, 0.5],
            ..LaserScan::default()
        };
        ring.record_scan("/scan", &s, 0.0).unwrap();
        let (r, _) = ring.readings().unwrap();
        let want = [0.1, 0.2, 0.3, 0.4, 0.45, 0.5, 0.05, 0.5];
        assert!(r.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-6), "{r:?}");
    }

    #[test]
    fn a_front_only_scan_does_not_fit_the_ring() {
        let mut ring = SonarRing::new(default_bearings(), 0.0, 0.5);
        let mut s = scan(180, 1.0);
        s.angle_min = (-PI / 2.0) as f32;
        s.angle_increment = (PI / 180.0) as f32;
        s.angle_max = (PI / 2.0 - PI / 180.0) as f32;
        let e = ring.record_scan("/scan", &s, 0.0).unwrap_err();
        assert!(matches!(e, ReadingError::BearingNotCovered { index: 2, .. }), "{e}");
        assert!(ring.readings().is_none());
    }

    #[test]
    fn malformed_scans_and_ranges_are_refused_naming_the_topic() {
        let mut ring = SonarRing::new(default_bearings(), 0.0, 0.5);
        let mut s = scan(360, 1.0);
        s.ranges.truncate(100);
        let e = ring.record_scan("/scan", &s, 0.0).unwrap_err().to_string();
        assert!(e.starts_with("/scan: not a scan: 100 rays"), "{e}");
        let nan = Range { range: f32::NAN, max_range: 4.0, ..Range::default() };
        let e = ring.record_range(0, "/sonar_0", &nan, 0.0).unwrap_err().to_string();
        assert!(e.starts_with("/sonar_0: range NaN"), "{e}");
    }

    #[test]
    fn a_sensor_shorter_than_the_model_does_not_fit() {
        let mut ring = SonarRing::new(default_bearings(), 0.0, 5.0);
        let e = ring.record_scan("/scan", &scan(360, 1.0), 0.0).unwrap_err();
        assert!(matches!(e, ReadingError::TooShort { .. }), "{e}");
    }

    #[test]
    fn ranges_fill_the_ring_one_sonar_at_a_time_and_the_oldest_is_the_age() {
        let mut ring = SonarRing::new(default_bearings(), 0.0, 0.5);
        let msg = |range| Range { range, min_range: 0.02, max_range: 4.0, ..Range::default() };
        for k in 0..7 {
            ring.record_range(k, "/sonar", &msg(0.3), k as f64).unwrap();
            assert!(ring.readings().is_none());
        }
        ring.record_range(7, "/sonar", &msg(f32::INFINITY), 9.0).unwrap();
        ring.record_range(6, "/sonar", &msg(0.01), 9.0).unwrap();
        let (r, oldest) = ring.readings().unwrap();
        assert_eq!((r[7], r[6], oldest), (0.5, 0.0, 0.0));
        assert!((r[0] - 0.3).abs() < 1e-6);
        ring.clear();
        assert!(ring.readings().is_none());
    }
}
