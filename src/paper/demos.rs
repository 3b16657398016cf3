//! The paper's single runs and what it says of them: the phase-referencing demonstration of
//! figure 4-6 (its "RMS phase of 30 deg"), the satellite's observing limits of figure 4-7
//! (the data-link antenna's -10 deg elevation limit and what the limits take from the
//! standard observation), the (u, v) coverage of figure 4-8, and section 5.1's
//! multi-frequency phase referencing (works at 43/22 GHz, defeated by the ionosphere at
//! 43/8.4 GHz) and bigradient phase referencing ("promising for VSOP-2 at the higher
//! observing frequency bands"). Each run is a one-process simulation
//! (`pipeline::simulate_here`) of the standard observation under presets and a few keys.

use std::path::Path;

use anyhow::{Context, Result, anyhow};
use pipeline::{RunResult, SeriesPoint};
use rayon::prelude::*;
use recordings::SourceRole;

use super::{Item, Verdict, within};
use crate::config::{self, Settings, Sources};

/// The image-coherence threshold of section 4.2.2: 61 % (1 rad RMS phase, a 39 % loss).
const COHERENCE_THRESHOLD: f64 = 0.61;

/// Half-width of the running window about which figure 4-6's short-term phase scatter is
/// taken: 5 min, short against the slow terms (hours) and long against the 60-s cycle.
const SHORT_TERM_HALF_WINDOW_S: u32 = 300;

/// The settings of the standard observation under `presets` and the TOML `overlay`.
fn settings(presets: &[&str], overlay: &str) -> Result<(Settings, String)> {
    let presets: Vec<String> = presets.iter().map(|p| p.to_string()).collect();
    let mut table = config::merged_table(&Sources {
        presets: &presets,
        file: None,
    })
    .map_err(|e| anyhow!("{e}"))?;
    let over: toml::Table = toml::from_str(overlay).context("aris paper's overlay")?;
    config::merge(&mut table, over, "aris paper", "").map_err(|e| anyhow!("{e}"))?;
    config::resolve_table(table).map_err(|e| anyhow!("{e}"))
}

/// Plan and run one simulation in this process, with every tap (series, coverage, usage).
fn simulate(presets: &[&str], overlay: &str) -> Result<(Settings, RunResult)> {
    let (s, text) = settings(presets, overlay)?;
    let planned = pipeline::plan(&s, &text, &crate::interrupt::stop)?;
    let r = pipeline::simulate_here(&s, planned.header, &planned.stations, false)?;
    Ok((s, r))
}

