//! What a run produces: the image and its metrics, the phase statistics before and after
//! referencing, the series and coverage kept for plots, and each station's usage. The taps
//! ([`crate::stages`]) fill them in; the binary prints, plots and writes them.

use std::collections::BTreeMap;

use imager::ImageProducts;
use recordings::{RunHeader, SourceRole};

/// Running sums of the target fringe phase about the model phase for one baseline.
#[derive(Clone, Debug, Default)]
pub struct PhaseStats {
    /// Number of 1-s target fringes.
    pub n: u64,
    /// Sum of squared wrapped phase residuals, rad^2.
    pub sum_sq: f64,
}

impl PhaseStats {
    pub(crate) fn add(&mut self, phase: f64) {
        self.n += 1;
        self.sum_sq += phase * phase;
    }

    /// RMS phase, rad (NaN with no data).
    pub fn rms_rad(&self) -> f64 {
        if self.n == 0 {
            f64::NAN
        } else {
            (self.sum_sq / self.n as f64).sqrt()
        }
    }
}

/// The four phase statistics of one baseline's target fringes.
#[derive(Clone, Debug, Default)]
pub struct BaselinePhases {
    /// Fringe phase (with thermal noise) before phase referencing.
    pub fringe_before: PhaseStats,
    /// Fringe phase after phase referencing.
    pub fringe_after: PhaseStats,
    /// Noise-free error phase -2 pi nu_0 (tau_i - tau_j) before phase referencing.
    pub error_before: PhaseStats,
    /// The same minus Phi_cal (which carries the calibrator's noise): the propagation residual.
    pub error_after: PhaseStats,
}

/// One second of a baseline's phase time series.
#[derive(Clone, Copy, Debug)]
pub struct SeriesPoint {
    /// Seconds since the start.
    pub t_s: u32,
    /// Fringe phase (thermal noise included) about the model phase, rad.
    pub fringe_rad: f64,
    /// Noise-free error phase (after phase referencing: minus Phi_cal), rad.
    pub error_rad: f64,
}

/// Time series of one baseline for the figure 4-6 style plot.
#[derive(Clone, Debug, Default)]
pub struct BaselineSeries {
    /// The target before phase referencing.
    pub target_before: Vec<SeriesPoint>,
    /// The calibrator.
    pub calibrator: Vec<SeriesPoint>,
    /// The target after phase referencing.
    pub target_after: Vec<SeriesPoint>,
}

/// One (u, v) sample of the coverage plot (figure 4-8).
#[derive(Clone, Copy, Debug)]
pub struct UvPoint {
    /// Which source.
    pub source: SourceRole,
    /// u, m.
    pub u_m: f64,
    /// v, m.
    pub v_m: f64,
    /// Whether the baseline has an orbiting antenna.
    pub space: bool,
}

/// How a station's on-source seconds were used.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct StationUsage {
    /// Seconds on the target or the calibrator (not slewing, not on a fringe finder).
    pub on_source_s: u64,
    /// Of those, seconds with no flag.
    pub usable_s: u64,
    /// Seconds flagged, by reason (a second may have several).
    pub flagged_s: BTreeMap<&'static str, u64>,
}

/// One point of an orbiting antenna's track for the figure 4-5 plot.
#[derive(Clone, Copy, Debug)]
pub struct OrbitPoint {
    /// Station index.
    pub station: u16,
    /// Seconds since the start.
    pub t_s: u32,
    /// Geocentric position projected on the (u, v) plane of the pair's centre, m.
    pub u_m: f64,
    /// As `u_m`, the v component.
    pub v_m: f64,
    /// The satellite is in Earth eclipse.
    pub eclipse: bool,
}

impl StationUsage {
    pub(crate) fn count(&mut self, sample: &recordings::StationSample) {
        let recordings::Pointing::OnSource(_) = sample.pointing else {
            return;
        };
        self.on_source_s += 1;
        let flags = sample.data_flags();
        if flags.is_good() {
            self.usable_s += 1;
        }
        for reason in flags.reasons() {
            *self.flagged_s.entry(reason).or_default() += 1;
        }
    }
}

/// The visibilities a run kept for the exchange files (`--export`): about 56 bytes per 1-s
/// fringe and channel (some 170 MB for the 15-h standard observation), kept only on demand.
#[derive(Clone, Debug, Default)]
pub struct KeptVisibilities {
    /// The target's correlator fringes, before phase referencing.
    pub target_uncalibrated: exchange::VisibilitySet,
    /// The calibrator's correlator fringes.
    pub calibrator: exchange::VisibilitySet,
    /// The target after phase referencing (flagged where no calibrator scans bracket it).
    pub target_phase_referenced: exchange::VisibilitySet,
}

/// Everything a run produces.
pub struct RunResult {
    /// The run header (also written to summary.json).
    pub header: RunHeader,
    /// Target phase statistics per baseline.
    pub phases: BTreeMap<[u16; 2], BaselinePhases>,
    /// Series of every baseline with an orbiting antenna.
    pub space_series: BTreeMap<[u16; 2], BaselineSeries>,
    /// (u, v) coverage of both sources, one sample per baseline every 30 s.
    pub uv_coverage: Vec<UvPoint>,
    /// Per station: on-source seconds and why some were flagged.
    pub usage: Vec<StationUsage>,
    /// Tracks of the orbiting antennas, one point every 30 s.
    pub orbit_tracks: Vec<OrbitPoint>,
    /// The image: phase-referenced, and in bigradient runs corrected by the secondary
    /// calibrator as well.
    pub image: ImageProducts,
    /// Bigradient runs: the same target fringes phase-referenced to the calibrator alone
    /// (ordinary phase referencing on the same sky and atmosphere), imaged the same way.
    pub primary_only: Option<ReferenceImage>,
    /// The calibrator's a priori position error (east, north), rad.
    pub calibrator_error_rad: (f64, f64),
    /// Where phase referencing moves the target's image because of it (east, north), rad:
    /// the paper's corrected phase-tracking centre (section 4.2.1).
    pub expected_shift_rad: (f64, f64),
    /// Number of target fringes flagged for want of calibrator scans.
    pub uncalibrated: u64,
    /// Wall-clock seconds of each phase.
    pub timing: BTreeMap<&'static str, f64>,
    /// Every visibility, when the run was asked to keep them (for `--export`).
    pub visibilities: Option<KeptVisibilities>,
}

/// The target imaged with ordinary phase referencing in a bigradient run.
pub struct ReferenceImage {
    /// The image.
    pub image: ImageProducts,
    /// Where the calibrator's a priori position error moves the target's image, rad.
    pub expected_shift_rad: (f64, f64),
    /// Usable phase-referenced target fringes (imaged on the baselines asked for or not).
    pub fringes: u64,
    /// Those a secondary-calibrator solution corrected; the others had no accepted
    /// solution within reach and are as in ordinary referencing.
    pub corrected_fringes: u64,
}
