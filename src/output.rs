//! The results folder: written complete or not at all. Everything goes into a sibling
//! staging folder first, which replaces the destination only once every file is written.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use crate::config::Settings;
use crate::export::{self, ExportKinds};
use crate::pipeline::RunResult;
use crate::{plots, report};

/// The sub-folder of the exchange files.
pub const EXPORT_DIR: &str = "export";

/// The file that marks a folder as an aris results folder (and so replaceable).
const MARKER: &str = "summary.json";

/// Refuse a destination that exists, is not empty and is not an earlier aris run.
pub fn check_destination(out: &Path) -> Result<()> {
    if out.exists() {
        if !out.is_dir() {
            bail!("--out {}: exists and is not a folder", out.display());
        }
        let empty = std::fs::read_dir(out)
            .map(|mut d| d.next().is_none())
            .unwrap_or(false);
        if !empty && !out.join(MARKER).exists() {
            bail!(
                "--out {}: the folder exists and is not an earlier aris results folder (no {MARKER}); choose another",
                out.display()
            );
        }
    }
    Ok(())
}

fn staging(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".into());
    out.with_file_name(format!(".{name}.partial-{}", std::process::id()))
}

/// Write summary.json and the plots, then move them into place.
pub fn write(out: &Path, s: &Settings, r: &RunResult) -> Result<()> {
    write_with(out, s, r, ExportKinds::default())
}

/// As [`write`], plus the exchange files `export` asks for in `export/` (see
/// [`crate::export`]), inside the same staging folder: a failure leaves none of them.
pub fn write_with(out: &Path, s: &Settings, r: &RunResult, export: ExportKinds) -> Result<()> {
    check_destination(out)?;
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    let stage = staging(out);
    if stage.exists() {
        std::fs::remove_dir_all(&stage).ok();
    }
    std::fs::create_dir_all(&stage).with_context(|| format!("creating {}", stage.display()))?;
    let result = (|| -> Result<()> {
        plots::fringe_phases(&stage.join("fringe_phases.png"), s, r)?;
        plots::clean_image(&stage.join("clean_image.png"), s, r)?;
        plots::uv_coverage(&stage.join("uv_coverage.png"), s, r)?;
        if !r.orbit_tracks.is_empty() {
            plots::orbit_projection(&stage.join("orbit.png"), s, r)?;
        }
        std::fs::write(stage.join("config.toml"), &r.header.config_toml)?;
        if export.any() {
            export::write(&stage.join(EXPORT_DIR), s, r, export)?;
        }
        let json = serde_json::to_string_pretty(&report::summary(s, r))?;
        std::fs::write(stage.join(MARKER), json)?;
        Ok(())
    })();
    if let Err(e) = result {
        std::fs::remove_dir_all(&stage).ok();
        return Err(e);
    }
    if out.exists() {
        std::fs::remove_dir_all(out).with_context(|| format!("replacing {}", out.display()))?;
    }
    std::fs::rename(&stage, out)
        .with_context(|| format!("moving the results into {}", out.display()))?;
    Ok(())
}
