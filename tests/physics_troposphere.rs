//! The dynamic troposphere of one space baseline against the paper's statistics (Asaki et al.
//! 2007, section 3.1.2 eq 3-5 and section 4.1.4 eq 4-5).
//!
//! One ground antenna (KP) and the satellite; the dynamic screen on (C_w = 2, 43 GHz, 2-deg
//! separation, 60-s cycle with 20-s scans), the static troposphere and the thermal noise off, so
//! that the only phase error is the screen along the single atmospheric line of sight of the
//! space baseline. An ensemble of seeds (new screens, same geometry) is run through the real
//! stations -> correlator -> calibrator stages.
//!
//! Every expectation is computed here from the paper's structure function (eqs 3-2..3-4,
//! re-implemented below and cross-checked against the crate's) and the recorded azimuths and
//! elevations, with the paper's geometry (section 4.1.1): a line of sight at azimuth A and zenith
//! angle Z pierces the screen of height H_w at the horizontal offset H_w tan Z (sin A, cos A)
//! from the antenna; its path is the screen value there times sqrt(sec Z); the frozen screen
//! moves at v_w toward the azimuth `wind_toward`, so the screen value seen at the ground-fixed
//! offset p at time t is the pattern at p - v_w t (unit wind vector), a pattern coordinate.

use std::f64::consts::{PI, TAU};
use std::sync::OnceLock;

use aris::config::{Settings, Sources, load};
use calibrator::Calibrator;
use correlator::{Correlator, CorrelatorConfig, SourceField};
use recordings::{Flags, SourceRole};

/// Speed of light, m/s.
const C: f64 = 299_792_458.0;
/// Seeds of the ensemble (each a new screen over the same geometry).
const SEEDS: u64 = 32;
/// Elevation bins, deg (the source at Dec 59 deg culminates at 63 deg at KP).
const BINS: [(f64, f64); 4] = [(20.0, 30.0), (30.0, 45.0), (45.0, 60.0), (60.0, 70.0)];

fn settings() -> Settings {
    let (mut s, _) = load(&Sources {
        presets: &[],
        file: None,
    })
    .expect("the default configuration is valid");
    s.ground_stations = vec!["KP".into()];
    s.troposphere.enabled = true;
    s.troposphere.static_zenith_error_m = 0.0;
    s.without_geometric_errors();
    s.ionosphere = None;
    s.thermal_noise = false;
    // The paper's standard case (defaults, asserted so that a changed default is noticed).
    assert_eq!(s.troposphere.screen.c_w, 2.0);
    assert_eq!(s.sky_frequency_hz, 43e9);
    assert_eq!(s.channels, 1);
    assert!((s.separation_rad.to_degrees() - 2.0).abs() < 1e-12);
    assert_eq!(
        (
            s.schedule.cycle_s,
            s.schedule.calibrator_scan_s,
            s.schedule.target_scan_s
        ),
        (60, 20, 20)
    );
    s
}

/// The ground antenna's view of both sources in one second.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Sight {
    /// Elevation, azimuth (rad) of target then calibrator.
    el: [f64; 2],
    az: [f64; 2],
    /// Both lines of sight above the elevation limit.
    good: [bool; 2],
}

/// One seed's recordings.
struct SeedRun {
    /// Per second: the dynamic tropospheric delay (s) of target then calibrator.
    tau: Vec<[f64; 2]>,
    /// Phase-referencing residual (rad) of every calibrated target fringe of the space
    /// baseline, (t, wrap(-2 pi nu_0 delay_error - Phi_cal)), at 43 GHz and at the low
    /// frequency [`LOW_HZ`] (same screens).
    residual: [Vec<(u32, f64)>; 2],
}

/// The second sky frequency of (b): the paper's 8.4-GHz band. The delays are non-dispersive,
/// so the same screens give phases 8.4/43 as large, small enough that the calibrator's 2-pi
/// ambiguity (Phi_adj of eq 4-5) never matters.
const LOW_HZ: f64 = 8.4e9;

/// What the whole ensemble shares (the geometry) and its per-seed recordings.
struct Ensemble {
    s: Settings,
    sights: Vec<Sight>,
    /// Seconds of every calibrator fringe of the space baseline, by cycle.
    cal_seconds: Vec<Vec<u32>>,
    runs: Vec<SeedRun>,
}

fn wrap(phi: f64) -> f64 {
    phi.sin().atan2(phi.cos())
}

/// The correlator and the calibrator of one sky frequency, and the residuals they give.
struct Chain {
    nu0: f64,
    correlator: Correlator,
    calibrator: Calibrator,
    residual: Vec<(u32, f64)>,
}

