//! Parameters of the tropospheric screen (eqs 3-2..3-5, section 4.1.1) and their errors.

use thiserror::Error;

/// Speed of light in vacuum (m/s), dividing path into delay (eq 3-5): the stream contract's.
pub use recordings::SPEED_OF_LIGHT_M_S;

/// Errors of the tropospheric model, carrying the offending numbers.
/// Largest modified structure coefficient `C_w` the model takes (section 4.1.1: 1 is a good
/// site, 4 a poor one; 100 is far beyond any site). `C_w` must also be above 0: switch the
/// dynamic troposphere off instead of making it zero.
pub const C_W_MAX: f64 = 100.0;

/// Fewest grid cells per inner scale: the grid spacing is at most `L1 / INNER_SCALE_CELLS`,
/// so that the screen resolves the structure function's bend at `L1` (eqs 3-2..3-4).
pub const INNER_SCALE_CELLS: f64 = 16.0;

#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TroposphereError {
    /// A parameter that must be finite and positive is not.
    #[error("troposphere parameter {name} = {value} must be finite and > 0")]
    NotPositive {
        /// Parameter name.
        name: &'static str,
        /// Value given.
        value: f64,
    },
    /// A parameter that must be finite and non-negative is not.
    #[error("troposphere parameter {name} = {value} must be finite and >= 0")]
    Negative {
        /// Parameter name.
        name: &'static str,
        /// Value given.
        value: f64,
    },
    /// Inner scale above outer scale (eqs 3-2..3-4 need L1 <= L2; `L1 == L2` is the
    /// ionosphere's "no transition region": `C^2 rho^5/3` up to L1, saturated beyond).
    #[error("inner scale L1 = {inner_m} m must not exceed outer scale L2 = {outer_m} m")]
    ScalesOrder {
        /// Inner scale L1 (m).
        inner_m: f64,
        /// Outer scale L2 (m).
        outer_m: f64,
    },
    /// The grid spacing is too coarse for the inner scale (need dx <= L1 / [`INNER_SCALE_CELLS`]).
    #[error("grid spacing {grid_m} m is too coarse for inner scale {inner_m} m (need <= L1/16)")]
    GridTooCoarse {
        /// Grid spacing (m).
        grid_m: f64,
        /// Inner scale (m).
        inner_m: f64,
    },
    /// A structure coefficient above [`C_W_MAX`].
    #[error("C_w = {c_w} is above the largest the model takes, {C_W_MAX}")]
    TooStrong {
        /// The coefficient given.
        c_w: f64,
    },
    /// A planned line of sight is invalid (zenith angle outside [0, 90) deg or non-finite).
    #[error(
        "planned line of sight {index} at t = {t_s} s: zenith angle {zenith_rad} rad outside [0, pi/2) or non-finite input"
    )]
    BadLineOfSight {
        /// Index in the plan.
        index: usize,
        /// Time (s).
        t_s: f64,
        /// Zenith angle (rad).
        zenith_rad: f64,
    },
    /// The plan is empty.
    #[error("the pierce plan is empty")]
    EmptyPlan,
    /// The planned region is too large to grid (cells requested).
    #[error(
        "planned screen needs {cells} grid cells (limit {limit}); coarsen grid_spacing_m or split the plan"
    )]
    TooLarge {
        /// Cells needed.
        cells: u64,
        /// Limit.
        limit: u64,
    },
}

/// Parameters of one station's tropospheric screen (eqs 3-2..3-5, section 4.1.1).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TroposphereParams {
    /// Modified structure coefficient `C_w` (eq 3-7): `C_n = C_w 1e-7 m^-1/3`; 1, 2, 4 =
    /// good, typical, poor.
    pub c_w: f64,
    /// Water-vapour scale height `H_s` (m), eq 3-5.
    pub scale_height_m: f64,
    /// Screen height `H_w` (m), eq 3-5.
    pub screen_height_m: f64,
    /// Inner scale `L1` (m), eqs 3-2..3-3.
    pub inner_scale_m: f64,
    /// Outer scale `L2` (m), eqs 3-3..3-4.
    pub outer_scale_m: f64,
    /// Wind speed `v_w` (m/s) of the frozen screen, eq 3-5.
    pub wind_speed_m_s: f64,
    /// Azimuth (rad, from north through east) toward which the screen moves; a west wind
    /// (the paper's) blows toward the east, pi/2.
    pub wind_toward_azimuth_rad: f64,
    /// Grid spacing `dx` (m) of the high-band FFT patches (the paper uses 1 m; D is right for
    /// separations >= 4 dx).
    pub grid_spacing_m: f64,
}

