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

#[test]
fn the_same_seed_gives_bit_identical_results_and_another_seed_does_not() {
    let (a, b, c) = (run(7), run(7), run(8));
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
    assert_ne!(
        a.image.restored, c.image.restored,
        "another seed must change the image"
    );
    assert_ne!(a.header.static_draws, c.header.static_draws);
}
