//! The sweep figures, like the paper's: coherence-loss contour maps on log axes with the
//! 39 % line (figures 4-9, 4-12 to 4-14), astrometric-offset contours (4-10), offset against
//! separation (4-11) and coherence against calibrator SNR with the fitted curves (4-15, 4-16).
//!
//! Axes of the results a plot does not name are held at their first level (said in the
//! panel title).

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::fit::{SaturationFit, fit_saturation};
use super::results::{PointResult, SweepResults};
use super::spec::PlotSpec;

/// Coherence-loss contour levels of figure 4-9, fraction.
pub const LOSS_LEVELS: [f64; 9] = [0.1, 0.2, 0.3, 0.39, 0.5, 0.6, 0.7, 0.8, 0.9];
/// Astrometric-offset contour levels of figure 4-10, uas.
pub const OFFSET_LEVELS: [f64; 4] = [10.0, 30.0, 90.0, 190.0];
/// The threshold of section 4.2.2: 39 % coherence loss (1 rad RMS phase).
pub const LOSS_THRESHOLD: f64 = 0.39;

fn plot_err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plotting: {e}")
}

/// Index of a named axis.
pub fn axis_index(r: &SweepResults, name: &str) -> Result<usize> {
    r.axes.iter().position(|a| a.name == name).ok_or_else(|| {
        anyhow!(
            "no axis \"{name}\" in sweep {} (axes: {})",
            r.name,
            r.axes
                .iter()
                .map(|a| a.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )
    })
}

/// The points by their level indices.
pub fn by_levels(r: &SweepResults) -> BTreeMap<Vec<usize>, &PointResult> {
    r.points.iter().map(|p| (p.levels.clone(), p)).collect()
}

/// Levels of every axis: those given, the first for the rest.
fn levels_with(n_axes: usize, fixed: &[(usize, usize)]) -> Vec<usize> {
    let mut l = vec![0; n_axes];
    for &(a, v) in fixed {
        l[a] = v;
    }
    l
}

fn optional_axis(r: &SweepResults, name: &Option<String>) -> Result<Option<usize>> {
    name.as_deref().map(|n| axis_index(r, n)).transpose()
}

/// Segments of the `level` contour of `z` (grid `z[j][i]` at `x[i]`, `y[j]`) by marching squares.
pub fn contour_segments(x: &[f64], y: &[f64], z: &[Vec<f64>], level: f64) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    for j in 0..y.len().saturating_sub(1) {
        for i in 0..x.len().saturating_sub(1) {
            let c = [
                (x[i], y[j], z[j][i]),
                (x[i + 1], y[j], z[j][i + 1]),
                (x[i + 1], y[j + 1], z[j + 1][i + 1]),
                (x[i], y[j + 1], z[j + 1][i]),
            ];
            if c.iter().any(|p| !p.2.is_finite()) {
                continue;
            }
            let mut cross = Vec::new();
            for k in 0..4 {
                let (a, b) = (c[k], c[(k + 1) % 4]);
                if (a.2 < level) != (b.2 < level) {
                    let t = (level - a.2) / (b.2 - a.2);
                    cross.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                }
            }
            if cross.len() == 2 {
                out.push([cross[0], cross[1]]);
            } else if cross.len() == 4 {
                out.push([cross[0], cross[1]]);
                out.push([cross[2], cross[3]]);
            }
        }
    }
    out
}

/// A chart on log x and y axes (the contour maps).
type LogChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;

/// A chart on linear axes.
type LinearChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One panel of a figure.
type Area<'b> = DrawingArea<BitMapBackend<'b>, Shift>;

/// The axis a plot names for `which` ("x", "y"), which it must name.
fn required_axis(
    r: &SweepResults,
    plot: &PlotSpec,
    name: &Option<String>,
    which: &str,
) -> Result<usize> {
    let name = name
        .as_deref()
        .ok_or_else(|| anyhow!("plot {}: needs {which}", plot.file))?;
    axis_index(r, name)
}

