//! From the file as written ([`RawConfig`]) to the resolved settings of a run, in SI units,
//! with every impossible value rejected by a message naming its key.

use std::f64::consts::PI;

use recordings::SwitchingSchedule;
use stations::array::OrbitHeights;
use stations::troposphere::TroposphereParams;

use super::ConfigError;
use super::quantity::{Dimension, parse, parse_dec, parse_ra};
use super::raw::{RawConfig, RawGeometric, RawImaging, RawIonosphere, RawTroposphere};

use pipeline::settings::{
    BigradientSettings, CalibratorBand, ImagingSettings, Settings, SourceSettings, SpaceSettings,
    TroposphereSettings,
};

/// Collects the first error per key while resolving.
struct Resolver {
    errors: Vec<ConfigError>,
}

impl Resolver {
    /// Whether any of `keys` has been reported: a value derived from it is not checked, so
    /// that one bad value is one problem.
    fn failed(&self, keys: &[&str]) -> bool {
        self.errors.iter().any(|e| match e {
            ConfigError::Invalid { key, .. } => keys.contains(&key.as_str()),
            _ => false,
        })
    }

    fn fail(&mut self, key: &str, message: impl Into<String>) {
        self.errors.push(ConfigError::Invalid {
            key: key.to_string(),
            message: message.into(),
        });
    }

    fn quantity(&mut self, key: &str, text: &str, dim: Dimension) -> f64 {
        match parse(text, dim) {
            Ok(v) => v,
            Err(e) => {
                self.fail(key, e.to_string());
                f64::NAN
            }
        }
    }

    /// A quantity that must lie in `range` (SI), described for the message.
    fn ranged(
        &mut self,
        key: &str,
        text: &str,
        dim: Dimension,
        ok: impl Fn(f64) -> bool,
        what: &str,
    ) -> f64 {
        let v = self.quantity(key, text, dim);
        if v.is_finite() && !ok(v) {
            self.fail(key, format!("\"{}\" {what}", super::quantity::shown(text)));
        }
        v
    }

    fn whole_seconds(&mut self, key: &str, text: &str) -> u32 {
        let v = self.ranged(key, text, Dimension::Time, |v| v > 0.0, "must be positive");
        if !v.is_finite() || v <= 0.0 {
            return 1;
        }
        if (v - v.round()).abs() > 1e-9 || v > f64::from(u32::MAX) {
            self.fail(
                key,
                format!(
                    "\"{}\" must be a whole number of seconds (the simulation samples every second)",
                    super::quantity::shown(text)
                ),
            );
            return 1;
        }
        v.round() as u32
    }
}

/// The fringe-finder blocks of `[schedule]` (section 4.3), or `None` when
/// `fringe_finder_every` is 0. Every key is checked even then, so that a wrong value never
/// waits for the day it is switched on.
fn fringe_finder_blocks(
    r: &mut Resolver,
    sc: &super::raw::RawSchedule,
    cycle_s: u32,
    duration_s: u32,
) -> Option<recordings::FringeFinderBlocks> {
    let every = match u32::try_from(sc.fringe_finder_every) {
        Ok(e) => e,
        Err(_) => {
            r.fail(
                "schedule.fringe_finder_every",
                format!(
                    "{}: must be a number of switching cycles, 0 (no fringe-finder blocks) or more",
                    sc.fringe_finder_every
                ),
            );
            0
        }
    };
    let scan = r.ranged(
        "schedule.fringe_finder_scan",
        &sc.fringe_finder_scan,
        Dimension::Time,
        |v| v >= 0.0,
        "must not be negative",
    );
    if scan.is_finite() && (scan - scan.round()).abs() > 1e-9 {
        r.fail(
            "schedule.fringe_finder_scan",
            format!(
                "\"{}\" must be a whole number of seconds (the simulation samples every second)",
                sc.fringe_finder_scan
            ),
        );
    }
    let separation_rad = r.ranged(
        "schedule.fringe_finder_separation",
        &sc.fringe_finder_separation,
        Dimension::Angle,
        |v| v > 0.0 && v <= PI,
        "must be more than 0 and at most 180 deg",
    );
    let rate_rad_s = r.ranged(
        "schedule.fringe_finder_slew_rate",
        &sc.fringe_finder_slew_rate,
        Dimension::AngularRate,
        |v| v > 0.0,
        "must be positive",
    );
    let settle_s = r.ranged(
        "schedule.fringe_finder_settle",
        &sc.fringe_finder_settle,
        Dimension::Time,
        |v| v >= 0.0,
        "must not be negative",
    );
    let slew = recordings::LargeAngleSlew {
        rate_rad_s,
        settle_s,
    };
    // Each input out of range is reported above by its own key; what is left for the slew
    // model to refuse is a slew longer than a day.
    let inputs_valid = separation_rad > 0.0
        && separation_rad <= PI
        && rate_rad_s.is_finite()
        && rate_rad_s > 0.0
        && settle_s.is_finite()
        && settle_s >= 0.0;
    let slew_s = match inputs_valid.then(|| slew.time_s(separation_rad)) {
        Some(Ok(t)) => Some(t),
        Some(Err(e)) => {
            r.fail("schedule.fringe_finder_slew_rate", e);
            None
        }
        None => None,
    };
    if every == 0 {
        return None;
    }
    if scan.is_finite() && scan.round() < 1.0 {
        r.fail(
            "schedule.fringe_finder_scan",
            format!(
                "\"{}\": a fringe-finder block (fringe_finder_every = {every}) needs a scan of at least 1 s",
                sc.fringe_finder_scan
            ),
        );
        return None;
    }
    if !scan.is_finite() || scan > f64::from(u32::MAX) {
        return None;
    }
    let blocks = match recordings::FringeFinderBlocks::new(every, slew_s?, scan.round() as u32) {
        Ok(b) => b,
        Err(e) => {
            r.fail("schedule.fringe_finder_every", e);
            return None;
        }
    };
    let first_block_s = u64::from(every) * u64::from(cycle_s);
    if first_block_s >= u64::from(duration_s)
        && !r.failed(&["observation.duration", "schedule.cycle"])
    {
        r.fail(
            "schedule.fringe_finder_every",
            format!(
                "the first fringe-finder block would begin after {every} cycles ({first_block_s} s), at or after the end of the {duration_s}-s observation"
            ),
        );
        return None;
    }
    Some(blocks)
}

