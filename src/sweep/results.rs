//! The sweep's results: per point, the averages over position angles and seeds that section
//! 4.2.1 uses (image coherence = averaged peak / model flux; the averaged positional offset),
//! written as `points.csv`, `simulations.csv` and `results.json`.
//!
//! Everything here depends only on the simulation records, sorted by index, so the files are
//! byte-identical whatever the thread count or the order the simulations finished in.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use crate::config::Settings;

use super::exec::SimRecord;
use super::grid::{Grid, Sim};

/// One axis as written to results.json.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AxisOut {
    /// Name.
    pub name: String,
    /// Unit of the values.
    pub unit: String,
    /// Level labels.
    pub labels: Vec<String>,
    /// Level values.
    pub values: Vec<f64>,
}

/// One point's averages.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PointResult {
    /// Point index.
    pub point: usize,
    /// Level index per axis.
    pub levels: Vec<usize>,
    /// Level label per axis.
    pub labels: Vec<String>,
    /// Level value per axis.
    pub values: Vec<f64>,
    /// Simulations averaged.
    pub n: usize,
    /// Mean image coherence over the position angles (section 4.2.1).
    pub coherence: f64,
    /// 1 - coherence.
    pub coherence_loss: f64,
    /// Standard deviation of the coherence over the position angles.
    pub coherence_std: f64,
    /// Mean astrometric offset, uas.
    pub astrometric_offset_uas: f64,
    /// SNR of one calibrator scan on a space baseline (zenith), eta (S_c / S_SEFD)
    /// sqrt(2 dnu T_c) (section 4.3); the ground-baseline value for an array without one.
    pub snr_c: f64,
}

/// results.json.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepResults {
    /// Sweep name.
    pub name: String,
    /// Its title.
    pub title: String,
    /// Axes.
    pub axes: Vec<AxisOut>,
    /// Position angles, deg.
    pub position_angles_deg: Vec<f64>,
    /// Sweep seeds.
    pub seeds: Vec<u64>,
    /// Simulations in the grid.
    pub n_simulations: usize,
    /// Per point (only points with every simulation done).
    pub points: Vec<PointResult>,
    /// Every simulation.
    pub simulations: Vec<SimRecord>,
}

/// SNR_c of section 4.3 for the configured calibrator.
pub fn snr_c(s: &Settings) -> f64 {
    let sefd = match s.space.first() {
        Some(sp) => (sp.sefd_jy * s.ground_sefd_zenith_jy).sqrt(),
        None => s.ground_sefd_zenith_jy,
    };
    s.eta * s.calibrator.flux_jy / sefd
        * (2.0 * s.bandwidth_hz * f64::from(s.schedule.calibrator_scan_s)).sqrt()
}

/// Average the records per point.
pub fn aggregate(grid: &Grid, records: &BTreeMap<usize, SimRecord>) -> Result<SweepResults> {
    let per_point = grid.angles_deg.len() * grid.spec.sweep.seeds.len();
    let mut points = Vec::new();
    for p in &grid.points {
        let recs: Vec<&SimRecord> = (p.index * per_point..(p.index + 1) * per_point)
            .filter_map(|i| records.get(&i))
            .collect();
        if recs.len() < per_point {
            continue;
        }
        let n = recs.len() as f64;
        let coherence = recs.iter().map(|r| r.coherence).sum::<f64>() / n;
        let var = recs
            .iter()
            .map(|r| (r.coherence - coherence).powi(2))
            .sum::<f64>()
            / n;
        let (s, _) = grid.settings(&Sim {
            index: p.index * per_point,
            point: p.index,
            angle: 0,
            seed: 0,
        })?;
        points.push(PointResult {
            point: p.index,
            levels: p.levels.clone(),
            labels: grid
                .axes
                .iter()
                .zip(&p.levels)
                .map(|(a, &l)| a.levels[l].label.clone())
                .collect(),
            values: grid
                .axes
                .iter()
                .zip(&p.levels)
                .map(|(a, &l)| a.levels[l].value)
                .collect(),
            n: recs.len(),
            coherence,
            coherence_loss: 1.0 - coherence,
            coherence_std: var.sqrt(),
            astrometric_offset_uas: recs.iter().map(|r| r.astrometric_offset_uas).sum::<f64>() / n,
            snr_c: snr_c(&s),
        });
    }
    Ok(SweepResults {
        name: grid.spec.sweep.name.clone(),
        title: grid.spec.sweep.title.clone(),
        axes: grid
            .axes
            .iter()
            .map(|a| AxisOut {
                name: a.name.clone(),
                unit: a.unit.clone(),
                labels: a.levels.iter().map(|l| l.label.clone()).collect(),
                values: a.levels.iter().map(|l| l.value).collect(),
            })
            .collect(),
        position_angles_deg: grid.angles_deg.clone(),
        seeds: grid.spec.sweep.seeds.clone(),
        n_simulations: grid.n_sims(),
        points,
        simulations: records.values().cloned().collect(),
    })
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Write results.json, points.csv and simulations.csv into `dir`.
pub fn write(dir: &Path, r: &SweepResults) -> Result<()> {
    let json = serde_json::to_string_pretty(r)?;
    std::fs::write(dir.join("results.json"), json + "\n").context("writing results.json")?;
    let mut p = String::new();
    let names: Vec<String> = r.axes.iter().map(|a| csv_field(&a.name)).collect();
    let _ = writeln!(
        p,
        "point,{},n,coherence,coherence_loss,coherence_std,astrometric_offset_uas,snr_c",
        names.join(",")
    );
    for pt in &r.points {
        let labels: Vec<String> = pt.labels.iter().map(|l| csv_field(l)).collect();
        let _ = writeln!(
            p,
            "{},{},{},{},{},{},{},{}",
            pt.point,
            labels.join(","),
            pt.n,
            pt.coherence,
            pt.coherence_loss,
            pt.coherence_std,
            pt.astrometric_offset_uas,
            pt.snr_c
        );
    }
    std::fs::write(dir.join("points.csv"), p).context("writing points.csv")?;
    let mut s = String::from(
        "sim,point,position_angle_deg,seed,coherence,astrometric_offset_uas,peak_jy_per_beam,residual_rms_jy_per_beam,visibilities\n",
    );
    for x in &r.simulations {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{}",
            x.sim,
            x.point,
            x.position_angle_deg,
            x.seed,
            x.coherence,
            x.astrometric_offset_uas,
            x.peak_jy_per_beam,
            x.residual_rms_jy_per_beam,
            x.visibilities
        );
    }
    std::fs::write(dir.join("simulations.csv"), s).context("writing simulations.csv")?;
    Ok(())
}
