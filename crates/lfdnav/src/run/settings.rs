//! Typed settings shared by the protocols, the model files' needs and the front ends: the sonar
//! model of a range, the robot and map reading, and the serde form of settings written as text.
//!
//! A setting is parsed once, where its text enters (clap's value parser, serde when Python or a
//! JSON config gives it); the config structs hold the typed value. What a type cannot check alone
//! (a range between two settings, a count limit) is checked by the protocol's `check`, and its
//! error names the setting by its neutral name ([`crate::Error::Setting`]).

use crate::error::{Error, Result};
use lfdnav_core::{SonarConfig, SonarNoise};

/// The sonar model of a setting `sonar_range`: the default one with `range` as its maximum range
/// when given. An error names the setting `sonar_range`.
///
/// ```
/// let s = lfdnav::run::settings::sonar_config(Some(5.0)).unwrap();
/// assert_eq!(s.max_range, 5.0);
/// let e = lfdnav::run::settings::sonar_config(Some(-1.0)).unwrap_err().to_string();
/// assert!(e.starts_with("sonar_range"), "{e}");
/// ```
pub fn sonar_config(range: Option<f32>) -> Result<SonarConfig> {
    let mut s = SonarConfig::default();
    if let Some(r) = range {
        s.max_range = r;
    }
    if s.check().is_err() {
        return Err(Error::setting(
            "sonar_range",
            format!("{}: must be a number of cells above 0", s.max_range),
        ));
    }
    Ok(s)
}

/// The command-line help of the settings several protocols and commands share, written once:
/// the settings structs' `clap` attributes and the front ends' shared flag groups read them.
pub mod help {
    /// `robot_radius`.
    pub const ROBOT_RADIUS: &str = "The robot's radius: cells (`2.5`), or metres with an `m` (`0.105m`) on maps with a resolution (ROS .yaml). Its centre keeps more than R from every obstacle's centre and from the map's edge (0: the point robot)";
    /// `unknown`.
    pub const UNKNOWN: &str = "Unknown cells of ROS maps: `blocked` (as the outside of the map) or `free`";
    /// `sonar_range`.
    pub const SONAR_RANGE: &str = "Maximum sonar range R in cells (default 10, the paper's). `train` records it in the model file (give the range the demonstrations were sensed with); `eval` uses the model's range and refuses another";
    /// `restarts`.
    pub const RESTARTS: &str = "Extra expert runs per training route from random poses near its optimal path";
    /// `sonar_noise` of the commands that drive episodes (`eval`, `demos`).
    pub const SONAR_NOISE: &str =
        "Sonar noise: a preset (clean, indoor, harsh) or key=value pairs (docs/sonar-noise.md)";
    /// `maps` of a protocol: the folder of the training and validation sets.
    pub const PROTOCOL_MAPS: &str =
        "Folder holding `train/` and `validation/` map sets (default: the shipped ones, built in)";
    /// `models` of `robustness` and `unseen`.
    pub const DAGGER_FOLDER: &str =
        "Use `bc.json` and `model.json` from this `lfdnav dagger --out` folder instead of training";
}

/// Checks a sonar noise model given as setting `setting` (`sonar_noise`): weights in `0..=1`
/// summing to at most 1, σ's and rates finite and not negative. An error names the setting.
///
/// ```
/// use lfdnav::core::SonarNoise;
/// lfdnav::run::settings::check_sonar_noise("sonar_noise", &SonarNoise::INDOOR).unwrap();
/// let bad = SonarNoise { max: 0.7, rand: 0.7, ..SonarNoise::CLEAN };
/// let e = lfdnav::run::settings::check_sonar_noise("sonar_noise", &bad).unwrap_err().to_string();
/// assert!(e.starts_with("sonar_noise"), "{e}");
/// ```
pub fn check_sonar_noise(setting: &'static str, noise: &SonarNoise) -> Result<()> {
    noise.check().map_err(|e| Error::setting(setting, format!("{noise}: {e}")))
}

/// A setting written as text in serde (JSON, Python): serialised with `Display`, read with
/// `FromStr`, so `"constant:0.5"` stays that text in every config and results file.
pub mod text {
    use std::fmt::Display;
    use std::str::FromStr;

    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes `value` as its `Display` text.
    pub fn serialize<T: Display, S: Serializer>(value: &T, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(value)
    }

    /// Reads a value from its text.
    pub fn deserialize<'de, T, D>(d: D) -> Result<T, D::Error>
    where
        T: FromStr,
        T::Err: Display,
        D: Deserializer<'de>,
    {
        let text = String::deserialize(d)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

/// A [`lfdnav_core::Length`] setting in serde: text (`"0.105m"`, `"2.5"`) or a number of cells
/// (`2.5`, from Python or JSON); written as text.
pub mod length {
    use serde::{Deserialize, Deserializer, Serializer};

    use lfdnav_core::Length;

    /// Writes the length as its text (`2.5`, `0.105m`).
    pub fn serialize<S: Serializer>(value: &Length, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(value)
    }

    /// Reads a length from text or a number of cells.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Length, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Text {
            Number(f64),
            Text(String),
        }
        let text = match Text::deserialize(d)? {
            Text::Number(v) => v.to_string(),
            Text::Text(s) => s,
        };
        text.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    use lfdnav_core::dagger::BetaSchedule;
    use lfdnav_core::Length;

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct Both {
        #[serde(with = "super::text")]
        beta: BetaSchedule,
        #[serde(with = "super::length")]
        radius: Length,
    }

    #[test]
    fn text_settings_round_trip_and_refuse_bad_text() {
        let b: Both = serde_json::from_str(r#"{"beta": "exp:0.5", "radius": 2.5}"#).unwrap();
        assert_eq!(b, Both { beta: BetaSchedule::Exponential(0.5), radius: Length::Cells(2.5) });
        let text = serde_json::to_string(&b).unwrap();
        assert_eq!(text, r#"{"beta":"exp:0.5","radius":"2.5"}"#);
        assert_eq!(serde_json::from_str::<Both>(&text).unwrap(), b);
        let m: Both = serde_json::from_str(r#"{"beta": "linear", "radius": "0.1m"}"#).unwrap();
        assert_eq!(m.radius, Length::Metres(0.1));
        let e = serde_json::from_str::<Both>(r#"{"beta": "sigmoid", "radius": 0}"#).unwrap_err();
        assert!(e.to_string().contains("sigmoid"), "{e}");
        assert!(serde_json::from_str::<Both>(r#"{"beta": "linear", "radius": -1}"#).is_err());
    }
}