/// The panels of a figure: one row per level of the `rows` axis and one column per level of
/// the `columns` axis (one of each where the plot names none).
struct Panels {
    rows: Option<usize>,
    columns: Option<usize>,
    nrows: usize,
    ncols: usize,
}

impl Panels {
    /// The panels `plot` asks for.
    fn of(r: &SweepResults, plot: &PlotSpec) -> Result<Panels> {
        let rows = optional_axis(r, &plot.rows)?;
        let columns = optional_axis(r, &plot.columns)?;
        Ok(Panels {
            rows,
            columns,
            nrows: rows.map_or(1, |a| r.axes[a].labels.len()),
            ncols: columns.map_or(1, |a| r.axes[a].labels.len()),
        })
    }

    /// The (axis, level) pairs panel `k` (row-major) holds fixed: its row's, then its
    /// column's.
    fn fixed(&self, k: usize) -> Vec<(usize, usize)> {
        let (row, col) = (k / self.ncols, k % self.ncols);
        [self.rows.map(|a| (a, row)), self.columns.map(|a| (a, col))]
            .into_iter()
            .flatten()
            .collect()
    }
}

/// What a contour map draws: the quantity over its x and y axes, whose values are spaced
/// in log.
struct Contours<'r> {
    r: &'r SweepResults,
    /// Coherence loss (else astrometric offset).
    loss: bool,
    xa: usize,
    ya: usize,
    /// The log of the x and y axes' values.
    xs: Vec<f64>,
    ys: Vec<f64>,
}

/// Contour maps (kind "coherence-loss" or "offset").
pub fn contour_map(path: &Path, r: &SweepResults, plot: &PlotSpec) -> Result<()> {
    crate::plots::register_font();
    let loss = plot.kind == "coherence-loss";
    let xa = required_axis(r, plot, &plot.x, "x")?;
    let ya = required_axis(r, plot, &plot.y, "y")?;
    let panels = Panels::of(r, plot)?;
    let map = by_levels(r);
    let root = BitMapBackend::new(
        path,
        (
            420 * panels.ncols as u32 + 20,
            380 * panels.nrows as u32 + 60,
        ),
    )
    .into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let (head, body) = root.split_vertically(50);
    let what = if loss {
        "image coherence loss (%), 39 % line in red"
    } else {
        "astrometric offset (uas)"
    };
    head.draw(&Text::new(
        format!("{}: {what}", r.title),
        (20, 15),
        ("sans-serif", 22),
    ))
    .map_err(plot_err)?;
    let areas = body.split_evenly((panels.nrows, panels.ncols));
    let xs: Vec<f64> = r.axes[xa].values.iter().map(|v| v.ln()).collect();
    let ys: Vec<f64> = r.axes[ya].values.iter().map(|v| v.ln()).collect();
    if xs.iter().chain(&ys).any(|v| !v.is_finite()) || xs.len() < 2 || ys.len() < 2 {
        return Err(anyhow!(
            "plot {}: contour axes need two or more positive values",
            plot.file
        ));
    }
    let contours = Contours {
        r,
        loss,
        xa,
        ya,
        xs,
        ys,
    };
    for (k, area) in areas.iter().enumerate() {
        let fixed = panels.fixed(k);
        let title: Vec<String> = fixed
            .iter()
            .map(|&(a, l)| r.axes[a].labels[l].clone())
            .collect();
        let z = contours.values(&map, &fixed);
        contours.panel(area, title.join(", "), &z)?;
    }
    root.present().map_err(plot_err)?;
    Ok(())
}

