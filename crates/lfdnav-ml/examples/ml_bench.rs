//! Trains one learner on a CSV and prints one JSON line of measurements.
//!
//! ```text
//! cargo run --release -p lfdnav-ml --example ml_bench -- TRAIN.csv --test TEST.csv \
//!     [--label COL] [--model rf|bag|ada|tree] [--n-estimators N] [--max-depth D]
//!     [--min-samples-leaf N] [--max-features sqrt|log2|all|N|F] [--criterion gini|entropy]
//!     [--learning-rate F] [--seed S]
//! ```
//! The CSV has a header; the label column (the last, or `--label` by name or index) holds
//! integer class labels. Output keys: `model`, `fit_s`, `accuracy`, `predict_row_us` (median of
//! single-row predictions over up to 5000 test rows), `batch_rows_per_s`, `peak_rss_mb`
//! (`VmHWM`).

use std::time::Instant;

use lfdnav_ml::ensemble::{AdaBoostParams, BaggingParams, RandomForestParams};
use lfdnav_ml::tree::{Criterion, DecisionTreeParams, MaxFeatures};
use lfdnav_ml::{Classifier, Dataset, Fit};

struct Args {
    train: String,
    test: Option<String>,
    label: Option<String>,
    model: String,
    n_estimators: Option<usize>,
    max_depth: Option<usize>,
    min_samples_leaf: usize,
    max_features: Option<MaxFeatures>,
    criterion: Criterion,
    learning_rate: f64,
    seed: u64,
}

fn parse_args() -> Result<Args, String> {
    let mut it = std::env::args().skip(1);
    let mut a = Args {
        train: String::new(),
        test: None,
        label: None,
        model: "rf".into(),
        n_estimators: None,
        max_depth: None,
        min_samples_leaf: 1,
        max_features: None,
        criterion: Criterion::Gini,
        learning_rate: 1.0,
        seed: 0,
    };
    while let Some(arg) = it.next() {
        let mut val = || it.next().ok_or(format!("{arg} needs a value"));
        match arg.as_str() {
            "--test" => a.test = Some(val()?),
            "--label" => a.label = Some(val()?),
            "--model" => a.model = val()?,
            "--n-estimators" => a.n_estimators = Some(val()?.parse().map_err(|e| format!("{e}"))?),
            "--max-depth" => a.max_depth = Some(val()?.parse().map_err(|e| format!("{e}"))?),
            "--min-samples-leaf" => a.min_samples_leaf = val()?.parse().map_err(|e| format!("{e}"))?,
            "--learning-rate" => a.learning_rate = val()?.parse().map_err(|e| format!("{e}"))?,
            "--seed" => a.seed = val()?.parse().map_err(|e| format!("{e}"))?,
            "--criterion" => {
                a.criterion = match val()?.as_str() {
                    "gini" => Criterion::Gini,
                    "entropy" => Criterion::Entropy,
                    c => return Err(format!("unknown criterion {c}")),
                }
            }
            "--max-features" => {
                let v = val()?;
                a.max_features = Some(match v.as_str() {
                    "sqrt" => MaxFeatures::Sqrt,
                    "log2" => MaxFeatures::Log2,
                    "all" | "none" => MaxFeatures::All,
                    s if s.contains('.') => MaxFeatures::Fraction(s.parse().map_err(|e| format!("{e}"))?),
                    s => MaxFeatures::Count(s.parse().map_err(|e| format!("{e}"))?),
                })
            }
            s if !s.starts_with("--") && a.train.is_empty() => a.train = s.to_string(),
            s => return Err(format!("unknown argument {s}")),
        }
    }
    if a.train.is_empty() {
        return Err("usage: ml_bench TRAIN.csv [--test TEST.csv] [--model rf|bag|ada|tree] ...".into());
    }
    Ok(a)
}

/// Reads a CSV with a header into features, and integer labels from column `label`.
fn read_csv(path: &str, label: Option<&str>) -> Result<(Vec<f32>, usize, Vec<i64>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or(format!("{path}: empty"))?.split(',').collect();
    let col = match label {
        None => header.len() - 1,
        Some(l) => header
            .iter()
            .position(|h| h.trim() == l)
            .or_else(|| l.parse().ok())
            .ok_or(format!("{path}: no column {l}"))?,
    };
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for (i, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != header.len() {
            return Err(format!("{path}:{}: {} cells, header has {}", i + 2, cells.len(), header.len()));
        }
        for (j, c) in cells.iter().enumerate() {
            let v: f64 = c.trim().parse().map_err(|e| format!("{path}:{}:{}: {e}", i + 2, j + 1))?;
            if j == col {
                y.push(v as i64);
            } else {
                x.push(v as f32);
            }
        }
    }
    Ok((x, header.len() - 1, y))
}

fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("VmHWM:")).map(|l| l.to_string()))
        .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse::<f64>().ok()))
        .map(|kb| kb / 1024.0)
        .unwrap_or(f64::NAN)
}

fn run() -> Result<(), String> {
    let a = parse_args()?;
    let (x, nf, y) = read_csv(&a.train, a.label.as_deref())?;
    let mut classes: Vec<i64> = y.clone();
    classes.sort_unstable();
    classes.dedup();
    let code = |v: i64| classes.binary_search(&v).map(|c| c as u32);
    let labels: Vec<u32> = y.iter().map(|&v| code(v).unwrap()).collect();
    let train = Dataset::new(x, nf, labels, classes.len()).map_err(|e| e.to_string())?;
    let (tx, ty) = match &a.test {
        Some(p) => {
            let (tx, tnf, ty) = read_csv(p, a.label.as_deref())?;
            if tnf != nf {
                return Err(format!("{p}: {tnf} features, train has {nf}"));
            }
            (tx, ty)
        }
        None => (train.features().as_slice().to_vec(), y.clone()),
    };
    let tree = DecisionTreeParams::default()
        .criterion(a.criterion)
        .max_depth(a.max_depth)
        .min_samples_leaf(a.min_samples_leaf)
        .seed(a.seed);
    let err = |e: lfdnav_ml::MlError| e.to_string();
    let t0 = Instant::now();
    let model: Box<dyn Classifier> = match a.model.as_str() {
        "rf" => {
            let mut p = RandomForestParams::default()
                .n_estimators(a.n_estimators.unwrap_or(100))
                .criterion(a.criterion)
                .max_depth(a.max_depth)
                .min_samples_leaf(a.min_samples_leaf)
                .seed(a.seed);
            if let Some(m) = a.max_features {
                p = p.max_features(m);
            }
            Box::new(p.check().map_err(err)?.fit(&train).map_err(err)?)
        }
        "tree" => {
            let t = tree.max_features(a.max_features.unwrap_or(MaxFeatures::All));
            Box::new(t.check().map_err(err)?.fit(&train).map_err(err)?)
        }
        "bag" => {
            let base = tree.max_features(a.max_features.unwrap_or(MaxFeatures::All)).check().map_err(err)?;
            let p = BaggingParams::new(base).n_estimators(a.n_estimators.unwrap_or(10)).seed(a.seed);
            Box::new(p.check().map_err(err)?.fit(&train).map_err(err)?)
        }
        "ada" => {
            let base = tree
                .max_depth(Some(a.max_depth.unwrap_or(1)))
                .max_features(a.max_features.unwrap_or(MaxFeatures::All))
                .check()
                .map_err(err)?;
            let p = AdaBoostParams::new(base)
                .n_estimators(a.n_estimators.unwrap_or(50))
                .learning_rate(a.learning_rate)
                .seed(a.seed);
            Box::new(p.check().map_err(err)?.fit(&train).map_err(err)?)
        }
        m => return Err(format!("unknown model {m} (rf, bag, ada, tree)")),
    };
    let fit_s = t0.elapsed().as_secs_f64();

    let view = lfdnav_ml::FeaturesView::new(&tx, nf).map_err(err)?;
    let t1 = Instant::now();
    let pred = model.predict(view).map_err(err)?;
    let batch_s = t1.elapsed().as_secs_f64();
    let correct = pred.iter().zip(&ty).filter(|(&p, &t)| classes.get(p) == Some(&t)).count();
    let accuracy = correct as f64 / ty.len() as f64;

    let n_single = view.n_rows().min(5000);
    let mut times: Vec<f64> = Vec::with_capacity(n_single);
    let mut sink = 0usize;
    for i in 0..n_single {
        let row = view.row(i);
        let t = Instant::now();
        sink = sink.wrapping_add(model.predict_row(std::hint::black_box(row)));
        times.push(t.elapsed().as_secs_f64() * 1e6);
    }
    std::hint::black_box(sink);
    times.sort_by(|a, b| a.total_cmp(b));
    let median_us = times[times.len() / 2];
    println!(
        "{{\"model\":\"{}\",\"fit_s\":{fit_s:.4},\"accuracy\":{accuracy:.5},\"predict_row_us\":{median_us:.3},\
         \"batch_rows_per_s\":{:.0},\"peak_rss_mb\":{:.1},\"n_train\":{},\"n_test\":{}}}",
        a.model,
        view.n_rows() as f64 / batch_s,
        peak_rss_mb(),
        train.n_rows(),
        view.n_rows()
    );
    Ok(())
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ml_bench: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
