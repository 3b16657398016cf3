//! Source brightness models and their visibilities (eq 4-3's V).

use serde::{Deserialize, Serialize};

use recordings::Complex;

/// FWHM-to-Gaussian conversion: a Gaussian of FWHM theta has visibility
/// exp(-(pi theta q)^2 / (4 ln 2)) at a projected spatial frequency q (wavelengths).
const GAUSS_FACTOR: f64 =
    std::f64::consts::PI * std::f64::consts::PI / (4.0 * std::f64::consts::LN_2);

/// One component of a brightness distribution; offsets are from the phase centre,
/// `l` toward east and `m` toward north, radians.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Component {
    /// A point source.
    Point {
        /// Flux density, Jy.
        flux_jy: f64,
        /// East offset, rad.
        l_rad: f64,
        /// North offset, rad.
        m_rad: f64,
    },
    /// An elliptical Gaussian.
    Gaussian {
        /// Total flux density, Jy.
        flux_jy: f64,
        /// East offset, rad.
        l_rad: f64,
        /// North offset, rad.
        m_rad: f64,
        /// Full width at half maximum along the major axis, rad.
        major_fwhm_rad: f64,
        /// Full width at half maximum along the minor axis, rad.
        minor_fwhm_rad: f64,
        /// Position angle of the major axis, east of north, rad.
        position_angle_rad: f64,
    },
}

/// A source brightness distribution as a sum of components.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SourceModel {
    /// The components.
    pub components: Vec<Component>,
}

impl SourceModel {
    /// A single point source at the phase centre.
    pub fn point(flux_jy: f64) -> Self {
        SourceModel {
            components: vec![Component::Point {
                flux_jy,
                l_rad: 0.0,
                m_rad: 0.0,
            }],
        }
    }

    /// Total flux density, Jy.
    pub fn total_flux_jy(&self) -> f64 {
        self.components
            .iter()
            .map(|c| match c {
                Component::Point { flux_jy, .. } | Component::Gaussian { flux_jy, .. } => *flux_jy,
            })
            .sum()
    }

    /// The visibility V(u, v) = sum S exp(-2 pi i (u l + v m)) x (Gaussian taper), with (u, v)
    /// in wavelengths (the two-dimensional Fourier transform of section 4.1.3).
    pub fn visibility(&self, u_lambda: f64, v_lambda: f64) -> Complex {
        let mut sum = Complex::new(0.0, 0.0);
        for c in &self.components {
            match *c {
                Component::Point {
                    flux_jy,
                    l_rad,
                    m_rad,
                } => {
                    // At the phase centre the phase is zero for every finite (u, v): the
                    // same value as the general expression, without the sine and cosine.
                    if l_rad == 0.0 && m_rad == 0.0 && u_lambda.is_finite() && v_lambda.is_finite()
                    {
                        sum += Complex::new(flux_jy, 0.0);
                        continue;
                    }
                    sum += Complex::from_polar(
                        flux_jy,
                        -std::f64::consts::TAU * (u_lambda * l_rad + v_lambda * m_rad),
                    );
                }
                Component::Gaussian {
                    flux_jy,
                    l_rad,
                    m_rad,
                    major_fwhm_rad,
                    minor_fwhm_rad,
                    position_angle_rad,
                } => {
                    // Rotate (u, v) into the ellipse frame: the major axis at PA east of north.
                    let (s, c) = position_angle_rad.sin_cos();
                    let q_major = u_lambda * s + v_lambda * c;
                    let q_minor = u_lambda * c - v_lambda * s;
                    let taper = (-GAUSS_FACTOR
                        * ((major_fwhm_rad * q_major).powi(2)
                            + (minor_fwhm_rad * q_minor).powi(2)))
                    .exp();
                    sum += Complex::from_polar(
                        flux_jy * taper,
                        -std::f64::consts::TAU * (u_lambda * l_rad + v_lambda * m_rad),
                    );
                }
            }
        }
        sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Direct numerical Fourier sum of a sampled Gaussian brightness (independent of the
    /// closed form): V = sum I(l, m) exp(-2 pi i (u l + v m)) dl dm.
    fn numerical_gaussian_vis(major: f64, minor: f64, pa: f64, u: f64, v: f64) -> Complex {
        let n = 201;
        let half = 3.0 * major;
        let d = 2.0 * half / (n - 1) as f64;
        let sig_maj = major / (8.0 * std::f64::consts::LN_2).sqrt();
        let sig_min = minor / (8.0 * std::f64::consts::LN_2).sqrt();
        let (s, c) = pa.sin_cos();
        let mut sum = Complex::new(0.0, 0.0);
        let mut norm = 0.0;
        for a in 0..n {
            for b in 0..n {
                let l = -half + a as f64 * d;
                let m = -half + b as f64 * d;
                let x_maj = l * s + m * c;
                let x_min = l * c - m * s;
                let i = (-0.5 * ((x_maj / sig_maj).powi(2) + (x_min / sig_min).powi(2))).exp();
                norm += i;
                sum += Complex::from_polar(i, -std::f64::consts::TAU * (u * l + v * m));
            }
        }
        sum / norm
    }

    #[test]
    fn gaussian_matches_a_direct_fourier_sum() {
        let uas = std::f64::consts::PI / 180.0 / 3600.0 / 1e6;
        let (maj, min, pa) = (100.0 * uas, 40.0 * uas, 0.5);
        let model = SourceModel {
            components: vec![Component::Gaussian {
                flux_jy: 1.0,
                l_rad: 0.0,
                m_rad: 0.0,
                major_fwhm_rad: maj,
                minor_fwhm_rad: min,
                position_angle_rad: pa,
            }],
        };
        for (u, v) in [(1e9, 0.0), (0.0, 2e9), (1.5e9, -1e9)] {
            let exact = model.visibility(u, v);
            let numeric = numerical_gaussian_vis(maj, min, pa, u, v);
            assert!(
                (exact - numeric).norm() < 1e-4,
                "u={u} v={v}: {exact} vs {numeric}"
            );
        }
    }

    #[test]
    fn point_source_phase_follows_the_offset() {
        let model = SourceModel {
            components: vec![Component::Point {
                flux_jy: 2.0,
                l_rad: 1e-9,
                m_rad: 0.0,
            }],
        };
        // A quarter turn at u = 1 / (4 l).
        let v = model.visibility(0.25e9, 0.0);
        assert!((v.norm() - 2.0).abs() < 1e-12);
        assert!((v.arg() + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((model.total_flux_jy() - 2.0).abs() < 1e-15);
    }

    #[test]
    fn a_point_at_the_phase_centre_is_the_general_expression_bit_for_bit() {
        let model = SourceModel {
            components: vec![Component::Point {
                flux_jy: 0.3,
                l_rad: 0.0,
                m_rad: 0.0,
            }],
        };
        for (u, v) in [(0.0, 0.0), (-3.7e9, 1.2e8), (5.5e7, -2.0e9), (-1.0, -0.0)] {
            let general: Complex = Complex::new(0.0, 0.0)
                + Complex::from_polar(0.3, -std::f64::consts::TAU * (u * 0.0 + v * 0.0));
            let got = model.visibility(u, v);
            assert_eq!(got.re.to_bits(), general.re.to_bits());
            assert_eq!(got.im.to_bits(), general.im.to_bits());
        }
    }
}
