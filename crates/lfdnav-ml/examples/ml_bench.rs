//! Trains one learner on a CSV and prints one JSON line of measurements.
//!
//! ```text
//! cargo run --release -p lfdnav-ml --example ml_bench -- TRAIN.csv --test TEST.csv \
//!     [--label COL] [--model rf|bag|ada|tree] [--n-estimators N] [--max-depth D]
//!     [--min-samples-leaf N] [--max-features sqrt|log2|all|N|F] [--criterion gini|entropy]
//!     [--learning-rate F] [--seed S] [--max-train N] [--save MODEL.json | --load MODEL.json]
//! ```
//! Models: ours `rf`, `bag`, `ada`, `tree`, `gb` (gradient boosting: `--n-estimators` rounds,
//! default 100, `--max-depth` default 6, `--learning-rate` default 0.3); peers `smartcore-rf`
//! (smartcore's random forest, 100 trees) and `linfa-tree` (linfa-trees' decision tree).
//! `--max-train N` fits on the first N training rows only (for slow peers). `--save` writes our
//! fitted model as JSON; `--load` reads one instead of fitting (then `fit_s` is the load time).
//!
//! The CSV has a header; the label column (the last, or `--label` by name or index) holds
//! integer class labels. Output keys: `model`, `fit_s`, `accuracy`, `predict_row_us` (median of
//! single-row predictions over up to 5000 test rows, best of 3 passes), `batch_rows_per_s`,
//! `peak_rss_mb` (`VmHWM`), `n_train`, `n_test`, `file_mb` (the size of the `--save` or
//! `--load` file, else `null`) and `model_mb`: with `--load`, the growth of the resident set
//! (`VmRSS`) from loading the model (the model with its inference layouts, loaded into a
//! fresh heap), else `null`.

use std::time::Instant;

use lfdnav_ml::boost::GradientBoostingParams;
use lfdnav_ml::ensemble::{AdaBoostParams, BaggingParams, RandomForestParams};
use lfdnav_ml::persist::{self, Model};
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
    learning_rate: Option<f64>,
    seed: u64,
    max_train: Option<usize>,
    save: Option<String>,
    load: Option<String>,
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
        learning_rate: None,
        seed: 0,
        max_train: None,
        save: None,
        load: None,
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
            "--learning-rate" => a.learning_rate = Some(val()?.parse().map_err(|e| format!("{e}"))?),
            "--max-train" => a.max_train = Some(val()?.parse().map_err(|e| format!("{e}"))?),
            "--save" => a.save = Some(val()?),
            "--load" => a.load = Some(val()?),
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
    status_mb("VmHWM:")
}

/// A `kB` line of `/proc/self/status`, in MB.
fn status_mb(key: &str) -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with(key)).map(|l| l.to_string()))
        .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse::<f64>().ok()))
        .map(|kb| kb / 1024.0)
        .unwrap_or(f64::NAN)
}

/// Predicts the classes of `n` row-major rows.
type PredictRows = Box<dyn Fn(&[f32], usize) -> Vec<usize> + Send + Sync>;

/// A peer's model behind our [`Classifier`] trait, predicting through the peer's own API (its
/// probabilities are one-hot: neither peer exposes them for every model here).
struct Peer {
    n_features: usize,
    n_classes: usize,
    predict_rows: PredictRows,
}

impl Classifier for Peer {
    fn n_features(&self) -> usize {
        self.n_features
    }
    fn n_classes(&self) -> usize {
        self.n_classes
    }
    fn predict_proba_row(&self, row: &[f32], out: &mut [f32]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        out[(self.predict_rows)(row, 1)[0]] = 1.0;
    }
    fn predict_row(&self, row: &[f32]) -> usize {
        (self.predict_rows)(row, 1)[0]
    }
    fn predict(&self, x: lfdnav_ml::FeaturesView<'_>) -> lfdnav_ml::Result<Vec<usize>> {
        Ok((self.predict_rows)(x.as_slice(), x.n_rows()))
    }
}

