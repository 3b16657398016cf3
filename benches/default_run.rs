//! Benchmark: the built-in default observation (the paper's standard 15-h, 11-antenna, 1-s
//! observation at 43 GHz, imaging included), end to end in one process, in release mode.
//!
//! `cargo bench --bench default_run` prints the wall-clock time of each run and of its phases
//! (station planning incl. tropospheric screens, streaming through correlator and
//! calibrator, imaging). Figures, not assertions: these machines are shared and noisy.

use std::time::Instant;

use aris::config::{Sources, load};

fn main() {
    let runs: usize = std::env::var("ARIS_BENCH_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5);
    let (settings, text) = match load(&Sources::default()) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let mut totals = Vec::new();
    println!(
        "default observation: {} s x {} stations, {} run(s)",
        settings.duration_s,
        settings.ground_stations.len() + settings.space.len(),
        runs
    );
    for k in 0..runs {
        let t = Instant::now();
        let r = match aris::threads::run(&settings, &text, false) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("run failed: {e:#}");
                std::process::exit(1);
            }
        };
        let total = t.elapsed().as_secs_f64();
        totals.push(total);
        let phase = |k: &str| r.timing.get(k).copied().unwrap_or(f64::NAN);
        println!(
            "run {k}: {total:.3} s (plan stations {:.3} s, stream {:.3} s, image {:.3} s); {} visibilities, coherence {:.3}",
            phase("plan_stations_s"),
            phase("stream_s"),
            phase("image_s"),
            r.image.n_visibilities,
            r.image.coherence(settings.target.flux_jy)
        );
    }
    totals.sort_by(f64::total_cmp);
    println!(
        "min {:.3} s, median {:.3} s",
        totals[0],
        totals[totals.len() / 2]
    );
}
