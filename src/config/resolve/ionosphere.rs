//! `[ionosphere]`: the TEC screen and the MS-TID (section 4.1.1, eq 3-8), the static
//! vertical-TEC error (eq 3-13), all in the stations crate's own [`IonosphereParams`].
//!
//! The screen's resolution rule is the troposphere model's own (the ionosphere's screen is
//! that model with `L1 == L2`; `super::troposphere::too_coarse`). The other bounds are the
//! configuration's, as strict as [`IonosphereParams::validate`] (finite, positive) or
//! stricter (the heights 50 to 2000 km, the speed 1 to 2000 m/s, the grid 50 m to 5 km,
//! `C_i` at most 1e-2 TECU m^-5/6, the static error at most 100 TECU).

use stations::ionosphere::IonosphereParams;
use stations::troposphere::INNER_SCALE_CELLS;

use super::Resolver;
use super::troposphere::too_coarse;
use crate::config::quantity::Dimension;
use crate::config::raw::RawIonosphere;

/// Resolve `[ionosphere]`: `None` when both its dynamic and static parts are off (every
/// key is checked either way).
pub(super) fn resolve(r: &mut Resolver, io: &RawIonosphere) -> Option<IonosphereParams> {
    use Dimension::*;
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
    let iono_params = IonosphereParams {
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
        ..IonosphereParams::paper_default()
    };
    if !r.failed(&["ionosphere.grid_spacing", "ionosphere.inner_scale"])
        && too_coarse(iono_params.grid_spacing_m, iono_params.inner_scale_m)
    {
        r.fail(
            "ionosphere.grid_spacing",
            format!("must be at most 1/{INNER_SCALE_CELLS} of the inner scale"),
        );
    }
    (io.enabled || io.static_vtec_error_tecu > 0.0).then_some(iono_params)
}
