//! Sweeps (issue 8): deterministic whatever the thread count, resumable, sharing planning
//! only where it equals planning each simulation, the fit of section 4.3, errors a user can
//! act on (exit code 2, naming the file, line and key), and a failed simulation that stops
//! none of the others (issue 11; over MPI ranks: tests/sweeps_mpi.rs).

use std::path::{Path, PathBuf};
use std::process::Command;

use aris::sweep::{self, RunOptions};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aris-sweeps-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A small grid: 30-min observations, 2 position angles, C_w 1 and 4, two separations, ODDA
/// 2 and 32 cm, two bands: 32 simulations over 4 planned arrays.
const SMALL: &str = include_str!("sweep-files/small.toml");

fn run_small(text: &str, name: &str, opts: &RunOptions) -> (PathBuf, sweep::exec::RunStats) {
    let grid = sweep::load_grid(text, "small.toml").unwrap();
    let dir = scratch(name);
    sweep::create_folder(&dir, &grid).unwrap();
    let (stats, complete) = sweep::run_folder(&dir, &grid, opts).unwrap();
    assert!(complete || opts.limit.is_some());
    (dir, stats)
}

fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file)).unwrap()
}

#[test]
fn one_and_two_threads_give_byte_identical_results() {
    let (a, sa) = run_small(
        SMALL,
        "t1",
        &RunOptions {
            threads: Some(1),
            ..RunOptions::default()
        },
    );
    let (b, sb) = run_small(
        SMALL,
        "t2",
        &RunOptions {
            threads: Some(2),
            ..RunOptions::default()
        },
    );
    assert_eq!((sa.threads, sb.threads), (1, 2));
    assert_eq!(sa.simulated, 32);
    // The paper's reuse: one planned array per separation and position angle.
    assert_eq!(sa.planned_arrays, 4);
    for f in ["results.json", "points.csv", "simulations.csv"] {
        assert_eq!(
            read(&a, f),
            read(&b, f),
            "{f} differs between 1 and 2 threads"
        );
    }
    // Each point averages its two angles (section 4.2.1).
    let r = sweep::read_results(&a).unwrap();
    assert_eq!(r.points.len(), 16);
    for p in &r.points {
        let sims: Vec<_> = r
            .simulations
            .iter()
            .filter(|s| s.point == p.point)
            .collect();
        assert_eq!(sims.len(), 2);
        let mean = (sims[0].coherence + sims[1].coherence) / 2.0;
        assert!((p.coherence - mean).abs() < 1e-15);
        assert!((p.coherence_loss - (1.0 - mean)).abs() < 1e-15);
    }
    // The same draws at the same angle for every point; different ones between angles.
    let seeds: std::collections::BTreeSet<u64> = r.simulations.iter().map(|s| s.seed).collect();
    assert_eq!(seeds.len(), 2);
}

#[test]
fn shared_planning_equals_planning_each_simulation() {
    // C_w 1 -> 4 is a power-of-two ratio: bit for bit.
    let (a, _) = run_small(SMALL, "reuse", &RunOptions::default());
    let (b, sb) = run_small(
        SMALL,
        "direct",
        &RunOptions {
            reuse: false,
            ..RunOptions::default()
        },
    );
    assert_eq!(sb.planned_arrays, 32);
    assert_eq!(read(&a, "results.json"), read(&b, "results.json"));
    // C_w 1 -> 3: the scaled screen agrees with the generated one to rounding.
    let three = SMALL
        .replace("\"troposphere.c_w\" = 4.0", "\"troposphere.c_w\" = 3.0")
        .replace("position_angles = 2", "position_angles = 1")
        .replace("values = [\"1 deg\", \"4 deg\"]", "values = [\"1 deg\"]");
    let (c, _) = run_small(&three, "reuse3", &RunOptions::default());
    let (d, _) = run_small(
        &three,
        "direct3",
        &RunOptions {
            reuse: false,
            ..RunOptions::default()
        },
    );
    let (rc, rd) = (
        sweep::read_results(&c).unwrap(),
        sweep::read_results(&d).unwrap(),
    );
    for (x, y) in rc.simulations.iter().zip(&rd.simulations) {
        assert!(
            (x.coherence - y.coherence).abs() < 1e-6 * y.coherence.abs().max(1e-3),
            "{} vs {}",
            x.coherence,
            y.coherence
        );
        assert!(
            (x.astrometric_offset_uas - y.astrometric_offset_uas).abs() < 0.05,
            "{} vs {}",
            x.astrometric_offset_uas,
            y.astrometric_offset_uas
        );
    }
}

