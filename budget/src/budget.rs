//! Evaluation of the whole budget for one set of inputs.

use serde::Serialize;

use crate::constants::DEG;
use crate::equations::*;
use crate::error::BudgetError;
use crate::inputs::{BaselineKind, BudgetInputs};
use crate::table_3_1::paper_table_3_1_deg;

/// One term of the budget: the full equation beside the paper's approximation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Term {
    /// Short key as in the paper's subscripts: `dtrp`, `dion`, `strp`, `sion`, `bl`, `ds`, `therm`.
    pub key: &'static str,
    /// What the term is.
    pub description: &'static str,
    /// The full equation evaluated, e.g. `"3-5"`.
    pub equation: &'static str,
    /// Full equation, rad.
    pub rad: f64,
    /// Full equation, deg.
    pub deg: f64,
    /// The paper's approximation, e.g. `"3-7"`.
    pub approximation_equation: &'static str,
    /// The paper's approximation, rad.
    pub approximation_rad: f64,
    /// The paper's approximation, deg.
    pub approximation_deg: f64,
    /// The value printed in table 3-1 (deg), when the frequency is one of its
    /// bands and the term is one of its rows; the table is for a space baseline.
    pub paper_table_deg: Option<f64>,
}

impl Term {
    fn new(
        key: &'static str,
        description: &'static str,
        equation: &'static str,
        approximation_equation: &'static str,
        rad: f64,
        approx: f64,
        nu: f64,
    ) -> Self {
        Self {
            key,
            description,
            equation,
            rad,
            deg: rad / DEG,
            approximation_equation,
            approximation_rad: approx,
            approximation_deg: approx / DEG,
            paper_table_deg: paper_table_3_1_deg(key, nu),
        }
    }
}

/// The thermal term (eq 3-17) with its two parts and the scan SNRs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThermalTerm {
    /// Eq 3-17 in full beside eq 3-18.
    pub total: Term,
    /// Target part of eq 3-17, `1 / SNR_t`, rad.
    pub target_rad: f64,
    /// Calibrator part of eq 3-17, `1 / (sqrt(2) SNR_c)`, rad.
    pub calibrator_rad: f64,
    /// Single-scan target SNR, `eta (S_t/SEFD) sqrt(2 dnu T_t)`.
    pub snr_target_scan: f64,
    /// Single-scan calibrator SNR, `eta (S_c/SEFD) sqrt(2 dnu T_c)` (section 4.3's SNR^c).
    pub snr_calibrator_scan: f64,
    /// Geometric-mean SEFD of the baseline, Jy.
    pub sefd_geometric_mean_jy: f64,
}

/// The evaluated budget.
///
/// Totals: `rss_systematic` is the RSS of the six section-3 terms (the rows of
/// table 3-1); `rss` adds the calibrator part of eq 3-17, which is transferred
/// to the target phase and so reduces coherence like the other terms; the
/// target part of eq 3-17 is additive noise in the target's own visibility
/// that integrates down in imaging and is only included in
/// `rss_with_target_thermal`. `coherence = exp(-rss^2/2)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Budget {
    /// The inputs evaluated.
    pub inputs: BudgetInputs,
    /// Observing frequency, Hz.
    pub frequency_hz: f64,
    /// Eq 3-5 / 3-7.
    pub dynamic_troposphere: Term,
    /// Eq 3-8 / 3-10.
    pub dynamic_ionosphere: Term,
    /// Eq 3-11 / 3-12.
    pub static_troposphere: Term,
    /// Eq 3-13 / 3-14.
    pub static_ionosphere: Term,
    /// Eq 3-15 / 3-16.
    pub baseline_error: Term,
    /// Eq 3-19 / 3-20.
    pub calibrator_position: Term,
    /// Eq 3-17 / 3-18.
    pub thermal: ThermalTerm,
    /// RSS of the six section-3 terms, full equations, rad.
    pub rss_systematic_rad: f64,
    /// RSS of the six section-3 terms, full equations, deg.
    pub rss_systematic_deg: f64,
    /// RSS of the six section-3 terms, the paper's approximations, deg.
    pub rss_systematic_approximation_deg: f64,
    /// RSS of the six terms and the calibrator part of eq 3-17, rad.
    pub rss_rad: f64,
    /// RSS of the six terms and the calibrator part of eq 3-17, deg.
    pub rss_deg: f64,
    /// RSS of the six terms and the whole of eq 3-17, rad.
    pub rss_with_target_thermal_rad: f64,
    /// Expected coherence `exp(-rss_rad^2 / 2)` (section 4.2.1).
    pub coherence: f64,
    /// Expected coherence from the six systematic terms alone.
    pub coherence_systematic: f64,
}

