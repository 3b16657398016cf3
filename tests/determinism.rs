//! The central invariant (docs/ARCHITECTURE.md, "Determinism and seeding"): the same
//! configuration and seed give bit-identical
//! results; another seed gives other results.

use aris::config::{Sources, load};

fn run(seed: u64) -> pipeline::RunResult {
    let (mut s, text) = load(&Sources::default()).expect("the default configuration is valid");
    s.duration_s = 3 * 3600;
    s.seed = seed;
    aris::threads::run(&s, &text, false).expect("the pipeline runs")
}

/// `a` and `b` are the same results bit for bit.
fn assert_same(a: &pipeline::RunResult, b: &pipeline::RunResult) {
    assert_eq!(
        a.image.restored, b.image.restored,
        "restored images differ bit for bit"
    );
    assert_eq!(a.image.components, b.image.components);
    assert_eq!(a.header.static_draws, b.header.static_draws);
    for (k, pa) in &a.phases {
        let pb = &b.phases[k];
        assert_eq!(
            pa.fringe_before.sum_sq.to_bits(),
            pb.fringe_before.sum_sq.to_bits()
        );
        assert_eq!(
            pa.error_after.sum_sq.to_bits(),
            pb.error_after.sum_sq.to_bits()
        );
    }
}

#[test]
fn the_same_seed_gives_bit_identical_results_and_another_seed_does_not() {
    let (a, b, c) = (run(7), run(7), run(8));
    assert_same(&a, &b);
    assert_ne!(
        a.image.restored, c.image.restored,
        "another seed must change the image"
    );
    assert_ne!(a.header.static_draws, c.header.static_draws);
}

/// Planning runs on the rayon pool (stations side by side, and each ground station's
/// troposphere and ionosphere screens side by side): one thread and three give the same bits.
#[test]
fn planning_on_one_or_three_threads_gives_the_same_bits() {
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool")
            .install(|| run(7))
    };
    let (a, b) = (on(1), on(3));
    assert_same(&a, &b);
    assert_eq!(a.header.stations, b.header.stations);
}
