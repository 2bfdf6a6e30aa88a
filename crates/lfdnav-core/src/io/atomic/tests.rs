use super::*;

/// A pid above Linux's largest `pid_max` (2^22): never a live process.
const DEAD_PID: u32 = 4_999_999;

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn the_temporary_is_named_registered_while_open_and_gone_after() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("m.json");
    let tmp = dir.path().join(format!(".m.json.lfdnav-tmp-{}", std::process::id()));
    write_atomically(&p, |w| {
        w.write_all(b"{}").map_err(|e| Error::io(&p, e))?;
        assert!(tmp.is_file(), "the temporary file is where its name says");
        assert!(registered().contains(&tmp));
        Ok::<(), Error>(())
    })
    .unwrap();
    assert!(!registered().contains(&tmp));
    assert_eq!(names(dir.path()), ["m.json"]);
    assert_eq!(std::fs::read(&p).unwrap(), b"{}");
}

#[test]
fn an_error_mid_write_leaves_the_old_file_and_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.csv");
    write_bytes(&p, b"old").unwrap();
    let r: Result<()> = write_atomically(&p, |w| {
        w.write_all(&[b'x'; 100_000]).map_err(|e| Error::io(&p, e))?;
        Err(Error::Invalid("stop half way".into()))
    });
    assert!(r.unwrap_err().to_string().contains("stop half way"));
    assert_eq!(std::fs::read(&p).unwrap(), b"old");
    assert_eq!(names(dir.path()), ["t.csv"]);
    // A new file that fails is never created at all.
    let q = dir.path().join("new.csv");
    assert!(write_atomically(&q, |_| Err::<(), _>(Error::Invalid("no".into()))).is_err());
    assert_eq!(names(dir.path()), ["t.csv"]);
}

#[test]
fn a_missing_folder_is_created_and_a_file_in_the_way_is_named() {
    let dir = tempfile::tempdir().unwrap();
    write_bytes(&dir.path().join("a/b/c.txt"), b"x").unwrap();
    assert_eq!(std::fs::read(dir.path().join("a/b/c.txt")).unwrap(), b"x");
    std::fs::write(dir.path().join("f"), "").unwrap();
    let msg = write_bytes(&dir.path().join("f/c.txt"), b"x").unwrap_err().to_string();
    assert!(msg.contains("f"), "{msg}");
}

#[test]
fn the_signal_cleanup_removes_a_file_being_written_and_the_rename_then_fails() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("big.json");
    write_bytes(&p, b"previous").unwrap();
    let r = write_atomically(&p, |w| {
        w.write_all(b"half").map_err(|e| Error::io(&p, e))?;
        // What remove_registered does, limited to this test's folder (other tests write too).
        let removed = remove_from(&mut live(), |r| r.starts_with(dir.path()));
        assert!(removed.iter().any(|r| r.starts_with(dir.path())), "{removed:?}");
        Ok::<(), Error>(())
    });
    assert!(r.is_err());
    assert_eq!(std::fs::read(&p).unwrap(), b"previous");
    assert_eq!(names(dir.path()), ["big.json"]);
}

#[test]
fn stale_entries_of_dead_pids_go_live_ones_and_other_names_stay() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let me = std::process::id();
    for name in [
        format!(".m.json.lfdnav-tmp-{DEAD_PID}"),
        format!(".m.json.lfdnav-tmp-{me}"),
        ".m.json.lfdnav-tmp-12x".to_string(),
        ".m.json.tmp123".to_string(),
        "m.json".to_string(),
    ] {
        std::fs::write(d.join(name), "").unwrap();
    }
    std::fs::create_dir(d.join(format!(".results.lfdnav-staging-{DEAD_PID}"))).unwrap();
    std::fs::write(d.join(format!(".results.lfdnav-staging-{DEAD_PID}/table2.csv")), "").unwrap();
    let done = cleanup_stale(d);
    assert_eq!(done.len(), 2, "{done:?}");
    let mut kept = vec![
        format!(".m.json.lfdnav-tmp-{me}"),
        ".m.json.lfdnav-tmp-12x".into(),
        ".m.json.tmp123".into(),
        "m.json".into(),
    ];
    kept.sort();
    assert_eq!(names(d), kept);
    assert!(cleanup_stale(&d.join("missing")).is_empty());
}

