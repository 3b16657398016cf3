//! An orbit from a CCSDS Orbit Ephemeris Message (OEM) in its text (KVN) form, the file
//! GMAT and other mission-design tools write, interpolated to the simulation's 1-s grid.
//!
//! # What is read (CCSDS 502.0-B, "Orbit Data Messages", the OEM chapter)
//! A header (`CCSDS_OEM_VERS`, `CREATION_DATE`, `ORIGINATOR`, comments), then one or more
//! segments, each a metadata block between `META_START` and `META_STOP` (`OBJECT_NAME`,
//! `OBJECT_ID`, `CENTER_NAME`, `REF_FRAME`, `TIME_SYSTEM`, `START_TIME`, `STOP_TIME`, and the
//! optional `REF_FRAME_EPOCH`, `USEABLE_START_TIME`, `USEABLE_STOP_TIME`, `INTERPOLATION`,
//! `INTERPOLATION_DEGREE`) followed by data lines `epoch x y z vx vy vz [ax ay az]` in km and
//! km/s (accelerations, km/s^2, are read and not used), and optionally a covariance block
//! (`COVARIANCE_START` ... `COVARIANCE_STOP`, skipped). `COMMENT` lines and blank lines may
//! appear anywhere. Epochs are `YYYY-MM-DDThh:mm:ss[.s]` or `YYYY-DDDThh:mm:ss[.s]`, with an
//! optional trailing `Z`.
//!
//! # Frames and time systems
//! Only Earth-centred segments (`CENTER_NAME = EARTH`) are accepted. `REF_FRAME` may be
//! `GCRF` or `ICRF` (the GCRS axes: taken as is) or `EME2000` (the mean equator and equinox
//! of J2000, turned into the GCRS by the IAU 2000 frame bias, `r_GCRS = B^T r_EME2000` with
//! `B` from SOFA `bp00`; the bias is 23 mas, 0.7 m at the distance of a low orbit and 37 m at
//! 330,000 km). Any other frame (ITRF, TOD, TEME, ...) is refused by name. `TIME_SYSTEM` may
//! be `UTC`, `TAI`, `TT`, `GPS` or `TDB` (converted by hifitime); any other is refused.
//!
//! # Interpolation
//! Hermite interpolation with the velocities, on the four records nearest the instant (two
//! either side where the segment allows): the degree-7 polynomial through their positions and
//! velocities, whose derivative is the interpolated velocity. The error of a position
//! component is `|f^(8)(xi)| / 8! * prod (t - t_i)^2`, for records `h` apart at most
//! `0.32 h^8 |f^(8)| / 8!` between the two middle records: for a circular orbit of angular
//! rate `w`, `|f^(8)| = r w^8`, 2e-8 m for a 500-km orbit with records 60 s apart; at the
//! perigee of an eccentric orbit the derivatives are larger than this estimate says.
//! Measured (`stations/tests/oem_ephemeris.rs`, an OEM written from a Keplerian orbit with
//! records 60 s apart and 1e-9 km printed): below 1e-5 m in position and 1e-6 m/s in
//! velocity at every second for the VSOP-2 orbit (8e-6 m, near its 1000-km perigee), a
//! RadioAstron-like orbit and a 500-km circular one. So interpolation adds nothing the
//! simulation could see beside the centimetre orbit-determination error of section 4.1.2;
//! a file with records much further apart than the orbit's turning time (minutes near a low
//! perigee) is not checked for and is the user's to avoid. The instant must lie inside one segment
//! (its first to its last record, or the useable span if given); nothing is extrapolated.

use std::path::Path;

use nalgebra::{Matrix3, Vector3};

use crate::orbit::StateVector;
use crate::time::{ObservingEpoch, month_and_day};

/// Records each side of the instant used by the Hermite interpolation (module docs).
const HALF_WINDOW: usize = 2;

