//! `aris calibrators`: calibrator availability from a real catalogue (section 5.1): the
//! candidates around one target ranked through the section-3 error budget, and the Monte Carlo
//! probability of finding a calibrator (table 5-1), with sky plots (figure 5-1).
//!
//! The catalogue work (reading, eq 5-1, sky search, Monte Carlo) is in the `catalogues` crate;
//! the ranking is `budget::rank_calibrators`; this module joins them and prints.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use catalogues::{
    Catalogue, ExtrapolationConfig, Format, Prediction, ReadOptions, SkyIndex, SkyRegion,
};
use serde::Serialize;

/// Table 5-1 of the paper: (band Hz, minimum flux Jy, maximum separation deg, paper's
/// probability %), northern sky.
pub const TABLE_5_1: [(f64, f64, f64, f64); 3] = [
    (8.4e9, 0.050, 5.0, 86.0),
    (22e9, 0.060, 3.0, 43.0),
    (43e9, 0.100, 2.0, 20.0),
];

/// The table 5-1 row of a band within 0.5 GHz of one of its bands.
pub fn table_5_1_row(band_hz: f64) -> Option<(f64, f64, f64, f64)> {
    TABLE_5_1
        .iter()
        .copied()
        .find(|r| (r.0 - band_hz).abs() < 0.5e9)
}

/// How predictions that rest on a catalogue upper limit are treated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
pub enum LimitPolicy {
    /// Not candidates (an upper limit is no evidence of a usable calibrator).
    Exclude,
    /// Use the limit as if it were a measurement.
    AsMeasured,
}

/// Which catalogue and how to read and extrapolate it.
#[derive(Clone, Debug)]
pub struct CatalogueChoice {
    /// The file; the built-in rfc_2015a when None.
    pub path: Option<PathBuf>,
    /// The format; detected when None.
    pub format: Option<Format>,
    /// Reader options (skip bad lines, baselines of the flux columns).
    pub options: ReadOptions,
}

/// Read the chosen catalogue.
pub fn load(choice: &CatalogueChoice) -> Result<Catalogue, catalogues::CatalogueError> {
    match &choice.path {
        Some(p) => catalogues::read(p, choice.format.clone(), &choice.options),
        None => catalogues::parse(
            catalogues::RFC_2015A,
            catalogues::RFC_2015A_NAME,
            Some(Format::Rfc),
            &choice.options,
        ),
    }
}

/// What the eq 5-1 predictions are for.
#[derive(Clone, Debug, Serialize)]
pub struct Band {
    /// Observing frequency, Hz.
    pub frequency_hz: f64,
    /// Projected (space) baseline, m.
    pub baseline_m: f64,
    /// Upper-limit policy.
    pub limits: LimitPolicy,
}

/// Every source's eq 5-1 prediction at the band, None where it cannot be made (no X band, or
/// no S band away from X) or is excluded by the limit policy.
pub fn predictions(cat: &Catalogue, band: &Band) -> Vec<Option<Prediction>> {
    let cfg = ExtrapolationConfig::default();
    cat.sources
        .iter()
        .map(|s| {
            catalogues::predict(s, band.frequency_hz, band.baseline_m, &cfg)
                .filter(|p| band.limits == LimitPolicy::AsMeasured || !p.from_limit)
        })
        .collect()
}

/// One candidate around a target.
#[derive(Clone, Debug, Serialize)]
pub struct TargetCandidate {
    /// Catalogue name.
    pub name: String,
    /// Right ascension, deg.
    pub ra_deg: f64,
    /// Declination, deg.
    pub dec_deg: f64,
    /// Separation from the target, deg.
    pub separation_deg: f64,
    /// Position angle from the target, deg (north through east).
    pub position_angle_deg: f64,
    /// The eq 5-1 prediction.
    pub prediction: Prediction,
    /// Its section-3 budget at this separation and flux (space baseline).
    pub budget: budget::RankedCandidate,
    /// Single-scan SNR at least the required minimum (section 4.3: SNR^c > 4).
    pub usable: bool,
}

