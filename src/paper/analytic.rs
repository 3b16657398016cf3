//! The items computed without a simulation: table 3-1 (the `budget` crate: each term's full
//! equation and the paper's approximation), the single-scan SNRs of section 4.3 and the
//! geometric-mean SEFDs of table 4-4 (both from the configuration a simulation uses).

use anyhow::{Result, anyhow};

use super::{Item, Verdict, within};
use crate::config::{Settings, Sources};

/// The configuration of the built-in default under `presets`.
pub fn settings(presets: &[&str]) -> Result<Settings> {
    let presets: Vec<String> = presets.iter().map(|p| p.to_string()).collect();
    crate::config::load(&Sources {
        presets: &presets,
        file: None,
    })
    .map(|(s, _)| s)
    .map_err(|e| anyhow!("{e}"))
}

/// The analytic items, in report order.
pub fn items() -> Result<Vec<Item>> {
    let mut items = table_3_1()?;
    items.extend(snrs()?);
    items.extend(sefds()?);
    Ok(items)
}

/// Why a row of table 3-1 is not the printed equations, where it is not.
fn table_explanation(key: &str) -> Option<&'static str> {
    match key {
        "strp" => Some(
            "The table is 2.0 % above eq 3-11 at 22 and 43 GHz (40 / 39.12, 78 / 76.47; eq 3-12 \
             gives 38.9 / 76.0) and rounds to it at 8.4 GHz: with the stated 3-cm zenith error, \
             45-deg elevation and 2-deg separation neither equation reaches the printed values. \
             Cause not known. Pinned in budget/tests/budget.rs.",
        ),
        "sion" => Some(
            "The table is 1.7-1.8 x eq 3-13 at every band (25 / 14.1, 9 / 5.4, 5 / 2.8 deg) while \
             eq 3-14, the paper's own approximation, agrees with eq 3-13 to 0.6 %: the printed \
             equations with the stated 6 TECU and 450-km peak height do not give the table, \
             and the ratio is not the same at every band, so no single VTEC error gives all \
             three. Cause not known. Pinned in budget/tests/budget.rs.",
        ),
        _ => None,
    }
}

/// Table 3-1: every row at every band. The table prints whole degrees, so a row agrees when
/// the full equation or the paper's approximation rounds to it (within 0.5 deg).
fn table_3_1() -> Result<Vec<Item>> {
    let budgets = budget::table_3_1_budgets(&budget::TABLE_3_1_BANDS_HZ)?;
    let mut items = Vec::new();
    for b in &budgets {
        let ghz = b.frequency_hz / 1e9;
        for t in b.terms() {
            let Some(table) = t.paper_table_deg else {
                continue;
            };
            let ok = within(t.deg, table, 0.5) || within(t.approximation_deg, table, 0.5);
            items.push(Item {
                id: format!("table-3-1/{}/{ghz}", t.key),
                source: "table 3-1".into(),
                what: format!("{} at {ghz} GHz, space baseline, 2-deg pair", t.description),
                paper: format!("{table:.0} deg"),
                ours: format!(
                    "{:.1} deg (eq {}), {:.1} deg (eq {})",
                    t.deg, t.equation, t.approximation_deg, t.approximation_equation
                ),
                tolerance: "0.5 deg (the table's rounding) for either equation".into(),
                verdict: Verdict::of(ok),
                explanation: (!ok).then(|| {
                    table_explanation(t.key)
                        .unwrap_or("Not explained yet.")
                        .to_string()
                }),
                figures: Vec::new(),
            });
        }
    }
    Ok(items)
}

/// Section 4.3: the SNR of one calibrator scan on a space baseline, 20 s (60-s cycle) and
/// 10 s (40-s cycle), from the configuration the simulation uses (`sweep::results::snr_c`).
fn snrs() -> Result<Vec<Item>> {
    let mut items = Vec::new();
    for (presets, paper, scan) in [(&[][..], 8.6, 20), (&["cycle-40s"][..], 6.0, 10)] {
        let s = settings(presets)?;
        let snr = crate::sweep::results::snr_c(&s);
        let ok = within(snr, paper, 0.1);
        items.push(Item {
            id: format!("snr/{scan}s"),
            source: "section 4.3".into(),
            what: format!("SNR of a single {scan}-s calibrator scan, space baseline, zenith"),
            paper: format!(
                "\"The expected signal-to-noise ratios for a single calibrator scan of 20 and 10 \
                 seconds are 8.6 and 6.0\": {paper}"
            ),
            ours: format!(
                "{snr:.2} (eta {:.2}, {:.0} MHz, {} s, S_c / SEFD {:.1e})",
                s.eta,
                s.bandwidth_hz / 1e6,
                s.schedule.calibrator_scan_s,
                s.calibrator.flux_jy / gm_sefd(&s)
            ),
            tolerance: "0.1 (one unit of the quoted digit: 8.6 / sqrt 2 = 6.08, so the paper's \
                        two values are not both roundings of one formula)"
                .into(),
            verdict: Verdict::of(ok),
            explanation: (!ok).then(|| "Not explained yet.".to_string()),
            figures: Vec::new(),
        });
    }
    Ok(items)
}

/// Geometric mean of the zenith SEFDs of the orbiting antenna and a ground antenna, Jy.
fn gm_sefd(s: &Settings) -> f64 {
    s.space.first().map_or(s.ground_sefd_zenith_jy, |sp| {
        (sp.sefd_jy * s.ground_sefd_zenith_jy).sqrt()
    })
}

/// Table 4-4: the geometric-mean SEFD of the SRT and a VLBA antenna at the zenith, per band,
/// and the target and calibrator fluxes set from it.
fn sefds() -> Result<Vec<Item>> {
    let mut items = Vec::new();
    for (presets, ghz, paper, target_mjy, cal_mjy) in [
        (&["8ghz"][..], "8.4", 1202.0, 12.0, 120.0),
        (&["22ghz"][..], "22", 1445.0, 14.0, 145.0),
        (&[][..], "43", 2326.0, 23.0, 233.0),
    ] {
        let s = settings(presets)?;
        let gm = gm_sefd(&s);
        let (t, c) = (s.target.flux_jy * 1e3, s.calibrator.flux_jy * 1e3);
        let ok = within(gm, paper, 0.5) && within(t, target_mjy, 0.5) && within(c, cal_mjy, 0.5);
        items.push(Item {
            id: format!("table-4-4/{ghz}"),
            source: "table 4-4".into(),
            what: format!(
                "{ghz} GHz: geometric-mean SEFD of the SRT and a VLBA antenna at the zenith, \
                 and the fluxes S^t, S^c"
            ),
            paper: format!("{paper:.0} Jy; S^t {target_mjy:.0} mJy, S^c {cal_mjy:.0} mJy"),
            ours: format!("{gm:.1} Jy; S^t {t:.2} mJy, S^c {c:.2} mJy"),
            tolerance: "0.5 Jy and 0.5 mJy (the table's rounding)".into(),
            verdict: Verdict::of(ok),
            explanation: (!ok).then(|| "Not explained yet.".to_string()),
            figures: Vec::new(),
        });
    }
    Ok(items)
}
