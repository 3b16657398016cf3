//! Figures 4-1 and 4-4: the simulated tropospheric and ionospheric delay of a space
//! baseline's ground antenna (`aris screen`), with its Allan deviation and structure
//! function. The paper prints no number for them; what its section 4.1.1 states about the
//! screens is checked: the Kolmogorov 5/3 power law of the structure function (eq 3-2)
//! below the inner scale, crossed at the screen's speed (frozen flow), and for the
//! ionosphere its sum with the MS-TID sinusoid (whose structure function goes as tau^2 at
//! lags far below its period).

use std::path::Path;

use anyhow::Result;

use super::{Item, Verdict, analytic::settings};
use crate::screen_cmd::{self, Component};

/// Least-squares slope of ln y against ln x over the points with x in [lo, hi].
pub fn log_slope(points: &[(f64, f64)], lo: f64, hi: f64) -> Option<f64> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| (lo..=hi).contains(x) && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if pts.len() < 3 {
        return None;
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    Some(sxy / sxx)
}

/// One figure: simulate the series at KP (the paper's figures use a space baseline, whose
/// atmosphere is its one ground antenna's), draw it, and check its structure-function slope
/// over lags whose crossing distance `v tau` stays below the inner scale.
fn figure(
    out: &Path,
    id: &str,
    component: Component,
    claim: &str,
    max_lag_s: f64,
    (low, high): (f64, f64),
) -> Result<Item> {
    let s = settings(&[])?;
    let series = screen_cmd::series(&s, "KP", component)?;
    let dir = out.join(id);
    screen_cmd::write(&dir, &s, &series)?;
    let slope = log_slope(&series.structure, 1.0, max_lag_s);
    let ok = slope.is_some_and(|k| (low..=high).contains(&k));
    let allan_1s = series.allan.first().map_or(f64::NAN, |a| a.1);
    Ok(Item {
        id: id.into(),
        source: format!("figure {}, section 4.1.1, eq 3-2", &id[3..]),
        what: format!(
            "{} delay at KP toward the target, {} s: structure-function slope for lags 1-{max_lag_s:.0} s",
            match component {
                Component::Troposphere => "tropospheric",
                Component::Ionosphere => "ionospheric (at the sky frequency)",
            },
            series.delay_s.len()
        ),
        paper: claim.into(),
        ours: format!(
            "slope {}; Allan deviation {allan_1s:.2e} at 1 s",
            slope.map_or("-".into(), |k| format!("{k:.3}"))
        ),
        tolerance: format!("slope in [{low:.2}, {high:.2}]"),
        verdict: if slope.is_none() {
            Verdict::NoData
        } else {
            Verdict::of(ok)
        },
        explanation: (!ok).then(|| {
            "Not explained yet: the slope of one series scatters; see the figure.".to_string()
        }),
        figures: vec![format!("{id}/screen.png")],
    })
}

/// The items of figures 4-1 and 4-4, writing their series and PNGs into `out/fig4-1` and
/// `out/fig4-4`.
pub fn items(out: &Path) -> Result<Vec<Item>> {
    let (troposphere, ionosphere) = rayon::join(
        || {
            figure(
                out,
                "fig4-1",
                Component::Troposphere,
                "Kolmogorov screen, C_w = 2 (typical), inner scale 1024 m, 10 m/s frozen flow \
                 (section 4.1.1): D(rho) ~ rho^(5/3) below the inner scale (eq 3-2), so the \
                 temporal structure function ~ tau^(5/3) for v tau < 1024 m",
                60.0,
                // 5/3 within the scatter of one series.
                (5.0 / 3.0 - 0.15, 5.0 / 3.0 + 0.15),
            )
        },
        || {
            figure(
                out,
                "fig4-4",
                Component::Ionosphere,
                "Two components (section 4.1.1): the MS-TID, a sinusoid of 200-km wavelength at \
                 100 m/s, and a Kolmogorov TEC screen (inner scale 76.8 km) driven by it: for \
                 lags far below the MS-TID's 2000-s period the sinusoid's structure function \
                 ~ tau^2 and the screen's ~ tau^(5/3), so their sum's slope lies between",
                60.0,
                // Between the screen's 5/3 and the sinusoid's 2, within the scatter.
                (5.0 / 3.0 - 0.15, 2.1),
            )
        },
    );
    Ok(vec![troposphere?, ionosphere?])
}
