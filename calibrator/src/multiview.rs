//! MultiView: the phase screen solved in two dimensions from three or more calibrators around
//! the target (Rioja et al. 2017, AJ 153, 105; Rioja & Dodson 2020, A&ARv 28, 6), the
//! technique that followed bigradient phase referencing ([`crate::bigradient`], section 5.1).
//!
//! Input: per series (an antenna's phases against the reference antenna in the "antenna"
//! solution, a baseline's in the "baseline" solution) the scan-averaged phase of every
//! calibrator scan, [`ScanPhase`], wrapped to (-pi, pi]; and the times at which the target
//! needs a correction. Calibrator k lies at the offset `x_k = (l_k, m_k)` (east, north, rad)
//! from the target. Output per target time: the plane
//!
//! ```text
//! phi(x, t) = a(t) + g_east(t) l + g_north(t) m,     fitted by least squares to phi_k(t)
//! ```
//!
//! and its value at the target, `a(t) = sum_k w_k phi_k(t)`, with the weights `w` of the
//! first row of `(A^T A)^-1 A^T`, `A` the rows `(1, l_k, m_k)`: `sum w_k = 1`,
//! `sum w_k x_k = 0` ([`PlaneWeights`]). A phase linear across the field is removed exactly;
//! with three calibrators the plane passes through them and `w` are the target's barycentric
//! coordinates in their triangle. The same weights move the image by `sum w_k e_k` for
//! calibrator position errors `e_k` ([`PlaneWeights::image_shift_rad`]): the astrometric
//! offset is measured against what the fitted plane predicts, not against zero.
//!
//! `phi_k(t)` is calibrator k's connected phase interpolated linearly in time between its
//! scans on both sides of t. The fit needs the phases free of 2-pi ambiguities, connected in
//! time and across calibrators, as the MultiView papers describe (Rioja et al. 2017,
//! section 3):
//!
//! - **in time**: each scan is connected to its calibrator's track, the multiple of 2 pi
//!   chosen that brings it nearest to the phase predicted by the track's last two scans
//!   (linear extrapolation; the last one alone at the start of a track);
//! - **across calibrators**: a new track takes the multiple of 2 pi that brings it nearest
//!   to the last fitted plane at its position (or, before any plane, to the mean of the
//!   other tracks' latest phases): the phase differences across the field are taken to be
//!   below pi, which is what lets the plane be fitted at all.
//!
//! A track ends when a scan departs from its prediction by more than `max_jump_rad` (its
//! ambiguity cannot be told) or comes more than `max_gap_s` after the last one (the phase
//! may have turned unseen), and a new track begins with that scan. A calibrator without a
//! track on both sides of a target time is left out of that time's fit; with fewer than
//! three left, or the rest on a line, the target time is not corrected and the result says
//! why ([`Unconnected`]), each missing calibrator with its reason, as the flags do.
//!
//! Ordinary phase referencing to the nearest calibrator on the same tracks is given beside
//! each solution ([`TargetSolution::nearest_rad`]): eq 4-5 with the 2-pi adjustment, which
//! leaves the separation term `g . x_nearest` that MultiView removes.

use std::f64::consts::{PI, TAU};
use std::fmt;

use nalgebra::{Matrix3, Vector3};

use crate::wrap;

/// One calibrator scan's phase in one series.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScanPhase {
    /// Calibrator index (0-based, the order of [`MultiViewConfig::offsets_rad`]).
    pub calibrator: usize,
    /// Mean time of the scan's data, s.
    pub t_centre_s: f64,
    /// Its vector-averaged phase, rad (any value; taken modulo 2 pi).
    pub phase_rad: f64,
}

/// What the MultiView fit needs.
#[derive(Clone, Debug, PartialEq)]
pub struct MultiViewConfig {
    /// Each calibrator's offset from the target (east, north), rad: at least three, not all
    /// on a line.
    pub offsets_rad: Vec<(f64, f64)>,
    /// The longest time between two scans of one calibrator that are still connected, s.
    pub max_gap_s: f64,
    /// The largest departure of a scan from its track's prediction that is still connected,
    /// rad (in (0, pi)).
    pub max_jump_rad: f64,
}

