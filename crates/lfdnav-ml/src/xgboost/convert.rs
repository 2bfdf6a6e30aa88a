//! From the serde schema of an XGBoost model to an [`XgboostBooster`], checking everything.

use super::schema::{GradientBooster, JsonTree, ModelFile};
use super::{XgboostBooster, XgboostObjective};
use crate::boost::tree::{Node, TreeArena};
use crate::error::{MlError, Result};

fn bad(message: String) -> MlError {
    MlError::InvalidModel { path: None, message }
}

fn parse_count(text: &str, place: &str) -> Result<usize> {
    text.trim().parse::<usize>().map_err(|_| bad(format!("{place}: {text:?} is not a non-negative integer")))
}

/// `base_score` as one value or a `[a,b,…]` vector, each finite.
fn parse_base_score(text: &str) -> Result<Vec<f64>> {
    const PLACE: &str = "learner.learner_model_param.base_score";
    let t = text.trim();
    let inner = t.strip_prefix('[').and_then(|s| s.strip_suffix(']'));
    let parts: Vec<&str> = match inner {
        Some(s) => s.split(',').collect(),
        None => vec![t],
    };
    parts
        .iter()
        .map(|p| {
            p.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("{PLACE}: {text:?} is not a number or a list of numbers")))
        })
        .collect()
}

/// The base margin of each output from `base_score` (probability space for logistic).
fn base_margin(objective: XgboostObjective, scores: &[f64], n_outputs: usize) -> Result<Vec<f32>> {
    const PLACE: &str = "learner.learner_model_param.base_score";
    let scores: Vec<f64> = match scores.len() {
        1 => vec![scores[0]; n_outputs],
        n if n == n_outputs => scores.to_vec(),
        n => return Err(bad(format!("{PLACE}: {n} values for {n_outputs} outputs"))),
    };
    scores
        .iter()
        .map(|&s| match objective {
            XgboostObjective::BinaryLogistic => {
                if s > 0.0 && s < 1.0 {
                    Ok((-(1.0 / s - 1.0).ln()) as f32)
                } else {
                    Err(bad(format!("{PLACE}: {s} is not a probability in (0, 1) for binary:logistic")))
                }
            }
            _ => Ok(s as f32),
        })
        .collect()
}

/// Converts one tree into arena order (children of a split adjacent, breadth first).
fn convert_tree(model_place: &str, t: usize, tree: &JsonTree, n_features: usize) -> Result<Vec<Node>> {
    let place = format!("{model_place}.trees[{t}]");
    let n = parse_count(&tree.tree_param.num_nodes, &format!("{place}.tree_param.num_nodes"))?;
    if let Some(s) = &tree.tree_param.size_leaf_vector
        && parse_count(s, &format!("{place}.tree_param.size_leaf_vector"))? > 1
    {
        return Err(bad(format!(
                "{place}.tree_param.size_leaf_vector: vector leaves (multi_strategy=multi_output_tree) are not supported"
            )));
    }
    if n == 0 {
        return Err(bad(format!("{place}.tree_param.num_nodes: a tree needs at least one node")));
    }
    let lens = [
        ("left_children", tree.left_children.len()),
        ("right_children", tree.right_children.len()),
        ("split_indices", tree.split_indices.len()),
        ("split_conditions", tree.split_conditions.len()),
        ("default_left", tree.default_left.len()),
    ];
    for (name, len) in lens {
        if len != n {
            return Err(bad(format!("{place}.{name}: {len} entries for num_nodes = {n}")));
        }
    }
    if !tree.split_type.is_empty() && tree.split_type.len() != n {
        return Err(bad(format!(
            "{place}.split_type: {} entries for num_nodes = {n}",
            tree.split_type.len()
        )));
    }
    if let Some(j) = tree.split_type.iter().position(|&s| s != 0) {
        return Err(bad(format!("{place}.split_type[{j}]: categorical splits are not supported")));
    }
    if !tree.categories.is_empty() {
        return Err(bad(format!("{place}.categories: categorical splits are not supported")));
    }
    // Old index → new index, filled breadth first from the root.
    let mut new_index = vec![u32::MAX; n];
    let mut order: Vec<usize> = vec![0];
    new_index[0] = 0;
    let mut nodes: Vec<Node> = vec![Node::leaf(0.0, 0)];
    let mut k = 0;
    while k < order.len() {
        let j = order[k];
        let at = new_index[j];
        let cond = tree.split_conditions[j];
        if !cond.is_finite() || cond.abs() > f32::MAX as f64 {
            return Err(bad(format!("{place}.split_conditions[{j}]: {cond} is not a finite f32")));
        }
        let (l, r) = (tree.left_children[j], tree.right_children[j]);
        if l == -1 && r == -1 {
            nodes[at as usize] = Node::leaf(cond as f32, at);
        } else {
            if l == r {
                return Err(bad(format!("{place}.right_children[{j}]: both children are node {r}")));
            }
            for (name, c) in [("left_children", l), ("right_children", r)] {
                if c <= j as i64 || c >= n as i64 {
                    return Err(bad(format!(
                        "{place}.{name}[{j}]: child {c} is not after its parent and below num_nodes = {n}"
                    )));
                }
                if new_index[c as usize] != u32::MAX {
                    return Err(bad(format!("{place}.{name}[{j}]: node {c} already has a parent")));
                }
            }
            let f = tree.split_indices[j];
            if f < 0 || f as usize >= n_features {
                return Err(bad(format!(
                    "{place}.split_indices[{j}]: feature {f} is not below num_feature = {n_features}"
                )));
            }
            let dl = match &tree.default_left[j] {
                serde_json::Value::Bool(b) => *b,
                serde_json::Value::Number(v) if v.as_u64() == Some(0) => false,
                serde_json::Value::Number(v) if v.as_u64() == Some(1) => true,
                v => return Err(bad(format!("{place}.default_left[{j}]: {v} is not 0, 1 or a boolean"))),
            };
            let left = nodes.len() as u32;
            nodes[at as usize] = Node::split(f as u32, cond as f32, dl, left);
            for (c, idx) in [(l as usize, left), (r as usize, left + 1)] {
                new_index[c] = idx;
                order.push(c);
                nodes.push(Node::leaf(0.0, idx));
            }
        }
        k += 1;
    }
    Ok(nodes)
}

