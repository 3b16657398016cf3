//! The built-in ground-station catalogue: 67 antennas of the VLBA, HSA, EVN, KVN, VERA, EAVN,
//! LBA, GMVA and EHT, and the named networks.
//!
//! Nothing here is a copy of a value: the catalogue is read from the networks' own files,
//! embedded unchanged with `include_str!` (provenance in `stations/data/README.md`):
//!
//! - positions from SCHED's `locations.dat` (ITRF X/Y/Z, velocity and epoch, episodic
//!   positions with BEGIN/END), or from SCHED's `stations.dat` for the two antennas whose
//!   position only that file gives (LMT, NOEMA), or, for the EHT sites SCHED does not list,
//!   from the EVN Observation Planner's `stations_catalog.inp`;
//! - SEFDs per band from the EVN Observation Planner's `stations_catalog.inp` (`sefd_<cm>`:
//!   the zenith SEFD in Jy at the band of that wavelength; a band not listed is a band the
//!   antenna does not observe); for the VLBA's ten antennas at 13 cm, 4 cm, 1 cm and 7 mm,
//!   the NRAO gains file's Tsys/DPFU of 2023-12-01 instead (`vlba_sefd_derived.csv`);
//! - elevation limits from SCHED's `stations.dat` (the lower `AX2LIM` of an alt-azimuth
//!   mount, or `90 deg - ZALIM`), else the planner's `ax2lim`, else the planner's documented
//!   default of 10 deg.
//!
//! Which antennas are in the catalogue, their codes and which entry of each file they are
//! is `stations/data/ground_catalogue.csv`; the networks are `ground_networks.csv`.
//!
//! A position at UTC MJD `t` is `X(epoch) + V (t - epoch) / 365.25` from the entry whose
//! `[BEGIN, END)` contains `t` (the arithmetic of [`crate::vlba::VlbaAntenna`], so the VLBA
//! positions are the same to the bit).

use std::sync::OnceLock;

use nalgebra::Vector3;

use crate::vlba::{DAYS_PER_JULIAN_YEAR, GroundStation, StationError};

const LOCATIONS_DAT: &str = include_str!("../data/sched/locations.dat");
const STATIONS_DAT: &str = include_str!("../data/sched/stations.dat");
const PLANOBS_CATALOG: &str = include_str!("../data/planobs/stations_catalog.inp");
const CATALOGUE_CSV: &str = include_str!("../data/ground_catalogue.csv");
const NETWORKS_CSV: &str = include_str!("../data/ground_networks.csv");
const VLBA_SEFD_CSV: &str = include_str!("../data/vlba_sefd_derived.csv");

/// The epoch of `vlba_sefd_derived.csv` whose SEFDs the catalogue takes (the newer one).
const VLBA_SEFD_EPOCH: &str = "2023-12-01";

/// Where a planner SEFD comes from.
pub const PLANOBS_SEFD_SOURCE: &str =
    "EVN Observation Planner stations_catalog.inp (commit 00d112e, 2026-07-06)";
/// Where a VLBA SEFD of the 13-cm, 4-cm, 1-cm or 7-mm band comes from.
pub const VLBA_SEFD_SOURCE: &str =
    "NRAO vlba_gains.key Tsys/DPFU at 2023-12-01 (vlba_sefd_derived.csv)";

/// The planner's default elevation limit when an antenna states none (its README: "By
/// default it is 10 deg if not specified"), deg.
const DEFAULT_ELEVATION_LIMIT_DEG: f64 = 10.0;

/// Largest ratio between a sky wavelength and a band's nominal wavelength for the band to
/// count as observing it (20 %: 22 GHz is in the 1.3-cm band, 6.7 GHz in the 5-cm band).
const BAND_TOLERANCE: f64 = 1.2;

/// One episode of a position: `xyz_m` at `epoch_mjd`, valid for `begin_mjd <= t < end_mjd`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionEntry {
    /// First UTC MJD of validity.
    pub begin_mjd: f64,
    /// End of validity (exclusive).
    pub end_mjd: f64,
    /// ITRF position at `epoch_mjd`, m.
    pub xyz_m: [f64; 3],
    /// Velocity, m per Julian year.
    pub velocity_m_per_yr: [f64; 3],
    /// Epoch of `xyz_m`, UTC MJD.
    pub epoch_mjd: f64,
}