#[test]
fn an_interrupted_sweep_resumes_to_the_uninterrupted_result() {
    let (whole, _) = run_small(SMALL, "whole", &RunOptions::default());
    // Stop after 11 simulations, then damage the last line as a kill mid-write would.
    let (part, s1) = run_small(
        SMALL,
        "part",
        &RunOptions {
            limit: Some(11),
            ..RunOptions::default()
        },
    );
    assert_eq!(s1.simulated, 11);
    assert!(!part.join("results.json").exists());
    let lines = part.join(sweep::exec::RESULTS_LINES);
    let mut text = read(&part, sweep::exec::RESULTS_LINES);
    text.push_str("{\"sim\":31,\"point\":15,\"position_an");
    std::fs::write(&lines, text).unwrap();
    let grid = sweep::load_folder(&part).unwrap();
    let (s2, complete) = sweep::run_folder(&part, &grid, &RunOptions::default()).unwrap();
    assert!(complete);
    assert_eq!((s2.resumed, s2.simulated), (11, 21));
    for f in ["results.json", "points.csv", "simulations.csv"] {
        assert_eq!(
            read(&whole, f),
            read(&part, f),
            "{f}: resumed differs from uninterrupted"
        );
    }
    // The damaged line is gone, every simulation is there once.
    assert_eq!(read(&part, sweep::exec::RESULTS_LINES).lines().count(), 32);
}

#[test]
fn a_failed_simulation_is_reported_the_others_kept_and_resume_reruns_it() {
    let (whole, _) = run_small(SMALL, "unfailed", &RunOptions::default());
    let spec = scratch("failing-spec");
    std::fs::create_dir_all(&spec).unwrap();
    std::fs::write(spec.join("small.toml"), SMALL).unwrap();
    let dir = scratch("failing");
    let o = Command::new(env!("CARGO_BIN_EXE_aris"))
        .args(["sweep", "--quiet", "--config"])
        .arg(spec.join("small.toml"))
        .arg("--out")
        .arg(&dir)
        .env("ARIS_TEST_SWEEP_FAULT", "fail:3")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    for needle in [
        "1 of 32 simulations failed",
        "simulation 3 (band = 8.4 GHz, troposphere = good, separation = 1 deg, ODDA = 32 cm): injected failure",
        "--resume",
    ] {
        assert!(err.contains(needle), "stderr lacks {needle:?}: {err}");
    }
    // The other 31 went on and are kept; nothing is complete yet.
    assert_eq!(read(&dir, sweep::exec::RESULTS_LINES).lines().count(), 31);
    assert!(!dir.join("results.json").exists());
    let grid = sweep::load_folder(&dir).unwrap();
    let (s, complete) = sweep::run_folder(&dir, &grid, &RunOptions::default()).unwrap();
    assert!(complete);
    assert_eq!((s.resumed, s.simulated, s.planned_arrays), (31, 1, 1));
    for f in ["results.json", "points.csv", "simulations.csv"] {
        assert_eq!(read(&whole, f), read(&dir, f), "{f}: resumed differs");
    }
}

#[test]
fn the_saturation_fit_recovers_known_parameters() {
    let (q0, xi): (f64, f64) = (0.83, 1.27);
    let snr = [0.86, 2.15, 4.3, 6.45, 8.6];
    let exact: Vec<(f64, f64)> = snr
        .iter()
        .map(|&s| (s, q0 * (1.0 - (-xi * s).exp())))
        .collect();
    let f = sweep::fit::fit_saturation(&exact).unwrap();
    assert!(
        (f.q0 - q0).abs() < 1e-6 && (f.xi - xi).abs() < 1e-5,
        "{f:?}"
    );
    // With +-0.005 of deterministic scatter the parameters stay within a few percent.
    let noisy: Vec<(f64, f64)> = exact
        .iter()
        .enumerate()
        .map(|(i, &(s, q))| (s, q + if i % 2 == 0 { 0.005 } else { -0.005 }))
        .collect();
    let g = sweep::fit::fit_saturation(&noisy).unwrap();
    assert!((g.q0 - q0).abs() < 0.02 && (g.xi - xi).abs() < 0.1, "{g:?}");
    assert!(sweep::fit::fit_saturation(&exact[..1]).is_none());
}

