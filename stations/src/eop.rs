//! Earth orientation parameters from the IERS EOP 20 C04 series, continued by IERS
//! Bulletin A.
//!
//! The tables (`stations/data/iers/eopc04.1990-now`, daily at 0h UTC, 1990-01-01 to
//! 2026-10-30, and `finals2000A.2026-10-31-on`, Bulletin A from 2026-10-31: measured to
//! 2026-11-26, predicted to 2027-12-03; provenance in `stations/data/README.md`) are
//! embedded in the binary with `include_str!`, so nothing is read at run time. Measured
//! values are used where they exist (C04, then Bulletin A's), predictions after, and past
//! the predictions the last predicted values are held ([`EopSource`] says which, per
//! date). Leap seconds come from hifitime's table: past its last entry (2017-01-01) no new
//! leap second is assumed. Values are interpolated linearly in UTC MJD between the two
//! neighbouring daily rows. Across a leap second UT1-UTC jumps by +1 s: the interpolation removes
//! the integer jump from the later row, so within the day before the leap second UT1-UTC keeps
//! decreasing smoothly, and the new value applies from 0h UTC of the following day (IERS
//! Conventions 2010, §5.5.3 interpolates UT1-TAI for the same reason).
//!
//! [`EopOffsets`] are additive errors (celestial pole dX/dY, polar motion x/y, UT1) applied on top
//! of the table, used for the "EOP errors" of table 4-1 of Asaki et al. (2007).

use std::sync::OnceLock;

/// Radians per arcsecond.
pub const RAD_PER_ARCSEC: f64 = std::f64::consts::PI / (180.0 * 3600.0);

/// The embedded C04 text (columns per `stations/data/iers/ReadMe.eopc04`).
const EOPC04_TEXT: &str = include_str!("../data/iers/eopc04.1990-now");
const FINALS_TEXT: &str = include_str!("../data/iers/finals2000A.2026-10-31-on");

/// Which series an Earth-orientation value comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum EopSource {
    /// The IERS EOP 20 C04 series (final values).
    C04,
    /// IERS Rapid Service (Bulletin A, `finals2000A`) values flagged measured (`I`).
    BulletinA,
    /// Bulletin A predictions (flag `P`).
    Prediction,
    /// Past the last prediction: the last predicted values held (the simulated EOP errors of
    /// table 4-1 are then perturbations about these held values).
    Held,
}

impl EopSource {
    /// A short description for the run header and the summary.
    #[must_use]
    pub fn describe(self) -> &'static str {
        match self {
            EopSource::C04 => "IERS EOP 20 C04",
            EopSource::BulletinA => "IERS Bulletin A (finals2000A, measured)",
            EopSource::Prediction => "IERS Bulletin A predictions (finals2000A)",
            EopSource::Held => "the last Bulletin A prediction, held",
        }
    }
}

/// Errors of the EOP reader and interpolator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EopError {
    /// The requested MJD lies outside the table.
    #[error("MJD {mjd} is outside the EOP table, which covers MJD {first_mjd} to {last_mjd}")]
    OutOfRange {
        /// Requested UTC MJD.
        mjd: f64,
        /// First MJD of the table.
        first_mjd: f64,
        /// Last MJD of the table.
        last_mjd: f64,
    },
    /// A data line could not be parsed.
    #[error("EOP C04 line {line}: cannot parse column `{column}` from {text:?}")]
    Parse {
        /// 1-based line number in the text.
        line: usize,
        /// Column name as in `ReadMe.eopc04`.
        column: &'static str,
        /// The offending field.
        text: String,
    },
    /// The rows are not consecutive days.
    #[error(
        "EOP C04 line {line}: MJD {mjd} does not follow the previous MJD {previous_mjd} by one day"
    )]
    NotDaily {
        /// 1-based line number.
        line: usize,
        /// MJD on this line.
        mjd: f64,
        /// MJD on the previous data line.
        previous_mjd: f64,
    },
    /// The text held fewer than two data rows.
    #[error("EOP C04 text holds {rows} data rows; at least 2 are needed")]
    TooFewRows {
        /// Number of data rows found.
        rows: usize,
    },
}

/// One daily row of the C04 series, in the file's units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EopRow {
    /// UTC MJD of the row (0h UTC).
    pub mjd: f64,
    /// Polar motion x_p (arcsec).
    pub x_arcsec: f64,
    /// Polar motion y_p (arcsec).
    pub y_arcsec: f64,
    /// UT1-UTC (s).
    pub ut1_utc_s: f64,
    /// Celestial pole offset dX with respect to IAU 2006/2000A (arcsec).
    pub dx_arcsec: f64,
    /// Celestial pole offset dY with respect to IAU 2006/2000A (arcsec).
    pub dy_arcsec: f64,
    /// The series the row comes from.
    pub source: EopSource,
}

