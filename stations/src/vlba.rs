//! The ten VLBA antennas and the ground-station type.
//!
//! Positions are the GSFC 2019d geodetic solution (ITRF2014/ICRF3) from the SCHED catalogue, at
//! epoch MJD 58849 (2020-01-01) with linear velocities in m/yr, as in
//! `stations/data/vlba_stations_derived.csv` (embedded with `include_str!`; provenance in
//! `stations/data/README.md`). A position at MJD `t` is `X(58849) + V (t - 58849) / 365.25`.
//!
//! Mauna Kea (MK) has episodic positions in the same solution (earthquake of 2006-10-15 and a
//! step on 2018-05-03): before MJD 54023, from 54023 to 58241, and from 58241 on (the CSV value),
//! each referred to epoch 58849 with the same velocity. [`VlbaAntenna::position_itrf_m`] uses the
//! episode that contains the requested MJD; the CSV's own `X_2007p0_m` column ignores the
//! episodes (1 cm difference for MK in 2007).

use std::sync::OnceLock;

use nalgebra::Vector3;

/// Reference epoch of the VLBA positions (MJD).
pub const VLBA_POSITION_EPOCH_MJD: f64 = 58849.0;

/// Days per Julian year, for velocities in m/yr.
pub const DAYS_PER_JULIAN_YEAR: f64 = 365.25;

const VLBA_CSV: &str = include_str!("../data/vlba_stations_derived.csv");

/// Errors about stations.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StationError {
    /// No antenna of the catalogue has this code.
    #[error("unknown station code {code:?}; valid codes are {valid}")]
    UnknownCode {
        /// The code asked for.
        code: String,
        /// The valid codes, comma separated.
        valid: String,
    },
    /// The embedded CSV could not be parsed.
    #[error("vlba_stations_derived.csv line {line}: cannot parse column `{column}` from {text:?}")]
    Csv {
        /// 1-based line number.
        line: usize,
        /// Column name.
        column: &'static str,
        /// The offending field.
        text: String,
    },
    /// The embedded station catalogue (`ground_catalogue.csv` and the files it reads) could
    /// not be read.
    #[error("ground_catalogue.csv line {line}: {cause}")]
    Catalogue {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        cause: String,
    },
    /// SOFA `gc2gd` rejected the geocentric position.
    #[error("cannot convert ITRF position {xyz_m:?} m to geodetic (SOFA status {status})")]
    Geodetic {
        /// The position.
        xyz_m: [f64; 3],
        /// SOFA status.
        status: i32,
    },
}

/// WGS84 geodetic coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geodetic {
    /// East longitude (rad).
    pub longitude_rad: f64,
    /// Geodetic latitude (rad).
    pub latitude_rad: f64,
    /// Height above the WGS84 ellipsoid (m).
    pub height_m: f64,
}

/// A ground station at a fixed ITRF position (the position at the observing epoch).
#[derive(Debug, Clone, PartialEq)]
pub struct GroundStation {
    /// Short code, e.g. `"BR"`.
    pub code: String,
    /// Site name.
    pub name: String,
    /// ITRF geocentric position (m).
    pub itrf_m: Vector3<f64>,
    /// WGS84 geodetic coordinates of `itrf_m` (SOFA `gc2gd`).
    pub geodetic: Geodetic,
}

impl GroundStation {
    /// A station at ITRF position `itrf_m`; geodetic coordinates from SOFA `gc2gd` (WGS84).
    ///
    /// # Errors
    /// [`StationError::Geodetic`] if SOFA rejects the position (e.g. the geocentre).
    pub fn from_itrf(code: &str, name: &str, itrf_m: Vector3<f64>) -> Result<Self, StationError> {
        let xyz_m = [itrf_m.x, itrf_m.y, itrf_m.z];
        let (longitude_rad, latitude_rad, height_m) = sofars::coords::gc2gd(1, xyz_m)
            .map_err(|status| StationError::Geodetic { xyz_m, status })?;
        Ok(Self {
            code: code.to_string(),
            name: name.to_string(),
            itrf_m,
            geodetic: Geodetic {
                longitude_rad,
                latitude_rad,
                height_m,
            },
        })
    }

    /// Local east, north and up unit vectors (ITRF axes) of the WGS84 normal.
    #[must_use]
    pub fn enu_axes(&self) -> [Vector3<f64>; 3] {
        let (sl, cl) = self.geodetic.longitude_rad.sin_cos();
        let (sp, cp) = self.geodetic.latitude_rad.sin_cos();
        [
            Vector3::new(-sl, cl, 0.0),
            Vector3::new(-sp * cl, -sp * sl, cp),
            Vector3::new(cp * cl, cp * sl, sp),
        ]
    }
}

/// One episode of a station position: valid for `begin_mjd <= t < end_mjd`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionEpisode {
    /// First MJD of validity.
    pub begin_mjd: f64,
    /// End of validity (exclusive).
    pub end_mjd: f64,
    /// Position at [`VLBA_POSITION_EPOCH_MJD`] (m).
    pub xyz_m: [f64; 3],
}