/// The data-link constraint of one orbiting antenna (section 4.1.5, conditions 2 and 3).
fn space_link(
    r: &mut Resolver,
    sp: &super::raw::RawSpace,
    key: &dyn Fn(&str) -> String,
) -> Option<stations::tracking::SpaceLink> {
    use stations::tracking::{BlockedSector, LinkAntennaMask, SpaceLink, TrackingNetwork};
    // One elevation limit per listed tracking station (a single value applies to all).
    let limits: Vec<f64> = sp
        .tracking_elevation_limits
        .iter()
        .enumerate()
        .map(|(k, text)| {
            r.ranged(
                &format!("{}[{k}]", key("tracking_elevation_limits")),
                text,
                Dimension::Angle,
                |v| (0.0..PI / 2.0).contains(&v),
                "must be from 0 to (less than) 90 deg",
            )
        })
        .collect();
    if !(limits.len() == 1 || limits.len() == sp.tracking_stations.len()) {
        r.fail(
            &key("tracking_elevation_limits"),
            format!(
                "give one limit for all tracking stations or one per station ({} listed, {} limits)",
                sp.tracking_stations.len(),
                limits.len()
            ),
        );
    }
    let link_limit = r.ranged(
        &key("link_elevation_limit"),
        &sp.link_elevation_limit,
        Dimension::Angle,
        |v| (-PI / 2.0..PI / 2.0).contains(&v),
        "must be within +-90 deg",
    );
    let below = r.ranged(
        &key("link_blocked_below"),
        &sp.link_blocked_below,
        Dimension::Angle,
        |v| (-PI / 2.0..=PI / 2.0).contains(&v),
        "must be within +-90 deg",
    );
    let azimuths: Vec<f64> = sp
        .link_blocked_azimuth
        .iter()
        .map(|a| {
            r.ranged(
                &key("link_blocked_azimuth"),
                a,
                Dimension::Angle,
                |v| (0.0..=2.0 * PI).contains(&v),
                "must be 0 to 360 deg",
            )
        })
        .collect();
    if !(azimuths.is_empty() || azimuths.len() == 2) {
        r.fail(
            &key("link_blocked_azimuth"),
            "give [start, end] of the blocked sector, or [] for none",
        );
    }
    if sp.tracking_stations.is_empty() {
        return None;
    }
    let network = match TrackingNetwork::vsop() {
        Ok(n) => n,
        Err(e) => {
            r.fail(&key("tracking_stations"), e.to_string());
            return None;
        }
    };
    let known: Vec<String> = network
        .stations
        .iter()
        .map(|s| s.station.code.clone())
        .collect();
    let mut chosen = Vec::new();
    for (k, code) in sp.tracking_stations.iter().enumerate() {
        match network.stations.iter().find(|s| &s.station.code == code) {
            Some(s) => {
                let mut s = s.clone();
                s.elevation_limit_rad = limits.get(k).or(limits.first()).copied().unwrap_or(0.0);
                chosen.push(s);
            }
            None => r.fail(
                &format!("{}[{k}]", key("tracking_stations")),
                format!(
                    "unknown tracking station \"{code}\"; known: {}",
                    known.join(", ")
                ),
            ),
        }
    }
    let blocked = match azimuths.as_slice() {
        [a, b] if a.is_finite() && b.is_finite() && below.is_finite() => {
            match BlockedSector::from_deg(a.to_degrees(), b.to_degrees(), -90.0, below.to_degrees())
            {
                Ok(sector) => vec![sector],
                Err(e) => {
                    r.fail(&key("link_blocked_azimuth"), e.to_string());
                    Vec::new()
                }
            }
        }
        _ => Vec::new(),
    };
    Some(SpaceLink {
        network: TrackingNetwork { stations: chosen },
        mask: LinkAntennaMask {
            elevation_limit_rad: link_limit,
            blocked,
        },
    })
}

/// The components of a structured target (`sources.target_components`).
fn target_components(
    r: &mut Resolver,
    raw: &[super::raw::RawComponent],
) -> Vec<correlator::Component> {
    use correlator::Component;
    let mut out = Vec::new();
    for (k, c) in raw.iter().enumerate() {
        let key = |name: &str| format!("sources.target_components[{k}].{name}");
        let angle = |r: &mut Resolver, name: &str, v: &Option<String>| match v {
            Some(text) => r.quantity(&key(name), text, Dimension::Angle),
            None => 0.0,
        };
        let flux = r.ranged(
            &key("flux"),
            &c.flux,
            Dimension::FluxDensity,
            |v| v > 0.0,
            "must be positive",
        );
        let (l_rad, m_rad) = (angle(r, "east", &c.east), angle(r, "north", &c.north));
        match c.kind.as_str() {
            "point" => {
                for (name, v) in [
                    ("major", &c.major),
                    ("minor", &c.minor),
                    ("position_angle", &c.position_angle),
                ] {
                    if v.is_some() {
                        r.fail(&key(name), "a point component has no size");
                    }
                }
                out.push(Component::Point {
                    flux_jy: flux,
                    l_rad,
                    m_rad,
                });
            }
            "gaussian" => {
                let mut size = |name: &str, v: &Option<String>| match v {
                    Some(text) => r.ranged(
                        &key(name),
                        text,
                        Dimension::Angle,
                        |v| v > 0.0,
                        "must be positive",
                    ),
                    None => {
                        r.fail(&key(name), "a gaussian component needs it");
                        f64::NAN
                    }
                };
                let major = size("major", &c.major);
                let minor = size("minor", &c.minor);
                if minor > major {
                    r.fail(&key("minor"), "must not exceed major");
                }
                let pa = angle(r, "position_angle", &c.position_angle);
                out.push(Component::Gaussian {
                    flux_jy: flux,
                    l_rad,
                    m_rad,
                    major_fwhm_rad: major,
                    minor_fwhm_rad: minor,
                    position_angle_rad: pa,
                });
            }
            other => r.fail(
                &key("type"),
                format!("\"{other}\": must be \"point\" or \"gaussian\""),
            ),
        }
    }
    out
}

