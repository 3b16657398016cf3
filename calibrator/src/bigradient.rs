//! The second step of bigradient phase referencing (section 5.1 of the paper; Doi et al.
//! 2006, PASJ 58, 777).
//!
//! Input: the fringes the first step ([`crate::Calibrator`]) has phase-referenced to the
//! calibrator (eqs 4-5, 4-6), in time order: the target's and the secondary calibrator's.
//! The secondary is a faint source close to the target; referenced to the bright but farther
//! calibrator, its phase keeps the long-term differential error of the calibrator-secondary
//! separation (static troposphere and ionosphere, geometric errors), the short-term
//! temporal-interpolation error of eq 4-5, and its own thermal noise. For each baseline and
//! each solution interval k (seconds `[k W, (k + 1) W)`) this step forms
//!
//! ```text
//! S_k = sum over the secondary's seconds and channels of F'_s conj(V_s) / |V_s|
//! psi_k = arg S_k,   c_k = mean time of those seconds,   SNR_k = |S_k| / sqrt(sum sigma^2)
//! ```
//!
//! (`sigma` the per-component noise RMS of each channel sample, so `1 / SNR_k` is the phase
//! error of psi_k; `V_s` the secondary's model where it appears, see
//! [`BigradientConfig::secondary_offset_rad`]) and accepts the solution when `SNR_k >= min_snr`. A target fringe at t is
//! then corrected by the solutions interpolated linearly in time, along the shorter way
//! round the circle, between the last accepted solution centred at or before t and the first
//! centred after it (only those of intervals up to the one after t's, so that the result
//! does not depend on when the fringe is released); with one of them only, that one; with
//! none, nothing:
//!
//! ```text
//! psi(t) = psi_a + wrap(psi_b - psi_a) (t - c_a) / (c_b - c_a),   F'' = F' exp(-j psi(t))
//! ```
//!
//! Averaging over the interval beats down the secondary's noise (no phase connection of its
//! single scans is needed); what the correction leaves on the target is the differential
//! error of the target-secondary separation, much smaller than the calibrator's, plus the
//! calibrator's short-term terms, which averaging cannot remove. The target's image moves by
//! the secondary's a priori position error instead of the calibrator's.

use std::collections::{BTreeMap, VecDeque};
use std::f64::consts::{PI, TAU};

use recordings::{CalSolution, CalibratedFringe, Complex, SourceRole};

/// Phase in (-pi, pi].
fn wrap(phi: f64) -> f64 {
    let w = phi - TAU * (phi / TAU).round();
    if w <= -PI { w + TAU } else { w }
}

/// The secondary's vector sum over one solution interval of one baseline.
#[derive(Default)]
struct IntervalSum {
    sum: Complex,
    variance: f64,
    channel_samples: u64,
    seconds: u32,
    time_sum: f64,
}

/// An accepted secondary solution: (psi_k, c_k).
#[derive(Clone, Copy, Debug)]
struct Solved {
    phase_rad: f64,
    centre_s: f64,
}

/// What the bigradient step needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BigradientConfig {
    /// Length W of a solution interval, s (positive).
    pub solution_interval_s: u32,
    /// Smallest SNR of an accepted solution (finite, non-negative).
    pub min_snr: f64,
    /// Where the secondary (a point source) appears, (l, m) east and north of its phase
    /// centre, rad: the model `V_s = exp(-2 pi i (u l + v m))` its residual is taken against.
    /// Referencing to the calibrator moves it by the calibrator's a priori position error; a
    /// real reduction finds this by imaging the referenced secondary (Doi et al. 2006) and
    /// self-calibrates against that image. Left in the residual, that offset would be a phase
    /// turning with (u, v) inside each interval, which the averaging cannot follow.
    pub secondary_offset_rad: (f64, f64),
    /// Metres to wavelengths at the band's nu_0 (nu_0 / c), for (u, v).
    pub to_lambda: f64,
}

/// The bigradient step: accumulates the secondary's residuals, holds the target's fringes
/// until the solutions around them are known, and corrects them.
pub struct Bigradient {
    interval_s: u32,
    min_snr: f64,
    offset_rad: (f64, f64),
    to_lambda: f64,
    accumulating: BTreeMap<[u16; 2], BTreeMap<u32, IntervalSum>>,
    solved: BTreeMap<[u16; 2], BTreeMap<u32, Solved>>,
    /// Target fringes waiting, in time order.
    held: VecDeque<CalibratedFringe>,
    /// Every interval below this index is closed.
    closed_below: u32,
}

impl Bigradient {
    /// A step of the given configuration.
    ///
    /// # Panics
    /// If the solution interval is 0 or the minimum SNR is negative or not finite.
    pub fn new(config: BigradientConfig) -> Self {
        assert!(
            config.solution_interval_s > 0,
            "bigradient solution interval must be positive"
        );
        assert!(
            config.min_snr.is_finite() && config.min_snr >= 0.0,
            "bigradient minimum SNR must be finite and non-negative"
        );
        Bigradient {
            interval_s: config.solution_interval_s,
            min_snr: config.min_snr,
            offset_rad: config.secondary_offset_rad,
            to_lambda: config.to_lambda,
            accumulating: BTreeMap::new(),
            solved: BTreeMap::new(),
            held: VecDeque::new(),
            closed_below: 0,
        }
    }

