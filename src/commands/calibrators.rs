//! `aris calibrators`: calibrator availability from a real catalogue (section 5.1).

use std::path::{Path, PathBuf};

use aris::calibrators_cmd;

use super::{
    Failure, Outcome, input, parse_band, parse_declination_deg, parse_flux, parse_km,
    parse_separation, parse_target,
};

/// Which sky region the Monte Carlo draws targets from.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Sky {
    /// dec >= 0 (the paper's table 5-1).
    Northern,
    /// dec <= 0.
    Southern,
    /// The whole sky.
    All,
}

/// The catalogue format.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum CatalogFormat {
    /// Detect from the text.
    Auto,
    /// SCHED keyin records (the RFC as distributed for SCHED).
    Rfc,
    /// The NRAO VLBA calibrator list.
    Vlba,
    /// CSV with named columns (see --columns).
    Csv,
}

/// The arguments of `aris calibrators`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Target "RA DEC" (J2000), e.g. "06:00:00 +59:00:00": list and rank its candidates.
    #[arg(long, value_parser = parse_target, allow_hyphen_values = true)]
    pub target: Option<(f64, f64)>,
    /// Monte Carlo probability of a candidate within --max-sep of a random target.
    #[arg(long)]
    pub probability: bool,
    /// The paper's table 5-1 (8.4/22/43 GHz, 50/60/100 mJy, 5/3/2 deg) and figure 5-1.
    #[arg(long = "table-5-1")]
    pub table_5_1: bool,
    /// Observing band (GHz unless a unit is given), e.g. 43.
    #[arg(long, value_parser = parse_band)]
    pub band: Option<f64>,
    /// Maximum separation (deg unless a unit is given). Default: 5 deg with --target,
    /// table 5-1's for the band with --probability.
    #[arg(long, value_parser = parse_separation)]
    pub max_sep: Option<f64>,
    /// Minimum predicted flux density on the baseline (Jy unless a unit is given).
    /// Default: table 5-1's for the band with --probability, 0 with --target.
    #[arg(long, value_parser = parse_flux)]
    pub min_flux: Option<f64>,
    /// Projected baseline of the prediction (km unless a unit is given).
    #[arg(long, default_value = "25000", value_parser = parse_km)]
    pub baseline: f64,
    /// Catalogue file; default the built-in rfc_2015a.
    #[arg(long, value_name = "FILE")]
    pub catalog: Option<PathBuf>,
    /// Catalogue format.
    #[arg(long, value_enum, default_value = "auto")]
    pub format: CatalogFormat,
    /// CSV column mapping (with --format csv), e.g.
    /// "name=j2000;ra=ra_deg;dec=dec_deg;8.4GHz=X_tot@0km,X_unres@8000km"; default the
    /// columns of rfc_2015a_sx_derived.csv.
    #[arg(long, value_name = "MAPPING")]
    pub columns: Option<String>,
    /// Skip malformed catalogue lines (and report how many) instead of stopping.
    #[arg(long)]
    pub skip_bad_lines: bool,
    /// Baseline the RFC "unresolved" flux refers to (km unless a unit is given).
    #[arg(long, default_value = "8000", value_parser = parse_km)]
    pub unresolved_baseline: f64,
    /// Predictions that rest on a catalogue upper limit.
    #[arg(long, value_enum, default_value = "exclude")]
    pub limits: calibrators_cmd::LimitPolicy,
    /// Minimum single-scan calibrator SNR for a usable candidate (section 4.3).
    #[arg(long, default_value_t = 4.0)]
    pub min_snr: f64,
    /// Monte Carlo region.
    #[arg(long, value_enum, default_value = "northern")]
    pub sky: Sky,
    /// Monte Carlo region's lower declination, deg (overrides --sky).
    #[arg(long, value_parser = parse_declination_deg, allow_hyphen_values = true)]
    pub dec_min: Option<f64>,
    /// Monte Carlo region's upper declination, deg (overrides --sky).
    #[arg(long, value_parser = parse_declination_deg, allow_hyphen_values = true)]
    pub dec_max: Option<f64>,
    /// Monte Carlo targets.
    #[arg(long, default_value_t = 200_000, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
    pub trials: u64,
    /// Monte Carlo seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder (table CSV, sky plots).
    #[arg(long, value_name = "DIR", default_value = "runs/calibrators")]
    pub out: PathBuf,
}

