//! The built-in catalogue against its cited sources: positions of a sample of antennas read
//! from the committed SCHED `locations.dat` by a parser of this test's own (a line search, not
//! the crate's block reader), SEFDs from the committed EVN Observation Planner catalogue and
//! the VLBA gains-file reduction, and two independent position sources (SCHED and the planner,
//! which take them from other solutions) agreeing to within plate motion.

use stations::catalogue::{self, PLANOBS_SEFD_SOURCE, VLBA_SEFD_SOURCE};

const LOCATIONS: &str = include_str!("../data/sched/locations.dat");
const PLANOBS: &str = include_str!("../data/planobs/stations_catalog.inp");
const VLBA_SEFD: &str = include_str!("../data/vlba_sefd_derived.csv");

/// `X= ... Y= ... Z= ...` and `EPOCH=` of the first entry after `DBNAME=<db>` in
/// locations.dat, by searching the lines that follow it.
fn sched_xyz(db: &str) -> ([f64; 3], f64) {
    let lines: Vec<&str> = LOCATIONS.lines().collect();
    let at = lines
        .iter()
        .position(|l| !l.trim_start().starts_with('!') && l.contains(&format!("DBNAME={db} ")))
        .unwrap_or_else(|| panic!("{db} in locations.dat"));
    let after = |key: &str| -> f64 {
        for l in &lines[at..at + 4] {
            let l = l.split('!').next().unwrap_or("").replace('\t', " ");
            if let Some(i) = l.find(&format!("{key}=")) {
                let rest = l[i + key.len() + 1..].trim_start();
                let end = rest.find(|c: char| c.is_whitespace()).unwrap_or(rest.len());
                return rest[..end].parse().expect("number");
            }
        }
        panic!("{db}: no {key}");
    };
    ([after(" X"), after(" Y"), after(" Z")], after("EPOCH"))
}

/// `sefd_<band> = value` of the planner's `[section]`.
fn planobs_sefd(section: &str, band: &str) -> f64 {
    let start = PLANOBS
        .find(&format!("[{section}]\n"))
        .unwrap_or_else(|| panic!("[{section}]"));
    let body = &PLANOBS[start..];
    let end = body[1..].find("\n[").map_or(body.len(), |e| e + 1);
    let key = format!("sefd_{band} =");
    let line = body[..end]
        .lines()
        .find(|l| l.to_ascii_lowercase().starts_with(&key))
        .unwrap_or_else(|| panic!("[{section}] {key}"));
    line.split('=')
        .nth(1)
        .expect("value")
        .trim()
        .parse()
        .expect("number")
}

#[test]
fn positions_are_locations_dat_at_its_own_epoch() {
    for (code, db) in [
        ("Ef", "EFLSBERG"),
        ("T6", "TIANMA65"),
        ("Ky", "KVNYS"),
        ("Vm", "VERAMZSW"),
        ("Pa", "PARKES"),
        ("Ho", "HOBART26"),
        ("Gb", "GBT-VLBA"),
        ("Pv", "PICOVEL"),
        ("Hh", "HARTRAO"),
    ] {
        let (xyz, epoch) = sched_xyz(db);
        let s = catalogue::station(code).expect("catalogue").expect(code);
        let ours = s.position.itrf_m(epoch);
        for k in 0..3 {
            assert!(
                (ours[k] - xyz[k]).abs() < 1e-6,
                "{code} axis {k}: {} vs {}",
                ours[k],
                xyz[k]
            );
        }
    }
}

