//! `aris run --live` (one process per stage over iceoryx2) against the one-process run, and
//! its behaviour when a stage dies, hangs or is slow. The tests of this file run one at a
//! time (they count processes and shared-memory files of the machine).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use recordings::recording::{read_file, scan};

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aris-live-{}-{name}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// A 40-minute observation with the full array, every error on.
fn config(dir: &Path, duration: &str) -> PathBuf {
    let path = dir.join("obs.toml");
    std::fs::write(
        &path,
        format!("[observation]\nstart = \"2007-01-02T03:00:00 UTC\"\nduration = \"{duration}\"\n"),
    )
    .unwrap();
    path
}

fn aris(args: &[&str], config: &Path, out: &Path, env: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_aris"));
    cmd.args(["run", "--quiet"])
        .args(args)
        .arg("--config")
        .arg(config)
        .arg("--out")
        .arg(out);
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().expect("aris runs")
}

/// This machine's iceoryx2 files of aris runs (per-run prefix `aris_`).
fn ipc_files() -> Vec<String> {
    let mut found = Vec::new();
    for folder in [
        "/dev/shm",
        "/tmp/iceoryx2",
        "/tmp/iceoryx2/services",
        "/tmp/iceoryx2/nodes",
    ] {
        if let Ok(entries) = std::fs::read_dir(folder) {
            for e in entries.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                if name.starts_with("aris_") {
                    found.push(format!("{folder}/{name}"));
                }
            }
        }
    }
    found.sort();
    found
}

/// Stage processes whose command line mentions `dir` (this test's runs only).
fn stage_processes(dir: &Path) -> Vec<u32> {
    let needle = dir.to_string_lossy().into_owned();
    let mut pids = Vec::new();
    if let Ok(entries) = std::fs::read_dir("/proc") {
        for e in entries.flatten() {
            let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
                continue;
            };
            if let Ok(cmd) = std::fs::read(e.path().join("cmdline")) {
                let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
                if cmd.contains(" stage ") && cmd.contains(&needle) {
                    pids.push(pid);
                }
            }
        }
    }
    pids
}

fn summary(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("timing_s");
    v
}

/// Every message of a recording by topic, in stream order.
fn streams(path: &Path) -> (BTreeMap<String, Vec<Vec<u8>>>, bool) {
    let bytes = read_file(path).unwrap();
    let mut out: BTreeMap<String, Vec<Vec<u8>>> = BTreeMap::new();
    let report = scan(&bytes, |m| {
        out.entry(m.topic.to_string())
            .or_default()
            .push(m.data.to_vec())
    });
    (out, report.is_complete())
}

fn assert_clean(dir: &Path, before: &[String]) {
    let deadline = Instant::now() + Duration::from_secs(5);
    while !stage_processes(dir).is_empty() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(
        stage_processes(dir).is_empty(),
        "stage processes left behind"
    );
    assert_eq!(ipc_files(), before, "shared-memory files left behind");
}

