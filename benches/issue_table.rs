//! Benchmark: every figure of the performance table in the README's Benchmark section, each
//! the median of `ARIS_BENCH_RUNS` (default 5) whole `aris` commands, with the CPU time and
//! peak resident memory of each command from `wait4` (its own and its waited-for children's,
//! so a `--live` run counts its stage processes):
//!
//! - the default 15-h, 11-antenna observation in one process: wall, CPU, peak memory;
//! - the same recording (`--record`) and live (`--live`, which records): the recording
//!   overhead and the live / one-process ratio, like for like (both recording);
//! - a reuse group of the figure 4-9 grid (one separation and angle, 3 bands x 3 C_w x ODDA
//!   2 and 32 cm: 18 simulations of 15 h on one planned array, one thread) and one simulation
//!   planned afresh: CPU per simulation; from the two, the planning `P` and the stream `S` of
//!   a simulation (`C18 = P + 18 S`, `C1 = P + S`), and figure 4-9 at its 16 angles
//!   (80 groups of 45 simulations) on two cores, `80 (P + 45 S) / 2`;
//! - the peak memory of one longer run (`ARIS_BENCH_LONG_DAYS`, default 2; 0 skips it) and the
//!   30-day observation's, extrapolated linearly from it and the default run.
//!
//!     cargo bench --bench issue_table
//!
//! `ARIS_BENCH_BIN=path/to/aris` measures another build of `aris` instead (an older commit's,
//! for a table of before and after taken under the same load).
//!
//! Figures, not assertions: the machines are shared and noisy, so CPU time (not wall time)
//! is the figure to compare between builds.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// What one command cost.
#[derive(Debug, Clone, Copy)]
struct Usage {
    /// Wall-clock seconds.
    wall_s: f64,
    /// User plus system CPU seconds.
    cpu_s: f64,
    /// Peak resident memory, MB.
    rss_mb: f64,
}

/// Run `aris args...` to completion and measure it; exits the benchmark if it fails.
fn aris(args: &[&str]) -> Usage {
    let t = Instant::now();
    let bin =
        std::env::var_os("ARIS_BENCH_BIN").unwrap_or_else(|| env!("CARGO_BIN_EXE_aris").into());
    let child = Command::new(bin)
        .args(args)
        .stdout(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| fail(&format!("aris {args:?} did not start: {e}")));
    let pid = child.id() as libc::pid_t;
    let mut status: libc::c_int = 0;
    // SAFETY: `rusage` is plain data that wait4 fills in; `pid` is our own child, waited for
    // here only (the `Child` handle is dropped without waiting).
    let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut ru) };
    let wall_s = t.elapsed().as_secs_f64();
    drop(child);
    if r != pid || !libc::WIFEXITED(status) || libc::WEXITSTATUS(status) != 0 {
        fail(&format!("aris {args:?} failed (wait status {status})"));
    }
    let secs = |tv: libc::timeval| tv.tv_sec as f64 + tv.tv_usec as f64 * 1e-6;
    Usage {
        wall_s,
        cpu_s: secs(ru.ru_utime) + secs(ru.ru_stime),
        rss_mb: ru.ru_maxrss as f64 / 1024.0,
    }
}

/// Print `msg` and end the benchmark with a failure.
fn fail(msg: &str) -> ! {
    eprintln!("{msg}");
    std::process::exit(1);
}

/// The median of `v` (the upper one of an even count).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Medians of wall, CPU and memory over `runs`.
fn medians(runs: &[Usage]) -> Usage {
    Usage {
        wall_s: median(runs.iter().map(|u| u.wall_s).collect()),
        cpu_s: median(runs.iter().map(|u| u.cpu_s).collect()),
        rss_mb: median(runs.iter().map(|u| u.rss_mb).collect()),
    }
}

/// Write `text` to `path`, or end the benchmark saying why not.
fn write(path: &Path, text: &str) {
    std::fs::write(path, text)
        .unwrap_or_else(|e| fail(&format!("cannot write {}: {e}", path.display())));
}

/// The environment variable `key` parsed, else `default`.
fn env_or<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The 18-simulation reuse group of figure 4-9 (one separation and angle, ODDA 2 and 32 cm).
fn reuse_group() -> String {
    let preset = aris::sweep::preset("fig4-9").unwrap_or_else(|e| fail(&format!("{e}")));
    let group = preset
        .replace("position_angles = 16", "position_angles = [\"0 deg\"]")
        .replace(
            "values = [\"0.5 deg\", \"1 deg\", \"2 deg\", \"4 deg\", \"8 deg\"]",
            "values = [\"2 deg\"]",
        )
        .replace(
            "values = [\"2 cm\", \"4 cm\", \"8 cm\", \"16 cm\", \"32 cm\"]",
            "values = [\"2 cm\", \"32 cm\"]",
        );
    if group.contains("position_angles = 16") || !group.contains("[\"2 deg\"]") {
        fail("the fig4-9 preset's axes changed: update the reuse group of this benchmark");
    }
    group
}