impl Chain {
    fn new(s: &Settings, sky_frequency_hz: f64) -> Self {
        let mut s = s.clone();
        s.sky_frequency_hz = sky_frequency_hz;
        // The source models of the configuration, as the pipeline's correlator has them.
        let fields = [&s.target, &s.calibrator].map(|src| SourceField {
            ra_rad: src.ra_rad,
            dec_rad: src.dec_rad,
            model: src.model.clone(),
        });
        let correlator = Correlator::new(CorrelatorConfig {
            n_stations: 2,
            channel_frequencies_hz: s.channel_frequencies_hz(),
            channel_width_hz: s.channel_width_hz(),
            reference_frequency_hz: s.sky_frequency_hz,
            eta: s.eta,
            integration_s: 1.0,
            sources: fields.to_vec(),
            seed: s.seed,
            thermal_noise: false,
            calibrator_band: None,
        })
        .expect("the correlator configuration is valid");
        Chain {
            nu0: sky_frequency_hz,
            correlator,
            calibrator: Calibrator::new(s.schedule),
            residual: Vec::new(),
        }
    }

    fn take(&mut self, calibrated: Vec<recordings::CalibratedFringe>) {
        for c in calibrated {
            if c.flags.is_good() {
                self.residual.push((
                    c.t_s,
                    wrap(-TAU * self.nu0 * c.delay_error_s - c.phase_cal_rad),
                ));
            } else {
                assert!(c.flags.contains(Flags::NO_CALIBRATION), "{:?}", c.flags);
            }
        }
    }

    /// Feed one station sample; note the seconds of the calibrator fringes it completed.
    fn process(&mut self, sample: recordings::StationSample, cal_times: &mut Vec<u32>) {
        for f in self
            .correlator
            .process(sample)
            .expect("a valid station stream")
        {
            assert_eq!(f.baseline, [0, 1]);
            if f.source == SourceRole::Calibrator {
                cal_times.push(f.t_s);
            }
            let out = self.calibrator.process(f).expect("a valid fringe stream");
            self.take(out.calibrated);
        }
    }

    fn finish(mut self) -> Vec<(u32, f64)> {
        let rest = self.calibrator.finish().calibrated;
        self.take(rest);
        let Chain {
            correlator,
            residual,
            ..
        } = self;
        correlator.finish().expect("every second complete");
        residual
    }
}

/// Stations -> correlator -> calibrator for one seed, recording what the tests need.
fn run_seed(base: &Settings, seed: u64) -> (Vec<Sight>, Vec<Vec<u32>>, SeedRun) {
    let mut s = base.clone();
    s.seed = seed;
    let stations = pipeline::plan_stations(&s, &aris::interrupt::stop).expect("the stations plan");
    assert_eq!(stations.len(), 2, "KP and the satellite");
    let mut chains = [Chain::new(&s, s.sky_frequency_hz), Chain::new(&s, LOW_HZ)];
    let n_cycles = (s.duration_s / s.schedule.cycle_s + 1) as usize;
    let mut sights = Vec::with_capacity(s.duration_s as usize);
    let mut tau = Vec::with_capacity(s.duration_s as usize);
    let mut cal_seconds = vec![Vec::new(); n_cycles];
    let mut cal_times = [Vec::new(), Vec::new()];
    for t in 0..s.duration_s {
        let ground = stations[0].sample(t);
        let los = ground.los.clone();
        sights.push(Sight {
            el: [los[0].elevation_rad, los[1].elevation_rad],
            az: [los[0].azimuth_rad, los[1].azimuth_rad],
            good: [los[0].flags.is_good(), los[1].flags.is_good()],
        });
        for l in &los {
            assert_eq!(l.delay.troposphere_static_s, 0.0, "static error is off");
        }
        tau.push([
            los[0].delay.troposphere_dynamic_s,
            los[1].delay.troposphere_dynamic_s,
        ]);
        let space = stations[1].sample(t);
        for (chain, times) in chains.iter_mut().zip(cal_times.iter_mut()) {
            chain.process(ground.clone(), times);
            chain.process(space.clone(), times);
        }
    }
    assert_eq!(cal_times[0], cal_times[1]);
    for &t in &cal_times[0] {
        cal_seconds[s.schedule.cycle_of(t) as usize].push(t);
    }
    let [hi, lo] = chains;
    let residual = [hi.finish(), lo.finish()];
    (sights, cal_seconds, SeedRun { tau, residual })
}

