//! An end-to-end run of the `evn-kvn-vera-22ghz` preset (shortened): a ground-only array of
//! catalogue antennas from three networks on a 2027 date gives an image, and every antenna
//! carries its own catalogue SEFD into the run header (the values of the cited files).

use std::process::Command;

#[test]
fn an_evn_kvn_vera_run_in_2027_images_the_target_with_each_antennas_sefd() {
    let dir = std::env::temp_dir().join(format!("aris-catalogue-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("short.toml");
    std::fs::write(
        &cfg,
        "[observation]\nstart = \"2027-03-15T14:00:00 UTC\"\nduration = \"2 h\"\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_aris"))
        .args([
            "run",
            "--quiet",
            "--preset",
            "evn-kvn-vera-22ghz",
            "--config",
        ])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("aris runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let header = &summary["header"];
    let stations = header["stations"].as_array().unwrap();
    assert_eq!(stations.len(), 17);
    // The planner's 1.3-cm SEFDs (stations/data/planobs/stations_catalog.inp).
    for (code, sefd) in [
        ("Ef", 70.0),
        ("T6", 70.0),
        ("Ky", 1288.0),
        ("Vm", 2110.0),
        ("Ys", 200.0),
    ] {
        let st = stations.iter().find(|s| s["code"] == code).unwrap();
        assert_eq!(st["sefd_zenith_jy"].as_f64().unwrap(), sefd, "{code}");
    }
    assert!(
        header["eop_series"]
            .as_str()
            .unwrap()
            .contains("predictions"),
        "{header}"
    );
    let image = &summary["image"];
    let coherence = image["coherence"].as_f64().unwrap();
    assert!(coherence > 0.1 && coherence <= 1.0, "coherence {coherence}");
    // A beam of lambda / B with B up to ~9000 km at 1.36 cm: 0.15-0.5 mas.
    let major = image["beam_major_uas"].as_f64().unwrap();
    assert!((150.0..1000.0).contains(&major), "beam {major} uas");
}