/// Read the catalogue, answer the request, print the answer and where the files are.
pub fn run(a: Args) -> Outcome {
    let default_region = match a.sky {
        Sky::Northern => catalogues::SkyRegion::northern(),
        Sky::Southern => catalogues::SkyRegion::southern(),
        Sky::All => catalogues::SkyRegion::all_sky(),
    };
    let region = catalogues::SkyRegion::band(
        a.dec_min.unwrap_or(default_region.dec_min_rad),
        a.dec_max.unwrap_or(default_region.dec_max_rad),
    );
    if region.solid_angle_sr() <= 0.0 {
        return Err(input(
            "the Monte Carlo region (--dec-min, --dec-max) is empty",
        ));
    }
    let format = match (a.format, a.columns) {
        (CatalogFormat::Csv, Some(spec)) => Some(catalogues::Format::Csv(
            catalogues::csv::ColumnMap::parse(&spec)
                .map_err(|e| input(format!("--columns: {e}")))?,
        )),
        (CatalogFormat::Csv, None) => Some(catalogues::Format::Csv(
            catalogues::csv::ColumnMap::rfc_derived(a.unresolved_baseline),
        )),
        (_, Some(_)) => return Err(input("--columns needs --format csv")),
        (CatalogFormat::Auto, None) => None,
        (CatalogFormat::Rfc, None) => Some(catalogues::Format::Rfc),
        (CatalogFormat::Vlba, None) => Some(catalogues::Format::Vlba),
    };
    let choice = calibrators_cmd::CatalogueChoice {
        path: a.catalog,
        format,
        options: catalogues::ReadOptions {
            skip_bad_lines: a.skip_bad_lines,
            rfc_unresolved_baseline_m: a.unresolved_baseline,
            ..catalogues::ReadOptions::default()
        },
    };
    let t0 = std::time::Instant::now();
    let cat = calibrators_cmd::load(&choice).map_err(|e| Failure::Input(e.into()))?;
    println!(
        "{}: {} sources read in {:.2} s{}",
        cat.file,
        cat.sources.len(),
        t0.elapsed().as_secs_f64(),
        if a.skip_bad_lines {
            format!(", {} bad lines skipped", cat.skipped.len())
        } else {
            String::new()
        }
    );
    for s in cat.skipped.iter().take(5) {
        eprintln!("aris: skipped line {}: {}", s.line, s.message);
    }
    let text = calibrators(
        &cat,
        &CalibratorsRequest {
            target: a.target,
            probability: a.probability,
            table_5_1: a.table_5_1,
            band: a.band,
            max_sep: a.max_sep,
            min_flux: a.min_flux,
            baseline_m: a.baseline,
            limits: a.limits,
            min_snr: a.min_snr,
            region,
            trials: a.trials,
            seed: a.seed,
            out: &a.out,
        },
    )
    .map_err(Failure::Input)?;
    print!("{text}");
    println!("results in {}", a.out.display());
    Ok(())
}

/// What `aris calibrators` was asked, once its arguments are parsed (the catalogue aside).
struct CalibratorsRequest<'a> {
    /// List and rank the candidates around this target (RA, Dec), rad.
    target: Option<(f64, f64)>,
    /// The Monte Carlo probability of a candidate within `max_sep`.
    probability: bool,
    /// The paper's table 5-1.
    table_5_1: bool,
    /// The observing band, Hz.
    band: Option<f64>,
    /// Maximum separation, rad.
    max_sep: Option<f64>,
    /// Minimum predicted flux density on the baseline, Jy.
    min_flux: Option<f64>,
    /// Projected baseline of the prediction, m.
    baseline_m: f64,
    /// What to do with predictions that rest on an upper limit.
    limits: calibrators_cmd::LimitPolicy,
    /// Minimum single-scan calibrator SNR.
    min_snr: f64,
    /// The Monte Carlo region.
    region: catalogues::SkyRegion,
    /// Monte Carlo targets.
    trials: u64,
    /// Monte Carlo seed.
    seed: u64,
    /// The output folder.
    out: &'a Path,
}

