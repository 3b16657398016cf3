//! `aris run --export`: the run's visibilities and images in the standard exchange formats
//! (the `exchange` crate), written into the results folder's `export/` sub-folder.
//!
//! Three visibility datasets, one source each, so that every tool opens them (difmap reads
//! only single-source UVFITS): `target_phase_referenced`, `target_uncalibrated` and
//! `calibrator`, as `.idifits` (FITS-IDI) and/or `.uvfits`; and the images `dirty.fits`,
//! `clean.fits` (restored), `residual.fits`, `beam.fits` whenever anything is exported.

use std::path::Path;

use anyhow::{Context, Result, anyhow, bail};

use exchange::image::{RestoringBeam, SkyImage};
use exchange::{Antenna, Dataset, OrbitParameters, Setup, Source};
use recordings::StationKind;

use crate::config::Settings;
use pipeline::RunResult;

/// The visibility formats `--export` knows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ExportKinds {
    /// FITS-IDI files (`.idifits`).
    pub fitsidi: bool,
    /// UVFITS files (`.uvfits`).
    pub uvfits: bool,
    /// FITS images (always with one of the above; alone with `images`).
    pub images: bool,
}

impl ExportKinds {
    /// Parses `fitsidi,uvfits,images` (any subset, comma-separated).
    ///
    /// # Errors
    /// An unknown or empty name, with the list of known ones.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut k = ExportKinds::default();
        for name in text.split(',').map(str::trim) {
            match name.to_ascii_lowercase().as_str() {
                "fitsidi" | "fits-idi" | "idi" => k.fitsidi = true,
                "uvfits" => k.uvfits = true,
                "images" | "fits" => k.images = true,
                other => {
                    return Err(format!(
                        "unknown export format \"{other}\": choose from fitsidi, uvfits, images"
                    ));
                }
            }
        }
        k.images = true;
        Ok(k)
    }

    /// Anything to write.
    pub fn any(&self) -> bool {
        self.fitsidi || self.uvfits || self.images
    }

    /// The command-line form that [`ExportKinds::parse`] reads back.
    pub fn to_arg(&self) -> String {
        [
            (self.fitsidi, "fitsidi"),
            (self.uvfits, "uvfits"),
            (self.images, "images"),
        ]
        .iter()
        .filter(|(on, _)| *on)
        .map(|(_, name)| *name)
        .collect::<Vec<_>>()
        .join(",")
    }
}

/// Nominal dish diameters, m: a ground antenna the catalogue gives no diameter for (the
/// user's own) 25 m, as the VLBA's; VSOP-2 9 m as planned.
const GROUND_DIAMETER_M: f64 = 25.0;
const SPACE_DIAMETER_M: f64 = 9.0;

/// The TELESCOP of the exchange files: "VLBA" for an array of VLBA antennas (and orbiting
/// ones), else "VLBI".
fn telescope(s: &Settings) -> &'static str {
    let vlba = stations::catalogue::network("VLBA").ok().flatten();
    let all_vlba = vlba.is_some_and(|n| {
        s.ground_stations.iter().all(|c| n.stations.contains(c))
            && s.ground_overrides.iter().all(|o| o.position.is_none())
    });
    if all_vlba { "VLBA" } else { "VLBI" }
}

/// The array, frequencies and start of the run for the exchange files.
pub fn setup(s: &Settings, r: &RunResult) -> Result<Setup> {
    let start: hifitime::Epoch = s
        .start_utc
        .parse()
        .map_err(|e| anyhow!("observation start \"{}\": {e}", s.start_utc))?;
    let mjd = start.to_mjd_utc_days();
    let mut space = s.space.iter();
    let mut ground = s.ground_specs().into_iter();
    let mut antennas = Vec::new();
    for st in &r.header.stations {
        antennas.push(match st.kind {
            StationKind::Ground => {
                let spec = ground
                    .next()
                    .ok_or_else(|| anyhow!("no ground antenna configured for {}", st.code))?;
                let p = spec
                    .site_at(mjd)
                    .with_context(|| format!("position of {}", st.code))?
                    .itrf_m;
                let diameter_m = stations::catalogue::station(&st.code)
                    .ok()
                    .flatten()
                    .filter(|_| spec.position.is_none())
                    .and_then(|c| c.diameter_m)
                    .unwrap_or(GROUND_DIAMETER_M);
                Antenna {
                    name: st.code.clone(),
                    position_itrf_m: [p[0], p[1], p[2]],
                    orbit: None,
                    diameter_m,
                }
            }
            StationKind::Space => {
                let spec = space
                    .next()
                    .ok_or_else(|| anyhow!("no orbit configured for {}", st.code))?;
                let epoch = stations::time::ObservingEpoch::from_epoch(start);
                let orbit = spec
                    .orbit
                    .reference_orbit(&epoch, s.duration_s)
                    .with_context(|| format!("orbit of {}", st.code))?;
                let e = orbit.elements();
                // Mean anomaly at 0h UTC of the start's date (ORBPARM's epoch).
                let (_, _, _, h, m, sec, ns) = start.to_gregorian_utc();
                let since_0h =
                    f64::from(h) * 3600.0 + f64::from(m) * 60.0 + f64::from(sec) + ns as f64 * 1e-9;
                let mean_anomaly = orbit.mean_motion_rad_per_s() * (-since_0h - e.perigee_time_s);
                Antenna {
                    name: st.code.clone(),
                    position_itrf_m: [0.0; 3],
                    orbit: Some(OrbitParameters {
                        semi_major_axis_m: e.semi_major_axis_m,
                        eccentricity: e.eccentricity,
                        inclination_deg: e.inclination_rad.to_degrees(),
                        raan_deg: e.raan_rad.to_degrees(),
                        arg_perigee_deg: e.arg_perigee_rad.to_degrees(),
                        mean_anomaly_deg: mean_anomaly.to_degrees().rem_euclid(360.0),
                    }),
                    diameter_m: SPACE_DIAMETER_M,
                }
            }
        });
    }
    Ok(Setup {
        telescope: telescope(s).into(),
        observer: "ARIS".into(),
        start,
        channel_frequencies_hz: r.header.channel_frequencies_hz.clone(),
        channel_width_hz: r.header.channel_width_hz,
        integration_s: 1.0,
        antennas,
    })
}

