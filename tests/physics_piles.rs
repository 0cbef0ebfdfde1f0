//! Stacks and piles: stability, settling, penetration, containment, energy.

mod common;

use common::*;
use mogbench::engine::{BodyKind, Quat, Settings, Vec3};
use mogbench::scenarios::bench_scenes::{build_model, BenchScene};

#[test]
fn stack_of_ten_cubes_stands_for_ten_seconds() {
    let half = 0.0175;
    let mut b = builder(false);
    let m = material(&mut b, "m", 0.5, 0.0);
    ground(&mut b, m);
    let ids: Vec<u32> =
        (0..10).map(|k| dynamic(&mut b, &format!("c{k}"), cube(half), m, Vec3::new(0.0, 0.0, half + 2.0 * half * k as f32), Quat::IDENTITY)).collect();
    let mut w = world(b);
    let start: Vec<Vec3> = ids.iter().map(|&i| w.state.body_position(&w.model, i)).collect();
    let mut worst = 0.0f32;
    for _ in 0..steps_for(10.0) {
        w.step();
        for (k, &i) in ids.iter().enumerate() {
            worst = worst.max((w.state.body_position(&w.model, i) - start[k]).length());
        }
    }
    assert!(w.state.status.is_running());
    assert!(worst < 1e-3, "a cube drifted {} mm", worst * 1e3);
}

/// The P100 benchmark scene (`bench_scenes`): 100 cubes of 35 mm dropped from a 5 x 4 x 5
/// grid into a 0.30 x 0.25 bin.
fn drop_hundred_cubes(sleeping: bool) -> (mogbench::engine::World, Vec<u32>) {
    let scene = BenchScene::P100.describe();
    let model = build_model(&scene, Settings { sleeping, ..scene.settings() });
    let ids = (0..model.body_count() as u32).filter(|&i| model.body_kind()[i as usize] == BodyKind::Dynamic).collect();
    (mogbench::engine::World::new(std::sync::Arc::new(model)), ids)
}

/// Within the bin's footprint and above its floor (the top of a pile may stand above the walls).
fn inside_bin(p: Vec3) -> bool {
    p.x.abs() < 0.15 && p.y.abs() < 0.125 && p.z > 0.0
}

#[test]
fn hundred_cubes_settle_in_a_bin() {
    let (mut w, ids) = drop_hundred_cubes(false);
    let mut max_pen = 0.0f32;
    for _ in 0..steps_for(3.0) {
        w.step();
        max_pen = max_pen.max(w.state.max_penetration());
    }
    let ke = w.state.kinetic_energy(&w.model);
    // one 35 mm cube of 43 g at 1 cm/s carries 2e-6 J
    assert!(ke < 1e-4, "kinetic energy at 3 s: {ke} J");
    assert!(max_pen < 5e-4, "max penetration {} mm", max_pen * 1e3);
    for &i in &ids {
        let p = w.state.body_position(&w.model, i);
        assert!(inside_bin(p), "cube {i} outside the bin at {p:?}");
    }
}

#[test]
fn a_settled_pile_falls_asleep_and_a_moving_body_wakes_it() {
    let (mut w, ids) = drop_hundred_cubes(true);
    w.run_for(4.0);
    assert_eq!(w.state.awake_count(&w.model), 0, "the pile is still awake at 4 s");
    let before: Vec<Vec3> = ids.iter().map(|&i| w.state.body_position(&w.model, i)).collect();
    w.run_for(1.0);
    // asleep means not moved at all
    for (k, &i) in ids.iter().enumerate() {
        assert_eq!(w.state.body_position(&w.model, i), before[k]);
    }
    // a cube dropped on top wakes what it lands on
    let model = w.model.clone();
    let top = ids[ids.len() - 1];
    let p = w.state.body_position(&model, top);
    w.state.set_body_velocity(&model, top, Vec3::new(0.0, 0.0, -0.5), Vec3::ZERO);
    w.step();
    w.step();
    assert!(w.state.awake_count(&model) > 1, "touching a sleeping island did not wake it");
    w.run_for(3.0);
    assert!(inside_bin(w.state.body_position(&model, top)));
    assert!(w.state.body_position(&model, top).z <= p.z + 1e-3);
}

#[test]
fn energy_does_not_rise_while_a_pile_settles() {
    let (mut w, _) = drop_hundred_cubes(false);
    let model = w.model.clone();
    let energy = |w: &mogbench::engine::World| {
        let mut pe = 0.0f64;
        for i in 0..model.body_count() {
            pe += (model.body_mass()[i] * G * w.state.body_center[i].z) as f64;
        }
        pe + w.state.kinetic_energy(&model)
    };
    let mut last = energy(&w);
    let start = last;
    for _ in 0..steps_for(2.0) {
        w.step();
        let e = energy(&w);
        // the soft push-out can add a little energy where bodies overlap; allow 0.1% of the start
        assert!(e <= last + 1e-3 * start, "energy rose from {last} J to {e} J at step {}", w.state.step);
        last = last.min(e);
    }
}
