//! `aris sweep`: a grid of simulations on every core, or over MPI ranks.

use std::path::{Path, PathBuf};

use super::{Failure, Outcome, input};

/// The arguments of `aris sweep`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A built-in sweep (fig4-9, fig4-10, fig4-11, fig4-12, fig4-13, fig4-14, fig4-15,
    /// fig4-16, odda-weighting; `aris sweep --list`).
    #[arg(long, value_name = "NAME", conflicts_with_all = ["config", "resume"])]
    pub preset: Option<String>,
    /// A sweep file (TOML): configuration keys and their values, position angles, seeds.
    #[arg(long, value_name = "FILE", conflicts_with = "resume")]
    pub config: Option<PathBuf>,
    /// The sweep folder to write.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the sweep in this folder.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Worker threads, of each rank under MPI (default: RAYON_NUM_THREADS or every core
    /// the process may use).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Plan every simulation afresh instead of sharing planning across points.
    #[arg(long)]
    pub no_reuse: bool,
    /// Stop after this many simulations (resume later).
    #[arg(long)]
    pub limit: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// List the built-in sweeps.
    #[arg(long)]
    pub list: bool,
}

/// List the built-in sweeps, or run one (a new folder, or `--resume`); print what was run.
pub fn run(a: Args) -> Outcome {
    use aris::sweep;
    if a.list {
        let width = sweep::PRESETS
            .iter()
            .map(|(n, _, _)| n.len())
            .max()
            .unwrap_or(0);
        for (name, about, _) in sweep::PRESETS {
            println!("{name:width$} {about}");
        }
        return Ok(());
    }
    let launch = sweep::launch::detect();
    #[cfg(feature = "mpi")]
    if launch.is_some() {
        return sweep_mpi(&a);
    }
    #[cfg(not(feature = "mpi"))]
    if let Some(l) = launch.filter(sweep::launch::Launch::is_parallel) {
        return Err(input(format!(
            "started as one of several MPI ranks ({}), but this aris was built without MPI, so every rank would run the whole sweep into the same folder. Build it with MPI (needs an MPI library such as Open MPI and libclang): cargo build --release --features mpi, then mpirun -n N target/release/aris sweep ...",
            l.seen
        )));
    }
    let (grid, dir) = open_sweep(&a)?;
    let result = sweep::run_folder(&dir, &grid, &sweep_options(&a));
    report_sweep(result, &dir)
}

/// A sweep under an MPI launcher: rank 0 opens the folder and leads, the others follow.
#[cfg(feature = "mpi")]
fn sweep_mpi(a: &Args) -> Outcome {
    use aris::sweep::{self, mpi::Ranks};
    let ranks = Ranks::init().map_err(|e| Failure::Failed(e.context("starting MPI")))?;
    if ranks.rank() != 0 {
        return match sweep::mpi::follow(&ranks, a.threads) {
            Ok(()) => Ok(()),
            Err(e) => {
                eprintln!("aris (rank {}): {e:#}", ranks.rank());
                ranks.abort(1)
            }
        };
    }
    let (grid, dir) = match open_sweep(a) {
        Ok(x) => x,
        Err(failure) => {
            ranks.dismiss();
            return Err(failure);
        }
    };
    let work = match sweep::mpi::Work::new(&dir, &grid, &sweep_options(a)) {
        Ok(w) => w,
        Err(e) => {
            ranks.dismiss();
            return Err(Failure::Failed(e));
        }
    };
    let (records, stats) = match sweep::mpi::lead(&ranks, work) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("aris (rank 0): {e:#}");
            ranks.abort(1)
        }
    };
    report_sweep(sweep::finish_folder(&dir, &grid, &records, stats), &dir)
}

/// The sweep and its folder from the arguments (a new folder is made).
fn open_sweep(a: &Args) -> Result<(aris::sweep::Grid, PathBuf), Failure> {
    use aris::sweep;
    let fail = |e: &dyn std::fmt::Display| input(e);
    // The largest simulation of the sweep, on every worker at once, must fit.
    let fits = |grid: &sweep::Grid| {
        let work = aris::memory::Work::Sweep {
            threads: a.threads.unwrap_or_else(rayon::current_num_threads),
        };
        let largest = (0..grid.n_sims())
            .filter_map(|i| grid.settings(&grid.sim(i)).ok())
            .map(|(s, _)| aris::memory::estimate(&s, work))
            .max_by(|x, y| x.bytes().total_cmp(&y.bytes()));
        match largest.map(aris::memory::check_estimate) {
            Some(Err(e)) => Err(fail(&e)),
            _ => Ok(()),
        }
    };
    match (&a.resume, &a.preset, &a.config) {
        (Some(dir), _, _) => {
            if a.out.as_ref().is_some_and(|o| o != dir) {
                return Err(fail(
                    &"--resume continues the sweep in its own folder; leave out --out",
                ));
            }
            let grid = sweep::load_folder(dir).map_err(|e| fail(&e))?;
            fits(&grid)?;
            Ok((grid, dir.clone()))
        }
        (None, preset, config) => {
            let loaded = match (preset, config) {
                (Some(name), None) => sweep::preset(name)
                    .and_then(|t| sweep::load_grid(t, &format!("sweep preset {name}"))),
                (None, Some(path)) => match std::fs::read_to_string(path) {
                    Ok(t) => sweep::load_grid(&t, &path.display().to_string()),
                    Err(e) => Err(sweep::SpecError::Read {
                        path: path.display().to_string(),
                        message: e.to_string(),
                    }),
                },
                _ => {
                    return Err(fail(
                        &"give --preset NAME, --config FILE or --resume DIR (aris sweep --list)",
                    ));
                }
            };
            let grid = loaded.map_err(|e| fail(&e))?;
            fits(&grid)?;
            let dir = a
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from("sweeps").join(&grid.spec.sweep.name));
            sweep::create_folder(&dir, &grid).map_err(|e| fail(&e))?;
            Ok((grid, dir))
        }
    }
}

fn sweep_options(a: &Args) -> aris::sweep::RunOptions {
    aris::sweep::RunOptions {
        threads: a.threads,
        progress: !a.quiet,
        reuse: !a.no_reuse,
        limit: a.limit,
    }
}

/// Print what a sweep run did.
fn report_sweep(
    result: anyhow::Result<(aris::sweep::exec::RunStats, bool)>,
    dir: &Path,
) -> Outcome {
    match result {
        Ok((stats, complete)) => {
            let ranks = if stats.ranks > 1 {
                format!(
                    " over {} ranks ({} units, {:.3} s waiting for them)",
                    stats.ranks, stats.units, stats.waited_s
                )
            } else {
                String::new()
            };
            println!(
                "{}: {} simulations run ({} found done, {} arrays planned) in {:.1} s on {} threads{ranks}: {:.3} simulations/s/core",
                dir.display(),
                stats.simulated,
                stats.resumed,
                stats.planned_arrays,
                stats.wall_s,
                stats.threads,
                stats.simulated as f64 / stats.wall_s.max(1e-9) / stats.threads as f64
            );
            if complete {
                println!(
                    "complete: results.json, points.csv, simulations.csv; aris report {}",
                    dir.display()
                );
            } else {
                println!(
                    "incomplete: continue with aris sweep --resume {}",
                    dir.display()
                );
            }
            Ok(())
        }
        Err(e) => Err(Failure::Failed(e)),
    }
}