/// A ground antenna's position over time: one entry, or several for episodic motion.
#[derive(Debug, Clone, PartialEq)]
pub struct SitePosition {
    /// The entries, in file order; the last applies where none contains the date.
    pub entries: Vec<PositionEntry>,
}

impl SitePosition {
    /// A fixed position (no velocity), valid at all times.
    #[must_use]
    pub fn fixed(xyz_m: [f64; 3]) -> Self {
        Self {
            entries: vec![PositionEntry {
                begin_mjd: f64::NEG_INFINITY,
                end_mjd: f64::INFINITY,
                xyz_m,
                velocity_m_per_yr: [0.0; 3],
                epoch_mjd: 0.0,
            }],
        }
    }

    /// A fixed position from WGS84 geodetic coordinates (SOFA `gd2gc`): east longitude and
    /// latitude in rad, height above the ellipsoid in m.
    ///
    /// # Errors
    /// [`StationError::Geodetic`] if SOFA rejects them (a latitude beyond 90 deg).
    pub fn from_geodetic(
        longitude_rad: f64,
        latitude_rad: f64,
        height_m: f64,
    ) -> Result<Self, StationError> {
        sofars::coords::gd2gc(1, longitude_rad, latitude_rad, height_m)
            .map(Self::fixed)
            .map_err(|status| StationError::Geodetic {
                xyz_m: [longitude_rad, latitude_rad, height_m],
                status,
            })
    }

    /// ITRF position (m) at UTC MJD `mjd`, propagated linearly with the velocity of the entry
    /// containing `mjd`.
    #[must_use]
    pub fn itrf_m(&self, mjd: f64) -> Vector3<f64> {
        let Some(last) = self.entries.last() else {
            return Vector3::zeros();
        };
        let e = self
            .entries
            .iter()
            .find(|e| mjd >= e.begin_mjd && mjd < e.end_mjd)
            .unwrap_or(last);
        let years = (mjd - e.epoch_mjd) / DAYS_PER_JULIAN_YEAR;
        Vector3::from(e.xyz_m) + Vector3::from(e.velocity_m_per_yr) * years
    }

    /// The antenna at its position at `mjd`, as a [`GroundStation`].
    ///
    /// # Errors
    /// [`StationError::Geodetic`] for a position SOFA cannot convert (the geocentre).
    pub fn at_mjd(&self, code: &str, name: &str, mjd: f64) -> Result<GroundStation, StationError> {
        GroundStation::from_itrf(code, name, self.itrf_m(mjd))
    }
}

/// One observing band of a catalogue antenna.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Nominal wavelength, cm (the planner's band name, e.g. 1.3 for the 22-GHz band).
    pub wavelength_cm: f64,
    /// Zenith SEFD, Jy.
    pub sefd_jy: f64,
    /// Where the SEFD comes from, with its date.
    pub source: &'static str,
}

/// One antenna of the catalogue.
#[derive(Debug, Clone, PartialEq)]
pub struct CatalogueStation {
    /// Code, e.g. `"Ef"` (the VLBA's in capitals, as the paper's).
    pub code: String,
    /// Site name.
    pub name: String,
    /// Its position over time.
    pub position: SitePosition,
    /// Where the position comes from, e.g. `"SCHED locations.dat DBNAME=EFLSBERG"`.
    pub position_source: String,
    /// The bands it observes, with their SEFDs.
    pub bands: Vec<Band>,
    /// Dish diameter, m (the planner's `diameter`; for a phased array of `N x D m`, the
    /// diameter of one dish of the same area, `D sqrt(N)`), if given.
    pub diameter_m: Option<f64>,
    /// Lowest elevation it can observe at, rad.
    pub elevation_limit_rad: f64,
    /// Where the elevation limit comes from.
    pub elevation_limit_source: String,
}

