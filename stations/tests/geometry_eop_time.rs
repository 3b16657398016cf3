//! EOP table values against the raw C04 lines, leap-second handling, errors; time scales.

use stations::eop::{EopError, EopOffsets, EopTable, RAD_PER_ARCSEC};
use stations::time::{ObservingEpoch, TimeError};

#[test]
fn values_at_table_nodes_match_raw_lines() {
    let table = EopTable::embedded().expect("embedded table parses");
    // Raw line (eopc04.1962-now):
    // 2007   1   1   0  54101.00   -0.049506    0.347383   0.0376053    0.000145   -0.000074 ...
    let v = table.at(54101.0).expect("in range");
    assert!((v.xp_rad - -0.049506 * RAD_PER_ARCSEC).abs() < 1e-15);
    assert!((v.yp_rad - 0.347383 * RAD_PER_ARCSEC).abs() < 1e-15);
    assert!((v.ut1_utc_s - 0.0376053).abs() < 1e-12);
    assert!((v.dx_rad - 0.000145 * RAD_PER_ARCSEC).abs() < 1e-18);
    assert!((v.dy_rad - -0.000074 * RAD_PER_ARCSEC).abs() < 1e-18);
    // Halfway to 2007-01-02 (UT1-UTC 0.0369389): the mean of the two lines.
    let v = table.at(54101.5).expect("in range");
    assert!((v.ut1_utc_s - 0.5 * (0.0376053 + 0.0369389)).abs() < 1e-12);
    // C04 to 61343 (2026-10-30), then Bulletin A to its last prediction, 61742 (2027-12-03).
    assert_eq!(table.mjd_range(), (47892.0, 61742.0));
}

#[test]
fn leap_second_at_end_of_2008_is_not_smeared() {
    let table = EopTable::embedded().expect("table");
    // 2008-12-31 (MJD 54831) UT1-UTC -0.5918673; 2009-01-01 (54832) +0.4071649: the leap second
    // at the end of 2008-12-31 adds 1 s, so UT1-UTC within 2008-12-31 runs from -0.5918673 to
    // 0.4071649 - 1 = -0.5928351.
    let mid = table.at(54831.5).expect("in range").ut1_utc_s;
    assert!(
        (mid - 0.5 * (-0.5918673 + -0.5928351)).abs() < 1e-12,
        "{mid}"
    );
    let before = table.at(54832.0 - 1e-6).expect("in range").ut1_utc_s;
    assert!((before - -0.5928351).abs() < 1e-8, "{before}");
    let after = table.at(54832.0).expect("in range").ut1_utc_s;
    assert!((after - 0.4071649).abs() < 1e-12, "{after}");
}

#[test]
fn out_of_range_and_parse_errors_carry_the_numbers() {
    let table = EopTable::embedded().expect("table");
    let err = table.at(40000.0).unwrap_err();
    assert_eq!(
        err,
        EopError::OutOfRange {
            mjd: 40000.0,
            first_mjd: 47892.0,
            last_mjd: 61742.0
        }
    );
    assert!(err.to_string().contains("47892") && err.to_string().contains("61742"));
    assert!(table.at(f64::NAN).is_err());
    let text = "# header\n\
1990   1   1   0  47892.00   -0.132629    0.163086   0.3287825    0.000159   -0.000059\n\
1990   1   2   0  47893.00   -0.134443    0.16x598   0.3267199    0.000197   -0.000070\n";
    match EopTable::parse_c04(text).unwrap_err() {
        EopError::Parse { line, column, .. } => {
            assert_eq!(line, 3);
            assert_eq!(column, "PM_y");
        }
        other => panic!("unexpected {other}"),
    }
}

#[test]
fn tt_minus_utc_in_2007_is_65_184_s() {
    // Independent fact: TAI-UTC = 33 s from 2006-01-01 to 2008-12-31 (IERS Bulletin C), and
    // TT = TAI + 32.184 s, so TT-UTC = 65.184 s.
    let epoch = ObservingEpoch::parse_utc("2007-01-01T23:00:00 UTC").expect("parses");
    for t in [0.0, 3600.0, 53_999.0] {
        let ts = epoch.scales(t).expect("scales");
        let tt_utc = ts.tt.days_since(&ts.utc) * 86_400.0;
        assert!((tt_utc - 65.184).abs() < 1e-6, "TT-UTC = {tt_utc}");
        let ut1_utc = ts.ut1.days_since(&ts.utc) * 86_400.0;
        assert!((ut1_utc - ts.eop.ut1_utc_s).abs() < 1e-6);
    }
    let ts = epoch.scales(0.0).expect("scales");
    assert_eq!(ts.utc.jd1, 2_454_101.5);
    assert!((ts.utc.jd2 - 23.0 / 24.0).abs() < 1e-12);
    // UTC MJD after 9 h: 2007-01-02 08:00.
    let later = epoch.scales(9.0 * 3600.0).expect("scales");
    assert!((later.utc.mjd() - (54102.0 + 8.0 / 24.0)).abs() < 1e-9);
}

