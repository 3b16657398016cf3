//! Eq 5-1 fitting and extrapolation recover synthetic Gaussian sources. The synthetic
//! visibilities are made here from the equation as printed in the paper, independently of the
//! crate.

use catalogues::{
    BandFluxes, ExtrapolationConfig, Flux, Source, VisibilityPoint, fit_band, predict,
};

const C: f64 = 299_792_458.0;
const MAS: f64 = std::f64::consts::PI / 180.0 / 3600.0 / 1000.0;

/// S(nu, B) = S0 exp(-2 (pi nu B delta / c)^2), eq 5-1 as printed.
fn gaussian(s0: f64, nu: f64, b: f64, delta: f64) -> f64 {
    s0 * (-2.0 * (std::f64::consts::PI * nu * b * delta / C).powi(2)).exp()
}

struct Synthetic {
    s0_x: f64,
    delta_x: f64,
    alpha: f64,
    beta: f64,
}

impl Synthetic {
    const NU_S: f64 = 2.2e9;
    const NU_X: f64 = 8.4e9;
    fn s0(&self, nu: f64) -> f64 {
        self.s0_x * (nu / Self::NU_X).powf(-self.beta)
    }
    fn delta(&self, nu: f64) -> f64 {
        self.delta_x * (nu / Self::NU_X).powf(-self.alpha)
    }
    fn band(&self, nu: f64, baselines: &[f64]) -> BandFluxes {
        BandFluxes {
            frequency_hz: nu,
            points: baselines
                .iter()
                .map(|&b| VisibilityPoint {
                    baseline_m: b,
                    flux: Flux::Measured(gaussian(self.s0(nu), nu, b, self.delta(nu))),
                })
                .collect(),
        }
    }
    fn source(&self, baselines: &[f64], with_s: bool) -> Source {
        let mut bands = vec![self.band(Self::NU_X, baselines)];
        if with_s {
            bands.insert(0, self.band(Self::NU_S, baselines));
        }
        Source {
            name: "synthetic".into(),
            aliases: vec![],
            ra_rad: 0.0,
            dec_rad: 0.0,
            ra_error_mas: None,
            dec_error_mas: None,
            bands,
            line: 1,
        }
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

const CASES: [Synthetic; 4] = [
    Synthetic {
        s0_x: 0.35,
        delta_x: 0.2 * MAS,
        alpha: 0.8,
        beta: -0.2,
    },
    Synthetic {
        s0_x: 1.2,
        delta_x: 0.15 * MAS,
        alpha: 1.0,
        beta: 0.3,
    },
    Synthetic {
        s0_x: 0.05,
        delta_x: 0.12 * MAS,
        alpha: -0.4,
        beta: 0.7,
    },
    Synthetic {
        s0_x: 0.2,
        delta_x: 0.25 * MAS,
        alpha: 0.0,
        beta: 0.0,
    },
];

#[test]
fn one_band_fit_recovers_s0_and_delta() {
    // RFC style (total = zero baseline, unresolved at 8000 km), VLBA-list style (400 and
    // 5000 km) and an over-determined five-point band.
    for layout in [
        &[0.0, 8_000e3][..],
        &[400e3, 5_000e3],
        &[0.0, 1e6, 3e6, 5e6, 8e6],
    ] {
        for syn in &CASES {
            for nu in [Synthetic::NU_S, Synthetic::NU_X] {
                let fit = fit_band(&syn.band(nu, layout)).unwrap();
                assert!(rel(fit.s0_jy, syn.s0(nu)) < 1e-12, "{layout:?}");
                assert!(rel(fit.delta_rad, syn.delta(nu)) < 1e-10, "{layout:?}");
                assert!(!fit.from_limit && !fit.point_source);
            }
        }
    }
}

#[test]
fn extrapolation_recovers_alpha_beta_and_the_space_baseline_flux() {
    let cfg = ExtrapolationConfig::default();
    for syn in &CASES {
        let src = syn.source(&[0.0, 8_000e3], true);
        for nu in [22e9, 43e9, 8.4e9] {
            let p = predict(&src, nu, 25_000e3, &cfg).unwrap();
            assert!(rel(p.alpha.unwrap() + 10.0, syn.alpha + 10.0) < 1e-10);
            assert!(rel(p.beta.unwrap() + 10.0, syn.beta + 10.0) < 1e-10);
            assert!(rel(p.s0_jy, syn.s0(nu)) < 1e-12);
            assert!(rel(p.delta_rad, syn.delta(nu)) < 1e-10);
            let expect = gaussian(syn.s0(nu), nu, 25_000e3, syn.delta(nu));
            assert!(
                expect > 0.0 && rel(p.flux_jy, expect) < 1e-9,
                "{} vs {expect}",
                p.flux_jy
            );
            assert!(!p.high_band_only && !p.from_limit);
        }
    }
}

#[test]
fn without_s_band_only_the_x_band_estimate_and_without_x_none() {
    let cfg = ExtrapolationConfig::default();
    let syn = &CASES[0];
    let src = syn.source(&[0.0, 8_000e3], false);
    assert!(predict(&src, 22e9, 25_000e3, &cfg).is_none());
    let p = predict(&src, 8.4e9, 25_000e3, &cfg).unwrap();
    assert!(p.high_band_only);
    let expect = gaussian(syn.s0_x, 8.4e9, 25_000e3, syn.delta_x);
    assert!(rel(p.flux_jy, expect) < 1e-10);

    let mut s_only = syn.source(&[0.0, 8_000e3], true);
    s_only.bands.remove(1);
    assert!(predict(&s_only, 8.4e9, 25_000e3, &cfg).is_none());
}

#[test]
fn unresolved_above_total_is_a_point_source_and_limits_are_flagged() {
    let band = |tot: Flux, unres: Flux| BandFluxes {
        frequency_hz: 8.4e9,
        points: vec![
            VisibilityPoint {
                baseline_m: 0.0,
                flux: tot,
            },
            VisibilityPoint {
                baseline_m: 8_000e3,
                flux: unres,
            },
        ],
    };
    let f = fit_band(&band(Flux::Measured(0.018), Flux::Measured(0.022))).unwrap();
    assert!(f.point_source);
    assert_eq!(f.delta_rad, 0.0);
    assert_eq!(f.s0_jy, 0.018);
    let f = fit_band(&band(Flux::Measured(0.020), Flux::UpperLimit(0.014))).unwrap();
    assert!(f.from_limit && !f.point_source);
    assert!(fit_band(&band(Flux::Measured(0.0), Flux::Measured(0.01))).is_none());
}