    /// Take the fringes referenced since the last step; `horizon_s` is the time before which
    /// every referenced fringe has been passed in (`u32::MAX` at the end of the stream).
    /// Returns the secondary solutions closed and the target fringes released (corrected),
    /// both unnumbered.
    pub fn step(
        &mut self,
        horizon_s: u32,
        referenced: Vec<(SourceRole, CalibratedFringe)>,
    ) -> (Vec<CalSolution>, Vec<CalibratedFringe>) {
        let w = self.interval_s;
        for (role, c) in referenced {
            match role {
                SourceRole::Secondary => {
                    if !c.flags.is_good() {
                        continue;
                    }
                    let acc = self
                        .accumulating
                        .entry(c.baseline)
                        .or_default()
                        .entry(c.t_s / w)
                        .or_default();
                    let (u, v) = (c.uvw_m[0] * self.to_lambda, c.uvw_m[1] * self.to_lambda);
                    let (l, m) = self.offset_rad;
                    // conj(V_s) / |V_s| of the point where the secondary appears.
                    let unit_model = Complex::from_polar(1.0, TAU * (u * l + v * m));
                    for v in &c.vis {
                        acc.sum += v * unit_model;
                        acc.variance += c.sigma_jy * c.sigma_jy;
                        acc.channel_samples += 1;
                    }
                    acc.seconds += 1;
                    acc.time_sum += f64::from(c.t_s);
                }
                _ => self.held.push_back(c),
            }
        }
        let end = horizon_s == u32::MAX;
        let closed_below = if end { u32::MAX } else { horizon_s / w };
        let mut solutions = Vec::new();
        for (baseline, sums) in self.accumulating.iter_mut() {
            let closable: Vec<u32> = sums.range(..closed_below).map(|(&k, _)| k).collect();
            for k in closable {
                let Some(acc) = sums.remove(&k) else { continue };
                let snr = acc.sum.norm() / acc.variance.sqrt().max(f64::MIN_POSITIVE);
                if snr < self.min_snr {
                    continue;
                }
                let phase_rad = wrap(acc.sum.arg());
                let centre_s = acc.time_sum / f64::from(acc.seconds);
                self.solved.entry(*baseline).or_default().insert(
                    k,
                    Solved {
                        phase_rad,
                        centre_s,
                    },
                );
                solutions.push(CalSolution {
                    seq: 0,
                    source: SourceRole::Secondary,
                    baseline: *baseline,
                    cycle: k,
                    t_centre_s: centre_s,
                    phase_rad,
                    amplitude_jy: acc.sum.norm() / acc.channel_samples as f64,
                    n_samples: acc.seconds,
                });
            }
        }
        solutions.sort_by_key(|s| (s.cycle, s.baseline));
        self.closed_below = closed_below;
        let mut released = Vec::new();
        while let Some(front) = self.held.front() {
            let j = front.t_s / w;
            if !(end || j.saturating_add(2) <= self.closed_below) {
                break;
            }
            let Some(c) = self.held.pop_front() else {
                break;
            };
            released.push(self.corrected(c));
        }
        if let Some(front) = self.held.front() {
            self.prune(f64::from(front.t_s));
        }
        released.sort_by_key(|c| (c.t_s, c.baseline));
        (solutions, released)
    }

    /// The target fringe with psi(t) removed.
    fn corrected(&self, mut c: CalibratedFringe) -> CalibratedFringe {
        if !c.flags.is_good() {
            return c;
        }
        let t = f64::from(c.t_s);
        let last_k = (c.t_s / self.interval_s).saturating_add(1);
        let Some(solved) = self.solved.get(&c.baseline) else {
            return c;
        };
        let usable = solved.range(..=last_k).map(|(_, s)| *s);
        let before = usable.clone().rev().find(|s| s.centre_s <= t);
        let after = usable.clone().find(|s| s.centre_s > t);
        let psi = match (before, after) {
            (Some(a), Some(b)) => {
                a.phase_rad
                    + wrap(b.phase_rad - a.phase_rad) * (t - a.centre_s) / (b.centre_s - a.centre_s)
            }
            (Some(a), None) => a.phase_rad,
            (None, Some(b)) => b.phase_rad,
            (None, None) => return c,
        };
        let rot = Complex::from_polar(1.0, -psi);
        for v in c.vis.iter_mut() {
            *v *= rot;
        }
        c.bigradient_phase_rad = psi;
        c
    }

