//! `aris budget`: the analytic error budget of section 3 (the `budget` crate) for the
//! paper's table 3-1 conditions, or for the configured observation.

use anyhow::{Context, Result};

use crate::config::Settings;

/// The budget inputs of a configured observation: its frequency, cycle, separation,
/// troposphere and fluxes, at the given ground elevation; the error sizes the configuration
/// does not (yet) set keep their table 3-1 values.
pub fn inputs_for(s: &Settings, elevation_rad: f64) -> budget::BudgetInputs {
    let mut b = budget::BudgetInputs::table_3_1(s.sky_frequency_hz);
    b.cycle_time_s = f64::from(s.schedule.cycle_s);
    b.separation_rad = s.separation_rad;
    b.elevation_rad = elevation_rad;
    b.c_n = s.troposphere.screen.c_w * 1e-7;
    b.scale_height_m = s.troposphere.screen.scale_height_m;
    b.troposphere_height_m = s.troposphere.screen.screen_height_m;
    b.wind_speed_m_s = s.troposphere.screen.wind_speed_m_s;
    b.zenith_path_error_m = s.troposphere.static_zenith_error_m;
    if let Some(sp) = s.space.first() {
        b.thermal.sefd_1_jy = s.ground_sefd_zenith_jy;
        b.thermal.sefd_2_jy = sp.sefd_jy;
    }
    b.thermal.target_flux_jy = s.target.flux_jy;
    b.thermal.calibrator_flux_jy = s.calibrator.flux_jy;
    b.thermal.target_scan_s = f64::from(s.schedule.target_scan_s);
    b.thermal.calibrator_scan_s = f64::from(s.schedule.calibrator_scan_s);
    b.thermal.bandwidth_hz = s.bandwidth_hz;
    b.thermal.eta = s.eta;
    // The geometric errors as the configuration draws them: the 3-D RMS of a station's
    // position error, the ODDA for the orbiting antenna, the RMS rotation about a horizontal
    // axis of the EOP errors (celestial pole and polar motion add), the calibrator's per-axis
    // position error.
    let g = &s.geometric;
    b.position_error_1_m = (2.0 * g.sigma_horizontal_m.powi(2) + g.sigma_vertical_m.powi(2)).sqrt();
    b.position_error_2_m = s.space.first().map_or(0.0, |sp| sp.odda_m);
    b.eop_error_rad = g.sigma_celestial_pole_rad.hypot(g.sigma_polar_motion_rad);
    b.calibrator_position_error_rad = g.sigma_calibrator_rad;
    if let Some(io) = &s.ionosphere {
        b.vtec_error = io.static_vtec_sigma_tecu * 1e16;
        b.ionosphere_height_m = io.screen_height_m;
        b.ionosphere_speed_m_s = io.speed_m_s;
        b.peak_height_m = io.static_height_m;
    }
    b
}

/// The table (text) or JSON of the budgets.
pub fn render(
    settings: Option<&Settings>,
    elevation_rad: f64,
    ground: bool,
    pair: Option<&str>,
    json: bool,
) -> Result<String> {
    let mut inputs: Vec<budget::BudgetInputs> = match settings {
        None => budget::TABLE_3_1_BANDS_HZ
            .iter()
            .map(|&f| budget::BudgetInputs::table_3_1(f))
            .collect(),
        Some(s) => vec![inputs_for(s, elevation_rad)],
    };
    let ground = ground || pair.is_some();
    if let (Some(pair), Some(s)) = (pair, settings) {
        let (a, b) = baseline_sefds(s, pair)?;
        for i in &mut inputs {
            i.thermal.sefd_1_jy = a;
            i.thermal.sefd_2_jy = b;
        }
    }
    let budgets = inputs
        .into_iter()
        .map(|mut b| {
            if ground {
                // A ground baseline: both antennas at the same elevation, independent
                // atmospheres (the budget crate adds them in quadrature).
                b.baseline = budget::BaselineKind::Ground {
                    second_elevation_rad: b.elevation_rad,
                };
            }
            budget::compute(&b).context("the budget")
        })
        .collect::<Result<Vec<_>>>()?;
    if json {
        Ok(serde_json::to_string_pretty(&budgets)? + "\n")
    } else {
        Ok(budget::render_table(&budgets))
    }
}