impl TroposphereParams {
    /// The paper's screen (section 4.1.1): `H_s = H_w = 1 km`, `L1 = 1024 m`, `L2 = 8192 m`,
    /// 10 m/s west wind (toward the east), 8-m grid, with the given `C_w` (eq 3-7).
    pub fn paper_default(c_w: f64) -> Self {
        Self {
            c_w,
            scale_height_m: 1000.0,
            screen_height_m: 1000.0,
            inner_scale_m: 1024.0,
            outer_scale_m: 8192.0,
            wind_speed_m_s: 10.0,
            wind_toward_azimuth_rad: std::f64::consts::FRAC_PI_2,
            grid_spacing_m: 8.0,
        }
    }

    /// Check every field (finite, signs, `L1 <= L2`, `dx <= L1/16`). `L1 == L2` means no
    /// transition region (eq 3-3 empty): `C^2 rho^5/3` up to L1 and saturated beyond, as the
    /// ionospheric screen of section 4.1.1 needs.
    pub fn validate(&self) -> Result<(), TroposphereError> {
        let positive = [
            ("c_w", self.c_w),
            ("scale_height_m", self.scale_height_m),
            ("screen_height_m", self.screen_height_m),
            ("inner_scale_m", self.inner_scale_m),
            ("outer_scale_m", self.outer_scale_m),
            ("grid_spacing_m", self.grid_spacing_m),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(TroposphereError::NotPositive { name, value });
            }
        }
        if self.c_w > C_W_MAX {
            return Err(TroposphereError::TooStrong { c_w: self.c_w });
        }
        if !(self.wind_speed_m_s.is_finite() && self.wind_speed_m_s >= 0.0) {
            return Err(TroposphereError::Negative {
                name: "wind_speed_m_s",
                value: self.wind_speed_m_s,
            });
        }
        if !self.wind_toward_azimuth_rad.is_finite() {
            return Err(TroposphereError::NotPositive {
                name: "wind_toward_azimuth_rad (finite)",
                value: self.wind_toward_azimuth_rad,
            });
        }
        if self.inner_scale_m > self.outer_scale_m {
            return Err(TroposphereError::ScalesOrder {
                inner_m: self.inner_scale_m,
                outer_m: self.outer_scale_m,
            });
        }
        if self.grid_spacing_m > self.inner_scale_m / INNER_SCALE_CELLS {
            return Err(TroposphereError::GridTooCoarse {
                grid_m: self.grid_spacing_m,
                inner_m: self.inner_scale_m,
            });
        }
        Ok(())
    }

    /// `C_n` (m^-1/3) = `C_w 1e-7` (eqs 3-5, 3-7).
    pub fn c_n(&self) -> f64 {
        self.c_w * 1e-7
    }

    /// Structure coefficient `C^2 = C_n^2 1.4 H_s` (m^1/3 of path^2 per m^5/3), eq 3-5.
    pub fn c2(&self) -> f64 {
        self.c_n().powi(2) * 1.4 * self.scale_height_m
    }

    /// Structure function of the zenith excess path (m^2) at separation `rho_m`, eqs 3-2..3-4.
    pub fn structure_function_m2(&self, rho_m: f64) -> f64 {
        self.c2() * super::spectrum::paper_d_unit(rho_m, self.inner_scale_m, self.outer_scale_m)
    }

    /// Horizontal pierce offset (east, north) in metres of a line of sight at azimuth `A` and
    /// zenith angle `Z`: `H_w tan Z (sin A, cos A)` (section 4.1.1).
    pub fn pierce_offset_m(&self, azimuth_rad: f64, zenith_rad: f64) -> (f64, f64) {
        let r = self.screen_height_m * zenith_rad.tan();
        (r * azimuth_rad.sin(), r * azimuth_rad.cos())
    }
}