/// The target: the listed components, or else one point of `flux` at the offset.
fn target_settings(
    ra_rad: f64,
    dec_rad: f64,
    flux: f64,
    east: f64,
    north: f64,
    components: Vec<correlator::Component>,
) -> SourceSettings {
    use correlator::Component;
    if components.is_empty() {
        return SourceSettings {
            ra_rad,
            dec_rad,
            flux_jy: flux,
            offset_east_rad: east,
            offset_north_rad: north,
            model: correlator::SourceModel {
                components: vec![Component::Point {
                    flux_jy: flux,
                    l_rad: east,
                    m_rad: north,
                }],
            },
        };
    }
    let position = |c: &Component| match *c {
        Component::Point {
            flux_jy,
            l_rad,
            m_rad,
        }
        | Component::Gaussian {
            flux_jy,
            l_rad,
            m_rad,
            ..
        } => (flux_jy, l_rad, m_rad),
    };
    let (_, l, m) = components
        .iter()
        .map(position)
        .fold(
            (f64::MIN, 0.0, 0.0),
            |best, c| if c.0 > best.0 { c } else { best },
        );
    let model = correlator::SourceModel { components };
    SourceSettings {
        ra_rad,
        dec_rad,
        flux_jy: model.total_flux_jy(),
        offset_east_rad: l,
        offset_north_rad: m,
        model,
    }
}

/// A point at angular distance `rho` and position angle `pa` (east of north) from (ra0, dec0).
pub fn offset_position(ra0: f64, dec0: f64, rho: f64, pa: f64) -> (f64, f64) {
    let sin_dec = dec0.sin() * rho.cos() + dec0.cos() * rho.sin() * pa.cos();
    let dec = sin_dec.clamp(-1.0, 1.0).asin();
    let ra = ra0 + (pa.sin() * rho.sin() * dec0.cos()).atan2(rho.cos() - dec0.sin() * sin_dec);
    (ra.rem_euclid(2.0 * PI), dec)
}

/// Margin past the end of the observation that the Earth orientation is also needed for,
/// s (the stations sample their frames on a grid that may reach a step beyond the end).
const EOP_MARGIN_S: f64 = 3600.0;

/// The observation must lie within the Earth-orientation table the stations use (IERS EOP
/// C04, `stations::eop::EopTable::embedded`): its start by `observation.start`, its end by
/// `observation.duration`.
fn eop_coverage(r: &mut Resolver, epoch: &stations::time::ObservingEpoch, duration_s: u32) {
    let table = match stations::eop::EopTable::embedded() {
        Ok(t) => t,
        Err(e) => {
            r.fail("observation.start", e.to_string());
            return;
        }
    };
    let (first, last) = table.mjd_range();
    let mjd = |t_s: f64| epoch.utc(t_s).map(|jd| jd.mjd());
    let table_text = format!(
        "the Earth-orientation table (IERS EOP C04), which covers MJD {first} to {last} ({} to {})",
        date_of_mjd(first),
        date_of_mjd(last)
    );
    match mjd(0.0) {
        Ok(start) if start < first || start > last => r.fail(
            "observation.start",
            format!(
                "the observation starts at MJD {start:.1} ({}), outside {table_text}",
                date_of_mjd(start)
            ),
        ),
        Ok(_) => match mjd(f64::from(duration_s) + EOP_MARGIN_S) {
            Ok(end) if end > last => r.fail(
                "observation.duration",
                format!(
                    "the observation would end at MJD {:.1}, beyond {table_text}",
                    end - EOP_MARGIN_S / 86400.0
                ),
            ),
            Ok(_) => {}
            Err(e) => r.fail("observation.duration", e.to_string()),
        },
        Err(e) => r.fail("observation.start", e.to_string()),
    }
}

/// The calendar date (UTC) of a modified Julian date, "2037-01-01".
fn date_of_mjd(mjd: f64) -> String {
    let epoch = hifitime::Epoch::from_mjd_utc(mjd);
    let (y, m, d, ..) = epoch.to_gregorian_utc();
    format!("{y:04}-{m:02}-{d:02}")
}

