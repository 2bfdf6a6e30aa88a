//! The parts of XGBoost's JSON model format (`Booster.save_model("m.json")`, 1.x to 3.x) that
//! prediction needs, as serde types. Numbers XGBoost writes as strings (`dmlc::Parameter`
//! fields such as `num_class`) stay strings here and are parsed with their JSON place.

use serde::Deserialize;

/// The whole file.
#[derive(Debug, Deserialize)]
pub struct ModelFile {
    /// The learner.
    pub learner: Learner,
    /// `[major, minor, patch]` of the XGBoost that wrote the file.
    #[serde(default)]
    pub version: Vec<i64>,
}

/// `learner`.
#[derive(Debug, Deserialize)]
pub struct Learner {
    /// `learner.objective`.
    pub objective: Objective,
    /// `learner.learner_model_param`.
    pub learner_model_param: LearnerModelParam,
    /// `learner.gradient_booster`: `gbtree`, `dart` (or `gblinear`, refused).
    pub gradient_booster: GradientBooster,
}

/// `learner.objective`: only the name matters for prediction.
#[derive(Debug, Deserialize)]
pub struct Objective {
    /// `multi:softprob`, `binary:logistic`, ...
    pub name: String,
}

/// `learner.learner_model_param`.
#[derive(Debug, Deserialize)]
pub struct LearnerModelParam {
    /// A scalar (`"5E-1"`) or, from 3.1, a vector (`"[5E-1,5E-1]"`), in the objective's
    /// output space.
    pub base_score: String,
    /// Number of classes (`"0"` for non-multi-class objectives).
    #[serde(default)]
    pub num_class: Option<String>,
    /// Number of input features.
    pub num_feature: String,
    /// Number of targets (2.0+); more than one is refused.
    #[serde(default)]
    pub num_target: Option<String>,
}

/// `learner.gradient_booster`, tagged by `name`.
#[derive(Debug, Deserialize)]
#[serde(tag = "name")]
pub enum GradientBooster {
    /// A plain tree ensemble.
    #[serde(rename = "gbtree")]
    GbTree {
        /// Its model.
        model: GbTreeModel,
    },
    /// Dropout trees: a gbtree and one weight per tree.
    #[serde(rename = "dart")]
    Dart {
        /// The inner gbtree.
        gbtree: DartInner,
        /// Weight of each tree.
        weight_drop: Vec<f64>,
    },
    /// The linear booster (not supported).
    #[serde(rename = "gblinear")]
    GbLinear {},
}

/// `gradient_booster.gbtree` inside a dart booster.
#[derive(Debug, Deserialize)]
pub struct DartInner {
    /// Its model.
    pub model: GbTreeModel,
}

/// `gradient_booster.model`.
#[derive(Debug, Deserialize)]
pub struct GbTreeModel {
    /// The trees.
    pub trees: Vec<JsonTree>,
    /// The output group (class) of each tree.
    pub tree_info: Vec<i64>,
}

/// `trees[i].tree_param`.
#[derive(Debug, Deserialize)]
pub struct TreeParam {
    /// Number of nodes (a string).
    pub num_nodes: String,
    /// Leaf vector size (a string); above 1 means vector leaves (refused).
    #[serde(default)]
    pub size_leaf_vector: Option<String>,
}

/// `trees[i]`: parallel arrays, one entry per node.
#[derive(Debug, Deserialize)]
pub struct JsonTree {
    /// Tree parameters.
    pub tree_param: TreeParam,
    /// Left child of each node, -1 at leaves.
    pub left_children: Vec<i64>,
    /// Right child of each node, -1 at leaves.
    pub right_children: Vec<i64>,
    /// Split feature of each node.
    pub split_indices: Vec<i64>,
    /// Threshold of each split; the leaf value at leaves.
    pub split_conditions: Vec<f64>,
    /// Whether missing values go left (0/1 or booleans).
    pub default_left: Vec<serde_json::Value>,
    /// 0 numerical, 1 categorical (1.6+).
    #[serde(default)]
    pub split_type: Vec<i64>,
    /// Categories of categorical splits (refused when non-empty).
    #[serde(default)]
    pub categories: Vec<i64>,
}
