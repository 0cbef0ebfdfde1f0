//! Determinism and faults: results independent of the thread count, a golden hash of a pile,
//! and a diverging world reported by status without disturbing its neighbours.

mod common;

use common::*;
use mogbench::engine::batch::step_worlds;
use mogbench::engine::state::DivergenceReason;
use mogbench::engine::{Model, Quat, Settings, State, Status, Vec3};
use mogbench::scenarios::bench_scenes::{build_model, BenchScene};

/// The P30 benchmark scene (`bench_scenes`: 30 cubes of 35 mm over a bin), the one the
/// benchmarks run.
fn p30(sleeping: bool) -> std::sync::Arc<Model> {
    let scene = BenchScene::P30.describe();
    std::sync::Arc::new(build_model(&scene, Settings { sleeping, ..scene.settings() }))
}

/// Worlds that differ by a small push on every cube, so each takes its own path.
fn worlds(model: &Model, n: usize) -> Vec<State> {
    (0..n)
        .map(|w| {
            let mut s = State::new(model);
            for i in 0..model.body_count() {
                if model.body_kind()[i] == mogbench::engine::BodyKind::Dynamic {
                    let push = Vec3::new(0.01 * w as f32, -0.005 * (i % 3) as f32, 0.0);
                    s.set_body_velocity(model, i as u32, push, Vec3::ZERO);
                }
            }
            s
        })
        .collect()
}

fn hash(states: &[State]) -> u64 {
    // FNV-1a over the bits of every pose and velocity
    let mut h: u64 = 0xcbf29ce484222325;
    let mut eat = |x: f32| {
        for byte in x.to_bits().to_le_bytes() {
            h ^= byte as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
    };
    for s in states {
        for i in 0..s.body_center.len() {
            s.body_center[i].to_array().into_iter().for_each(&mut eat);
            s.body_rotation[i].to_array().into_iter().for_each(&mut eat);
            s.body_velocity[i].to_array().into_iter().for_each(&mut eat);
        }
    }
    h
}

fn run_on(threads: usize, model: &Model, states: &mut [State], steps: u64) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| step_worlds(model, states, steps));
}

#[test]
fn one_thread_and_two_threads_give_identical_worlds() {
    for sleeping in [false, true] {
        let model = p30(sleeping);
        let mut one = worlds(&model, 6);
        let mut two = one.clone();
        run_on(1, &model, &mut one, 600);
        run_on(2, &model, &mut two, 600);
        assert_eq!(hash(&one), hash(&two), "sleeping = {sleeping}");
        // and the worlds really did differ from one another
        assert_ne!(hash(&one[..1]), hash(&one[1..2]));
    }
}

/// The hash of six P30 worlds after 600 steps. It changes whenever the physics changes on
/// purpose (a solver, narrow-phase or default-settings change): then run this test, check
/// that the other physics tests still pass, and paste the new value it prints here.
const GOLDEN: u64 = 0xe338d33d02a4afbc;

#[test]
fn golden_hash_of_six_p30_worlds() {
    let model = p30(false);
    let mut states = worlds(&model, 6);
    run_on(2, &model, &mut states, 600);
    let h = hash(&states);
    assert_eq!(h, GOLDEN, "the P30 golden hash changed to {h:#018x}: if the physics change is intended, set GOLDEN to {h:#018x} in tests/determinism.rs");
}

#[test]
fn a_diverging_world_stops_with_a_status_and_its_neighbours_go_on() {
    let model = p30(false);
    let mut states = worlds(&model, 3);
    let reference = {
        let mut r = states.clone();
        run_on(2, &model, &mut r, 300);
        r
    };
    // world 1: a cube shot far faster than anything physical
    let bad = model.body_index("cube_7").unwrap();
    states[1].set_body_velocity(&model, bad, Vec3::new(1e6, 0.0, 0.0), Vec3::ZERO);
    run_on(2, &model, &mut states, 300);
    match &states[1].status {
        Status::Diverged { body, step, .. } => {
            // the shot cube, or one it struck in the same step
            assert!((*body as usize) < model.body_count());
            assert!(*step < 2, "detected at step {step}");
        }
        other => panic!("expected a diverged world, got {other}"),
    }
    // the diverged world stopped stepping; the others are untouched by it
    assert!(states[1].step < 300);
    assert_eq!(hash(&states[0..1]), hash(&reference[0..1]));
    assert_eq!(hash(&states[2..3]), hash(&reference[2..3]));

    // a NaN is caught too
    let mut nan = worlds(&model, 1);
    nan[0].body_velocity[bad as usize] = Vec3::new(f32::NAN, 0.0, 0.0);
    run_on(1, &model, &mut nan, 10);
    assert!(matches!(nan[0].status, Status::Diverged { reason: DivergenceReason::NotFinite, .. }), "{}", nan[0].status);
}

