//! The facade's three parts depend one way: the experiments (`src/experiments/`) on the library
//! (the top level), the library on the run machinery (`src/run/`), never back. Checked on the
//! source: a `use` or a path in code (doc comments aside) that reaches up is named with its file
//! and line.

use std::path::{Path, PathBuf};

/// Every `.rs` file below `dir`.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(sources(&p));
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
    out.sort();
    out
}

/// The lines of code (not comments) of `files` that name one of `paths`, as `file:line: text`.
fn reaching(files: &[PathBuf], paths: &[&str]) -> Vec<String> {
    let mut found = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.trim_start();
            if code.starts_with("//") {
                continue;
            }
            if paths.iter().any(|p| code.contains(p)) {
                found.push(format!("{}:{}: {}", f.display(), i + 1, code));
            }
        }
    }
    found
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn the_library_does_not_reach_into_the_experiments() {
    let library: Vec<PathBuf> = sources(&src())
        .into_iter()
        .filter(|p| !p.starts_with(src().join("experiments")) && !p.starts_with(src().join("run")))
        .collect();
    assert!(library.len() > 15, "{library:?}");
    let up = reaching(&library, &["crate::experiments", "super::experiments"]);
    assert!(up.is_empty(), "the library names the experiments:\n{}", up.join("\n"));
}

#[test]
fn the_run_machinery_reaches_only_the_world_and_the_errors() {
    let run = sources(&src().join("run"));
    assert_eq!(run.len(), 4, "{run:?}");
    let text: Vec<String> = run.iter().map(|f| std::fs::read_to_string(f).unwrap()).collect();
    let mut up = Vec::new();
    for (f, t) in run.iter().zip(&text) {
        for (i, line) in t.lines().enumerate() {
            let code = line.trim_start();
            if code.starts_with("//") {
                continue;
            }
            for at in code.match_indices("crate::").map(|(k, _)| k) {
                let rest = &code[at + "crate::".len()..];
                let ok = ["core", "error", "run", "Error", "Result"].iter().any(|m| rest.starts_with(m));
                if !ok {
                    up.push(format!("{}:{}: {code}", f.display(), i + 1));
                }
            }
        }
    }
    assert!(up.is_empty(), "the run machinery names the library or the experiments:\n{}", up.join("\n"));
}