/// One simulation of the default observation at a new position angle, planned afresh.
const ONE_SIMULATION: &str =
    "[sweep]\nname = \"one\"\nposition_angles = [\"22.5 deg\"]\nseeds = [1]\n";

fn main() {
    let runs: usize = env_or("ARIS_BENCH_RUNS", 5).max(1);
    let long_days: f64 = env_or("ARIS_BENCH_LONG_DAYS", 2.0);
    let dir = std::env::temp_dir().join(format!("aris-bench-table-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| fail(&format!("scratch folder: {e}")));
    let out = |name: &str| -> PathBuf { dir.join(name) };
    let s = |p: &Path| p.to_string_lossy().into_owned();

    // The default observation three ways, interleaved so that they share the machine's load.
    let (mut plain, mut record, mut live) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..runs {
        plain.push(aris(&["run", "--quiet", "--out", &s(&out("plain"))]));
        record.push(aris(&[
            "run",
            "--quiet",
            "--record",
            "--out",
            &s(&out("record")),
        ]));
        live.push(aris(&[
            "run",
            "--quiet",
            "--live",
            "--out",
            &s(&out("live")),
        ]));
        println!(
            "run {k}: plain {:.2} s ({:.2} s CPU), --record {:.2} s ({:.2} s CPU), --live {:.2} s ({:.2} s CPU)",
            plain[k].wall_s,
            plain[k].cpu_s,
            record[k].wall_s,
            record[k].cpu_s,
            live[k].wall_s,
            live[k].cpu_s
        );
    }
    let (plain, record, live) = (medians(&plain), medians(&record), medians(&live));

    // Sweeps, one thread.
    let group = out("group.toml");
    write(&group, &reuse_group());
    let one = out("one.toml");
    write(&one, ONE_SIMULATION);
    let sweep = |config: &Path, name: &str| {
        let folder = out(name);
        std::fs::remove_dir_all(&folder).ok();
        aris(&[
            "sweep",
            "--config",
            &s(config),
            "--threads",
            "1",
            "--quiet",
            "--out",
            &s(&folder),
        ])
    };
    let (mut c18, mut c1) = (Vec::new(), Vec::new());
    for k in 0..runs {
        c18.push(sweep(&group, "group").cpu_s);
        c1.push(sweep(&one, "one").cpu_s);
        println!(
            "sweep {k}: reuse group of 18 {:.2} s CPU, one simulation afresh {:.2} s CPU",
            c18[k], c1[k]
        );
    }
    let (c18, c1) = (median(c18), median(c1));
    let stream = (c18 - c1) / 17.0;
    let planning = c1 - stream;
    let fig49_s = 80.0 * (planning + 45.0 * stream) / 2.0;

    // Memory against duration: one longer run.
    let long = (long_days > 0.0).then(|| {
        let cfg = out("long.toml");
        write(
            &cfg,
            &format!("[observation]\nduration = \"{long_days} d\"\n"),
        );
        aris(&[
            "run",
            "--quiet",
            "--config",
            &s(&cfg),
            "--out",
            &s(&out("long")),
        ])
    });

    println!();
    println!("medians of {runs} (CPU = user + system, memory = peak resident):");
    println!(
        "default run, one process, wall          {:8.2} s",
        plain.wall_s
    );
    println!(
        "default run, CPU                        {:8.2} s",
        plain.cpu_s
    );
    println!(
        "default run, peak memory                {:8.2} GB",
        plain.rss_mb / 1024.0
    );
    println!(
        "sweep simulation with reuse, CPU        {:8.2} s  (group of 18 / 18: {c18:.2} s; planning P = {planning:.2} s, stream S = {stream:.2} s)",
        c18 / 18.0
    );
    println!("simulation planned afresh, CPU          {c1:8.2} s");
    println!(
        "figure 4-9 at 16 angles, 2 cores        {:8.1} min (80 (P + 45 S) / 2, from CPU)",
        fig49_s / 60.0
    );
    println!(
        "--live / one process, both recording    {:8.2} wall ({:.2} CPU)",
        live.wall_s / record.wall_s,
        live.cpu_s / record.cpu_s
    );
    println!(
        "recording overhead, --record / plain    {:8.2} wall ({:.2} CPU)",
        record.wall_s / plain.wall_s,
        record.cpu_s / plain.cpu_s
    );
    if let Some(l) = long {
        let days0 = 15.0 / 24.0;
        let slope = (l.rss_mb - plain.rss_mb) / (long_days - days0);
        println!(
            "memory growth: {:.2} GB at 15 h, {:.2} GB at {long_days} d (one run, {:.1} s CPU) = {:.0} MB per day; 30 days extrapolated {:.1} GB",
            plain.rss_mb / 1024.0,
            l.rss_mb / 1024.0,
            l.cpu_s,
            slope,
            (plain.rss_mb + slope * (30.0 - days0)) / 1024.0
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