/// Resolve and validate; `known_ground` lists the ground-station codes the catalogue has.
pub fn resolve(raw: &RawConfig, known_ground: &[&str]) -> Result<Settings, Vec<ConfigError>> {
    let mut r = Resolver { errors: Vec::new() };
    use Dimension::*;

    // [observation]
    let o = &raw.observation;
    let epoch = match stations::time::ObservingEpoch::parse_utc(&o.start) {
        Ok(e) => Some(e),
        Err(e) => {
            r.fail("observation.start", e.to_string());
            None
        }
    };
    let duration_s = r.whole_seconds("observation.duration", &o.duration);
    if let Some(epoch) = epoch
        && !r.failed(&["observation.duration"])
    {
        eop_coverage(&mut r, &epoch, duration_s);
    }

    // [sources]
    let s = &raw.sources;
    let centre_ra = parse_ra(&s.centre_ra).unwrap_or_else(|e| {
        r.fail("sources.centre_ra", e);
        0.0
    });
    let centre_dec = parse_dec(&s.centre_dec).unwrap_or_else(|e| {
        r.fail("sources.centre_dec", e);
        0.0
    });
    let separation_rad = r.ranged(
        "sources.separation",
        &s.separation,
        Angle,
        |v| v > 0.0 && v <= 30f64.to_radians(),
        "must be more than 0 and at most 30 deg",
    );
    let position_angle_rad = r.quantity("sources.position_angle", &s.position_angle, Angle);
    let positive = |v: f64| v > 0.0;
    let target_flux = r.ranged(
        "sources.target_flux",
        &s.target_flux,
        FluxDensity,
        positive,
        "must be positive",
    );
    let cal_flux = r.ranged(
        "sources.calibrator_flux",
        &s.calibrator_flux,
        FluxDensity,
        positive,
        "must be positive",
    );
    let off_e = r.quantity("sources.target_offset_east", &s.target_offset_east, Angle);
    let off_n = r.quantity("sources.target_offset_north", &s.target_offset_north, Angle);
    let components = target_components(&mut r, &s.target_components);

    // [frequency]
    let f = &raw.frequency;
    let sky_frequency_hz = r.ranged(
        "frequency.sky_frequency",
        &f.sky_frequency,
        Frequency,
        |v| (1e8..=1e12).contains(&v),
        "must be between 100 MHz and 1000 GHz",
    );
    let bandwidth_hz = r.ranged(
        "frequency.bandwidth",
        &f.bandwidth,
        Frequency,
        positive,
        "must be positive",
    );
    if sky_frequency_hz.is_finite() && bandwidth_hz.is_finite() && bandwidth_hz >= sky_frequency_hz
    {
        r.fail(
            "frequency.bandwidth",
            "must be smaller than the sky frequency",
        );
    }
    if !(1..=65536).contains(&f.channels) {
        r.fail(
            "frequency.channels",
            format!("{} channels: must be 1 to 65536", f.channels),
        );
    }
    if !(f.eta > 0.0 && f.eta <= 1.0) {
        r.fail(
            "frequency.eta",
            format!("{}: the coherence factor must be in (0, 1]", f.eta),
        );
    }

    // The calibrator's band (multi-frequency phase referencing, section 5.1): every key
    // defaults to the target's value.
    let cal_sky_frequency_hz = match &f.calibrator_sky_frequency {
        Some(text) => r.ranged(
            "frequency.calibrator_sky_frequency",
            text,
            Frequency,
            |v| (1e8..=1e12).contains(&v),
            "must be between 100 MHz and 1000 GHz",
        ),
        None => sky_frequency_hz,
    };
    let cal_bandwidth_hz = match &f.calibrator_bandwidth {
        Some(text) => r.ranged(
            "frequency.calibrator_bandwidth",
            text,
            Frequency,
            positive,
            "must be positive",
        ),
        None => bandwidth_hz,
    };
    // Only a band the user set is checked here: the target's own values were checked above.
    let own_band = f.calibrator_sky_frequency.is_some() || f.calibrator_bandwidth.is_some();
    if own_band
        && cal_sky_frequency_hz.is_finite()
        && cal_bandwidth_hz.is_finite()
        && cal_bandwidth_hz >= cal_sky_frequency_hz
        && !r.failed(&[
            "frequency.sky_frequency",
            "frequency.bandwidth",
            "frequency.calibrator_sky_frequency",
            "frequency.calibrator_bandwidth",
        ])
    {
        match (&f.calibrator_sky_frequency, &f.calibrator_bandwidth) {
            (_, Some(_)) => r.fail(
                "frequency.calibrator_bandwidth",
                "must be smaller than the calibrator's sky frequency (frequency.calibrator_sky_frequency, or else frequency.sky_frequency)",
            ),
            _ => r.fail(
                "frequency.calibrator_sky_frequency",
                "must be larger than the calibrator's bandwidth (frequency.bandwidth, which the calibrator's band takes unless frequency.calibrator_bandwidth is given)",
            ),
        }
    }
    let cal_channels = f.calibrator_channels.unwrap_or(f.channels);
    if f.calibrator_channels.is_some() && !(1..=65536).contains(&cal_channels) {
        r.fail(
            "frequency.calibrator_channels",
            format!("{cal_channels} channels: must be 1 to 65536"),
        );
    }
    // A calibrator frequency that could not be read is reported by its key; it then makes
    // no demands on the other keys.
    let multi_frequency = f.calibrator_sky_frequency.is_some()
        && cal_sky_frequency_hz.is_finite()
        && sky_frequency_hz.is_finite()
        && cal_sky_frequency_hz != sky_frequency_hz;

    // [bigradient]
    let bg = &raw.bigradient;
    let secondary_flux = r.ranged(
        "bigradient.secondary_flux",
        &bg.secondary_flux,
        FluxDensity,
        positive,
        "must be positive",
    );
    let secondary_separation_rad = r.ranged(
        "bigradient.secondary_separation",
        &bg.secondary_separation,
        Angle,
        |v| v > 0.0 && v <= 30f64.to_radians(),
        "must be more than 0 and at most 30 deg",
    );
    let secondary_pa_rad = r.quantity(
        "bigradient.secondary_position_angle",
        &bg.secondary_position_angle,
        Angle,
    );
    let solution_interval_s =
        r.whole_seconds("bigradient.solution_interval", &bg.solution_interval);
    let secondary_position_sigma_rad = r.ranged(
        "bigradient.secondary_position_error",
        &bg.secondary_position_error,
        Angle,
        |v| v >= 0.0,
        "must not be negative",
    );
    if bg.enabled {
        if multi_frequency {
            r.fail(
                "bigradient.enabled",
                "bigradient phase referencing with the calibrator at another frequency (frequency.calibrator_sky_frequency) is not supported",
            );
        }
        if !(2..=1000).contains(&bg.secondary_every) {
            r.fail(
                "bigradient.secondary_every",
                format!(
                    "{}: must be 2 to 1000 cycles (1 would leave no target scans)",
                    bg.secondary_every
                ),
            );
        }
        if !(bg.min_snr.is_finite() && bg.min_snr >= 0.0) {
            r.fail(
                "bigradient.min_snr",
                format!("{}: must be a non-negative number", bg.min_snr),
            );
        }
    }

    // [schedule]
    let sc = &raw.schedule;
    let cycle = r.whole_seconds("schedule.cycle", &sc.cycle);
    let cal_scan = r.whole_seconds("schedule.calibrator_scan", &sc.calibrator_scan);
    let tgt_scan = r.whole_seconds("schedule.target_scan", &sc.target_scan);
    let scan_keys = [
        "schedule.cycle",
        "schedule.calibrator_scan",
        "schedule.target_scan",
    ];
    let schedule = match SwitchingSchedule::new(cycle, cal_scan, tgt_scan) {
        Ok(s) => s,
        Err(e) => {
            if !r.failed(&scan_keys) {
                r.fail("schedule", e);
            }
            SwitchingSchedule {
                cycle_s: 1,
                calibrator_scan_s: 1,
                target_scan_s: 1,
                slew_s: 0,
                secondary_every: 0,
                fringe_finder: None,
            }
        }
    };
    let schedule = if bg.enabled {
        let every = bg.secondary_every.clamp(2, 1000) as u32;
        if solution_interval_s < every * cycle
            && !r.failed(&["bigradient.solution_interval", "schedule.cycle"])
        {
            r.fail(
                "bigradient.solution_interval",
                format!(
                    "\"{}\" is shorter than the {} s between two secondary-calibrator scans (secondary_every x schedule.cycle)",
                    bg.solution_interval,
                    every * cycle
                ),
            );
        }
        schedule.with_secondary_every(every)
    } else {
        schedule
    };
    if cycle > duration_s && !r.failed(&["schedule.cycle", "observation.duration"]) {
        r.fail(
            "schedule.cycle",
            format!("the {cycle}-s cycle is longer than the {duration_s}-s observation"),
        );
    }
    let schedule = match fringe_finder_blocks(&mut r, sc, cycle, duration_s) {
        Some(blocks) => schedule.with_fringe_finder(blocks),
        None => schedule,
    };

    // [ground]
    let g = &raw.ground;
    for (k, code) in g.stations.iter().enumerate() {
        if !known_ground.contains(&code.as_str()) {
            r.fail(
                &format!("ground.stations[{k}]"),
                format!(
                    "unknown station \"{code}\"; known: {}",
                    known_ground.join(", ")
                ),
            );
        }
        if g.stations[..k].contains(code) {
            r.fail(
                &format!("ground.stations[{k}]"),
                format!("station \"{code}\" is listed twice"),
            );
        }
    }
    let elevation_limit_rad = r.ranged(
        "ground.elevation_limit",
        &g.elevation_limit,
        Angle,
        |v| (0.0..PI / 2.0).contains(&v),
        "must be from 0 to (less than) 90 deg",
    );
    let ground_sefd = r.ranged(
        "ground.sefd_zenith",
        &g.sefd_zenith,
        FluxDensity,
        positive,
        "must be positive",
    );
    if !(g.zenith_opacity >= 0.0 && g.zenith_opacity < 5.0) {
        r.fail(
            "ground.zenith_opacity",
            format!("{}: must be from 0 to 5", g.zenith_opacity),
        );
    }
    let cal_ground_sefd = match &g.calibrator_sefd_zenith {
        Some(text) => r.ranged(
            "ground.calibrator_sefd_zenith",
            text,
            FluxDensity,
            positive,
            "must be positive",
        ),
        None => {
            if multi_frequency {
                r.fail(
                    "ground.calibrator_sefd_zenith",
                    "the calibrator is observed at another frequency than the target (frequency.calibrator_sky_frequency): give the ground antennas' zenith SEFD at that frequency",
                );
            }
            ground_sefd
        }
    };
    if let Some(cal_opacity) = g.calibrator_zenith_opacity
        && !(0.0..5.0).contains(&cal_opacity)
    {
        r.fail(
            "ground.calibrator_zenith_opacity",
            format!("{cal_opacity}: must be from 0 to 5"),
        );
    }

    // [[space]]
    let mut space = Vec::new();
    for (k, sp) in raw.space.iter().enumerate() {
        let key = |name: &str| format!("space[{k}].{name}");
        if sp.name.trim().is_empty()
            || g.stations.contains(&sp.name)
            || raw.space[..k].iter().any(|o| o.name == sp.name)
        {
            r.fail(
                &key("name"),
                format!(
                    "\"{}\" must be a non-empty name used by no other station",
                    sp.name
                ),
            );
        }
        let orbit = OrbitHeights {
            inclination_rad: r.ranged(
                &key("inclination"),
                &sp.inclination,
                Angle,
                |v| (0.0..=PI).contains(&v),
                "must be 0 to 180 deg",
            ),
            raan_rad: r.quantity(&key("raan"), &sp.raan, Angle),
            argument_of_perigee_rad: r.quantity(
                &key("argument_of_perigee"),
                &sp.argument_of_perigee,
                Angle,
            ),
            apogee_height_m: r.ranged(
                &key("apogee_height"),
                &sp.apogee_height,
                Length,
                positive,
                "must be positive",
            ),
            perigee_height_m: r.ranged(
                &key("perigee_height"),
                &sp.perigee_height,
                Length,
                positive,
                "must be above the surface",
            ),
            perigee_time_s: r.quantity(&key("perigee_time"), &sp.perigee_time, Time),
        };
        let link = space_link(&mut r, sp, &key);
        let sefd_jy = r.ranged(
            &key("sefd"),
            &sp.sefd,
            FluxDensity,
            positive,
            "must be positive",
        );
        let calibrator_sefd_jy = match &sp.calibrator_sefd {
            Some(text) => Some(r.ranged(
                &key("calibrator_sefd"),
                text,
                FluxDensity,
                positive,
                "must be positive",
            )),
            None => {
                if multi_frequency {
                    r.fail(
                        &key("calibrator_sefd"),
                        "the calibrator is observed at another frequency than the target (frequency.calibrator_sky_frequency): give this antenna's SEFD at that frequency",
                    );
                }
                None
            }
        };
        let s = SpaceSettings {
            code: sp.name.clone(),
            elements: orbit,
            j2: sp.j2,
            eclipse: sp.eclipse,
            link,
            odda_m: r.ranged(
                &key("odda"),
                &sp.odda,
                Length,
                |v| (0.0..=1000.0).contains(&v),
                "must be from 0 to 1000 m",
            ),
            sefd_jy,
            calibrator_sefd_jy,
        };
        if orbit.perigee_height_m > orbit.apogee_height_m {
            r.fail(
                &key("perigee_height"),
                format!(
                    "{} is above the apogee height {}",
                    sp.perigee_height, sp.apogee_height
                ),
            );
        }
        space.push(s);
    }
    if g.stations.len() + raw.space.len() < 2 {
        r.fail(
            "ground.stations",
            "an interferometer needs at least two stations (ground plus space)",
        );
    }

    let troposphere = troposphere_section(&mut r, &raw.troposphere);
    let ionosphere = ionosphere_section(&mut r, &raw.ionosphere);
    let geometric = geometric_section(&mut r, &raw.geometric);
    let imaging = imaging_section(&mut r, &raw.imaging);

    if !r.errors.is_empty() {
        return Err(r.errors);
    }
    // The pair straddles the centre: the target half a separation behind the calibrator's
    // position angle, the calibrator half a separation ahead.
    let (t_ra, t_dec) = offset_position(
        centre_ra,
        centre_dec,
        separation_rad / 2.0,
        position_angle_rad + PI,
    );
    let (c_ra, c_dec) = offset_position(
        centre_ra,
        centre_dec,
        separation_rad / 2.0,
        position_angle_rad,
    );
    // The secondary calibrator, seen from the target.
    let (s_ra, s_dec) = offset_position(t_ra, t_dec, secondary_separation_rad, secondary_pa_rad);
    let bigradient = bg.enabled.then(|| BigradientSettings {
        secondary: SourceSettings {
            ra_rad: s_ra,
            dec_rad: s_dec,
            flux_jy: secondary_flux,
            offset_east_rad: 0.0,
            offset_north_rad: 0.0,
            model: correlator::SourceModel::point(secondary_flux),
        },
        separation_rad: secondary_separation_rad,
        every: schedule.secondary_every,
        solution_interval_s,
        min_snr: bg.min_snr,
        position_error_sigma_rad: secondary_position_sigma_rad,
    });
    Ok(Settings {
        bigradient,
        start_utc: o.start.clone(),
        duration_s,
        seed: o.seed,
        separation_rad,
        position_angle_rad,
        pair_centre_rad: (centre_ra, centre_dec),
        target: target_settings(t_ra, t_dec, target_flux, off_e, off_n, components),
        calibrator: SourceSettings {
            ra_rad: c_ra,
            dec_rad: c_dec,
            flux_jy: cal_flux,
            offset_east_rad: 0.0,
            offset_north_rad: 0.0,
            model: correlator::SourceModel::point(cal_flux),
        },
        sky_frequency_hz,
        bandwidth_hz,
        channels: f.channels as usize,
        eta: f.eta,
        calibrator_band: CalibratorBand {
            sky_frequency_hz: f
                .calibrator_sky_frequency
                .is_some()
                .then_some(cal_sky_frequency_hz),
            bandwidth_hz: f.calibrator_bandwidth.is_some().then_some(cal_bandwidth_hz),
            channels: f
                .calibrator_channels
                .map(|_| cal_channels.clamp(1, 65536) as usize),
            ground_sefd_zenith_jy: g
                .calibrator_sefd_zenith
                .is_some()
                .then_some(cal_ground_sefd),
            zenith_opacity: g.calibrator_zenith_opacity,
        },
        schedule,
        ground_stations: g.stations.clone(),
        elevation_limit_rad,
        ground_sefd_zenith_jy: ground_sefd,
        zenith_opacity: g.zenith_opacity,
        space,
        troposphere,
        ionosphere,
        geometric,
        thermal_noise: raw.noise.thermal,
        imaging,
    })
}