#[test]
fn space_baselines_only_images_fewer_visibilities() {
    let one = SMALL
        .replace("position_angles = 2", "position_angles = 1")
        .replace("values = [\"1 deg\", \"4 deg\"]", "values = [\"1 deg\"]")
        .replace("values = [\"2 cm\", \"32 cm\"]", "values = [\"2 cm\"]")
        // The satellite is in the Earth's shadow around the perigee at the start: 2 h.
        .replace(
            "observation.duration = \"30 min\"",
            "observation.duration = \"2 h\"",
        );
    let (all, _) = run_small(&one, "all", &RunOptions::default());
    let (space, _) = run_small(
        &one.replace("seeds = [7]", "seeds = [7]\nspace_baselines_only = true"),
        "space",
        &RunOptions::default(),
    );
    let (a, s) = (
        sweep::read_results(&all).unwrap(),
        sweep::read_results(&space).unwrap(),
    );
    for (x, y) in a.simulations.iter().zip(&s.simulations) {
        // 10 of 55 baselines have the satellite; it observes less of the time.
        assert!(
            y.visibilities > 0 && y.visibilities * 4 < x.visibilities,
            "{} vs {}",
            y.visibilities,
            x.visibilities
        );
    }
}

#[test]
fn simulating_in_one_thread_equals_the_threaded_pipeline() {
    let presets: Vec<String> = vec![];
    let (mut s, text) = aris::config::load(&aris::config::Sources {
        presets: &presets,
        file: None,
    })
    .unwrap();
    s.duration_s = 1800;
    let threaded = aris::threads::run(&s, &text, false).unwrap();
    let planned = pipeline::plan(&s, &text, &aris::interrupt::stop).unwrap();
    let here =
        pipeline::simulate_here(&s, planned.header.clone(), &planned.stations, false).unwrap();
    assert_eq!(
        threaded.image.peak.flux_jy_per_beam.to_bits(),
        here.image.peak.flux_jy_per_beam.to_bits()
    );
    assert_eq!(threaded.image.restored, here.image.restored);
    assert_eq!(threaded.phases.len(), here.phases.len());
    // Imaging only (the sweeps' taps): the same image.
    let lean = pipeline::simulate_here(&s, planned.header, &planned.stations, true).unwrap();
    assert_eq!(threaded.image.restored, lean.image.restored);
    assert!(lean.phases.is_empty());
}

fn aris(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aris"))
        .args(args)
        .output()
        .expect("the aris binary runs")
}

#[test]
fn bad_sweep_files_exit_2_naming_the_file_line_and_key() {
    let dir = scratch("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        (
            SMALL.replace("key = \"space.odda\"", "key = \"space.oda\""),
            vec!["bad.toml", "line", "space[0].oda", "known here", "odda"],
        ),
        (
            SMALL.replace(
                "values = [\"1 deg\", \"4 deg\"]",
                "values = [\"1 deg\", \"400 deg\"]",
            ),
            vec!["bad.toml", "sources.separation", "400"],
        ),
        (
            SMALL.replace(
                "[[axis]]\nname = \"band\"",
                "[[axis]]\nname = \"band\"\ncolour = 1",
            ),
            vec!["bad.toml", "line", "colour"],
        ),
        (
            SMALL.replace("presets = [\"8ghz\"]", "presets = [\"9ghz\"]"),
            vec!["bad.toml", "9ghz", "known presets"],
        ),
        (
            format!("{SMALL}\n[[plot]]\nkind = \"offset\"\nfile = \"o\"\nx = \"separaton\"\n"),
            vec!["bad.toml", "line", "separaton", "axes: band"],
        ),
    ];
    for (k, (text, needles)) in cases.iter().enumerate() {
        let f = dir.join("bad.toml");
        std::fs::write(&f, text).unwrap();
        let out = dir.join(format!("out{k}"));
        let o = aris(&[
            "sweep",
            "--quiet",
            "--config",
            f.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "case {k}: {err}");
        for n in needles {
            assert!(err.contains(n), "case {k}: stderr lacks {n:?}: {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "case {k}: nothing should be written");
    }
    let o = aris(&["sweep", "--resume", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a sweep folder"));
    let o = aris(&["sweep", "--preset", "fig9-9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("fig4-9"));
    let o = aris(&["report", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn every_preset_expands() {
    for (name, _, text) in sweep::PRESETS {
        let g = sweep::load_grid(text, name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(g.n_sims() > 0);
    }
    let g = sweep::load_grid(sweep::preset("fig4-9").unwrap(), "fig4-9").unwrap();
    assert_eq!(g.n_sims(), 3600);
}