/// `phi` wrapped into (-pi, pi].
fn wrap(phi: f64) -> f64 {
    let w = phi.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

/// RMS (rad) of `phase(p)` about its circular mean over the points within
/// `half_window_s` seconds of each point (the slow terms removed); with `None` about zero.
fn rms_about(
    points: &[SeriesPoint],
    phase: impl Fn(&SeriesPoint) -> f64,
    half: Option<u32>,
) -> f64 {
    if points.is_empty() {
        return f64::NAN;
    }
    // Running sums of the phasors, so that each window's mean is a difference of two sums.
    let mut cum = Vec::with_capacity(points.len() + 1);
    cum.push((0.0, 0.0));
    for p in points {
        let (s, c) = phase(p).sin_cos();
        let (ls, lc) = cum[cum.len() - 1];
        cum.push((ls + s, lc + c));
    }
    let (mut lo, mut hi, mut sum_sq) = (0usize, 0usize, 0.0);
    for p in points {
        let centre = match half {
            None => 0.0,
            Some(h) => {
                while points[lo].t_s + h < p.t_s {
                    lo += 1;
                }
                while hi < points.len() && points[hi].t_s <= p.t_s + h {
                    hi += 1;
                }
                (cum[hi].0 - cum[lo].0).atan2(cum[hi].1 - cum[lo].1)
            }
        };
        sum_sq += wrap(phase(p) - centre).powi(2);
    }
    (sum_sq / points.len() as f64).sqrt()
}

/// Figure 4-6: the phase-referenced target on the KP-VSOP2 baseline of `aris run --preset
/// fig4-6`, its scatter about the slow terms against the paper's 30 deg, the components
/// measured apart.
fn fig4_6(out: &Path) -> Result<Item> {
    let (s, r) = simulate(&["fig4-6"], "")?;
    let dir = out.join("fig4-6");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let png = dir.join("fringe_phases.png");
    crate::plots::fringe_phases(&png, &s, &r)
        .with_context(|| format!("writing {}", png.display()))?;
    let series = crate::plots::chosen_space_baseline(&r)
        .and_then(|b| r.space_series.get(&b))
        .ok_or_else(|| anyhow!("the fig4-6 run has no space-baseline series"))?;
    let after = &series.target_after;
    let deg = f64::to_degrees;
    let half = Some(SHORT_TERM_HALF_WINDOW_S);
    let short = deg(rms_about(after, |p| p.fringe_rad, half));
    let short_error = deg(rms_about(after, |p| p.error_rad, half));
    let thermal = deg(rms_about(after, |p| p.fringe_rad - p.error_rad, None));
    let total = deg(rms_about(after, |p| p.fringe_rad, None));
    let before = deg(rms_about(&series.target_before, |p| p.fringe_rad, half));
    let ok = within(short, 30.0, 10.0);
    Ok(Item {
        id: "fig4-6/rms-phase".into(),
        source: "section 4.1.4, figure 4-6".into(),
        what: "RMS of the target's phase-referenced fringe phase, KP-VSOP2 at 43 GHz, C_w = 1, \
               0.3 / 1 Jy, 2 deg, ODDA 4 cm, 60-s cycle (aris run --preset fig4-6)"
            .into(),
        paper: "\"the coherence of the target fringe phase is improved by phase referencing from \
                a situation including the prominent perturbations to an RMS phase of 30 deg\""
            .into(),
        ours: format!(
            "{short:.1} deg about a running {}-min mean ({} 1-s fringes; {before:.1} deg before \
             referencing): thermal noise alone {thermal:.1} deg, the noise-free error phase \
             {short_error:.1} deg. About the model phase over the 15 h: {total:.1} deg",
            2 * SHORT_TERM_HALF_WINDOW_S / 60,
            after.len()
        ),
        tolerance: "10 deg".into(),
        verdict: Verdict::of(ok),
        explanation: Some(
            "The paper's 30 deg is the scatter of the referenced phase about its slow course, \
             which its figure shows as drifts: the static troposphere (a per-pass zenith error \
             mapped differently toward the two sources), the calibrator's position error (a \
             phase that turns with (u, v), the image offset of section 4.2.1) and the orbit \
             error vary over hours and dominate the RMS about the model phase. The scatter is \
             the target's 1-s thermal noise (SNR ~2.6 on this baseline) and the dynamic \
             troposphere the 60-s cycle leaves."
                .to_string(),
        )
        .filter(|_| !ok),
        figures: vec!["fig4-6/fringe_phases.png".into()],
    })
}

/// Figure 4-7 and section 4.1.4's limits on the satellite: the data-link antenna's elevation
/// limit as modelled, and the share of the standard observation each limit removes.
fn fig4_7(s: &Settings, r: &RunResult) -> Result<Item> {
    let (k, sat) = r
        .header
        .stations
        .iter()
        .enumerate()
        .find(|(_, st)| st.kind == recordings::StationKind::Space)
        .ok_or_else(|| anyhow!("the standard observation has no orbiting antenna"))?;
    let spec = s
        .space
        .first()
        .ok_or_else(|| anyhow!("the standard observation has no orbiting antenna"))?;
    let link = spec
        .link
        .as_ref()
        .ok_or_else(|| anyhow!("the standard observation's satellite has no data link"))?;
    let limit = link.mask.elevation_limit_rad.to_degrees();
    let sectors = link.mask.blocked.len();
    let usage = &r.usage[k];
    let share = |n: u64| 100.0 * n as f64 / usage.on_source_s.max(1) as f64;
    let lost: Vec<String> = usage
        .flagged_s
        .iter()
        .map(|(why, n)| format!("{why} {:.1} %", share(*n)))
        .collect();
    let ok = within(limit, -10.0, 1e-9);
    Ok(Item {
        id: "fig4-7/link-antenna".into(),
        source: "section 4.1.4, figure 4-7".into(),
        what: "the on-board data-link antenna's field of view, and what the three limits \
               (eclipse, tracking network, link antenna) take from the standard observation"
            .into(),
        paper: "\"The elevation limit of the data-link antenna is -10 deg for the time being in \
                this investigation\"; phase referencing is suspended in eclipses and without a \
                tracking station in the link antenna's view"
            .into(),
        ours: format!(
            "elevation limit {limit:.0} deg and {sectors} blocked sector(s) for the satellite \
             structure (figure 4-7 gives them in no numbers: our assumption, the \
             configuration's space.link_blocked_*); {} tracking stations; of {}'s {} on-source \
             seconds {:.1} % usable: {}",
            link.network.stations.len(),
            sat.code,
            usage.on_source_s,
            share(usage.usable_s),
            lost.join(", ")
        ),
        tolerance: "the paper's elevation limit".into(),
        verdict: Verdict::of(ok),
        explanation: (!ok).then(|| "The configuration changes the paper's limit.".to_string()),
        figures: Vec::new(),
    })
}

/// The longest projected baseline of `role`'s coverage, m.
fn longest(r: &RunResult, role: SourceRole) -> f64 {
    r.uv_coverage
        .iter()
        .filter(|p| p.source == role)
        .map(|p| p.u_m.hypot(p.v_m))
        .fold(0.0, f64::max)
}

/// Figure 4-8: the (u, v) coverage of the 2-deg pair; the two sources' coverages differ by
/// no more than the separation allows (|b| theta at most).
fn fig4_8(out: &Path, s: &Settings, r: &RunResult) -> Result<Item> {
    let dir = out.join("fig4-8");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let png = dir.join("uv_coverage.png");
    crate::plots::uv_coverage(&png, s, r).with_context(|| format!("writing {}", png.display()))?;
    let (t, c) = (
        longest(r, SourceRole::Target),
        longest(r, SourceRole::Calibrator),
    );
    let relative = (t - c).abs() / t.max(c);
    let ok = relative <= s.separation_rad;
    let space = r.uv_coverage.iter().filter(|p| p.space).count();
    Ok(Item {
        id: "fig4-8/coverage".into(),
        source: "section 4.2.1, figure 4-8".into(),
        what: "the (u, v) coverage at 43 GHz of the 2-deg pair, target and calibrator".into(),
        paper: "\"Example of (u, v) coverage of a VSOP-2 observation at 43 GHz for a 2 deg \
                separate pair of sources\": the two sources' coverages nearly coincide"
            .into(),
        ours: format!(
            "longest projected baseline {:.0} km (target) and {:.0} km (calibrator), a relative \
             difference of {relative:.4} against the separation's {:.4} rad; {space} of the {} \
             samples (every 30 s) on space baselines",
            t / 1e3,
            c / 1e3,
            s.separation_rad,
            r.uv_coverage.len()
        ),
        tolerance: "relative difference at most the separation in radians".into(),
        verdict: Verdict::of(ok),
        explanation: (!ok).then(|| "Not explained yet.".to_string()),
        figures: vec!["fig4-8/uv_coverage.png".into()],
    })
}

/// Section 5.1's multi-frequency runs: the ionosphere the only error (no troposphere, no
/// geometric or orbit error, no thermal noise), so that what remains is the dispersive
/// residual the frequency ratio leaves.
const IONOSPHERE_ONLY: &str = r#"
[troposphere]
enabled = false
static_zenith_error = "0 cm"
[geometric]
station_position_horizontal = "0 mm"
station_position_vertical = "0 cm"
celestial_pole = "0 mas"
polar_motion = "0 mas"
ut1 = "0 ms"
calibrator_position = "0 mas"
[noise]
thermal = false
[[space]]
name = "VSOP2"
odda = "0 cm"
"#;

/// As [`IONOSPHERE_ONLY`] with the dynamic ionosphere alone (no static VTEC error).
fn dynamic_ionosphere_only() -> String {
    format!("{IONOSPHERE_ONLY}[ionosphere]\nstatic_vtec_error_tecu = 0.0\n")
}

/// Fringe-weighted RMS over the baselines of the target's noise-free error phase after
/// referencing, deg.
fn residual_deg(r: &RunResult) -> f64 {
    let (sum, n) = r.phases.values().fold((0.0, 0u64), |(sum, n), p| {
        let rms = p.error_after.rms_rad();
        (
            sum + rms * rms * p.error_after.n as f64,
            n + p.error_after.n,
        )
    });
    (sum / n.max(1) as f64).sqrt().to_degrees()
}

/// A run's image coherence and astrometric offset (uas), as `aris run` reports them.
fn image_figures(s: &Settings, r: &RunResult) -> (f64, f64) {
    let im = crate::report::summary(s, r).image;
    (im.coherence, im.astrometric_offset_uas)
}

/// How a run's image came out, for the items' text.
fn image_text((s, r): &(Settings, RunResult)) -> String {
    let (coherence, offset) = image_figures(s, r);
    format!(
        "coherence {coherence:.3}, astrometric offset {offset:.1} uas, residual phase {:.0} deg \
         RMS",
        residual_deg(r)
    )
}

/// The multi-frequency items: 43/22 GHz works and 43/8.4 GHz does not under the dynamic
/// ionosphere; with table 4-1's static ionosphere as well, 43/22 GHz does not either.
fn multi_frequency() -> Result<Vec<Item>> {
    let dynamic = dynamic_ionosphere_only();
    let runs: Vec<(&[&str], &str)> = vec![
        (&[], dynamic.as_str()),
        (&["mfpr-43-22"], dynamic.as_str()),
        (&["mfpr-43-8"], dynamic.as_str()),
        (&["mfpr-43-22"], IONOSPHERE_ONLY),
    ];
    let results = runs
        .par_iter()
        .map(|(p, o)| simulate(p, o))
        .collect::<Result<Vec<_>>>()?;
    let [same, r22, r8, r22_static] = &results[..] else {
        unreachable!("four runs")
    };
    let quote_22 = "\"Additional ARIS simulations were conducted for this multi-frequency phase \
                    referencing, and it was found that this method works for the observing \
                    frequency combination of 43 and 22 GHz for the target and calibrator\"";
    let works = |(s, r): &(Settings, RunResult)| image_figures(s, r).0 >= COHERENCE_THRESHOLD;
    let dynamic_what = "the ionosphere the only error (its MS-TID and TEC screen; no \
                        troposphere, geometric error or noise), standard observation";
    Ok(vec![
        Item {
            id: "section-5.1/mfpr-43-22".into(),
            source: "section 5.1".into(),
            what: format!("target 43 GHz, calibrator 22 GHz (--preset mfpr-43-22): {dynamic_what}"),
            paper: quote_22.into(),
            ours: format!(
                "{}; the same observation referenced at 43 GHz: {}",
                image_text(r22),
                image_text(same)
            ),
            tolerance: "image coherence at least 61 % (section 4.2.2's criterion)".into(),
            verdict: Verdict::of(works(r22)),
            explanation: (!works(r22)).then(|| "Not explained yet.".to_string()),
            figures: Vec::new(),
        },
        Item {
            id: "section-5.1/mfpr-43-22-static".into(),
            source: "section 5.1, table 4-1".into(),
            what: "as section-5.1/mfpr-43-22 with table 4-1's static ionosphere as well (a \
                   per-pass VTEC error of 6 TECU per antenna)"
                .into(),
            paper: quote_22.into(),
            ours: image_text(r22_static),
            tolerance: "image coherence at least 61 % (section 4.2.2's criterion)".into(),
            verdict: Verdict::of(works(r22_static)),
            explanation: (!works(r22_static)).then(|| {
                "The static VTEC error is nearly the same toward both sources, so referencing \
                 at one frequency removes it; scaled by r = 43/22 the calibrator's dispersive \
                 phase leaves (r^2 - 1) = 2.8 times the target's own ionospheric phase, 0.2 \
                 rad per TECU at 43 GHz: 6 TECU leave ~3.3 rad at the zenith, constant over a \
                 pass and different at every antenna, which no interpolation removes. A TEC \
                 model better than ~1.8 TECU (1 rad) is needed. The paper does not say whether \
                 its additional simulations included the static ionosphere; under the dynamic \
                 ionosphere alone ours works (section-5.1/mfpr-43-22)."
                    .to_string()
            }),
            figures: Vec::new(),
        },
        Item {
            id: "section-5.1/mfpr-43-8".into(),
            source: "section 5.1".into(),
            what: format!("target 43 GHz, calibrator 8.4 GHz (--preset mfpr-43-8): {dynamic_what}"),
            paper: "\"when calibrator's frequency is 8.4 GHz, large phase offset and fluctuated \
                    time variation remain in the compensated 22- or 43-GHz fringe phases due to \
                    the ionospheric excess path delays\""
                .into(),
            ours: image_text(r8),
            tolerance: "image coherence below 61 % (the ionosphere defeats it)".into(),
            verdict: Verdict::of(!works(r8)),
            explanation: works(r8).then(|| "Not explained yet.".to_string()),
            figures: Vec::new(),
        },
    ])
}

/// Bigradient phase referencing at 43 GHz (good troposphere): the bright calibrator 2 deg
/// away, a faint secondary 0.3 deg from the target; against ordinary referencing to the
/// bright one on the same sky and atmosphere.
fn bigradient() -> Result<Item> {
    let overlay = r#"
[sources]
separation = "2 deg"
[troposphere]
c_w = 1.0
[bigradient]
enabled = true
secondary_flux = "30 mJy"
secondary_separation = "0.3 deg"
"#;
    let (s, r) = simulate(&[], overlay)?;
    let summary = crate::report::summary(&s, &r);
    let (both, primary) = (
        &summary.image,
        summary
            .image_calibrator_only
            .as_ref()
            .ok_or_else(|| anyhow!("the bigradient run has no ordinary-referencing image"))?,
    );
    let better = both.coherence > primary.coherence
        && both.astrometric_offset_uas < primary.astrometric_offset_uas;
    Ok(Item {
        id: "section-5.1/bigradient-43".into(),
        source: "section 5.1".into(),
        what: "bigradient phase referencing at 43 GHz, C_w = 1: the calibrator 2 deg away, a \
               30-mJy secondary 0.3 deg from the target every third cycle ([bigradient])"
            .into(),
        paper: "\"Although their demonstrations were made at the X-band, the proposed method is \
                promising for VSOP-2 at the higher observing frequency bands\""
            .into(),
        ours: format!(
            "coherence {:.3} and astrometric offset {:.1} uas with bigradient referencing, \
             {:.3} and {:.1} uas with ordinary referencing to the calibrator",
            both.coherence,
            both.astrometric_offset_uas,
            primary.coherence,
            primary.astrometric_offset_uas
        ),
        tolerance: "better coherence and a smaller offset than ordinary referencing".into(),
        verdict: Verdict::of(better),
        explanation: (!better).then(|| "Not explained yet.".to_string()),
        figures: Vec::new(),
    })
}

/// Every item of this group, drawing figures 4-6 and 4-8 into `out`.
pub fn items(out: &Path) -> Result<Vec<Item>> {
    let (demo, (standard, (mfpr, bigr))) = rayon::join(
        || fig4_6(out),
        || {
            rayon::join(
                || simulate(&[], ""),
                || rayon::join(multi_frequency, bigradient),
            )
        },
    );
    let (s, r) = standard?;
    let mut items = vec![demo?, fig4_7(&s, &r)?, fig4_8(out, &s, &r)?];
    items.extend(mfpr?);
    items.push(bigr?);
    Ok(items)
}