/// A problem with an OEM file, by file and line (line 0: the file as a whole).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.describe())]
pub struct OemError {
    /// The file (or the name given to the text).
    pub origin: String,
    /// Line number, from 1; 0 for the file as a whole.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

impl OemError {
    fn describe(&self) -> String {
        if self.line == 0 {
            format!("{}: {}", self.origin, self.message)
        } else {
            format!("{}, line {}: {}", self.origin, self.line, self.message)
        }
    }
}

/// A record's position (m) and velocity (m/s), GCRS axes.
type Record = ([f64; 3], [f64; 3]);

/// One segment: Earth-centred states in the GCRS axes at increasing epochs.
#[derive(Clone, Debug, PartialEq)]
struct Segment {
    /// The line of its `META_START` (for messages).
    line: usize,
    /// Epochs (TAI scale).
    epochs: Vec<hifitime::Epoch>,
    /// Positions (m) and velocities (m/s), GCRS axes.
    states: Vec<Record>,
    /// The span the segment may be used in (the useable span, or first to last record).
    usable: (hifitime::Epoch, hifitime::Epoch),
}

/// A parsed OEM: its segments, states in the GCRS axes.
#[derive(Clone, Debug, PartialEq)]
pub struct Oem {
    origin: String,
    segments: Vec<Segment>,
}

/// The metadata of a segment being read.
#[derive(Default)]
struct Meta {
    center: Option<(String, usize)>,
    frame: Option<(String, usize)>,
    time_system: Option<(String, usize)>,
    useable_start: Option<(String, usize)>,
    useable_stop: Option<(String, usize)>,
}

/// Where the reader is in the file.
#[derive(PartialEq)]
enum Block {
    Header,
    Meta,
    Data,
    Covariance,
}

impl Oem {
    /// Read and parse the file at `path`.
    ///
    /// # Errors
    /// An unreadable file, or any error of [`Self::parse`], naming the file.
    pub fn read(path: &Path) -> Result<Self, OemError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| OemError {
            origin: origin.clone(),
            line: 0,
            message: format!("cannot be read: {e}"),
        })?;
        Self::parse(&text, &origin)
    }

    /// Parse KVN text; `origin` names it in messages.
    ///
    /// # Errors
    /// [`OemError`] naming the line: a missing `CCSDS_OEM_VERS`, an unknown keyword, a centre
    /// other than the Earth, an unsupported frame or time system (by name), a data line that is
    /// not an epoch and six or nine numbers, epochs not increasing, a segment without two
    /// records.
    pub fn parse(text: &str, origin: &str) -> Result<Self, OemError> {
        let err = |line: usize, message: String| OemError {
            origin: origin.to_string(),
            line,
            message,
        };
        let mut segments = Vec::new();
        let mut block = Block::Header;
        let mut version = false;
        let mut meta = Meta::default();
        let mut current: Option<(Segment, Matrix3<f64>, hifitime::TimeScale)> = None;
        for (k, raw) in text.lines().enumerate() {
            let n = k + 1;
            let line = raw.trim();
            if line.is_empty() || line.starts_with("COMMENT") {
                continue;
            }
            match line {
                "META_START" => {
                    if !version {
                        return Err(err(n, "META_START before CCSDS_OEM_VERS".into()));
                    }
                    if let Some(seg) = current.take() {
                        segments.push(finish(seg.0, origin)?);
                    }
                    meta = Meta::default();
                    block = Block::Meta;
                    current = Some((
                        Segment {
                            line: n,
                            epochs: Vec::new(),
                            states: Vec::new(),
                            usable: (hifitime::Epoch::default(), hifitime::Epoch::default()),
                        },
                        Matrix3::identity(),
                        hifitime::TimeScale::UTC,
                    ));
                    continue;
                }
                "META_STOP" if block == Block::Meta => {
                    if let Some(seg) = current.as_mut() {
                        let (rotation, scale) = meta_frame(&meta, n).map_err(|(l, m)| err(l, m))?;
                        seg.1 = rotation;
                        seg.2 = scale;
                        seg.0.usable = useable(&meta, scale).map_err(|(l, m)| err(l, m))?;
                    }
                    block = Block::Data;
                    continue;
                }
                "COVARIANCE_START" if block == Block::Data => {
                    block = Block::Covariance;
                    continue;
                }
                "COVARIANCE_STOP" if block == Block::Covariance => {
                    block = Block::Data;
                    continue;
                }
                _ => {}
            }
            match block {
                Block::Header => {
                    let (key, value) = keyword(line).ok_or_else(|| {
                        err(
                            n,
                            format!("expected `KEYWORD = value` in the header: \"{line}\""),
                        )
                    })?;
                    match key {
                        "CCSDS_OEM_VERS" => version = true,
                        "CREATION_DATE" | "ORIGINATOR" | "MESSAGE_ID" | "CLASSIFICATION" => {}
                        _ => return Err(err(n, format!("unknown header keyword `{key}`"))),
                    }
                    if key == "CCSDS_OEM_VERS" && value.is_empty() {
                        return Err(err(n, "CCSDS_OEM_VERS has no value".into()));
                    }
                }
                Block::Meta => read_meta(&mut meta, line, n).map_err(|m| err(n, m))?,
                Block::Data => {
                    let Some((seg, rotation, scale)) = current.as_mut() else {
                        return Err(err(n, "data before META_START".into()));
                    };
                    let (epoch, state) =
                        data_line(line, *scale, rotation).map_err(|m| err(n, m))?;
                    if seg.epochs.last().is_some_and(|last| *last >= epoch) {
                        return Err(err(n, "epochs must increase within a segment".into()));
                    }
                    seg.epochs.push(epoch);
                    seg.states.push(state);
                }
                Block::Covariance => {}
            }
        }
        if block == Block::Meta || block == Block::Covariance {
            return Err(err(0, "ends inside a META or COVARIANCE block".into()));
        }
        if let Some(seg) = current.take() {
            segments.push(finish(seg.0, origin)?);
        }
        if segments.is_empty() {
            return Err(err(
                0,
                if version {
                    "has no segment (META_START ... META_STOP and data lines)".into()
                } else {
                    "is not an OEM in KVN form (no CCSDS_OEM_VERS line)".into()
                },
            ));
        }
        Ok(Self {
            origin: origin.to_string(),
            segments,
        })
    }

    /// This ephemeris on the time axis of an observation starting at `epoch` and lasting
    /// `duration_s` seconds (samples at 0 .. duration_s - 1).
    ///
    /// # Errors
    /// [`OemError`] (line 0) if a second of the observation lies in no segment's useable
    /// span.
    pub fn plan(&self, epoch: &ObservingEpoch, duration_s: u32) -> Result<PlannedOem, OemError> {
        let start = epoch.instant(0.0);
        let segments: Vec<PlannedSegment> = self
            .segments
            .iter()
            .map(|s| PlannedSegment {
                t_s: s.epochs.iter().map(|e| (*e - start).to_seconds()).collect(),
                states: s.states.clone(),
                usable_s: (
                    (s.usable.0 - start).to_seconds(),
                    (s.usable.1 - start).to_seconds(),
                ),
            })
            .collect();
        let planned = PlannedOem {
            origin: self.origin.clone(),
            segments,
        };
        // Each second must be inside some segment; the segments are few, the check is per
        // gap rather than per second.
        let mut t = 0.0;
        let end = f64::from(duration_s.saturating_sub(1));
        while t <= end {
            let Some(seg) = planned.segment_at(t) else {
                return Err(OemError {
                    origin: self.origin.clone(),
                    line: 0,
                    message: format!(
                        "covers no segment at {} ({t} s after the observation start); the observation needs states from {} to {}",
                        epoch.instant(t),
                        epoch.instant(0.0),
                        epoch.instant(end),
                    ),
                });
            };
            t = (seg.usable_s.1.floor() + 1.0).max(t + 1.0);
        }
        Ok(planned)
    }
}

