//! `aris screen`: the simulated dynamic tropospheric or ionospheric delay of one ground
//! station toward the target, its overlapping Allan standard deviation and its temporal
//! structure function, as CSV and a PNG like the paper's figures 4-1 and 4-4 (a space
//! baseline's atmospheric delay is that of its one ground antenna). The ionospheric delay is
//! the dispersive delay of eq 4-1 at the sky frequency.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};
use plotters::prelude::*;
use recordings::SourceRole;

use crate::config::Settings;

/// Which dynamic atmospheric component.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Component {
    /// The tropospheric screen (figure 4-1).
    Troposphere,
    /// The MS-TID and TEC screen, as a delay at the sky frequency (figure 4-4).
    Ionosphere,
}

/// The delay series of one station and its statistics.
pub struct ScreenSeries {
    /// Which component.
    pub component: Component,
    /// Station code.
    pub station: String,
    /// (t, dynamic tropospheric delay toward the target in s) for the seconds above the
    /// elevation limit, consecutive.
    pub delay_s: Vec<(u32, f64)>,
    /// (tau s, overlapping Allan standard deviation, dimensionless s/s).
    pub allan: Vec<(f64, f64)>,
    /// (tau s, temporal structure function of the excess path, m^2).
    pub structure: Vec<(f64, f64)>,
}

/// Overlapping Allan deviation of a phase-like series `x` (here a delay, s) sampled every
/// `tau0`: `sigma_y^2(m tau0) = < (x[i+2m] - 2 x[i+m] + x[i])^2 > / (2 (m tau0)^2)`
/// (IEEE Std 1139; Riley, NIST SP 1065, eq 10).
pub fn overlapping_allan(x: &[f64], tau0: f64, m: usize) -> Option<f64> {
    if m == 0 || x.len() < 2 * m + 1 {
        return None;
    }
    let n = x.len() - 2 * m;
    let sum: f64 = (0..n)
        .map(|i| (x[i + 2 * m] - 2.0 * x[i + m] + x[i]).powi(2))
        .sum();
    let tau = m as f64 * tau0;
    Some((sum / (2.0 * n as f64 * tau * tau)).sqrt())
}

/// Temporal structure function `< (x[i+m] - x[i])^2 >` of a series.
pub fn structure_function(x: &[f64], m: usize) -> Option<f64> {
    if m == 0 || x.len() <= m {
        return None;
    }
    let n = x.len() - m;
    Some((0..n).map(|i| (x[i + m] - x[i]).powi(2)).sum::<f64>() / n as f64)
}

/// Log-spaced lags 1, 2, 3, 5, ... up to `max`.
fn lags(max: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut m = 1.0f64;
    while (m as usize) <= max {
        let k = m.round() as usize;
        if out.last() != Some(&k) {
            out.push(k);
        }
        m *= 1.5;
    }
    out
}

/// Simulate the station's delay series and its statistics.
pub fn series(s: &Settings, station: &str, component: Component) -> Result<ScreenSeries> {
    let Some(index) = s.ground_stations.iter().position(|c| c == station) else {
        bail!(
            "--station {station}: not a ground station of this configuration ({})",
            s.ground_stations.join(", ")
        );
    };
    match component {
        Component::Troposphere if !s.troposphere.enabled => {
            bail!(
                "the troposphere is switched off in this configuration (troposphere.enabled = false)"
            )
        }
        Component::Ionosphere
            if s.ionosphere
                .as_ref()
                .is_none_or(|p| p.fixed_c_i_tecu == Some(0.0)) =>
        {
            bail!(
                "the dynamic ionosphere is switched off in this configuration (ionosphere.enabled = false)"
            )
        }
        _ => {}
    }
    let stations = pipeline::plan_stations(s, &crate::interrupt::stop)?;
    let st = &stations[index];
    // The longest run of consecutive seconds above the elevation limit.
    let mut best: Vec<(u32, f64)> = Vec::new();
    let mut run: Vec<(u32, f64)> = Vec::new();
    for t in 0..s.duration_s {
        let l = st.sample(t).los[SourceRole::Target.index()];
        if l.flags.is_good() {
            let delay = match component {
                Component::Troposphere => l.delay.troposphere_dynamic_s,
                Component::Ionosphere => recordings::DelayErrors {
                    ionosphere_dynamic_tec: l.delay.ionosphere_dynamic_tec,
                    ..Default::default()
                }
                .dispersive_s(s.sky_frequency_hz),
            };
            run.push((t, delay));
        } else if !run.is_empty() {
            if run.len() > best.len() {
                best = std::mem::take(&mut run);
            }
            run.clear();
        }
    }
    if run.len() > best.len() {
        best = run;
    }
    if best.len() < 10 {
        bail!(
            "station {station} sees the target above its elevation limit for only {} s",
            best.len()
        );
    }
    let x: Vec<f64> = best.iter().map(|p| p.1).collect();
    let c = correlator::SPEED_OF_LIGHT_M_S;
    let max_lag = x.len() / 4;
    let allan = lags(max_lag)
        .into_iter()
        .filter_map(|m| overlapping_allan(&x, 1.0, m).map(|a| (m as f64, a)))
        .collect();
    let structure = lags(max_lag)
        .into_iter()
        .filter_map(|m| structure_function(&x, m).map(|d| (m as f64, d * c * c)))
        .collect();
    Ok(ScreenSeries {
        component,
        station: station.to_string(),
        delay_s: best,
        allan,
        structure,
    })
}