/// The answer for one target.
#[derive(Clone, Debug, Serialize)]
pub struct TargetReport {
    /// The catalogue.
    pub catalogue: String,
    /// Target RA, Dec (rad).
    pub target_rad: (f64, f64),
    /// The band.
    pub band: Band,
    /// Search radius, deg.
    pub max_sep_deg: f64,
    /// Minimum predicted flux, Jy.
    pub min_flux_jy: f64,
    /// Minimum single-scan calibrator SNR for "usable".
    pub min_snr: f64,
    /// Candidates, best first: usable ones by budget total, then the rest.
    pub candidates: Vec<TargetCandidate>,
    /// Catalogue sources within the radius.
    pub sources_in_radius: usize,
    /// ... of which without an estimate at this band (or excluded as upper limits).
    pub without_estimate: usize,
    /// ... of which predicted below the minimum flux.
    pub below_min_flux: usize,
    /// All catalogue sources within 1.5 radii (RA, Dec rad), for the plot.
    pub field: Vec<(f64, f64)>,
}

/// The candidates within `max_sep_rad` of the target with a predicted flux of at least
/// `min_flux_jy`, each with the section-3 budget (table 3-1 conditions at the band, the
/// projected baseline of `band`) at its separation and predicted flux, best first.
pub fn around_target(
    cat: &Catalogue,
    target: (f64, f64),
    band: &Band,
    max_sep_rad: f64,
    min_flux_jy: f64,
    min_snr: f64,
) -> Result<TargetReport> {
    let preds = predictions(cat, band);
    let positions: Vec<(f64, f64)> = cat.sources.iter().map(|s| (s.ra_rad, s.dec_rad)).collect();
    let index = SkyIndex::new(&positions);
    let mut base = budget::BudgetInputs::table_3_1(band.frequency_hz);
    base.baseline_length_m = band.baseline_m;
    let near = index.within(target.0, target.1, max_sep_rad);
    let (mut without, mut below) = (0, 0);
    let mut candidates = Vec::new();
    for &(i, sep) in &near {
        let Some(p) = preds[i] else {
            without += 1;
            continue;
        };
        if !(p.flux_jy >= min_flux_jy && p.flux_jy > 0.0) {
            below += 1;
            continue;
        }
        let s = &cat.sources[i];
        let c = budget::Candidate {
            name: s.name.clone(),
            separation_rad: sep.max(1e-12),
            flux_jy: p.flux_jy,
        };
        let ranked = budget::rank_calibrators(&base, std::slice::from_ref(&c))
            .with_context(|| format!("the budget of {}", s.name))?;
        let Some(r) = ranked.into_iter().next() else {
            continue;
        };
        candidates.push(TargetCandidate {
            name: s.name.clone(),
            ra_deg: s.ra_rad.to_degrees(),
            dec_deg: s.dec_rad.to_degrees(),
            separation_deg: sep.to_degrees(),
            position_angle_deg: catalogues::sky::position_angle_rad(
                target.0, target.1, s.ra_rad, s.dec_rad,
            )
            .to_degrees(),
            prediction: p,
            usable: r.snr_calibrator_scan >= min_snr,
            budget: r,
        });
    }
    candidates.sort_by(|a, b| {
        b.usable
            .cmp(&a.usable)
            .then(a.budget.total_rad.total_cmp(&b.budget.total_rad))
    });
    let field = index
        .within(target.0, target.1, 1.5 * max_sep_rad)
        .into_iter()
        .map(|(i, _)| positions[i])
        .collect();
    Ok(TargetReport {
        catalogue: cat.file.clone(),
        target_rad: target,
        band: band.clone(),
        max_sep_deg: max_sep_rad.to_degrees(),
        min_flux_jy,
        min_snr,
        candidates,
        sources_in_radius: near.len(),
        without_estimate: without,
        below_min_flux: below,
        field,
    })
}

fn sexagesimal(rad: f64, hours: bool) -> String {
    let v = if hours {
        rad.to_degrees() / 15.0
    } else {
        rad.to_degrees()
    };
    let sign = if v < 0.0 {
        "-"
    } else if hours {
        ""
    } else {
        "+"
    };
    let a = v.abs();
    let d = a.trunc();
    let m = ((a - d) * 60.0).trunc();
    let s = ((a - d) * 60.0 - m) * 60.0;
    format!("{sign}{d:02.0}:{m:02.0}:{s:04.1}")
}

