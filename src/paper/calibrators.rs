//! Table 5-1: the probability of finding a phase-referencing calibrator near a random
//! northern target, from the built-in catalogue through eq 5-1 and the Monte Carlo of
//! `aris calibrators --table-5-1` (`crate::calibrators_cmd`), with figure 5-1's sky map.

use std::path::Path;

use anyhow::{Context, Result};

use super::{Item, Verdict, within};
use crate::calibrators_cmd::{self, Band, CatalogueChoice, LimitPolicy, ProbabilityQuery};

/// Random targets per band (0.7 s for the three on this machine; the binomial error is then
/// under 0.05 percentage points).
const TRIALS: u64 = 1_000_000;

/// How far ours may be from the paper's probability, percentage points: the paper's
/// catalogue and fits are not ours, so only the trend of the frequencies is expected, and
/// a few points would already be close.
const TOLERANCE_POINTS: f64 = 3.0;

/// Why ours is lower (issue 19, item 6; the README's calibrator section has the variants).
const EXPLANATION: &str = "Lower at every band although our catalogue (rfc_2015a, 9,120 \
    sources) is newer and larger than the paper's (at most 3,357 + 3,481): the estimate is \
    dominated by the flux model, not the counts. Ours puts a single Gaussian (eq 5-1) through \
    the total flux and the unresolved (8,000-km) flux and stretches it to 25,000 km, where it \
    falls steeply; the paper fitted eq 5-1 to the visibility curves of its FITS-IDI data \
    where it had them and took the best epoch, which follows compact cores better. Without \
    the extrapolation in baseline (`aris calibrators --table-5-1 --baseline 8000`) ours is \
    99.8 / 84 / 41 %, so the paper's values lie between the two; the paper's way is not \
    reproduced yet (its 2005f_astro FITS-IDI data are not in the project).";

/// The three rows of table 5-1, writing figure 5-1's sky map into `out/fig5-1`.
pub fn items(out: &Path) -> Result<Vec<Item>> {
    let cat = calibrators_cmd::load(&CatalogueChoice {
        path: None,
        format: None,
        options: catalogues::ReadOptions::default(),
    })
    .context("reading the built-in calibrator catalogue")?;
    let rows: Vec<_> = calibrators_cmd::TABLE_5_1
        .iter()
        .map(|&(hz, flux, sep_deg, _)| {
            let q = ProbabilityQuery {
                band: Band {
                    frequency_hz: hz,
                    baseline_m: 25_000e3,
                    limits: LimitPolicy::Exclude,
                },
                min_flux_jy: flux,
                max_sep_rad: sep_deg.to_radians(),
                region: catalogues::SkyRegion::northern(),
                trials: TRIALS,
                seed: 1,
            };
            calibrators_cmd::probability(&cat, &q, false)
        })
        .collect();
    let dir = out.join("fig5-1");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let png = dir.join("sky_map.png");
    crate::sky_plots::sky_map(&png, &rows).with_context(|| format!("writing {}", png.display()))?;
    let items = rows
        .iter()
        .zip(calibrators_cmd::TABLE_5_1)
        .map(|(r, (hz, flux, sep_deg, paper))| {
            let ghz = hz / 1e9;
            let ours = 100.0 * r.result.probability;
            let ok = within(ours, paper, TOLERANCE_POINTS);
            Item {
                id: format!("table-5-1/{ghz}"),
                source: "table 5-1, section 5.1".into(),
                what: format!(
                    "{ghz} GHz: probability of a calibrator of S^c >= {:.0} mJy on a 25,000-km \
                     baseline within {sep_deg:.0} deg of a random northern target",
                    flux * 1e3
                ),
                paper: format!(
                    "\"Our Monte Carlo simulations showed that the probabilities are 86, 43, \
                     and 20% at 8.4, 22, and 43 GHz, respectively\": {paper:.0} %"
                ),
                ours: format!(
                    "{ours:.1} +- {:.2} % ({} candidates among the {} sources with an estimate \
                     of the {} in rfc_2015a; {} targets, seed 1)",
                    100.0 * r.result.sigma,
                    r.candidates,
                    r.sources_used,
                    cat.sources.len(),
                    r.result.trials
                ),
                tolerance: format!("{TOLERANCE_POINTS:.0} percentage points"),
                verdict: Verdict::of(ok),
                explanation: (!ok).then(|| EXPLANATION.to_string()),
                figures: vec!["fig5-1/sky_map.png".into()],
            }
        })
        .collect();
    Ok(items)
}