fn ensemble() -> &'static Ensemble {
    static E: OnceLock<Ensemble> = OnceLock::new();
    E.get_or_init(|| {
        let s = settings();
        let mut sights = Vec::new();
        let mut cal_seconds = Vec::new();
        let mut runs = Vec::new();
        for k in 0..SEEDS {
            let (g, c, r) = run_seed(&s, 1000 + k);
            if k == 0 {
                sights = g;
                cal_seconds = c;
            } else {
                // The geometry and the schedule do not depend on the seed.
                assert!(
                    g == sights && c == cal_seconds,
                    "seed {k} changed the geometry"
                );
            }
            runs.push(r);
        }
        Ensemble {
            s,
            sights,
            cal_seconds,
            runs,
        }
    })
}

/// The paper's structure function (eqs 3-2..3-4) of the zenith excess path, m^2, with
/// C^2 = C_n^2 1.4 H_s (eq 3-5), C_n = C_w 1e-7 m^-1/3 (eq 3-7).
struct Kolmogorov {
    c2: f64,
    l1: f64,
    l2: f64,
    /// For the diagnostic only: the ratio of the simulation's fitted D to eqs 3-2..3-4 on a
    /// log grid of separations (see [`Kolmogorov::fitted`]).
    fitted_ratio: Option<Vec<f64>>,
}

/// Log grid of the fitted-D table: 1 m to 100 km, 40 points per decade.
const FIT_LN_LO: f64 = 0.0;
const FIT_PER_LN: f64 = 40.0 / std::f64::consts::LN_10;
const FIT_POINTS: usize = 201;

impl Kolmogorov {
    fn new(s: &Settings) -> Self {
        let c_n = s.troposphere.screen.c_w * 1e-7;
        let k = Kolmogorov {
            c2: c_n * c_n * 1.4 * s.troposphere.screen.scale_height_m,
            l1: s.troposphere.screen.inner_scale_m,
            l2: s.troposphere.screen.outer_scale_m,
            fitted_ratio: None,
        };
        // Cross-check against the crate's implementation of the same equations.
        let p = pipeline::array_config(s)
            .troposphere
            .expect("the troposphere is on");
        for rho in [10.0, 300.0, 1000.0, 3000.0, 20_000.0] {
            let (a, b) = (k.d(rho), p.structure_function_m2(rho));
            assert!((a / b - 1.0).abs() < 1e-12, "D({rho}): {a} vs {b}");
        }
        k
    }

    /// The same with the structure function the simulation's fitted spectrum actually has
    /// (stations::troposphere::TroposphereSpectrum, whose corners at L1 and L2 are rounded by
    /// a few per cent): a diagnostic of how much of a measured deviation the fit explains.
    fn fitted(s: &Settings) -> Self {
        let mut k = Kolmogorov::new(s);
        let spectrum = stations::troposphere::TroposphereSpectrum::fit(k.c2, k.l1, k.l2);
        k.fitted_ratio = Some(
            (0..FIT_POINTS)
                .map(|i| {
                    let rho = (FIT_LN_LO + i as f64 / FIT_PER_LN).exp();
                    spectrum.structure_function_m2(rho) / k.paper_d(rho)
                })
                .collect(),
        );
        k
    }

    fn d(&self, rho: f64) -> f64 {
        let d = self.paper_d(rho);
        match &self.fitted_ratio {
            None => d,
            Some(table) => {
                let x = ((rho.max(1.0).ln() - FIT_LN_LO) * FIT_PER_LN).min((FIT_POINTS - 1) as f64);
                let i = (x.floor() as usize).min(FIT_POINTS - 2);
                let f = x - i as f64;
                d * ((1.0 - f) * table[i] + f * table[i + 1])
            }
        }
    }

    fn paper_d(&self, rho: f64) -> f64 {
        if rho <= self.l1 {
            self.c2 * rho.powf(5.0 / 3.0)
        } else if rho <= self.l2 {
            self.c2 * self.l1 * rho.powf(2.0 / 3.0)
        } else {
            self.c2 * self.l1 * self.l2.powf(2.0 / 3.0)
        }
    }

    /// Variance of the screen, D(infinity) / 2 (the saturated structure function of eq 3-4).
    fn variance(&self) -> f64 {
        0.5 * self.d(f64::INFINITY)
    }
}

/// A line of sight on the frozen screen: its pattern coordinate (m) and its sqrt(sec Z).
#[derive(Clone, Copy)]
struct Pierce {
    x: [f64; 2],
    m: f64,
}

/// Where the line of sight at (azimuth, elevation) at time t pierces the moving pattern.
fn pierce(s: &Settings, t: f64, az: f64, el: f64) -> Pierce {
    pierce_with_wind(s, t, az, el, s.troposphere.screen.wind_speed_m_s)
}

