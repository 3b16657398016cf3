//! MultiView (Rioja et al. 2017, AJ 153, 105) against independent expectations.
//!
//! 1. A noiseless, atmosphere-only field whose phase is exactly linear across the sky, with
//!    rates that wrap it many times: observed through the configured MultiView cycle (scans
//!    at their times, slews from the slew model), connected and fitted, the plane removes it
//!    at the target to rounding; ordinary phase referencing to the nearest calibrator on the
//!    same scans leaves exactly the separation term `g . x_nearest`.
//! 2. A Kolmogorov screen (the stations crate's, eqs 3-2..3-4) sampled at the calibrators'
//!    and the target's pierce points: the variance of the plane's residual at the target
//!    against the expectation from the structure function, `-1/2 sum_ij c_i c_j D(|x_i - x_j|)`
//!    with `c = (1, -w_1, -w_2, -w_3)` and `w` the target's barycentric coordinates in the
//!    pierce triangle, solved here by Cramer's rule, and `D` eq 3-2 re-implemented here (all
//!    separations are below the inner scale). The same for ordinary referencing to the
//!    nearest calibrator, `D(rho_nearest)`.

use std::f64::consts::PI;

use aris::config::load_text;
use calibrator::multiview::{MultiView, MultiViewConfig, PlaneWeights, ScanPhase};
use pipeline::settings::MultiViewSettings;
use recordings::multiview::MultiViewSource;

fn wrap(phi: f64) -> f64 {
    phi.sin().atan2(phi.cos())
}

/// The issue's configuration: three calibrators at 1.5, 1.2 and 1.8 deg, the issue's cycle.
fn issue_settings() -> (MultiViewSettings, u32) {
    let (s, _) = load_text(
        "[observation]\nduration = \"1 h\"\n[multiview]\nenabled = true\n\
         cycle = [ \"target\", \"c1\", \"target\", \"c2\", \"target\", \"c3\" ]\n",
        "the test configuration",
    )
    .unwrap();
    let d = s.duration_s;
    (s.multiview.expect("on"), d)
}

/// The linear field of one antenna at time t: phase = a + g_e l + g_n m, each coefficient
/// linear in time (so that interpolation in time between scans is exact too).
#[derive(Clone, Copy)]
struct LinearField {
    a: (f64, f64),
    g_east: (f64, f64),
    g_north: (f64, f64),
}

impl LinearField {
    fn phase(&self, t: f64, (l, m): (f64, f64)) -> f64 {
        (self.a.0 + self.a.1 * t)
            + (self.g_east.0 + self.g_east.1 * t) * l
            + (self.g_north.0 + self.g_north.1 * t) * m
    }
}

/// The vector average of exp(i phase) over the scan's seconds: its phase and centre.
fn scan_average(seconds: std::ops::Range<u32>, phase: impl Fn(f64) -> f64) -> (f64, f64) {
    let (mut re, mut im, mut tsum, mut n) = (0.0, 0.0, 0.0, 0.0);
    for t in seconds {
        let p = phase(f64::from(t));
        re += p.cos();
        im += p.sin();
        tsum += f64::from(t);
        n += 1.0;
    }
    (im.atan2(re), tsum / n)
}

