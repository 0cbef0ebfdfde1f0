//! Fuzzing the engine with random piles (`scenarios::fuzz_piles`): every shape, sizes 5-80 mm,
//! mass ratios up to 1000:1, friction 0-1.5, restitution 0-1, thrown in at up to 5 m/s. None
//! may panic or leave a state that is not finite without saying so; divergences are counted.
//! The example `fuzz_piles` runs ten thousand.

use engine::Workspace;
use scenarios::fuzz_piles::{pile, run, FuzzCounts, FuzzOutcome};

#[test]
fn three_hundred_random_piles_run_two_seconds_without_a_panic_a_nan_or_a_divergence() {
    let mut counts = FuzzCounts::default();
    let mut ws = Workspace::new();
    for seed in 0..300 {
        counts.add(seed, run(seed, 2.0, &mut ws));
    }
    println!("{counts:?}");
    assert_eq!(counts.panicked, 0, "{:?}", counts.failures);
    assert_eq!(counts.not_finite, 0, "a state went bad without the check noticing: {:?}", counts.failures);
    assert_eq!(counts.diverged, 0, "{:?}", counts.failures);
    assert_eq!(counts.ran, 300);
}

#[test]
fn the_generator_covers_every_shape_size_and_speed_it_promises() {
    use engine::model::ShapeKind;
    let (mut kinds, mut smallest, mut largest, mut fastest, mut heaviest, mut lightest) = (Vec::new(), f32::MAX, 0.0f32, 0.0f32, 0.0f32, f32::MAX);
    for seed in 0..100 {
        let (model, state) = pile(seed);
        assert_eq!(pile(seed).1.body_center, state.body_center, "the same seed, the same pile");
        for i in 0..model.body_count() {
            if model.body_kind()[i] != engine::BodyKind::Dynamic {
                continue;
            }
            let shape = &model.body_shape()[i];
            if !kinds.contains(&shape.kind) {
                kinds.push(shape.kind);
            }
            let extent = 2.0 * shape.local_half_extents;
            smallest = smallest.min(extent.min_element());
            largest = largest.max(extent.max_element());
            fastest = fastest.max(state.body_velocity[i].length());
            heaviest = heaviest.max(model.body_mass()[i]);
            lightest = lightest.min(model.body_mass()[i]);
        }
    }
    for kind in [ShapeKind::Sphere, ShapeKind::Box, ShapeKind::Cylinder, ShapeKind::Cone, ShapeKind::Capsule, ShapeKind::Ellipsoid, ShapeKind::Convex] {
        assert!(kinds.contains(&kind), "no {kind:?} in 100 piles");
    }
    assert!(smallest < 0.008 && largest > 0.07, "sizes {smallest} to {largest} m");
    assert!(fastest > 4.0 && fastest <= 5.0, "fastest start {fastest} m/s");
    assert!(heaviest / lightest > 300.0, "masses {lightest} to {heaviest} kg");
    assert_eq!(run(7, 0.1, &mut Workspace::new()), FuzzOutcome::Ran);
}
