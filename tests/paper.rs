//! `aris paper --quick`: the report's structure (every item with the paper's value, ours, a
//! tolerance and a verdict; an explanation wherever ours differs; every figure written), and
//! the verdicts of the items that must agree at quick fidelity. The paper's numbers are in
//! the items (quoted from the paper); ours are computed by the run, so each verdict below is
//! a comparison with the paper, not with our own output.

use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aris-paper-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn paper(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aris"))
        .arg("paper")
        .args(args)
        .output()
        .expect("the aris binary runs")
}

/// The verdicts the paper and our models must give at any fidelity: table 3-1 (two rows
/// differ as the budget crate's tests pin: the static troposphere at 22 and 43 GHz, 2 %
/// above its equation, and the static ionosphere at every band, 1.7-1.8 x), the two SNRs,
/// table 4-4, the beam's band ratios; the 43-GHz beam differs (issue 19, item 1).
fn expected_verdict(id: &str) -> Option<&'static str> {
    let differs = [
        "table-3-1/strp/22",
        "table-3-1/strp/43",
        "table-3-1/sion/8.4",
        "table-3-1/sion/22",
        "table-3-1/sion/43",
        "beam/43",
    ];
    if differs.contains(&id) {
        return Some("differs");
    }
    let agrees = [
        "table-3-1/",
        "snr/20s",
        "snr/10s",
        "table-4-4/",
        "beam/8.4-over-43",
        "beam/22-over-43",
    ];
    agrees.iter().any(|p| id.starts_with(p)).then_some("agrees")
}

#[test]
fn the_quick_report_has_every_item_and_the_verdicts_that_must_hold() {
    let out = scratch("quick");
    let dir = out.to_str().unwrap();
    let o = paper(&["--quick", "--quiet", "--out", dir]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let results: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(results["quick"], true);
    let items = results["items"].as_array().unwrap();
    let ids: Vec<&str> = items.iter().map(|i| i["id"].as_str().unwrap()).collect();
    // Every item is there: 6 rows x 3 bands of table 3-1, 2 SNRs, 3 SEFDs, 5 beam items,
    // figures 4-1 and 4-4, and at least one claim of every sweep.
    for key in ["dtrp", "dion", "strp", "sion", "bl", "ds"] {
        for band in ["8.4", "22", "43"] {
            let id = format!("table-3-1/{key}/{band}");
            assert!(ids.contains(&id.as_str()), "{id} missing");
        }
    }
    for id in [
        "snr/20s",
        "snr/10s",
        "table-4-4/8.4",
        "table-4-4/22",
        "table-4-4/43",
        "beam/43",
        "beam/8.4-over-43",
        "beam/22-over-43",
        "beam/43-robust-aips",
        "beam/43-robust-briggs",
        "fig4-1",
        "fig4-4",
    ] {
        assert!(ids.contains(&id), "{id} missing");
    }
    for sweep in [
        "fig4-9", "fig4-11", "fig4-12", "fig4-13", "fig4-14", "fig4-15", "fig4-16",
    ] {
        assert!(
            ids.iter()
                .any(|i| i.starts_with(&format!("{sweep}/claim-"))),
            "no claim of {sweep}"
        );
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    for item in items {
        let id = item["id"].as_str().unwrap();
        for field in ["source", "what", "paper", "ours", "tolerance"] {
            let text = item[field].as_str().unwrap_or("");
            assert!(!text.is_empty(), "{id}: no {field}");
        }
        let verdict = item["verdict"].as_str().unwrap();
        assert!(
            ["agrees", "differs", "no data"].contains(&verdict),
            "{id}: {verdict}"
        );
        if verdict != "agrees" {
            let why = item["explanation"].as_str().unwrap_or("");
            assert!(!why.is_empty(), "{id} {verdict} without an explanation");
        }
        if let Some(expected) = expected_verdict(id) {
            assert_eq!(verdict, expected, "{id}: {item}");
        }
        for f in item["figures"].as_array().unwrap() {
            let f = f.as_str().unwrap();
            let bytes = std::fs::read(out.join(f)).unwrap_or_default();
            assert!(bytes.starts_with(b"\x89PNG"), "{id}: {f} is not a PNG");
            assert!(md.contains(f) && html.contains(f), "{f} not in the reports");
        }
        let ours = item["ours"].as_str().unwrap();
        let shown = ours
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;");
        assert!(
            html.contains(&shown.replace('"', "&quot;")),
            "{id} not in index.html"
        );
    }
    // The page is self-contained: no scripts, nothing fetched from the network.
    assert!(!html.contains("<script") && !html.contains("http://") && !html.contains("https://"));

    // A finished report is not overwritten; --resume reuses every finished group at once.
    let again = paper(&["--quick", "--quiet", "--out", dir]);
    assert_eq!(again.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
    let t0 = std::time::Instant::now();
    let resumed = paper(&["--quick", "--quiet", "--resume", "--out", dir]);
    assert!(resumed.status.success());
    assert!(
        t0.elapsed().as_secs_f64() < 20.0,
        "resume ran the work again"
    );
    let after: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(after["items"], results["items"]);
    let _ = std::fs::remove_dir_all(&out);
}
