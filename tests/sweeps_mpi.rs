//! Sweeps over MPI ranks (issue 11): `mpirun -n N aris sweep` writes the files of the
//! one-process sweep byte for byte whatever N, reports a failed simulation with its rank and
//! keeps the others' results, survives a crashed rank through `--resume`, and a build without
//! MPI refuses to run under a launcher.
//!
//! The MPI tests need Open MPI (`mpirun`, `mpicc`): they build `aris --features mpi` once
//! into `<target>/mpi` (the first time rebuilds every dependency there, about 4-5 minutes on
//! 2 cores) and skip with a message where MPI is not installed, except under CI (`CI` set),
//! where `.ci/run` installs it and a missing MPI is a failure.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The small grid of tests/sweeps.rs: 32 simulations in 4 reuse groups (work units).
const SMALL: &str = include_str!("sweep-files/small.toml");

/// The files that must be byte-identical (timing.json holds wall-clock times).
const COMPARED: [&str; 3] = ["results.json", "points.csv", "simulations.csv"];

/// An MPI job that has not ended by then has hung.
const JOB_TIMEOUT: Duration = Duration::from_secs(600);

/// The MPI build (every dependency, the first time) that has not ended by then has hung.
const BUILD_TIMEOUT: Duration = Duration::from_secs(1800);

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aris-mpi-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The sweep file, written once.
fn small_toml() -> &'static Path {
    static FILE: OnceLock<PathBuf> = OnceLock::new();
    FILE.get_or_init(|| {
        let f = scratch("spec").join("small.toml");
        std::fs::write(&f, SMALL).unwrap();
        f
    })
}

/// Run to the end (or fail the test after `timeout`).
fn run_for(mut cmd: Command, timeout: Duration) -> Output {
    let what = format!("{cmd:?}");
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > timeout {
            let _ = child.kill();
            panic!("{what} did not end in {timeout:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

/// Run an aris command to the end (or fail the test after [`JOB_TIMEOUT`]).
fn run(cmd: Command) -> Output {
    run_for(cmd, JOB_TIMEOUT)
}

/// The one-process sweep (the build without MPI), made once.
fn reference() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = scratch("reference").join("sweep");
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_aris"));
        cmd.args(["sweep", "--quiet", "--config"])
            .arg(small_toml())
            .arg("--out")
            .arg(&dir);
        let o = run(cmd);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        dir
    })
}

/// What `<program> --version` prints first, if it runs.
fn version(program: &str) -> Option<String> {
    let o = Command::new(program).arg("--version").output().ok()?;
    let text = String::from_utf8_lossy(&o.stdout);
    o.status
        .success()
        .then(|| text.lines().next().unwrap_or_default().to_string())
}

/// `aris` built with `--features mpi` (once per test binary), or None (with a message)
/// where MPI is not installed.
fn mpi_aris() -> Option<&'static Path> {
    static BIN: OnceLock<Option<PathBuf>> = OnceLock::new();
    BIN.get_or_init(|| {
        // The tests drive Open MPI's mpirun (its --oversubscribe, root variables).
        let mpirun = version("mpirun");
        if !(mpirun.as_ref().is_some_and(|v| v.contains("Open MPI")) && version("mpicc").is_some())
        {
            let found = mpirun.unwrap_or_else(|| "no mpirun".into());
            assert!(
                std::env::var_os("CI").is_none(),
                "CI is set but Open MPI is not installed (found: {found}): .ci/run installs it"
            );
            eprintln!(
                "skipped: MPI sweeps need Open MPI (mpirun, mpicc) and libclang (found: {found}); on Debian: apt-get install openmpi-bin libopenmpi-dev libclang-dev"
            );
            return None;
        }
        // target/release/aris -> target/mpi
        let target = Path::new(env!("CARGO_BIN_EXE_aris"))
            .ancestors()
            .nth(2)
            .unwrap()
            .join("mpi");
        let t0 = Instant::now();
        let mut cmd = Command::new(option_env!("CARGO").unwrap_or("cargo"));
        cmd.args(["build", "--release", "--features", "mpi", "--bin", "aris"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .env("CARGO_TARGET_DIR", &target);
        let o = run_for(cmd, BUILD_TIMEOUT);
        assert!(
            o.status.success(),
            "building aris with MPI: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        eprintln!(
            "built aris --features mpi in {:.0} s ({})",
            t0.elapsed().as_secs_f64(),
            target.display()
        );
        Some(target.join("release").join("aris"))
    })
    .as_deref()
}

/// `mpirun -n <ranks> <aris> sweep --quiet --threads 1 <args>`, as root if need be, with
/// more ranks than cores allowed and no pinning (concurrent tests share the cores).
fn mpirun(aris: &Path, ranks: usize, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new("mpirun");
    cmd.args([
        "-n",
        &ranks.to_string(),
        "--oversubscribe",
        "--bind-to",
        "none",
    ])
    .arg(aris)
    .args(["sweep", "--quiet", "--threads", "1"])
    .args(args)
    .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
    .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    .envs(env.iter().copied());
    run(cmd)
}

fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file))
        .unwrap_or_else(|e| panic!("{}: {e}", dir.join(file).display()))
}

/// The result lines, sorted (they are appended in the order they arrive).
fn lines(dir: &Path) -> Vec<String> {
    let mut l: Vec<String> = read(dir, "simulations.jsonl")
        .lines()
        .map(String::from)
        .collect();
    l.sort();
    l
}