#[test]
fn sched_and_the_planner_agree_on_where_the_antennas_are() {
    // Two independent compilations (SCHED from the GSFC solutions and station files; the
    // planner from its own sources): a few decimetres of epoch and solution differences,
    // never metres, except where the planner has no better than SCHED's older entry.
    let mut compared = 0;
    let mut far = Vec::new();
    for s in catalogue::catalogue().expect("catalogue") {
        // Y1 is one VLA antenna: SCHED's STATION=VLA1 sits on pad E8, the planner's on
        // another pad (484 m away); both are VLA pads.
        if !s.position_source.starts_with("SCHED locations.dat") || s.code == "Y1" {
            continue;
        }
        let section = PLANOBS.split("\n[").find(|b| {
            b.lines()
                .any(|l| l.trim().eq_ignore_ascii_case(&format!("code = {}", s.code)))
        });
        let Some(section) = section else { continue };
        let Some(line) = section.lines().find(|l| l.starts_with("position =")) else {
            continue;
        };
        let p: Vec<f64> = line[10..]
            .split(',')
            .map(|v| v.trim().parse().expect("xyz"))
            .collect();
        let ours = s.position.itrf_m(58849.0);
        let d =
            ((ours[0] - p[0]).powi(2) + (ours[1] - p[1]).powi(2) + (ours[2] - p[2]).powi(2)).sqrt();
        if d >= 5.0 {
            far.push(s.code.as_str());
        }
        compared += 1;
    }
    assert!(compared >= 40, "{compared} antennas compared");
    // Known, and said in stations/data/README.md: elements of arrays placed differently (Wb:
    // SCHED's RT1, 144 m from the planner's point; Ak: SCHED's antenna 32, 4 km from the
    // planner's; Wz: 123 m, the 20-m or the 13-m antenna), and the ARO 12 m, whose SCHED
    // entry is a 1990s position 6.7 m from the planner's.
    assert_eq!(
        far,
        ["Wb", "Wz", "Ak", "Ao"],
        "antennas more than 5 m apart"
    );
}

#[test]
fn sefds_are_the_cited_tables() {
    for (code, section, band, wavelength_cm) in [
        ("Ef", "Effelsberg", "1.3", 1.3),
        ("Ef", "Effelsberg", "6", 6.0),
        ("T6", "Tianma", "1.3", 1.3),
        ("Ky", "Yonsei", "0.7", 0.7),
        ("Vm", "Mizusawa", "1.3", 1.3),
        ("Pa", "Parkes", "3.6", 3.6),
        ("Pv", "Pico Veleta", "0.13", 0.13),
        ("Aa", "ALMA", "0.13", 0.13),
    ] {
        let s = catalogue::station(code).expect("catalogue").expect(code);
        let b = s
            .bands
            .iter()
            .find(|b| b.wavelength_cm == wavelength_cm)
            .unwrap_or_else(|| panic!("{code} {band} cm"));
        assert_eq!(b.sefd_jy, planobs_sefd(section, band), "{code} {band} cm");
        assert_eq!(b.source, PLANOBS_SEFD_SOURCE);
    }
    // The VLBA's 1-cm SEFDs: the gains file's Tsys/DPFU at 2023-12-01.
    for line in VLBA_SEFD
        .lines()
        .filter(|l| l.starts_with("2023-12-01,1cm,"))
    {
        let cols: Vec<&str> = line.split(',').collect();
        let s = catalogue::station(cols[2])
            .expect("catalogue")
            .expect("VLBA code");
        let b = s.band_at(22.2e9).expect("1-cm band");
        assert_eq!(
            b.sefd_jy,
            cols[12].parse::<f64>().expect("SEFD"),
            "{}",
            cols[2]
        );
        assert_eq!(b.source, VLBA_SEFD_SOURCE);
    }
}

#[test]
fn the_vlba_is_the_papers_positions_to_the_bit() {
    for a in stations::vlba::vlba_antennas().expect("vlba") {
        let c = catalogue::station(&a.code)
            .expect("catalogue")
            .expect("VLBA code");
        for mjd in [54101.958, 58000.0, 61479.5] {
            assert_eq!(
                c.position.itrf_m(mjd),
                a.position_itrf_m(mjd),
                "{} at {mjd}",
                a.code
            );
        }
    }
}