/// MK episodes from SCHED `locations.dat` (GSFC 2019d), `stations/data/README.md` §1.
const MK_EPISODES: [PositionEpisode; 2] = [
    PositionEpisode {
        begin_mjd: f64::NEG_INFINITY,
        end_mjd: 54023.0,
        xyz_m: [-5464075.2795, -2495247.6854, 2148297.5774],
    },
    PositionEpisode {
        begin_mjd: 54023.0,
        end_mjd: 58241.0,
        xyz_m: [-5464075.2784, -2495247.6751, 2148297.5773],
    },
];

/// A VLBA antenna of the catalogue.
#[derive(Debug, Clone, PartialEq)]
pub struct VlbaAntenna {
    /// Two-letter code, e.g. `"BR"`.
    pub code: String,
    /// Site name.
    pub name: String,
    /// SCHED database name.
    pub dbname: String,
    /// ITRF position at [`VLBA_POSITION_EPOCH_MJD`] (m).
    pub xyz_m: [f64; 3],
    /// Velocity (m per Julian year).
    pub velocity_m_per_yr: [f64; 3],
    /// Earlier episodic positions (only MK), each valid before the catalogue value.
    pub episodes: Vec<PositionEpisode>,
}

impl VlbaAntenna {
    /// ITRF position (m) at UTC MJD `mjd`, propagated linearly with the velocity from the
    /// episode containing `mjd`.
    #[must_use]
    pub fn position_itrf_m(&self, mjd: f64) -> Vector3<f64> {
        let base = self
            .episodes
            .iter()
            .find(|e| mjd >= e.begin_mjd && mjd < e.end_mjd)
            .map_or(self.xyz_m, |e| e.xyz_m);
        let years = (mjd - VLBA_POSITION_EPOCH_MJD) / DAYS_PER_JULIAN_YEAR;
        Vector3::from(base) + Vector3::from(self.velocity_m_per_yr) * years
    }

    /// The antenna as a [`GroundStation`] fixed at its position at MJD `mjd`.
    ///
    /// # Errors
    /// [`StationError::Geodetic`] only for a corrupt position.
    pub fn at_mjd(&self, mjd: f64) -> Result<GroundStation, StationError> {
        GroundStation::from_itrf(&self.code, &self.name, self.position_itrf_m(mjd))
    }
}

fn parse_csv(text: &str) -> Result<Vec<VlbaAntenna>, StationError> {
    let mut out = Vec::new();
    for (index, line_text) in text.lines().enumerate().skip(1) {
        let line = index + 1;
        if line_text.trim().is_empty() {
            continue;
        }
        let cols: Vec<&str> = line_text.split(',').collect();
        let num = |i: usize, column: &'static str| -> Result<f64, StationError> {
            let text = cols.get(i).copied().unwrap_or("");
            text.trim().parse::<f64>().map_err(|_| StationError::Csv {
                line,
                column,
                text: text.to_string(),
            })
        };
        let text_col = |i: usize, column: &'static str| -> Result<String, StationError> {
            cols.get(i)
                .map(|s| s.trim().to_string())
                .ok_or_else(|| StationError::Csv {
                    line,
                    column,
                    text: line_text.to_string(),
                })
        };
        let code = text_col(0, "code")?;
        let episodes = if code == "MK" {
            MK_EPISODES.to_vec()
        } else {
            Vec::new()
        };
        out.push(VlbaAntenna {
            name: text_col(1, "name")?,
            dbname: text_col(2, "dbname")?,
            xyz_m: [num(3, "X_m")?, num(4, "Y_m")?, num(5, "Z_m")?],
            velocity_m_per_yr: [
                num(6, "VX_m_per_yr")?,
                num(7, "VY_m_per_yr")?,
                num(8, "VZ_m_per_yr")?,
            ],
            episodes,
            code,
        });
    }
    Ok(out)
}

/// All ten VLBA antennas, in catalogue order (BR FD HN KP LA MK NL OV PT SC).
///
/// # Errors
/// [`StationError::Csv`] only if the embedded CSV is corrupt.
pub fn vlba_antennas() -> Result<&'static [VlbaAntenna], StationError> {
    static ANTENNAS: OnceLock<Result<Vec<VlbaAntenna>, StationError>> = OnceLock::new();
    ANTENNAS
        .get_or_init(|| parse_csv(VLBA_CSV))
        .as_ref()
        .map(Vec::as_slice)
        .map_err(Clone::clone)
}

/// The VLBA antenna with this two-letter code (case-insensitive).
///
/// # Errors
/// [`StationError::UnknownCode`] listing the valid codes.
pub fn vlba_antenna(code: &str) -> Result<&'static VlbaAntenna, StationError> {
    let all = vlba_antennas()?;
    all.iter()
        .find(|a| a.code.eq_ignore_ascii_case(code))
        .ok_or_else(|| StationError::UnknownCode {
            code: code.to_string(),
            valid: all
                .iter()
                .map(|a| a.code.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        })
}
