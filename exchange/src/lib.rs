//! # exchange — the standard exchange formats of ARIS-RS
//!
//! One job: write what a run produced in the formats that radio-astronomy tools open
//! unchanged, through cfitsio (the `fitsio` crate, cfitsio built from source):
//!
//! - [`fitsidi::write`]: FITS-IDI (AIPS memo 114): ARRAY_GEOMETRY (the orbiting antenna with
//!   `MNTSTA = 2` and its six Keplerian elements in `ORBPARM`), FREQUENCY, SOURCE, ANTENNA and
//!   UV_DATA tables — what a correlator hands to AIPS (`FITLD`) or CASA (`importfitsidi`);
//! - [`uvfits::write`]: single-source random-groups UVFITS (AIPS memo 117) with an `AIPS AN`
//!   table — what AIPS, CASA (`importuvfits`), difmap and pyuvdata read;
//! - [`image::write`]: FITS images with a celestial WCS (`RA---SIN`/`DEC--SIN`, east to the
//!   left: `CDELT1 < 0`, the reference pixel on the phase centre) and the restoring beam
//!   (`BMAJ`, `BMIN`, `BPA`).
//!
//! ## Input
//! A [`Setup`] (the array, the frequency set-up and the start time) and one [`Dataset`] per
//! file: one source and its [`VisibilitySet`]. A visibility set stores each record compactly
//! (time, baseline, (u, v, w), weight, flag and the channels as 32-bit complex numbers, about
//! 56 bytes for one channel), the precision the files hold anyway.
//!
//! ## Conventions (what the files say, and how they relate to the stream contract)
//! - Our (u, v, w) are those of `recordings::Fringe::uvw_m`: the baseline `r_j - r_i` of the
//!   pair `(i, j)`, `i < j`, with visibilities `V = sum S exp(-2 pi i (u l + v m))`.
//!   `BASELINE = 256 (i + 1) + (j + 1)` and the files hold the (u, v, w) of `r_i - r_j` in
//!   seconds (`-uvw_m / c`, antenna 1 minus antenna 2, as pyuvdata documents the FITS
//!   convention); UVFITS holds `V`, FITS-IDI its conjugate `conj(V)`.
//! - Why, as measured by the interoperability tests (`tests/interop.rs`): CASA's
//!   `importuvfits` copies (u, v, w) and visibilities into its Measurement Set, its
//!   `importfitsidi` conjugates the visibilities; both then hold `(-uvw_m, V)`, and tclean puts
//!   the source where our imager does (a conjugated file would mirror it through the phase
//!   centre). pyuvdata flips (u, v, w) and conjugates on reading UVFITS (and on writing a
//!   Measurement Set): it gives back `uvw_m` and `conj(V)`. So, in the convention of CASA and
//!   pyuvdata, our stream's visibility is the conjugate of theirs for `uvw = r_j - r_i`; our
//!   imager is consistent with our correlator, so the images are right either way.
//! - Times: `DATE` is the Julian date of 0h UTC on the reference date (`RDATE`, the start's
//!   UTC date), `TIME` the days since then, at the instant each 1-s sample describes.
//! - Weights are `1 / sigma^2` (Jy^-2) of one component; a flagged record has weight 0
//!   (FITS-IDI) or the negative weight (UVFITS, the AIPS convention).
//! - One polarisation product, labelled RR (the simulation has one; CASA's `importuvfits`
//!   refuses a lone Stokes I).
//!
//! Every file is written completely or removed again: an error leaves no partial file.

#![deny(missing_docs)]

mod error;
pub mod fitsidi;
mod fitsutil;
pub mod image;
pub mod uvfits;

pub use error::ExchangeError;

use hifitime::{Epoch, TimeScale};
use num_complex::Complex32;

/// WGS84 equatorial radius, m.
pub const WGS84_EQUATORIAL_RADIUS_M: f64 = 6_378_137.0;

/// Speed of light, m/s (the stream contract's).
pub use recordings::SPEED_OF_LIGHT_M_S;