fn smartcore_forest(train: &Dataset, n_trees: usize, seed: u64) -> Result<Peer, String> {
    use smartcore::ensemble::random_forest_classifier::{
        RandomForestClassifier, RandomForestClassifierParameters,
    };
    use smartcore::linalg::basic::matrix::DenseMatrix;
    let rows: Vec<Vec<f32>> = train.features().rows().map(|r| r.to_vec()).collect();
    let x = DenseMatrix::from_2d_vec(&rows).map_err(|e| e.to_string())?;
    let params = RandomForestClassifierParameters::default().with_n_trees(n_trees as u16).with_seed(seed);
    let model =
        RandomForestClassifier::fit(&x, &train.labels().to_vec(), params).map_err(|e| e.to_string())?;
    let nf = train.n_features();
    Ok(Peer {
        n_features: nf,
        n_classes: train.n_classes(),
        predict_rows: Box::new(move |flat, n| {
            let rows: Vec<Vec<f32>> = flat.chunks(nf).take(n).map(|r| r.to_vec()).collect();
            let x = DenseMatrix::from_2d_vec(&rows).expect("rows of equal width");
            let y: Vec<u32> = model.predict(&x).expect("smartcore predicts");
            y.into_iter().map(|c| c as usize).collect()
        }),
    })
}

fn linfa_tree(train: &Dataset) -> Result<Peer, String> {
    use linfa::traits::{Fit as _, Predict as _};
    let nf = train.n_features();
    let x = ndarray::Array2::from_shape_vec((train.n_rows(), nf), train.features().as_slice().to_vec())
        .map_err(|e| e.to_string())?;
    let y = ndarray::Array1::from_iter(train.labels().iter().map(|&l| l as usize));
    let model =
        linfa_trees::DecisionTree::params().fit(&linfa::Dataset::new(x, y)).map_err(|e| e.to_string())?;
    Ok(Peer {
        n_features: nf,
        n_classes: train.n_classes(),
        predict_rows: Box::new(move |flat, n| {
            let x = ndarray::Array2::from_shape_vec((n, nf), flat[..n * nf].to_vec()).expect("n rows");
            model.predict(&x).to_vec()
        }),
    })
}