/// The segment done: at least two records, its useable span within them.
fn finish(mut seg: Segment, origin: &str) -> Result<Segment, OemError> {
    let err = |message: String| OemError {
        origin: origin.to_string(),
        line: seg.line,
        message,
    };
    let (Some(first), Some(last)) = (seg.epochs.first().copied(), seg.epochs.last().copied())
    else {
        return Err(err("the segment starting here has no data lines".into()));
    };
    if seg.epochs.len() < 2 {
        return Err(err(
            "the segment starting here has one record; interpolation needs two or more".into(),
        ));
    }
    let default = hifitime::Epoch::default();
    let start = if seg.usable.0 == default {
        first
    } else {
        seg.usable.0
    };
    let stop = if seg.usable.1 == default {
        last
    } else {
        seg.usable.1
    };
    if start < first || stop > last || start >= stop {
        return Err(err(format!(
            "the useable span {start} to {stop} is not within the records ({first} to {last})"
        )));
    }
    seg.usable = (start, stop);
    Ok(seg)
}

/// `KEY = value`, both trimmed.
fn keyword(line: &str) -> Option<(&str, &str)> {
    let (k, v) = line.split_once('=')?;
    Some((k.trim(), v.trim()))
}

/// One metadata line into `meta`.
fn read_meta(meta: &mut Meta, line: &str, n: usize) -> Result<(), String> {
    let (key, value) =
        keyword(line).ok_or_else(|| format!("expected `KEYWORD = value` in META: \"{line}\""))?;
    let v = value.to_string();
    match key {
        "CENTER_NAME" => meta.center = Some((v, n)),
        "REF_FRAME" => meta.frame = Some((v, n)),
        "TIME_SYSTEM" => meta.time_system = Some((v, n)),
        "USEABLE_START_TIME" => meta.useable_start = Some((v, n)),
        "USEABLE_STOP_TIME" => meta.useable_stop = Some((v, n)),
        "OBJECT_NAME"
        | "OBJECT_ID"
        | "REF_FRAME_EPOCH"
        | "START_TIME"
        | "STOP_TIME"
        | "INTERPOLATION"
        | "INTERPOLATION_DEGREE" => {}
        _ => return Err(format!("unknown META keyword `{key}`")),
    }
    Ok(())
}