/// The six classical orbital elements written to `ORBPARM` (AIPS memo 114 order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitParameters {
    /// Semi-major axis, m.
    pub semi_major_axis_m: f64,
    /// Eccentricity.
    pub eccentricity: f64,
    /// Inclination, deg.
    pub inclination_deg: f64,
    /// Right ascension of the ascending node, deg.
    pub raan_deg: f64,
    /// Argument of perigee, deg.
    pub arg_perigee_deg: f64,
    /// Mean anomaly at 0h UTC of the reference date, deg.
    pub mean_anomaly_deg: f64,
}

/// One antenna of the array, in station-index order.
#[derive(Clone, Debug, PartialEq)]
pub struct Antenna {
    /// Station code (at most 8 characters are kept).
    pub name: String,
    /// ITRF position, m (ground antennas); ignored for an orbiting one.
    pub position_itrf_m: [f64; 3],
    /// The orbit of an orbiting antenna (`MNTSTA = 2`); `None` for an alt-azimuth ground one.
    pub orbit: Option<OrbitParameters>,
    /// Dish diameter, m.
    pub diameter_m: f64,
}

impl Antenna {
    /// FITS mount code (AIPS memo 114): 0 alt-azimuth, 2 orbiting.
    pub fn mount_code(&self) -> i32 {
        if self.orbit.is_some() { 2 } else { 0 }
    }

    /// `STABXYZ` of this antenna in both antenna tables (FITS-IDI ARRAY_GEOMETRY, UVFITS
    /// `AIPS AN`), m: the offset of its ITRF position from the array centre `centre_itrf_m`,
    /// as both conventions define the column (memo 114 and memo 117).
    ///
    /// An orbiting antenna has no place on the Earth: its position is its orbit
    /// (`MNTSTA = 2`, the elements in `ORBPARM`), and its `STABXYZ` is zero, no offset from
    /// the array centre. The conventions ask nothing else of it; a reader that takes a
    /// position from `ARRAYX/Y/Z + STABXYZ` anyway (CASA's `ANTENNA` table, pyuvdata's
    /// `antenna_positions`) gets the array centre, a point of the Earth's surface
    /// ([`Setup::array_centre_itrf_m`]) that a ground-based reader accepts (pyuvdata warns
    /// about an antenna at the geocentre: "position vector magnitudes must be on the order
    /// of the radius of Earth"). With the usual VLBI centre, the geocentre, zero and "at the
    /// geocentre" are the same.
    pub fn station_offset_m(&self, centre_itrf_m: [f64; 3]) -> [f64; 3] {
        match self.orbit {
            Some(_) => [0.0; 3],
            None => [0, 1, 2].map(|k| self.position_itrf_m[k] - centre_itrf_m[k]),
        }
    }
}

/// The per-antenna columns that both antenna tables carry (FITS-IDI ARRAY_GEOMETRY and
/// UVFITS `AIPS AN`), in station-index order: one place for where each antenna is.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct AntennaColumns {
    /// `NUMORB`: 6 orbital elements per antenna when one of them orbits, else 0.
    pub numorb: usize,
    /// `ANNAME`, at most 8 characters.
    pub names: Vec<String>,
    /// `STABXYZ`, three values per antenna ([`Antenna::station_offset_m`]), m.
    pub stabxyz: Vec<f64>,
    /// `ORBPARM`, `numorb` values per antenna ([`OrbitParameters`] in memo 114 order;
    /// zeros for a ground antenna).
    pub orbparm: Vec<f64>,
    /// `NOSTA`: 1, 2, ...
    pub nosta: Vec<i32>,
    /// `MNTSTA` ([`Antenna::mount_code`]).
    pub mntsta: Vec<i32>,
    /// `DIAMETER`, m.
    pub diameter: Vec<f32>,
}

