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

/// The lines of code (not comments) of `files`, as `(file:line, text)`.
fn code_lines(files: &[PathBuf]) -> Vec<(String, String)> {
    let mut lines = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.trim_start();
            if !code.starts_with("//") {
                lines.push((format!("{}:{}", f.display(), i + 1), code.to_string()));
            }
        }
    }
    lines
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
    let up: Vec<String> = code_lines(&library)
        .into_iter()
        .filter(|(_, code)| code.contains("crate::experiments") || code.contains("super::experiments"))
        .map(|(at, code)| format!("{at}: {code}"))
        .collect();
    assert!(up.is_empty(), "the library names the experiments:\n{}", up.join("\n"));
}

#[test]
fn the_run_machinery_reaches_only_the_world_and_the_errors() {
    let run = sources(&src().join("run"));
    assert_eq!(run.len(), 4, "{run:?}");
    let allowed = ["core", "error", "run", "Error", "Result"];
    let up: Vec<String> = code_lines(&run)
        .into_iter()
        .filter(|(_, code)| {
            code.match_indices("crate::")
                .any(|(k, m)| !allowed.iter().any(|a| code[k + m.len()..].starts_with(a)))
        })
        .map(|(at, code)| format!("{at}: {code}"))
        .collect();
    assert!(up.is_empty(), "the run machinery names the library or the experiments:\n{}", up.join("\n"));
}
