//! `aris report DIR`: the figures of a finished sweep and `report.md`, which puts our results
//! beside the paper's stated conclusions. The conclusions are data (the `[[claim]]` tables of
//! the sweep file, quoting the paper); everything said about our results is computed here.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow};

use super::plots::{self, LOSS_THRESHOLD, axis_index, snr_series};
use super::results::{PointResult, SweepResults};
use super::spec::{Claim, PlotSpec};

/// One claim checked.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Verdict {
    /// The paper's words.
    pub paper: String,
    /// Which points.
    pub scope: String,
    /// What our results say.
    pub ours: String,
    /// "agrees", "differs" or "no data".
    pub verdict: &'static str,
}

fn matches(r: &SweepResults, p: &PointResult, w: &BTreeMap<String, String>) -> Result<bool> {
    for (axis, label) in w {
        let a = axis_index(r, axis)?;
        if !r.axes[a].labels.contains(label) {
            return Err(anyhow!(
                "claim: axis \"{axis}\" has no level \"{label}\" (levels: {})",
                r.axes[a].labels.join(", ")
            ));
        }
        if &p.labels[a] != label {
            return Ok(false);
        }
    }
    Ok(true)
}

/// Where the coherence loss first reaches the threshold along increasing `xs`: interpolated
/// in log x; `None` if even the first value fails, `Some(inf)` if none does.
pub fn allowable(xs: &[f64], loss: &[f64]) -> Option<f64> {
    if loss.first().is_none_or(|l| *l >= LOSS_THRESHOLD) {
        return None;
    }
    for i in 1..xs.len() {
        if loss[i] >= LOSS_THRESHOLD {
            let t = (LOSS_THRESHOLD - loss[i - 1]) / (loss[i] - loss[i - 1]);
            return Some((xs[i - 1].ln() + t * (xs[i].ln() - xs[i - 1].ln())).exp());
        }
    }
    Some(f64::INFINITY)
}

fn fmt_sep(v: Option<f64>, xs: &[f64]) -> String {
    match v {
        None => format!(
            "none (fails at {})",
            xs.first().copied().unwrap_or(f64::NAN)
        ),
        Some(x) if x.is_infinite() => format!(">= {}", xs.last().copied().unwrap_or(f64::NAN)),
        Some(x) => format!("{x:.2}"),
    }
}

/// Allowable separations along `along`, one per combination of every other axis.
fn crossings(
    r: &SweepResults,
    along: usize,
    selected: &[&PointResult],
) -> Vec<(Vec<String>, Option<f64>)> {
    let mut groups: BTreeMap<Vec<usize>, Vec<&PointResult>> = BTreeMap::new();
    for p in selected {
        let mut k = p.levels.clone();
        k[along] = usize::MAX;
        groups.entry(k).or_default().push(p);
    }
    groups
        .into_values()
        .map(|mut ps| {
            ps.sort_by_key(|p| p.levels[along]);
            let xs: Vec<f64> = ps.iter().map(|p| p.values[along]).collect();
            let loss: Vec<f64> = ps.iter().map(|p| p.coherence_loss).collect();
            let labels = ps[0]
                .labels
                .iter()
                .enumerate()
                .filter(|(a, _)| *a != along)
                .map(|(a, l)| format!("{} {}", r.axes[a].name, l))
                .collect();
            (labels, allowable(&xs, &loss))
        })
        .collect()
}

/// What our results say about a claim, and the verdict ("agrees", "differs", "no data").
type Finding = (String, &'static str);

/// The points a claim's `where` selects.
fn selected<'r>(r: &'r SweepResults, c: &Claim) -> Result<Vec<&'r PointResult>> {
    r.points
        .iter()
        .filter_map(|p| {
            matches(r, p, &c.r#where)
                .map(|m| m.then_some(p))
                .transpose()
        })
        .collect()
}

/// Check one claim.
pub fn check(r: &SweepResults, c: &Claim) -> Result<Verdict> {
    let selected = selected(r, c)?;
    let scope = if c.r#where.is_empty() {
        "every point".to_string()
    } else {
        c.r#where
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (ours, verdict) = if selected.is_empty() {
        ("no points".into(), "no data")
    } else {
        finding(r, c, &selected)?
    };
    Ok(Verdict {
        paper: c.paper.clone(),
        scope,
        ours,
        verdict,
    })
}

