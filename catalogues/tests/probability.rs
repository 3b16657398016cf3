//! The Monte Carlo against exact solid angles on small synthetic catalogues: with one source
//! (or several whose circles neither overlap nor cross the region's edge) the probability is
//! the circles' solid angle, n 2 pi (1 - cos r), over the region's, 2 pi (sin dec2 - sin dec1).

use catalogues::{SkyIndex, SkyRegion, angular_separation_rad, monte_carlo};

fn deg(x: f64) -> f64 {
    x.to_radians()
}

/// Monte Carlo estimate within 3 sigma (binomial sigma of the exact p) of the exact value.
fn agrees(points: &[(f64, f64)], region: SkyRegion, r: f64, exact: f64, trials: u64) {
    let index = SkyIndex::new(points);
    let p = monte_carlo(&index, region, r, trials, 7, 2, &|_| {});
    let sigma = (exact * (1.0 - exact) / trials as f64).sqrt();
    assert_eq!(p.trials, trials);
    assert!(
        (p.probability - exact).abs() < 3.0 * sigma,
        "MC {} +- {} vs exact {exact}",
        p.probability,
        p.sigma
    );
    assert!((p.sigma - sigma).abs() < 0.1 * sigma);
}

#[test]
fn one_source_at_the_pole_northern_sky() {
    let r = deg(20.0);
    agrees(
        &[(0.0, deg(90.0))],
        SkyRegion::northern(),
        r,
        1.0 - r.cos(),
        200_000,
    );
}

#[test]
fn one_source_inside_a_declination_band() {
    let r = deg(10.0);
    let region = SkyRegion::band(deg(10.0), deg(60.0));
    let exact = (1.0 - r.cos()) / (deg(60.0).sin() - deg(10.0).sin());
    agrees(&[(deg(123.0), deg(35.0))], region, r, exact, 200_000);
}

#[test]
fn three_separate_sources_whole_sky() {
    let r = deg(8.0);
    let pts = [
        (deg(10.0), deg(-40.0)),
        (deg(100.0), deg(0.0)),
        (deg(250.0), deg(70.0)),
    ];
    let exact = 3.0 * 2.0 * std::f64::consts::PI * (1.0 - r.cos()) / (4.0 * std::f64::consts::PI);
    agrees(&pts, SkyRegion::all_sky(), r, exact, 200_000);
}

#[test]
fn the_result_does_not_depend_on_the_thread_count() {
    let pts: Vec<(f64, f64)> = (0..50)
        .map(|k| (deg(k as f64 * 7.3), deg(-80.0 + k as f64 * 3.1)))
        .collect();
    let index = SkyIndex::new(&pts);
    let a = monte_carlo(
        &index,
        SkyRegion::all_sky(),
        deg(5.0),
        30_000,
        3,
        1,
        &|_| {},
    );
    let b = monte_carlo(
        &index,
        SkyRegion::all_sky(),
        deg(5.0),
        30_000,
        3,
        4,
        &|_| {},
    );
    assert_eq!(a, b);
}

#[test]
fn the_index_finds_what_a_brute_force_search_finds() {
    let pts: Vec<(f64, f64)> = (0..400)
        .map(|k| {
            let k = k as f64;
            (
                (k * 2.399_963).rem_euclid(std::f64::consts::TAU),
                (k / 200.0 - 1.0).asin(),
            )
        })
        .collect();
    let index = SkyIndex::new(&pts);
    for (ra, dec, r) in [
        (0.3, 1.5, 0.2),
        (2.0, -0.1, 0.15),
        (5.9, 0.0, 0.3),
        (1.0, -1.55, 0.1),
    ] {
        let mut got: Vec<usize> = index.within(ra, dec, r).iter().map(|x| x.0).collect();
        got.sort();
        let want: Vec<usize> = (0..pts.len())
            .filter(|&i| angular_separation_rad(ra, dec, pts[i].0, pts[i].1) <= r)
            .collect();
        assert_eq!(got, want);
        assert_eq!(index.any_within(ra, dec, r), !want.is_empty());
    }
    // Separations: a quarter circle along the equator and from the pole.
    assert!((angular_separation_rad(0.0, 0.0, deg(90.0), 0.0) - deg(90.0)).abs() < 1e-15);
    assert!((angular_separation_rad(1.0, deg(90.0), 2.0, deg(30.0)) - deg(60.0)).abs() < 1e-14);
}
