//! Round shapes come to rest as they do on a real floor: a lying cylinder, a capsule dropped
//! tilted and a cylinder dropped tilted all stop (no solver-made creep) and lie at the height
//! geometry gives them. Sleeping is off, so "at rest" is the solver's doing, not the sleep rule's.

mod common;

use common::*;
use mogbench::engine::{Quat, ShapeDef, Vec3};

/// Drops one body on the floor, runs 3 s, and gives its centre height and speed.
fn drop(shape: ShapeDef, z: f32, rotation: Quat) -> (f32, f32, f32) {
    let mut b = builder(false);
    let m = material(&mut b, "m", 0.5, 0.0);
    ground(&mut b, m);
    let body = dynamic(&mut b, "body", shape, m, Vec3::new(0.0, 0.0, z), rotation);
    let mut w = world(b);
    w.run_for(3.0);
    let i = body as usize;
    (w.state.body_center[i].z, w.state.body_velocity[i].length(), w.state.body_angular_velocity[i].length())
}

#[test]
fn a_cylinder_laid_on_its_side_comes_to_rest_at_its_radius() {
    let (z, v, w) = drop(ShapeDef::Cylinder { radius: 0.015, half_height: 0.03 }, 0.0152, Quat::from_rotation_x(std::f32::consts::FRAC_PI_2));
    println!("lying cylinder: z {z:.5} m, v {v:.2e} m/s, w {w:.2e} rad/s");
    assert!(v < 1e-3 && w * 0.03 < 1e-3, "still moving: v {v} m/s, w {w} rad/s");
    assert!((z - 0.015).abs() < 3e-4, "centre at {z} m, radius 0.015");
}

#[test]
fn a_capsule_dropped_tilted_lies_flat_at_rest() {
    let (z, v, w) = drop(ShapeDef::Capsule { radius: 0.01, half_height: 0.02 }, 0.06, Quat::from_rotation_x(60f32.to_radians()));
    println!("capsule: z {z:.5} m, v {v:.2e} m/s, w {w:.2e} rad/s");
    assert!(v < 1e-3 && w * 0.03 < 1e-3, "still moving: v {v} m/s, w {w} rad/s");
    assert!((z - 0.01).abs() < 3e-4, "centre at {z} m: lying flat it is at the radius, 0.01");
}

#[test]
fn a_cylinder_dropped_tilted_falls_flat_and_stops() {
    // 30 mm across and 60 mm long, dropped 30 degrees from upright: past its tipping angle
    // (atan(15 / 30) = 26.6 degrees) it falls on its side
    let (z, v, w) = drop(ShapeDef::Cylinder { radius: 0.015, half_height: 0.03 }, 0.06, Quat::from_rotation_x(30f32.to_radians()));
    println!("tilted cylinder: z {z:.5} m, v {v:.2e} m/s, w {w:.2e} rad/s");
    assert!(v < 1e-3 && w * 0.03 < 1e-3, "still moving: v {v} m/s, w {w} rad/s");
    assert!((z - 0.015).abs() < 3e-4, "centre at {z} m: on its side it is at the radius, 0.015");
}
