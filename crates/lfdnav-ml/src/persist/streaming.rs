//! [`Model`]'s deserializer: the internally tagged form (`{"kind":"random_forest",...}`) read in
//! one streaming pass.
//!
//! serde's derived internally tagged enums buffer a whole object in a generic value tree before
//! they look at the tag, which for a large forest takes many times the file's size (measured:
//! `docs/benchmarks.md`, "Loading a large model"). Files written by [`super::write_model`] put
//! `kind` first, so this deserializer reads that key and hands the rest of the same object
//! straight to the variant's own deserializer: loading then takes about the memory of the model
//! itself, and errors keep the parser's line and column. An object whose `kind` is not first
//! (edited by hand) is still read, through a `serde_json::Value`.

use std::fmt;

use serde::de::{self, value::MapAccessDeserializer, Deserializer, MapAccess, Visitor};
use serde::Deserialize;

use super::Model;

/// The `kind` tags, as written by `Model`'s serializer.
#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum Kind {
    DecisionTree,
    RandomForest,
    Bagging,
    AdaBoost,
    Voting,
    Pipeline,
    GradientBoosting,
    #[serde(rename = "xg_boost")]
    Xgboost,
}

impl Kind {
    /// Reads the variant `self` names from `d` (the rest of the model's object).
    fn read<'de, D: Deserializer<'de>>(self, d: D) -> Result<Model, D::Error> {
        Ok(match self {
            Kind::DecisionTree => Model::DecisionTree(Deserialize::deserialize(d)?),
            Kind::RandomForest => Model::RandomForest(Deserialize::deserialize(d)?),
            Kind::Bagging => Model::Bagging(Deserialize::deserialize(d)?),
            Kind::AdaBoost => Model::AdaBoost(Deserialize::deserialize(d)?),
            Kind::Voting => Model::Voting(Deserialize::deserialize(d)?),
            Kind::Pipeline => Model::Pipeline(Deserialize::deserialize(d)?),
            Kind::GradientBoosting => Model::GradientBoosting(Deserialize::deserialize(d)?),
            Kind::Xgboost => Model::Xgboost(Deserialize::deserialize(d)?),
        })
    }
}

struct ModelVisitor;

impl<'de> Visitor<'de> for ModelVisitor {
    type Value = Model;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a model object with a \"kind\"")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Model, A::Error> {
        let Some(first) = map.next_key::<String>()? else {
            return Err(de::Error::missing_field("kind"));
        };
        if first == "kind" {
            let kind: Kind = map.next_value()?;
            return kind.read(MapAccessDeserializer::new(map));
        }
        // `kind` further on: collect the object, then read it from the collected value.
        let mut object = serde_json::Map::new();
        object.insert(first, map.next_value()?);
        while let Some((key, value)) = map.next_entry::<String, serde_json::Value>()? {
            object.insert(key, value);
        }
        let kind = object.remove("kind").ok_or_else(|| de::Error::missing_field("kind"))?;
        let kind = Kind::deserialize(kind).map_err(de::Error::custom)?;
        kind.read(serde_json::Value::Object(object)).map_err(de::Error::custom)
    }
}

impl<'de> Deserialize<'de> for Model {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Model, D::Error> {
        d.deserialize_map(ModelVisitor)
    }
}
