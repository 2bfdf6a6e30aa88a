//! Any bytes as a model file's text (invalid UTF-8 replaced: the file reader refuses it before
//! parsing), through the entry the CLI uses (`lfdnav::model_file::parse_model`: our envelope or
//! a real XGBoost model, told apart by content): a model or an error, never a panic. An accepted
//! model predicts a finite distribution summing to 1 on a fixed row of its width; what a write →
//! read gives back predicts the same and is written back unchanged.
#![no_main]
use std::path::Path;

use lfdnav::ml::persist::{from_json, to_json};
use lfdnav::model_file::parse_model;
use libfuzzer_sys::fuzz_target;

mod check;

fuzz_target!(|data: &[u8]| {
    let text = &*String::from_utf8_lossy(data);
    if let Ok(model) = parse_model(text, Path::new("fuzz.json")) {
        let p = check::distribution(&model);
        // A version-1 file may hold an arena the writer stores another way (leaves shared or
        // unused): what is read back predicts the same, and is then written back unchanged.
        let json = to_json(&model).expect("an accepted model serializes");
        let back = from_json(&json, None).expect("our own model file parses");
        let q = check::distribution(&back);
        assert!(p.iter().flatten().zip(q.iter().flatten()).all(|(a, b)| (a - b).abs() < 1e-6), "{p:?} {q:?}");
        let again = from_json(&to_json(&back).expect("serializes"), None).expect("parses");
        assert_eq!(again, back);
    }
});
