//! The space segment's data link: ground tracking network and on-board link antenna
//! (Asaki et al. 2007, section 4.1.5, conditions 2 and 3; figure 4-7).
//!
//! # Tracking network (condition 2)
//! "The ground tracking network used in VSOP (Hirabayashi et al. 2000) is assumed for VSOP-2."
//! The default network is the five VSOP tracking stations of SCHED `locations.dat` (`*_TS`
//! entries, cross-identified with JPL DSN 810-005 module 301K, table 2): USUDA_TS, GOLDS_TS, ROBLD_TS, TDBIN_TS,
//! GBANK_TS, embedded from `data/vsop_tracking_stations.csv`. Their coordinates are 1997-era
//! with no velocities (metre-level, adequate for visibility). No documented elevation limit
//! was found for these stations, so the default is [`DEFAULT_TRACKING_ELEVATION_LIMIT_DEG`]
//! = 5 deg (our assumption), configurable per station. Elevation is geometric (no refraction)
//! above the WGS84 horizon of the station, the satellite position taken at the same instant
//! (light time ignored: < 0.1 s).
//!
//! # Link antenna (condition 3, figure 4-7; our model, since the figure gives no numbers)
//! A mask in a satellite body frame whose axis `z_b` is the direction OPPOSITE to the radio
//! telescope's pointing (the satellite points at the source; the link antenna looks back to
//! the Earth side). "Elevation" is measured from the plane perpendicular to `z_b` (positive
//! toward `z_b`), "azimuth" around `z_b` from `x_b`, the projection of celestial north (GCRS
//! +z) on that plane, toward `y_b = z_b x x_b` (if the pointing is within 1e-9 rad of a pole,
//! `x_b` is the projection of GCRS +x instead). A tracking station is usable if its direction
//! from the satellite has elevation >= -10 deg (the paper's elevation limit of the data-link
//! antenna, i.e. within 100 deg of the anti-source axis) and lies in none of the blocked
//! sectors. Default blocked sector, standing for the satellite structure (dark grey region of
//! figure 4-7): azimuth 150..210 deg, elevation below 30 deg ([`BlockedSector::vsop2_assumed`];
//! our assumption).

use nalgebra::Vector3;
use recordings::Flags;

use crate::frames::EarthFrame;
use crate::vlba::{GroundStation, StationError};

const TRACKING_CSV: &str = include_str!("../data/vsop_tracking_stations.csv");

/// Default elevation limit of a tracking station (deg): our assumption, no documented value
/// was found (module docs).
pub const DEFAULT_TRACKING_ELEVATION_LIMIT_DEG: f64 = 5.0;

/// Elevation limit of the data-link antenna (deg), Asaki et al. (2007) figure 4-7 caption.
pub const LINK_ANTENNA_ELEVATION_LIMIT_DEG: f64 = -10.0;

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Errors of the tracking-network set-up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrackingError {
    /// A CSV line could not be parsed.
    #[error("vsop_tracking_stations.csv line {line}: cannot parse column `{column}` from {text:?}")]
    Csv {
        /// 1-based line number.
        line: usize,
        /// Column name.
        column: &'static str,
        /// The offending field (or line).
        text: String,
    },
    /// A station position could not be converted to geodetic coordinates.
    #[error(transparent)]
    Station(#[from] StationError),
    /// An elevation limit outside [-90, 90] deg or not finite.
    #[error("elevation limit {limit_deg} deg of {code} is not in [-90, 90] deg")]
    BadElevationLimit {
        /// Station code.
        code: String,
        /// The limit (deg).
        limit_deg: f64,
    },
    /// A blocked sector with unusable bounds.
    #[error(
        "blocked sector azimuth {azimuth_min_deg}..{azimuth_max_deg} deg, elevation \
         {elevation_min_deg}..{elevation_max_deg} deg is invalid"
    )]
    BadSector {
        /// Azimuth start (deg).
        azimuth_min_deg: f64,
        /// Azimuth end (deg).
        azimuth_max_deg: f64,
        /// Lower elevation (deg).
        elevation_min_deg: f64,
        /// Upper elevation (deg).
        elevation_max_deg: f64,
    },
    /// No station with this code in the network.
    #[error("no tracking station {code:?}; the network has {valid}")]
    UnknownCode {
        /// Code asked for.
        code: String,
        /// Codes in the network, comma separated.
        valid: String,
    },
}

/// One ground tracking station (section 4.1.5 condition 2).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingStation {
    /// Position and geodetic frame (code e.g. `"USUDA_TS"`).
    pub station: GroundStation,
    /// Lowest elevation at which it can track the satellite (rad).
    pub elevation_limit_rad: f64,
}

