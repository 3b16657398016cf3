//! `aris run --live` (one process per stage over iceoryx2) against the one-process run, and
//! its behaviour when a stage dies, hangs or is slow, and when a run is sent a signal. Every
//! check of what is left behind is scoped to the test's own runs: their run ids (which begin
//! with the orchestrator's PID) and their folders; other aris runs on the machine do not
//! matter. The tests of this file run one at a time, so that the stages of one do not starve
//! another's of the machine's cores.

use std::collections::BTreeMap;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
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

/// `aris run --quiet <args> --config <config> --out <out>`, in a process group of its own
/// (so that a test can signal it as Ctrl-C signals a terminal's foreground job).
fn start(args: &[&str], config: &Path, out: &Path, env: &[(&str, &str)]) -> Child {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_aris"));
    cmd.args(["run", "--quiet"])
        .args(args)
        .arg("--config")
        .arg(config)
        .arg("--out")
        .arg(out)
        .process_group(0)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.spawn().expect("aris starts")
}

/// A finished run: its output, and its orchestrator's PID (which begins its run ids).
struct Ran {
    output: Output,
    pid: u32,
}

fn aris(args: &[&str], config: &Path, out: &Path, env: &[(&str, &str)]) -> Ran {
    let child = start(args, config, out, env);
    let pid = child.id();
    Ran {
        output: child.wait_with_output().expect("aris runs"),
        pid,
    }
}

