//! What the `aris` command says about a bad configuration, as a user meets it: every problem
//! at once, each by the key the user wrote, none that the user did not cause, no value echoed
//! at length, and each cause once.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aris-msg-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `aris run --quiet --config <toml> --out <dir>/out` in a fresh folder; the output and
/// whether the results folder exists afterwards.
fn run(case: &str, toml: &str) -> (Output, String, bool) {
    let dir = scratch(case);
    let cfg = dir.join("bad.toml");
    std::fs::write(&cfg, toml).unwrap();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_aris"))
        .args(["run", "--quiet", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("the aris binary runs");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let written = out.exists();
    let _ = std::fs::remove_dir_all(&dir);
    (o, err, written)
}

/// Refused with exit 2, nothing written, exactly `n` problems, each of `keys` named.
fn refused(case: &str, toml: &str, n: usize, keys: &[&str]) -> String {
    let (o, err, written) = run(case, toml);
    assert_eq!(o.status.code(), Some(2), "{case}: {err}");
    assert!(!written, "{case}: nothing may be written");
    let plural = if n == 1 { "problem" } else { "problems" };
    assert!(
        err.contains(&format!("has {n} {plural}:")),
        "{case}: {n} {plural} expected: {err}"
    );
    for key in keys {
        assert!(err.contains(&format!("`{key}`")), "{case}: `{key}`: {err}");
    }
    err
}

#[test]
fn an_unknown_key_does_not_hide_the_other_problems() {
    refused(
        "five",
        "[troposphere]\ncw = 2.0\nwind_speed = \"10 m\"\n\
         [ground]\nelevation_limit = \"95 deg\"\n\
         [imaging]\nloop_gain = 2.0\n\
         [frequency]\nchannels = \"many\"\n",
        5,
        &[
            "troposphere.cw",
            "troposphere.wind_speed",
            "ground.elevation_limit",
            "imaging.loop_gain",
            "frequency.channels",
        ],
    );
    // Two unknown keys in two layers of tables, and two values of the wrong type.
    refused(
        "unknowns",
        "[observation]\nsed = 3\nseed = \"one\"\n[imaging]\npixles = 256\nloop_gain = \"x\"\n",
        4,
        &[
            "observation.sed",
            "imaging.pixles",
            "observation.seed",
            "imaging.loop_gain",
        ],
    );
}

#[test]
fn a_bad_duration_is_one_problem() {
    for duration in ["-1 h", "1.5 s", "15 parsecs"] {
        let err = refused(
            "duration",
            &format!("[observation]\nduration = \"{duration}\"\n"),
            1,
            &["observation.duration"],
        );
        assert!(!err.contains("schedule"), "{duration}: {err}");
    }
    let err = refused(
        "cycle",
        "[schedule]\ncycle = \"-60 s\"\n",
        1,
        &["schedule.cycle"],
    );
    assert!(!err.contains("`schedule`"), "{err}");
}

#[test]
fn problems_are_named_by_the_key_the_user_set() {
    let err = refused(
        "channels",
        "[frequency]\nchannels = 0\n",
        1,
        &["frequency.channels"],
    );
    assert!(!err.contains("calibrator_channels"), "{err}");
    let err = refused(
        "opacity",
        "[ground]\nzenith_opacity = 7.0\n",
        1,
        &["ground.zenith_opacity"],
    );
    assert!(!err.contains("calibrator_zenith_opacity"), "{err}");
    let err = refused(
        "bandwidth",
        "[frequency]\nbandwidth = \"50 GHz\"\n",
        1,
        &["frequency.bandwidth"],
    );
    assert!(!err.contains("calibrator"), "{err}");
    let err = refused(
        "sky",
        "[frequency]\nsky_frequency = \"43 m\"\n",
        1,
        &["frequency.sky_frequency"],
    );
    assert!(!err.contains("calibrator"), "{err}");
    // The calibrator's band inherits the bandwidth: its own frequency is the key to change.
    refused(
        "mfpr",
        "[frequency]\ncalibrator_sky_frequency = \"200 MHz\"\n\
         [ground]\ncalibrator_sefd_zenith = \"500 Jy\"\n[[space]]\ncalibrator_sefd = \"2000 Jy\"\n",
        1,
        &["frequency.calibrator_sky_frequency"],
    );
    let err = refused(
        "pixels",
        "[imaging]\npixels = 100\n",
        1,
        &["imaging.pixels"],
    );
    assert!(!err.contains("clean_box"), "{err}");
}

#[test]
fn a_huge_value_is_not_echoed_in_full() {
    let huge = "9".repeat(5 << 20);
    for toml in [
        format!("[observation]\nduration = \"{huge} h\"\n"),
        format!("[imaging]\nweighting = \"{huge}\"\n"),
        format!("[sources]\ncentre_ra = \"{huge}\"\n"),
        format!("[ground]\nstations = [\"{huge}\"]\n"),
        format!("[troposphere]\nc{huge} = 1\n"),
    ] {
        let (o, err, written) = run("huge", &toml);
        assert_eq!(o.status.code(), Some(2), "{}", &err[..err.len().min(2000)]);
        assert!(!written);
        assert!(
            err.len() < 2000,
            "{} bytes of message: {}",
            err.len(),
            &err[..2000]
        );
        assert!(err.contains(" bytes)"), "{err}");
    }
}

#[test]
fn a_structure_coefficient_of_zero_is_refused_by_its_key() {
    let err = refused("c_w", "[troposphere]\nc_w = 0.0\n", 1, &["troposphere.c_w"]);
    assert!(err.contains("enabled = false"), "{err}");
    // The screen's own resolution limit, by key as well.
    refused(
        "grid",
        "[troposphere]\ninner_scale = \"64 m\"\ngrid_spacing = \"8 m\"\n",
        1,
        &["troposphere.grid_spacing"],
    );
}

/// An observation that starts before the Earth-orientation series (IERS C04 from 1990) is
/// refused by `observation.start`; one past the predictions is not (the last prediction is
/// held, and the summary says so).
#[test]
fn an_observation_before_the_earth_orientation_series_is_refused_by_key() {
    let err = refused(
        "eop-start",
        "[observation]\nstart = \"1985-01-01T00:00:00 UTC\"\n",
        1,
        &["observation.start"],
    );
    assert!(err.contains("IERS EOP C04"), "{err}");
}

/// Every bad value of a user's own antenna is reported by its key, at once; an unknown
/// network is named with the known ones; a catalogue antenna without the observing band is
/// named with its bands.
#[test]
fn bad_ground_antennas_are_refused_by_key() {
    refused(
        "antenna",
        "[ground]\nstations = [\"Ef\", \"T6\", \"XX\"]\nsefd_zenith = \"catalogue\"\n\
         [[ground.antenna]]\ncode = \"XX\"\nposition = [\"1 m\", \"2 m\"]\n\
         elevation_limit = \"95 deg\"\nc_w = -1.0\nzenith_opacity = 7.0\n",
        5,
        &[
            "ground.antenna[0].position",
            "ground.antenna[0].elevation_limit",
            "ground.antenna[0].c_w",
            "ground.antenna[0].zenith_opacity",
            "ground.antenna[0].sefd_zenith",
        ],
    );
    let err = refused(
        "network",
        "[ground]\nnetwork = \"EVM\"\n",
        1,
        &["ground.network"],
    );
    assert!(err.contains("EVN") && err.contains("KVN"), "{err}");
    // At 43 GHz with catalogue SEFDs, the EVN's Westerbork has no 7-mm receiver.
    let err = refused(
        "band",
        "[ground]\nstations = [\"Ef\", \"Wb\", \"T6\"]\nsefd_zenith = \"catalogue\"\n",
        1,
        &["ground.stations[1]"],
    );
    assert!(
        err.contains("Westerbork") && err.contains("3.6 cm"),
        "{err}"
    );
    refused(
        "geocentre",
        "[ground]\nstations = [\"Ef\", \"T6\"]\n[[ground.antenna]]\ncode = \"YY\"\n\
         latitude = \"91 deg\"\nlongitude = \"10 deg\"\nheight = \"100 m\"\n",
        1,
        &["ground.antenna[0].latitude"],
    );
}

/// A library error seen through the command prints its cause once: the troposphere model
/// refuses a screen too large (10.8 million cells along the wind per hour at 200 m/s and
/// 0.5 m), under "planning station 0" and "troposphere of BR", each of which once repeated
/// the cause. (The memory check is off: it would refuse the run first, by the same keys.)
#[test]
fn a_library_error_prints_its_cause_once() {
    let dir = scratch("cause");
    let cfg = dir.join("big-screen.toml");
    std::fs::write(
        &cfg,
        "[observation]\nduration = \"4 h\"\n[troposphere]\nwind_speed = \"200 m/s\"\ngrid_spacing = \"0.5 m\"\n",
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_aris"))
        .args(["run", "--quiet", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(dir.join("out"))
        .env("ARIS_MEMORY_CHECK", "off")
        .output()
        .expect("the aris binary runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!dir.join("out").exists());
    assert!(err.contains("troposphere of BR"), "{err}");
    assert_eq!(
        err.matches("grid cells").count(),
        1,
        "the cause once: {err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Disk full: the message says so (`/dev/full` stands in for a full disk, where the screen
/// command writes its table).
#[test]
fn a_full_disk_is_named() {
    if !Path::new("/dev/full").exists() {
        eprintln!("skipped: no /dev/full on this system");
        return;
    }
    let dir = scratch("full");
    let out = dir.join("screen");
    std::fs::create_dir_all(&out).unwrap();
    std::os::unix::fs::symlink("/dev/full", out.join("screen.csv")).unwrap();
    let cfg = dir.join("short.toml");
    std::fs::write(&cfg, "[observation]\nduration = \"1 h\"\n").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_aris"))
        .args(["screen", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("the aris binary runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_ne!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("No space left on device"), "{err}");
    assert!(err.contains("screen.csv"), "the file is named: {err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bad TLE and OEM orbits: each by its key (`space[k].orbit.…`), the TLE's line and columns
/// or the ephemeris's file and line in the message, and the other antennas' keys still
/// checked.
#[test]
fn bad_tle_and_oem_orbits_are_refused_by_key_and_line() {
    // Line 1's checksum (its last digit) is 3; 4 is wrong.
    let l1 = "1 00005U 58002B   00179.78495062  .00000023  00000-0  28098-4 0  4754";
    let l2 = "2 00005  34.2682 348.7242 1859667 331.7664  19.3264 10.82419157413667";
    let err = refused(
        "tle-checksum",
        &format!("[[space]]\norbit = {{ tle = [\"{l1}\", \"{l2}\"] }}\nodda = \"2 km\"\n"),
        2,
        &["space[0].orbit.tle", "space[0].odda"],
    );
    assert!(err.contains("checksum") && err.contains("line 1"), "{err}");
    // A good TLE of June 2000 for the default observation of January 2007: too old.
    let good = "1 00005U 58002B   00179.78495062  .00000023  00000-0  28098-4 0  4753";
    let err = refused(
        "tle-old",
        &format!("[[space]]\norbit = {{ tle = [\"{good}\", \"{l2}\"] }}\n"),
        1,
        &["space[0].orbit.tle"],
    );
    assert!(err.contains("within 14 days"), "{err}");
    refused(
        "tle-one-line",
        &format!("[[space]]\norbit = {{ tle = [\"{good}\"] }}\n"),
        1,
        &["space[0].orbit.tle"],
    );
    // Two sources at once.
    refused(
        "orbit-two",
        &format!("[[space]]\norbit = {{ tle = [\"{good}\", \"{l2}\"], oem = \"x.oem\" }}\n"),
        1,
        &["space[0].orbit"],
    );
    // An OEM with an unsupported frame: file, line and frame named.
    let dir = scratch("oem-files");
    let oem = dir.join("itrf.oem");
    std::fs::write(
        &oem,
        "CCSDS_OEM_VERS = 2.0\nCREATION_DATE = 2026-12-17\nORIGINATOR = test\nMETA_START\n\
         OBJECT_NAME = X\nOBJECT_ID = X\nCENTER_NAME = EARTH\nREF_FRAME = ITRF\n\
         TIME_SYSTEM = UTC\nSTART_TIME = 2007-001T23:00:00\nSTOP_TIME = 2007-002T23:00:00\n\
         META_STOP\n2007-001T23:00:00 7000 0 0 0 7.5 0\n",
    )
    .unwrap();
    let err = refused(
        "oem-frame",
        &format!(
            "[[space]]\norbit = {{ oem = \"{}\" }}\n[[space]]\nname = \"B\"\norbit = {{ oem = \"{}\" }}\n",
            oem.display(),
            dir.join("missing.oem").display()
        ),
        2,
        &["space[0].orbit.oem", "space[1].orbit.oem"],
    );
    assert!(
        err.contains("itrf.oem, line 8") && err.contains("REF_FRAME = ITRF"),
        "{err}"
    );
    assert!(err.contains("missing.oem: cannot be read"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_tracking_antennas_are_refused_by_key() {
    let err = refused(
        "tracking",
        "[[space]]\ntracking_stations = [\"USUDA_TS\", \"NOWHERE\", \"OWN1\"]\n\
         [[space.tracking_antenna]]\ncode = \"OWN1\"\nlatitude = \"95 deg\"\n\
         longitude = \"10 deg\"\nheight = \"100 m\"\n\
         [[space.tracking_antenna]]\ncode = \"OWN2\"\nposition = [\"1 m\", \"2 m\", \"3 m\"]\n",
        4,
        &[
            "space[0].tracking_stations[1]",
            "space[0].tracking_antenna[0].latitude",
            "space[0].tracking_antenna[1].code",
            "space[0].tracking_antenna[1].position",
        ],
    );
    assert!(
        err.contains("unknown tracking station \"NOWHERE\""),
        "{err}"
    );
    assert!(
        err.contains("\"OWN2\" is not listed in tracking_stations"),
        "{err}"
    );
}