/// Interpolated Earth orientation at one instant, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EopValues {
    /// Polar motion x_p (rad).
    pub xp_rad: f64,
    /// Polar motion y_p (rad).
    pub yp_rad: f64,
    /// UT1-UTC (s).
    pub ut1_utc_s: f64,
    /// Celestial pole offset dX (rad), added to the IAU 2006/2000A CIP X.
    pub dx_rad: f64,
    /// Celestial pole offset dY (rad), added to the IAU 2006/2000A CIP Y.
    pub dy_rad: f64,
}

/// Additive EOP errors, applied on top of the interpolated table (all zero by default).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct EopOffsets {
    /// Added to the celestial pole offset dX (rad).
    pub dx_rad: f64,
    /// Added to the celestial pole offset dY (rad).
    pub dy_rad: f64,
    /// Added to polar motion x_p (rad).
    pub xp_rad: f64,
    /// Added to polar motion y_p (rad).
    pub yp_rad: f64,
    /// Added to UT1-UTC (s).
    pub ut1_s: f64,
}

impl EopValues {
    /// These values with `offsets` added component by component.
    #[must_use]
    pub fn with_offsets(self, offsets: &EopOffsets) -> Self {
        Self {
            xp_rad: self.xp_rad + offsets.xp_rad,
            yp_rad: self.yp_rad + offsets.yp_rad,
            ut1_utc_s: self.ut1_utc_s + offsets.ut1_s,
            dx_rad: self.dx_rad + offsets.dx_rad,
            dy_rad: self.dy_rad + offsets.dy_rad,
        }
    }
}

/// A parsed daily EOP table.
#[derive(Debug, Clone, PartialEq)]
pub struct EopTable {
    rows: Vec<EopRow>,
}

fn field(
    line_text: &str,
    line: usize,
    range: std::ops::Range<usize>,
    column: &'static str,
) -> Result<f64, EopError> {
    let text = line_text.get(range).unwrap_or("");
    text.trim().parse::<f64>().map_err(|_| EopError::Parse {
        line,
        column,
        text: text.to_string(),
    })
}