/// `aris calibrators` once the catalogue is read: the text to print.
fn calibrators(cat: &catalogues::Catalogue, req: &CalibratorsRequest) -> anyhow::Result<String> {
    let &CalibratorsRequest {
        target,
        probability,
        table_5_1,
        band,
        max_sep,
        min_flux,
        baseline_m,
        limits,
        min_snr,
        region,
        trials,
        seed,
        out,
    } = req;
    use anyhow::{Context, anyhow};
    let band_of = |hz: f64| calibrators_cmd::Band {
        frequency_hz: hz,
        baseline_m,
        limits,
    };
    let query = |hz: f64, sep: Option<f64>, flux: Option<f64>| {
        let row = calibrators_cmd::table_5_1_row(hz);
        let missing = |what: &str| {
            anyhow!(
                "--{what} is needed at {:.1} GHz (defaults exist only for table 5-1's 8.4, 22 and 43 GHz)",
                hz / 1e9
            )
        };
        Ok::<_, anyhow::Error>(calibrators_cmd::ProbabilityQuery {
            band: band_of(hz),
            min_flux_jy: match flux.or(row.map(|r| r.1)) {
                Some(f) => f,
                None => return Err(missing("min-flux")),
            },
            max_sep_rad: match sep.or(row.map(|r| r.2.to_radians())) {
                Some(s) => s,
                None => return Err(missing("max-sep")),
            },
            region,
            trials,
            seed,
        })
    };
    let mkdir =
        || std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()));
    if table_5_1 {
        let rows: Vec<_> = calibrators_cmd::TABLE_5_1
            .iter()
            .map(|r| query(r.0, None, None).map(|q| calibrators_cmd::probability(cat, &q, true)))
            .collect::<anyhow::Result<_>>()?;
        mkdir()?;
        let png = out.join("fig5-1_sky_map.png");
        aris::sky_plots::sky_map(&png, &rows)
            .with_context(|| format!("writing {}", png.display()))?;
        let json = serde_json::to_string_pretty(&rows)?;
        std::fs::write(out.join("table_5_1.json"), json + "\n")?;
        return Ok(calibrators_cmd::render_table_5_1(&rows, &cat.file));
    }
    let hz = band.ok_or_else(|| anyhow!("--band is needed (GHz, e.g. --band 43)"))?;
    if probability {
        let q = query(hz, max_sep, min_flux)?;
        let r = calibrators_cmd::probability(cat, &q, true);
        mkdir()?;
        let png = out.join("sky_map.png");
        aris::sky_plots::sky_map(&png, std::slice::from_ref(&r))
            .with_context(|| format!("writing {}", png.display()))?;
        std::fs::write(
            out.join("probability.json"),
            serde_json::to_string_pretty(&r)? + "\n",
        )?;
        return Ok(calibrators_cmd::render_probability(&r, &cat.file));
    }
    let target = target.ok_or_else(|| anyhow!("--target is needed"))?;
    let sep = max_sep.unwrap_or(5f64.to_radians());
    let r = calibrators_cmd::around_target(
        cat,
        target,
        &band_of(hz),
        sep,
        min_flux.unwrap_or(0.0),
        min_snr,
    )?;
    calibrators_cmd::write_target(out, &r)?;
    let png = out.join("sky_target.png");
    aris::sky_plots::around_target(&png, &r)
        .with_context(|| format!("writing {}", png.display()))?;
    Ok(calibrators_cmd::render_target(&r))
}