impl Contours<'_> {
    /// The quantity on the grid, `z[j][i]` at x level `i` and y level `j`, the other axes
    /// at `fixed` (or their first level); NaN where a point is missing.
    fn values(
        &self,
        map: &BTreeMap<Vec<usize>, &PointResult>,
        fixed: &[(usize, usize)],
    ) -> Vec<Vec<f64>> {
        let n_axes = self.r.axes.len();
        (0..self.ys.len())
            .map(|j| {
                (0..self.xs.len())
                    .map(|i| {
                        let mut f = fixed.to_vec();
                        f.push((self.xa, i));
                        f.push((self.ya, j));
                        map.get(&levels_with(n_axes, &f)).map_or(f64::NAN, |p| {
                            if self.loss {
                                p.coherence_loss
                            } else {
                                p.astrometric_offset_uas
                            }
                        })
                    })
                    .collect()
            })
            .collect()
    }

    /// One panel: its log axes, the shading, the contours and the grid points.
    fn panel(&self, area: &Area, caption: String, z: &[Vec<f64>]) -> Result<()> {
        let (xv, yv) = (&self.r.axes[self.xa].values, &self.r.axes[self.ya].values);
        let (x0, x1) = (xv[0], *xv.last().unwrap_or(&1.0));
        let (y0, y1) = (yv[0], *yv.last().unwrap_or(&1.0));
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(35)
            .y_label_area_size(45)
            .build_cartesian_2d(
                (x0 * 0.9..x1 * 1.1).log_scale(),
                (y0 * 0.9..y1 * 1.1).log_scale(),
            )
            .map_err(plot_err)?;
        let (xaxis, yaxis) = (&self.r.axes[self.xa], &self.r.axes[self.ya]);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(format!("{} ({})", xaxis.name, xaxis.unit))
            .y_desc(format!("{} ({})", yaxis.name, yaxis.unit))
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(plot_err)?;
        self.shade(&mut chart, z)?;
        self.contour_lines(&mut chart, z)?;
        chart
            .draw_series(xv.iter().flat_map(|&x| {
                yv.iter().map(move |&y| {
                    Rectangle::new(
                        [(x * 0.985, y * 0.985), (x * 1.015, y * 1.015)],
                        BLACK.filled(),
                    )
                })
            }))
            .map_err(plot_err)?;
        Ok(())
    }

    /// Shading: bilinear in log coordinates between the grid points, white (none) to red.
    fn shade(&self, chart: &mut LogChart, z: &[Vec<f64>]) -> Result<()> {
        let (xs, ys) = (&self.xs, &self.ys);
        let scale = |v: f64| {
            if self.loss {
                v.clamp(0.0, 1.0)
            } else {
                (v.max(1.0).ln() / 300f64.ln()).clamp(0.0, 1.0)
            }
        };
        let fine = 48;
        for a in 0..fine {
            for b in 0..fine {
                let (u0, u1) = (a as f64 / fine as f64, (a + 1) as f64 / fine as f64);
                let (w0, w1) = (b as f64 / fine as f64, (b + 1) as f64 / fine as f64);
                let lx = xs[0] + (xs[xs.len() - 1] - xs[0]) * (u0 + u1) / 2.0;
                let ly = ys[0] + (ys[ys.len() - 1] - ys[0]) * (w0 + w1) / 2.0;
                let v = bilinear(xs, ys, z, lx, ly);
                if !v.is_finite() {
                    continue;
                }
                let t = scale(v);
                let color = RGBColor(
                    255,
                    (255.0 * (1.0 - 0.75 * t)) as u8,
                    (255.0 * (1.0 - 0.95 * t)) as u8,
                );
                let px = |u: f64| (xs[0] + (xs[xs.len() - 1] - xs[0]) * u).exp();
                let py = |w: f64| (ys[0] + (ys[ys.len() - 1] - ys[0]) * w).exp();
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(px(u0), py(w0)), (px(u1), py(w1))],
                        color.filled(),
                    )))
                    .map_err(plot_err)?;
            }
        }
        Ok(())
    }

    /// The contour lines of figures 4-9 (the 39 % line in red) or 4-10, each labelled.
    fn contour_lines(&self, chart: &mut LogChart, z: &[Vec<f64>]) -> Result<()> {
        let levels: Vec<f64> = if self.loss {
            LOSS_LEVELS.to_vec()
        } else {
            OFFSET_LEVELS.to_vec()
        };
        for level in levels {
            let threshold = self.loss && (level - LOSS_THRESHOLD).abs() < 1e-9;
            let style = if threshold {
                RED.stroke_width(3)
            } else {
                BLACK.stroke_width(1)
            };
            let segs = contour_segments(&self.xs, &self.ys, z, level);
            for s in &segs {
                chart
                    .draw_series(LineSeries::new(
                        s.iter().map(|&(a, b)| (a.exp(), b.exp())),
                        style,
                    ))
                    .map_err(plot_err)?;
            }
            if let Some(s) = segs.get(segs.len() / 2) {
                let label = if self.loss {
                    format!("{:.0}", level * 100.0)
                } else {
                    format!("{level:.0}")
                };
                chart
                    .draw_series(std::iter::once(Text::new(
                        label,
                        (s[0].0.exp(), s[0].1.exp()),
                        ("sans-serif", 12),
                    )))
                    .map_err(plot_err)?;
            }
        }
        Ok(())
    }
}