/// The rotation to the GCRS and the time scale of a segment's metadata, closed at line
/// `stop`; an error names the line of the offending keyword (`stop` for a missing one).
fn meta_frame(
    meta: &Meta,
    stop: usize,
) -> Result<(Matrix3<f64>, hifitime::TimeScale), (usize, String)> {
    let missing = |key: &str| (stop, format!("META has no {key}"));
    let (center, n) = meta.center.as_ref().ok_or_else(|| missing("CENTER_NAME"))?;
    if !center.eq_ignore_ascii_case("EARTH") {
        return Err((
            *n,
            format!("CENTER_NAME = {center}: only Earth-centred ephemerides (EARTH) are supported"),
        ));
    }
    let (frame, n) = meta.frame.as_ref().ok_or_else(|| missing("REF_FRAME"))?;
    let rotation = match frame.to_ascii_uppercase().as_str() {
        "GCRF" | "ICRF" => Matrix3::identity(),
        "EME2000" => {
            // bp00's frame bias does not depend on the date.
            let (rb, _, _) = sofars::pnp::bp00(2_451_545.0, 0.0);
            Matrix3::from_fn(|i, j| rb[i][j]).transpose()
        }
        _ => {
            return Err((
                *n,
                format!("REF_FRAME = {frame} is not supported (supported: EME2000, GCRF, ICRF)"),
            ));
        }
    };
    let (system, n) = meta
        .time_system
        .as_ref()
        .ok_or_else(|| missing("TIME_SYSTEM"))?;
    let scale = match system.to_ascii_uppercase().as_str() {
        "UTC" => hifitime::TimeScale::UTC,
        "TAI" => hifitime::TimeScale::TAI,
        "TT" => hifitime::TimeScale::TT,
        "GPS" => hifitime::TimeScale::GPST,
        "TDB" => hifitime::TimeScale::TDB,
        _ => {
            return Err((
                *n,
                format!(
                    "TIME_SYSTEM = {system} is not supported (supported: UTC, TAI, TT, GPS, TDB)"
                ),
            ));
        }
    };
    Ok((rotation, scale))
}

/// The useable span of a segment's metadata (defaults: unset, filled in by [`finish`]).
fn useable(
    meta: &Meta,
    scale: hifitime::TimeScale,
) -> Result<(hifitime::Epoch, hifitime::Epoch), (usize, String)> {
    let read = |v: &Option<(String, usize)>| -> Result<hifitime::Epoch, (usize, String)> {
        match v {
            Some((text, n)) => parse_epoch(text, scale).map_err(|m| (*n, m)),
            None => Ok(hifitime::Epoch::default()),
        }
    };
    Ok((read(&meta.useable_start)?, read(&meta.useable_stop)?))
}

