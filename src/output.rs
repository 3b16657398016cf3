//! The results folder: written complete or not at all. Everything goes into a sibling
//! staging folder first, which replaces the destination only once every file is written.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use crate::config::Settings;
use crate::pipeline::RunResult;
use crate::{plots, report};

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

/// A results folder being written: a hidden sibling of the destination that replaces it
/// only on [`Staging::commit`], and is removed if dropped before.
pub struct Staging {
    out: PathBuf,
    dir: PathBuf,
    committed: bool,
}

impl Staging {
    /// Check the destination and create the staging folder.
    pub fn begin(out: &Path) -> Result<Self> {
        check_destination(out)?;
        if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("creating {}", parent.display()))?;
        }
        let dir = staging(out);
        if dir.exists() {
            std::fs::remove_dir_all(&dir).ok();
        }
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        register_staging(&dir);
        Ok(Staging {
            out: out.to_path_buf(),
            dir,
            committed: false,
        })
    }

    /// The staging folder (write the results' files here).
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Move the staging folder into place (its files must be written).
    pub fn commit(mut self) -> Result<()> {
        if self.out.exists() {
            std::fs::remove_dir_all(&self.out)
                .with_context(|| format!("replacing {}", self.out.display()))?;
        }
        std::fs::rename(&self.dir, &self.out)
            .with_context(|| format!("moving the results into {}", self.out.display()))?;
        self.committed = true;
        unregister_staging(&self.dir);
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            std::fs::remove_dir_all(&self.dir).ok();
            unregister_staging(&self.dir);
        }
    }
}

/// The sub-folder of the exchange files.
pub const EXPORT_DIR: &str = "export";

/// Write summary.json, config.toml, the plots and the exchange files `export` asks for (in
/// `export/`, see [`crate::export`]) of a run into `dir`.
pub fn write_results_with(
    dir: &Path,
    s: &Settings,
    r: &RunResult,
    export: crate::export::ExportKinds,
) -> Result<()> {
    if export.any() {
        crate::export::write(&dir.join(EXPORT_DIR), s, r, export)?;
    }
    write_results(dir, s, r)
}

/// Write summary.json, config.toml and the plots of a run into `dir`.
pub fn write_results(dir: &Path, s: &Settings, r: &RunResult) -> Result<()> {
    plots::fringe_phases(&dir.join("fringe_phases.png"), s, r)?;
    plots::clean_image(&dir.join("clean_image.png"), s, r)?;
    plots::uv_coverage(&dir.join("uv_coverage.png"), s, r)?;
    if !r.orbit_tracks.is_empty() {
        plots::orbit_projection(&dir.join("orbit.png"), s, r)?;
    }
    std::fs::write(dir.join("config.toml"), &r.header.config_toml)?;
    let json = serde_json::to_string_pretty(&report::summary(s, r))?;
    std::fs::write(dir.join(MARKER), json)?;
    Ok(())
}

/// Write summary.json and the plots, then move them into place.
pub fn write(out: &Path, s: &Settings, r: &RunResult) -> Result<()> {
    let staging = Staging::begin(out)?;
    write_results(staging.dir(), s, r)?;
    staging.commit()
}

/// The staging folders of this process not yet committed or dropped, for
/// [`remove_unfinished_staging`].
static UNFINISHED: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn register_staging(dir: &Path) {
    if let Ok(mut v) = UNFINISHED.lock() {
        v.push(dir.to_path_buf());
    }
}

fn unregister_staging(dir: &Path) {
    if let Ok(mut v) = UNFINISHED.lock() {
        v.retain(|d| d != dir);
    }
}

/// Remove every staging folder this process began and has not committed: for a process
/// that must end at once (out of memory), where no destructor runs. Never waits: if the
/// registry is held (the failure happened while it was being changed) nothing is removed.
pub fn remove_unfinished_staging() {
    if let Ok(v) = UNFINISHED.try_lock() {
        for dir in v.iter() {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
}