#[test]
fn a_linear_field_is_removed_to_rounding_and_ordinary_referencing_keeps_the_separation_term() {
    let (mv, duration_s) = issue_settings();
    let offsets: Vec<(f64, f64)> = mv.calibrators.iter().map(|c| c.offset_rad()).collect();
    let solver = MultiView::new(MultiViewConfig {
        offsets_rad: offsets.clone(),
        max_gap_s: mv.max_gap_s,
        max_jump_rad: mv.max_jump_rad,
    })
    .unwrap();
    // c2, 1.2 deg away, is the nearest.
    assert_eq!(solver.nearest(), 1);
    let deg = PI / 180.0;
    // Three antennas' fields: common-mode rates of 3-6 mrad/s (tens of turns in an hour),
    // gradients of 0.3-0.6 rad per degree that turn over the hour.
    let fields = [
        LinearField {
            a: (0.4, 3e-3),
            g_east: (0.3 / deg, 1e-4 / deg),
            g_north: (-0.5 / deg, 0.0),
        },
        LinearField {
            a: (-2.0, -6e-3),
            g_east: (-0.6 / deg, 2e-4 / deg),
            g_north: (0.2 / deg, -1e-4 / deg),
        },
        LinearField {
            a: (3.0, 4.5e-3),
            g_east: (0.0, -1e-4 / deg),
            g_north: (0.4 / deg, 0.0),
        },
    ];
    let scans = mv.cycle.scans_within(duration_s);
    let mut worst_mv: f64 = 0.0;
    let mut worst_pr: f64 = 0.0;
    let mut corrected = 0;
    let mut largest_term: f64 = 0.0;
    for (antenna, f) in fields.iter().enumerate() {
        let mut phases = Vec::new();
        let mut target_seconds = Vec::new();
        for (source, seconds) in &scans {
            match *source {
                MultiViewSource::Target => target_seconds.extend(seconds.clone().map(f64::from)),
                MultiViewSource::Calibrator(k) => {
                    let x = offsets[usize::from(k)];
                    let (phase_rad, t_centre_s) =
                        scan_average(seconds.clone(), |t| wrap(f.phase(t, x)));
                    phases.push(ScanPhase {
                        calibrator: usize::from(k),
                        t_centre_s,
                        phase_rad,
                    });
                }
            }
        }
        for sol in solver.solve(&phases, &target_seconds) {
            let truth = f.phase(sol.t_s, (0.0, 0.0));
            let Ok(plane) = &sol.plane else {
                // Only the first and last target scans lack calibrator scans on both sides.
                assert!(
                    sol.t_s < f64::from(mv.cycle.cycle_s)
                        || sol.t_s > f64::from(duration_s - mv.cycle.cycle_s),
                    "antenna {antenna} at {} s: {}",
                    sol.t_s,
                    sol.plane.unwrap_err()
                );
                continue;
            };
            corrected += 1;
            assert_eq!(plane.calibrators, 3);
            worst_mv = worst_mv.max(wrap(truth - plane.phase_rad).abs());
            // The gradient too.
            let g = f.g_east.0 + f.g_east.1 * sol.t_s;
            assert!((plane.gradient_east - g).abs() < 1e-6 * g.abs().max(1.0 / deg));
            // Ordinary referencing to c2 leaves -(g . x_2).
            let nearest = sol.nearest_rad.expect("c2 brackets every corrected time");
            let separation_term = f.phase(sol.t_s, offsets[1]) - truth;
            worst_pr = worst_pr.max(wrap(truth - nearest + separation_term).abs());
            largest_term = largest_term.max(separation_term.abs());
        }
    }
    // What ordinary referencing leaves is not small.
    assert!(
        largest_term > 0.3,
        "separation term up to {largest_term} rad"
    );
    assert!(corrected > 2000, "{corrected} target seconds corrected");
    assert!(worst_mv < 1e-9, "MultiView residual {worst_mv} rad");
    assert!(
        worst_pr < 1e-9,
        "ordinary referencing minus the separation term {worst_pr} rad"
    );
}

/// Eq 3-2 below the inner scale: D(rho) = C^2 rho^(5/3), C^2 = C_n^2 1.4 H_s (eq 3-5),
/// C_n = C_w 1e-7 m^-1/3 (eq 3-7).
fn structure_m2(c_w: f64, h_s: f64, rho: f64) -> f64 {
    let c_n = c_w * 1e-7;
    c_n * c_n * 1.4 * h_s * rho.powf(5.0 / 3.0)
}

/// The target's barycentric coordinates in the triangle of `p` (the target at 0), by
/// Cramer's rule on w1 p1 + w2 p2 + w3 p3 = 0, w1 + w2 + w3 = 1.
fn barycentric(p: &[(f64, f64); 3]) -> [f64; 3] {
    let area = |a: (f64, f64), b: (f64, f64), c: (f64, f64)| {
        (b.0 - a.0) * (c.1 - a.1) - (c.0 - a.0) * (b.1 - a.1)
    };
    let o = (0.0, 0.0);
    let total = area(p[0], p[1], p[2]);
    [
        area(o, p[1], p[2]) / total,
        area(p[0], o, p[2]) / total,
        area(p[0], p[1], o) / total,
    ]
}