#[test]
fn offsets_add_to_eop_and_errors_name_the_input() {
    let offsets = EopOffsets {
        ut1_s: 1e-3,
        xp_rad: 1e-9,
        ..EopOffsets::default()
    };
    let base = ObservingEpoch::parse_utc("2007-01-01T23:00:00 UTC").expect("parses");
    let a = base.scales(0.0).expect("scales");
    let b = base.with_offsets(offsets).scales(0.0).expect("scales");
    assert!((b.eop.ut1_utc_s - a.eop.ut1_utc_s - 1e-3).abs() < 1e-15);
    assert!((b.eop.xp_rad - a.eop.xp_rad - 1e-9).abs() < 1e-20);
    assert!((b.ut1.days_since(&a.ut1) * 86_400.0 - 1e-3).abs() < 1e-8);
    assert!(matches!(
        ObservingEpoch::parse_utc("not a date"),
        Err(TimeError::Parse { .. })
    ));
    assert!(matches!(
        ObservingEpoch::parse_utc("2007-01-01T23:00:00 TAI"),
        Err(TimeError::NotUtc { .. })
    ));
    let early = ObservingEpoch::parse_utc("1980-01-01T00:00:00 UTC").expect("parses");
    assert!(matches!(
        early.scales(0.0),
        Err(TimeError::Eop(EopError::OutOfRange { .. }))
    ));
}

#[test]
fn bulletin_a_continues_c04_and_the_last_prediction_is_held() {
    use stations::eop::EopSource;
    let table = EopTable::embedded().expect("table");
    // Raw lines of finals2000A (stations/data/iers/finals2000A.2026-10-31-on):
    // 2611 6 61350.00 I  0.131710 ...  0.319282 ...  I-0.0609330 ... I     0.399 ...    -0.078
    // 27 315 61479.00 P  0.103009 ...  0.435009 ...  P-0.1985915 (no nutation: dX, dY held)
    // 2712 3 61742.00 P  0.118982 ...  0.286188 ...  P-0.2740264
    let v = table.at(61350.0).expect("measured Bulletin A");
    assert!((v.xp_rad - 0.131710 * RAD_PER_ARCSEC).abs() < 1e-15);
    assert!((v.ut1_utc_s - -0.0609330).abs() < 1e-12);
    assert!((v.dx_rad - 0.399e-3 * RAD_PER_ARCSEC).abs() < 1e-18);
    assert!((v.dy_rad - -0.078e-3 * RAD_PER_ARCSEC).abs() < 1e-18);
    let p = table.at(61479.0).expect("prediction");
    assert!((p.yp_rad - 0.435009 * RAD_PER_ARCSEC).abs() < 1e-15);
    assert!((p.ut1_utc_s - -0.1985915).abs() < 1e-12);
    let last = table.at(61742.0).expect("last prediction");
    assert!((last.ut1_utc_s - -0.2740264).abs() < 1e-12);
    for later in [61742.5, 62000.0, 70000.0] {
        assert_eq!(table.at(later).expect("held"), last, "MJD {later}");
    }
    // The C04 value on its last day is untouched by the continuation.
    let c04 = EopTable::parse_c04(include_str!("../data/iers/eopc04.1990-now")).expect("c04");
    assert_eq!(
        table.at(61343.0).expect("c04"),
        c04.at(61343.0).expect("c04")
    );
    assert_eq!(table.sources_between(54101.0, 54102.0), [EopSource::C04]);
    assert_eq!(
        table.sources_between(61343.5, 61344.5),
        [EopSource::C04, EopSource::BulletinA]
    );
    assert_eq!(
        table.sources_between(61741.0, 61750.0),
        [EopSource::Prediction, EopSource::Held]
    );
    // A 2030 epoch has time scales (no new leap second assumed: TT-UTC stays 69.184 s).
    let epoch = ObservingEpoch::parse_utc("2030-06-01T00:00:00 UTC").expect("parses");
    let ts = epoch.scales(0.0).expect("scales in 2030");
    let tt_utc = ts.tt.days_since(&ts.utc) * 86_400.0;
    assert!((tt_utc - 69.184).abs() < 1e-6, "TT-UTC = {tt_utc}");
}