impl TrackingStation {
    /// Geometric elevation (rad) of a satellite at GCRS position `r_sat_gcrs_m` seen from this
    /// station, with `frame` the Earth orientation at that instant.
    #[must_use]
    pub fn elevation_rad(&self, r_sat_gcrs_m: &Vector3<f64>, frame: &EarthFrame) -> f64 {
        let d = r_sat_gcrs_m - frame.to_gcrs(&self.station.itrf_m);
        let up = frame.itrs_to_gcrs * self.station.enu_axes()[2];
        (d.dot(&up) / d.norm()).clamp(-1.0, 1.0).asin()
    }
}

/// Splits one CSV line, honouring double quotes (with `""` as an escaped quote).
fn split_csv(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(ch) = chars.next() {
        match ch {
            '"' if quoted && chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut field)),
            _ => field.push(ch),
        }
    }
    out.push(field);
    out
}

/// A configurable ground tracking network (section 4.1.5 condition 2).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingNetwork {
    /// The stations.
    pub stations: Vec<TrackingStation>,
}

impl TrackingNetwork {
    /// Parses a CSV with the columns of `data/vsop_tracking_stations.csv` (`dbname`,
    /// `description`, `frame_note`, `X_m`, `Y_m`, `Z_m`, ...; first line a header), each
    /// station with elevation limit `elevation_limit_deg`.
    ///
    /// # Errors
    /// [`TrackingError::Csv`] naming the line and column; [`TrackingError::Station`] for a
    /// position SOFA cannot convert; [`TrackingError::BadElevationLimit`].
    pub fn from_csv(text: &str, elevation_limit_deg: f64) -> Result<Self, TrackingError> {
        let mut stations = Vec::new();
        for (index, line_text) in text.lines().enumerate().skip(1) {
            let line = index + 1;
            if line_text.trim().is_empty() {
                continue;
            }
            let cols = split_csv(line_text);
            let field = |i: usize, column: &'static str| -> Result<&str, TrackingError> {
                cols.get(i)
                    .map(|s| s.trim())
                    .ok_or_else(|| TrackingError::Csv {
                        line,
                        column,
                        text: line_text.to_string(),
                    })
            };
            let num = |i: usize, column: &'static str| -> Result<f64, TrackingError> {
                let t = field(i, column)?;
                t.parse::<f64>().map_err(|_| TrackingError::Csv {
                    line,
                    column,
                    text: t.to_string(),
                })
            };
            let code = field(0, "dbname")?;
            let name = field(1, "description")?;
            let xyz = Vector3::new(num(3, "X_m")?, num(4, "Y_m")?, num(5, "Z_m")?);
            stations.push(TrackingStation {
                station: GroundStation::from_itrf(code, name, xyz)?,
                elevation_limit_rad: 0.0,
            });
        }
        let mut network = Self { stations };
        network.set_elevation_limit_deg(None, elevation_limit_deg)?;
        Ok(network)
    }

    /// The five VSOP tracking stations (module docs), elevation limit
    /// [`DEFAULT_TRACKING_ELEVATION_LIMIT_DEG`].
    ///
    /// # Errors
    /// Only if the embedded CSV is corrupt (as [`Self::from_csv`]).
    pub fn vsop() -> Result<Self, TrackingError> {
        Self::from_csv(TRACKING_CSV, DEFAULT_TRACKING_ELEVATION_LIMIT_DEG)
    }

    /// Sets the elevation limit (deg) of station `code`, or of all stations if `None`.
    ///
    /// # Errors
    /// [`TrackingError::BadElevationLimit`] outside [-90, 90] deg;
    /// [`TrackingError::UnknownCode`] if no station has that code.
    pub fn set_elevation_limit_deg(
        &mut self,
        code: Option<&str>,
        limit_deg: f64,
    ) -> Result<(), TrackingError> {
        if !(-90.0..=90.0).contains(&limit_deg) {
            return Err(TrackingError::BadElevationLimit {
                code: code.unwrap_or("all stations").to_string(),
                limit_deg,
            });
        }
        let mut found = false;
        for s in &mut self.stations {
            if code.is_none_or(|c| s.station.code.eq_ignore_ascii_case(c)) {
                s.elevation_limit_rad = limit_deg * DEG;
                found = true;
            }
        }
        match (found, code) {
            (false, Some(c)) => Err(TrackingError::UnknownCode {
                code: c.to_string(),
                valid: self
                    .stations
                    .iter()
                    .map(|s| s.station.code.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            }),
            _ => Ok(()),
        }
    }

    /// Indices of the stations that see the satellite at or above their elevation limit.
    #[must_use]
    pub fn in_view(&self, r_sat_gcrs_m: &Vector3<f64>, frame: &EarthFrame) -> Vec<usize> {
        self.stations
            .iter()
            .enumerate()
            .filter(|(_, s)| s.elevation_rad(r_sat_gcrs_m, frame) >= s.elevation_limit_rad)
            .map(|(i, _)| i)
            .collect()
    }
}