impl Setup {
    /// The antenna table's columns of this array, relative to
    /// [`Setup::array_centre_itrf_m`].
    pub(crate) fn antenna_columns(&self) -> AntennaColumns {
        let a = &self.antennas;
        let centre = self.array_centre_itrf_m();
        let numorb = if a.iter().any(|x| x.orbit.is_some()) {
            6
        } else {
            0
        };
        let orbparm = if numorb == 0 {
            Vec::new()
        } else {
            a.iter()
                .flat_map(|x| match &x.orbit {
                    Some(o) => [
                        o.semi_major_axis_m,
                        o.eccentricity,
                        o.inclination_deg,
                        o.raan_deg,
                        o.arg_perigee_deg,
                        o.mean_anomaly_deg,
                    ],
                    None => [0.0; 6],
                })
                .collect()
        };
        AntennaColumns {
            numorb,
            names: a.iter().map(|x| fitsutil::fit(&x.name, 8)).collect(),
            stabxyz: a.iter().flat_map(|x| x.station_offset_m(centre)).collect(),
            orbparm,
            nosta: (1..=a.len() as i32).collect(),
            mntsta: a.iter().map(Antenna::mount_code).collect(),
            diameter: a.iter().map(|x| x.diameter_m as f32).collect(),
        }
    }
}

/// The observation common to every file of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    /// `TELESCOP` / `ARRNAM`, e.g. `VLBA`.
    pub telescope: String,
    /// `OBSERVER` / `OBSCODE`.
    pub observer: String,
    /// Start of the observation (t_s = 0), any hifitime scale (UTC is used).
    pub start: Epoch,
    /// Sky frequency of each channel, Hz, increasing at a constant step.
    pub channel_frequencies_hz: Vec<f64>,
    /// Width of one channel, Hz.
    pub channel_width_hz: f64,
    /// Integration time of one record, s.
    pub integration_s: f64,
    /// The antennas, in station-index order (at most 255: the BASELINE encoding).
    pub antennas: Vec<Antenna>,
}

/// The source of one file.
#[derive(Clone, Debug, PartialEq)]
pub struct Source {
    /// Name (at most 16 characters are kept).
    pub name: String,
    /// J2000 (ICRS) right ascension of the phase centre, rad.
    pub ra_rad: f64,
    /// J2000 (ICRS) declination of the phase centre, rad.
    pub dec_rad: f64,
    /// Model flux density, Jy (the SOURCE table's `IFLUX`).
    pub flux_jy: f64,
}

/// One visibility record without its channels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// Seconds since the start: the instant the record describes.
    pub t_s: f64,
    /// Station indices `(i, j)`, `i < j`.
    pub baseline: [u16; 2],
    /// (u, v, w) of `r_j - r_i`, m (`recordings::Fringe::uvw_m`).
    pub uvw_m: [f64; 3],
    /// Statistical weight, 1 / sigma^2, Jy^-2.
    pub weight: f32,
    /// The record carries no usable data.
    pub flagged: bool,
}

/// Visibility records with a fixed number of channels, stored compactly.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VisibilitySet {
    n_channels: usize,
    rows: Vec<Row>,
    vis: Vec<Complex32>,
}

impl VisibilitySet {
    /// An empty set of records with `n_channels` channels each.
    pub fn new(n_channels: usize) -> Self {
        Self {
            n_channels,
            rows: Vec::new(),
            vis: Vec::new(),
        }
    }

    /// Adds one record.
    ///
    /// # Errors
    /// [`ExchangeError::ChannelCount`] if `vis` does not hold one value per channel.
    pub fn push(&mut self, row: Row, vis: &[num_complex::Complex64]) -> Result<(), ExchangeError> {
        if vis.len() != self.n_channels {
            return Err(ExchangeError::ChannelCount {
                expected: self.n_channels,
                got: vis.len(),
            });
        }
        self.rows.push(row);
        self.vis
            .extend(vis.iter().map(|v| Complex32::new(v.re as f32, v.im as f32)));
        Ok(())
    }

    /// Adds a correlator fringe (the uncalibrated target or the calibrator); flagged when
    /// its flags are not empty. Weight 1 / sigma^2.
    ///
    /// # Errors
    /// As [`VisibilitySet::push`].
    pub fn push_fringe(&mut self, f: &recordings::Fringe) -> Result<(), ExchangeError> {
        self.push(
            Row {
                t_s: f64::from(f.t_s),
                baseline: f.baseline,
                uvw_m: f.uvw_m,
                weight: weight_of(f.sigma_jy),
                flagged: !f.flags.is_good(),
            },
            &f.vis,
        )
    }