/// [`pierce`] with a given signed wind speed (negative: the screen moving the other way).
fn pierce_with_wind(s: &Settings, t: f64, az: f64, el: f64, v: f64) -> Pierce {
    let z = PI / 2.0 - el;
    let r = s.troposphere.screen.screen_height_m * z.tan();
    let (we, wn) = (
        s.troposphere.screen.wind_toward_azimuth_rad.sin(),
        s.troposphere.screen.wind_toward_azimuth_rad.cos(),
    );
    Pierce {
        x: [r * az.sin() - v * t * we, r * az.cos() - v * t * wn],
        m: (1.0 / z.cos()).sqrt(),
    }
}

/// Covariance of the zenith-scaled paths m s(x) of two lines of sight, m^2:
/// m_a m_b (sigma^2 - D(|x_a - x_b|) / 2).
fn cov(k: &Kolmogorov, a: &Pierce, b: &Pierce) -> f64 {
    let rho = (a.x[0] - b.x[0]).hypot(a.x[1] - b.x[1]);
    a.m * b.m * (k.variance() - 0.5 * k.d(rho))
}

fn bin_of(el: f64) -> Option<usize> {
    let e = el.to_degrees();
    BINS.iter().position(|&(lo, hi)| e >= lo && e < hi)
}

/// Per-bin mean squares: (sum, count) per bin and per seed.
struct BinSums {
    sum: Vec<Vec<f64>>,
    n: Vec<Vec<u64>>,
}

impl BinSums {
    fn new(seeds: usize) -> Self {
        BinSums {
            sum: vec![vec![0.0; seeds]; BINS.len()],
            n: vec![vec![0; seeds]; BINS.len()],
        }
    }

    fn add(&mut self, bin: usize, seed: usize, v: f64) {
        self.sum[bin][seed] += v;
        self.n[bin][seed] += 1;
    }

    /// Mean over everything, and the standard error of that mean from the seed-to-seed
    /// scatter of the per-seed means (the seeds are independent; the seconds of one seed are
    /// not).
    fn mean_and_error(&self, bin: usize) -> (f64, f64, u64) {
        let n: u64 = self.n[bin].iter().sum();
        let mean = self.sum[bin].iter().sum::<f64>() / n as f64;
        let per: Vec<f64> = self.sum[bin]
            .iter()
            .zip(&self.n[bin])
            .filter(|(_, c)| **c > 0)
            .map(|(s, c)| s / *c as f64)
            .collect();
        let m = per.len() as f64;
        let pm = per.iter().sum::<f64>() / m;
        let var = per.iter().map(|v| (v - pm).powi(2)).sum::<f64>() / (m - 1.0);
        (mean, (var / m).sqrt(), n)
    }
}

/// Eq 3-5 (rad) at zenith angle z.
fn eq_3_5(s: &Settings, z: f64) -> f64 {
    let c_n = s.troposphere.screen.c_w * 1e-7;
    let sec = 1.0 / z.cos();
    TAU * s.sky_frequency_hz * c_n * (1.4 * s.troposphere.screen.scale_height_m).sqrt() * sec.sqrt()
        / C
        * (s.troposphere.screen.wind_speed_m_s * f64::from(s.schedule.cycle_s) / 2.0
            + s.troposphere.screen.screen_height_m * s.separation_rad * sec)
            .powf(5.0 / 6.0)
}