fn run() -> Result<(), String> {
    let a = parse_args()?;
    let (mut x, nf, mut y) = read_csv(&a.train, a.label.as_deref())?;
    if let Some(cap) = a.max_train {
        x.truncate(cap.min(y.len()) * nf);
        y.truncate(cap);
    }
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
    let mut model_mb = f64::NAN;
    let ours: Option<Model> = match (a.load.as_deref(), a.model.as_str()) {
        (Some(path), _) => {
            let before = status_mb("VmRSS:");
            let m = persist::load(std::path::Path::new(path)).map_err(err)?;
            model_mb = status_mb("VmRSS:") - before;
            Some(m)
        }
        (None, "rf") => {
            let mut p = RandomForestParams::default()
                .n_estimators(a.n_estimators.unwrap_or(100))
                .criterion(a.criterion)
                .max_depth(a.max_depth)
                .min_samples_leaf(a.min_samples_leaf)
                .seed(a.seed);
            if let Some(m) = a.max_features {
                p = p.max_features(m);
            }
            Some(p.check().map_err(err)?.fit(&train).map_err(err)?.into())
        }
        (None, "tree") => {
            let t = tree.max_features(a.max_features.unwrap_or(MaxFeatures::All));
            Some(t.check().map_err(err)?.fit(&train).map_err(err)?.into())
        }
        (None, "bag") => {
            let base = tree.max_features(a.max_features.unwrap_or(MaxFeatures::All)).check().map_err(err)?;
            let p = BaggingParams::new(base).n_estimators(a.n_estimators.unwrap_or(10)).seed(a.seed);
            Some(p.check().map_err(err)?.fit(&train).map_err(err)?.into())
        }
        (None, "ada") => {
            let base = tree
                .max_depth(Some(a.max_depth.unwrap_or(1)))
                .max_features(a.max_features.unwrap_or(MaxFeatures::All))
                .check()
                .map_err(err)?;
            let p = AdaBoostParams::new(base)
                .n_estimators(a.n_estimators.unwrap_or(50))
                .learning_rate(a.learning_rate.unwrap_or(1.0))
                .seed(a.seed);
            Some(p.check().map_err(err)?.fit(&train).map_err(err)?.into())
        }
        (None, "gb") => {
            let p = GradientBoostingParams {
                n_rounds: a.n_estimators.unwrap_or(100),
                max_depth: a.max_depth.unwrap_or(6),
                learning_rate: a.learning_rate.unwrap_or(0.3) as f32,
                seed: a.seed,
                ..Default::default()
            };
            Some(p.check().map_err(err)?.fit(&train).map_err(err)?.into())
        }
        (None, "smartcore-rf" | "linfa-tree") => None,
        (None, m) => {
            return Err(format!("unknown model {m} (rf, bag, ada, tree, gb, smartcore-rf, linfa-tree)"))
        }
    };
    let fit_s = t0.elapsed().as_secs_f64();
    if let (Some(m), Some(path)) = (&ours, &a.save) {
        // A bench output, written directly (the atomic path writer is `lfdnav::model_file`).
        let file = std::fs::File::create(path).map_err(|e| format!("{path}: {e}"))?;
        persist::write_model(m, &mut std::io::BufWriter::new(file), persist::gzip_for(path.as_ref()))
            .map_err(|e| format!("{path}: {e}"))?;
    }
    let file_mb = match a.save.as_ref().or(a.load.as_ref()) {
        Some(p) => std::fs::metadata(p).map_err(|e| e.to_string())?.len() as f64 / 1e6,
        None => f64::NAN,
    };
    let ours_model = ours.is_some();
    let model: Box<dyn Classifier> = match ours {
        Some(m) => Box::new(m),
        None if a.model == "smartcore-rf" => {
            Box::new(smartcore_forest(&train, a.n_estimators.unwrap_or(100), a.seed)?)
        }
        None => Box::new(linfa_tree(&train)?),
    };
    let fit_s = if ours_model { fit_s } else { t0.elapsed().as_secs_f64() };

    let view = lfdnav_ml::FeaturesView::new(&tx, nf).map_err(err)?;
    let t1 = Instant::now();
    let pred = model.predict(view).map_err(err)?;
    let batch_s = t1.elapsed().as_secs_f64();
    let correct = pred.iter().zip(&ty).filter(|&(&p, &t)| classes.get(p) == Some(&t)).count();
    let accuracy = correct as f64 / ty.len() as f64;

    // Median single-row latency over up to 5000 rows, best of 3 passes (a shared machine).
    let n_single = view.n_rows().min(5000);
    let mut sink = 0usize;
    let mut median_us = f64::INFINITY;
    for _ in 0..3 {
        let mut times: Vec<f64> = Vec::with_capacity(n_single);
        for i in 0..n_single {
            let row = view.row(i);
            let t = Instant::now();
            sink = sink.wrapping_add(model.predict_row(std::hint::black_box(row)));
            times.push(t.elapsed().as_secs_f64() * 1e6);
        }
        times.sort_by(|a, b| a.total_cmp(b));
        median_us = median_us.min(times[times.len() / 2]);
    }
    std::hint::black_box(sink);
    println!(
        "{{\"model\":\"{}\",\"fit_s\":{fit_s:.4},\"accuracy\":{accuracy:.5},\"predict_row_us\":{median_us:.3},\
         \"batch_rows_per_s\":{:.0},\"peak_rss_mb\":{:.1},\"n_train\":{},\"n_test\":{},\
         \"model_mb\":{},\"file_mb\":{}}}",
        a.model,
        view.n_rows() as f64 / batch_s,
        peak_rss_mb(),
        train.n_rows(),
        view.n_rows(),
        json_number(model_mb),
        json_number(file_mb)
    );
    Ok(())
}

/// `x` with one decimal, or `null` when it is not a number.
fn json_number(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.1}")
    } else {
        "null".into()
    }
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