/// The zenith SEFDs (Jy) of the two ground antennas of `pair`, "A-B" by their codes in the
/// configured array (each its own: the catalogue's in the band, or its `[[ground.antenna]]`).
///
/// # Errors
/// A pair not of the form "A-B", or a code the array does not have.
pub fn baseline_sefds(s: &Settings, pair: &str) -> Result<(f64, f64)> {
    let (a, b) = pair.split_once('-').ok_or_else(|| {
        anyhow::anyhow!("--baseline {pair}: give two ground antennas as A-B, e.g. Ef-T6")
    })?;
    let sefd = |code: &str| {
        s.ground_stations
            .iter()
            .find(|c| c.eq_ignore_ascii_case(code))
            .map(|c| s.ground_sefd_of(c))
            .ok_or_else(|| {
                anyhow::anyhow!(
                    "--baseline {pair}: {code} is not a ground antenna of the array ({})",
                    s.ground_stations.join(", ")
                )
            })
    };
    Ok((sefd(a)?, sefd(b)?))
}

/// A term of the budget that the simulation can isolate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IsolatedTerm {
    /// The dynamic troposphere (eq 3-5).
    DynamicTroposphere,
    /// The static troposphere (eq 3-11).
    StaticTroposphere,
    /// The dynamic ionosphere at the 50-percentile C_i (eq 3-8).
    DynamicIonosphere,
    /// The static ionosphere (eq 3-13).
    StaticIonosphere,
    /// Station positions, EOP and orbit determination (eq 3-15).
    Baseline,
    /// The calibrator position (eq 3-19).
    CalibratorPosition,
}

impl IsolatedTerm {
    /// Every term, in the order of table 3-1.
    pub const ALL: [IsolatedTerm; 6] = [
        IsolatedTerm::DynamicTroposphere,
        IsolatedTerm::DynamicIonosphere,
        IsolatedTerm::StaticTroposphere,
        IsolatedTerm::StaticIonosphere,
        IsolatedTerm::Baseline,
        IsolatedTerm::CalibratorPosition,
    ];

    /// The key of the budget's term.
    pub fn key(self) -> &'static str {
        match self {
            IsolatedTerm::DynamicTroposphere => "dtrp",
            IsolatedTerm::StaticTroposphere => "strp",
            IsolatedTerm::DynamicIonosphere => "dion",
            IsolatedTerm::StaticIonosphere => "sion",
            IsolatedTerm::Baseline => "bl",
            IsolatedTerm::CalibratorPosition => "ds",
        }
    }

    fn analytic(self, b: &budget::Budget) -> f64 {
        match self {
            IsolatedTerm::DynamicTroposphere => b.dynamic_troposphere.rad,
            IsolatedTerm::StaticTroposphere => b.static_troposphere.rad,
            IsolatedTerm::DynamicIonosphere => b.dynamic_ionosphere.rad,
            IsolatedTerm::StaticIonosphere => b.static_ionosphere.rad,
            IsolatedTerm::Baseline => b.baseline_error.rad,
            IsolatedTerm::CalibratorPosition => b.calibrator_position.rad,
        }
    }
}

/// The settings with only `term` on (and no thermal noise).
pub fn isolate(s: &Settings, term: IsolatedTerm) -> Settings {
    let mut o = s.clone();
    o.thermal_noise = false;
    o.troposphere.enabled = term == IsolatedTerm::DynamicTroposphere;
    if term != IsolatedTerm::StaticTroposphere {
        o.troposphere.static_zenith_error_m = 0.0;
    }
    o.ionosphere = match term {
        IsolatedTerm::DynamicIonosphere => s.ionosphere.map(|mut p| {
            p.fixed_c_i_tecu = Some(budget::BudgetInputs::table_3_1(s.sky_frequency_hz).c_i / 1e16);
            p.static_vtec_sigma_tecu = 0.0;
            p
        }),
        IsolatedTerm::StaticIonosphere => s.ionosphere.map(|mut p| {
            p.fixed_c_i_tecu = Some(0.0);
            p
        }),
        _ => None,
    };
    let keep = o.geometric;
    let odda: Vec<f64> = o.space.iter().map(|sp| sp.odda_m).collect();
    o.without_geometric_errors();
    match term {
        IsolatedTerm::Baseline => {
            o.geometric = stations::geometric_errors::GeometricErrorConfig {
                sigma_calibrator_rad: 0.0,
                ..keep
            };
            for (sp, d) in o.space.iter_mut().zip(odda) {
                sp.odda_m = d;
            }
        }
        IsolatedTerm::CalibratorPosition => {
            o.geometric.sigma_calibrator_rad = keep.sigma_calibrator_rad
        }
        _ => {}
    }
    o
}

