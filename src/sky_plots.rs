//! Sky plots of `aris calibrators`: the field around one target, and all-sky maps of the
//! candidates (like figure 5-1).

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::prelude::*;

use crate::calibrators_cmd::{ProbabilityReport, TargetReport};
use crate::plots::register_font;

fn plot_err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plotting: {e}")
}

/// Offsets (deg) of a direction from the target in the azimuthal equidistant projection:
/// east (x, to the left on the plot) and north (y).
fn offset_deg(target: (f64, f64), ra: f64, dec: f64) -> (f64, f64) {
    let sep = catalogues::angular_separation_rad(target.0, target.1, ra, dec).to_degrees();
    let pa = catalogues::sky::position_angle_rad(target.0, target.1, ra, dec);
    (sep * pa.sin(), sep * pa.cos())
}

/// The field around the target: catalogue sources (grey dots), candidates (circles, area by
/// predicted flux; blue usable, orange too faint for SNR), ranks of the best ten, the search
/// radius. East to the left.
pub fn around_target(path: &Path, r: &TargetReport) -> Result<()> {
    register_font();
    let root = BitMapBackend::new(path, (900, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let half = 1.5 * r.max_sep_deg;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "calibrators at {:.1} GHz on a {:.0}-km baseline (radius {:.1} deg)",
                r.band.frequency_hz / 1e9,
                r.band.baseline_m / 1e3,
                r.max_sep_deg
            ),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(half..-half, -half..half)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc("east offset (deg, east to the left)")
        .y_desc("north offset (deg)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(plot_err)?;
    let t = r.target_rad;
    chart
        .draw_series(r.field.iter().map(|&(ra, dec)| {
            Circle::new(offset_deg(t, ra, dec), 2, RGBColor(150, 150, 150).filled())
        }))
        .map_err(plot_err)?;
    let circle: Vec<(f64, f64)> = (0..=180)
        .map(|k| {
            let a = k as f64 / 180.0 * std::f64::consts::TAU;
            (r.max_sep_deg * a.sin(), r.max_sep_deg * a.cos())
        })
        .collect();
    chart
        .draw_series(std::iter::once(PathElement::new(
            circle,
            BLACK.stroke_width(1),
        )))
        .map_err(plot_err)?;
    for (k, c) in r.candidates.iter().enumerate().rev() {
        let xy = offset_deg(t, c.ra_deg.to_radians(), c.dec_deg.to_radians());
        let radius = (4.0 + 12.0 * (c.prediction.flux_jy / 0.5).sqrt().min(1.5)) as i32;
        let colour = if c.usable {
            BLUE
        } else {
            RGBColor(230, 140, 0)
        };
        chart
            .draw_series(std::iter::once(Circle::new(
                xy,
                radius,
                colour.stroke_width(2),
            )))
            .map_err(plot_err)?;
        if k < 10 {
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{} {}", k + 1, c.name),
                    xy,
                    ("sans-serif", 13),
                )))
                .map_err(plot_err)?;
        }
    }
    chart
        .draw_series(std::iter::once(Cross::new(
            (0.0, 0.0),
            8,
            RED.stroke_width(3),
        )))
        .map_err(plot_err)?;
    root.present().map_err(plot_err)?;
    Ok(())
}