/// `[troposphere]`, resolved: the dynamic screen (with the bounds of the stations crate's
/// model) and the static zenith error, each bad value reported by its key.
fn troposphere_section(r: &mut Resolver, t: &RawTroposphere) -> TroposphereSettings {
    use Dimension::*;
    let positive = |v: f64| v > 0.0;
    // The bounds of the troposphere model itself (stations::troposphere).
    use stations::troposphere::{C_W_MAX, INNER_SCALE_CELLS};
    if !(t.c_w > 0.0 && t.c_w <= C_W_MAX) {
        r.fail(
            "troposphere.c_w",
            format!(
                "{}: must be more than 0 and at most {C_W_MAX} (to leave the dynamic troposphere out, set troposphere.enabled = false)",
                t.c_w
            ),
        );
    }
    let screen = TroposphereParams {
        c_w: t.c_w,
        scale_height_m: r.ranged(
            "troposphere.scale_height",
            &t.scale_height,
            Length,
            positive,
            "must be positive",
        ),
        screen_height_m: r.ranged(
            "troposphere.screen_height",
            &t.screen_height,
            Length,
            positive,
            "must be positive",
        ),
        wind_speed_m_s: r.ranged(
            "troposphere.wind_speed",
            &t.wind_speed,
            Speed,
            |v| (0.5..=200.0).contains(&v),
            "must be from 0.5 to 200 m/s (the frozen screen must move past the antenna)",
        ),
        wind_toward_azimuth_rad: r.quantity("troposphere.wind_toward", &t.wind_toward, Angle),
        inner_scale_m: r.ranged(
            "troposphere.inner_scale",
            &t.inner_scale,
            Length,
            positive,
            "must be positive",
        ),
        outer_scale_m: r.ranged(
            "troposphere.outer_scale",
            &t.outer_scale,
            Length,
            positive,
            "must be positive",
        ),
        grid_spacing_m: r.ranged(
            "troposphere.grid_spacing",
            &t.grid_spacing,
            Length,
            |v| (0.5..=64.0).contains(&v),
            "must be from 0.5 to 64 m",
        ),
    };
    let troposphere = TroposphereSettings {
        enabled: t.enabled,
        screen,
        static_zenith_error_m: r.ranged(
            "troposphere.static_zenith_error",
            &t.static_zenith_error,
            Length,
            |v| (0.0..=10.0).contains(&v),
            "must be from 0 to 10 m",
        ),
    };
    if troposphere.screen.grid_spacing_m.is_finite()
        && troposphere.screen.inner_scale_m.is_finite()
        && troposphere.screen.grid_spacing_m * INNER_SCALE_CELLS > troposphere.screen.inner_scale_m
        && !r.failed(&["troposphere.grid_spacing", "troposphere.inner_scale"])
    {
        r.fail(
            "troposphere.grid_spacing",
            format!(
                "\"{}\" is too coarse for the inner scale {}: must be at most 1/{INNER_SCALE_CELLS} of it",
                super::quantity::shown(&t.grid_spacing),
                super::quantity::shown(&t.inner_scale)
            ),
        );
    }
    if troposphere.screen.inner_scale_m >= troposphere.screen.outer_scale_m
        && !r.failed(&["troposphere.inner_scale", "troposphere.outer_scale"])
    {
        r.fail(
            "troposphere.inner_scale",
            format!(
                "the inner scale {} must be smaller than the outer scale {}",
                t.inner_scale, t.outer_scale
            ),
        );
    }
    troposphere
}