/// Why a calibrator is missing from a target time's fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Missing {
    /// It has no scan before or no scan after the time.
    NotBracketed,
    /// Its track broke between the scans around the time: the next scan came `gap_s` after
    /// the last.
    Gap {
        /// Seconds between the two scans.
        gap_s: f64,
    },
    /// Its track broke between the scans around the time: the next scan departed `jump_rad`
    /// from the prediction, too far to tell its ambiguity.
    Jump {
        /// The departure, rad.
        jump_rad: f64,
    },
}

/// Why a target time could not be corrected.
#[derive(Clone, Debug, PartialEq)]
pub enum Unconnected {
    /// Fewer than three calibrators connected around the time; each missing one with why.
    TooFewCalibrators {
        /// (calibrator, reason) of every missing one.
        missing: Vec<(usize, Missing)>,
    },
    /// The connected calibrators lie on a line: the plane is not determined.
    Collinear,
}

impl fmt::Display for Missing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Missing::NotBracketed => write!(f, "no scans on both sides"),
            Missing::Gap { gap_s } => write!(f, "not connected: {gap_s:.0} s between scans"),
            Missing::Jump { jump_rad } => write!(
                f,
                "not connected: {jump_rad:.2} rad from the predicted phase (2-pi ambiguity)"
            ),
        }
    }
}

impl fmt::Display for Unconnected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Unconnected::TooFewCalibrators { missing } => {
                write!(f, "fewer than three connected calibrators")?;
                for (k, why) in missing {
                    write!(f, "; c{}: {why}", k + 1)?;
                }
                Ok(())
            }
            Unconnected::Collinear => write!(f, "the connected calibrators lie on a line"),
        }
    }
}

/// The least-squares plane's weights for a set of calibrator offsets: row `r` of
/// `(A^T A)^-1 A^T` gives coefficient r (value at the target, east and north gradients) as a
/// weighted sum of the calibrator phases.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneWeights {
    /// Weights of the value at the target (sum 1, first moment 0).
    pub at_target: Vec<f64>,
    /// Weights of the east gradient, per rad of offset.
    pub east: Vec<f64>,
    /// Weights of the north gradient, per rad of offset.
    pub north: Vec<f64>,
}

impl PlaneWeights {
    /// The weights for these offsets (east, north), rad, or `None` for fewer than three or
    /// offsets on a line (the normal matrix singular to 1e-9 of its scale).
    pub fn new(offsets_rad: &[(f64, f64)]) -> Option<Self> {
        if offsets_rad.len() < 3 {
            return None;
        }
        // In units of the largest offset, so that the singularity test has a scale.
        let scale = offsets_rad
            .iter()
            .map(|&(l, m)| l.hypot(m))
            .fold(0.0, f64::max);
        if !(scale > 0.0 && scale.is_finite()) {
            return None;
        }
        let rows: Vec<Vector3<f64>> = offsets_rad
            .iter()
            .map(|&(l, m)| Vector3::new(1.0, l / scale, m / scale))
            .collect();
        let normal: Matrix3<f64> = rows.iter().map(|r| r * r.transpose()).sum();
        if normal.determinant().abs() < 1e-9 * normal.norm().powi(3) {
            return None;
        }
        let inverse = normal.try_inverse()?;
        let w: Vec<Vector3<f64>> = rows.iter().map(|r| inverse * r).collect();
        Some(PlaneWeights {
            at_target: w.iter().map(|v| v[0]).collect(),
            east: w.iter().map(|v| v[1] / scale).collect(),
            north: w.iter().map(|v| v[2] / scale).collect(),
        })
    }