/// Hammer-Aitoff projection of (RA, Dec) to plot units, RA 12h at the centre and increasing
/// to the left; the sky's outline spans x in [-2 sqrt 2, 2 sqrt 2], y in [-sqrt 2, sqrt 2].
fn hammer(ra: f64, dec: f64) -> (f64, f64) {
    let l = (ra - std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    let l = -l;
    let d = (1.0 + dec.cos() * (l / 2.0).cos()).sqrt();
    (
        2.0 * std::f64::consts::SQRT_2 * dec.cos() * (l / 2.0).sin() / d,
        std::f64::consts::SQRT_2 * dec.sin() / d,
    )
}

/// All-sky maps, one panel per report: sources with an estimate (dots) and candidates (open
/// circles), the Monte Carlo region's edges (dashed), an RA/Dec grid.
pub fn sky_map(path: &Path, reports: &[ProbabilityReport]) -> Result<()> {
    register_font();
    let n = reports.len().max(1);
    let root = BitMapBackend::new(path, (1100, 520 * n as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let panels = root.split_evenly((n, 1));
    let w = 2.0 * std::f64::consts::SQRT_2;
    let h = std::f64::consts::SQRT_2;
    for (area, r) in panels.iter().zip(reports) {
        let q = &r.query;
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!(
                    "{:.1} GHz: {} candidates >= {:.0} mJy at {:.0} km (circles) of {} sources used (dots); P(<= {:.0} deg) = {:.1} +- {:.2} %",
                    q.band.frequency_hz / 1e9,
                    r.candidates,
                    q.min_flux_jy * 1e3,
                    q.band.baseline_m / 1e3,
                    r.sources_used,
                    q.max_sep_rad.to_degrees(),
                    100.0 * r.result.probability,
                    100.0 * r.result.sigma
                ),
                ("sans-serif", 16),
            )
            .margin(10)
            .build_cartesian_2d(-w * 1.02..w * 1.02, -h * 1.04..h * 1.04)
            .map_err(plot_err)?;
        let grey = RGBColor(190, 190, 190);
        for dec_deg in [-60.0f64, -30.0, 0.0, 30.0, 60.0] {
            let line: Vec<(f64, f64)> = (0..=240)
                .map(|k| {
                    hammer(
                        k as f64 / 240.0 * std::f64::consts::TAU - 1e-9,
                        dec_deg.to_radians(),
                    )
                })
                .collect();
            chart
                .draw_series(std::iter::once(PathElement::new(
                    line,
                    grey.stroke_width(1),
                )))
                .map_err(plot_err)?;
        }
        for ra_h in (0..=24).step_by(3) {
            let ra = (f64::from(ra_h) * 15.0).to_radians() + if ra_h == 0 { 1e-9 } else { 0.0 }
                - if ra_h == 24 { 1e-9 } else { 0.0 };
            let line: Vec<(f64, f64)> = (0..=90)
                .map(|k| hammer(ra, (-90.0 + 2.0 * k as f64).to_radians()))
                .collect();
            chart
                .draw_series(std::iter::once(PathElement::new(
                    line,
                    grey.stroke_width(1),
                )))
                .map_err(plot_err)?;
            if ra_h % 6 == 0 && ra_h < 24 {
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{ra_h}h"),
                        hammer(ra, 0.0),
                        ("sans-serif", 12),
                    )))
                    .map_err(plot_err)?;
            }
        }
        for edge in [q.region.dec_min_rad, q.region.dec_max_rad] {
            if edge.abs() < std::f64::consts::FRAC_PI_2 - 1e-6 {
                let line: Vec<(f64, f64)> = (0..=240)
                    .map(|k| hammer(k as f64 / 240.0 * std::f64::consts::TAU - 1e-9, edge))
                    .collect();
                chart
                    .draw_series(std::iter::once(PathElement::new(line, RED.stroke_width(2))))
                    .map_err(plot_err)?;
            }
        }
        chart
            .draw_series(
                r.points
                    .iter()
                    .filter(|p| !p.2)
                    .map(|&(ra, dec, _)| Circle::new(hammer(ra, dec), 1, BLACK.filled())),
            )
            .map_err(plot_err)?;
        chart
            .draw_series(
                r.points
                    .iter()
                    .filter(|p| p.2)
                    .map(|&(ra, dec, _)| Circle::new(hammer(ra, dec), 3, BLUE.stroke_width(1))),
            )
            .map_err(plot_err)?;
    }
    root.present().map_err(plot_err)?;
    Ok(())
}