/// Sizes of the files written, for the summary.
pub type Written = Vec<(String, u64)>;

/// Writes what `kinds` asks for into `dir` (created).
pub fn write(dir: &Path, s: &Settings, r: &RunResult, kinds: ExportKinds) -> Result<Written> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = Vec::new();
    let setup = setup(s, r)?;
    if kinds.fitsidi || kinds.uvfits {
        let kept = r.visibilities.as_ref().ok_or_else(|| {
            anyhow!("the run kept no visibilities (pipeline::RunOptions::keep_visibilities)")
        })?;
        let [t, c, ..] = &r.header.sources[..] else {
            return Err(anyhow!(
                "the run header lists {} sources: need the target and the calibrator",
                r.header.sources.len()
            ));
        };
        let target = Source {
            name: "TARGET".into(),
            ra_rad: t.ra_rad,
            dec_rad: t.dec_rad,
            flux_jy: t.flux_jy,
        };
        let calibrator = Source {
            name: "CALIBRATOR".into(),
            ra_rad: c.ra_rad,
            dec_rad: c.dec_rad,
            flux_jy: c.flux_jy,
        };
        let sets = [
            (
                "target_phase_referenced",
                &target,
                &kept.target_phase_referenced,
                true,
            ),
            (
                "target_uncalibrated",
                &target,
                &kept.target_uncalibrated,
                false,
            ),
            ("calibrator", &calibrator, &kept.calibrator, false),
        ];
        // In multi-frequency phase referencing the calibrator's file is in its own band.
        let calibrator_setup = Setup {
            channel_frequencies_hz: s.calibrator_channel_frequencies_hz(),
            channel_width_hz: s.calibrator_channel_width_hz(),
            ..setup.clone()
        };
        for (stem, source, visibilities, phase_referenced) in sets {
            let setup = if stem == "calibrator" {
                &calibrator_setup
            } else {
                &setup
            };
            if visibilities.is_empty() {
                bail!("{stem}: the run produced no visibilities to export");
            }
            let data = Dataset {
                source,
                visibilities,
                phase_referenced,
            };
            if kinds.fitsidi {
                let name = format!("{stem}.idifits");
                exchange::fitsidi::write(&dir.join(&name), setup, &data)
                    .with_context(|| format!("writing {name}"))?;
                written.push(name);
            }
            if kinds.uvfits {
                let name = format!("{stem}.uvfits");
                exchange::uvfits::write(&dir.join(&name), setup, &data)
                    .with_context(|| format!("writing {name}"))?;
                written.push(name);
            }
        }
    }
    if kinds.images {
        let im = &r.image;
        let b = im.restoring_beam;
        let beam = Some(RestoringBeam {
            major_rad: b.major_rad,
            minor_rad: b.minor_rad,
            position_angle_rad: b.position_angle_rad,
        });
        let date = s.start_utc.split('T').next().unwrap_or("");
        for (name, data, unit, what) in [
            ("dirty.fits", &im.dirty, "JY/BEAM", "dirty image"),
            (
                "clean.fits",
                &im.restored,
                "JY/BEAM",
                "restored CLEAN image",
            ),
            (
                "residual.fits",
                &im.residual,
                "JY/BEAM",
                "CLEAN residual image",
            ),
            ("beam.fits", &im.dirty_beam, "", "dirty beam (peak 1)"),
        ] {
            exchange::image::write(
                &dir.join(name),
                &SkyImage {
                    pixels: im.pixels,
                    pixel_size_rad: im.pixel_size_rad,
                    data,
                    ra_rad: s.target.ra_rad,
                    dec_rad: s.target.dec_rad,
                    frequency_hz: s.sky_frequency_hz,
                    bandwidth_hz: s.bandwidth_hz,
                    beam,
                    unit,
                    object: "TARGET",
                    telescope: telescope(s),
                    date_obs: date,
                    what,
                },
            )
            .with_context(|| format!("writing {name}"))?;
            written.push(name.to_string());
        }
    }
    Ok(written
        .into_iter()
        .map(|n| {
            let size = std::fs::metadata(dir.join(&n)).map_or(0, |m| m.len());
            (n, size)
        })
        .collect())
}