    /// Adds a phase-referenced target fringe; flagged when its flags are not empty (among
    /// them the fringes without bracketing calibrator scans).
    ///
    /// # Errors
    /// As [`VisibilitySet::push`].
    pub fn push_calibrated(
        &mut self,
        f: &recordings::CalibratedFringe,
    ) -> Result<(), ExchangeError> {
        self.push(
            Row {
                t_s: f64::from(f.t_s),
                baseline: f.baseline,
                uvw_m: f.uvw_m,
                weight: weight_of(f.sigma_jy),
                flagged: !f.flags.is_good(),
            },
            &f.vis,
        )
    }

    /// Number of records.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True without records.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Channels per record.
    pub fn n_channels(&self) -> usize {
        self.n_channels
    }

    /// The records, in the order they were added.
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// The channels of record `k`.
    pub fn vis(&self, k: usize) -> &[Complex32] {
        &self.vis[k * self.n_channels..(k + 1) * self.n_channels]
    }

    /// Bytes held (for reports).
    pub fn bytes(&self) -> usize {
        self.rows.len() * std::mem::size_of::<Row>()
            + self.vis.len() * std::mem::size_of::<Complex32>()
    }
}

/// 1 / sigma^2 of a record whose components have RMS `sigma_jy` (1 without noise).
fn weight_of(sigma_jy: f64) -> f32 {
    if sigma_jy.is_finite() && sigma_jy > 0.0 {
        (1.0 / (sigma_jy * sigma_jy)) as f32
    } else {
        1.0
    }
}

/// One file's worth: a source and its records.
#[derive(Clone, Copy, Debug)]
pub struct Dataset<'a> {
    /// The source observed.
    pub source: &'a Source,
    /// Its records.
    pub visibilities: &'a VisibilitySet,
    /// The phase-referencing calibrator's phase was removed (AIPS `CALCODE`, history).
    pub phase_referenced: bool,
}

impl Dataset<'_> {
    /// `CALCODE` of the source in both formats' source tables: `P` once phase referencing
    /// has removed the calibrator's phase, blank otherwise.
    pub(crate) fn calcode(&self) -> &'static str {
        if self.phase_referenced { "P" } else { " " }
    }
}

/// The reference date (0h UTC of the start's UTC date) and what the headers derive from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ReferenceDate {
    pub year: i32,
    pub month: u8,
    pub day: u8,
    /// Julian date of 0h UTC on the reference date.
    pub jd_0h: f64,
    /// Seconds from 0h UTC of the reference date to the start.
    pub start_s_of_day: f64,
    /// TAI - UTC at the start, s.
    pub tai_utc_s: f64,
    /// Greenwich mean sidereal time at 0h UTC (UT1 taken equal to UTC), deg.
    pub gst_0h_deg: f64,
}

impl ReferenceDate {
    pub(crate) fn of(start: Epoch) -> Self {
        let utc = start.to_time_scale(TimeScale::UTC);
        let (year, month, day, h, m, s, ns) = utc.to_gregorian_utc();
        let start_s_of_day =
            f64::from(h) * 3600.0 + f64::from(m) * 60.0 + f64::from(s) + ns as f64 * 1e-9;
        // 0h UTC falls on a half-integral Julian date.
        let jd_0h = (utc.to_jde_utc_days() - start_s_of_day / 86_400.0 - 0.5).round() + 0.5;
        let tai_utc_s = utc.leap_seconds(true).unwrap_or(0.0);
        // UT1 - UTC (< 0.9 s) is not known here: GSTIA0 is for tools that recompute (u, v, w),
        // which need not happen since every record carries its own.
        let gst_0h_deg = sofars::erst::gmst82(jd_0h, 0.0).to_degrees();
        Self {
            year,
            month,
            day,
            jd_0h,
            start_s_of_day,
            tai_utc_s,
            gst_0h_deg,
        }
    }

    /// `YYYY-MM-DD`.
    pub(crate) fn iso(&self) -> String {
        format!("{:04}-{:02}-{:02}", self.year, self.month, self.day)
    }

    /// Days since 0h UTC of the reference date at `t_s` seconds after the start.
    pub(crate) fn days(&self, t_s: f64) -> f64 {
        (self.start_s_of_day + t_s) / 86_400.0
    }
}