impl CatalogueStation {
    /// The band that holds the sky frequency `frequency_hz`: the one whose nominal wavelength
    /// is nearest (in ratio) to the sky wavelength, if within 20 %.
    #[must_use]
    pub fn band_at(&self, frequency_hz: f64) -> Option<&Band> {
        let lambda_cm = crate::troposphere::SPEED_OF_LIGHT_M_S / frequency_hz * 100.0;
        let ratio = |b: &Band| (lambda_cm / b.wavelength_cm).ln().abs();
        self.bands
            .iter()
            .min_by(|a, b| ratio(a).total_cmp(&ratio(b)))
            .filter(|b| ratio(b) <= BAND_TOLERANCE.ln())
    }
}

/// A named network: its antennas by code.
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    /// Name, e.g. `"EVN"`.
    pub name: String,
    /// Codes of its antennas, in the order of `ground_networks.csv`.
    pub stations: Vec<String>,
}

/// The key = value pairs of a SCHED catalogue block (comments after `!` removed; `FRAME`
/// and other quoted texts are not read).
fn sched_pairs(block: &str) -> Vec<(String, String)> {
    let mut text = String::new();
    for line in block.lines() {
        let code = line.split('!').next().unwrap_or("");
        text.push_str(&code.replace('=', " = ").replace(',', " , "));
        text.push(' ');
    }
    let tokens: Vec<&str> = text.split_whitespace().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        match (tokens.get(i + 1), tokens.get(i + 2)) {
            (Some(&"="), Some(value)) => {
                out.push((tokens[i].to_ascii_uppercase(), (*value).to_string()));
                i += 3;
            }
            _ => i += 1,
        }
    }
    out
}

/// The blocks of a SCHED catalogue: the text between lines that are a lone `/`.
fn sched_blocks(text: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut current = String::new();
    for line in text.lines() {
        let code = line.split('!').next().unwrap_or("").trim();
        if code == "/" || code.ends_with(" /") {
            current.push_str(code.trim_end_matches('/'));
            blocks.push(std::mem::take(&mut current));
        } else {
            current.push_str(line);
            current.push('\n');
        }
    }
    blocks
}

fn number(pairs: &[(String, String)], key: &str) -> Option<f64> {
    pairs
        .iter()
        .find(|(k, _)| k == key)
        .and_then(|(_, v)| v.parse().ok())
}

fn text<'a>(pairs: &'a [(String, String)], key: &str) -> Option<&'a str> {
    pairs
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
}

/// A position entry from a SCHED block's X, Y, Z, DXDT, DYDT, DZDT, EPOCH, BEGIN and END
/// (velocity 0 and all times when absent); `None` without X, Y and Z.
fn sched_entry(pairs: &[(String, String)]) -> Option<PositionEntry> {
    let xyz_m = [
        number(pairs, "X")?,
        number(pairs, "Y")?,
        number(pairs, "Z")?,
    ];
    let v = |k| number(pairs, k).unwrap_or(0.0);
    Some(PositionEntry {
        begin_mjd: number(pairs, "BEGIN").unwrap_or(f64::NEG_INFINITY),
        end_mjd: number(pairs, "END").unwrap_or(f64::INFINITY),
        xyz_m,
        velocity_m_per_yr: [v("DXDT"), v("DYDT"), v("DZDT")],
        epoch_mjd: v("EPOCH"),
    })
}

/// The key = value pairs of every block of a SCHED catalogue file.
type SchedFile = Vec<Vec<(String, String)>>;

fn sched_file(text: &str) -> SchedFile {
    sched_blocks(text).iter().map(|b| sched_pairs(b)).collect()
}

/// SCHED's `locations.dat`, parsed once (the catalogue reads it once per antenna).
fn locations_dat() -> &'static SchedFile {
    static FILE: OnceLock<SchedFile> = OnceLock::new();
    FILE.get_or_init(|| sched_file(LOCATIONS_DAT))
}

/// SCHED's `stations.dat`, parsed once.
fn stations_dat() -> &'static SchedFile {
    static FILE: OnceLock<SchedFile> = OnceLock::new();
    FILE.get_or_init(|| sched_file(STATIONS_DAT))
}