#[test]
fn live_and_one_process_runs_give_the_same_messages_and_results() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("same");
    let cfg = config(&dir, "40 min");
    let before = ipc_files();
    let one = dir.join("one");
    let st = aris(&["--record"], &cfg, &one, &[]);
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let live = dir.join("live");
    let st = aris(&["--live"], &cfg, &live, &[]);
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    assert_clean(&dir, &before);

    assert_eq!(summary(&one), summary(&live), "the metrics and header");
    let (a, a_complete) = streams(&one.join("run.mcap"));
    let (b, b_complete) = streams(&live.join("run.mcap"));
    assert!(a_complete && b_complete);
    assert_eq!(a.len(), 14, "11 stations, fringes, solutions, calibrated");
    for (topic, messages) in &a {
        assert_eq!(messages.len(), b[topic].len(), "{topic}");
        assert!(messages == &b[topic], "{topic}: the messages differ");
    }
    // The replay of the live recording gives the live run's results too.
    let replayed = dir.join("replayed");
    let st = Command::new(env!("CARGO_BIN_EXE_aris"))
        .args(["replay", "--quiet", "--verify", "--out"])
        .arg(&replayed)
        .arg(live.join("run.mcap"))
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stdout)
    );
    assert_eq!(summary(&replayed), summary(&live));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_slow_consumer_receives_every_sample() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("slow");
    let cfg = config(&dir, "10 min");
    let before = ipc_files();
    let one = dir.join("one");
    assert!(aris(&["--record"], &cfg, &one, &[]).status.success());
    let live = dir.join("live");
    // The recorder sleeps 1 ms per message: every producer has to wait for it.
    let st = aris(
        &["--live"],
        &cfg,
        &live,
        &[("ARIS_TEST_FAULT", "recorder:slow:0")],
    );
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    assert_clean(&dir, &before);
    let (a, _) = streams(&one.join("run.mcap"));
    let (b, complete) = streams(&live.join("run.mcap"));
    assert!(complete);
    assert!(a == b, "the slow recorder lost or changed messages");
    assert_eq!(b["/station/KP"].len(), 600);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn messages_larger_than_a_sample_travel_in_fragments() {
    // The bigradient fixture's calibrator releases held target fringes in batches of up to
    // 82 kB, more than the 64-KiB samples of the calibrated stream: such a batch used to hang
    // the imager. Live, every message must equal the fixture's (the one-process recording of
    // the same configuration) byte for byte.
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("fragments");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/recordings");
    let before = ipc_files();
    let live = dir.join("live");
    let st = aris(
        &["--live"],
        &root.join("small-bigradient.toml"),
        &live,
        &[("ARIS_STAGE_TIMEOUT_S", "30")],
    );
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    assert_clean(&dir, &before);
    let (a, _) = streams(&root.join("small-bigradient.mcap"));
    let (b, complete) = streams(&live.join("run.mcap"));
    assert!(complete);
    let largest = b["/calibrator/calibrated"].iter().map(Vec::len).max();
    assert!(largest > Some(64 * 1024), "largest batch {largest:?} bytes");
    assert!(
        a == b,
        "a live message differs from the one-process recording"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A failed live run: non-zero exit, a message naming `stage`, the recording so far kept
/// and readable, nothing left behind.
fn assert_failed(dir: &Path, out: &Path, st: &Output, stage: &str, before: &[String]) {
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(!st.status.success(), "{err}");
    assert!(err.contains(stage), "the error names {stage}: {err}");
    assert!(!out.exists(), "no results folder for a failed run");
    let kept = out.with_file_name(format!(
        "{}.failed.mcap",
        out.file_name().unwrap().to_string_lossy()
    ));
    let bytes = read_file(&kept).unwrap();
    let report = scan(&bytes, |_| {});
    assert!(
        report.header_json.is_some(),
        "the kept recording describes itself"
    );
    assert!(report.messages > 0, "it holds what was recorded");
    assert!(
        !report.is_complete(),
        "and says the run did not end cleanly"
    );
    assert_clean(dir, before);
}

#[test]
fn a_stage_that_dies_stops_the_run_and_is_named() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("dies");
    let cfg = config(&dir, "40 min");
    let before = ipc_files();
    let out = dir.join("x");
    let st = aris(
        &["--live"],
        &cfg,
        &out,
        &[("ARIS_TEST_FAULT", "correlator:exit:900")],
    );
    assert_failed(&dir, &out, &st, "correlator", &before);
    std::fs::remove_dir_all(&dir).ok();
}

/// Start a live run with a slow recorder, kill -9 the stage whose command line contains
/// `which` once it has streamed for `after`, and check the failure.
fn kill_9(test: &str, which: &str, after: Duration, named: &str) {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch(test);
    let cfg = config(&dir, "40 min");
    let before = ipc_files();
    let out = dir.join("x");
    // A slow recorder keeps the run going for a few seconds.
    let child = Command::new(env!("CARGO_BIN_EXE_aris"))
        .args(["run", "--quiet", "--live", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .env("ARIS_TEST_FAULT", "recorder:slow:0")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    let victim = loop {
        let found = stage_processes(&dir).into_iter().find(|pid| {
            std::fs::read(format!("/proc/{pid}/cmdline"))
                .map(|c| {
                    String::from_utf8_lossy(&c)
                        .replace('\0', " ")
                        .contains(which)
                })
                .unwrap_or(false)
        });
        // Wait until the recording has started (streaming), then kill.
        if let Some(pid) = found
            && dir
                .read_dir()
                .unwrap()
                .flatten()
                .any(|e| e.path().is_dir() && e.path().join("run.mcap").exists())
        {
            break pid;
        }
        assert!(Instant::now() < deadline, "{which} never started");
        std::thread::sleep(Duration::from_millis(20));
    };
    std::thread::sleep(after);
    let killed = Command::new("kill")
        .args(["-9", &victim.to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let st = child.wait_with_output().unwrap();
    assert_failed(&dir, &out, &st, named, &before);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn kill_9_of_a_station_mid_run_stops_the_run_and_leaves_nothing_behind() {
    kill_9(
        "kill-station",
        "--index 4",
        Duration::from_millis(300),
        "station 4 (LA)",
    );
}

#[test]
fn kill_9_of_the_recorder_leaves_a_recording_readable_to_its_last_chunk() {
    // Past the recorder's 2-s chunk interval, so that chunks were closed before the kill.
    kill_9(
        "kill-recorder",
        "--kind recorder",
        Duration::from_millis(3000),
        "recorder",
    );
}

#[test]
fn a_hung_stage_is_detected_and_killed() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("hang");
    let cfg = config(&dir, "40 min");
    let before = ipc_files();
    let out = dir.join("x");
    let t = Instant::now();
    let st = aris(
        &["--live"],
        &cfg,
        &out,
        &[
            ("ARIS_TEST_FAULT", "calibrator:hang:600"),
            ("ARIS_STAGE_TIMEOUT_S", "3"),
        ],
    );
    assert_failed(&dir, &out, &st, "hangs", &before);
    assert!(t.elapsed() < Duration::from_secs(60));
    std::fs::remove_dir_all(&dir).ok();
}