impl EopTable {
    /// The embedded Earth-orientation series, parsed once: IERS EOP 20 C04 from 1990-01-01 to
    /// 2026-10-30, then IERS Bulletin A (`finals2000A`) measured values to 2026-11-26 and its
    /// predictions to 2027-12-03; past those [`EopTable::at`] holds the last prediction.
    ///
    /// # Errors
    /// Only if the embedded text is corrupt (a parse error naming the line).
    pub fn embedded() -> Result<&'static EopTable, EopError> {
        static TABLE: OnceLock<Result<EopTable, EopError>> = OnceLock::new();
        TABLE
            .get_or_init(|| EopTable::parse_c04(EOPC04_TEXT)?.with_finals(FINALS_TEXT))
            .as_ref()
            .map_err(Clone::clone)
    }

    /// This table continued by the rows of an IERS `finals2000A` text (Bulletin A, format in
    /// `stations/data/iers/ReadMe.finals2000A`) that follow its last day: polar motion and
    /// UT1-UTC as given, each row tagged measured or predicted by its polar-motion flag; dX
    /// and dY (milliarcseconds there) held at their last value where the file gives none (its
    /// nutation predictions end months before the others). Rows must be consecutive days.
    ///
    /// # Errors
    /// [`EopError::Parse`] naming the line and column, [`EopError::NotDaily`] for a gap.
    pub fn with_finals(mut self, text: &str) -> Result<EopTable, EopError> {
        for (index, l) in text.lines().enumerate() {
            let line = index + 1;
            let mjd = field(l, line, 7..15, "MJD")?;
            let Some(previous) = self.rows.last().copied() else {
                return Err(EopError::TooFewRows { rows: 0 });
            };
            if mjd <= previous.mjd || l.get(16..17).unwrap_or(" ") == " " {
                continue;
            }
            if (mjd - previous.mjd - 1.0).abs() > 1e-9 {
                return Err(EopError::NotDaily {
                    line,
                    mjd,
                    previous_mjd: previous.mjd,
                });
            }
            let nutation = l.get(95..96).unwrap_or(" ") != " ";
            let mas = |range, column| field(l, line, range, column).map(|v| v * 1e-3);
            self.rows.push(EopRow {
                mjd,
                x_arcsec: field(l, line, 18..27, "PM_x_A")?,
                y_arcsec: field(l, line, 37..46, "PM_y_A")?,
                ut1_utc_s: field(l, line, 58..68, "UT1_UTC_A")?,
                dx_arcsec: if nutation {
                    mas(97..106, "dX_2000A_A")?
                } else {
                    previous.dx_arcsec
                },
                dy_arcsec: if nutation {
                    mas(116..125, "dY_2000A_A")?
                } else {
                    previous.dy_arcsec
                },
                source: if l.get(16..17) == Some("P") {
                    EopSource::Prediction
                } else {
                    EopSource::BulletinA
                },
            });
        }
        Ok(self)
    }

    /// The series that the values over `[mjd_start, mjd_end]` (UTC) come from, in order,
    /// each once: the source of every row the interpolation uses, and [`EopSource::Held`]
    /// past the last row.
    #[must_use]
    pub fn sources_between(&self, mjd_start: f64, mjd_end: f64) -> Vec<EopSource> {
        let (first, last) = self.mjd_range();
        let mut out: Vec<EopSource> = self
            .rows
            .iter()
            .filter(|r| r.mjd > mjd_start - 1.0 && r.mjd < mjd_end + 1.0 && r.mjd >= first)
            .map(|r| r.source)
            .collect();
        if mjd_end > last {
            out.push(EopSource::Held);
        }
        out.dedup();
        out
    }

    pub fn parse_c04(text: &str) -> Result<EopTable, EopError> {
        let mut rows: Vec<EopRow> = Vec::new();
        for (index, l) in text.lines().enumerate() {
            let line = index + 1;
            if l.trim().is_empty() || l.starts_with('#') {
                continue;
            }
            let row = EopRow {
                mjd: field(l, line, 16..26, "MJD")?,
                x_arcsec: field(l, line, 26..38, "PM_x")?,
                y_arcsec: field(l, line, 38..50, "PM_y")?,
                ut1_utc_s: field(l, line, 50..62, "UT1_UTC")?,
                dx_arcsec: field(l, line, 62..74, "dX_2000A")?,
                dy_arcsec: field(l, line, 74..86, "dY_2000A")?,
                source: EopSource::C04,
            };
            if let Some(previous) = rows.last()
                && (row.mjd - previous.mjd - 1.0).abs() > 1e-9
            {
                return Err(EopError::NotDaily {
                    line,
                    mjd: row.mjd,
                    previous_mjd: previous.mjd,
                });
            }
            rows.push(row);
        }
        if rows.len() < 2 {
            return Err(EopError::TooFewRows { rows: rows.len() });
        }
        Ok(EopTable { rows })
    }

    /// The daily rows.
    #[must_use]
    pub fn rows(&self) -> &[EopRow] {
        &self.rows
    }

    /// First and last MJD of the table.
    #[must_use]
    pub fn mjd_range(&self) -> (f64, f64) {
        (self.rows[0].mjd, self.rows[self.rows.len() - 1].mjd)
    }

    /// Linear interpolation of all parameters at UTC MJD `mjd_utc` (leap-second jumps in
    /// UT1-UTC handled as described in the module docs).
    ///
    /// Past the last row the last row's values are held (the documented fallback beyond
    /// the predictions: no model of polar motion or UT1 is extrapolated).
    ///
    /// # Errors
    /// [`EopError::OutOfRange`] if `mjd_utc` is before the table (or NaN).
    pub fn at(&self, mjd_utc: f64) -> Result<EopValues, EopError> {
        let (first_mjd, last_mjd) = self.mjd_range();
        if mjd_utc > last_mjd {
            let a = &self.rows[self.rows.len() - 1];
            return Ok(EopValues {
                xp_rad: a.x_arcsec * RAD_PER_ARCSEC,
                yp_rad: a.y_arcsec * RAD_PER_ARCSEC,
                ut1_utc_s: a.ut1_utc_s,
                dx_rad: a.dx_arcsec * RAD_PER_ARCSEC,
                dy_rad: a.dy_arcsec * RAD_PER_ARCSEC,
            });
        }
        if !(mjd_utc >= first_mjd && mjd_utc <= last_mjd) {
            return Err(EopError::OutOfRange {
                mjd: mjd_utc,
                first_mjd,
                last_mjd,
            });
        }
        // Rows are consecutive days, so the index follows from the MJD.
        let i = (((mjd_utc - first_mjd).floor()) as usize).min(self.rows.len() - 2);
        let (a, b) = (&self.rows[i], &self.rows[i + 1]);
        let f = mjd_utc - a.mjd;
        let lerp = |va: f64, vb: f64| va + (vb - va) * f;
        // A leap second makes UT1-UTC jump by an integer number of seconds between rows.
        let jump = if f < 1.0 {
            (b.ut1_utc_s - a.ut1_utc_s).round()
        } else {
            0.0
        };
        Ok(EopValues {
            xp_rad: lerp(a.x_arcsec, b.x_arcsec) * RAD_PER_ARCSEC,
            yp_rad: lerp(a.y_arcsec, b.y_arcsec) * RAD_PER_ARCSEC,
            ut1_utc_s: lerp(a.ut1_utc_s, b.ut1_utc_s - jump),
            dx_rad: lerp(a.dx_arcsec, b.dx_arcsec) * RAD_PER_ARCSEC,
            dy_rad: lerp(a.dy_arcsec, b.dy_arcsec) * RAD_PER_ARCSEC,
        })
    }
}