/// The target answer as a table.
pub fn render_target(r: &TargetReport) -> String {
    let mut out = format!(
        "calibrators within {:.1} deg of {} {} at {:.1} GHz, predicted flux on a {:.0}-km baseline >= {:.0} mJy ({})\n\
         ranked by the section-3 budget (table 3-1 conditions, space baseline): usable (SNR/scan >= {:.0}) first, then by total\n\n",
        r.max_sep_deg,
        sexagesimal(r.target_rad.0, true),
        sexagesimal(r.target_rad.1, false),
        r.band.frequency_hz / 1e9,
        r.band.baseline_m / 1e3,
        r.min_flux_jy * 1e3,
        r.catalogue,
        r.min_snr,
    );
    out.push_str(
        "rank  name           sep(deg)  PA(deg)  S(nu,B)(mJy)  alpha   beta   SNR/scan  systematic  thermal  total(deg)  coherence\n",
    );
    for (k, c) in r.candidates.iter().enumerate() {
        let p = &c.prediction;
        let ab = |x: Option<f64>| x.map_or("   -  ".to_string(), |v| format!("{v:6.2}"));
        // Angles past a few radians only say "hopeless"; keep the columns readable.
        let deg = |x: f64| {
            if x < 1e4 {
                format!("{x:.1}")
            } else {
                ">1e4".to_string()
            }
        };
        let _ = writeln!(
            out,
            "{:>4}  {:13} {:>8.2}  {:>7.0}  {:>12.1}  {} {}  {:>8.1}  {:>10.1}  {:>7}  {:>10}  {:>9.3}{}{}",
            k + 1,
            c.name,
            c.separation_deg,
            c.position_angle_deg,
            p.flux_jy * 1e3,
            ab(p.alpha),
            ab(p.beta),
            c.budget.snr_calibrator_scan,
            c.budget.systematic_rad.to_degrees(),
            deg(c.budget.thermal_calibrator_rad.to_degrees()),
            deg(c.budget.total_deg),
            c.budget.coherence,
            if c.usable { "" } else { "  SNR too low" },
            if p.from_limit {
                "  (from an upper limit)"
            } else {
                ""
            },
        );
    }
    if r.candidates.is_empty() {
        out.push_str("  (none)\n");
    }
    let _ = writeln!(
        out,
        "\n{} catalogue sources within {:.1} deg: {} candidates, {} predicted below {:.0} mJy, {} without an estimate at this band \
         (no X-band fit, no S band away from X, or resting on an upper limit)",
        r.sources_in_radius,
        r.max_sep_deg,
        r.candidates.len(),
        r.below_min_flux,
        r.min_flux_jy * 1e3,
        r.without_estimate
    );
    out
}

/// Write `candidates.csv` into `out` (the command adds the sky plot, `sky_plots`).
pub fn write_target(out: &Path, r: &TargetReport) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut csv = String::from(
        "rank,name,ra_deg,dec_deg,separation_deg,position_angle_deg,predicted_flux_jy,s0_jy,delta_mas,alpha,beta,from_upper_limit,snr_scan,systematic_deg,thermal_deg,total_deg,coherence,usable\n",
    );
    let mas = 180.0 / std::f64::consts::PI * 3.6e6;
    for (k, c) in r.candidates.iter().enumerate() {
        let p = &c.prediction;
        let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.4}"));
        let _ = writeln!(
            csv,
            "{},{},{:.6},{:.6},{:.4},{:.1},{:.5},{:.5},{:.4},{},{},{},{:.2},{:.2},{:.2},{:.2},{:.4},{}",
            k + 1,
            c.name,
            c.ra_deg,
            c.dec_deg,
            c.separation_deg,
            c.position_angle_deg,
            p.flux_jy,
            p.s0_jy,
            p.delta_rad * mas,
            opt(p.alpha),
            opt(p.beta),
            p.from_limit,
            c.budget.snr_calibrator_scan,
            c.budget.systematic_rad.to_degrees(),
            c.budget.thermal_calibrator_rad.to_degrees(),
            c.budget.total_deg,
            c.budget.coherence,
            c.usable
        );
    }
    let path = out.join("candidates.csv");
    std::fs::write(&path, csv).with_context(|| format!("writing {}", path.display()))
}

/// The Monte Carlo question (one row of table 5-1).
#[derive(Clone, Debug, Serialize)]
pub struct ProbabilityQuery {
    /// The band.
    pub band: Band,
    /// Minimum predicted flux, Jy.
    pub min_flux_jy: f64,
    /// Maximum separation, rad.
    pub max_sep_rad: f64,
    /// Region of the targets.
    pub region: SkyRegion,
    /// Random targets.
    pub trials: u64,
    /// Seed.
    pub seed: u64,
}