/// Write `screen.csv`, `screen_statistics.csv` and `screen.png` into `out` (created).
pub fn write(out: &Path, s: &Settings, series: &ScreenSeries) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let c = correlator::SPEED_OF_LIGHT_M_S;
    let mut csv = String::from("t_s,excess_path_m\n");
    for (t, d) in &series.delay_s {
        let _ = writeln!(csv, "{t},{:.6e}", d * c);
    }
    let path = out.join("screen.csv");
    std::fs::write(&path, csv).with_context(|| format!("writing {}", path.display()))?;
    let mut stats = String::from("tau_s,allan_deviation,structure_function_m2\n");
    for ((tau, a), (_, d)) in series.allan.iter().zip(&series.structure) {
        let _ = writeln!(stats, "{tau},{a:.6e},{d:.6e}");
    }
    let path = out.join("screen_statistics.csv");
    std::fs::write(&path, stats).with_context(|| format!("writing {}", path.display()))?;
    plot(&out.join("screen.png"), s, series)
}

fn plot(path: &Path, s: &Settings, series: &ScreenSeries) -> Result<()> {
    crate::plots::register_font();
    let e = |e: &dyn std::fmt::Display| anyhow::anyhow!("plotting: {e}");
    let root = BitMapBackend::new(path, (1000, 1100)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let title = match series.component {
        Component::Troposphere => format!(
            "{}: dynamic tropospheric excess path toward the target (C_w = {}, {:.0} m/s)",
            series.station, s.troposphere.screen.c_w, s.troposphere.screen.wind_speed_m_s
        ),
        Component::Ionosphere => format!(
            "{}: dynamic ionospheric excess path toward the target at {:.1} GHz",
            series.station,
            s.sky_frequency_hz / 1e9
        ),
    };
    let areas = root
        .titled(&title, ("sans-serif", 20))
        .map_err(|x| e(&x))?
        .split_evenly((3, 1));
    let c = correlator::SPEED_OF_LIGHT_M_S;
    let mm: Vec<(f64, f64)> = series
        .delay_s
        .iter()
        .map(|(t, d)| (f64::from(*t) / 3600.0, d * c * 1e3))
        .collect();
    let mean = mm.iter().map(|p| p.1).sum::<f64>() / mm.len() as f64;
    let (lo, hi) = mm.iter().fold((f64::MAX, f64::MIN), |(a, b), p| {
        (a.min(p.1 - mean), b.max(p.1 - mean))
    });
    let (t0, t1) = (mm[0].0, mm[mm.len() - 1].0);
    let mut ch = ChartBuilder::on(&areas[0])
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, lo..hi)
        .map_err(|x| e(&x))?;
    ch.configure_mesh()
        .x_desc("time since start (h)")
        .y_desc("excess path - mean (mm)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|x| e(&x))?;
    ch.draw_series(LineSeries::new(mm.iter().map(|p| (p.0, p.1 - mean)), &BLUE))
        .map_err(|x| e(&x))?;
    for (k, (data, label)) in [
        (&series.allan, "Allan standard deviation (s/s)"),
        (&series.structure, "structure function of the path (m^2)"),
    ]
    .into_iter()
    .enumerate()
    {
        let pts: Vec<(f64, f64)> = data.iter().copied().filter(|p| p.1 > 0.0).collect();
        if pts.is_empty() {
            continue;
        }
        let (ylo, yhi) = pts
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let xmax = pts[pts.len() - 1].0;
        let mut ch = ChartBuilder::on(&areas[k + 1])
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d((1.0..xmax).log_scale(), (ylo * 0.8..yhi * 1.25).log_scale())
            .map_err(|x| e(&x))?;
        ch.configure_mesh()
            .x_desc("interval (s)")
            .y_desc(label)
            .y_label_formatter(&|v| format!("{v:.1e}"))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|x| e(&x))?;
        ch.draw_series(LineSeries::new(pts.iter().copied(), &RED))
            .map_err(|x| e(&x))?;
        ch.draw_series(pts.iter().map(|p| Circle::new(*p, 3, RED.filled())))
            .map_err(|x| e(&x))?;
    }
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};

    #[test]
    fn allan_deviation_of_white_phase_noise_falls_as_one_over_tau() {
        // White phase noise of variance s^2: sigma_y^2(tau) = 3 s^2 / tau^2 (Riley, NIST SP
        // 1065, table 5: the second difference of independent samples has variance 6 s^2).
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let x: Vec<f64> = (0..200_000)
            .map(|_| StandardNormal.sample(&mut rng))
            .collect();
        for m in [1usize, 4, 30] {
            let a = overlapping_allan(&x, 1.0, m).unwrap();
            let expected = 3f64.sqrt() / m as f64;
            assert!(
                (a / expected - 1.0).abs() < 0.03,
                "m = {m}: {a} vs {expected}"
            );
        }
    }

    #[test]
    fn allan_deviation_of_a_random_walk_falls_as_one_over_sqrt_tau() {
        // x a random walk of unit steps (white frequency noise): sigma_y^2(tau) = 1 / tau.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let mut acc = 0.0;
        let x: Vec<f64> = (0..200_000)
            .map(|_| {
                let step: f64 = StandardNormal.sample(&mut rng);
                acc += step;
                acc
            })
            .collect();
        for m in [1usize, 10, 100] {
            let a = overlapping_allan(&x, 1.0, m).unwrap();
            let expected = 1.0 / (m as f64).sqrt();
            assert!(
                (a / expected - 1.0).abs() < 0.08,
                "m = {m}: {a} vs {expected}"
            );
        }
        // And its structure function grows linearly with the lag.
        let d = structure_function(&x, 50).unwrap();
        assert!((d / 50.0 - 1.0).abs() < 0.05, "{d}");
    }
}