/// The iceoryx2 files of the live runs of the orchestrator `pid` (their names begin with the
/// per-run prefix `aris_<pid>x<nanos>_`), in /dev/shm and anywhere in /tmp/iceoryx2 (a node's
/// files are in a folder of its own there).
fn ipc_files(pid: u32) -> Vec<String> {
    let prefix = format!("aris_{pid}x");
    let mut found = Vec::new();
    let mut folders = vec![PathBuf::from("/dev/shm"), PathBuf::from("/tmp/iceoryx2")];
    while let Some(folder) = folders.pop() {
        let Ok(entries) = std::fs::read_dir(&folder) else {
            continue;
        };
        for e in entries.flatten() {
            if e.file_name().to_string_lossy().starts_with(&prefix) {
                found.push(e.path().display().to_string());
            } else if e.path().is_dir() {
                folders.push(e.path());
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

/// No stage process of the runs in `dir` is left, nor any shared-memory file of the runs of
/// the orchestrators `pids`.
fn assert_clean(dir: &Path, pids: &[u32]) {
    let deadline = Instant::now() + Duration::from_secs(5);
    while !stage_processes(dir).is_empty() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(
        stage_processes(dir).is_empty(),
        "stage processes left behind"
    );
    for &pid in pids {
        assert_eq!(
            ipc_files(pid),
            Vec::<String>::new(),
            "shared-memory files left behind"
        );
    }
}

#[test]
fn live_and_one_process_runs_give_the_same_messages_and_results() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("same");
    let cfg = config(&dir, "40 min");
    let one = dir.join("one");
    let st = aris(&["--record"], &cfg, &one, &[]).output;
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let live = dir.join("live");
    let ran = aris(&["--live"], &cfg, &live, &[]);
    assert!(
        ran.output.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.output.stderr)
    );
    assert_clean(&dir, &[ran.pid]);

    assert_eq!(summary(&one), summary(&live), "the metrics and header");
    let (a, a_complete) = streams(&one.join("run.mcap"));
    let (b, b_complete) = streams(&live.join("run.mcap"));
    assert!(a_complete && b_complete);
    assert_eq!(
        a.len(),
        17,
        "11 stations, fringes, solutions, calibrated, two images, the image result"
    );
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
    let one = dir.join("one");
    assert!(aris(&["--record"], &cfg, &one, &[]).output.status.success());
    let live = dir.join("live");
    // The recorder sleeps 1 ms per message: every producer has to wait for it.
    let ran = aris(
        &["--live"],
        &cfg,
        &live,
        &[("ARIS_TEST_FAULT", "recorder:slow:0")],
    );
    assert!(
        ran.output.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.output.stderr)
    );
    assert_clean(&dir, &[ran.pid]);
    let (a, _) = streams(&one.join("run.mcap"));
    let (b, complete) = streams(&live.join("run.mcap"));
    assert!(complete);
    assert!(a == b, "the slow recorder lost or changed messages");
    assert_eq!(b["/station/KP"].len(), 600);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn messages_larger_than_a_sample_travel_in_fragments() {
    // The images the imager publishes at the end (256 x 256 32-bit pixels, 256 KiB) are
    // larger than the 64-KiB samples of their streams (as the bigradient calibrator's held
    // fringes once were, in batches of up to 82 kB, which used to hang the imager). Live,
    // every message must equal the fixture's (the one-process recording of the same
    // configuration) byte for byte.
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("fragments");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/recordings");
    let live = dir.join("live");
    let ran = aris(
        &["--live"],
        &root.join("small-bigradient.toml"),
        &live,
        &[("ARIS_STAGE_TIMEOUT_S", "30")],
    );
    assert!(
        ran.output.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.output.stderr)
    );
    assert_clean(&dir, &[ran.pid]);
    let (a, _) = streams(&root.join("small-bigradient.mcap"));
    let (b, complete) = streams(&live.join("run.mcap"));
    assert!(complete);
    let largest = b["/imager/restored"].iter().map(Vec::len).max();
    assert!(largest > Some(64 * 1024), "largest image {largest:?} bytes");
    assert!(
        a == b,
        "a live message differs from the one-process recording"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `<out>.failed.mcap`, where a failed run keeps what it recorded.
fn kept(out: &Path) -> PathBuf {
    out.with_file_name(format!(
        "{}.failed.mcap",
        out.file_name().unwrap().to_string_lossy()
    ))
}

/// The kept recording describes itself, holds what was recorded and says that the run did
/// not end cleanly; `finished`: its recorder closed it (the MCAP file is whole, readable to
/// its last chunk), rather than being killed.
fn assert_kept(out: &Path, finished: bool) {
    let bytes = read_file(&kept(out)).unwrap();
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
    if finished {
        let damage = report.damage.unwrap_or_default();
        assert!(
            damage.starts_with("the run did not end cleanly"),
            "the recorder closed the file: {damage}"
        );
    }
}

/// A failed live run: non-zero exit, a message naming `stage`, the recording so far kept
/// and readable, nothing left behind.
fn assert_failed(dir: &Path, out: &Path, ran: &Ran, stage: &str) {
    let err = String::from_utf8_lossy(&ran.output.stderr);
    assert!(!ran.output.status.success(), "{err}");
    assert!(err.contains(stage), "the error names {stage}: {err}");
    assert!(!out.exists(), "no results folder for a failed run");
    assert_kept(out, false);
    assert_clean(dir, &[ran.pid]);
}

#[test]
fn a_stage_that_dies_stops_the_run_and_is_named() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("dies");
    let cfg = config(&dir, "40 min");
    let out = dir.join("x");
    let ran = aris(
        &["--live"],
        &cfg,
        &out,
        &[("ARIS_TEST_FAULT", "correlator:exit:900")],
    );
    assert_failed(&dir, &out, &ran, "correlator");
    std::fs::remove_dir_all(&dir).ok();
}

/// The PID of the stage process of the runs in `dir` whose command line contains `which`.
fn stage_pid(dir: &Path, which: &str) -> Option<u32> {
    stage_processes(dir).into_iter().find(|pid| {
        std::fs::read(format!("/proc/{pid}/cmdline"))
            .map(|c| {
                String::from_utf8_lossy(&c)
                    .replace('\0', " ")
                    .contains(which)
            })
            .unwrap_or(false)
    })
}

/// Whether a staging folder holds `file` (`run.mcap`: the run streams).
fn staged(dir: &Path, file: &str) -> bool {
    dir.read_dir()
        .unwrap()
        .flatten()
        .any(|e| e.path().is_dir() && e.path().join(file).exists())
}

/// Start a live run of 40 minutes with a slow recorder (which keeps it going for many
/// seconds) to `<dir>/x`, and wait until it streams (its recording has begun).
fn start_streaming(dir: &Path) -> Child {
    let cfg = config(dir, "40 min");
    let child = start(
        &["--live"],
        &cfg,
        &dir.join("x"),
        &[("ARIS_TEST_FAULT", "recorder:slow:0")],
    );
    let deadline = Instant::now() + Duration::from_secs(60);
    while !staged(dir, "run.mcap") {
        assert!(Instant::now() < deadline, "the live run never streamed");
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

/// `kill -<signal> <target>` (a negative target: a process group).
fn kill(signal: &str, target: i64) {
    let st = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg("--")
        .arg(target.to_string())
        .status()
        .unwrap();
    assert!(st.success(), "kill -{signal} {target}");
}

/// Start a live run, send `signal` to the stage whose command line contains `which` once it
/// has streamed for `after`, and check the failure.
fn kill_stage(test: &str, signal: &str, which: &str, after: Duration, named: &str) {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch(test);
    let out = dir.join("x");
    let child = start_streaming(&dir);
    let pid = child.id();
    let victim = stage_pid(&dir, which).expect("the stage runs");
    std::thread::sleep(after);
    kill(signal, i64::from(victim));
    let ran = Ran {
        output: child.wait_with_output().unwrap(),
        pid,
    };
    assert_failed(&dir, &out, &ran, named);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn kill_9_of_a_station_mid_run_stops_the_run_and_leaves_nothing_behind() {
    kill_stage(
        "kill-station",
        "KILL",
        "--index 4",
        Duration::from_millis(300),
        "station 4 (LA)",
    );
}

#[test]
fn kill_9_of_the_recorder_leaves_a_recording_readable_to_its_last_chunk() {
    // Past the recorder's 2-s chunk interval, so that chunks were closed before the kill.
    kill_stage(
        "kill-recorder",
        "KILL",
        "--kind recorder",
        Duration::from_millis(3000),
        "recorder",
    );
}

#[test]
fn kill_9_of_a_stage_in_its_start_up_leaves_nothing_behind() {
    // A stage killed while it creates its iceoryx2 node and ports can leave files in the
    // node's own folder (/tmp/iceoryx2/nodes/<node id>/), which the clean-up must find too.
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("kill-start");
    let out = dir.join("x");
    let child = start(&["--live"], &config(&dir, "10 min"), &out, &[]);
    let pid = child.id();
    let deadline = Instant::now() + Duration::from_secs(60);
    let victim = loop {
        if let Some(victim) = stage_pid(&dir, "--kind correlator") {
            break victim;
        }
        assert!(Instant::now() < deadline, "the correlator never started");
        std::thread::sleep(Duration::from_millis(2));
    };
    kill("KILL", i64::from(victim));
    let output = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "{err}");
    assert!(err.contains("the correlator process died"), "{err}");
    assert!(!out.exists());
    assert_clean(&dir, &[pid]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sigterm_to_one_stage_is_a_failure_of_that_stage() {
    // The stage stops cleanly, then dies of the signal: the orchestrator names it.
    kill_stage(
        "term-station",
        "TERM",
        "--index 4",
        Duration::from_millis(300),
        "station 4 (LA) process died (signal: 15",
    );
}

#[test]
fn a_hung_stage_is_detected_killed_and_named() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("hang");
    let cfg = config(&dir, "40 min");
    let out = dir.join("x");
    let t = Instant::now();
    let ran = aris(
        &["--live"],
        &cfg,
        &out,
        &[
            ("ARIS_TEST_FAULT", "calibrator:hang:600"),
            ("ARIS_STAGE_TIMEOUT_S", "3"),
        ],
    );
    assert_failed(&dir, &out, &ran, "a stage hangs: the calibrator is stuck");
    let err = String::from_utf8_lossy(&ran.output.stderr);
    for victim in ["correlator", "imager", "recorder", "station"] {
        assert!(
            !err.contains(victim),
            "only the stuck stage is named: {err}"
        );
    }
    assert!(t.elapsed() < Duration::from_secs(60));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_stopped_stage_is_named_not_every_stage() {
    // SIGSTOP freezes the correlator: the stations behind it and the stages after it only
    // wait. The message used to list every stage "at" the same second.
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("sigstop");
    let cfg = config(&dir, "40 min");
    let out = dir.join("x");
    let child = start(
        &["--live"],
        &cfg,
        &out,
        &[
            ("ARIS_TEST_FAULT", "recorder:slow:0"),
            ("ARIS_STAGE_TIMEOUT_S", "3"),
        ],
    );
    let pid = child.id();
    let deadline = Instant::now() + Duration::from_secs(60);
    while !staged(&dir, "run.mcap") {
        assert!(Instant::now() < deadline, "the live run never streamed");
        std::thread::sleep(Duration::from_millis(20));
    }
    let victim = stage_pid(&dir, "--kind correlator").expect("the correlator runs");
    std::thread::sleep(Duration::from_millis(500));
    kill("STOP", i64::from(victim));
    let ran = Ran {
        output: child.wait_with_output().unwrap(),
        pid,
    };
    assert_failed(
        &dir,
        &out,
        &ran,
        "a stage hangs: the correlator does not respond",
    );
    let err = String::from_utf8_lossy(&ran.output.stderr);
    for other in ["calibrator", "imager", "recorder", "station"] {
        assert!(
            !err.contains(other),
            "only the stopped stage is named: {err}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// An interrupted run: the exit status of the signal, one line saying so, no results
/// folder, no staging folder, nothing left of its runs, within a generous time.
fn assert_interrupted(dir: &Path, out: &Path, child: Child, signal: &str, code: i32) {
    let pid = child.id();
    let t = Instant::now();
    let output = child.wait_with_output().unwrap();
    assert!(
        t.elapsed() < Duration::from_secs(20),
        "stopped in {:?}",
        t.elapsed()
    );
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(code), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(
        err.starts_with(&format!("aris: interrupted ({signal})")),
        "{err}"
    );
    assert!(!out.exists(), "no results folder");
    let staging: Vec<_> = dir
        .read_dir()
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .map(|e| e.path())
        .collect();
    assert!(staging.is_empty(), "staging folders left: {staging:?}");
    assert_clean(dir, &[pid]);
}

#[test]
fn ctrl_c_to_a_live_run_stops_every_stage_and_keeps_the_recording() {
    // Ctrl-C signals the whole process group: the orchestrator and every stage.
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("sigint-live");
    let out = dir.join("x");
    let child = start_streaming(&dir);
    std::thread::sleep(Duration::from_millis(2500));
    kill("INT", -i64::from(child.id()));
    assert_interrupted(&dir, &out, child, "SIGINT", 130);
    assert_kept(&out, true);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sigterm_to_a_live_orchestrator_stops_every_stage_and_keeps_the_recording() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("sigterm-live");
    let out = dir.join("x");
    let child = start_streaming(&dir);
    std::thread::sleep(Duration::from_millis(500));
    kill("TERM", i64::from(child.id()));
    assert_interrupted(&dir, &out, child, "SIGTERM", 143);
    assert_kept(&out, true);
    std::fs::remove_dir_all(&dir).ok();
}

/// A one-process run of 12 hours (several seconds of work) to `<dir>/x`, started; once its
/// staging folder holds `file` (`config.toml` hardly waits; `run.mcap`: it streams).
fn start_one_process(dir: &Path, args: &[&str], file: &str) -> Child {
    let cfg = config(dir, "12 h");
    let child = start(args, &cfg, &dir.join("x"), &[]);
    let deadline = Instant::now() + Duration::from_secs(60);
    while !staged(dir, file) {
        assert!(Instant::now() < deadline, "the run never began");
        std::thread::sleep(Duration::from_millis(10));
    }
    child
}

#[test]
fn ctrl_c_to_a_recording_one_process_run_keeps_the_recording() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("sigint-one");
    let out = dir.join("x");
    let child = start_one_process(&dir, &["--record"], "run.mcap");
    std::thread::sleep(Duration::from_millis(300));
    kill("INT", -i64::from(child.id()));
    assert_interrupted(&dir, &out, child, "SIGINT", 130);
    assert_kept(&out, true);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sigterm_to_a_one_process_run_while_it_plans_leaves_nothing() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("sigterm-one");
    let out = dir.join("x");
    // The staging folder exists: the stations are being planned.
    let child = start_one_process(&dir, &[], "");
    kill("TERM", i64::from(child.id()));
    assert_interrupted(&dir, &out, child, "SIGTERM", 143);
    assert!(!kept(&out).exists(), "nothing was recorded");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_next_live_run_removes_what_a_killed_run_left_and_only_that() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("sigkill");
    let child = start_streaming(&dir);
    let killed = child.id();
    // SIGKILL to the whole group: nothing of the run can clean up after itself.
    kill("KILL", -i64::from(killed));
    child.wait_with_output().unwrap();
    let left = ipc_files(killed);
    assert!(!left.is_empty(), "a killed run leaves its files");
    // The files of a run whose orchestrator lives (this test's PID) are not touched.
    let decoy = PathBuf::from(format!("/dev/shm/aris_{}x1_decoy", std::process::id()));
    std::fs::write(&decoy, b"").unwrap();

    let ran = aris(&["--live"], &config(&dir, "10 min"), &dir.join("next"), &[]);
    let err = String::from_utf8_lossy(&ran.output.stderr);
    assert!(ran.output.status.success(), "{err}");
    let run_id = left[0]
        .rsplit('/')
        .next()
        .and_then(|name| name.split('_').nth(1))
        .unwrap()
        .to_string();
    let said: Vec<&str> = err.lines().filter(|l| l.contains(&run_id)).collect();
    assert_eq!(said.len(), 1, "one line names the dead run: {err}");
    assert!(
        said[0].starts_with("aris: removed ") && said[0].contains("dead live run"),
        "{err}"
    );
    assert_eq!(ipc_files(killed), Vec::<String>::new(), "left behind");
    assert!(decoy.exists(), "a live run's file was removed");
    std::fs::remove_file(&decoy).ok();
    assert_clean(&dir, &[ran.pid]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_stages_of_a_killed_orchestrator_exit_by_themselves() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch("orphans");
    let mut child = start_streaming(&dir);
    kill("KILL", i64::from(child.id()));
    child.wait().unwrap();
    // Their standard input closes: they abort, giving their shared memory back.
    let deadline = Instant::now() + Duration::from_secs(20);
    while !stage_processes(&dir).is_empty() {
        assert!(Instant::now() < deadline, "orphaned stages still run");
        std::thread::sleep(Duration::from_millis(50));
    }
    // What a killed orchestrator itself held, the next run removes.
    let ran = aris(&["--live"], &config(&dir, "10 min"), &dir.join("next"), &[]);
    assert!(ran.output.status.success());
    assert_clean(&dir, &[child.id(), ran.pid]);
    std::fs::remove_dir_all(&dir).ok();
}