/// Checks and converts a parsed model file.
pub(super) fn convert(file: ModelFile) -> Result<XgboostBooster> {
    let learner = file.learner;
    let objective = match learner.objective.name.as_str() {
        "multi:softprob" => XgboostObjective::MultiSoftprob,
        "multi:softmax" => XgboostObjective::MultiSoftmax,
        "binary:logistic" => XgboostObjective::BinaryLogistic,
        "reg:squarederror" => XgboostObjective::RegSquaredError,
        other => return Err(bad(format!("learner.objective.name: objective {other:?} is not supported"))),
    };
    let mp = &learner.learner_model_param;
    let n_features = parse_count(&mp.num_feature, "learner.learner_model_param.num_feature")?;
    if n_features == 0 {
        return Err(bad("learner.learner_model_param.num_feature: must be at least 1".into()));
    }
    if let Some(t) = &mp.num_target
        && parse_count(t, "learner.learner_model_param.num_target")? > 1
    {
        return Err(bad(
            "learner.learner_model_param.num_target: multi-target models are not supported".into()
        ));
    }
    let num_class = match &mp.num_class {
        Some(c) => parse_count(c, "learner.learner_model_param.num_class")?,
        None => 0,
    };
    let n_outputs = match objective {
        XgboostObjective::MultiSoftprob | XgboostObjective::MultiSoftmax => {
            if !(2..=crate::MAX_CLASSES).contains(&num_class) {
                return Err(bad(format!(
                    "learner.learner_model_param.num_class: {num_class} classes for {}",
                    objective.name()
                )));
            }
            num_class
        }
        _ => 1,
    };
    let base = base_margin(objective, &parse_base_score(&mp.base_score)?, n_outputs)?;
    let (model, weights, model_place) = match learner.gradient_booster {
        GradientBooster::GbTree { model } => (model, None, "learner.gradient_booster.model"),
        GradientBooster::Dart { gbtree, weight_drop } => {
            (gbtree.model, Some(weight_drop), "learner.gradient_booster.gbtree.model")
        }
        GradientBooster::GbLinear {} => {
            return Err(bad("learner.gradient_booster.name: gblinear is not supported".into()))
        }
    };
    let n_trees = model.trees.len();
    if model.tree_info.len() != n_trees {
        return Err(bad(format!(
            "{model_place}.tree_info: {} entries for {n_trees} trees",
            model.tree_info.len()
        )));
    }
    if let Some(w) = &weights {
        if w.len() != n_trees {
            return Err(bad(format!(
                "learner.gradient_booster.weight_drop: {} entries for {n_trees} trees",
                w.len()
            )));
        }
        if let Some(i) = w.iter().position(|v| !v.is_finite()) {
            return Err(bad(format!("learner.gradient_booster.weight_drop[{i}]: {} is not finite", w[i])));
        }
    }
    let mut arena = TreeArena::new();
    for (t, tree) in model.trees.iter().enumerate() {
        let group = model.tree_info[t];
        if group < 0 || group as usize >= n_outputs {
            return Err(bad(format!("{model_place}.tree_info[{t}]: group {group} is not below {n_outputs}")));
        }
        let nodes = convert_tree(model_place, t, tree, n_features)?;
        let w = weights.as_ref().map_or(1.0, |w| w[t] as f32);
        arena.push_tree(&nodes, group as u32, w);
    }
    let booster = XgboostBooster { objective, n_features, base_margin: base, arena };
    booster.validate()?;
    Ok(booster)
}