/// (a) Eq 3-5 is the RMS of the target phase at t minus the calibrator phase T_swt/2 earlier
/// along one line-of-sight pair. Measured from the recorded delays of both lines of sight
/// (every second), against eq 3-5 and against the exact expectation of the same difference
/// from the structure function and the real pierce geometry.
#[test]
fn half_cycle_phase_difference_follows_eq_3_5() {
    let e = ensemble();
    let s = &e.s;
    let k = Kolmogorov::new(s);
    let to_phase = TAU * s.sky_frequency_hz;
    let to_phase_path = to_phase / C;
    let half = s.schedule.cycle_s / 2;
    let mut measured = BinSums::new(e.runs.len());
    let mut paper = BinSums::new(1);
    let mut exact = BinSums::new(1);
    let mut reversed = BinSums::new(1);
    let v = s.troposphere.screen.wind_speed_m_s;
    for t in half..s.duration_s {
        let (a, b) = (&e.sights[t as usize], &e.sights[(t - half) as usize]);
        if !(a.good[0] && b.good[1]) {
            continue;
        }
        let Some(bin) = bin_of(a.el[0]) else {
            continue;
        };
        for (seed, run) in e.runs.iter().enumerate() {
            let phi = to_phase * (run.tau[t as usize][0] - run.tau[(t - half) as usize][1]);
            measured.add(bin, seed, phi * phi);
        }
        paper.add(bin, 0, eq_3_5(s, PI / 2.0 - a.el[0]).powi(2));
        let pt = pierce(s, f64::from(t), a.az[0], a.el[0]);
        let pc = pierce(s, f64::from(t - half), b.az[1], b.el[1]);
        // Var(m_t s_t - m_c s_c) = m_t^2 sigma^2 + m_c^2 sigma^2 - 2 cov.
        let var = cov(&k, &pt, &pt) + cov(&k, &pc, &pc) - 2.0 * cov(&k, &pt, &pc);
        exact.add(bin, 0, to_phase_path * to_phase_path * var);
        // The same with the screen moving the wrong way (a sign error the test must catch).
        let (pt, pc) = (
            pierce_with_wind(s, f64::from(t), a.az[0], a.el[0], -v),
            pierce_with_wind(s, f64::from(t - half), b.az[1], b.el[1], -v),
        );
        let var = cov(&k, &pt, &pt) + cov(&k, &pc, &pc) - 2.0 * cov(&k, &pt, &pc);
        reversed.add(bin, 0, to_phase_path * to_phase_path * var);
    }
    println!(
        "(a) target(t) - calibrator(t - T_swt/2), {} seeds",
        e.runs.len()
    );
    println!(
        "  elevation  seconds  measured  eq3-5  exact   meas/eq3-5  meas/exact  (1 sigma)  meas/exact(wind reversed)"
    );
    let mut checked = 0;
    let mut discriminating = 0;
    for (bin, &(lo, hi)) in BINS.iter().enumerate() {
        let (ms, ms_err, n) = measured.mean_and_error(bin);
        if n < 3600 * e.runs.len() as u64 {
            println!("  {lo:.0}-{hi:.0} deg: only {n} samples, not checked");
            continue;
        }
        let rms = ms.sqrt();
        let rel_err = 0.5 * ms_err / ms;
        let p = paper.mean_and_error(bin).0.sqrt();
        let x = exact.mean_and_error(bin).0.sqrt();
        let xr = reversed.mean_and_error(bin).0.sqrt();
        println!(
            "  {lo:.0}-{hi:.0} deg  {:7}  {:6.1}    {:5.1}  {:5.1}   {:.3}       {:.3}       ({:.3})    {:.3}",
            n / e.runs.len() as u64,
            rms.to_degrees(),
            p.to_degrees(),
            x.to_degrees(),
            rms / p,
            rms / x,
            rel_err,
            rms / xr
        );
        if (x / xr - 1.0).abs() > 0.3 {
            discriminating += 1;
        }
        // Against the exact expectation: 15 %. The seed-to-seed scatter gives a 1-sigma error
        // of the RMS printed above (~3-5 % with 8 seeds); the spectrum fit of eqs 3-2..3-4 is
        // within ~2 % at the 300-700 m separations sampled here; the rest is margin.
        assert!(
            (rms / x - 1.0).abs() < 0.15,
            "{lo}-{hi} deg: measured {rms} rad vs exact {x} rad"
        );
        // Against eq 3-5: 25 %. Eq 3-5 adds the wind lag and the source separation on the
        // screen linearly (an upper bound of their vector sum) and uses the target's Z for
        // both lines of sight, on top of the sampling error above.
        assert!(
            (rms / p - 1.0).abs() < 0.25,
            "{lo}-{hi} deg: measured {rms} rad vs eq 3-5 {p} rad"
        );
        checked += 1;
    }
    assert!(checked >= 3, "only {checked} elevation bins had data");
    // The comparison can tell the wind direction: with the screen moving the other way the
    // expectation moves by more than twice the 15 % tolerance in some bin.
    assert!(
        discriminating >= 1,
        "the geometry does not constrain the wind sign"
    );
}

/// Points and weights of a 1-D standard normal quadrature on a uniform grid to +-8 sigma
/// (a grid rather than Gauss-Hermite because the integrand below has jumps at |Y| = pi).
fn normal_grid() -> Vec<(f64, f64)> {
    let steps = 800;
    let zmax = 8.0;
    let pts: Vec<(f64, f64)> = (0..=steps)
        .map(|i| {
            let z = -zmax + 2.0 * zmax * f64::from(i) / f64::from(steps);
            (z, (-0.5 * z * z).exp())
        })
        .collect();
    let norm: f64 = pts.iter().map(|p| p.1).sum();
    pts.into_iter().map(|(z, g)| (z, g / norm)).collect()
}