/// `[ionosphere]`, resolved: `None` when both its dynamic and static parts are off (every
/// key is checked either way).
fn ionosphere_section(
    r: &mut Resolver,
    io: &RawIonosphere,
) -> Option<stations::ionosphere::IonosphereParams> {
    use Dimension::*;
    use stations::troposphere::INNER_SCALE_CELLS;
    let positive = |v: f64| v > 0.0;
    let c_i = match io.c_i.trim() {
        "model" => None,
        text => match text.parse::<f64>() {
            Ok(v) if (0.0..=1e-2).contains(&v) => Some(v),
            _ => {
                r.fail(
                    "ionosphere.c_i",
                    format!("\"{text}\": give \"model\" or a number of TECU m^-5/6 from 0 to 1e-2"),
                );
                None
            }
        },
    };
    if !(0.0..=100.0).contains(&io.static_vtec_error_tecu) {
        r.fail(
            "ionosphere.static_vtec_error_tecu",
            format!("{}: must be from 0 to 100 TECU", io.static_vtec_error_tecu),
        );
    }
    let iono_params = stations::ionosphere::IonosphereParams {
        screen_height_m: r.ranged(
            "ionosphere.height",
            &io.height,
            Length,
            |v| (50e3..=2000e3).contains(&v),
            "must be from 50 to 2000 km",
        ),
        speed_m_s: r.ranged(
            "ionosphere.speed",
            &io.speed,
            Speed,
            |v| (1.0..=2000.0).contains(&v),
            "must be from 1 to 2000 m/s",
        ),
        tid_wavelength_m: r.ranged(
            "ionosphere.ms_tid_wavelength",
            &io.ms_tid_wavelength,
            Length,
            positive,
            "must be positive",
        ),
        grid_spacing_m: r.ranged(
            "ionosphere.grid_spacing",
            &io.grid_spacing,
            Length,
            |v| (50.0..=5000.0).contains(&v),
            "must be from 50 m to 5 km",
        ),
        inner_scale_m: r.ranged(
            "ionosphere.inner_scale",
            &io.inner_scale,
            Length,
            positive,
            "must be positive",
        ),
        static_vtec_sigma_tecu: io.static_vtec_error_tecu,
        static_height_m: r.ranged(
            "ionosphere.static_height",
            &io.static_height,
            Length,
            |v| (50e3..=2000e3).contains(&v),
            "must be from 50 to 2000 km",
        ),
        // With the dynamic part off, a zero C_i leaves only the static term.
        fixed_c_i_tecu: if io.enabled { c_i } else { Some(0.0) },
        ..stations::ionosphere::IonosphereParams::paper_default()
    };
    if iono_params.grid_spacing_m.is_finite()
        && iono_params.inner_scale_m.is_finite()
        && iono_params.grid_spacing_m * INNER_SCALE_CELLS > iono_params.inner_scale_m
        && !r.failed(&["ionosphere.grid_spacing", "ionosphere.inner_scale"])
    {
        r.fail(
            "ionosphere.grid_spacing",
            format!("must be at most 1/{INNER_SCALE_CELLS} of the inner scale"),
        );
    }
    (io.enabled || io.static_vtec_error_tecu > 0.0).then_some(iono_params)
}

