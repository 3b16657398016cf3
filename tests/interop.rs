//! Interoperability with real clients: the exchange files of `aris run --export` open in
//! CASA (importfitsidi, importuvfits, tclean), pyuvdata and astropy, and say what we simulated.
//!
//! One small observation (tests/interop/observation.toml over the 8ghz preset: VSOP-2 and six
//! VLBA antennas, 2 h, a 1-Jy target 180 uas off the phase centre) is run and exported; a dump
//! of sampled records and of our image measurements (`ours.json`) is what the Python checks
//! (tests/interop/check_*.py) compare with. They run in a virtual environment made once and
//! cached outside the work tree (tests/interop/venv.sh: ~1.5 GB download, about a minute on a
//! fast link; later runs reuse it).
//!
//! A client that says anything about our files fails the test as a wrong value does: each
//! check records every Python warning, its process's standard error and (CASA) the WARN and
//! SEVERE lines of its log, and fails on each one that is not in the documented list of what
//! is about the client's own environment (`ENVIRONMENT` in tests/interop/common.py) or a
//! disagreement the check has just measured and explained (pyuvdata's (u, v, w) from antenna
//! positions, CASA's primary beam of a mixed array).
//!
//! `ARIS_SKIP_INTEROP=1` skips this test (it then says so loudly), for a machine that cannot
//! reach the package registry.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Instant;

use aris::config::{self, Sources};
use aris::export::ExportKinds;
use aris::threads;
use serde_json::{Value, json};

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Our records and measurements for the checks.
fn dump(s: &config::Settings, r: &pipeline::RunResult) -> Value {
    let start: hifitime::Epoch = s.start_utc.parse().expect("a valid start");
    let start_jd = start.to_jde_utc_days();
    let names: Vec<&str> = r
        .header
        .stations
        .iter()
        .map(|st| st.code.as_str())
        .collect();
    let setup = aris::export::setup(s, r).expect("the exchange set-up");
    let kept = r.visibilities.as_ref().expect("visibilities kept");
    let mut datasets = serde_json::Map::new();
    for (stem, set) in [
        ("target_phase_referenced", &kept.target_phase_referenced),
        ("target_uncalibrated", &kept.target_uncalibrated),
        ("calibrator", &kept.calibrator),
    ] {
        let stride = (set.len() / 400).max(1);
        let samples: Vec<Value> = (0..set.len())
            .step_by(stride)
            .map(|k| {
                let row = set.rows()[k];
                json!({
                    "k": k,
                    "jd": start_jd + row.t_s / 86_400.0,
                    "names": [names[usize::from(row.baseline[0])], names[usize::from(row.baseline[1])]],
                    "uvw_m": row.uvw_m,
                    "vis": set.vis(k).iter().map(|z| [z.re, z.im]).collect::<Vec<_>>(),
                    "weight": row.weight,
                    "flagged": row.flagged,
                })
            })
            .collect();
        datasets.insert(stem.into(), json!({ "n": set.len(), "samples": samples }));
    }
    let im = &r.image;
    json!({
        "phase_centre": { "ra_rad": s.target.ra_rad, "dec_rad": s.target.dec_rad },
        "pixels": im.pixels,
        "pixel_size_rad": im.pixel_size_rad,
        "clean_box": s.imaging.clean_box,
        "loop_gain": s.imaging.loop_gain,
        "uniform": s.imaging.weighting == imager::Weighting::Uniform,
        "image": {
            "peak_jy_per_beam": im.peak.flux_jy_per_beam,
            "l_rad": im.peak.l_rad,
            "m_rad": im.peak.m_rad,
            "residual_rms_jy": im.residual_rms_jy,
            "beam": {
                "major_rad": im.restoring_beam.major_rad,
                "minor_rad": im.restoring_beam.minor_rad,
                "position_angle_rad": im.restoring_beam.position_angle_rad,
            },
        },
        "antennas": setup.antennas.iter().map(|a| json!({
            "name": a.name, "itrf_m": a.position_itrf_m, "space": a.orbit.is_some(),
            "diameter_m": a.diameter_m,
        })).collect::<Vec<_>>(),
        "datasets": datasets,
    })
}