/// A sector of the link antenna's field of view blocked by the satellite structure
/// (figure 4-7; our model, module docs). Azimuths in [0, 2 pi); if `azimuth_min_rad >
/// azimuth_max_rad` the sector wraps through 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockedSector {
    /// Azimuth where the sector starts (rad).
    pub azimuth_min_rad: f64,
    /// Azimuth where it ends (rad).
    pub azimuth_max_rad: f64,
    /// Lowest blocked elevation (rad).
    pub elevation_min_rad: f64,
    /// Highest blocked elevation (rad).
    pub elevation_max_rad: f64,
}

impl BlockedSector {
    /// A sector from degrees.
    ///
    /// # Errors
    /// [`TrackingError::BadSector`] for non-finite values, azimuths outside [0, 360],
    /// elevations outside [-90, 90] or `elevation_min > elevation_max`.
    pub fn from_deg(
        azimuth_min_deg: f64,
        azimuth_max_deg: f64,
        elevation_min_deg: f64,
        elevation_max_deg: f64,
    ) -> Result<Self, TrackingError> {
        let az_ok = |a: f64| (0.0..=360.0).contains(&a);
        let el_ok = |e: f64| (-90.0..=90.0).contains(&e);
        if !(az_ok(azimuth_min_deg)
            && az_ok(azimuth_max_deg)
            && el_ok(elevation_min_deg)
            && el_ok(elevation_max_deg)
            && elevation_min_deg <= elevation_max_deg)
        {
            return Err(TrackingError::BadSector {
                azimuth_min_deg,
                azimuth_max_deg,
                elevation_min_deg,
                elevation_max_deg,
            });
        }
        Ok(Self {
            azimuth_min_rad: azimuth_min_deg * DEG,
            azimuth_max_rad: azimuth_max_deg * DEG,
            elevation_min_rad: elevation_min_deg * DEG,
            elevation_max_rad: elevation_max_deg * DEG,
        })
    }

    /// Our stand-in for the satellite structure of figure 4-7: azimuth 150..210 deg, elevation
    /// -90..30 deg (an assumption; the paper gives no numbers).
    #[must_use]
    pub fn vsop2_assumed() -> Self {
        Self {
            azimuth_min_rad: 150.0 * DEG,
            azimuth_max_rad: 210.0 * DEG,
            elevation_min_rad: -90.0 * DEG,
            elevation_max_rad: 30.0 * DEG,
        }
    }

    /// True if the direction (azimuth, elevation in rad, link-antenna frame) is in the sector.
    #[must_use]
    pub fn contains(&self, azimuth_rad: f64, elevation_rad: f64) -> bool {
        let az = azimuth_rad.rem_euclid(2.0 * std::f64::consts::PI);
        let in_az = if self.azimuth_min_rad <= self.azimuth_max_rad {
            az >= self.azimuth_min_rad && az <= self.azimuth_max_rad
        } else {
            az >= self.azimuth_min_rad || az <= self.azimuth_max_rad
        };
        in_az && elevation_rad >= self.elevation_min_rad && elevation_rad <= self.elevation_max_rad
    }
}

/// Azimuth and elevation (rad) in the link-antenna frame (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkDirection {
    /// Azimuth around the anti-source axis from the projection of celestial north, [0, 2 pi).
    pub azimuth_rad: f64,
    /// Elevation from the plane perpendicular to the anti-source axis (+ toward the axis).
    pub elevation_rad: f64,
}

/// The on-board link antenna's field of view (section 4.1.5 condition 3, figure 4-7; module
/// docs for the frame and the assumed defaults).
#[derive(Debug, Clone, PartialEq)]
pub struct LinkAntennaMask {
    /// Lowest usable elevation (rad); default -10 deg (figure 4-7 caption).
    pub elevation_limit_rad: f64,
    /// Sectors blocked by the satellite structure.
    pub blocked: Vec<BlockedSector>,
}

impl Default for LinkAntennaMask {
    /// Elevation limit -10 deg and the one sector [`BlockedSector::vsop2_assumed`].
    fn default() -> Self {
        Self {
            elevation_limit_rad: LINK_ANTENNA_ELEVATION_LIMIT_DEG * DEG,
            blocked: vec![BlockedSector::vsop2_assumed()],
        }
    }
}

