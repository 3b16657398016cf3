//! `aris calibrators` as a user meets it: a good run prints its table and writes its outputs;
//! a bad catalogue line is exit code 2 with the file and line number, or a counted skip.

use std::path::PathBuf;
use std::process::{Command, Output};

fn aris(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aris"))
        .args(args)
        .output()
        .expect("the aris binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aris-cal-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Three keyin records; the second's declination is malformed on line 6.
const BAD_KEY: &str = "! test catalogue\nsource= 'A', 'J0600+5900'\n RA= 06:00:00.0 DEC= +59:00:00.0\n FLUX= 2.2, 0.5, 0.4, 8.4, 0.4, 0.35 /\nsource= 'B', 'J0610+5900'\n RA= 06:10:00.0 DEC= +59:6x:00.0\n FLUX= 2.2, 0.5, 0.4, 8.4, 0.4, 0.35 /\nsource= 'C', 'J0620+5900'\n RA= 06:20:00.0 DEC= +59:00:00.0\n FLUX= 2.2, 0.5, 0.4, 8.4, 0.4, 0.35 /\n";

#[test]
fn a_target_query_prints_ranked_candidates_and_writes_csv_and_plot() {
    let dir = scratch("target");
    let out = dir.join("out");
    let o = aris(&[
        "calibrators",
        "--target",
        "06:00:00 +59:00:00",
        "--band",
        "8.4",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(text.contains("9120 sources read"), "{text}");
    // J0559+5804 lies 0.94 deg from the target (its RFC position).
    assert!(text.contains("J0559+5804"), "{text}");
    let csv = std::fs::read_to_string(out.join("candidates.csv")).unwrap();
    assert!(csv.starts_with("rank,name,"), "{csv}");
    assert!(csv.lines().count() > 2);
    let png = std::fs::read(out.join("sky_target.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_probability_run_prints_p_with_its_error_and_writes_the_sky_map() {
    let dir = scratch("prob");
    let out = dir.join("out");
    let o = aris(&[
        "calibrators",
        "--probability",
        "--band",
        "22",
        "--max-sep",
        "3",
        "--min-flux",
        "0.06",
        "--trials",
        "20000",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(text.contains("P = ") && text.contains(" +- "), "{text}");
    assert!(out.join("sky_map.png").exists());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("probability.json")).unwrap())
            .unwrap();
    let p = json["result"]["probability"].as_f64().unwrap();
    assert!(p > 0.0 && p < 1.0, "{p}");
    assert_eq!(json["result"]["trials"].as_u64(), Some(20000));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_catalogue_line_is_exit_2_with_its_line_number() {
    let dir = scratch("bad");
    let cat = dir.join("bad.key");
    std::fs::write(&cat, BAD_KEY).unwrap();
    let out = dir.join("out");
    let args = |skip: bool| {
        let mut a = vec![
            "calibrators",
            "--target",
            "06:00:00 +59:00:00",
            "--band",
            "8.4",
            "--catalog",
            cat.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        if skip {
            a.push("--skip-bad-lines");
        }
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let a = args(false);
    let o = aris(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("bad.key, line 6"), "{err}");
    assert!(err.contains("+59:6x:00.0"), "{err}");
    assert!(!out.exists(), "nothing is written");

    let a = args(true);
    let o = aris(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        text.contains("2 sources read") && text.contains("1 bad lines skipped"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn usage_errors_are_exit_2() {
    for (args, why) in [
        (&["calibrators", "--band", "43"][..], "required"),
        (
            &["calibrators", "--target", "06:00:00", "--band", "43"],
            "RA DEC",
        ),
        (
            &["calibrators", "--probability", "--band", "15"],
            "--min-flux is needed",
        ),
        (
            &[
                "calibrators",
                "--probability",
                "--band",
                "43",
                "--max-sep",
                "0",
            ],
            "positive",
        ),
        (
            &[
                "calibrators",
                "--target",
                "06:00:00 +59:00:00",
                "--band",
                "43",
                "--catalog",
                "/nonexistent/cat.key",
            ],
            "/nonexistent/cat.key",
        ),
    ] {
        let o = aris(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(why),
            "{args:?}: stderr should say {why}: {err}"
        );
    }
}
