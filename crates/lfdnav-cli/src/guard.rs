//! Outputs checked before any work: an `--out` that is the same file as one of the command's
//! inputs is refused (by identity — device and inode — so a link or another spelling of the path
//! counts too), and an `--out` that cannot be what the command writes (a folder where a file goes,
//! a file where a folder goes, a parent that is a file) fails at once instead of after the work.

use std::path::Path;

use anyhow::{bail, Result};

/// Whether `a` and `b` name the same existing file (false when either does not exist).
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => identity(&x, a) == identity(&y, b),
        _ => false,
    }
}

#[cfg(unix)]
fn identity(m: &std::fs::Metadata, _: &Path) -> (u64, u64) {
    use std::os::unix::fs::MetadataExt;
    (m.dev(), m.ino())
}

#[cfg(not(unix))]
fn identity(_: &std::fs::Metadata, p: &Path) -> std::path::PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

/// Refuses `out` (the value of `flag`) when it is the same file as one of `inputs` (each with the
/// flag or argument that named it).
pub fn refuse_overwriting_inputs(flag: &str, out: &Path, inputs: &[(&str, &Path)]) -> Result<()> {
    for (what, input) in inputs {
        if same_file(out, input) {
            bail!(
                "{flag} {} is the same file as the input {what} {}: refusing to overwrite an input",
                out.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// Refuses a folder `out` (the value of `flag`) that is replaced whole at the end of the run
/// when it is, or holds, one of `inputs`: the swap would delete the input.
pub fn refuse_replacing_inputs(flag: &str, out: &Path, inputs: &[(&str, &Path)]) -> Result<()> {
    let Ok(out_real) = std::fs::canonicalize(out) else { return Ok(()) };
    for (what, input) in inputs {
        if std::fs::canonicalize(input).is_ok_and(|i| i.starts_with(&out_real)) {
            bail!(
                "{flag} {}: this folder is replaced whole by the run and holds the input {what} {}; \
                 give another folder",
                out.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// Checks that a file can be written at `out` (the value of `flag`): not an existing folder, and
/// no file where its folder would be.
pub fn check_file_out(flag: &str, out: &Path) -> Result<()> {
    if out.is_dir() {
        bail!("{flag} {}: is a folder, and a file is written here", out.display());
    }
    check_parents(flag, out)
}

/// Checks that a folder can be written at `out` (the value of `flag`): not an existing file, and
/// no file where one of its parents would be.
pub fn check_dir_out(flag: &str, out: &Path) -> Result<()> {
    if out.exists() && !out.is_dir() {
        bail!("{flag} {}: is a file, and a folder is written here", out.display());
    }
    check_parents(flag, out)
}

fn check_parents(flag: &str, out: &Path) -> Result<()> {
    for parent in out.ancestors().skip(1).filter(|p| !p.as_os_str().is_empty()) {
        if parent.exists() {
            if !parent.is_dir() {
                bail!("{flag} {}: {} is a file, not a folder", out.display(), parent.display());
            }
            break;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_file_under_another_name_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let data = dir.path().join("d.csv");
        std::fs::write(&data, "x\n").unwrap();
        let other = dir.path().join("sub/../d.csv");
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        let e = refuse_overwriting_inputs("--out", &other, &[("--data", &data)]).unwrap_err().to_string();
        assert!(e.contains("same file as the input --data"), "{e}");
        #[cfg(unix)]
        {
            let link = dir.path().join("link.csv");
            std::os::unix::fs::symlink(&data, &link).unwrap();
            assert!(refuse_overwriting_inputs("--out", &link, &[("--data", &data)]).is_err());
        }
        assert!(refuse_overwriting_inputs("--out", &dir.path().join("new.csv"), &[("--data", &data)]).is_ok());
        // A copy is another file.
        let copy = dir.path().join("copy.csv");
        std::fs::copy(&data, &copy).unwrap();
        assert!(refuse_overwriting_inputs("--out", &copy, &[("--data", &data)]).is_ok());
    }

    #[test]
    fn outputs_of_the_wrong_kind_fail_at_once() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("f");
        std::fs::write(&file, "").unwrap();
        assert!(check_file_out("--out", dir.path()).unwrap_err().to_string().contains("is a folder"));
        assert!(check_dir_out("--out", &file).unwrap_err().to_string().contains("is a file"));
        let under = file.join("deeper/m.json");
        assert!(check_file_out("--out", &under).unwrap_err().to_string().contains("is a file, not a folder"));
        assert!(check_file_out("--out", &dir.path().join("a/b/m.json")).is_ok());
        assert!(check_dir_out("--out", &dir.path().join("a/b")).is_ok());
        // A folder replaced whole may not hold an input; a sibling is fine.
        std::fs::create_dir_all(dir.path().join("res/models")).unwrap();
        let models = dir.path().join("res/models");
        let e =
            refuse_replacing_inputs("--out", &dir.path().join("res"), &[("--models", &models)]).unwrap_err();
        assert!(e.to_string().contains("holds the input --models"), "{e}");
        assert!(refuse_replacing_inputs("--out", &models, &[("--models", &models)]).is_err());
        assert!(refuse_replacing_inputs("--out", &dir.path().join("other"), &[("--models", &models)]).is_ok());
    }
}