impl LinkAntennaMask {
    /// Direction `dir_gcrs` (any length) in the link-antenna frame of a satellite pointing at
    /// `pointing_unit_gcrs`.
    #[must_use]
    pub fn direction(pointing_unit_gcrs: &Vector3<f64>, dir_gcrs: &Vector3<f64>) -> LinkDirection {
        let z = -pointing_unit_gcrs.normalize();
        let mut x = Vector3::z() - z * z.z;
        if x.norm() < 1e-9 {
            x = Vector3::x() - z * z.x;
        }
        let x = x.normalize();
        let y = z.cross(&x);
        let d = dir_gcrs.normalize();
        LinkDirection {
            azimuth_rad: d
                .dot(&y)
                .atan2(d.dot(&x))
                .rem_euclid(2.0 * std::f64::consts::PI),
            elevation_rad: d.dot(&z).clamp(-1.0, 1.0).asin(),
        }
    }

    /// True if a target in direction `dir_gcrs` from the satellite is in the field of view:
    /// elevation >= the limit and in no blocked sector.
    #[must_use]
    pub fn is_usable(&self, pointing_unit_gcrs: &Vector3<f64>, dir_gcrs: &Vector3<f64>) -> bool {
        let ld = Self::direction(pointing_unit_gcrs, dir_gcrs);
        ld.elevation_rad >= self.elevation_limit_rad
            && !self
                .blocked
                .iter()
                .any(|s| s.contains(ld.azimuth_rad, ld.elevation_rad))
    }
}

/// The state of one tracking station at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationLink {
    /// Index in [`TrackingNetwork::stations`].
    pub index: usize,
    /// Elevation of the satellite seen from the station (rad).
    pub elevation_rad: f64,
    /// Station at or above its elevation limit.
    pub in_view: bool,
    /// Direction of the station in the link-antenna frame.
    pub link_direction: LinkDirection,
    /// In view and inside the link antenna's field of view.
    pub usable: bool,
}

/// Tracking network plus link antenna: the data-link conditions 2 and 3 of section 4.1.5.
#[derive(Debug, Clone, PartialEq)]
pub struct SpaceLink {
    /// Ground tracking network.
    pub network: TrackingNetwork,
    /// On-board link antenna field of view.
    pub mask: LinkAntennaMask,
}

impl SpaceLink {
    /// The five VSOP tracking stations (5 deg) and the default mask.
    ///
    /// # Errors
    /// As [`TrackingNetwork::vsop`].
    pub fn vsop2_default() -> Result<Self, TrackingError> {
        Ok(Self {
            network: TrackingNetwork::vsop()?,
            mask: LinkAntennaMask::default(),
        })
    }

    /// Per-station state for a satellite at `r_sat_gcrs_m` pointing its radio telescope at
    /// `pointing_unit_gcrs`, with `frame` the Earth orientation at that instant.
    #[must_use]
    pub fn links(
        &self,
        r_sat_gcrs_m: &Vector3<f64>,
        pointing_unit_gcrs: &Vector3<f64>,
        frame: &EarthFrame,
    ) -> Vec<StationLink> {
        self.network
            .stations
            .iter()
            .enumerate()
            .map(|(index, s)| {
                let elevation_rad = s.elevation_rad(r_sat_gcrs_m, frame);
                let in_view = elevation_rad >= s.elevation_limit_rad;
                let to_station = frame.to_gcrs(&s.station.itrf_m) - r_sat_gcrs_m;
                let link_direction = LinkAntennaMask::direction(pointing_unit_gcrs, &to_station);
                let usable = in_view && self.mask.is_usable(pointing_unit_gcrs, &to_station);
                StationLink {
                    index,
                    elevation_rad,
                    in_view,
                    link_direction,
                    usable,
                }
            })
            .collect()
    }

    /// Reason flags of one second: [`Flags::NO_TRACKING_STATION`] if no station is at or
    /// above its elevation limit; [`Flags::LINK_ANTENNA_BLOCKED`] if some are but none is in
    /// the link antenna's field of view; else none.
    #[must_use]
    pub fn flags(
        &self,
        r_sat_gcrs_m: &Vector3<f64>,
        pointing_unit_gcrs: &Vector3<f64>,
        frame: &EarthFrame,
    ) -> Flags {
        let links = self.links(r_sat_gcrs_m, pointing_unit_gcrs, frame);
        if !links.iter().any(|l| l.in_view) {
            Flags::NO_TRACKING_STATION
        } else if !links.iter().any(|l| l.usable) {
            Flags::LINK_ANTENNA_BLOCKED
        } else {
            Flags::NONE
        }
    }
}