/// The simulated and analytic RMS of one term over the calibrated space-baseline samples.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TermComparison {
    /// The budget's key (dtrp, strp, ...).
    pub term: &'static str,
    /// Passes simulated.
    pub seeds: u64,
    /// Samples compared (one every 30 s per space baseline).
    pub samples: u64,
    /// RMS residual phase after phase referencing in the simulation, deg.
    pub simulated_deg: f64,
    /// RMS of the analytic term evaluated at each sample's elevation and projected baseline,
    /// deg.
    pub analytic_deg: f64,
    /// simulated / analytic.
    pub ratio: f64,
}

/// Run the simulation with one term at a time (stations, correlator and calibrator, no
/// imaging) over `seeds` passes and compare, sample by sample, the RMS residual phase of the
/// phase-referenced target on the space baselines with the budget's full equation evaluated at
/// that sample's ground elevation and projected baseline length. For the calibrator position,
/// the phase of the target's predicted image shift (the UVFIX rotation, section 4.2.1) is
/// removed first: eq 3-19 describes what remains.
pub fn compare_simulation(
    s: &Settings,
    seeds: u64,
    terms: &[IsolatedTerm],
    progress: bool,
) -> Result<Vec<TermComparison>> {
    use recordings::StationKind;
    let bar = if progress {
        indicatif::ProgressBar::new(seeds * terms.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let nu0 = s.sky_frequency_hz;
    let to_lambda = nu0 / correlator::SPEED_OF_LIGHT_M_S;
    let mut out = Vec::new();
    for &term in terms {
        let (mut sim_sq, mut ana_sq, mut n) = (0.0, 0.0, 0u64);
        for seed in 1..=seeds {
            let mut st = isolate(s, term);
            st.seed = seed;
            let planned = pipeline::plan_array(&st, &crate::interrupt::stop)?;
            let stations = &planned.stations;
            let shift = pipeline::astrometry::target_image_shift_rad(
                (st.target.ra_rad, st.target.dec_rad),
                (st.calibrator.ra_rad, st.calibrator.dec_rad),
                stations::geometric_errors::CalibratorPositionError {
                    east_rad: planned.calibrator_error_rad.0,
                    north_rad: planned.calibrator_error_rad.1,
                }
                .apriori_ra_dec(st.calibrator.ra_rad, st.calibrator.dec_rad),
            );
            let space: Vec<bool> = stations
                .iter()
                .map(|x| x.info().kind == StationKind::Space)
                .collect();
            let mut corr =
                correlator::Correlator::new(pipeline::correlator_config(&st, stations.len()))?;
            let mut cal = calibrator::Calibrator::new(st.schedule);
            let mut handle = |c: recordings::CalibratedFringe| {
                let [i, j] = c.baseline.map(usize::from);
                if !c.flags.is_good() || !c.t_s.is_multiple_of(30) || space[i] == space[j] {
                    return;
                }
                let ground = if space[i] { j } else { i };
                let el = stations[ground].sample(c.t_s).los[0].elevation_rad;
                let (u, v) = (c.uvw_m[0] * to_lambda, c.uvw_m[1] * to_lambda);
                let mut residual = correlator::error_phase_rad(c.delay_error_s, c.tec_error, nu0)
                    - c.phase_cal_rad;
                if term == IsolatedTerm::CalibratorPosition {
                    residual += std::f64::consts::TAU * (u * shift.0 + v * shift.1);
                }
                let residual = residual.sin().atan2(residual.cos());
                let mut inputs = inputs_for(&st, el);
                inputs.baseline_length_m = c.uvw_m[0].hypot(c.uvw_m[1]);
                if let Ok(b) = budget::compute(&inputs) {
                    sim_sq += residual * residual;
                    ana_sq += term.analytic(&b).powi(2);
                    n += 1;
                }
            };
            for t in 0..st.duration_s {
                for station in stations {
                    for f in corr.process(station.sample(t))? {
                        for c in cal.process(f)?.calibrated {
                            handle(c);
                        }
                    }
                }
            }
            for c in cal.finish().calibrated {
                handle(c);
            }
            bar.inc(1);
        }
        let (sim, ana) = (
            (sim_sq / n.max(1) as f64).sqrt(),
            (ana_sq / n.max(1) as f64).sqrt(),
        );
        out.push(TermComparison {
            term: term.key(),
            seeds,
            samples: n,
            simulated_deg: sim.to_degrees(),
            analytic_deg: ana.to_degrees(),
            ratio: sim / ana,
        });
    }
    bar.finish_and_clear();
    Ok(out)
}

/// The comparison as a table (or JSON).
pub fn render_comparison(rows: &[TermComparison], json: bool) -> String {
    if json {
        return serde_json::to_string_pretty(rows).unwrap_or_default() + "\n";
    }
    use std::fmt::Write;
    let mut out = String::from(
        "term   passes  samples   simulated (deg)   full equation (deg)   simulated / equation\n",
    );
    for r in rows {
        let _ = writeln!(
            out,
            "{:6} {:>6} {:>8}   {:>15.2}   {:>19.2}   {:>20.3}",
            r.term, r.seeds, r.samples, r.simulated_deg, r.analytic_deg, r.ratio
        );
    }
    out
}

/// Parse a candidate calibrator "SEPARATION:FLUX", e.g. "1.5deg:0.12Jy" (units as in the
/// configuration).
pub fn parse_candidate(text: &str) -> std::result::Result<budget::Candidate, String> {
    use crate::config::quantity::{Dimension, parse};
    let (sep, flux) = text
        .split_once(':')
        .ok_or_else(|| format!("\"{text}\": write SEPARATION:FLUX, e.g. 1.5deg:0.12Jy"))?;
    let separation_rad =
        parse(sep, Dimension::Angle).map_err(|e| format!("candidate \"{text}\": {e}"))?;
    let flux_jy =
        parse(flux, Dimension::FluxDensity).map_err(|e| format!("candidate \"{text}\": {e}"))?;
    if !(separation_rad > 0.0 && flux_jy > 0.0) {
        return Err(format!(
            "candidate \"{text}\": separation and flux must be positive"
        ));
    }
    Ok(budget::Candidate {
        name: text.to_string(),
        separation_rad,
        flux_jy,
    })
}

/// The paper's question of section 4 for the given candidates: closer and fainter, or
/// brighter and farther? Each candidate's budget (systematic terms at its separation plus the
/// calibrator's thermal term at its flux), best first.
pub fn tradeoff(
    base: &budget::BudgetInputs,
    candidates: &[budget::Candidate],
    json: bool,
) -> Result<String> {
    let ranked = budget::rank_calibrators(base, candidates).context("ranking the calibrators")?;
    if json {
        return Ok(serde_json::to_string_pretty(&ranked)? + "\n");
    }
    use std::fmt::Write;
    let mut out = format!(
        "calibrator candidates at {:.1} GHz, best first (full equations; RSS of the systematic terms and the calibrator's thermal term)\n\n  candidate            separation  SNR/scan   systematic   thermal    total    coherence\n",
        base.frequency_hz / 1e9
    );
    for r in &ranked {
        let _ = writeln!(
            out,
            "  {:20} {:>7.2} deg  {:>7.1}   {:>7.1} deg  {:>5.1} deg  {:>5.1} deg  {:>6.3}",
            r.candidate.name,
            r.separation_deg,
            r.snr_calibrator_scan,
            r.systematic_rad.to_degrees(),
            r.thermal_calibrator_rad.to_degrees(),
            r.total_deg,
            r.coherence
        );
    }
    Ok(out)
}