/// Bilinear interpolation of z on the (log) grid.
fn bilinear(xs: &[f64], ys: &[f64], z: &[Vec<f64>], x: f64, y: f64) -> f64 {
    let find = |v: &[f64], t: f64| {
        let mut i = 0;
        while i + 2 < v.len() && t > v[i + 1] {
            i += 1;
        }
        (i, ((t - v[i]) / (v[i + 1] - v[i])).clamp(0.0, 1.0))
    };
    let (i, u) = find(xs, x);
    let (j, w) = find(ys, y);
    let a = z[j][i] * (1.0 - u) + z[j][i + 1] * u;
    let b = z[j + 1][i] * (1.0 - u) + z[j + 1][i + 1] * u;
    a * (1.0 - w) + b * w
}

const SERIES_COLORS: [RGBColor; 6] = [
    RGBColor(0, 90, 200),
    RGBColor(220, 120, 0),
    RGBColor(0, 150, 60),
    RGBColor(200, 0, 90),
    RGBColor(120, 60, 180),
    RGBColor(90, 90, 90),
];

/// Offset against x per series (kind "offset-curve", figure 4-11).
pub fn offset_curves(path: &Path, r: &SweepResults, plot: &PlotSpec) -> Result<()> {
    crate::plots::register_font();
    let xa = required_axis(r, plot, &plot.x, "x")?;
    let sa = optional_axis(r, &plot.series)?;
    let ca = optional_axis(r, &plot.columns)?;
    let ncols = ca.map_or(1, |a| r.axes[a].labels.len());
    let root = BitMapBackend::new(path, (560 * ncols as u32, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let panels = root.split_evenly((1, ncols));
    let ymax = r
        .points
        .iter()
        .map(|p| p.astrometric_offset_uas)
        .fold(50.0, f64::max)
        * 1.15;
    for (col, area) in panels.iter().enumerate() {
        let mut title = r.title.clone();
        let mut fixed = vec![];
        if let Some(a) = ca {
            fixed.push((a, col));
            title = format!("{}: {} {}", r.axes[a].name, r.axes[a].labels[col], "");
        }
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(
                0.0..r.axes[xa].values.iter().fold(0.0, |a: f64, b| a.max(*b)) * 1.05,
                0.0..ymax,
            )
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc(format!("{} ({})", r.axes[xa].name, r.axes[xa].unit))
            .y_desc("astrometric offset (uas)")
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(plot_err)?;
        offset_series(&mut chart, r, xa, sa, &fixed)?;
        reference_points(&mut chart, plot)?;
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(plot_err)?;
    }
    root.present().map_err(plot_err)?;
    Ok(())
}

/// The offset curves of one panel: one per level of the series axis `sa`, along `xa`, the
/// other axes at `fixed` (or their first level).
fn offset_series(
    chart: &mut LinearChart,
    r: &SweepResults,
    xa: usize,
    sa: Option<usize>,
    fixed: &[(usize, usize)],
) -> Result<()> {
    let map = by_levels(r);
    let xv = &r.axes[xa].values;
    let nseries = sa.map_or(1, |a| r.axes[a].labels.len());
    for s in 0..nseries {
        let color = SERIES_COLORS[s % SERIES_COLORS.len()];
        let pts: Vec<(f64, f64)> = (0..xv.len())
            .filter_map(|i| {
                let mut f = fixed.to_vec();
                f.push((xa, i));
                if let Some(a) = sa {
                    f.push((a, s));
                }
                map.get(&levels_with(r.axes.len(), &f))
                    .map(|p| (xv[i], p.astrometric_offset_uas))
            })
            .collect();
        let label = sa.map_or("simulated".to_string(), |a| r.axes[a].labels[s].clone());
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
            .map_err(plot_err)?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))
            .map_err(plot_err)?;
    }
    Ok(())
}