/// One shape of every kind, about 40 mm across.
fn every_shape() -> Vec<(&'static str, mogbench::engine::ShapeDef)> {
    use mogbench::engine::ShapeDef;
    let tetra = vec![Vec3::new(0.02, 0.0, -0.01), Vec3::new(-0.01, 0.017, -0.01), Vec3::new(-0.01, -0.017, -0.01), Vec3::new(0.0, 0.0, 0.02)];
    vec![
        ("sphere", ShapeDef::Sphere { radius: 0.02 }),
        ("box", ShapeDef::Box { half_extents: Vec3::new(0.02, 0.015, 0.01) }),
        ("cylinder", ShapeDef::Cylinder { radius: 0.015, half_height: 0.02 }),
        ("cone", ShapeDef::Cone { radius: 0.02, half_height: 0.02 }),
        ("capsule", ShapeDef::Capsule { radius: 0.01, half_height: 0.02 }),
        ("ellipsoid", ShapeDef::Ellipsoid { radii: Vec3::new(0.02, 0.015, 0.01) }),
        ("convex", ShapeDef::Convex { points: tetra }),
    ]
}

/// A pair of shapes, `b` dropped tilted on to `a` lying on the floor, both a little apart in
/// x so that they roll and slide off each other.
fn pair_world(a: &mogbench::engine::ShapeDef, b: &mogbench::engine::ShapeDef) -> (std::sync::Arc<Model>, State) {
    let mut builder = builder(false);
    let m = material(&mut builder, "m", 0.6, 0.1);
    ground(&mut builder, m);
    dynamic(&mut builder, "a", a.clone(), m, Vec3::new(0.0, 0.0, 0.025), Quat::from_rotation_x(0.3));
    dynamic(&mut builder, "b", b.clone(), m, Vec3::new(0.008, 0.004, 0.075), Quat::from_rotation_y(0.7) * Quat::from_rotation_z(0.4));
    let model = model(builder);
    let state = State::new(&model);
    (model, state)
}

/// The contract every sweep's determinism rests on: a world's result does not depend on
/// what its workspace stepped before (a scratch buffer that carries a contact normal from
/// one pair to the next, as parry's manifold generators read theirs, breaks it).
#[test]
fn a_world_stepped_on_a_used_workspace_ends_bit_identical_to_one_on_a_fresh_workspace() {
    use mogbench::engine::{step, Workspace};
    let shapes = every_shape();
    let mut shared = Workspace::new();
    let mut pairs = 0;
    // the pairs in one order on one workspace, then in reverse on it, then each alone
    let mut order: Vec<(usize, usize)> = (0..shapes.len()).flat_map(|i| (0..shapes.len()).map(move |j| (i, j))).collect();
    let mut on_shared = std::collections::BTreeMap::new();
    for pass in 0..2 {
        for &(i, j) in &order {
            let (model, mut state) = pair_world(&shapes[i].1, &shapes[j].1);
            for _ in 0..250 {
                step(&model, &mut state, &mut shared);
            }
            let h = hash(std::slice::from_ref(&state));
            if let Some(first) = on_shared.insert((i, j), h) {
                assert_eq!(first, h, "{} on {}: the second pass on the used workspace differs", shapes[j].0, shapes[i].0);
            }
        }
        if pass == 0 {
            order.reverse();
        }
    }
    for (&(i, j), &h) in &on_shared {
        let (model, mut state) = pair_world(&shapes[i].1, &shapes[j].1);
        let mut fresh = Workspace::new();
        for _ in 0..250 {
            step(&model, &mut state, &mut fresh);
        }
        assert_eq!(hash(std::slice::from_ref(&state)), h, "{} on {}: a fresh workspace and a used one differ", shapes[j].0, shapes[i].0);
        assert!(state.status.is_running(), "{} on {}: {}", shapes[j].0, shapes[i].0, state.status);
        pairs += 1;
    }
    assert_eq!(pairs, shapes.len() * shapes.len());
}