    /// Where calibrator position errors `e_k` (east, north, rad) move the target's image:
    /// `sum w_k e_k`, what the plane makes of them at the target.
    pub fn image_shift_rad(&self, errors_rad: &[(f64, f64)]) -> (f64, f64) {
        self.at_target
            .iter()
            .zip(errors_rad)
            .fold((0.0, 0.0), |(e, n), (w, err)| {
                (e + w * err.0, n + w * err.1)
            })
    }
}

/// The plane fitted at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Its value at the target, rad: the MultiView correction.
    pub phase_rad: f64,
    /// The east gradient, rad of phase per rad of sky offset.
    pub gradient_east: f64,
    /// The north gradient, rad of phase per rad of sky offset.
    pub gradient_north: f64,
    /// How many calibrators the fit used.
    pub calibrators: usize,
}

/// The solution at one target time.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetSolution {
    /// The time, s.
    pub t_s: f64,
    /// The MultiView plane, or why there is none.
    pub plane: Result<Plane, Unconnected>,
    /// Ordinary phase referencing to the nearest calibrator on the same tracks: its phase
    /// interpolated to the time, rad, or `None` if it has no track around the time.
    pub nearest_rad: Option<f64>,
}

/// One connected track of a calibrator: (time, connected phase) in time order, and why the
/// track before it ended (`None` for a calibrator's first).
#[derive(Clone, Debug)]
struct Track {
    points: Vec<(f64, f64)>,
    after: Option<Missing>,
}

impl Track {
    /// The phase the track predicts at `t`: its last two points extrapolated, or its last.
    fn predict(&self, t: f64) -> f64 {
        match self.points[..] {
            [.., (t0, p0), (t1, p1)] if t1 > t0 => p1 + (p1 - p0) * (t - t1) / (t1 - t0),
            [.., (_, p1)] => p1,
            [] => 0.0,
        }
    }

    /// The phase at `t` between two of its points, or `None` outside them.
    fn interpolate(&self, t: f64) -> Option<f64> {
        let i = self.points.partition_point(|&(tp, _)| tp <= t);
        match (i.checked_sub(1).map(|j| self.points[j]), self.points.get(i)) {
            (Some((ta, pa)), _) if ta == t => Some(pa),
            (Some((ta, pa)), Some(&(tb, pb))) => Some(pa + (pb - pa) * (t - ta) / (tb - ta)),
            _ => None,
        }
    }
}

/// The MultiView solver of one series.
#[derive(Clone, Debug)]
pub struct MultiView {
    config: MultiViewConfig,
    nearest: usize,
}

/// The multiple of 2 pi that brings `phi` nearest to `reference`.
fn nearest_turn(phi: f64, reference: f64) -> f64 {
    phi + TAU * ((reference - phi) / TAU).round()
}

