//! The state API a consumer builds on instead of the engine's internals: bodies copied from
//! one world into another with their contacts, bodies put to sleep, and contacts read back
//! as pairs with their load.

mod common;

use common::*;
use mogbench::engine::{step, update_contacts, Model, ModelBuilder, Quat, State, Vec3, Workspace};

const HALF: f32 = 0.0175;

/// Ground, then three cubes stacked at x, then `extra` cubes far away at +1 m.
fn stack(extra_first: usize) -> std::sync::Arc<Model> {
    let mut b: ModelBuilder = builder(true);
    let m = material(&mut b, "m", 0.5, 0.0);
    for k in 0..extra_first {
        dynamic(&mut b, &format!("far{k}"), cube(HALF), m, Vec3::new(1.0 + 0.1 * k as f32, 0.0, HALF), Quat::IDENTITY);
    }
    ground(&mut b, m);
    for k in 0..3 {
        dynamic(&mut b, &format!("c{k}"), cube(HALF), m, Vec3::new(0.0, 0.0, HALF + 2.0 * HALF * k as f32 + 0.001), Quat::from_rotation_z(0.1 * k as f32));
    }
    model(b)
}

fn run(model: &Model, state: &mut State, steps: usize) {
    let mut ws = Workspace::new();
    for _ in 0..steps {
        step(model, state, &mut ws);
    }
}

#[test]
fn bodies_copied_into_a_bigger_world_carry_on_as_in_the_world_they_came_from() {
    let small = stack(0);
    let mut settled = State::new(&small);
    run(&small, &mut settled, 150);
    assert!(settled.contacts().any(|c| c.pressing), "the stack rests on its contacts");

    // the same four bodies (ground and stack) after two far cubes
    let big = stack(2);
    let mut copied = State::new(&big);
    copied.copy_bodies_from(&big, &settled, 0..4, 2);
    let shifted: Vec<_> = settled.contacts().map(|c| (c.a + 2, c.b + 2, c.normal_impulse)).collect();
    let got: Vec<_> = copied.contacts().filter(|c| c.a >= 2).map(|c| (c.a, c.b, c.normal_impulse)).collect();
    assert_eq!(got, shifted, "the contacts among the copied bodies come along, impulses and all");
    for b in 0..4u32 {
        assert_eq!(copied.body_position(&big, b + 2), settled.body_position(&small, b));
        assert_eq!(copied.is_awake(b + 2), settled.is_awake(b));
    }

    run(&small, &mut settled, 200);
    run(&big, &mut copied, 200);
    for b in 1..4u32 {
        let (was, is) = (settled.body_position(&small, b), copied.body_position(&big, b + 2));
        assert!(was.distance(is) < 1e-6, "cube {b}: {was} against {is}");
    }
}

#[test]
fn a_body_put_to_sleep_stays_until_woken() {
    let model = stack(0);
    let mut state = State::new(&model);
    // the top cube, lifted 5 cm clear of the stack and put to sleep, hangs there
    let top = 3;
    let p = state.body_position(&model, top) + Vec3::new(0.0, 0.0, 0.05);
    state.set_body_pose(&model, top, p, Quat::IDENTITY);
    state.set_body_velocity(&model, top, Vec3::new(0.3, 0.0, 0.0), Vec3::ZERO);
    state.put_to_sleep(&model, top);
    assert!(!state.is_awake(top));
    run(&model, &mut state, 100);
    assert_eq!(state.body_position(&model, top), p);
    assert!(!state.is_awake(top));
    // a push wakes it, and it falls
    state.set_body_velocity(&model, top, Vec3::new(0.0, 0.0, -0.01), Vec3::ZERO);
    run(&model, &mut state, 50);
    assert!(state.body_position(&model, top).z < p.z - 0.005);
    // the ground is not a body that sleeps
    state.put_to_sleep(&model, 0);
    assert!(!state.is_awake(0));
}

/// A cube resting on the ground presses on it with its weight: the pair's normal impulse
/// over a sub-step is m g h.
#[test]
fn a_resting_cube_presses_on_the_ground_with_its_weight() {
    let mut b = builder(false);
    let m = material(&mut b, "m", 0.5, 0.0);
    ground(&mut b, m);
    let cube_id = dynamic(&mut b, "c", cube(HALF), m, Vec3::new(0.0, 0.0, HALF), Quat::IDENTITY);
    let model = model(b);
    let mut state = State::new(&model);
    let mut ws = Workspace::new();
    update_contacts(&model, &mut state, &mut ws);
    let before: Vec<_> = state.contacts().collect();
    assert_eq!(before.len(), 1, "the cube and the ground");
    assert!(!before[0].pressing, "nothing has pressed before a step");
    for _ in 0..steps_for(1.0) {
        step(&model, &mut state, &mut ws);
    }
    let contacts: Vec<_> = state.contacts().collect();
    assert_eq!(contacts.len(), 1);
    let c = contacts[0];
    assert!(c.pressing);
    assert_eq!(c.other(cube_id), Some(0));
    assert_eq!(c.other(7), None);
    let weight = model.body_mass()[cube_id as usize] * G;
    let force = c.normal_impulse / model.settings().substep_dt();
    assert!((force - weight).abs() < 0.01 * weight, "{force} N against {weight} N");
    assert!((c.normal - Vec3::Z).length() < 1e-6 || (c.normal + Vec3::Z).length() < 1e-6);
}