/// Every entry of SCHED's `locations.dat` with this DBNAME, in file order.
#[must_use]
pub fn locations_dat_entries(dbname: &str) -> Vec<PositionEntry> {
    locations_dat()
        .iter()
        .filter(|p| text(p, "DBNAME") == Some(dbname))
        .filter_map(|p| sched_entry(p))
        .collect()
}

/// The key = value pairs of SCHED's `stations.dat` block of this STATION.
#[must_use]
pub fn stations_dat_block(station: &str) -> Option<Vec<(String, String)>> {
    stations_dat()
        .iter()
        .find(|p| text(p, "STATION") == Some(station))
        .cloned()
}

/// The `key = value` lines of the planner's section `[name]`, keys in lower case.
#[must_use]
pub fn planobs_section(name: &str) -> Option<Vec<(String, String)>> {
    let header = format!("[{name}]");
    let mut lines = PLANOBS_CATALOG.lines();
    lines.find(|l| l.trim() == header)?;
    Some(
        lines
            .take_while(|l| !l.trim_start().starts_with('['))
            .filter(|l| !l.trim_start().starts_with('#'))
            .filter_map(|l| l.split_once('='))
            .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_string()))
            .collect(),
    )
}

/// The elevation limit of an antenna and where it comes from: `stations.dat`'s alt-azimuth
/// `AX2LIM` or `ZALIM`, else the planner's `ax2lim` (if not negative: a declination range of
/// an equatorial mount is not an elevation), else the planner's default.
fn elevation_limit(
    stations_dat: Option<&str>,
    planobs: &[(String, String)],
) -> Result<(f64, String), String> {
    if let Some(name) = stations_dat {
        let block = stations_dat_block(name)
            .ok_or_else(|| format!("stations.dat has no STATION={name}"))?;
        let altaz = text(&block, "MOUNT") == Some("ALTAZ");
        if let (true, Some(low)) = (altaz, number(&block, "AX2LIM")) {
            return Ok((low, format!("SCHED stations.dat STATION={name} AX2LIM")));
        }
        if let Some(za) = number(&block, "ZALIM") {
            return Ok((
                90.0 - za,
                format!("SCHED stations.dat STATION={name} ZALIM"),
            ));
        }
    }
    let planner = planobs
        .iter()
        .find(|(k, _)| k == "ax2lim")
        .and_then(|(_, v)| v.split(',').next())
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|v| *v >= 0.0);
    Ok(match planner {
        Some(low) => (low, "EVN Observation Planner ax2lim".to_string()),
        None => (
            DEFAULT_ELEVATION_LIMIT_DEG,
            "EVN Observation Planner default (10 deg)".to_string(),
        ),
    })
}

/// The SEFDs of a planner section, `sefd_<cm> = <Jy>`, by increasing wavelength.
fn planobs_bands(section: &[(String, String)]) -> Result<Vec<Band>, String> {
    let mut bands = Vec::new();
    for (k, v) in section {
        let Some(cm) = k.strip_prefix("sefd_") else {
            continue;
        };
        let wavelength_cm = cm.parse().map_err(|_| format!("band `{k}`"))?;
        let sefd_jy = v.parse().map_err(|_| format!("`{k} = {v}`"))?;
        bands.push(Band {
            wavelength_cm,
            sefd_jy,
            source: PLANOBS_SEFD_SOURCE,
        });
    }
    bands.sort_by(|a, b| a.wavelength_cm.total_cmp(&b.wavelength_cm));
    Ok(bands)
}

/// The planner's `diameter = "100 m"` or `"37 x 12 m"` as one equivalent diameter, m.
fn planobs_diameter(section: &[(String, String)]) -> Option<f64> {
    let d = text(section, "diameter")?.trim().strip_suffix('m')?.trim();
    match d.split_once('x') {
        Some((n, each)) => {
            let n: f64 = n.trim().parse().ok()?;
            let each: f64 = each.trim().parse().ok()?;
            Some(each * n.sqrt())
        }
        None => d.parse().ok(),
    }
}

