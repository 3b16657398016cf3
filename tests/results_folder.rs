//! Nothing a user owns is lost to a results folder (issue 16): a folder is replaced only if
//! aris's marker says aris wrote it and it holds nothing else; never the current folder, an
//! ancestor of it, `/` or `$HOME`; one run at a time per folder; what a killed run left is
//! cleaned by the next; `replay --out` and `export --out` refuse before any work. Each case
//! reproduces a loss the command had before.

use std::fs::OpenOptions;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aris-results-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The small ground fixture's observation (three VLBA antennas, 15 min at 8.4 GHz): a run of
/// a fraction of a second.
fn config(dir: &Path) -> PathBuf {
    let path = dir.join("small.toml");
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/recordings/small-ground.toml");
    std::fs::copy(fixture, &path).unwrap();
    path
}

/// `aris run --quiet --config CFG --out OUT [extra]` in the folder `cwd`.
fn run_in(cwd: &Path, cfg: &Path, out: &str, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aris"))
        .current_dir(cwd)
        .args(["run", "--quiet", "--config"])
        .arg(cfg)
        .args(["--out", out])
        .args(extra)
        .output()
        .expect("aris runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The names in `dir` (sorted), hidden ones included.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A finished results folder at `dir/name`.
fn earlier_run(dir: &Path, cfg: &Path, name: &str) -> PathBuf {
    let o = run_in(dir, cfg, name, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.join(name);
    assert!(out.join("summary.json").is_file());
    assert!(out.join(".aris-results").is_file(), "the marker is written");
    out
}

#[test]
fn the_current_folder_and_its_ancestors_are_never_replaced() {
    let dir = scratch("cwd");
    let cfg = config(&dir);
    let earlier = earlier_run(&dir, &cfg, "earlier");
    let before = names(&earlier);
    // `--out .` inside an earlier results folder deleted it and then failed.
    let o = run_in(&earlier, &cfg, ".", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("the current folder"), "{}", stderr(&o));
    assert_eq!(names(&earlier), before, "the earlier run is intact");
    // `--out ..` from its export/ folder.
    let export = earlier.join("sub");
    std::fs::create_dir(&export).unwrap();
    let o = run_in(&export, &cfg, "..", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("ancestor of the current folder"));
    assert!(earlier.join("summary.json").is_file());
    // `/` and `$HOME`.
    let o = run_in(&dir, &cfg, "/", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let home = dir.join("home");
    std::fs::create_dir(&home).unwrap();
    std::fs::write(home.join("notes.txt"), "mine").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_aris"))
        .current_dir(&dir)
        .env("HOME", &home)
        .args(["run", "--quiet", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&home)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("home folder"), "{}", stderr(&o));
    assert!(home.join("notes.txt").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_folder_is_replaced_only_with_the_marker_and_nothing_foreign_in_it() {
    let dir = scratch("marker");
    let cfg = config(&dir);
    // A folder with a summary.json of its own (not aris's) and a user's files was wiped.
    let theirs = dir.join("theirs");
    std::fs::create_dir_all(theirs.join("src")).unwrap();
    std::fs::write(theirs.join("summary.json"), "{}").unwrap();
    std::fs::write(theirs.join("src/main.c"), "int main;").unwrap();
    let o = run_in(&dir, &cfg, "theirs", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains(".aris-results"), "{}", stderr(&o));
    assert!(theirs.join("src/main.c").is_file());
    // An aris folder is replaced...
    let earlier = earlier_run(&dir, &cfg, "earlier");
    let o = run_in(&dir, &cfg, "earlier", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    // ...but not once the user keeps a file of theirs in it (at any depth).
    std::fs::create_dir(earlier.join("notes")).unwrap();
    std::fs::write(earlier.join("notes/observing.md"), "mine").unwrap();
    let o = run_in(&dir, &cfg, "earlier", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("notes/observing.md"), "{}", stderr(&o));
    assert!(earlier.join("notes/observing.md").is_file());
    // A symbolic link as the destination is refused (its target is not replaced).
    let link = dir.join("link");
    std::os::unix::fs::symlink(&theirs, &link).unwrap();
    let o = run_in(&dir, &cfg, "link", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(theirs.join("src/main.c").is_file());
    // Nothing but the results is left beside them: no staging folder, no lock file.
    assert_eq!(
        names(&dir),
        ["earlier", "link", "small.toml", "theirs"],
        "no debris"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_second_run_on_a_folder_being_written_refuses() {
    let dir = scratch("lock");
    let cfg = config(&dir);
    let earlier = earlier_run(&dir, &cfg, "out");
    let summary = std::fs::read(earlier.join("summary.json")).unwrap();
    // Hold the folder's lock as a run in progress does.
    let lock = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(dir.join(".out.aris-lock"))
        .unwrap();
    lock.try_lock().unwrap();
    std::fs::write(dir.join(".out.aris-lock"), "4242").unwrap();
    for extra in [&[][..], &["--record"][..]] {
        let o = run_in(&dir, &cfg, "out", extra);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("another aris run (process 4242)"),
            "{}",
            stderr(&o)
        );
    }
    assert_eq!(
        std::fs::read(earlier.join("summary.json")).unwrap(),
        summary
    );
    drop(lock);
    // Two runs started together: never both succeed unless one finished before the other
    // began; whichever succeeds leaves a whole folder.
    let children: Vec<_> = (0..2)
        .map(|_| {
            Command::new(env!("CARGO_BIN_EXE_aris"))
                .current_dir(&dir)
                .args(["run", "--quiet", "--config"])
                .arg(&cfg)
                .args(["--out", "race"])
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    let runs: Vec<_> = children.into_iter().map(|c| c.wait_with_output()).collect();
    let ok = runs
        .iter()
        .filter(|o| o.as_ref().unwrap().status.success())
        .count();
    assert!(ok >= 1, "at least one run succeeds");
    for o in runs.iter().flatten().filter(|o| !o.status.success()) {
        assert!(stderr(o).contains("another aris run"), "{}", stderr(o));
    }
    assert!(dir.join("race/.aris-results").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn what_a_killed_run_left_is_removed_by_the_next_and_its_recording_kept() {
    let dir = scratch("stale");
    let cfg = config(&dir);
    // A staging folder of a run killed with SIGKILL, with a partial recording.
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/recordings/small-ground.mcap");
    let stale = dir.join(".out.partial-999999");
    std::fs::create_dir(&stale).unwrap();
    let bytes = std::fs::read(&fixture).unwrap();
    std::fs::write(stale.join("run.mcap"), &bytes[..bytes.len() / 2]).unwrap();
    std::fs::write(dir.join(".out.aris-lock"), "999999").unwrap();
    let o = run_in(&dir, &cfg, "out", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("killed"), "it says so: {}", stderr(&o));
    assert_eq!(names(&dir), ["out", "out.failed.mcap", "small.toml"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn replay_and_export_refuse_a_foreign_folder_before_any_work() {
    let dir = scratch("replay");
    let foreign = dir.join("foreign");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("thesis.tex"), "mine").unwrap();
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/recordings/small-ground.mcap");
    for args in [&["replay"][..], &["export", "--formats", "uvfits"][..]] {
        let o = Command::new(env!("CARGO_BIN_EXE_aris"))
            .args(args)
            .arg(&fixture)
            .arg("--out")
            .arg(&foreign)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            o.stdout.is_empty(),
            "{args:?}: refused before the replay printed anything: {}",
            String::from_utf8_lossy(&o.stdout)
        );
        assert!(foreign.join("thesis.tex").is_file());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