/// One data line: the epoch and the state in the GCRS axes (m, m/s).
fn data_line(
    line: &str,
    scale: hifitime::TimeScale,
    rotation: &Matrix3<f64>,
) -> Result<(hifitime::Epoch, Record), String> {
    let fields: Vec<&str> = line.split_whitespace().collect();
    if fields.len() != 7 && fields.len() != 10 {
        return Err(format!(
            "a data line is an epoch and six numbers (x y z km, vx vy vz km/s), optionally three accelerations; found {} fields",
            fields.len()
        ));
    }
    let epoch = parse_epoch(fields[0], scale)?;
    let mut numbers = [0.0; 6];
    for (k, text) in fields[1..7].iter().enumerate() {
        numbers[k] = text
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("\"{text}\" is not a number"))?;
    }
    for text in &fields[7..] {
        text.parse::<f64>()
            .map_err(|_| format!("\"{text}\" is not a number"))?;
    }
    let r = rotation * Vector3::new(numbers[0], numbers[1], numbers[2]) * 1e3;
    let v = rotation * Vector3::new(numbers[3], numbers[4], numbers[5]) * 1e3;
    Ok((epoch, ([r.x, r.y, r.z], [v.x, v.y, v.z])))
}

/// An OEM epoch, `YYYY-MM-DDThh:mm:ss[.s][Z]` or `YYYY-DDDThh:mm:ss[.s][Z]`, in `scale`.
fn parse_epoch(text: &str, scale: hifitime::TimeScale) -> Result<hifitime::Epoch, String> {
    let bad =
        || format!("\"{text}\" is not an epoch (YYYY-MM-DDThh:mm:ss[.s] or YYYY-DDDThh:mm:ss[.s])");
    let t = text.strip_suffix('Z').unwrap_or(text);
    let (date, time) = t.split_once('T').ok_or_else(bad)?;
    let parts: Vec<&str> = date.split('-').collect();
    let number = |s: &str| s.parse::<u32>().map_err(|_| bad());
    let year: i32 = parts.first().ok_or_else(bad)?.parse().map_err(|_| bad())?;
    let (month, day) = match parts.as_slice() {
        [_, m, d] if m.len() == 2 && d.len() == 2 => (number(m)?, number(d)?),
        [_, doy] if doy.len() == 3 => {
            let (m, d) = month_and_day(year, number(doy)?).ok_or_else(bad)?;
            (u32::from(m), u32::from(d))
        }
        _ => return Err(bad()),
    };
    let clock: Vec<&str> = time.split(':').collect();
    let [h, mi, s] = clock.as_slice() else {
        return Err(bad());
    };
    let (h, mi) = (number(h)?, number(mi)?);
    let seconds: f64 = s.parse().map_err(|_| bad())?;
    if !(1..=12).contains(&month)
        || !(1..=31).contains(&day)
        || h > 23
        || mi > 59
        || !(0.0..61.0).contains(&seconds)
    {
        return Err(bad());
    }
    let whole = seconds.floor();
    let nanos = ((seconds - whole) * 1e9).round() as u32;
    hifitime::Epoch::maybe_from_gregorian(
        year,
        month as u8,
        day as u8,
        h as u8,
        mi as u8,
        whole as u8,
        nanos.min(999_999_999),
        scale,
    )
    .map_err(|_| bad())
}

/// A segment on the observation's time axis.
#[derive(Clone, Debug, PartialEq)]
struct PlannedSegment {
    /// Record times, s after the observation start.
    t_s: Vec<f64>,
    states: Vec<Record>,
    usable_s: (f64, f64),
}

/// An OEM on an observation's time axis: [`PlannedOem::state`] at any second it covers.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedOem {
    origin: String,
    segments: Vec<PlannedSegment>,
}

impl PlannedOem {
    fn segment_at(&self, t_s: f64) -> Option<&PlannedSegment> {
        self.segments
            .iter()
            .find(|s| (s.usable_s.0..=s.usable_s.1).contains(&t_s))
    }