/// `[geometric]`, resolved: the per-pass error sigmas of table 4-1.
fn geometric_section(
    r: &mut Resolver,
    ge: &RawGeometric,
) -> stations::geometric_errors::GeometricErrorConfig {
    use Dimension::*;
    let small = |v: f64| (0.0..1.0).contains(&v);
    let mas = |v: f64| (0.0..=1e3 * stations::geometric_errors::RAD_PER_MAS).contains(&v);
    stations::geometric_errors::GeometricErrorConfig {
        sigma_horizontal_m: r.ranged(
            "geometric.station_position_horizontal",
            &ge.station_position_horizontal,
            Length,
            small,
            "must be from 0 to 1 m",
        ),
        sigma_vertical_m: r.ranged(
            "geometric.station_position_vertical",
            &ge.station_position_vertical,
            Length,
            small,
            "must be from 0 to 1 m",
        ),
        sigma_celestial_pole_rad: r.ranged(
            "geometric.celestial_pole",
            &ge.celestial_pole,
            Angle,
            mas,
            "must be from 0 to 1000 mas",
        ),
        sigma_polar_motion_rad: r.ranged(
            "geometric.polar_motion",
            &ge.polar_motion,
            Angle,
            mas,
            "must be from 0 to 1000 mas",
        ),
        sigma_ut1_s: r.ranged(
            "geometric.ut1",
            &ge.ut1,
            Time,
            |v| (0.0..=1.0).contains(&v),
            "must be from 0 to 1 s",
        ),
        sigma_calibrator_rad: r.ranged(
            "geometric.calibrator_position",
            &ge.calibrator_position,
            Angle,
            mas,
            "must be from 0 to 1000 mas",
        ),
        odda_m: 0.0,
    }
}