    /// Forget the solutions no fringe at or after `t` can use: per baseline, those before the
    /// last one centred at or before `t`.
    fn prune(&mut self, t: f64) {
        for solved in self.solved.values_mut() {
            let last_before = solved
                .iter()
                .rev()
                .find(|(_, s)| s.centre_s <= t)
                .map(|(&k, _)| k);
            if let Some(k) = last_before {
                solved.retain(|&kk, _| kk >= k);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use recordings::Flags;

    fn config(solution_interval_s: u32, min_snr: f64) -> BigradientConfig {
        BigradientConfig {
            solution_interval_s,
            min_snr,
            secondary_offset_rad: (0.0, 0.0),
            to_lambda: 1.0,
        }
    }

    fn fringe(t_s: u32, phase: f64, sigma_jy: f64) -> CalibratedFringe {
        CalibratedFringe {
            seq: 0,
            t_s,
            baseline: [0, 1],
            uvw_m: [0.0; 3],
            flags: Flags::NONE,
            sigma_jy,
            model: Complex::new(0.01, 0.0),
            delay_error_s: 0.0,
            tec_error: 0.0,
            phase_cal_rad: 0.0,
            phase_adjust_rad: 0.0,
            bigradient_phase_rad: 0.0,
            vis: [Complex::from_polar(0.01, phase)].into(),
        }
    }

    #[test]
    fn a_noise_free_secondary_ramp_is_interpolated_onto_the_target() {
        // The secondary's residual grows 1e-3 rad/s, wrapping past pi; intervals of 100 s
        // with the secondary at seconds 0..20 of every 50; the target at 30..50.
        let mut b = Bigradient::new(config(100, 3.0));
        let mut referenced = Vec::new();
        for cycle in 0..100u32 {
            for o in 0..20 {
                let t = cycle * 50 + o;
                referenced.push((
                    SourceRole::Secondary,
                    fringe(t, wrap(3.0 + 1e-3 * f64::from(t)), 1e-6),
                ));
            }
            for o in 30..50 {
                let t = cycle * 50 + o;
                referenced.push((
                    SourceRole::Target,
                    fringe(t, wrap(3.0 + 1e-3 * f64::from(t)), 1e-6),
                ));
            }
        }
        let (solutions, released) = b.step(u32::MAX, referenced);
        assert_eq!(solutions.len(), 50);
        assert!(solutions.iter().all(|s| s.source == SourceRole::Secondary));
        // Interval 0: seconds 0..20 and 50..70, centre 34.5.
        assert!((solutions[0].t_centre_s - 34.5).abs() < 1e-12);
        assert_eq!(released.len(), 2000);
        // Between two centres the ramp is linear, so the correction is exact; before the
        // first centre (34.5) and after the last (4934.5) the nearest solution is held.
        let held = |t: f64| {
            if t < 34.5 {
                t - 34.5
            } else {
                (t - 4934.5).max(0.0)
            }
        };
        for c in &released {
            let t = f64::from(c.t_s);
            let residual = c.vis[0].arg() - 1e-3 * held(t);
            assert!(residual.abs() < 1e-9, "t = {t}: {residual}");
        }
    }

    #[test]
    fn target_fringes_wait_for_the_interval_after_theirs_and_come_out_in_order() {
        let mut b = Bigradient::new(config(100, 0.0));
        let sec = |t| (SourceRole::Secondary, fringe(t, 0.5, 1e-6));
        let tgt = |t| (SourceRole::Target, fringe(t, 0.5, 1e-6));
        let (s, r) = b.step(150, vec![sec(10), tgt(40), sec(120)]);
        assert_eq!(s.iter().map(|s| s.cycle).collect::<Vec<_>>(), [0]);
        assert!(r.is_empty(), "interval 1 is still open");
        let (s, r) = b.step(200, vec![tgt(140)]);
        assert_eq!(s.iter().map(|s| s.cycle).collect::<Vec<_>>(), [1]);
        assert_eq!(r.iter().map(|c| c.t_s).collect::<Vec<_>>(), [40]);
        assert!(r[0].vis[0].arg().abs() < 1e-12);
        let (_, r) = b.step(u32::MAX, vec![]);
        assert_eq!(r.iter().map(|c| c.t_s).collect::<Vec<_>>(), [140]);
    }

    #[test]
    fn solutions_below_the_snr_threshold_are_not_used() {
        // SNR = |sum| / sqrt(sum sigma^2) = 0.01 / 0.01 = 1 per sample, 20 samples: 4.5.
        let mut b = Bigradient::new(config(100, 5.0));
        let mut referenced: Vec<_> = (0..20)
            .map(|t| (SourceRole::Secondary, fringe(t, 1.0, 0.01)))
            .collect();
        referenced.push((SourceRole::Target, fringe(30, 1.0, 0.01)));
        let (s, r) = b.step(u32::MAX, referenced);
        assert!(s.is_empty());
        assert_eq!(r[0].bigradient_phase_rad, 0.0);
        assert!((r[0].vis[0].arg() - 1.0).abs() < 1e-12);
    }
}