    /// The interpolated GCRS position and velocity at `t_s` s after the observation start
    /// (module docs: Hermite on the four nearest records).
    ///
    /// # Errors
    /// [`OemError`] if no segment covers `t_s`.
    pub fn state(&self, t_s: f64) -> Result<StateVector, OemError> {
        let seg = self.segment_at(t_s).ok_or_else(|| OemError {
            origin: self.origin.clone(),
            line: 0,
            message: format!("covers no segment at {t_s} s after the observation start"),
        })?;
        let n = seg.t_s.len();
        let k = seg.t_s.partition_point(|&x| x <= t_s).saturating_sub(1);
        let width = (2 * HALF_WINDOW).min(n);
        let first = k.saturating_sub(HALF_WINDOW - 1).min(n - width);
        let window = first..first + width;
        let times = &seg.t_s[window.clone()];
        let mut position = [0.0; 3];
        let mut velocity = [0.0; 3];
        for c in 0..3 {
            let values: Vec<(f64, f64)> = seg.states[window.clone()]
                .iter()
                .map(|(r, v)| (r[c], v[c]))
                .collect();
            (position[c], velocity[c]) = hermite(times, &values, t_s);
        }
        Ok(StateVector {
            position_m: Vector3::from(position),
            velocity_m_per_s: Vector3::from(velocity),
        })
    }
}

/// The Hermite interpolating polynomial through `(times[i], values[i].0)` with slopes
/// `values[i].1`, and its derivative, at `t` (Newton divided differences on doubled nodes,
/// Burden & Faires, *Numerical Analysis*, algorithm 3.3). Times are taken relative to the
/// first node.
fn hermite(times: &[f64], values: &[(f64, f64)], t: f64) -> (f64, f64) {
    let m = 2 * times.len();
    let t0 = times[0];
    let z: Vec<f64> = (0..m).map(|i| times[i / 2] - t0).collect();
    // q[i] holds the current column of divided differences; coefficients are kept as found.
    let mut q: Vec<f64> = (0..m).map(|i| values[i / 2].0).collect();
    let mut coefficients = vec![q[0]];
    for j in 1..m {
        let mut next = vec![0.0; m];
        for i in j..m {
            next[i] = if j == 1 && i % 2 == 1 {
                values[i / 2].1
            } else {
                (q[i] - q[i - 1]) / (z[i] - z[i - j])
            };
        }
        coefficients.push(next[j]);
        q = next;
    }
    // Horner from the highest term, carrying the derivative.
    let x = t - t0;
    let (mut p, mut dp) = (coefficients[m - 1], 0.0);
    for i in (0..m - 1).rev() {
        dp = dp * (x - z[i]) + p;
        p = p * (x - z[i]) + coefficients[i];
    }
    (p, dp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_reproduces_a_polynomial_of_degree_seven_exactly() {
        // Four nodes with values and slopes fix a degree-7 polynomial: one of that degree is
        // reproduced, value and derivative.
        let f = |x: f64| 3.0 - 2.0 * x + 0.5 * x.powi(3) - 0.01 * x.powi(7);
        let df = |x: f64| -2.0 + 1.5 * x * x - 0.07 * x.powi(6);
        let times = [-1.0, 0.5, 1.0, 2.5];
        let values: Vec<(f64, f64)> = times.iter().map(|&x| (f(x), df(x))).collect();
        for x in [-0.7, 0.0, 0.75, 1.9] {
            let (p, dp) = hermite(&times, &values, x);
            assert!((p - f(x)).abs() < 1e-12, "{x}: {p} vs {}", f(x));
            assert!((dp - df(x)).abs() < 1e-11, "{x}: {dp} vs {}", df(x));
        }
    }

    #[test]
    fn both_epoch_forms_name_the_same_instant() {
        let scale = hifitime::TimeScale::UTC;
        let a = parse_epoch("2007-02-01T23:00:00.5", scale).unwrap();
        let b = parse_epoch("2007-032T23:00:00.500Z", scale).unwrap();
        assert_eq!(a, b);
        assert!(parse_epoch("2007-13-01T00:00:00", scale).is_err());
        assert!(parse_epoch("yesterday", scale).is_err());
    }
}