/// `[imaging]`, resolved (section 4.2.1).
fn imaging_section(r: &mut Resolver, im: &RawImaging) -> ImagingSettings {
    use Dimension::*;
    let positive = |v: f64| v > 0.0;
    if !(im.pixels >= 16 && im.pixels <= 8192 && (im.pixels as u64).is_power_of_two()) {
        r.fail(
            "imaging.pixels",
            format!("{}: must be a power of two from 16 to 8192", im.pixels),
        );
    }
    let pixels_ok = !r.failed(&["imaging.pixels"]);
    if !(im.clean_box >= 1 && (im.clean_box <= im.pixels / 2 || !pixels_ok)) {
        r.fail(
            "imaging.clean_box",
            format!(
                "{}: must be from 1 to half the image ({} pixels)",
                im.clean_box,
                im.pixels / 2
            ),
        );
    }
    if !(im.loop_gain > 0.0 && im.loop_gain <= 1.0) {
        r.fail(
            "imaging.loop_gain",
            format!("{}: must be in (0, 1]", im.loop_gain),
        );
    }
    if !(0..=10_000_000).contains(&im.max_iterations) {
        r.fail(
            "imaging.max_iterations",
            format!("{}: must be 0 to 10000000", im.max_iterations),
        );
    }
    let uniform = match im.weighting.as_str() {
        "uniform" => true,
        "natural" => false,
        other => {
            r.fail(
                "imaging.weighting",
                format!("\"{other}\": must be \"uniform\" or \"natural\""),
            );
            true
        }
    };
    let space_baselines_only = match im.baselines.as_str() {
        "all" => false,
        "space" => true,
        other => {
            r.fail(
                "imaging.baselines",
                format!("\"{other}\": must be \"all\" or \"space\""),
            );
            false
        }
    };
    let pixel_size_rad = r.ranged(
        "imaging.pixel_size",
        &im.pixel_size,
        Angle,
        positive,
        "must be positive",
    );
    ImagingSettings {
        pixels: im.pixels as usize,
        pixel_size_rad,
        clean_box: im.clean_box as usize,
        loop_gain: im.loop_gain,
        max_iterations: im.max_iterations as usize,
        uniform,
        space_baselines_only,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_position_has_the_right_separation_and_angle() {
        // Haversine separation as the independent check.
        let (ra0, dec0) = (PI / 2.0, 59f64.to_radians());
        for pa in [0.0, 0.7, PI / 2.0, 2.5, -1.0] {
            let (ra, dec) = offset_position(ra0, dec0, 0.02, pa);
            let hav = ((dec - dec0) / 2.0).sin().powi(2)
                + dec.cos() * dec0.cos() * ((ra - ra0) / 2.0).sin().powi(2);
            let sep = 2.0 * hav.sqrt().asin();
            assert!((sep - 0.02).abs() < 1e-12, "pa {pa}: {sep}");
            let got_pa = ((ra - ra0).sin() * dec.cos())
                .atan2(dec0.cos() * dec.sin() - dec0.sin() * dec.cos() * (ra - ra0).cos());
            assert!(
                ((got_pa - pa + PI).rem_euclid(2.0 * PI) - PI).abs() < 1e-9,
                "pa {pa}: {got_pa}"
            );
        }
    }
}