impl MultiView {
    /// A solver of the given configuration, or why not: fewer than three calibrators, all
    /// on a line, a gap that is not positive, or a jump limit outside (0, pi).
    pub fn new(config: MultiViewConfig) -> Result<Self, String> {
        if PlaneWeights::new(&config.offsets_rad).is_none() {
            return Err(
                "MultiView needs at least three calibrators, not all on a line through one point"
                    .into(),
            );
        }
        if !(config.max_gap_s.is_finite() && config.max_gap_s > 0.0) {
            return Err(format!(
                "the longest connected gap {} s must be positive",
                config.max_gap_s
            ));
        }
        if !(config.max_jump_rad > 0.0 && config.max_jump_rad < PI) {
            return Err(format!(
                "the largest connected departure {} rad must be more than 0 and less than pi",
                config.max_jump_rad
            ));
        }
        let nearest = config
            .offsets_rad
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.0.hypot(a.1.1).total_cmp(&b.1.0.hypot(b.1.1)))
            .map_or(0, |(k, _)| k);
        Ok(MultiView { config, nearest })
    }

    /// The calibrator nearest the target (ordinary phase referencing's).
    pub fn nearest(&self) -> usize {
        self.nearest
    }

    /// Connect one series' calibrator scans (any order; a scan of an unknown calibrator is
    /// ignored) into tracks, and solve the plane at each of `target_times_s`.
    pub fn solve(&self, scans: &[ScanPhase], target_times_s: &[f64]) -> Vec<TargetSolution> {
        let tracks = self.connect(scans);
        target_times_s
            .iter()
            .map(|&t| self.solve_at(&tracks, t))
            .collect()
    }

    /// The tracks of every calibrator (section 3 of the overview: in time, then across).
    fn connect(&self, scans: &[ScanPhase]) -> Vec<Vec<Track>> {
        let n = self.config.offsets_rad.len();
        let mut sorted: Vec<ScanPhase> = scans
            .iter()
            .copied()
            .filter(|s| s.calibrator < n && s.t_centre_s.is_finite() && s.phase_rad.is_finite())
            .collect();
        sorted.sort_by(|a, b| a.t_centre_s.total_cmp(&b.t_centre_s));
        let mut tracks: Vec<Vec<Track>> = vec![Vec::new(); n];
        let mut last_plane: Option<(f64, Plane)> = None;
        for s in sorted {
            let (k, t, phi) = (s.calibrator, s.t_centre_s, wrap(s.phase_rad));
            let broke = match tracks[k].last() {
                None => Some(None),
                Some(track) => {
                    let (t_last, _) = track.points[track.points.len() - 1];
                    let predicted = track.predict(t);
                    let connected = nearest_turn(phi, predicted);
                    if t - t_last > self.config.max_gap_s {
                        Some(Some(Missing::Gap { gap_s: t - t_last }))
                    } else if (connected - predicted).abs() > self.config.max_jump_rad {
                        Some(Some(Missing::Jump {
                            jump_rad: (connected - predicted).abs(),
                        }))
                    } else {
                        if let Some(tr) = tracks[k].last_mut() {
                            tr.points.push((t, connected));
                        }
                        None
                    }
                }
            };
            if let Some(after) = broke {
                let reference = self.spatial_reference(&tracks, k, t, last_plane);
                let start = reference.map_or(phi, |r| nearest_turn(phi, r));
                tracks[k].push(Track {
                    points: vec![(t, start)],
                    after,
                });
            }
            if let Ok(p) = self.current_plane(&tracks, t) {
                last_plane = Some((t, p));
            }
        }
        tracks
    }

    /// What a new track of calibrator `k` at `t` is connected to across the field: the last
    /// plane (if within the gap limit) at its position, else the mean of the other tracks'
    /// latest phases, else nothing.
    fn spatial_reference(
        &self,
        tracks: &[Vec<Track>],
        k: usize,
        t: f64,
        last_plane: Option<(f64, Plane)>,
    ) -> Option<f64> {
        if let Some((tp, p)) = last_plane
            && t - tp <= self.config.max_gap_s
        {
            let (l, m) = self.config.offsets_rad[k];
            return Some(p.phase_rad + p.gradient_east * l + p.gradient_north * m);
        }
        let latest: Vec<f64> = tracks
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != k)
            .filter_map(|(_, tr)| tr.last())
            .filter(|tr| {
                tr.points
                    .last()
                    .is_some_and(|&(tl, _)| t - tl <= self.config.max_gap_s)
            })
            .map(|tr| tr.predict(t))
            .collect();
        (!latest.is_empty()).then(|| latest.iter().sum::<f64>() / latest.len() as f64)
    }

    /// Calibrator `k`'s connected phase at `t`, or why it has none.
    fn phase_at(tracks: &[Track], t: f64) -> Result<f64, Missing> {
        // The track whose span holds t; if t falls between two tracks, the later one's
        // reason for breaking.
        for (i, track) in tracks.iter().enumerate() {
            if let Some(p) = track.interpolate(t) {
                return Ok(p);
            }
            let first = track.points[0].0;
            if t < first {
                return Err(if i == 0 {
                    Missing::NotBracketed
                } else {
                    track.after.unwrap_or(Missing::NotBracketed)
                });
            }
        }
        Err(Missing::NotBracketed)
    }

    /// The plane at `t` from the tracks, and ordinary phase referencing beside it.
    fn solve_at(&self, tracks: &[Vec<Track>], t: f64) -> TargetSolution {
        let mut used = Vec::new();
        let mut phases = Vec::new();
        let mut missing = Vec::new();
        for (k, tr) in tracks.iter().enumerate() {
            match Self::phase_at(tr, t) {
                Ok(p) => {
                    used.push(self.config.offsets_rad[k]);
                    phases.push(p);
                }
                Err(why) => missing.push((k, why)),
            }
        }
        TargetSolution {
            t_s: t,
            plane: fit(&used, &phases, missing),
            nearest_rad: Self::phase_at(&tracks[self.nearest], t).ok(),
        }
    }

    /// The plane of the tracks' latest state at `t`: each track that has a scan within the
    /// gap limit before `t`, extrapolated to `t` (what a new track is connected to).
    fn current_plane(&self, tracks: &[Vec<Track>], t: f64) -> Result<Plane, Unconnected> {
        let mut used = Vec::new();
        let mut phases = Vec::new();
        for (k, tr) in tracks.iter().enumerate() {
            if let Some(track) = tr.last()
                && track
                    .points
                    .last()
                    .is_some_and(|&(tl, _)| t - tl <= self.config.max_gap_s)
            {
                used.push(self.config.offsets_rad[k]);
                phases.push(track.predict(t));
            }
        }
        fit(&used, &phases, Vec::new())
    }
}