/// E[wrap(X - w wrap(Y))^2] (rad^2) for zero-mean Gaussian X, Y: the residual of eq 4-5 when
/// the calibrator's phase step Y between its scans is taken modulo 2 pi (the choice of Phi_adj)
/// and the residual is compared modulo 2 pi. Over Y by quadrature; over X given Y in closed
/// form from the Fourier series theta^2 = pi^2/3 + 4 sum (-1)^n cos(n theta) / n^2 on
/// (-pi, pi] and E cos(n (mu + s z)) = cos(n mu) exp(-n^2 s^2 / 2).
fn wrapped_residual_ms(grid: &[(f64, f64)], var_x: f64, var_y: f64, cov_xy: f64, w: f64) -> f64 {
    let sy = var_y.sqrt();
    let beta = cov_xy / var_y;
    let s2 = (var_x - cov_xy * cov_xy / var_y).max(0.0);
    let mut total = 0.0;
    for &(z, g) in grid {
        let y = sy * z;
        let mu = beta * y - w * wrap(y);
        let mut sum = PI * PI / 3.0;
        for n in 1..2000 {
            let nf = f64::from(n);
            let damp = (-0.5 * nf * nf * s2).exp();
            if damp < 1e-12 {
                break;
            }
            let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
            sum += 4.0 * sign * damp * (nf * mu).cos() / (nf * nf);
        }
        total += g * sum;
    }
    total
}

/// P(|Y| > pi) for Y ~ N(0, var_y): the chance that eq 4-5's Phi_adj takes the calibrator's
/// step between two scans the wrong way round (a cycle skip).
fn skip_probability(grid: &[(f64, f64)], var_y: f64) -> f64 {
    let sy = var_y.sqrt();
    grid.iter()
        .filter(|(z, _)| (sy * z).abs() > PI)
        .map(|p| p.1)
        .sum()
}

/// Per elevation bin, over the calibrated target seconds `times`: the expected residual
/// variance without 2-pi ambiguity (path m^2), the expected mean-square residual at 43 GHz with
/// the cycle skips (rad^2), and the probability of a cycle skip (see the test below).
fn expectations(
    e: &Ensemble,
    k: &Kolmogorov,
    grid: &[(f64, f64)],
    times: &[u32],
    bins: &[Option<usize>],
) -> [BinSums; 3] {
    let s = &e.s;
    let hi_path = TAU * s.sky_frequency_hz / C;
    let cal_pierce = |t: u32| {
        let g = &e.sights[t as usize];
        pierce(s, f64::from(t), g.az[1], g.el[1])
    };
    // Per cycle: the calibrator scan's pierce track and the mean covariance within it.
    let tracks: Vec<Vec<Pierce>> = e
        .cal_seconds
        .iter()
        .map(|secs| secs.iter().map(|&t| cal_pierce(t)).collect())
        .collect();
    let mean_cov = |a: &[Pierce], b: &[Pierce]| {
        let mut sum = 0.0;
        for p in a {
            for q in b {
                sum += cov(k, p, q);
            }
        }
        sum / (a.len() * b.len()) as f64
    };
    let within: Vec<f64> = tracks.iter().map(|tr| mean_cov(tr, tr)).collect();
    let centre = |n: usize| {
        let secs = &e.cal_seconds[n];
        secs.iter().map(|&t| f64::from(t)).sum::<f64>() / secs.len() as f64
    };
    let mut gaussian = BinSums::new(1);
    let mut wrapped = BinSums::new(1);
    let mut skip_expected = BinSums::new(1);
    let mut cycle_cache: Option<(usize, f64)> = None;
    for (&t, bin) in times.iter().zip(bins) {
        let Some(bin) = *bin else { continue };
        let g = &e.sights[t as usize];
        let n = s.schedule.cycle_of(t) as usize;
        assert!(!tracks[n].is_empty() && !tracks[n + 1].is_empty());
        let (t1, t2) = (centre(n), centre(n + 1));
        let w2 = (f64::from(t) - t1) / (t2 - t1);
        let w1 = 1.0 - w2;
        assert!((0.0..=1.0).contains(&w2), "t = {t}: w2 = {w2}");
        let a = pierce(s, f64::from(t), g.az[0], g.el[0]);
        let r_aa = cov(k, &a, &a);
        let r_a1 = tracks[n].iter().map(|p| cov(k, &a, p)).sum::<f64>() / tracks[n].len() as f64;
        let r_a2 =
            tracks[n + 1].iter().map(|p| cov(k, &a, p)).sum::<f64>() / tracks[n + 1].len() as f64;
        let r_12 = match cycle_cache {
            Some((c, v)) if c == n => v,
            _ => {
                let v = mean_cov(&tracks[n], &tracks[n + 1]);
                cycle_cache = Some((n, v));
                v
            }
        };
        let (r_11, r_22) = (within[n], within[n + 1]);
        // Var(A - w1 C1 - w2 C2), path m^2, written with covariances to keep the sqrt(sec Z)
        // of each line of sight (the sigma^2 terms cancel up to (m_a - sum w_i m_i)^2).
        let var = r_aa - 2.0 * (w1 * r_a1 + w2 * r_a2)
            + w1 * w1 * r_11
            + w2 * w2 * r_22
            + 2.0 * w1 * w2 * r_12;
        gaussian.add(bin, 0, var);
        let h2 = hi_path * hi_path;
        let var_x = h2 * (r_aa - 2.0 * r_a1 + r_11);
        let var_y = h2 * (r_11 - 2.0 * r_12 + r_22);
        let cov_xy = h2 * (r_a2 - r_a1 - r_12 + r_11);
        wrapped.add(bin, 0, wrapped_residual_ms(grid, var_x, var_y, cov_xy, w2));
        skip_expected.add(bin, 0, skip_probability(grid, var_y));
    }
    [gaussian, wrapped, skip_expected]
}