/// What the selected points (at least one) say about the claim, by its kind.
fn finding(r: &SweepResults, c: &Claim, selected: &[&PointResult]) -> Result<Finding> {
    let (low, high) = (
        c.low.unwrap_or(f64::NEG_INFINITY),
        c.high.unwrap_or(f64::INFINITY),
    );
    let along = c.along.as_deref().map(|a| axis_index(r, a)).transpose()?;
    let along = || along.ok_or_else(|| anyhow!("claim {} needs along", c.kind));
    match c.kind.as_str() {
        "max-separation" => Ok(max_separation(r, selected, along()?, low, high)),
        "offset-below" => Ok(offset_below(selected, high)),
        "odda-insensitive" => Ok(odda_insensitive(r, selected, along()?, c.at, high)),
        "xi-range" | "thermal-loss" => Ok(saturation_fits(r, c, selected, along()?, low, high)),
        "value" => Ok(value_at(r, selected, along()?, c.at, low, high)),
        other => Err(anyhow!(
            "claim: unknown kind \"{other}\" (max-separation, offset-below, odda-insensitive, xi-range, thermal-loss, value)"
        )),
    }
}

/// "max-separation": where the loss reaches 39 % along axis `a` lies within the paper's
/// `low`-`high` (to a factor sqrt 2), or, with `high` 0, no separation keeps it below.
fn max_separation(
    r: &SweepResults,
    selected: &[&PointResult],
    a: usize,
    low: f64,
    high: f64,
) -> Finding {
    let xs = &r.axes[a].values;
    let cr = crossings(r, a, selected);
    let finite: Vec<f64> = cr.iter().filter_map(|(_, v)| *v).collect();
    let none = cr.iter().filter(|(_, v)| v.is_none()).count();
    let (lo, hi) = (
        finite.iter().copied().fold(f64::INFINITY, f64::min),
        finite.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let ours = if finite.is_empty() {
        format!(
            "no separation keeps the loss below 39 % (fails at {} {} in all {} cases)",
            xs[0],
            r.axes[a].unit,
            cr.len()
        )
    } else {
        format!(
            "loss reaches 39 % at {}-{} {} over {} cases{}",
            fmt_sep(Some(lo), xs),
            fmt_sep(Some(hi), xs),
            r.axes[a].unit,
            cr.len(),
            if none > 0 {
                format!(" ({none} fail already at {})", xs[0])
            } else {
                String::new()
            }
        )
    };
    let verdict = if high <= 0.0 {
        if finite.is_empty() || hi < xs[0] {
            "agrees"
        } else {
            "differs"
        }
    } else if !finite.is_empty() && hi >= low / 2f64.sqrt() && lo <= high * 2f64.sqrt() {
        "agrees"
    } else {
        "differs"
    };
    (ours, verdict)
}

/// "offset-below": the median astrometric offset of the points below 39 % loss is at most
/// `high`.
fn offset_below(selected: &[&PointResult], high: f64) -> Finding {
    let mut s: Vec<f64> = selected
        .iter()
        .filter(|p| p.coherence_loss < LOSS_THRESHOLD)
        .map(|p| p.astrometric_offset_uas)
        .collect();
    if s.is_empty() {
        return ("no point keeps the loss below 39 %".into(), "no data");
    }
    s.sort_by(f64::total_cmp);
    let median = s[s.len() / 2];
    let below = s.iter().filter(|v| **v <= high).count();
    (
        format!(
            "where the loss is below 39 % ({} points): median {median:.1} uas, {below} of {} below {high} uas, largest {:.1} uas",
            s.len(),
            s.len(),
            s[s.len() - 1]
        ),
        if median <= high { "agrees" } else { "differs" },
    )
}

/// "odda-insensitive": the loss changes by at most `high` along axis `a` up to `at`.
fn odda_insensitive(
    r: &SweepResults,
    selected: &[&PointResult],
    a: usize,
    at: Option<f64>,
    high: f64,
) -> Finding {
    let at = at.unwrap_or(f64::INFINITY);
    let mut groups: BTreeMap<Vec<usize>, Vec<&PointResult>> = BTreeMap::new();
    for p in selected {
        let mut k = p.levels.clone();
        k[a] = usize::MAX;
        groups.entry(k).or_default().push(p);
    }
    let spread = |f: &dyn Fn(&PointResult) -> bool| {
        groups
            .values()
            .map(|ps| {
                let v: Vec<f64> = ps
                    .iter()
                    .filter(|p| f(p))
                    .map(|p| p.coherence_loss)
                    .collect();
                v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                    - v.iter().copied().fold(f64::INFINITY, f64::min)
            })
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max)
    };
    let below = spread(&|p| p.values[a] <= at);
    let all = spread(&|_| true);
    let ours = if at.is_finite() {
        format!(
            "largest change of the loss with {} up to {at}: {:.1} points; over the whole range: {:.1} points",
            r.axes[a].name,
            below * 100.0,
            all * 100.0
        )
    } else {
        format!(
            "largest change of the loss with {} over its range: {:.1} points",
            r.axes[a].name,
            all * 100.0
        )
    };
    (ours, if below <= high { "agrees" } else { "differs" })
}