impl Setup {
    /// Checks what every writer relies on.
    pub(crate) fn validate(&self) -> Result<(), ExchangeError> {
        if self.antennas.is_empty() || self.antennas.len() > 255 {
            return Err(ExchangeError::AntennaCount {
                n: self.antennas.len(),
            });
        }
        let f = &self.channel_frequencies_hz;
        if f.is_empty() || !f.iter().all(|x| x.is_finite() && *x > 0.0) {
            return Err(ExchangeError::Frequencies);
        }
        if !(self.channel_width_hz.is_finite() && self.channel_width_hz > 0.0) {
            return Err(ExchangeError::Frequencies);
        }
        Ok(())
    }

    /// The array centre written to `ARRAYX/Y/Z`: the point of the Earth's surface (WGS84
    /// equator) on the Greenwich meridian. Readers disagree on `STABXYZ` relative to a centre
    /// away from the geocentre: CASA (casacore) reads plain ITRF offsets, pyuvdata offsets in
    /// a frame rotated to the centre's longitude (pyuvdata issue #1486); at longitude 0 the two
    /// readings coincide. The usual VLBI centre, the geocentre (`ARRAYX = 0`, absolute
    /// positions), is rejected by pyuvdata as a telescope inside the Earth.
    pub fn array_centre_itrf_m(&self) -> [f64; 3] {
        [WGS84_EQUATORIAL_RADIUS_M, 0.0, 0.0]
    }