/// (b) The phase-referencing residual of eq 4-5 (two 20-s calibrator scans interpolated to
/// the target second) against its expectation from the structure function and the real
/// pierce geometry, per elevation bin; and its ratio to eq 3-5.
///
/// For a target second t of target scan n, with A the target phase and C_1, C_2 the phases
/// of calibrator scans n and n+1 averaged over their seconds, and w_2 = (t - t_1)/(t_2 - t_1),
/// w_1 = 1 - w_2 (t_i the scan centres), the residual is A - w_1 C_1 - w_2 C_2, of variance
/// sum_i w_i Dbar(a, c_i) - w_1 w_2 Dbar(c_1, c_2) - sum_i w_i^2 Dbar(c_i, c_i) / 2 (Dbar: the
/// structure function averaged over the scans' seconds; the last term is the smoothing within a
/// scan). This holds as long as the phases are small: at 8.4 GHz. At 43 GHz the calibrator
/// phase moves by ~100 deg (RMS) between scans 60 s apart, so Phi_adj of eq 4-5 often takes
/// the step the wrong way round (|C_2 - C_1| > pi, a cycle skip, an error of 2 pi w_2 in
/// Phi_cal), which the same Gaussian statistics predict: E[wrap(X - w_2 wrap(Y))^2] with
/// X = A - C_1, Y = C_2 - C_1.
#[test]
fn phase_referencing_residual_follows_the_structure_function() {
    let e = ensemble();
    let s = &e.s;
    let grid = normal_grid();
    let hi_path = TAU * s.sky_frequency_hz / C;
    let lo_path = TAU * LOW_HZ / C;
    // The calibrated seconds are the same for every seed and both frequencies (the flags
    // depend on the geometry only).
    let times: Vec<u32> = e.runs[0].residual[0].iter().map(|r| r.0).collect();
    for run in &e.runs {
        for r in &run.residual {
            assert!(r.iter().map(|r| r.0).eq(times.iter().copied()));
        }
    }
    let bins: Vec<Option<usize>> = times
        .iter()
        .map(|&t| bin_of(e.sights[t as usize].el[0]))
        .collect();
    let [gaussian, wrapped, skip_expected] =
        expectations(e, &Kolmogorov::new(s), &grid, &times, &bins);
    // Diagnostic only: the same with the structure function the simulation's spectrum fit has.
    let [gaussian_fit, wrapped_fit, skip_fit] =
        expectations(e, &Kolmogorov::fitted(s), &grid, &times, &bins);
    let mut paper = BinSums::new(1);
    for (&t, bin) in times.iter().zip(&bins) {
        if let Some(bin) = *bin {
            let el = e.sights[t as usize].el[0];
            paper.add(bin, 0, eq_3_5(s, PI / 2.0 - el).powi(2));
        }
    }
    let seeds = e.runs.len();
    let mut measured = [BinSums::new(seeds), BinSums::new(seeds)];
    let mut skips = BinSums::new(seeds);
    let ratio_hz = s.sky_frequency_hz / LOW_HZ;
    for (seed, run) in e.runs.iter().enumerate() {
        for ((hi, lo), bin) in run.residual[0].iter().zip(&run.residual[1]).zip(&bins) {
            if let Some(bin) = *bin {
                measured[0].add(bin, seed, hi.1 * hi.1);
                measured[1].add(bin, seed, lo.1 * lo.1);
                // A cycle skip: the 43-GHz residual departs from the (skip-free) 8.4-GHz one
                // scaled to 43 GHz by 2 pi w2 (at least 2 rad here); otherwise they agree to
                // the small difference between a vector and a linear scan average.
                let skipped = wrap(hi.1 - ratio_hz * lo.1).abs() > PI / 2.0;
                skips.add(bin, seed, if skipped { 1.0 } else { 0.0 });
            }
        }
    }
    println!("(b) phase-referencing residual (eq 4-5), {seeds} seeds; RMS in deg");
    println!(
        "  elevation  seconds | 8.4 GHz: measured expected meas/exp (1 sigma) meas/eq3-5 | 43 GHz: measured expected(2 pi) meas/exp (1 sigma) meas/eq3-5 [no-skip expected / eq3-5] | skips measured expected"
    );
    let mut checked = 0;
    let (mut skip_total, mut skip_expected_total, mut n_total) = (0.0, 0.0, 0u64);
    for (bin, &(lo, hi)) in BINS.iter().enumerate() {
        let (ms_lo, err_lo, n) = measured[1].mean_and_error(bin);
        if n < 600 * seeds as u64 {
            println!("  {lo:.0}-{hi:.0} deg: only {n} samples, not checked");
            continue;
        }
        let (ms_hi, err_hi, _) = measured[0].mean_and_error(bin);
        let (rms_lo, rms_hi) = (ms_lo.sqrt(), ms_hi.sqrt());
        let g = gaussian.mean_and_error(bin).0.sqrt();
        let (exp_lo, exp_hi_gauss) = (lo_path * g, hi_path * g);
        let exp_hi = wrapped.mean_and_error(bin).0.sqrt();
        let p_hi = paper.mean_and_error(bin).0.sqrt();
        let p_lo = p_hi / ratio_hz;
        let (skip, skip_err, _) = skips.mean_and_error(bin);
        let skip_exp = skip_expected.mean_and_error(bin).0;
        let fit_lo = lo_path * gaussian_fit.mean_and_error(bin).0.sqrt();
        let fit_hi = wrapped_fit.mean_and_error(bin).0.sqrt();
        let fit_skip = skip_fit.mean_and_error(bin).0;
        println!(
            "  {lo:.0}-{hi:.0} deg  {:6} | {:5.2} {:5.2} {:.3} ({:.3}) {:.3} | {:5.1} {:5.1} {:.3} ({:.3}) {:.3} [{:.3}] | {:.3} ({:.3}) {:.3}",
            n / seeds as u64,
            rms_lo.to_degrees(),
            exp_lo.to_degrees(),
            rms_lo / exp_lo,
            0.5 * err_lo / ms_lo,
            rms_lo / p_lo,
            rms_hi.to_degrees(),
            exp_hi.to_degrees(),
            rms_hi / exp_hi,
            0.5 * err_hi / ms_hi,
            rms_hi / p_hi,
            exp_hi_gauss / p_hi,
            skip,
            skip_err,
            skip_exp,
        );
        println!(
            "      with the simulation's fitted D: 8.4 GHz meas/exp {:.3}, 43 GHz meas/exp {:.3}, skips expected {:.3}",
            rms_lo / fit_lo,
            rms_hi / fit_hi,
            fit_skip
        );
        // 8.4 GHz: the phases stay small (residual < 10 deg RMS, the calibrator's step between
        // scans below pi by > 8 sigma), so the Gaussian expectation is the whole story.
        // Tolerance 25 %: the seed-to-seed sampling error printed above (~3 % per bin), the
        // spectrum fit of eqs 3-2..3-4 (~2 % at these separations) and margin.
        assert!(
            (rms_lo / exp_lo - 1.0).abs() < 0.25,
            "{lo}-{hi} deg, 8.4 GHz: measured {rms_lo} rad vs expected {exp_lo} rad"
        );
        // 43 GHz against the expectation that includes the cycle skips. Tolerance 25 %: the
        // sampling error is larger here (~4-7 %, the skips are rare large errors), and the
        // vector average of a scan whose phases spread by a few tens of degrees is not exactly
        // the linear mean assumed.
        assert!(
            (rms_hi / exp_hi - 1.0).abs() < 0.25,
            "{lo}-{hi} deg, 43 GHz: measured {rms_hi} rad vs expected {exp_hi} rad"
        );
        // Interpolating between two scans beats eq 3-5's single point half a cycle away.
        assert!(rms_lo / p_lo < 1.0 && rms_hi / p_hi < 1.0);
        checked += 1;
        skip_total += skip * n as f64;
        skip_expected_total += skip_exp * n as f64;
        n_total += n;
    }
    assert!(checked >= 3, "only {checked} elevation bins had data");
    // The cycle skips happen as often as the Gaussian statistics of the calibrator's step say.
    // Tolerance 20 %: a few thousand skips in all, but they come in runs of a whole target
    // scan (20 s) and cluster in time with the screen; the pooled seed-to-seed error is ~5 %.
    let (skip, skip_exp) = (
        skip_total / n_total as f64,
        skip_expected_total / n_total as f64,
    );
    println!("  all checked bins: skip fraction {skip:.4}, expected {skip_exp:.4}");
    assert!(
        (skip / skip_exp - 1.0).abs() < 0.2,
        "cycle skips: {skip} measured vs {skip_exp} expected"
    );
}
