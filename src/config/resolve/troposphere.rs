//! `[troposphere]`: the dynamic screen (section 4.1.1, eqs 3-2..3-7), the stations crate's
//! own [`TroposphereParams`], and the static zenith error.
//!
//! The model's rules are its own code: `troposphere.c_w` and the grid's resolution of the
//! inner scale are judged by [`TroposphereParams::validate`] (through `model_refuses_c_w`
//! and `too_coarse`), so that the configuration and the model cannot disagree. The other
//! keys have bounds of the configuration's own, each as strict as the model's or stricter:
//! heights and scales positive (the model: the same), the wind 0.5 to 200 m/s (the model: not
//! negative; a screen that does not move past the antenna is not the frozen flow of eq 3-5),
//! the grid 0.5 to 64 m (the model: positive; finer costs memory, coarser cannot resolve
//! separations of a few metres), the inner scale below the outer (the model also takes them
//! equal, which the ionosphere's screen needs and a troposphere does not have).

use stations::troposphere::{INNER_SCALE_CELLS, TroposphereError, TroposphereParams};

use pipeline::settings::TroposphereSettings;

use super::Resolver;
use crate::config::quantity::{Dimension, shown};
use crate::config::raw::RawTroposphere;

/// Resolve `[troposphere]`: every key is checked, the dynamic screen on or off.
pub(super) fn resolve(r: &mut Resolver, t: &RawTroposphere) -> TroposphereSettings {
    use Dimension::*;
    let positive = |v: f64| v > 0.0;
    if model_refuses_c_w(t.c_w) {
        r.fail(
            "troposphere.c_w",
            format!(
                "{}: must be more than 0 and at most {} (to leave the dynamic troposphere out, set troposphere.enabled = false)",
                t.c_w,
                stations::troposphere::C_W_MAX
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
    let static_zenith_error_m = r.ranged(
        "troposphere.static_zenith_error",
        &t.static_zenith_error,
        Length,
        |v| (0.0..=10.0).contains(&v),
        "must be from 0 to 10 m",
    );
    if !r.failed(&["troposphere.grid_spacing", "troposphere.inner_scale"])
        && too_coarse(screen.grid_spacing_m, screen.inner_scale_m)
    {
        r.fail(
            "troposphere.grid_spacing",
            format!(
                "\"{}\" is too coarse for the inner scale {}: must be at most 1/{INNER_SCALE_CELLS} of it",
                shown(&t.grid_spacing),
                shown(&t.inner_scale)
            ),
        );
    }
    if screen.inner_scale_m >= screen.outer_scale_m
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
    TroposphereSettings {
        enabled: t.enabled,
        screen,
        static_zenith_error_m,
    }
}

/// Whether the troposphere model refuses `c_w` (its [`TroposphereParams::validate`], on the
/// paper's screen with this coefficient: above 0 and at most
/// [`stations::troposphere::C_W_MAX`]).
fn model_refuses_c_w(c_w: f64) -> bool {
    TroposphereParams::paper_default(c_w).validate().is_err()
}

/// Whether the screen model refuses a grid of `grid_m` as too coarse for the inner scale
/// `inner_m` (its [`TroposphereParams::validate`]: at most 1/[`INNER_SCALE_CELLS`] of it),
/// both positive. Judged on a screen with `L1 == L2`, as the ionosphere's is
/// (`stations::ionosphere`), so that no other rule answers first; the ionosphere's
/// resolution rule is this one too.
pub(super) fn too_coarse(grid_m: f64, inner_m: f64) -> bool {
    let probe = TroposphereParams {
        grid_spacing_m: grid_m,
        inner_scale_m: inner_m,
        outer_scale_m: inner_m,
        ..TroposphereParams::paper_default(1.0)
    };
    matches!(
        probe.validate(),
        Err(TroposphereError::GridTooCoarse { .. })
    )
}
