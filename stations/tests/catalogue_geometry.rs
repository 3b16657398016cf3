//! Geometry of two non-VLBA baselines of the built-in catalogue, Effelsberg-Tianma (EVN) and
//! Parkes-Hobart (LBA, southern), on a 2027 date (Earth orientation from the IERS Bulletin A
//! predictions), against astropy 7.1.1.
//!
//! Fixture: `tests/fixtures/astropy_catalogue_geometry.json`, made once by
//! `tests/fixtures/make_catalogue_geometry_fixture.py` (the commands are in its docstring),
//! which reads the positions from the committed SCHED `locations.dat` with its own parser and
//! propagates them itself. astropy takes UT1-UTC and polar motion from the same Bulletin A
//! file but interpolates them its own way, and leaves out the celestial pole offsets dX, dY
//! (ours are ~0.1-0.4 mas from Bulletin A), so the tolerances are those of
//! `geometry_astropy.rs`'s comparison with dX, dY included.

use nalgebra::Vector3;
use serde_json::Value;
use stations::catalogue;
use stations::eop::{EopSource, EopTable};
use stations::frames::{Direction, EarthFrame, source_unit_vector, uvw_m};
use stations::time::ObservingEpoch;

const FIXTURE: &str = include_str!("fixtures/astropy_catalogue_geometry.json");

fn vec3(v: &Value) -> Vector3<f64> {
    let a = v.as_array().expect("3-vector");
    Vector3::new(
        a[0].as_f64().expect("x"),
        a[1].as_f64().expect("y"),
        a[2].as_f64().expect("z"),
    )
}

#[test]
fn effelsberg_tianma_and_parkes_hobart_in_2027_match_astropy() {
    let fx: Value = serde_json::from_str(FIXTURE).expect("fixture parses");
    let mjd = fx["position_mjd"].as_f64().expect("mjd");
    let epoch = ObservingEpoch::parse_utc(fx["start_utc"].as_str().expect("start")).expect("epoch");
    // The date lies in the predictions, as the fixture means it to.
    let table = EopTable::embedded().expect("table");
    assert_eq!(
        table.sources_between(mjd, mjd + 0.33),
        vec![EopSource::Prediction]
    );
    let codes = ["Ef", "T6", "Pa", "Ho"];
    let sites: Vec<_> = codes
        .iter()
        .map(|c| {
            let s = catalogue::station(c)
                .expect("catalogue")
                .expect("known code");
            s.position.at_mjd(c, &s.name, mjd).expect("site")
        })
        .collect();
    for (site, code) in sites.iter().zip(codes) {
        let theirs = vec3(&fx["stations_itrf_m"][code]);
        assert!(
            (site.itrf_m - theirs).norm() < 1e-6,
            "{code}: input position"
        );
    }
    let site = |c: &str| &sites[codes.iter().position(|k| *k == c).expect("code")];
    let source = |name: &str| {
        let s = fx["sources"]
            .as_array()
            .expect("sources")
            .iter()
            .find(|s| s["name"] == name)
            .expect("source");
        (
            s["ra_rad"].as_f64().expect("ra"),
            s["dec_rad"].as_f64().expect("dec"),
        )
    };
    let (mut dr, mut duvw, mut del, mut ddut1) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut compared = 0;
    for ep in fx["epochs"].as_array().expect("epochs") {
        let ts = epoch
            .scales(ep["t_s"].as_f64().expect("t"))
            .expect("scales");
        ddut1 = ddut1.max((ts.eop.ut1_utc_s - ep["ut1_utc_s"].as_f64().expect("dut1")).abs());
        let frame = EarthFrame::at(&ts).expect("frame");
        for code in codes {
            let p = frame.to_gcrs(&site(code).itrf_m);
            dr = dr.max((p - vec3(&ep["gcrs_m"][code])).norm());
        }
        for row in ep["uvw_m"].as_array().expect("uvw") {
            let (ra, dec) = source(row["source"].as_str().expect("source"));
            let b = frame.to_gcrs(&site(row["station2"].as_str().expect("s2")).itrf_m)
                - frame.to_gcrs(&site(row["station1"].as_str().expect("s1")).itrf_m);
            duvw = duvw.max((uvw_m(&b, ra, dec) - vec3(&row["uvw"])).norm() / b.norm());
        }
        for row in ep["altaz"].as_array().expect("altaz") {
            let (ra, dec) = source(row["source"].as_str().expect("source"));
            let ae = frame.az_el(
                site(row["station"].as_str().expect("station")),
                &source_unit_vector(ra, dec),
                Direction::Apparent,
            );
            let el = row["el_deg"].as_f64().expect("el").to_radians();
            if el > 0.0 {
                del = del.max((ae.elevation_rad - el).abs());
                compared += 1;
            }
        }
    }
    eprintln!(
        "vs astropy in 2027: |dUT1| {ddut1:.2e} s, |dr| {dr:.3e} m, |duvw|/|b| {duvw:.2e}, |del| {del:.2e} rad ({compared} elevations)"
    );
    // Both interpolate the same daily predictions linearly: equal to the file's rounding.
    assert!(ddut1 < 1e-6, "UT1-UTC {ddut1} s");
    // dX, dY of up to ~0.4 mas move a surface point by ~1.3 cm; allow 2 cm.
    assert!(dr < 0.02, "GCRS position {dr} m");
    assert!(duvw < 1e-8, "uvw relative {duvw}");
    assert!(del < 1e-8, "elevation {del} rad");
    assert!(compared >= 8);
}
