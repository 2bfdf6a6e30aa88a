//! Any bytes as an XGBoost JSON model (invalid UTF-8 replaced): `XgboostClassifier::from_json_str`
//! returns a classifier or an error, never panics; an accepted classifier predicts a finite
//! distribution summing to 1 on a fixed row of its width.
#![no_main]
use std::path::Path;

use lfdnav_ml::XgboostClassifier;
use libfuzzer_sys::fuzz_target;

mod check;

fuzz_target!(|data: &[u8]| {
    let text = &*String::from_utf8_lossy(data);
    if let Ok(model) = XgboostClassifier::from_json_str(text, Path::new("fuzz.json")) {
        check::distribution(&model);
    }
});
