//! The whole pipeline on an error-free sky: with no troposphere, no static error and no
//! noise, phase referencing must leave the target exactly as the model says, so the image
//! must hold the model flux at the model position (the imager's own tests check the imager
//! against a direct Fourier sum; this checks every stage together).

use aris::config::{Sources, load};

const UAS: f64 = std::f64::consts::PI / 180.0 / 3600.0 / 1e6;

fn error_free() -> aris::config::Settings {
    let (mut s, _) = load(&Sources::default()).expect("the default configuration is valid");
    s.duration_s = 6 * 3600;
    s.troposphere.enabled = false;
    s.troposphere.static_zenith_error_m = 0.0;
    s.without_geometric_errors();
    s.ionosphere = None;
    s.thermal_noise = false;
    s
}

#[test]
fn an_error_free_point_source_is_imaged_at_full_coherence_in_place() {
    let s = error_free();
    let r = aris::threads::run(&s, "", false).expect("the pipeline runs");
    let coherence = r.image.coherence(s.target.flux_jy);
    let offset_px = r.image.offset_from(0.0, 0.0) / s.imaging.pixel_size_rad;
    assert!(coherence > 0.99, "coherence {coherence}");
    assert!(offset_px < 0.1, "offset {offset_px} pixels");
    // Every calibrated phase is exactly the model's: Phi_cal removes nothing because nothing
    // was added.
    for (b, p) in &r.phases {
        assert!(
            p.fringe_after.rms_rad() < 1e-9,
            "baseline {b:?}: {}",
            p.fringe_after.rms_rad()
        );
    }
}

#[test]
fn a_target_off_the_phase_centre_is_found_where_it_is() {
    let mut s = error_free();
    s.target.offset_east_rad = 21.3 * UAS;
    s.target.offset_north_rad = -13.9 * UAS;
    s.target.model = correlator::SourceModel {
        components: vec![correlator::Component::Point {
            flux_jy: s.target.flux_jy,
            l_rad: s.target.offset_east_rad,
            m_rad: s.target.offset_north_rad,
        }],
    };
    let r = aris::threads::run(&s, "", false).expect("the pipeline runs");
    let off_px = r
        .image
        .offset_from(s.target.offset_east_rad, s.target.offset_north_rad)
        / s.imaging.pixel_size_rad;
    assert!(off_px < 0.1, "found {off_px} pixels from where it is");
    // Off a pixel centre, Hogbom CLEAN spreads the flux over neighbouring pixels and the
    // restored peak reads low by up to ~1 % with this (u, v) coverage (the imager's own tests
    // see 0.3 % with denser tracks); the position is what this test is about.
    let coherence = r.image.coherence(s.target.flux_jy);
    assert!(coherence > 0.98, "coherence {coherence}");
    // And it is not at the centre: a 6.6-pixel shift.
    assert!(r.image.offset_from(0.0, 0.0) / s.imaging.pixel_size_rad > 6.0);
}

#[test]
fn a_calibrator_position_error_moves_the_target_where_the_papers_rotation_says() {
    // Only the calibrator's a priori position is wrong (0.3 mas per axis, drawn): the target's
    // image must appear where the coordinate rotation of section 4.2.1 (AIPS UVFIX) puts it,
    // and the astrometric offset measured from there must be small.
    let mut s = error_free();
    s.geometric.sigma_calibrator_rad = 0.3 * 1e3 * UAS;
    let r = aris::threads::run(&s, "", false).expect("the pipeline runs");
    let shift = r.expected_shift_rad;
    assert!(
        shift.0.hypot(shift.1) > 50.0 * UAS,
        "the draw moves the image: {shift:?}"
    );
    let off_px = r.image.offset_from(shift.0, shift.1) / s.imaging.pixel_size_rad;
    assert!(
        off_px < 0.2,
        "image {off_px} pixels from the predicted place"
    );
}
