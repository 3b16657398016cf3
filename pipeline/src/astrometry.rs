//! Where phase referencing puts the target when the calibrator's a priori position is wrong,
//! and so from where its astrometric offset is measured: the coordinate rotation with which
//! the paper corrected the phase-tracking centre (section 4.2.1, AIPS UVFIX), with axis
//! e = [(s_c + s_t) x (s_c - s'_c)] / |...| and angle
//! Psi = 2 arcsin(|s_c - s'_c| / (2 sqrt(1 - (s_c . e)^2))): the rotation that takes the
//! calibrator's true direction s_c to its a priori one s'_c carries the target's true
//! direction s_t to where its phase-referenced image appears.

use recordings::geometry::{source_unit_vector, uvw};

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn scale(a: [f64; 3], k: f64) -> [f64; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}

/// Rodrigues' rotation of `v` about the unit axis `e` by `angle`.
fn rotate(v: [f64; 3], e: [f64; 3], angle: f64) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    add(
        add(scale(v, c), scale(cross(e, v), s)),
        scale(e, dot(e, v) * (1.0 - c)),
    )
}

/// [`target_image_shift_rad`] for a calibrator whose a priori position is off by
/// `error_rad` (east, north on the sky, rad) from its true one.
pub fn image_shift_for_error_rad(
    target: (f64, f64),
    calibrator: (f64, f64),
    error_rad: (f64, f64),
) -> (f64, f64) {
    let apriori = stations::geometric_errors::CalibratorPositionError {
        east_rad: error_rad.0,
        north_rad: error_rad.1,
    }
    .apriori_ra_dec(calibrator.0, calibrator.1);
    target_image_shift_rad(target, calibrator, apriori)
}

/// The (east, north) offset, rad, of the target's phase-referenced image from its true
/// position (target and calibrator true positions and the calibrator's a priori one, rad).
pub fn target_image_shift_rad(
    target: (f64, f64),
    calibrator: (f64, f64),
    calibrator_apriori: (f64, f64),
) -> (f64, f64) {
    let st = source_unit_vector(target.0, target.1);
    let sc = source_unit_vector(calibrator.0, calibrator.1);
    let scp = source_unit_vector(calibrator_apriori.0, calibrator_apriori.1);
    let d = sub(sc, scp);
    let axis = cross(add(sc, st), d);
    let norm = dot(axis, axis).sqrt();
    if norm == 0.0 {
        return (0.0, 0.0);
    }
    let e = scale(axis, 1.0 / norm);
    let psi = 2.0 * (dot(d, d).sqrt() / (2.0 * (1.0 - dot(sc, e).powi(2)).sqrt())).asin();
    // The sense of rotation that takes s_c to s'_c.
    let forward = sub(rotate(sc, e, psi), scp);
    let backward = sub(rotate(sc, e, -psi), scp);
    let angle = if dot(forward, forward) <= dot(backward, backward) {
        psi
    } else {
        -psi
    };
    let moved = rotate(st, e, angle);
    let off = uvw(sub(moved, st), target.0, target.1);
    (off[0], off[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn with_the_target_at_the_calibrator_the_shift_is_the_calibrator_error() {
        let mas = std::f64::consts::PI / 180.0 / 3.6e6;
        let (ra, dec): (f64, f64) = (1.5, 1.0);
        let apriori = (ra + 0.3 * mas / dec.cos(), dec - 0.2 * mas);
        let (e, n) = target_image_shift_rad((ra, dec + 1e-9), (ra, dec), apriori);
        assert!(
            (e - 0.3 * mas).abs() < 1e-3 * mas && (n + 0.2 * mas).abs() < 1e-3 * mas,
            "{e} {n}"
        );
    }
}