/// The VLBA SEFDs of `vlba_sefd_derived.csv` at [`VLBA_SEFD_EPOCH`] for this code: (band
/// wavelength in the planner's naming, zenith SEFD in Jy).
fn vlba_sefds(code: &str) -> Result<Vec<(f64, f64)>, String> {
    let mut out = Vec::new();
    for line in VLBA_SEFD_CSV.lines().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        let (Some(&epoch), Some(&band), Some(&station), Some(&sefd)) =
            (cols.first(), cols.get(1), cols.get(2), cols.get(12))
        else {
            continue;
        };
        if epoch != VLBA_SEFD_EPOCH || station != code {
            continue;
        }
        let wavelength_cm = match band {
            "13cm" => 13.0,
            "4cm" => 3.6,
            "1cm" => 1.3,
            "7mm" => 0.7,
            other => return Err(format!("vlba_sefd_derived.csv band {other}")),
        };
        let sefd_jy = sefd
            .parse()
            .map_err(|_| format!("vlba_sefd_derived.csv SEFD {sefd:?}"))?;
        out.push((wavelength_cm, sefd_jy));
    }
    Ok(out)
}

/// The position of a catalogue row (`locations:DBNAME`, `stations:STATION` or `planobs`).
fn position(
    spec: &str,
    planobs: &[(String, String)],
    section: &str,
) -> Result<(SitePosition, String), String> {
    if let Some(db) = spec.strip_prefix("locations:") {
        let entries = locations_dat_entries(db);
        if entries.is_empty() {
            return Err(format!("locations.dat has no DBNAME={db}"));
        }
        return Ok((
            SitePosition { entries },
            format!("SCHED locations.dat DBNAME={db}"),
        ));
    }
    if let Some(st) = spec.strip_prefix("stations:") {
        let entry = stations_dat_block(st)
            .as_deref()
            .and_then(sched_entry)
            .ok_or_else(|| format!("stations.dat has no position for STATION={st}"))?;
        return Ok((
            SitePosition {
                entries: vec![entry],
            },
            format!("SCHED stations.dat STATION={st}"),
        ));
    }
    if spec == "planobs" {
        let xyz: Vec<f64> = text(planobs, "position")
            .unwrap_or("")
            .split(',')
            .filter_map(|v| v.trim().parse().ok())
            .collect();
        let [x, y, z] = xyz[..] else {
            return Err(format!(
                "planner section [{section}] has no X, Y, Z position"
            ));
        };
        return Ok((
            SitePosition::fixed([x, y, z]),
            format!("EVN Observation Planner [{section}] position"),
        ));
    }
    Err(format!("position source `{spec}`"))
}

/// One row of `ground_catalogue.csv`, resolved from the source files.
fn catalogue_row(line: &str) -> Result<CatalogueStation, String> {
    let cols: Vec<&str> = line.split(',').map(str::trim).collect();
    let [code, name, section, spec, stations_dat] = cols[..] else {
        return Err("not 5 columns".into());
    };
    let planobs =
        planobs_section(section).ok_or_else(|| format!("the planner has no [{section}]"))?;
    let (position, position_source) = position(spec, &planobs, section)?;
    let (limit_deg, elevation_limit_source) =
        elevation_limit((!stations_dat.is_empty()).then_some(stations_dat), &planobs)?;
    let mut bands = planobs_bands(&planobs)?;
    for (wavelength_cm, sefd_jy) in vlba_sefds(code)? {
        match bands.iter_mut().find(|b| b.wavelength_cm == wavelength_cm) {
            Some(b) => {
                b.sefd_jy = sefd_jy;
                b.source = VLBA_SEFD_SOURCE;
            }
            None => {
                return Err(format!(
                    "{code}: the planner has no {wavelength_cm}-cm band"
                ));
            }
        }
    }
    Ok(CatalogueStation {
        code: code.to_string(),
        name: name.to_string(),
        position,
        position_source,
        bands,
        diameter_m: planobs_diameter(&planobs),
        elevation_limit_rad: limit_deg.to_radians(),
        elevation_limit_source,
    })
}

