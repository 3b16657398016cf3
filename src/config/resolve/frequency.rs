//! `[frequency]`: the target's band and, in multi-frequency phase referencing (section 5.1),
//! the calibrator's.

use super::Resolver;
use crate::config::quantity::Dimension;
use crate::config::raw::RawFrequency;

/// The sky frequencies the simulation takes, Hz (the message of both frequency keys).
const SKY_FREQUENCIES_HZ: std::ops::RangeInclusive<f64> = 1e8..=1e12;

/// The channel counts the simulation takes.
const CHANNELS: std::ops::RangeInclusive<i64> = 1..=65536;

/// `[frequency]`, resolved.
pub(super) struct Frequency {
    /// Band-edge sky frequency nu_0 of the target, Hz.
    pub sky_frequency_hz: f64,
    /// IF bandwidth, Hz.
    pub bandwidth_hz: f64,
    /// Number of channels M.
    pub channels: usize,
    /// Coherence factor eta.
    pub eta: f64,
    /// The calibrator's band-edge sky frequency, Hz, if `frequency.calibrator_sky_frequency`
    /// is given (else the target's).
    pub calibrator_sky_frequency_hz: Option<f64>,
    /// The calibrator's bandwidth, Hz, if `frequency.calibrator_bandwidth` is given.
    pub calibrator_bandwidth_hz: Option<f64>,
    /// The calibrator's channels, if `frequency.calibrator_channels` is given.
    pub calibrator_channels: Option<usize>,
    /// The calibrator is observed at another frequency than the target: the SEFDs there
    /// are required (`[ground]`, `[[space]]`) and bigradient referencing is refused. A
    /// calibrator frequency that could not be read is reported by its key and makes no such
    /// demands.
    pub multi_frequency: bool,
}

/// Resolve `[frequency]`. Every calibrator key defaults to the target's value.
pub(super) fn resolve(r: &mut Resolver, f: &RawFrequency) -> Frequency {
    use Dimension::Frequency as Hz;
    let positive = |v: f64| v > 0.0;
    let sky_frequency_hz = r.ranged(
        "frequency.sky_frequency",
        &f.sky_frequency,
        Hz,
        |v| SKY_FREQUENCIES_HZ.contains(&v),
        "must be between 100 MHz and 1000 GHz",
    );
    let bandwidth_hz = r.ranged(
        "frequency.bandwidth",
        &f.bandwidth,
        Hz,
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
    if !CHANNELS.contains(&f.channels) {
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
    let (cal_sky_frequency_hz, cal_bandwidth_hz, cal_channels) =
        calibrator_band(r, f, sky_frequency_hz, bandwidth_hz);
    Frequency {
        sky_frequency_hz,
        bandwidth_hz,
        channels: f.channels as usize,
        eta: f.eta,
        calibrator_sky_frequency_hz: f
            .calibrator_sky_frequency
            .is_some()
            .then_some(cal_sky_frequency_hz),
        calibrator_bandwidth_hz: f.calibrator_bandwidth.is_some().then_some(cal_bandwidth_hz),
        calibrator_channels: f
            .calibrator_channels
            .map(|_| cal_channels.clamp(*CHANNELS.start(), *CHANNELS.end()) as usize),
        multi_frequency: f.calibrator_sky_frequency.is_some()
            && cal_sky_frequency_hz.is_finite()
            && sky_frequency_hz.is_finite()
            && cal_sky_frequency_hz != sky_frequency_hz,
    }
}

/// The calibrator's band (multi-frequency phase referencing, section 5.1): (sky frequency
/// Hz, bandwidth Hz, channels), each the target's unless its key is given. Only a band the
/// user set is checked here: the target's own values are checked by their keys.
fn calibrator_band(
    r: &mut Resolver,
    f: &RawFrequency,
    sky_frequency_hz: f64,
    bandwidth_hz: f64,
) -> (f64, f64, i64) {
    use Dimension::Frequency as Hz;
    let cal_sky_frequency_hz = match &f.calibrator_sky_frequency {
        Some(text) => r.ranged(
            "frequency.calibrator_sky_frequency",
            text,
            Hz,
            |v| SKY_FREQUENCIES_HZ.contains(&v),
            "must be between 100 MHz and 1000 GHz",
        ),
        None => sky_frequency_hz,
    };
    let cal_bandwidth_hz = match &f.calibrator_bandwidth {
        Some(text) => r.ranged(
            "frequency.calibrator_bandwidth",
            text,
            Hz,
            |v| v > 0.0,
            "must be positive",
        ),
        None => bandwidth_hz,
    };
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
    if f.calibrator_channels.is_some() && !CHANNELS.contains(&cal_channels) {
        r.fail(
            "frequency.calibrator_channels",
            format!("{cal_channels} channels: must be 1 to 65536"),
        );
    }
    (cal_sky_frequency_hz, cal_bandwidth_hz, cal_channels)
}
