//! Robust weighting, in CASA's Briggs convention and AIPS IMAGR's ROBUST convention:
//! the limits (robust -> -large is uniform, -> +large is natural), the trend in between,
//! and a small uv set whose weights are worked out here from each documented formula.

mod common;

use std::collections::HashMap;

use common::*;
use imager::{ImageProducts, Imager, ImagerError, Visibility, Weighting};
use num_complex::Complex64;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

fn run(vis: &[Visibility], weighting: Weighting) -> ImageProducts {
    let mut imager = Imager::new(config(weighting, 0)).expect("config");
    imager.add_all(vis);
    imager.finish().expect("image")
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Sparse long baselines, dense short ones, unequal weights, two sources: the three
/// schemes give clearly different images.
fn mixed_coverage() -> Vec<Visibility> {
    let mut uv = tracks(5, 12, 60, 5.0e9);
    uv.extend(tracks(6, 30, 300, 1.0e9));
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let w: Vec<f64> = (0..uv.len()).map(|_| 0.2 + rng.random::<f64>()).collect();
    let sources = [
        Source {
            flux: 1.0,
            dx_pix: 3.3,
            dy_pix: -2.1,
        },
        Source {
            flux: 0.4,
            dx_pix: -20.0,
            dy_pix: 11.5,
        },
    ];
    visibilities(&uv, &sources, &w)
}

fn both(robust: f64) -> [Weighting; 2] {
    [
        Weighting::Briggs { robust },
        Weighting::AipsRobust { robust },
    ]
}

#[test]
fn large_robustness_is_natural_and_large_negative_is_uniform() {
    let vis = mixed_coverage();
    let natural = run(&vis, Weighting::Natural);
    let uniform = run(&vis, Weighting::Uniform);
    // The two limits themselves differ, so agreeing with one is not agreeing with both.
    assert!(max_abs_diff(&natural.dirty_beam, &uniform.dirty_beam) > 0.05);
    for scheme in both(10.0) {
        let im = run(&vis, scheme);
        let d = max_abs_diff(&im.dirty_beam, &natural.dirty_beam)
            .max(max_abs_diff(&im.dirty, &natural.dirty));
        assert!(d < 1e-8, "{scheme:?} differs from natural by {d:e}");
    }
    for scheme in both(-10.0) {
        let im = run(&vis, scheme);
        let d = max_abs_diff(&im.dirty_beam, &uniform.dirty_beam)
            .max(max_abs_diff(&im.dirty, &uniform.dirty));
        assert!(d < 1e-8, "{scheme:?} differs from uniform by {d:e}");
    }
}

#[test]
fn the_beam_grows_from_uniform_to_natural_as_robustness_rises() {
    let vis = mixed_coverage();
    let area = |w: Weighting| {
        let b = run(&vis, w).restoring_beam;
        b.major_rad * b.minor_rad
    };
    let (uni, nat) = (area(Weighting::Uniform), area(Weighting::Natural));
    for make in [
        |r| Weighting::Briggs { robust: r },
        |r| Weighting::AipsRobust { robust: r },
    ] {
        let areas: Vec<f64> = [-2.0, 0.0, 2.0].iter().map(|&r| area(make(r))).collect();
        println!("uniform {uni:.3e}, {areas:?}, natural {nat:.3e}");
        assert!(uni < areas[0] && areas[0] < areas[1] && areas[1] < areas[2] && areas[2] < nat);
    }
}

/// Five records near the centre of the uv plane: two share a cell, a third
/// falls in that cell's Hermitian partner cell (so its partner shares the cell too).
fn hand_set() -> Vec<Visibility> {
    let du = du();
    [
        (3.1, 0.2, 1.0),
        (2.8, -0.1, 3.0),
        (-3.2, 0.3, 2.0),
        (0.4, 5.1, 2.0),
        (7.0, -4.2, 0.5),
    ]
    .iter()
    .map(|&(cu, cv, w)| Visibility {
        u_lambda: cu * du,
        v_lambda: cv * du,
        vis: Complex64::new(1.0, 0.0),
        weight: w,
    })
    .collect()
}

/// The weights of the records by the documented formulas, computed over every sample of
/// the uv plane: each record and its Hermitian partner, each put in its nearest cell.
fn documented_weights(vis: &[Visibility], scheme: Weighting) -> Vec<f64> {
    let du = du();
    let cell = |u: f64, v: f64| ((u / du).round() as i64, (v / du).round() as i64);
    let samples: Vec<((i64, i64), f64)> = vis
        .iter()
        .flat_map(|r| {
            [
                (cell(r.u_lambda, r.v_lambda), r.weight),
                (cell(-r.u_lambda, -r.v_lambda), r.weight),
            ]
        })
        .collect();
    let mut sums: HashMap<(i64, i64), f64> = HashMap::new();
    for &(k, w) in &samples {
        *sums.entry(k).or_default() += w;
    }
    let local = |r: &Visibility| sums[&cell(r.u_lambda, r.v_lambda)];
    match scheme {
        // CASA: w_i = omega_i / (1 + W_k f^2), f^2 = (5 10^-R)^2 / (sum_k W_k^2 / sum_i omega_i).
        Weighting::Briggs { robust } => {
            let sum_wk2: f64 = sums.values().map(|w| w * w).sum();
            let sum_omega: f64 = samples.iter().map(|s| s.1).sum();
            let f2 = (5.0 * 10f64.powf(-robust)).powi(2) / (sum_wk2 / sum_omega);
            vis.iter()
                .map(|r| r.weight / (1.0 + local(r) * f2))
                .collect()
        }
        // AIPS: WT = W_i / ([sum W_j] + S), S = 10^ROBUST <[sum W_j]> / 5, < > the average
        // of the local sums over all visibilities.
        Weighting::AipsRobust { robust } => {
            let mean_local = samples.iter().map(|s| sums[&s.0]).sum::<f64>() / samples.len() as f64;
            let s = 10f64.powf(robust) * mean_local / 5.0;
            vis.iter().map(|r| r.weight / (local(r) + s)).collect()
        }
        Weighting::Uniform => vis.iter().map(|r| r.weight / local(r)).collect(),
        Weighting::Natural => vis.iter().map(|r| r.weight).collect(),
    }
}

/// Direct-sum dirty beam at pixel (i, j) with the given imaging weights (the partners add
/// the same cosine and the same weight).
fn dft_beam(vis: &[Visibility], w: &[f64], i: usize, j: usize) -> f64 {
    let l = (i as f64 - (N / 2) as f64) * PIXEL_RAD;
    let m = (j as f64 - (N / 2) as f64) * PIXEL_RAD;
    let num: f64 = vis
        .iter()
        .zip(w)
        .map(|(r, w)| w * (2.0 * PI * (r.u_lambda * l + r.v_lambda * m)).cos())
        .sum();
    num / w.iter().sum::<f64>()
}

#[test]
fn a_hand_set_gets_the_documented_weights() {
    let vis = hand_set();
    // The cell sums by hand: (3, 0) and its partner (-3, 0) hold 1 + 3 + 2 = 6, (0, 5) 2,
    // (7, -4) 0.5. CASA, R = 0: sum_k W_k^2 = 2 (36 + 4 + 0.25) = 80.5 over 17 of weight,
    // f^2 = 25 / (80.5 / 17); AIPS, ROBUST = 0: <W> = (6 * 6 + 2 * 2 + 2 * 0.5) / 10 = 4.1,
    // S = 0.82.
    let f2 = 25.0 / (80.5 / 17.0);
    let casa = documented_weights(&vis, Weighting::Briggs { robust: 0.0 });
    let by_hand = [6.0, 6.0, 6.0, 2.0, 0.5];
    for ((w, r), wk) in casa.iter().zip(&vis).zip(by_hand) {
        assert!((w - r.weight / (1.0 + wk * f2)).abs() < 1e-12);
    }
    let aips = documented_weights(&vis, Weighting::AipsRobust { robust: 0.0 });
    for ((w, r), wk) in aips.iter().zip(&vis).zip(by_hand) {
        assert!((w - r.weight / (wk + 0.82)).abs() < 1e-12);
    }
    for robust in [-1.0, 0.0, 0.5, 2.0] {
        for scheme in both(robust) {
            let w = documented_weights(&vis, scheme);
            let im = run(&vis, scheme);
            let mut err = 0.0f64;
            for j in N / 4..3 * N / 4 {
                for i in N / 4..3 * N / 4 {
                    let d = im.dirty_beam[j * N + i] - dft_beam(&vis, &w, i, j);
                    err = err.max(d.abs());
                }
            }
            println!("{scheme:?}: weights {w:.4?}, max |beam - DFT| {err:.2e}");
            assert!(err < 1e-5, "{scheme:?}: {err:e}");
        }
    }
    // The two conventions are not the same rule.
    let d: f64 = casa
        .iter()
        .zip(&aips)
        .map(|(a, b)| (a / casa[0] - b / aips[0]).abs())
        .sum();
    assert!(d > 0.05, "{d}");
}

#[test]
fn robustness_out_of_range_is_refused() {
    for robust in [f64::NAN, f64::INFINITY, 20.5, -21.0] {
        for scheme in both(robust) {
            let err = Imager::new(config(scheme, 0)).expect_err("refused");
            assert!(matches!(err, ImagerError::BadRobust { .. }), "{err}");
        }
    }
}