/// The plot's reference points (crosses: the first black, the others grey).
fn reference_points(chart: &mut LinearChart, plot: &PlotSpec) -> Result<()> {
    for (k, rp) in plot.reference.iter().enumerate() {
        let color = if k == 0 {
            BLACK
        } else {
            RGBColor(120, 120, 120)
        };
        chart
            .draw_series(std::iter::once(Cross::new(
                (rp.x, rp.y),
                7,
                color.stroke_width(2),
            )))
            .map_err(plot_err)?
            .label(rp.label.clone())
            .legend(move |(x, y)| Cross::new((x + 10, y), 5, color.stroke_width(2)));
    }
    Ok(())
}

/// One fitted series of a coherence-against-SNR plot.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SeriesFit {
    /// Labels of the fixed axes ("band = 22 GHz, troposphere = good, ...").
    pub labels: Vec<(String, String)>,
    /// The (SNR_c, Q) points.
    pub points: Vec<(f64, f64)>,
    /// The fit.
    pub fit: Option<SaturationFit>,
}

/// Every series along axis `along` (each combination of the other axes), fitted.
pub fn snr_series(r: &SweepResults, along: usize) -> Vec<SeriesFit> {
    let mut groups: BTreeMap<Vec<usize>, Vec<&PointResult>> = BTreeMap::new();
    for p in &r.points {
        let mut key = p.levels.clone();
        key[along] = 0;
        groups.entry(key).or_default().push(p);
    }
    groups
        .into_values()
        .map(|ps| {
            let points: Vec<(f64, f64)> = ps.iter().map(|p| (p.snr_c, p.coherence)).collect();
            let labels = r
                .axes
                .iter()
                .enumerate()
                .filter(|(a, _)| *a != along)
                .map(|(a, ax)| (ax.name.clone(), ps[0].labels[a].clone()))
                .collect();
            SeriesFit {
                labels,
                fit: fit_saturation(&points),
                points,
            }
        })
        .collect()
}

/// Coherence against SNR_c with the fits (kind "coherence-snr", figures 4-15, 4-16).
pub fn coherence_snr(path: &Path, r: &SweepResults, plot: &PlotSpec) -> Result<()> {
    crate::plots::register_font();
    let along = required_axis(r, plot, &plot.x, "x")?;
    let sa = optional_axis(r, &plot.series)?;
    let panels = Panels::of(r, plot)?;
    let series = snr_series(r, along);
    let root = BitMapBackend::new(
        path,
        (
            420 * panels.ncols as u32 + 20,
            360 * panels.nrows as u32 + 50,
        ),
    )
    .into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let (head, body) = root.split_vertically(45);
    head.draw(&Text::new(
        format!(
            "{}: Q = Q0 (1 - exp(-xi SNR_c)); dotted: 61 % coherence",
            r.title
        ),
        (20, 12),
        ("sans-serif", 20),
    ))
    .map_err(plot_err)?;
    let areas = body.split_evenly((panels.nrows, panels.ncols));
    let snr_max = r.points.iter().map(|p| p.snr_c).fold(1.0, f64::max) * 1.05;
    for (k, area) in areas.iter().enumerate() {
        let want: Vec<(String, String)> = panels
            .fixed(k)
            .iter()
            .map(|&(a, l)| (r.axes[a].name.clone(), r.axes[a].labels[l].clone()))
            .collect();
        let mine: Vec<&SeriesFit> = series
            .iter()
            .filter(|s| want.iter().all(|w| s.labels.contains(w)))
            .collect();
        snr_panel(area, r, sa, &want, &mine, snr_max)?;
    }
    root.present().map_err(plot_err)?;
    Ok(())
}