#[test]
fn a_replaced_folder_left_by_a_kill_mid_swap_is_put_back() {
    let dir = tempfile::tempdir().unwrap();
    let old = dir.path().join(format!(".results.lfdnav-old-{DEAD_PID}"));
    std::fs::create_dir(&old).unwrap();
    std::fs::write(old.join("table2.csv"), "kept").unwrap();
    cleanup_stale(dir.path());
    assert_eq!(std::fs::read(dir.path().join("results/table2.csv")).unwrap(), b"kept");
    assert_eq!(names(dir.path()), ["results"]);
    // With the destination present, the replaced folder is debris.
    std::fs::create_dir(&old).unwrap();
    cleanup_stale(dir.path());
    assert_eq!(names(dir.path()), ["results"]);
}

#[test]
fn staging_swaps_the_folder_in_whole_or_leaves_it_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("fig.png"), "old run").unwrap();
    std::fs::write(out.join(FOLDER_MARKER), "").unwrap();
    {
        let stage = Staging::new(&out).unwrap();
        assert!(registered().contains(&stage.path().to_path_buf()));
        write_bytes(&stage.path().join("table2.csv"), b"new run").unwrap();
        // Dropped without a commit (an error in the run): the old folder is as it was.
    }
    assert_eq!(names(dir.path()), ["results"]);
    assert_eq!(names(&out), [FOLDER_MARKER, "fig.png"]);
    let stage = Staging::new(&out).unwrap();
    let staged = stage.path().to_path_buf();
    assert_eq!(stage.target(), out);
    write_bytes(&staged.join("table2.csv"), b"new run").unwrap();
    stage.commit().unwrap();
    assert_eq!(names(&out), [FOLDER_MARKER, "table2.csv"]);
    assert_eq!(names(dir.path()), ["results"]);
    assert!(!registered().iter().any(|p| p.starts_with(dir.path())));
    // A first run: no old folder to replace.
    let fresh = dir.path().join("deep/new");
    let stage = Staging::new(&fresh).unwrap();
    write_bytes(&stage.path().join("a"), b"1").unwrap();
    stage.commit().unwrap();
    assert_eq!(names(&fresh), [FOLDER_MARKER, "a"]);
}

#[test]
fn only_a_folder_of_runs_is_replaced_and_other_runs_inside_are_kept() {
    let dir = tempfile::tempdir().unwrap();
    let mine = dir.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "by hand").unwrap();
    let e = Staging::new(&mine).unwrap_err().to_string();
    assert!(e.contains("lfdnav did not write it (notes.txt is in it"), "{e}");
    assert_eq!(names(dir.path()), ["mine"], "refused before anything is made");
    // Another run's folder made `results/` as its parent: the outer run may write there, and the
    // inner run's folder is kept across the outer run's swaps.
    let results = dir.path().join("results");
    let inner = Staging::new(&results.join("dagger/rf")).unwrap();
    write_bytes(&inner.path().join("model.json"), b"inner").unwrap();
    inner.commit().unwrap();
    for run in ["first", "second"] {
        let outer = Staging::new(&results).unwrap();
        write_bytes(&outer.path().join("table2.csv"), run.as_bytes()).unwrap();
        outer.commit().unwrap();
        assert_eq!(std::fs::read(results.join("table2.csv")).unwrap(), run.as_bytes());
        assert_eq!(std::fs::read(results.join("dagger/rf/model.json")).unwrap(), b"inner");
    }
    assert_eq!(names(&results), [FOLDER_MARKER, "dagger", "table2.csv"]);
    assert_eq!(names(dir.path()), ["mine", "results"]);
}

#[test]
fn staging_over_a_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("results");
    std::fs::write(&f, "").unwrap();
    assert!(Staging::new(&f).unwrap_err().to_string().contains("is a file"));
    assert_eq!(names(dir.path()), ["results"]);
}
