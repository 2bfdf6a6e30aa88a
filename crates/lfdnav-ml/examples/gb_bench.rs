//! Trains gradient boosting on a CSV and prints one JSON line of timings.
//!
//! ```text
//! gb_bench TRAIN.csv --test TEST.csv [--rounds 100] [--depth 6] [--eta 0.3] [--seed 0] [--save M.json]
//! ```
//! `--save` writes the fitted model file (to compare the models of two builds).
//! Both CSVs: numeric feature columns, the last column the integer class label; a first line
//! that does not parse as numbers is taken as a header. Prints `fit_s`, `test_accuracy`,
//! `predict_row_us` (median single-row latency, best of 5 passes), `batch_rows_per_s` and `peak_rss_mb` (VmHWM).

use std::time::Instant;

use lfdnav_ml::boost::GradientBoostingParams;
use lfdnav_ml::{Classifier, Dataset, Fit};

fn read_csv(path: &str) -> Result<(Vec<f32>, usize, Vec<u32>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let (mut x, mut y, mut width) = (Vec::new(), Vec::new(), 0);
    for (ln, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let vals: Result<Vec<f64>, _> = line.split(',').map(|v| v.trim().parse::<f64>()).collect();
        let Ok(vals) = vals else {
            if ln == 0 {
                continue;
            }
            return Err(format!("{path}:{}: not numbers", ln + 1));
        };
        if width == 0 {
            width = vals.len();
        }
        if vals.len() != width || width < 2 {
            return Err(format!("{path}:{}: {} columns, expected {width}", ln + 1, vals.len()));
        }
        x.extend(vals[..width - 1].iter().map(|&v| v as f32));
        let label = vals[width - 1];
        if label < 0.0 || label.fract() != 0.0 {
            return Err(format!("{path}:{}: label {label} is not a class index", ln + 1));
        }
        y.push(label as u32);
    }
    Ok((x, width - 1, y))
}

fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut train = None;
    let mut test = None;
    let mut save = None;
    let mut params = GradientBoostingParams::default();
    let mut i = 0;
    while i < args.len() {
        let next = |i: usize| args.get(i + 1).cloned().ok_or(format!("{} needs a value", args[i]));
        match args[i].as_str() {
            "--test" => test = Some(next(i)?),
            "--rounds" => params.n_rounds = next(i)?.parse()?,
            "--depth" => params.max_depth = next(i)?.parse()?,
            "--eta" => params.learning_rate = next(i)?.parse()?,
            "--seed" => params.seed = next(i)?.parse()?,
            "--save" => save = Some(next(i)?),
            a if train.is_none() && !a.starts_with("--") => {
                train = Some(a.to_string());
                i += 1;
                continue;
            }
            a => return Err(format!("unknown argument {a}").into()),
        }
        i += 2;
    }
    let train = train.ok_or("usage: gb_bench TRAIN.csv --test TEST.csv")?;
    let test = test.ok_or("--test TEST.csv is required")?;
    let (x, nf, y) = read_csv(&train)?;
    let (tx, tnf, ty) = read_csv(&test)?;
    if tnf != nf {
        return Err(format!("{test} has {tnf} features, {train} has {nf}").into());
    }
    let n_classes = *y.iter().chain(&ty).max().unwrap_or(&0) as usize + 1;
    let data = Dataset::new(x, nf, y, n_classes)?;
    let params = params.check()?;
    let t0 = Instant::now();
    let model = params.fit(&data)?;
    let fit_s = t0.elapsed().as_secs_f64();
    if let Some(path) = &save {
        // A model file as `lfdnav train` writes one (written directly: a bench output; the atomic
        // path writer is `lfdnav::model_file`).
        let mut file = std::io::BufWriter::new(std::fs::File::create(path)?);
        lfdnav_ml::persist::write_model(
            &lfdnav_ml::persist::Model::GradientBoosting(model.clone()),
            &mut file,
            lfdnav_ml::persist::gzip_for(path.as_ref()),
        )?;
    }
    let view = lfdnav_ml::FeaturesView::new(&tx, nf)?;
    let t1 = Instant::now();
    let pred = model.predict(view)?;
    let batch_s = t1.elapsed().as_secs_f64();
    let acc = pred.iter().zip(&ty).filter(|(p, t)| **p == **t as usize).count() as f64 / ty.len() as f64;
    // Median single-row latency over 1000 rows, best of 5 passes (robust to a shared machine).
    let mut out = vec![0f32; n_classes];
    let n_lat = view.n_rows().min(1000);
    let median_us = (0..5)
        .map(|_| {
            let mut lat: Vec<f64> = (0..n_lat)
                .map(|r| {
                    let t = Instant::now();
                    model.predict_proba_row(std::hint::black_box(view.row(r)), &mut out);
                    std::hint::black_box(&out);
                    t.elapsed().as_secs_f64() * 1e6
                })
                .collect();
            lat.sort_by(f64::total_cmp);
            lat[lat.len() / 2]
        })
        .fold(f64::INFINITY, f64::min);
    println!(
        "{{\"learner\":\"lfdnav-gb\",\"fit_s\":{fit_s:.4},\"test_accuracy\":{acc:.5},\"predict_row_us\":{:.3},\"batch_rows_per_s\":{:.0},\"peak_rss_mb\":{:.1}}}",
        median_us,
        view.n_rows() as f64 / batch_s,
        peak_rss_mb()
    );
    Ok(())
}