impl Budget {
    /// The six section-3 terms in table 3-1 order.
    pub fn terms(&self) -> [&Term; 6] {
        [
            &self.dynamic_troposphere,
            &self.dynamic_ionosphere,
            &self.static_troposphere,
            &self.static_ionosphere,
            &self.baseline_error,
            &self.calibrator_position,
        ]
    }
}

fn rss(values: impl IntoIterator<Item = f64>) -> f64 {
    values.into_iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Atmospheric terms for one line of sight at zenith angle `z_g`:
/// `[(full, approx); 4]` for dtrp, dion, strp, sion.
fn line_of_sight(i: &BudgetInputs, z_g: f64) -> [(f64, f64); 4] {
    let nu = i.frequency_hz;
    let dth = i.separation_rad;
    let z_i = eq_3_9_zenith_angle_at_height(z_g, i.ionosphere_height_m, i.earth_radius_m);
    let z_f = eq_3_9_zenith_angle_at_height(z_g, i.peak_height_m, i.earth_radius_m);
    [
        (
            eq_3_5_dynamic_troposphere(
                nu,
                i.c_n,
                i.scale_height_m,
                i.troposphere_height_m,
                i.wind_speed_m_s,
                i.cycle_time_s,
                dth,
                z_g,
            ),
            eq_3_7_dynamic_troposphere_approx(nu, i.c_w(), i.cycle_time_s, dth, z_g),
        ),
        (
            eq_3_8_dynamic_ionosphere(
                nu,
                i.c_i,
                i.ionosphere_speed_m_s,
                i.ionosphere_height_m,
                i.cycle_time_s,
                dth,
                z_g,
                i.earth_radius_m,
            ),
            eq_3_10_dynamic_ionosphere_approx(nu, i.c_i, i.cycle_time_s, dth, z_i),
        ),
        (
            eq_3_11_static_troposphere(nu, i.zenith_path_error_m, dth, z_g),
            eq_3_12_static_troposphere_approx(nu, i.zenith_path_error_m, dth, z_g),
        ),
        (
            eq_3_13_static_ionosphere(nu, i.vtec_error, dth, z_f),
            eq_3_14_static_ionosphere_approx(nu, i.vtec_error, dth, z_f),
        ),
    ]
}

/// Evaluate every term of section 3 for `inputs`.
///
/// Space baseline: the equations as written (one terrestrial line of sight).
/// Ground baseline: each atmospheric term (eqs 3-5, 3-8, 3-11, 3-13 and their
/// approximations) is evaluated for each station at its own elevation and the
/// two are combined as `sqrt(s1^2 + s2^2)` (independent errors; sqrt(2) x one
/// station at equal elevations); eq 3-15 takes the two stations' position
/// errors in place of Delta P_TRT and Delta P_SRT; eqs 3-17 and 3-19 are
/// unchanged (they already describe one baseline).
pub fn compute(inputs: &BudgetInputs) -> Result<Budget, BudgetError> {
    inputs.validate()?;
    let nu = inputs.frequency_hz;
    let thermal = thermal_term(inputs);
    let terms = section_3_terms(inputs);
    let (th_t, th_c) = (thermal.target_rad, thermal.calibrator_rad);
    let rss_systematic_rad = rss(terms.iter().map(|t| t.rad));
    let rss_systematic_approx = rss(terms.iter().map(|t| t.approximation_rad));
    let rss_rad = rss_systematic_rad.hypot(th_c);
    let rss_with_target_thermal_rad = rss_rad.hypot(th_t);
    let [
        dynamic_troposphere,
        dynamic_ionosphere,
        static_troposphere,
        static_ionosphere,
        baseline_error,
        calibrator_position,
    ] = terms;
    Ok(Budget {
        inputs: inputs.clone(),
        frequency_hz: nu,
        dynamic_troposphere,
        dynamic_ionosphere,
        static_troposphere,
        static_ionosphere,
        baseline_error,
        calibrator_position,
        thermal,
        rss_systematic_rad,
        rss_systematic_deg: rss_systematic_rad / DEG,
        rss_systematic_approximation_deg: rss_systematic_approx / DEG,
        rss_rad,
        rss_deg: rss_rad / DEG,
        rss_with_target_thermal_rad,
        coherence: coherence(rss_rad),
        coherence_systematic: coherence(rss_systematic_rad),
    })
}

/// The four atmospheric terms `[(full, approx); 4]` (dtrp, dion, strp, sion) of the
/// baseline: one line of sight for a space baseline, the two stations' combined as
/// `sqrt(s1^2 + s2^2)` for a ground one.
fn atmospheric_terms(i: &BudgetInputs) -> [(f64, f64); 4] {
    let z1 = 90.0 * DEG - i.elevation_rad;
    let mut atm = line_of_sight(i, z1);
    if let BaselineKind::Ground {
        second_elevation_rad,
    } = i.baseline
    {
        let other = line_of_sight(i, 90.0 * DEG - second_elevation_rad);
        for (a, b) in atm.iter_mut().zip(other) {
            *a = (a.0.hypot(b.0), a.1.hypot(b.1));
        }
    }
    atm
}

/// The six section-3 terms in table 3-1 order: the atmospheric ones, the baseline error
/// (eq 3-15 / 3-16) and the calibrator position (eq 3-19 / 3-20).
fn section_3_terms(i: &BudgetInputs) -> [Term; 6] {
    let nu = i.frequency_hz;
    let dth = i.separation_rad;
    let [dtrp, dion, strp, sion] = atmospheric_terms(i);
    let bl = (
        eq_3_15_baseline(
            nu,
            dth,
            i.position_error_1_m,
            i.position_error_2_m,
            i.baseline_length_m,
            i.eop_error_rad,
        ),
        eq_3_16_baseline_approx(
            nu,
            dth,
            i.position_error_1_m,
            i.position_error_2_m,
            i.baseline_length_m,
            i.eop_error_rad,
        ),
    );
    let ds = (
        eq_3_19_calibrator_position(
            nu,
            dth,
            i.baseline_length_m,
            i.calibrator_position_error_rad,
        ),
        eq_3_20_calibrator_position_approx(
            nu,
            dth,
            i.baseline_length_m,
            i.calibrator_position_error_rad,
        ),
    );
    [
        Term::new(
            "dtrp",
            "dynamic troposphere",
            "3-5",
            "3-7",
            dtrp.0,
            dtrp.1,
            nu,
        ),
        Term::new(
            "dion",
            "dynamic ionosphere",
            "3-8",
            "3-10",
            dion.0,
            dion.1,
            nu,
        ),
        Term::new(
            "strp",
            "static troposphere",
            "3-11",
            "3-12",
            strp.0,
            strp.1,
            nu,
        ),
        Term::new(
            "sion",
            "static ionosphere",
            "3-13",
            "3-14",
            sion.0,
            sion.1,
            nu,
        ),
        Term::new("bl", "baseline error", "3-15", "3-16", bl.0, bl.1, nu),
        Term::new("ds", "calibrator position", "3-19", "3-20", ds.0, ds.1, nu),
    ]
}

/// The thermal term: eq 3-17 in full (its target and calibrator parts) beside eq 3-18,
/// with the single-scan SNRs.
fn thermal_term(i: &BudgetInputs) -> ThermalTerm {
    let t = &i.thermal;
    let sefd = t.sefd_geometric_mean_jy();
    let (th_t, th_c) = eq_3_17_thermal_parts_jy(
        t.eta,
        t.bandwidth_hz,
        sefd,
        t.target_flux_jy,
        t.target_scan_s,
        t.calibrator_flux_jy,
        t.calibrator_scan_s,
    );
    let th_approx = eq_3_18_thermal_approx(
        t.bandwidth_hz,
        sefd,
        t.target_flux_jy,
        t.target_scan_s,
        t.calibrator_flux_jy,
        t.calibrator_scan_s,
    );
    ThermalTerm {
        total: Term::new(
            "therm",
            "thermal noise (target and calibrator)",
            "3-17",
            "3-18",
            th_t.hypot(th_c),
            th_approx,
            i.frequency_hz,
        ),
        target_rad: th_t,
        calibrator_rad: th_c,
        snr_target_scan: single_scan_snr(
            t.eta,
            t.target_flux_jy / sefd,
            t.bandwidth_hz,
            t.target_scan_s,
        ),
        snr_calibrator_scan: single_scan_snr(
            t.eta,
            t.calibrator_flux_jy / sefd,
            t.bandwidth_hz,
            t.calibrator_scan_s,
        ),
        sefd_geometric_mean_jy: sefd,
    }
}
