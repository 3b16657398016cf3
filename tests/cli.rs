//! The `aris` command as a user meets it: configuration errors are reported by key with exit
//! code 2 and nothing written; a run writes a complete results folder.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn aris(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aris"))
        .args(args)
        .output()
        .expect("the aris binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aris-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `aris run --quiet --config cfg --out out`.
fn run_with(cfg: &Path, out: &Path) -> Output {
    aris(&[
        "run",
        "--quiet",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

/// Run with a bad configuration; check the exit code, that stderr names `key` and `why`, and
/// that nothing was written.
fn rejected(case: &str, toml: &str, key: &str, why: &str) {
    let dir = scratch(case);
    let cfg = write(&dir, "bad.toml", toml);
    let out = dir.join("out");
    let o = run_with(&cfg, &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{case}: exit code, stderr: {err}");
    assert!(
        err.contains(key),
        "{case}: stderr should name `{key}`: {err}"
    );
    assert!(
        err.contains(why),
        "{case}: stderr should say `{why}`: {err}"
    );
    assert!(!out.exists(), "{case}: nothing may be written");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_unknown_key_is_named_with_a_suggestion() {
    rejected(
        "unknown",
        "[troposphere]\ncw = 2.0\n",
        "troposphere.cw",
        "did you mean `troposphere.c_w`",
    );
}

#[test]
fn a_wrong_unit_is_named() {
    rejected(
        "unit",
        "[troposphere]\nwind_speed = \"10 m\"\n",
        "troposphere.wind_speed",
        "not a speed",
    );
}

#[test]
fn a_negative_duration_is_rejected() {
    rejected(
        "duration",
        "[observation]\nduration = \"-2 h\"\n",
        "observation.duration",
        "must be positive",
    );
}

#[test]
fn an_elevation_limit_outside_0_to_90_deg_is_rejected() {
    rejected(
        "elevation",
        "[ground]\nelevation_limit = \"95 deg\"\n",
        "ground.elevation_limit",
        "90 deg",
    );
}

#[test]
fn scans_longer_than_the_cycle_are_rejected() {
    rejected(
        "scan",
        "[schedule]\ncalibrator_scan = \"50 s\"\n",
        "schedule",
        "do not fit in the 60-s switching cycle",
    );
}

#[test]
fn an_inner_scale_above_the_outer_scale_is_rejected() {
    rejected(
        "scales",
        "[troposphere]\ninner_scale = \"10 km\"\n",
        "troposphere.inner_scale",
        "smaller than the outer scale",
    );
}

#[test]
fn an_unknown_station_and_a_wrong_type_are_both_reported() {
    rejected(
        "station",
        "[ground]\nstations = [\"BR\", \"XX\"]\n",
        "ground.stations[1]",
        "unknown station \"XX\"",
    );
    rejected(
        "type",
        "[troposphere]\nc_w = \"two\"\n",
        "troposphere.c_w",
        "invalid type",
    );
}

#[test]
fn a_gaussian_component_without_a_size_is_rejected() {
    rejected(
        "gaussian",
        "[sources]\ntarget_components = [{ type = \"gaussian\", flux = \"10 mJy\", minor = \"5 uas\" }]\n",
        "sources.target_components[0].major",
        "needs it",
    );
}

#[test]
fn a_toml_syntax_error_names_the_file() {
    rejected(
        "syntax",
        "[troposphere\nc_w = 1\n",
        "bad.toml",
        "not valid TOML",
    );
}

#[test]
fn an_unknown_preset_lists_the_known_ones() {
    let o = aris(&["config", "show", "--preset", "nope"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("unknown preset \"nope\"") && err.contains("fig4-6"),
        "{err}"
    );
}

#[test]
fn the_printed_default_is_a_complete_valid_configuration() {
    let o = aris(&["config", "default"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("c_w = 2.0") && text.contains("[[space]]"));
    let dir = scratch("default");
    let cfg = write(&dir, "my.toml", &text);
    let shown = aris(&["config", "show", "--config", cfg.to_str().unwrap()]);
    assert!(
        shown.status.success(),
        "{}",
        String::from_utf8_lossy(&shown.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_writes_a_complete_results_folder_and_refuses_foreign_folders() {
    let dir = scratch("run");
    let cfg = write(&dir, "short.toml", "[observation]\nduration = \"2 h\"\n");
    let out = dir.join("results");
    let o = run_with(&cfg, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "summary.json",
        "config.toml",
        "fringe_phases.png",
        "clean_image.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "coherence",
        "beam_major_uas",
        "peak_jy_per_beam",
        "position_offset_uas",
    ] {
        assert!(summary["image"][key].is_number(), "summary.image.{key}");
    }
    assert_eq!(
        summary["baselines"].as_array().map(Vec::len),
        Some(55),
        "11 stations make 55 baselines"
    );
    assert_eq!(summary["header"]["duration_s"], 7200);
    // A second run replaces an earlier aris results folder...
    let again = run_with(&cfg, &out);
    assert!(again.status.success());
    // ...but never a folder that is not one.
    let foreign = dir.join("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    write(&foreign, "thesis.tex", "precious");
    let refused = run_with(&cfg, &foreign);
    assert_eq!(refused.status.code(), Some(2));
    assert!(foreign.join("thesis.tex").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_budget_prints_table_3_1_and_json() {
    let o = aris(&["budget"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("dtrp") && text.contains("43.0 GHz"), "{text}");
    let o = aris(&["budget", "--preset", "8ghz", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v.as_array().map(Vec::len), Some(1));
    let ground = aris(&["budget", "--ground"]);
    assert!(ground.status.success());
    assert!(String::from_utf8_lossy(&ground.stdout).contains("ground baseline"));
    let bad = aris(&["budget", "--elevation", "95"]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn tracking_limits_must_match_the_stations() {
    rejected(
        "tracking",
        "[[space]]\ntracking_stations = [\"USUDA_TS\", \"ROBLD_TS\"]\ntracking_elevation_limits = [\"5 deg\", \"7 deg\", \"9 deg\"]\n",
        "space[0].tracking_elevation_limits",
        "one per station (2 listed, 3 limits)",
    );
    rejected(
        "tracking-code",
        "[[space]]\ntracking_stations = [\"MARS_TS\"]\n",
        "space[0].tracking_stations[0]",
        "unknown tracking station \"MARS_TS\"",
    );
}

#[test]
fn the_budget_ranks_calibrator_candidates() {
    let o = aris(&[
        "budget",
        "--candidate",
        "1deg:0.05Jy",
        "--candidate",
        "3deg:1Jy",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    // At 43 GHz the closer, fainter one wins: the systematic terms grow with separation.
    let first = text
        .lines()
        .find(|l| l.contains("deg:"))
        .unwrap_or_default();
    assert!(first.contains("1deg:0.05Jy"), "{text}");
    let bad = aris(&["budget", "--candidate", "1deg"]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn an_unknown_export_format_is_refused_and_nothing_written() {
    let dir = scratch("export-bad");
    let out = dir.join("out");
    let o = aris(&[
        "run",
        "--quiet",
        "--export",
        "fitsidi,casa",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert!(
        err.contains("unknown export format \"casa\""),
        "stderr: {err}"
    );
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_with_export_writes_the_exchange_files() {
    let dir = scratch("export");
    // The small observation of the interoperability tests (2 h, VSOP-2 and six antennas).
    let cfg = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/observation.toml");
    let out = dir.join("out");
    let o = aris(&[
        "run",
        "--quiet",
        "--preset",
        "8ghz",
        "--config",
        cfg.to_str().unwrap(),
        "--export",
        "fitsidi,uvfits",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for stem in [
        "target_phase_referenced",
        "target_uncalibrated",
        "calibrator",
    ] {
        for ext in ["idifits", "uvfits"] {
            let p = out.join("export").join(format!("{stem}.{ext}"));
            let bytes = std::fs::read(&p).unwrap_or_default();
            assert!(
                bytes.len() >= 2880,
                "{}: {} bytes",
                p.display(),
                bytes.len()
            );
            // A FITS file: 2880-byte blocks, starting with SIMPLE = T.
            assert_eq!(bytes.len() % 2880, 0, "{}", p.display());
            assert!(bytes.starts_with(b"SIMPLE  =                    T"));
        }
    }
    for name in ["dirty", "clean", "residual", "beam"] {
        assert!(out.join("export").join(format!("{name}.fits")).exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
