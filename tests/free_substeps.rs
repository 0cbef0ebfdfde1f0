//! `Settings::free_substeps`: fewer sub-steps in steps where no contact involves a moving body
//! (what trials use for a hand in free air). A step that solves contacts is the same as before,
//! to the bit; a step that does not solves joints and free flight at the coarser sub-step, as
//! accurately as the analytic answers need.

mod common;

use common::*;
use mogbench::engine::{ModelBuilder, Quat, Settings, Vec3, World};

fn with_free(free: Option<u32>) -> ModelBuilder {
    ModelBuilder::new(Settings { sleeping: false, free_substeps: free, ..Settings::default() })
}

/// Three 35 mm cubes stacked on the ground, settling from 0.2 mm gaps.
fn stack(free: Option<u32>) -> World {
    let mut b = with_free(free);
    let m = material(&mut b, "m", 0.5, 0.0);
    ground(&mut b, m);
    for k in 0..3 {
        dynamic(&mut b, &format!("c{k}"), cube(0.0175), m, Vec3::new(0.0, 0.0, 0.0177 + 0.0352 * k as f32), Quat::from_rotation_z(0.1 * k as f32));
    }
    world(b)
}

#[test]
fn steps_with_contacts_take_every_sub_step_to_the_bit() {
    let (mut full, mut free) = (stack(None), stack(Some(1)));
    for _ in 0..steps_for(2.0) {
        full.step();
        free.step();
    }
    // every step had contacts (speculative ones from the first): nothing may differ
    assert_eq!(full.state.body_center, free.state.body_center);
    assert_eq!(full.state.body_rotation, free.state.body_rotation);
    assert_eq!(full.state.body_velocity, free.state.body_velocity);
}

/// A 35 mm cube dropped from `height` above the ground, stepped for `seconds`: its height and
/// the time of the step it first touched the ground.
fn drop(free: Option<u32>, height: f32, seconds: f32) -> (f32, f64) {
    let mut b = with_free(free);
    let m = material(&mut b, "m", 0.5, 0.0);
    ground(&mut b, m);
    let c = dynamic(&mut b, "c", cube(0.0175), m, Vec3::new(0.0, 0.0, 0.0175 + height), Quat::IDENTITY);
    let mut w = world(b);
    let mut touched = f64::INFINITY;
    for _ in 0..steps_for(seconds) {
        w.step();
        if touched.is_infinite() && w.state.contact_count() > 0 {
            touched = w.state.time;
        }
    }
    let model = w.model.clone();
    (w.state.body_position(&model, c).z, touched)
}

#[test]
fn free_flight_takes_the_free_sub_steps_and_lands_where_it_did() {
    // after 0.1 s of free fall from 0.2 m the two differ (the setting acts) by the first-order
    // error of the coarser sub-step, g h t / 2 at most: 2 ms against 0.5 ms here
    let fall = |free| drop(free, 0.2, 0.1).0;
    let (z4, z1) = (fall(None), fall(Some(1)));
    let exact = 0.0175 + 0.2 - 0.5 * G * 0.1 * 0.1;
    assert_ne!(z4, z1, "one sub-step instead of four changes the free flight");
    for (z, h) in [(z4, 0.0005), (z1, 0.002)] {
        assert!((z - exact).abs() <= 0.5 * G * h * 0.1 + 1e-5, "at sub-step {h} s: z {z}, exact {exact}");
    }
    // landed and at rest: the same height, and the ground met within a step of each other
    let (rest4, t4) = drop(None, 0.2, 1.0);
    let (rest1, t1) = drop(Some(1), 0.2, 1.0);
    assert!((rest4 - rest1).abs() < 1e-4 && (rest1 - 0.0175).abs() < 3e-4, "at rest: {rest4} and {rest1}");
    assert!((t4 - t1).abs() <= 0.002 + 1e-9, "touched at {t4} s and {t1} s");
}

/// A 0.2 m rod swinging from a static anchor on a revolute joint (no contacts: every step is
/// free); its period from the downward zero crossings, and how far its top drifts from the
/// anchor at most.
fn pendulum_period(free: Option<u32>) -> (f32, f32) {
    let len = 0.2;
    let mut b = with_free(free);
    let (rod, j) = add_pendulum(&mut b, len, 5f32.to_radians());
    let mut w = world(b);
    let model = w.model.clone();
    let mut drift = 0.0f32;
    w.step();
    let crossings = downward_crossings(&mut w, j, 4.0, |w| {
        let top = w.state.body_position(&model, rod) + w.state.body_rotation[rod as usize] * Vec3::new(0.0, 0.0, 0.5 * len);
        drift = drift.max((top - Vec3::new(0.0, 0.0, 1.0)).length());
    });
    assert!(crossings.len() >= 3, "{crossings:?}");
    (mean_period(&crossings), drift)
}

#[test]
fn a_joint_in_free_air_keeps_its_period_at_one_sub_step() {
    let expected = rod_pendulum_period(0.2);
    for free in [None, Some(2), Some(1)] {
        let (period, drift) = pendulum_period(free);
        assert!((period - expected).abs() / expected < 0.02, "free_substeps {free:?}: period {period} s, expected {expected} s");
        assert!(drift < 2e-4, "free_substeps {free:?}: the joint's anchors drift {drift} m apart");
    }
}

#[test]
fn free_substeps_must_lie_between_one_and_substeps() {
    for bad in [0, 5] {
        let b = with_free(Some(bad));
        let e = b.build().err().expect("refused").0;
        assert!(e.contains("free_substeps") && e.contains(&bad.to_string()), "{e}");
    }
    assert!(with_free(Some(4)).build().is_ok());
}