#[test]
fn the_plane_residual_on_a_kolmogorov_screen_follows_the_structure_function() {
    use stations::troposphere::{PiercePlan, TroposphereParams, TroposphereScreen};
    let (mv, _) = issue_settings();
    // The paper's screen (C_w = 2, H_w = H_s = 1 km), on a 2-m grid so that the shortest
    // pierce separation (21 m) is ten cells.
    let params = TroposphereParams {
        grid_spacing_m: 2.0,
        ..TroposphereParams::paper_default(2.0)
    };
    // A source near the zenith: the line of sight at offset x pierces the screen at H_w x.
    let pierce: Vec<(f64, f64)> = mv
        .calibrators
        .iter()
        .map(|c| {
            let (l, m) = c.offset_rad();
            (params.screen_height_m * l, params.screen_height_m * m)
        })
        .collect();
    let tri = [pierce[0], pierce[1], pierce[2]];
    let w_hand = barycentric(&tri);
    let fit = PlaneWeights::new(&pierce).unwrap();
    // Expectations: c = (1, -w) over the points (target, c1, c2, c3).
    let points = [(0.0, 0.0), tri[0], tri[1], tri[2]];
    let c = [1.0, -w_hand[0], -w_hand[1], -w_hand[2]];
    let d = |a: (f64, f64), b: (f64, f64)| {
        structure_m2(
            params.c_w,
            params.scale_height_m,
            (a.0 - b.0).hypot(a.1 - b.1),
        )
    };
    let mut expected_mv = 0.0;
    for i in 0..4 {
        for j in 0..4 {
            expected_mv -= 0.5 * c[i] * c[j] * d(points[i], points[j]);
        }
    }
    let expected_pr = d((0.0, 0.0), tri[1]);
    // The ensemble: seeds x times 10 s apart (the screen moves 100 m between them).
    const SEEDS: u64 = 24;
    const TIMES: u32 = 120;
    let mut plan = PiercePlan::new();
    for i in 0..TIMES {
        for p in points {
            plan.push_offset(f64::from(i) * 10.0, p.0, p.1);
        }
    }
    let (mut per_seed_mv, mut per_seed_pr) = (Vec::new(), Vec::new());
    for seed in 0..SEEDS {
        let screen = TroposphereScreen::generate(&params, &plan, 1000 + seed).unwrap();
        let (mut smv, mut spr) = (0.0, 0.0);
        for i in 0..TIMES {
            let t = f64::from(i) * 10.0;
            let s: Vec<f64> = points
                .iter()
                .map(|p| screen.zenith_path_m(t, p.0, p.1))
                .collect();
            let plane: f64 = fit.at_target.iter().zip(&s[1..]).map(|(w, v)| w * v).sum();
            smv += (s[0] - plane).powi(2);
            spr += (s[0] - s[2]).powi(2);
        }
        per_seed_mv.push(smv / f64::from(TIMES));
        per_seed_pr.push(spr / f64::from(TIMES));
    }
    let mean_and_error = |v: &[f64]| {
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
        (m, (var / n).sqrt())
    };
    let (mv_mean, mv_err) = mean_and_error(&per_seed_mv);
    let (pr_mean, pr_err) = mean_and_error(&per_seed_pr);
    eprintln!(
        "plane residual {:.4e} +- {:.1e} m^2 (expected {:.4e}); nearest {:.4e} +- {:.1e} (expected {:.4e})",
        mv_mean, mv_err, expected_mv, pr_mean, pr_err, expected_pr
    );
    // The library's weights are the barycentric ones.
    for (a, b) in fit.at_target.iter().zip(w_hand) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    // Within three ensemble errors, plus 3 % for the fitted spectrum's rounding of eq 3-2.
    for (name, m, e, x) in [
        ("plane", mv_mean, mv_err, expected_mv),
        ("nearest", pr_mean, pr_err, expected_pr),
    ] {
        assert!(
            (m - x).abs() < 3.0 * e + 0.03 * x,
            "{name}: {m:.4e} +- {e:.1e} against {x:.4e}"
        );
        assert!(
            e < 0.1 * x,
            "{name}: the ensemble error {e:.1e} is too large to test"
        );
    }
    assert!(mv_mean < 0.5 * pr_mean);
}

/// The preset `multiview-vlba-1.6ghz` over the built-in default.
fn vlba_preset() -> aris::config::Settings {
    aris::config::load(&aris::config::Sources {
        presets: &["multiview-vlba-1.6ghz".to_string()],
        file: None,
    })
    .unwrap()
    .0
}