/// One panel of a coherence-SNR figure: the series `mine` (those with the panel's labels
/// `want`), coloured by their level of the series axis `sa`.
fn snr_panel(
    area: &Area,
    r: &SweepResults,
    sa: Option<usize>,
    want: &[(String, String)],
    mine: &[&SeriesFit],
    snr_max: f64,
) -> Result<()> {
    let mut chart = ChartBuilder::on(area)
        .caption(
            want.iter()
                .map(|(_, v)| v.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            ("sans-serif", 16),
        )
        .margin(8)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(0.0..snr_max, 0.0..1.05)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("SNR_c (one calibrator scan, space baseline)")
        .y_desc("image coherence")
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(plot_err)?;
    chart
        .draw_series(DashedLineSeries::new(
            vec![(0.0, 0.61), (snr_max, 0.61)],
            4,
            4,
            BLACK.stroke_width(1),
        ))
        .map_err(plot_err)?;
    for (i, s) in mine.iter().enumerate() {
        let si = sa
            .and_then(|a| {
                r.axes[a]
                    .labels
                    .iter()
                    .position(|l| s.labels.contains(&(r.axes[a].name.clone(), l.clone())))
            })
            .unwrap_or(i);
        let name = sa.map_or(String::new(), |a| r.axes[a].labels[si].clone());
        snr_curve(
            &mut chart,
            s,
            SERIES_COLORS[si % SERIES_COLORS.len()],
            &name,
            snr_max,
        )?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 11))
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(plot_err)?;
    Ok(())
}

/// One series of a coherence-SNR panel: its points and, where fitted, the fitted curve
/// (named `name` in the legend) with a mark at xi SNR_c = 1.
fn snr_curve(
    chart: &mut LinearChart,
    s: &SeriesFit,
    color: RGBColor,
    name: &str,
    snr_max: f64,
) -> Result<()> {
    chart
        .draw_series(s.points.iter().map(|&p| Circle::new(p, 4, color.filled())))
        .map_err(plot_err)?;
    let Some(f) = s.fit else {
        return Ok(());
    };
    chart
        .draw_series(DashedLineSeries::new(
            (0..=100).map(|k| {
                let x = snr_max * k as f64 / 100.0;
                (x, f.at(x))
            }),
            6,
            3,
            color.stroke_width(2),
        ))
        .map_err(plot_err)?
        .label(format!("{name}: Q0 {:.2}, xi {:.2}", f.q0, f.xi))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
    let x1 = 1.0 / f.xi;
    if x1 < snr_max {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [
                    (x1 - snr_max * 0.006, f.at(x1) - 0.012),
                    (x1 + snr_max * 0.006, f.at(x1) + 0.012),
                ],
                color.filled(),
            )))
            .map_err(plot_err)?;
    }
    Ok(())
}

/// Draw one plot of a sweep into `dir/<file>.png`.
pub fn draw(dir: &Path, r: &SweepResults, plot: &PlotSpec) -> Result<std::path::PathBuf> {
    let path = dir.join(format!("{}.png", plot.file));
    match plot.kind.as_str() {
        "coherence-loss" | "offset" => contour_map(&path, r, plot)?,
        "offset-curve" => offset_curves(&path, r, plot)?,
        "coherence-snr" => coherence_snr(&path, r, plot)?,
        other => {
            return Err(anyhow!(
                "plot {}: unknown kind \"{other}\" (coherence-loss, offset, offset-curve, coherence-snr)",
                plot.file
            ));
        }
    }
    Ok(path)
}