/// The least-squares plane through `phases` at `offsets` (rad); `missing` says why the other
/// calibrators are not there.
fn fit(
    offsets: &[(f64, f64)],
    phases: &[f64],
    missing: Vec<(usize, Missing)>,
) -> Result<Plane, Unconnected> {
    if offsets.len() < 3 {
        return Err(Unconnected::TooFewCalibrators { missing });
    }
    let w = PlaneWeights::new(offsets).ok_or(Unconnected::Collinear)?;
    let dot = |ws: &[f64]| ws.iter().zip(phases).map(|(a, b)| a * b).sum();
    Ok(Plane {
        phase_rad: dot(&w.at_target),
        gradient_east: dot(&w.east),
        gradient_north: dot(&w.north),
        calibrators: offsets.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEG: f64 = PI / 180.0;

    fn triangle() -> Vec<(f64, f64)> {
        [(1.5, 0.0), (1.2, 120.0), (1.8, 240.0)]
            .iter()
            .map(|&(r, pa): &(f64, f64)| (r * DEG * (pa * DEG).sin(), r * DEG * (pa * DEG).cos()))
            .collect()
    }

    #[test]
    fn three_weights_are_the_barycentric_coordinates() {
        // By hand: the target (0, 0) in the triangle (1, 0), (0, 1), (-1, -1):
        // w1 (1, 0) + w2 (0, 1) + w3 (-1, -1) = 0, w1 + w2 + w3 = 1 -> w = 1/3 each.
        let w = PlaneWeights::new(&[(1.0, 0.0), (0.0, 1.0), (-1.0, -1.0)]).unwrap();
        for x in &w.at_target {
            assert!((x - 1.0 / 3.0).abs() < 1e-12);
        }
        // The east gradient of phases (1, 0, -1) at those points is 1.
        let g: f64 = w
            .east
            .iter()
            .zip([1.0, 0.0, -1.0])
            .map(|(a, b)| a * b)
            .sum();
        assert!((g - 1.0).abs() < 1e-12);
        assert!(PlaneWeights::new(&[(1.0, 0.0), (2.0, 0.0), (-1.0, 0.0)]).is_none());
        assert!(PlaneWeights::new(&[(1.0, 0.0), (0.0, 1.0)]).is_none());
        // The shift of errors (1, 0) on the first only: a third of it.
        let s = w.image_shift_rad(&[(1.0, 0.0), (0.0, 0.0), (0.0, 0.0)]);
        assert!((s.0 - 1.0 / 3.0).abs() < 1e-12 && s.1.abs() < 1e-12);
    }

    #[test]
    fn a_jump_breaks_the_track_and_is_reported() {
        let mv = MultiView::new(MultiViewConfig {
            offsets_rad: triangle(),
            max_gap_s: 500.0,
            max_jump_rad: PI / 2.0,
        })
        .unwrap();
        // Constant phases, except calibrator 0 jumps by 2.5 rad at its scan at 300 s.
        let mut scans = Vec::new();
        for i in 0..6 {
            for k in 0..3 {
                let t = 100.0 * f64::from(i) + 20.0 * k as f64;
                let jump = if k == 0 && i >= 3 { 2.5 } else { 0.0 };
                scans.push(ScanPhase {
                    calibrator: k,
                    t_centre_s: t,
                    phase_rad: 0.3 + jump,
                });
            }
        }
        let sol = mv.solve(&scans, &[150.0, 250.0, 350.0, 5.0]);
        assert!(sol[0].plane.is_ok());
        match &sol[1].plane {
            Err(Unconnected::TooFewCalibrators { missing }) => {
                assert_eq!(missing.len(), 1);
                assert_eq!(missing[0].0, 0);
                assert!(
                    matches!(missing[0].1, Missing::Jump { jump_rad } if (jump_rad - 2.5).abs() < 1e-9)
                );
            }
            other => panic!("{other:?}"),
        }
        let text = sol[1].plane.as_ref().unwrap_err().to_string();
        assert!(text.contains("c1: not connected: 2.50 rad"), "{text}");
        // The new track starts nearest the last plane (0.3), and 0.3 + 2.5 is nearer to it
        // than 2.8 - 2 pi: the step is real, the plane follows it.
        let p = sol[2].plane.as_ref().unwrap();
        assert_eq!(p.calibrators, 3);
        // Before the first scans of c2 and c3 (at 20 and 40 s): nothing to interpolate;
        // c2 (1.2 deg) is also the nearest.
        assert!(matches!(
            &sol[3].plane,
            Err(Unconnected::TooFewCalibrators { missing })
                if missing == &[(1, Missing::NotBracketed), (2, Missing::NotBracketed)]
        ));
        assert_eq!(sol[3].nearest_rad, None);
    }

    #[test]
    fn a_gap_breaks_the_track() {
        let mv = MultiView::new(MultiViewConfig {
            offsets_rad: triangle(),
            max_gap_s: 150.0,
            max_jump_rad: 1.0,
        })
        .unwrap();
        let scans: Vec<ScanPhase> = [0.0, 100.0, 400.0]
            .iter()
            .flat_map(|&t| {
                (0..3).map(move |k| ScanPhase {
                    calibrator: k,
                    t_centre_s: t + k as f64,
                    phase_rad: 1.0,
                })
            })
            .collect();
        let sol = mv.solve(&scans, &[50.0, 250.0]);
        assert!(sol[0].plane.is_ok());
        let text = sol[1].plane.as_ref().unwrap_err().to_string();
        assert!(
            text.contains("c1: not connected: 300 s between scans"),
            "{text}"
        );
    }

    #[test]
    fn bad_configurations_are_refused() {
        let ok = MultiViewConfig {
            offsets_rad: triangle(),
            max_gap_s: 100.0,
            max_jump_rad: 1.0,
        };
        assert!(MultiView::new(ok.clone()).is_ok());
        let line = MultiViewConfig {
            offsets_rad: vec![(0.01, 0.0), (0.02, 0.0), (-0.01, 0.0)],
            ..ok.clone()
        };
        assert!(MultiView::new(line).unwrap_err().contains("line"));
        let jump = MultiViewConfig {
            max_jump_rad: 4.0,
            ..ok.clone()
        };
        assert!(MultiView::new(jump).unwrap_err().contains("pi"));
        let gap = MultiViewConfig {
            max_gap_s: 0.0,
            ..ok
        };
        assert!(MultiView::new(gap).unwrap_err().contains("positive"));
    }
}
