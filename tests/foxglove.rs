//! Our recordings as Foxglove reads them: tests/js/check_recording.mjs reads a fixture with
//! Foxglove's own JavaScript libraries (@mcap/core, @foxglove/rosmsg,
//! @foxglove/rosmsg2-serialization, @foxglove/wasm-zstd; versions pinned by
//! tests/js/package-lock.json, installed once with `npm ci` into a folder cached under the
//! target folder, keyed by the lock file) and checks that every schema parses, every message
//! decodes with no byte left over, log times are data times, the images decode, and the
//! layout docs/foxglove-layout.json names only topics and fields the recording has. Here the
//! Rust side checks what it printed against what the recording holds.

use std::path::{Path, PathBuf};
use std::process::Command;

use recordings::recording::{read_file, scan};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The cached `node_modules` folder's parent, installed with `npm ci` if missing or stale.
fn modules() -> PathBuf {
    let js = root().join("tests/js");
    let lock = std::fs::read_to_string(js.join("package-lock.json")).expect("lock file");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("js-foxglove");
    let stamp = dir.join("installed-lock.json");
    if std::fs::read_to_string(&stamp).ok().as_deref() == Some(lock.as_str())
        && dir.join("node_modules").is_dir()
    {
        return dir;
    }
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).expect("cache folder");
    for file in ["package.json", "package-lock.json", "check_recording.mjs"] {
        std::fs::copy(js.join(file), dir.join(file)).expect("copy to the cache folder");
    }
    let st = Command::new("npm")
        .args(["ci", "--no-audit", "--no-fund", "--loglevel=error"])
        .current_dir(&dir)
        .status()
        .expect("npm is needed for this test (Node.js 18 or newer)");
    assert!(
        st.success(),
        "npm ci in {} failed (the npm registry must be reachable once)",
        dir.display()
    );
    std::fs::write(&stamp, lock).expect("stamp");
    dir
}

#[test]
fn inspect_prints_the_layout_of_the_repository() {
    let out = Command::new(env!("CARGO_BIN_EXE_aris"))
        .args(["inspect", "--foxglove-layout"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let file = std::fs::read_to_string(root().join("docs/foxglove-layout.json")).unwrap();
    assert_eq!(String::from_utf8_lossy(&out.stdout), file);
    // Without the flag a recording is needed.
    let out = Command::new(env!("CARGO_BIN_EXE_aris"))
        .arg("inspect")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn foxglove_libraries_read_a_recording_and_the_layout_fits_it() {
    let dir = modules();
    // The script itself from the tree (the cache holds the modules).
    std::fs::copy(
        root().join("tests/js/check_recording.mjs"),
        dir.join("check_recording.mjs"),
    )
    .unwrap();
    let path = root().join("tests/recordings/small-space.mcap");
    let out = Command::new("node")
        .arg(dir.join("check_recording.mjs"))
        .arg(&path)
        .arg(root().join("docs/foxglove-layout.json"))
        // The fixture's orbiting antenna never observes (no tracking station, eclipse):
        // its fields are checked against the schemas, its values on a ground baseline.
        .arg("baseline=KP-LA")
        .output()
        .expect("node runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let js: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON from node");

    // Every message of the recording was read, topic by topic.
    let bytes = read_file(&path).unwrap();
    let mut counts = std::collections::BTreeMap::new();
    let report = scan(&bytes, |m| {
        *counts.entry(m.topic.to_string()).or_insert(0u64) += 1
    });
    assert!(report.is_complete());
    assert_eq!(js["messages"], report.messages);
    for (topic, n) in &counts {
        assert_eq!(js["counts"][topic], *n, "{topic}");
    }
    // The images: the run's pixels squared, 4 bytes each.
    let header = report.header("fixture").unwrap();
    let (settings, _) = aris::config::load_text(&header.config_toml, "fixture").unwrap();
    let n = settings.imaging.pixels as u64;
    for topic in ["/imager/dirty", "/imager/restored"] {
        assert_eq!(
            js["image_sizes"][topic],
            serde_json::json!([n, n, n * n * 4])
        );
    }
    // The codes are constants of the schemas Foxglove parsed: 9 flags and 3 sources in a
    // fringe, 5 pointings in a station sample.
    assert_eq!(js["schemas"]["aris/msg/StationSample"], 5);
    // Every path of the layout gave a number in some message.
    let paths = js["layout_paths"].as_object().unwrap();
    assert!(paths.len() >= 20, "{paths:?}");
    assert!(paths.values().all(|n| n.as_u64().unwrap() > 0));

    // The check can fail: a field the schema does not have, and a baseline without data.
    let layout = std::fs::read_to_string(root().join("docs/foxglove-layout.json")).unwrap();
    let scratch = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad-layout.json");
    std::fs::write(
        &scratch,
        layout.replacen("phase_cal_rad", "phase_call_rad", 1),
    )
    .unwrap();
    for (layout, variable, says) in [
        (&scratch, "baseline=KP-LA", "no field phase_call_rad"),
        (
            &root().join("docs/foxglove-layout.json"),
            "baseline=KP-VSOP2",
            "gives it a number",
        ),
    ] {
        let out = Command::new("node")
            .arg(dir.join("check_recording.mjs"))
            .arg(&path)
            .arg(layout)
            .arg(variable)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains(says), "{err}");
    }
}
