//! `[sources]`: the target-calibrator pair (its centre, separation and position angle), their
//! flux densities, and the target's structure.

use std::f64::consts::PI;

use correlator::Component;
use pipeline::settings::SourceSettings;

use super::Resolver;
use crate::config::quantity::{Dimension, parse_dec, parse_ra};
use crate::config::raw::{RawComponent, RawSources};

/// `[sources]`, resolved: the pair placed on the sky.
pub(super) struct Sources {
    /// (RA, Dec) of the centre of the pair, rad.
    pub pair_centre_rad: (f64, f64),
    /// Target-calibrator separation, rad.
    pub separation_rad: f64,
    /// Position angle of the calibrator from the target, rad.
    pub position_angle_rad: f64,
    /// The target (its phase centre, and its model: the listed components or one point).
    pub target: SourceSettings,
    /// The calibrator, a point at its phase centre.
    pub calibrator: SourceSettings,
}

/// Resolve `[sources]`. The pair straddles the centre: the target half a separation behind
/// the calibrator's position angle, the calibrator half a separation ahead.
pub(super) fn resolve(r: &mut Resolver, s: &RawSources) -> Sources {
    use Dimension::*;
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
    let components = target_components(r, &s.target_components);

    let half = separation_rad / 2.0;
    let (t_ra, t_dec) = offset_position(centre_ra, centre_dec, half, position_angle_rad + PI);
    let (c_ra, c_dec) = offset_position(centre_ra, centre_dec, half, position_angle_rad);
    Sources {
        pair_centre_rad: (centre_ra, centre_dec),
        separation_rad,
        position_angle_rad,
        target: target_settings(t_ra, t_dec, target_flux, off_e, off_n, components),
        calibrator: point_source(c_ra, c_dec, cal_flux),
    }
}

/// A point source of `flux_jy` at its phase centre (`ra_rad`, `dec_rad`).
pub(super) fn point_source(ra_rad: f64, dec_rad: f64, flux_jy: f64) -> SourceSettings {
    SourceSettings {
        ra_rad,
        dec_rad,
        flux_jy,
        offset_east_rad: 0.0,
        offset_north_rad: 0.0,
        model: correlator::SourceModel::point(flux_jy),
    }
}

/// The components of a structured target (`sources.target_components`).
fn target_components(r: &mut Resolver, raw: &[RawComponent]) -> Vec<Component> {
    let mut out = Vec::new();
    for (k, c) in raw.iter().enumerate() {
        let key = |name: &str| format!("sources.target_components[{k}].{name}");
        let flux_jy = r.ranged(
            &key("flux"),
            &c.flux,
            Dimension::FluxDensity,
            |v| v > 0.0,
            "must be positive",
        );
        let l_rad = offset(r, &key("east"), &c.east);
        let m_rad = offset(r, &key("north"), &c.north);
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
                    flux_jy,
                    l_rad,
                    m_rad,
                });
            }
            "gaussian" => {
                let (major, minor, pa) = gaussian_shape(r, c, &key);
                out.push(Component::Gaussian {
                    flux_jy,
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

/// An optional angle of a component (its offset east or north, its position angle): 0 when
/// not given.
fn offset(r: &mut Resolver, key: &str, text: &Option<String>) -> f64 {
    match text {
        Some(text) => r.quantity(key, text, Dimension::Angle),
        None => 0.0,
    }
}

/// (major FWHM, minor FWHM, position angle), rad, of a gaussian component: both sizes
/// given and positive, the minor not larger than the major.
fn gaussian_shape(
    r: &mut Resolver,
    c: &RawComponent,
    key: &dyn Fn(&str) -> String,
) -> (f64, f64, f64) {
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
    let pa = offset(r, &key("position_angle"), &c.position_angle);
    (major, minor, pa)
}

/// The target: the listed components, or else one point of `flux` at the offset.
fn target_settings(
    ra_rad: f64,
    dec_rad: f64,
    flux: f64,
    east: f64,
    north: f64,
    components: Vec<Component>,
) -> SourceSettings {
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
    // The target's position is its brightest component's.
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
pub(super) fn offset_position(ra0: f64, dec0: f64, rho: f64, pa: f64) -> (f64, f64) {
    let sin_dec = dec0.sin() * rho.cos() + dec0.cos() * rho.sin() * pa.cos();
    let dec = sin_dec.clamp(-1.0, 1.0).asin();
    let ra = ra0 + (pa.sin() * rho.sin() * dec0.cos()).atan2(rho.cos() - dec0.sin() * sin_dec);
    (ra.rem_euclid(2.0 * PI), dec)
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