/// 3. The published trend (Rioja et al. 2017): at 1.6 GHz on the VLBA, with a 1.2-1.8 deg
///    calibrator triangle, MultiView recovers coherence that ordinary phase referencing to the
///    nearest calibrator loses to the ionosphere, on the same lines of sight (the preset
///    `multiview-vlba-1.6ghz`, 1 h: table 4-1's 6-TECU per-pass VTEC error, whose sec Z_F
///    mapping is a phase gradient of radians across the field at 1.6 GHz; calibrator position
///    errors off, so that the offsets are the ionosphere's). The expectation is the trend:
///    coherence at least doubled, residual RMS and astrometric offset smaller.
#[test]
fn at_1_6_ghz_multiview_removes_the_ionospheres_gradient_that_ordinary_referencing_keeps() {
    let preset = vlba_preset();
    // The preset, an hour long, position errors off.
    let s = aris::config::Settings {
        duration_s: 3600,
        multiview: preset.multiview.clone().map(|mut m| {
            m.position_error_sigma_rad = 0.0;
            m
        }),
        ..preset
    };
    let run = pipeline::multiview::simulate_multiview(&s).unwrap();
    let uas = 180.0 / PI * 3600.0 * 1e6;
    let (m, p) = (&run.multiview, &run.nearest);
    eprintln!("{}", aris::report::multiview_text(&run));
    assert!(
        m.corrected > 10_000 && p.corrected > 10_000,
        "{} {}",
        m.corrected,
        p.corrected
    );
    assert!(
        m.coherence > p.coherence,
        "{} vs {}",
        m.coherence,
        p.coherence
    );
    assert!(
        m.coherence > 2.0 * p.coherence,
        "{} vs {}",
        m.coherence,
        p.coherence
    );
    assert!(
        m.residual_rms_rad < p.residual_rms_rad,
        "{} vs {} rad",
        m.residual_rms_rad,
        p.residual_rms_rad
    );
    let off = |f: &pipeline::multiview::MethodFigures| f.offset_rad.0.hypot(f.offset_rad.1) * uas;
    assert!(off(m) < off(p), "{} vs {} uas", off(m), off(p));
    // A gradient series per antenna (against the reference antenna); at this start time the
    // sources are low for some antennas (MK, KP, OV, FD, PT have a calibrator or the
    // target below the 20-deg limit for part of the hour), the others are solved over nearly
    // all of the 1280 target seconds.
    assert_eq!(run.gradients.len(), 9);
    let full = run
        .gradients
        .iter()
        .filter(|g| g.points.len() > 1000)
        .count();
    assert!(
        full >= 4,
        "{full} of 9 antennas with gradients over the hour"
    );
}

/// 4. The astrometric offset against what the plane predicts: with the atmosphere off and
///    only the calibrators' drawn a priori position errors `e_k`, each calibrator's phase is
///    `-2 pi u . e_k`, so the plane puts the target at `-sum w_k e_k` and ordinary
///    referencing at `-e_nearest`, independently of the phases' sizes. The position the
///    residual baseline phases give must be that, to the least-squares fit's rounding.
#[test]
fn the_astrometric_offset_is_what_the_plane_makes_of_the_position_errors() {
    let preset = vlba_preset();
    let mut s = aris::config::Settings {
        duration_s: 3600,
        ionosphere: None,
        ..preset
    };
    s.troposphere.enabled = false;
    let run = pipeline::multiview::simulate_multiview(&s).unwrap();
    let e = &run.position_errors_rad;
    // 0.3 mas per axis, drawn: not zero.
    assert!(e.iter().all(|x| x.0 != 0.0 && x.1 != 0.0), "{e:?}");
    // The prediction, from barycentric weights computed here.
    let mv = s.multiview.as_ref().unwrap();
    let pierce: Vec<(f64, f64)> = mv.calibrators.iter().map(|c| c.offset_rad()).collect();
    let w = barycentric(&[pierce[0], pierce[1], pierce[2]]);
    let expected = (
        -(w[0] * e[0].0 + w[1] * e[1].0 + w[2] * e[2].0),
        -(w[0] * e[0].1 + w[1] * e[1].1 + w[2] * e[2].1),
    );
    let uas = 180.0 / PI * 3600.0 * 1e6;
    for (name, got, want) in [
        ("MultiView", run.multiview.offset_rad, expected),
        ("nearest", run.nearest.offset_rad, (-e[1].0, -e[1].1)),
    ] {
        let miss = (got.0 - want.0).hypot(got.1 - want.1) * uas;
        assert!(
            miss < 0.01,
            "{name}: ({:.3}, {:.3}) against ({:.3}, {:.3}) uas",
            got.0 * uas,
            got.1 * uas,
            want.0 * uas,
            want.1 * uas
        );
    }
    let p = run.multiview.predicted_rad;
    assert!((p.0 - expected.0).abs() * uas < 1e-9 && (p.1 - expected.1).abs() * uas < 1e-9);
}