fn show(what: &str, o: &Output) -> String {
    format!(
        "{what}: exit {:?}\n--- stdout\n{}\n--- stderr\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The cached environment's folder (made on first use).
fn venv() -> PathBuf {
    let t = Instant::now();
    let o = Command::new("bash")
        .arg(manifest().join("tests/interop/venv.sh"))
        .output()
        .expect("bash runs");
    assert!(
        o.status.success(),
        "could not make the Python environment of the interoperability tests \
         (tests/interop/venv.sh needs python3 and the package registry; set \
         ARIS_SKIP_INTEROP=1 to skip these tests)\n{}",
        show("venv.sh", &o)
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    let dir = stdout.lines().last().unwrap_or("").trim().to_string();
    eprintln!(
        "interop: environment {dir} ready in {:.1} s{}",
        t.elapsed().as_secs_f64(),
        String::from_utf8_lossy(&o.stderr)
            .lines()
            .map(|l| format!("\n  {l}"))
            .collect::<String>()
    );
    PathBuf::from(dir)
}

fn python(env: &Path, script: &str, args: &[&Path]) -> Command {
    let mut c = Command::new(env.join("bin/python"));
    c.arg(manifest().join("tests/interop").join(script))
        .args(args)
        .env("CASASITECONFIG", env.join("casa_config.py"))
        .env("PYTHONPATH", manifest().join("tests/interop"))
        .env("PYTHONDONTWRITEBYTECODE", "1");
    c
}

#[test]
fn casa_pyuvdata_and_astropy_open_our_exchange_files() {
    if std::env::var_os("ARIS_SKIP_INTEROP").is_some_and(|v| v == "1") {
        eprintln!("interop: SKIPPED (ARIS_SKIP_INTEROP=1): CASA, pyuvdata and astropy not run");
        return;
    }
    let env = venv();
    let dir = std::env::temp_dir().join(format!("aris-interop-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let (settings, text) = config::load(&Sources {
        presets: &["8ghz".to_string()],
        file: Some(&manifest().join("tests/interop/observation.toml")),
    })
    .expect("the interop observation loads");
    let t = Instant::now();
    let planned =
        pipeline::plan(&settings, &text, &aris::interrupt::stop).expect("the observation plans");
    let result = threads::stream(
        &settings,
        planned.header,
        threads::Feed::Simulate(planned.stations),
        None,
        false,
        Default::default(),
        true,
    )
    .expect("the observation runs");
    let out = dir.join("run");
    let kinds = ExportKinds {
        fitsidi: true,
        uvfits: true,
        images: true,
    };
    let staging = aris::output::Staging::begin(&out).expect("a staging folder");
    aris::output::write_results_with(staging.dir(), &settings, &result, kinds)
        .expect("the results are written");
    staging.commit().expect("the results move into place");
    let export = out.join(aris::output::EXPORT_DIR);
    eprintln!(
        "interop: simulated and exported in {:.1} s",
        t.elapsed().as_secs_f64()
    );
    for entry in std::fs::read_dir(&export)
        .expect("the export folder")
        .flatten()
    {
        let size = entry.metadata().map_or(0, |m| m.len());
        eprintln!(
            "  {:32} {size:>9} bytes",
            entry.file_name().to_string_lossy()
        );
    }
    let ours = dir.join("ours.json");
    std::fs::write(&ours, dump(&settings, &result).to_string()).expect("the dump is written");

    // The three clients side by side (CASA is the slow one).
    let t = Instant::now();
    let work = dir.join("casa");
    let mut children: Vec<(&str, std::process::Child)> = [
        (
            "casa",
            python(&env, "check_casa.py", &[&export, &ours, &work]),
        ),
        (
            "pyuvdata",
            python(&env, "check_pyuvdata.py", &[&export, &ours]),
        ),
        (
            "astropy",
            python(&env, "check_images.py", &[&export, &ours]),
        ),
    ]
    .into_iter()
    .map(|(name, mut cmd)| {
        let child = cmd
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("the environment's python runs");
        (name, child)
    })
    .collect();
    let mut failures = Vec::new();
    for (name, child) in children.drain(..) {
        let o = child.wait_with_output().expect("the check finishes");
        eprintln!("{}", String::from_utf8_lossy(&o.stdout));
        if !o.status.success() {
            failures.push(show(name, &o));
        }
    }
    eprintln!(
        "interop: the clients took {:.1} s",
        t.elapsed().as_secs_f64()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    let _ = std::fs::remove_dir_all(&dir);
}