    /// Reference frequency: the first channel's, Hz.
    pub fn reference_frequency_hz(&self) -> f64 {
        self.channel_frequencies_hz.first().copied().unwrap_or(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_date_of_the_standard_start() {
        let start: Epoch = "2007-01-01T23:00:00 UTC".parse().expect("a valid epoch");
        let r = ReferenceDate::of(start);
        assert_eq!(r.iso(), "2007-01-01");
        // JD of 2007-01-01 0h UTC (Meeus: 2454101.5).
        assert!((r.jd_0h - 2_454_101.5).abs() < 1e-9, "{}", r.jd_0h);
        assert!((r.start_s_of_day - 82_800.0).abs() < 1e-6);
        assert_eq!(r.tai_utc_s, 33.0);
        // GMST at 0h UT (Meeus, Astronomical Algorithms, eq 12.4):
        // 100.46061837 + 36000.770053608 T + 0.000387933 T^2 with T = (JD - 2451545) / 36525
        // = 0.0699931554 gives 100.26811 deg.
        assert!((r.gst_0h_deg - 100.26811).abs() < 1e-4, "{}", r.gst_0h_deg);
        assert!((r.days(3600.0) - 1.0).abs() < 1e-12);
    }

    /// A ground antenna (KP's position) and an orbiting one, one record between them.
    fn space_setup() -> (Setup, Source, VisibilitySet) {
        let orbit = OrbitParameters {
            semi_major_axis_m: 1.6e7,
            eccentricity: 0.5,
            inclination_deg: 31.0,
            raan_deg: 20.0,
            arg_perigee_deg: 30.0,
            mean_anomaly_deg: 40.0,
        };
        let setup = Setup {
            telescope: "VLBA".into(),
            observer: "TEST".into(),
            start: "2007-01-01T23:00:00 UTC".parse().expect("a valid epoch"),
            channel_frequencies_hz: vec![8.4e9],
            channel_width_hz: 1.6e7,
            integration_s: 1.0,
            antennas: vec![
                Antenna {
                    name: "KP".into(),
                    position_itrf_m: [-1_995_678.8, -5_037_317.7, 3_357_328.0],
                    orbit: None,
                    diameter_m: 25.0,
                },
                Antenna {
                    name: "VSOP2".into(),
                    position_itrf_m: [1.0, 2.0, 3.0],
                    orbit: Some(orbit),
                    diameter_m: 9.0,
                },
            ],
        };
        let source = Source {
            name: "TARGET".into(),
            ra_rad: 1.5,
            dec_rad: 1.0,
            flux_jy: 1.0,
        };
        let mut v = VisibilitySet::new(1);
        v.push(
            Row {
                t_s: 0.0,
                baseline: [0, 1],
                uvw_m: [1e6, 2e6, 3e6],
                weight: 1.0,
                flagged: false,
            },
            &[num_complex::Complex64::new(1.0, 0.5)],
        )
        .expect("one channel");
        (setup, source, v)
    }

    /// `(STABXYZ, ORBPARM, MNTSTA)` of the antenna table `table` of the file at `path`.
    fn antenna_table(path: &std::path::Path, table: &str) -> (Vec<f64>, Vec<f64>, Vec<i32>) {
        let mut f = fitsio::FitsFile::open(path).expect("the file opens");
        let hdu = f.hdu(table).expect("the antenna table");
        let xyz = hdu.read_col::<f64>(&mut f, "STABXYZ").expect("STABXYZ");
        let orb = hdu.read_col::<f64>(&mut f, "ORBPARM").expect("ORBPARM");
        let mount = hdu.read_col::<i32>(&mut f, "MNTSTA").expect("MNTSTA");
        (xyz, orb, mount)
    }

    #[test]
    fn both_antenna_tables_put_the_antennas_in_the_same_places() {
        let (setup, source, v) = space_setup();
        let data = Dataset {
            source: &source,
            visibilities: &v,
            phase_referenced: false,
        };
        let dir = std::env::temp_dir().join(format!("exchange-antennas-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a scratch folder");
        let (idi, uv) = (dir.join("a.idifits"), dir.join("a.uvfits"));
        fitsidi::write(&idi, &setup, &data).expect("FITS-IDI is written");
        uvfits::write(&uv, &setup, &data).expect("UVFITS is written");
        let from_idi = antenna_table(&idi, "ARRAY_GEOMETRY");
        let from_uv = antenna_table(&uv, "AIPS AN");
        assert_eq!(from_idi, from_uv);
        let (xyz, orb, mount) = from_idi;
        // The ground antenna relative to the array centre (R_E, 0, 0); the orbiting one at
        // no offset from it.
        let c = setup.array_centre_itrf_m();
        let kp = setup.antennas[0].position_itrf_m;
        assert_eq!(&xyz[..3], &[kp[0] - c[0], kp[1] - c[1], kp[2] - c[2]]);
        assert_eq!(&xyz[3..], &[0.0; 3]);
        assert_eq!(&orb[..6], &[0.0; 6]);
        assert_eq!(&orb[6..], &[1.6e7, 0.5, 31.0, 20.0, 30.0, 40.0]);
        assert_eq!(mount, vec![0, 2]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_fitsidi_equinox_keyword_is_a_real_and_the_source_column_a_string() {
        let (setup, source, v) = space_setup();
        let data = Dataset {
            source: &source,
            visibilities: &v,
            phase_referenced: true,
        };
        let dir = std::env::temp_dir().join(format!("exchange-equinox-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a scratch folder");
        let path = dir.join("a.idifits");
        fitsidi::write(&path, &setup, &data).expect("FITS-IDI is written");
        let mut f = fitsio::FitsFile::open(&path).expect("the file opens");
        let uv_data = f.hdu("UV_DATA").expect("UV_DATA");
        // A string value would not read as a number.
        let equinox: f64 = uv_data.read_key(&mut f, "EQUINOX").expect("a real EQUINOX");
        assert_eq!(equinox, 2000.0);
        let sources = f.hdu("SOURCE").expect("SOURCE");
        let column: Vec<String> = sources.read_col(&mut f, "EQUINOX").expect("EQUINOX");
        assert_eq!(column, vec!["J2000".to_string()]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_record_with_the_wrong_channel_count_is_refused() {
        let mut v = VisibilitySet::new(2);
        let row = Row {
            t_s: 0.0,
            baseline: [0, 1],
            uvw_m: [0.0; 3],
            weight: 1.0,
            flagged: false,
        };
        assert!(
            v.push(row, &[num_complex::Complex64::new(1.0, 0.0)])
                .is_err()
        );
        assert!(
            v.push(row, &[num_complex::Complex64::new(1.0, 0.0); 2])
                .is_ok()
        );
        assert_eq!(v.len(), 1);
        assert_eq!(v.vis(0).len(), 2);
    }
}