fn assert_same_as_reference(dir: &Path, what: &str) {
    let r = reference();
    for f in COMPARED {
        assert!(read(dir, f) == read(r, f), "{what}: {f} differs");
    }
    assert_eq!(lines(dir), lines(r), "{what}: simulations.jsonl differs");
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn one_two_and_three_ranks_write_the_one_process_files() {
    let Some(aris) = mpi_aris() else { return };
    for ranks in [1, 2, 3] {
        let dir = scratch(&format!("ranks{ranks}")).join("sweep");
        let config = small_toml().to_str().unwrap();
        let o = mpirun(
            aris,
            ranks,
            &["--config", config, "--out", dir.to_str().unwrap()],
            &[],
        );
        assert!(o.status.success(), "{ranks} ranks: {}", text(&o));
        assert_same_as_reference(&dir, &format!("{ranks} ranks"));
        let timing: serde_json::Value = serde_json::from_str(&read(&dir, "timing.json")).unwrap();
        assert_eq!(timing["ranks"], ranks, "{timing}");
        assert_eq!(timing["threads"], ranks, "one thread a rank: {timing}");
        assert_eq!(timing["planned_arrays"], 4, "{timing}");
        assert_eq!(timing["simulated"], 32, "{timing}");
        // Every rank asks at the start and 4 units go round: each rank normally runs at
        // least one (asserted for two, so that a rank slow to start cannot fail the test).
        let per_rank: Vec<u64> = timing["units_per_rank"]
            .as_array()
            .unwrap()
            .iter()
            .map(|u| u.as_u64().unwrap())
            .collect();
        assert_eq!(per_rank.len(), ranks, "{timing}");
        assert_eq!(per_rank.iter().sum::<u64>(), 4, "{timing}");
        let busy = per_rank.iter().filter(|&&u| u > 0).count();
        assert!(busy >= ranks.min(2), "{timing}");
    }
}

#[test]
fn a_failed_simulation_on_a_rank_is_reported_and_resume_reruns_only_it() {
    let Some(aris) = mpi_aris() else { return };
    let dir = scratch("failed").join("sweep");
    let config = small_toml().to_str().unwrap();
    let o = mpirun(
        aris,
        2,
        &["--config", config, "--out", dir.to_str().unwrap()],
        &[("ARIS_TEST_SWEEP_FAULT", "fail:13")],
    );
    let out = text(&o);
    assert!(!o.status.success(), "{out}");
    for needle in [
        "1 of 32 simulations failed",
        "simulation 13 (band = 8.4 GHz, troposphere = poor, separation = 4 deg, ODDA = 2 cm) on rank",
        "injected failure",
        "--resume",
    ] {
        assert!(out.contains(needle), "output lacks {needle:?}: {out}");
    }
    // The other units went on: every other result is kept, none is written twice.
    let kept = lines(&dir);
    assert_eq!(kept.len(), 31, "{kept:?}");
    assert!(!kept.iter().any(|l| l.starts_with("{\"sim\":13,")));
    assert!(!dir.join("results.json").exists());
    // Resumed on one machine, without MPI: only simulation 13 runs.
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_aris"));
    cmd.args(["sweep", "--quiet", "--resume"]).arg(&dir);
    let o = run(cmd);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("1 simulations run (31 found done"), "{out}");
    assert_same_as_reference(&dir, "failed and resumed");
}

#[test]
fn a_crashed_rank_keeps_what_arrived_and_resume_completes_the_sweep() {
    let Some(aris) = mpi_aris() else { return };
    let dir = scratch("crashed").join("sweep");
    let config = small_toml().to_str().unwrap();
    // Simulation 31 is in the fourth unit: handed out only once a rank has finished one
    // (three ranks take the first three), so at least that unit's 8 results are in.
    let o = mpirun(
        aris,
        3,
        &["--config", config, "--out", dir.to_str().unwrap()],
        &[("ARIS_TEST_SWEEP_FAULT", "die:31")],
    );
    let out = text(&o);
    assert!(!o.status.success(), "{out}");
    assert!(out.contains("injected crash at simulation 31"), "{out}");
    let kept = lines(&dir);
    assert!(
        (8..32).contains(&kept.len()),
        "{} results: {out}",
        kept.len()
    );
    assert!(!dir.join("results.json").exists());
    // Resumed over two ranks: what is missing, and the one-process files.
    let o = mpirun(aris, 2, &["--resume", dir.to_str().unwrap()], &[]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert!(
        out.contains(&format!(
            "{} simulations run ({} found done",
            32 - kept.len(),
            kept.len()
        )),
        "{out}"
    );
    assert_same_as_reference(&dir, "crashed and resumed");
}

#[cfg(not(feature = "mpi"))]
#[test]
fn a_build_without_mpi_refuses_to_run_as_one_of_several_ranks() {
    let dir = scratch("refused").join("sweep");
    for (var, value) in [("OMPI_COMM_WORLD_SIZE", "4"), ("PMI_SIZE", "2")] {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_aris"));
        cmd.args(["sweep", "--quiet", "--config"])
            .arg(small_toml())
            .arg("--out")
            .arg(&dir)
            .env(var, value);
        let o = run(cmd);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        let seen = format!("{var}={value}");
        for needle in [seen.as_str(), "built without MPI", "--features mpi"] {
            assert!(err.contains(needle), "stderr lacks {needle:?}: {err}");
        }
        assert!(!dir.exists(), "nothing should be written");
    }
}