/// "xi-range" (the fitted xi within `low`-`high`, to 0.1) and "thermal-loss" (the loss
/// exp(-at xi) at most `high`), from the saturation fits of the series along axis `a`.
fn saturation_fits(
    r: &SweepResults,
    c: &Claim,
    selected: &[&PointResult],
    a: usize,
    low: f64,
    high: f64,
) -> Finding {
    let sel: Vec<usize> = selected.iter().map(|p| p.point).collect();
    let mut sub = r.clone();
    sub.points.retain(|p| sel.contains(&p.point));
    let fits: Vec<f64> = snr_series(&sub, a)
        .iter()
        .filter_map(|s| s.fit.map(|f| f.xi))
        .collect();
    if fits.is_empty() {
        return ("no series to fit".into(), "no data");
    }
    let (lo, hi) = (
        fits.iter().copied().fold(f64::INFINITY, f64::min),
        fits.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    if c.kind == "xi-range" {
        return (
            format!("xi {lo:.2}-{hi:.2} over {} series", fits.len()),
            if lo >= low - 0.1 && hi <= high + 0.1 {
                "agrees"
            } else {
                "differs"
            },
        );
    }
    let at = c.at.unwrap_or(4.0);
    let (l0, l1) = ((-at * hi).exp(), (-at * lo).exp());
    (
        format!(
            "thermal loss exp(-{at} xi) {:.1}-{:.1} % over {} series (xi {lo:.2}-{hi:.2})",
            l0 * 100.0,
            l1 * 100.0,
            fits.len()
        ),
        if l1 <= high { "agrees" } else { "differs" },
    )
}

/// "value": the astrometric offset at `at` along axis `a` lies within `low`-`high`.
fn value_at(
    r: &SweepResults,
    selected: &[&PointResult],
    a: usize,
    at: Option<f64>,
    low: f64,
    high: f64,
) -> Finding {
    let at = at.unwrap_or(f64::NAN);
    let Some(p) = selected.iter().find(|p| (p.values[a] - at).abs() < 1e-9) else {
        return (format!("no point at {} = {at}", r.axes[a].name), "no data");
    };
    (
        format!(
            "astrometric offset {:.1} uas at {} {at} {} (coherence {:.3})",
            p.astrometric_offset_uas, r.axes[a].name, r.axes[a].unit, p.coherence
        ),
        if (low..=high).contains(&p.astrometric_offset_uas) {
            "agrees"
        } else {
            "differs"
        },
    )
}

/// Draw the figures and write `report.md` into `dir`; returns its path.
pub fn write(dir: &Path) -> Result<PathBuf> {
    let grid = super::load_folder(dir)?;
    let r = super::read_results(dir)?;
    let mut md = String::new();
    write_head(&mut md, &r);
    if !grid.spec.claim.is_empty() {
        write_claims(&mut md, &r, &grid.spec.claim)?;
    }
    for plot in &grid.spec.plot {
        let path = plots::draw(dir, &r, plot)?;
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let _ = writeln!(md, "## {}\n\n![{}]({})\n", plot.file, plot.kind, name);
        match plot.kind.as_str() {
            "coherence-loss" => write_crossings(&mut md, &r, plot)?,
            "coherence-snr" => write_fits(&mut md, &r, plot)?,
            _ => {}
        }
    }
    let path = dir.join("report.md");
    std::fs::write(&path, md).map_err(|e| anyhow!("writing {}: {e}", path.display()))?;
    Ok(path)
}

/// The report's title, what the sweep ran, and its axes.
fn write_head(md: &mut String, r: &SweepResults) {
    let _ = writeln!(
        md,
        "# {}\n",
        if r.title.is_empty() {
            &r.name
        } else {
            &r.title
        }
    );
    let _ = writeln!(
        md,
        "Sweep `{}`: {} points x {} position angles x {} seed(s) = {} simulations, averaged per point over the angles as section 4.2.1 does. Generated by `aris report` from `results.json`; the paper's sentences come from the sweep file's `[[claim]]` tables, everything about our results is computed.\n",
        r.name,
        r.points.len(),
        r.position_angles_deg.len(),
        r.seeds.len(),
        r.n_simulations
    );
    let _ = writeln!(
        md,
        "Axes: {}\n",
        r.axes
            .iter()
            .map(|a| format!("{} ({})", a.name, a.labels.join(", ")))
            .collect::<Vec<_>>()
            .join("; ")
    );
}

/// The table of the paper's conclusions, each checked.
fn write_claims(md: &mut String, r: &SweepResults, claims: &[Claim]) -> Result<()> {
    let _ = writeln!(md, "## Beside the paper's conclusions\n");
    let _ = writeln!(
        md,
        "| the paper says | points | our results | |\n|---|---|---|---|"
    );
    for c in claims {
        let v = check(r, c)?;
        let _ = writeln!(
            md,
            "| {} | {} | {} | **{}** |",
            v.paper.replace('|', "/"),
            v.scope,
            v.ours,
            v.verdict
        );
    }
    let _ = writeln!(md);
    Ok(())
}

/// Under a coherence-loss plot: where the loss reaches 39 % along its x axis, per case.
fn write_crossings(md: &mut String, r: &SweepResults, plot: &PlotSpec) -> Result<()> {
    let a = axis_index(r, plot.x.as_deref().unwrap_or(""))?;
    let all: Vec<&PointResult> = r.points.iter().collect();
    let _ = writeln!(
        md,
        "Where the coherence loss reaches 39 % along {} ({}):\n",
        r.axes[a].name, r.axes[a].unit
    );
    let _ = writeln!(md, "| case | allowable {} |\n|---|---|", r.axes[a].name);
    for (labels, v) in crossings(r, a, &all) {
        let _ = writeln!(
            md,
            "| {} | {} |",
            labels.join(", "),
            fmt_sep(v, &r.axes[a].values)
        );
    }
    let _ = writeln!(md);
    Ok(())
}

/// Under a coherence-SNR plot: the saturation fit of every series.
fn write_fits(md: &mut String, r: &SweepResults, plot: &PlotSpec) -> Result<()> {
    let a = axis_index(r, plot.x.as_deref().unwrap_or(""))?;
    let _ = writeln!(
        md,
        "| series | Q0 | xi | RMS residual | SNR_c at xi SNR_c = 1 |\n|---|---|---|---|---|"
    );
    for s in snr_series(r, a) {
        let name = s
            .labels
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect::<Vec<_>>()
            .join(", ");
        match s.fit {
            Some(f) => {
                let _ = writeln!(
                    md,
                    "| {name} | {:.3} | {:.2} | {:.3} | {:.2} |",
                    f.q0,
                    f.xi,
                    f.rms,
                    1.0 / f.xi
                );
            }
            None => {
                let _ = writeln!(md, "| {name} | - | - | - | - |");
            }
        }
    }
    let _ = writeln!(md);
    Ok(())
}
