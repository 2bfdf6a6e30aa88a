//! Any bytes as a model file's text (invalid UTF-8 replaced: the file reader refuses it before
//! parsing), through the entry the CLI uses (`lfdnav::model_file::parse_model`: our envelope or
//! a real XGBoost model, told apart by content): a model or an error, never a panic. An accepted
//! model predicts a finite distribution summing to 1 on a fixed row of its width, and survives a
//! write → read round trip.
#![no_main]
use std::path::Path;

use lfdnav::ml::persist::{from_json, to_json};
use lfdnav::model_file::parse_model;
use libfuzzer_sys::fuzz_target;

mod check;

fuzz_target!(|data: &[u8]| {
    let text = &*String::from_utf8_lossy(data);
    if let Ok(model) = parse_model(text, Path::new("fuzz.json")) {
        check::predicts_a_distribution(&model);
        let json = to_json(&model).expect("an accepted model serializes");
        assert_eq!(from_json(&json, None).expect("our own model file parses"), model);
    }
});
