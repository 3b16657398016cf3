//! Figure 4-5 and table 4-2: the orbit of the standard observation (the orbiting antenna's
//! reference two-body orbit, `stations::ephemeris::SpaceOrbit::reference_orbit`), its
//! heights and period beside table 4-2 and section 4.2.2, the longest baseline and finest
//! resolution beside section 1, its passages through the Earth's shadow during the 15-h
//! observation (`stations::eclipse`, figure 4-5's crosses), and the orbit-determination
//! displacement's apogee-to-perigee ratio beside section 4.1.2.

use anyhow::{Result, anyhow};
use stations::eclipse::{SunEphemeris, eclipse_intervals};
use stations::frames::EARTH_RADIUS_M;
use stations::geometric_errors::OdErrorModel;
use stations::time::ObservingEpoch;

use super::analytic::settings;
use super::{Item, Verdict, within};

/// Speed of light, m/s.
const C_M_PER_S: f64 = 299_792_458.0;

/// One item with no figure.
fn item(id: &str, source: &str, what: &str, paper: String, ours: String, tol: &str) -> Item {
    Item {
        id: id.into(),
        source: source.into(),
        what: what.into(),
        paper,
        ours,
        tolerance: tol.into(),
        verdict: Verdict::Agrees,
        explanation: None,
        figures: Vec::new(),
    }
}

/// Set the verdict; where it differs, the explanation.
fn judged(mut i: Item, ok: bool) -> Item {
    i.verdict = Verdict::of(ok);
    if !ok {
        i.explanation = Some("Not explained yet.".into());
    }
    i
}

/// The orbit items of the default (43-GHz) observation.
pub fn items() -> Result<Vec<Item>> {
    let s = settings(&[])?;
    let sp = s
        .space
        .first()
        .ok_or_else(|| anyhow!("the default observation has no orbiting antenna"))?;
    let epoch = ObservingEpoch::parse_utc(&s.start_utc)
        .map_err(|e| anyhow!("observation start {}: {e}", s.start_utc))?;
    let orbit = sp
        .orbit
        .reference_orbit(&epoch, s.duration_s)
        .map_err(|e| anyhow!("orbit of {}: {e}", sp.code))?;
    let km = |m: f64| m / 1e3;
    let (h_a, h_p) = (
        km(orbit.apogee_radius_m() - EARTH_RADIUS_M),
        km(orbit.perigee_radius_m() - EARTH_RADIUS_M),
    );
    let hours = orbit.period_s() / 3600.0;
    let observing_h = f64::from(s.duration_s) / 3600.0;
    let longest_km = km(orbit.apogee_radius_m() + EARTH_RADIUS_M);
    let resolution_uas = C_M_PER_S / s.sky_frequency_hz / (longest_km * 1e3) / 4.848_136_811e-12;
    let mut items = vec![
        judged(
            item(
                "orbit/heights",
                "table 4-2",
                "apogee and perigee heights of the VSOP-2 orbit",
                "\"Apogee height 25000 km\", \"Perigee height 1000 km\"".into(),
                format!("{h_a:.1} km, {h_p:.1} km (the orbit the simulation uses)"),
                "1 km",
            ),
            within(h_a, 25_000.0, 1.0) && within(h_p, 1_000.0, 1.0),
        ),
        judged(
            item(
                "orbit/period",
                "section 4.2.2",
                "orbital period against the 15-h observation",
                "\"We simulated 15-hour observations ... This observing time is almost double \
                 of the planned orbital period of the satellite\""
                    .into(),
                format!(
                    "period {hours:.2} h; {observing_h:.0} h is {:.2} periods",
                    observing_h / hours
                ),
                "1.8 to 2.2 periods (\"almost double\")",
            ),
            (1.8..=2.2).contains(&(observing_h / hours)),
        ),
        judged(
            item(
                "orbit/longest-baseline",
                "section 1",
                "longest space baseline (apogee radius + the Earth's radius) and the finest \
                 resolution lambda / B at 43 GHz",
                "\"The achievable maximum baselines will exceed 37800 km with the planned \
                 apogee altitude of 25000 km, and the highest spatial resolution will be 38 \
                 uas at 43 GHz\""
                    .into(),
                format!(
                    "{longest_km:.0} km, {resolution_uas:.1} uas (R_E = {:.3} km)",
                    km(EARTH_RADIUS_M)
                ),
                "0.5 % on the baseline (the paper's 37800 is a round figure: 25000 + 2 R_E is \
                 37756 km), 0.5 uas on the resolution",
            ),
            within(longest_km, 37_800.0, 189.0) && within(resolution_uas, 38.0, 0.5),
        ),
    ];
    items.push(eclipses(&orbit, epoch, observing_h * 3600.0)?);
    let od = OdErrorModel { odda_m: sp.odda_m };
    let rss = |nu: f64| {
        od.displacement_rtn_m(nu)
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt()
    };
    let ratio = rss(std::f64::consts::PI) / rss(0.0);
    items.push(judged(
        item(
            "orbit/od-apogee-over-perigee",
            "section 4.1.2, figure 4-5",
            "orbit-determination displacement: RSS at apogee over RSS at perigee",
            "\"the root-square-sum (RSS) of the three components of the displacement at \
             apogee is fixed to be four-times larger than that at perigee\": 4"
                .into(),
            format!(
                "{ratio:.3} (ODDA {:.1} cm: {:.2} cm at perigee)",
                sp.odda_m * 100.0,
                rss(0.0) * 100.0
            ),
            "0.001",
        ),
        within(ratio, 4.0, 1e-3),
    ));
    Ok(items)
}

/// Figure 4-5's crosses: the passages through the Earth's shadow (penumbra included, as
/// section 4.1.5 suspends observing in both) during the observation.
fn eclipses(
    orbit: &stations::orbit::KeplerOrbit,
    epoch: ObservingEpoch,
    span_s: f64,
) -> Result<Item> {
    let passages = eclipse_intervals(orbit, &SunEphemeris::exact(epoch), 0.0, span_s, 1.0)
        .map_err(|e| anyhow!("the eclipses of the default orbit: {e}"))?;
    let total_s: f64 = passages
        .iter()
        .map(|p| p.penumbra_exit_s.unwrap_or(span_s) - p.penumbra_entry_s.unwrap_or(0.0))
        .sum();
    let minutes: Vec<String> = passages
        .iter()
        .map(|p| {
            let from = p.penumbra_entry_s.unwrap_or(0.0) / 3600.0;
            let to = p.penumbra_exit_s.unwrap_or(span_s) / 3600.0;
            format!("{from:.2}-{to:.2} h")
        })
        .collect();
    Ok(judged(
        item(
            "fig4-5/eclipses",
            "figure 4-5",
            "passages of the satellite through the Earth's shadow during the 15-h observation",
            "\"Dots and crosses represent the trajectory out of and in the Earth shadow, \
             respectively\": the trajectory has points in the shadow (the paper gives no \
             duration)"
                .into(),
            format!(
                "{} passage(s) ({}), {:.0} min in all, {:.1} % of the observation",
                passages.len(),
                minutes.join(", "),
                total_s / 60.0,
                100.0 * total_s / span_s
            ),
            "at least one passage",
        ),
        !passages.is_empty(),
    ))
}