/// One Monte Carlo answer.
#[derive(Clone, Debug, Serialize)]
pub struct ProbabilityReport {
    /// The question.
    pub query: ProbabilityQuery,
    /// The estimate and its binomial error.
    pub result: catalogues::Probability,
    /// Sources with an estimate at this band ("used in the analysis", figure 5-1's dots).
    pub sources_used: usize,
    /// Candidates: sources with a predicted flux >= the minimum (figure 5-1's open circles).
    pub candidates: usize,
    /// Candidates inside the region (declination band).
    pub candidates_in_region: usize,
    /// Wall-clock time of the Monte Carlo, s.
    pub seconds: f64,
    /// Positions (RA, Dec rad) of the sources used and whether each is a candidate.
    #[serde(skip)]
    pub points: Vec<(f64, f64, bool)>,
}

/// Run the Monte Carlo for `q` on `cat`, with a progress bar if `progress`.
pub fn probability(cat: &Catalogue, q: &ProbabilityQuery, progress: bool) -> ProbabilityReport {
    let preds = predictions(cat, &q.band);
    let mut points = Vec::new();
    let mut cands = Vec::new();
    for (s, p) in cat.sources.iter().zip(&preds) {
        if let Some(p) = p {
            let is = p.flux_jy >= q.min_flux_jy && p.flux_jy > 0.0;
            points.push((s.ra_rad, s.dec_rad, is));
            if is {
                cands.push((s.ra_rad, s.dec_rad));
            }
        }
    }
    let index = SkyIndex::new(&cands);
    let bar = if progress && q.trials >= 2_000_000 {
        indicatif::ProgressBar::new(q.trials)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let t0 = std::time::Instant::now();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let result = catalogues::monte_carlo(
        &index,
        q.region,
        q.max_sep_rad,
        q.trials,
        q.seed,
        threads,
        &|n| bar.inc(n),
    );
    bar.finish_and_clear();
    ProbabilityReport {
        query: q.clone(),
        result,
        sources_used: points.len(),
        candidates: cands.len(),
        candidates_in_region: cands.iter().filter(|c| q.region.contains_dec(c.1)).count(),
        seconds: t0.elapsed().as_secs_f64(),
        points,
    }
}

fn region_text(r: &SkyRegion) -> String {
    format!(
        "dec {:+.0} to {:+.0} deg",
        r.dec_min_rad.to_degrees(),
        r.dec_max_rad.to_degrees()
    )
}

/// One Monte Carlo answer as text.
pub fn render_probability(r: &ProbabilityReport, catalogue: &str) -> String {
    let q = &r.query;
    format!(
        "probability of a calibrator with S({:.1} GHz, {:.0} km) >= {:.0} mJy within {:.1} deg of a random target ({}), {}:\n  \
         P = {:.1} +- {:.2} %  ({} of {} targets, seed {}, {:.2} s)\n  \
         {} sources with an estimate at this band, {} candidates ({} in the region)\n",
        q.band.frequency_hz / 1e9,
        q.band.baseline_m / 1e3,
        q.min_flux_jy * 1e3,
        q.max_sep_rad.to_degrees(),
        region_text(&q.region),
        catalogue,
        100.0 * r.result.probability,
        100.0 * r.result.sigma,
        r.result.hits,
        r.result.trials,
        q.seed,
        r.seconds,
        r.sources_used,
        r.candidates,
        r.candidates_in_region,
    )
}

/// Table 5-1 beside the paper's.
pub fn render_table_5_1(rows: &[ProbabilityReport], catalogue: &str) -> String {
    let mut out = format!(
        "table 5-1 from {catalogue} (eq 5-1 extrapolated to a {:.0}-km baseline; {}; {} targets each)\n\n\
         band      S^c        dtheta   sources used  candidates   P (ours)          P (paper)\n",
        rows.first()
            .map_or(25_000.0, |r| r.query.band.baseline_m / 1e3),
        rows.first()
            .map_or(String::new(), |r| region_text(&r.query.region)),
        rows.first().map_or(0, |r| r.result.trials),
    );
    for r in rows {
        let q = &r.query;
        let paper =
            table_5_1_row(q.band.frequency_hz).map_or("-".to_string(), |p| format!("{:.0} %", p.3));
        let _ = writeln!(
            out,
            "{:>4.1} GHz  >= {:>3.0} mJy  <= {:.0} deg  {:>12}  {:>10}   {:>5.1} +- {:.2} %   {paper}",
            q.band.frequency_hz / 1e9,
            q.min_flux_jy * 1e3,
            q.max_sep_rad.to_degrees(),
            r.sources_used,
            r.candidates,
            100.0 * r.result.probability,
            100.0 * r.result.sigma,
        );
    }
    out
}
