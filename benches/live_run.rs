//! Benchmark: the default observation (15 h, 11 antennas) three ways, as whole `aris run`
//! commands — in one process, in one process recording every stream, and live (one process
//! per stage over iceoryx2, recording). Prints wall times and their ratios, the recording's
//! size per observed hour, and the IPC throughput of the live run.
//!
//!     cargo bench --bench live_run          (ARIS_BENCH_RUNS=3 for more repeats)
//!
//! Figures, not assertions: these machines are shared and noisy; each ratio is measured
//! within one run of this benchmark (the best of the repeats of each way).

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use recordings::recording::{read_file, scan};

fn run(args: &[&str], out: &Path) -> f64 {
    std::fs::remove_dir_all(out).ok();
    let t = Instant::now();
    let st = Command::new(env!("CARGO_BIN_EXE_aris"))
        .args(["run", "--quiet", "--out"])
        .arg(out)
        .args(args)
        .status()
        .expect("aris runs");
    assert!(st.success(), "aris run {args:?} failed");
    t.elapsed().as_secs_f64()
}

fn main() {
    let runs: usize = std::env::var("ARIS_BENCH_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2);
    let dir = std::env::temp_dir().join(format!("aris-bench-live-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    let ways: [(&str, &[&str]); 3] = [
        ("one process", &[]),
        ("one process + record", &["--record"]),
        ("live (iceoryx2) + record", &["--live"]),
    ];
    let mut best = [f64::INFINITY; 3];
    for r in 0..runs {
        for (k, (name, args)) in ways.iter().enumerate() {
            let t = run(args, &dir.join(format!("w{k}")));
            best[k] = best[k].min(t);
            println!("run {r}: {name:26} {t:6.2} s");
        }
    }
    println!();
    for (k, (name, _)) in ways.iter().enumerate() {
        println!(
            "{name:26} best {:6.2} s  ({:.2} x the one-process run)",
            best[k],
            best[k] / best[0]
        );
    }
    let path = dir.join("w2").join("run.mcap");
    let bytes = read_file(&path).expect("the live recording");
    let report = scan(&bytes, |_| {});
    let hours = report
        .header("bench")
        .map(|h| f64::from(h.duration_s) / 3600.0)
        .unwrap_or(f64::NAN);
    let stations = report
        .topics
        .keys()
        .filter(|t| t.starts_with("/station/"))
        .count() as u64;
    let station_msgs: u64 = report
        .topics
        .iter()
        .filter(|(t, _)| t.starts_with("/station/"))
        .map(|(_, s)| s.count)
        .sum();
    // Deliveries: each station sample to correlator, imager and recorder; fringes to
    // calibrator, imager, recorder; calibrated to imager and recorder; solutions to recorder.
    let count = |t: &str| report.topics.get(t).map_or(0, |s| s.count);
    let deliveries = 3 * station_msgs
        + 3 * count("/correlator/fringes")
        + 2 * count("/calibrator/calibrated")
        + count("/calibrator/solutions");
    println!(
        "recording: {:.1} MB for {hours:.1} h observed = {:.1} MB per observed hour ({} messages, {stations} stations)",
        bytes.len() as f64 / 1e6,
        bytes.len() as f64 / 1e6 / hours,
        report.messages
    );
    println!(
        "live IPC: {} messages published, {deliveries} deliveries in {:.2} s = {:.0} samples/s delivered (whole run, planning included)",
        report.messages,
        best[2],
        deliveries as f64 / best[2]
    );
    println!(
        "recording overhead in one process: {:.2} s ({:.0} %)",
        best[1] - best[0],
        100.0 * (best[1] - best[0]) / best[0]
    );
    std::fs::remove_dir_all(&dir).ok();
}