fn parse_catalogue() -> Result<Vec<CatalogueStation>, StationError> {
    let mut out: Vec<CatalogueStation> = Vec::new();
    for (index, line) in CATALOGUE_CSV.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let row = catalogue_row(line).map_err(|cause| StationError::Catalogue {
            line: index + 1,
            cause,
        })?;
        if out.iter().any(|s| s.code.eq_ignore_ascii_case(&row.code)) {
            return Err(StationError::Catalogue {
                line: index + 1,
                cause: format!("code {} twice", row.code),
            });
        }
        out.push(row);
    }
    Ok(out)
}

/// Every antenna of the built-in catalogue, in `ground_catalogue.csv` order (the VLBA's ten
/// first, as the paper lists them).
///
/// # Errors
/// [`StationError::Catalogue`] only if an embedded file is corrupt.
pub fn catalogue() -> Result<&'static [CatalogueStation], StationError> {
    static CATALOGUE: OnceLock<Result<Vec<CatalogueStation>, StationError>> = OnceLock::new();
    CATALOGUE
        .get_or_init(parse_catalogue)
        .as_ref()
        .map(Vec::as_slice)
        .map_err(Clone::clone)
}

/// The catalogue antenna with this code (case-insensitive), if any.
///
/// # Errors
/// As [`catalogue`].
pub fn station(code: &str) -> Result<Option<&'static CatalogueStation>, StationError> {
    Ok(catalogue()?
        .iter()
        .find(|s| s.code.eq_ignore_ascii_case(code)))
}

fn parse_networks() -> Result<Vec<Network>, StationError> {
    let known = catalogue()?;
    let mut out = Vec::new();
    for (index, line) in NETWORKS_CSV.lines().enumerate().skip(1) {
        let Some((name, stations)) = line.split_once(',') else {
            continue;
        };
        let stations: Vec<String> = stations.split_whitespace().map(String::from).collect();
        if let Some(bad) = stations
            .iter()
            .find(|c| !known.iter().any(|s| &s.code == *c))
        {
            return Err(StationError::Catalogue {
                line: index + 1,
                cause: format!("network {name}: no catalogue antenna {bad}"),
            });
        }
        out.push(Network {
            name: name.trim().to_string(),
            stations,
        });
    }
    Ok(out)
}

/// The named networks (`ground_networks.csv`: the EVN Observation Planner's
/// `network_catalog.inp` default antennas, restricted to this catalogue).
///
/// # Errors
/// As [`catalogue`], or an unknown code in a network.
pub fn networks() -> Result<&'static [Network], StationError> {
    static NETWORKS: OnceLock<Result<Vec<Network>, StationError>> = OnceLock::new();
    NETWORKS
        .get_or_init(parse_networks)
        .as_ref()
        .map(Vec::as_slice)
        .map_err(Clone::clone)
}

/// The network of this name (case-insensitive), if any.
///
/// # Errors
/// As [`networks`].
pub fn network(name: &str) -> Result<Option<&'static Network>, StationError> {
    Ok(networks()?
        .iter()
        .find(|n| n.name.eq_ignore_ascii_case(name)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_catalogue_reads_and_holds_every_network_it_names() {
        let all = catalogue().unwrap();
        assert!(all.len() >= 40, "{} antennas", all.len());
        for n in networks().unwrap() {
            assert!(!n.stations.is_empty(), "{}", n.name);
        }
        for s in all {
            assert!(!s.bands.is_empty(), "{} observes no band", s.code);
            let lim = s.elevation_limit_rad.to_degrees();
            assert!((0.0..=30.5).contains(&lim), "{}: {lim} deg", s.code);
        }
    }

    #[test]
    fn bands_are_chosen_by_wavelength() {
        let ef = station("Ef").unwrap().unwrap();
        assert_eq!(ef.band_at(22.2e9).unwrap().wavelength_cm, 1.3);
        assert_eq!(ef.band_at(43e9).unwrap().wavelength_cm, 0.7);
        assert_eq!(ef.band_at(8.4e9).unwrap().wavelength_cm, 3.6);
        assert_eq!(ef.band_at(6.7e9).unwrap().wavelength_cm, 5.0);
        // Kvn Yonsei observes 1.3, 0.7 and 0.348 cm only.
        let ky = station("ky").unwrap().unwrap();
        assert!(ky.band_at(8.4e9).is_none());
        assert!(ky.band_at(1.0e12).is_none());
    }
}
