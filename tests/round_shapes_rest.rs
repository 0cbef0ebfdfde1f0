//! Round shapes come to rest as they do on a real floor: a lying cylinder, a capsule dropped
//! tilted and a cylinder dropped tilted all stop (no solver-made creep) and lie at the height
//! geometry gives them. Sleeping is off, so "at rest" is the solver's doing, not the sleep rule's.

mod common;

use common::*;
use mogbench::engine::{BodyDef, BodyKind, Quat, ShapeDef, Vec3, World};

/// Drops one body on the floor from height `z` turned by `rotation`, runs 3 s, and checks it
/// has stopped (below 1 mm/s, its rim too) with its centre at `rest_z` within 0.3 mm.
#[track_caller]
fn comes_to_rest(what: &str, shape: ShapeDef, z: f32, rotation: Quat, rest_z: f32) {
    let mut b = builder(false);
    let m = material(&mut b, "m", 0.5, 0.0);
    ground(&mut b, m);
    let body = dynamic(&mut b, "body", shape, m, Vec3::new(0.0, 0.0, z), rotation);
    let mut w = world(b);
    w.run_for(3.0);
    let i = body as usize;
    let (z, v, w) = (w.state.body_center[i].z, w.state.body_velocity[i].length(), w.state.body_angular_velocity[i].length());
    println!("{what}: z {z:.5} m, v {v:.2e} m/s, w {w:.2e} rad/s");
    assert!(v < 1e-3 && w * 0.03 < 1e-3, "{what} still moving: v {v} m/s, w {w} rad/s");
    assert!((z - rest_z).abs() < 3e-4, "{what}: centre at {z} m, at rest it is at {rest_z}");
}

#[test]
fn a_cylinder_laid_on_its_side_comes_to_rest_at_its_radius() {
    let cylinder = ShapeDef::Cylinder { radius: 0.015, half_height: 0.03 };
    comes_to_rest("lying cylinder", cylinder, 0.0152, Quat::from_rotation_x(std::f32::consts::FRAC_PI_2), 0.015);
}

#[test]
fn a_capsule_dropped_tilted_lies_flat_at_rest() {
    // lying flat it is at its radius
    comes_to_rest("capsule", ShapeDef::Capsule { radius: 0.01, half_height: 0.02 }, 0.06, Quat::from_rotation_x(60f32.to_radians()), 0.01);
}

#[test]
fn a_cylinder_dropped_tilted_falls_flat_and_stops() {
    // 30 mm across and 60 mm long, dropped 30 degrees from upright: past its tipping angle
    // (atan(15 / 30) = 26.6 degrees) it falls on its side, at its radius
    let cylinder = ShapeDef::Cylinder { radius: 0.015, half_height: 0.03 };
    comes_to_rest("tilted cylinder", cylinder, 0.06, Quat::from_rotation_x(30f32.to_radians()), 0.015);
}

/// A body of radius `r` lying on the ground turned by `rotation`, left `settle` s to rest,
/// then set moving along x at 1 cm/s, rolling (at 1 cm/s over r about y) if `spin`: its speed
/// 4 s later.
fn speed_after_rolling(shape: ShapeDef, r: f32, rotation: Quat, settle: f64, spin: bool) -> f32 {
    let mut b = builder(false);
    let m = material(&mut b, "m", 0.5, 0.0);
    ground(&mut b, m);
    let body = dynamic(&mut b, "body", shape, m, Vec3::new(0.0, 0.0, r), rotation);
    let mut w = world(b);
    let model = w.model.clone();
    w.run_for(settle);
    let spin = if spin { 0.01 / r } else { 0.0 };
    w.state.set_body_velocity(&model, body, Vec3::new(0.01, 0.0, 0.0), Vec3::new(0.0, spin, 0.0));
    w.run_for(4.0);
    w.state.body_velocity[body as usize].length()
}

/// A 35 mm ball set moving along the ground at 1 cm/s: its speed after 4 s.
fn ball_speed_after(spin: bool) -> f32 {
    let r = 0.0175;
    speed_after_rolling(ShapeDef::Sphere { radius: r }, r, Quat::IDENTITY, 0.0, spin)
}

/// Rolling without resistance keeps a ball's energy; sliding, friction brings it to rolling at
/// 5/7 of its speed (angular momentum about the contact point is kept: m v r = (2/5 + 1) m r^2
/// w). Before contacts of curved shapes were collided every step, the kept contact point lagged
/// behind the ball and spun it up: 1 cm/s became 4.4 cm/s in 3 s.
#[test]
fn a_rolling_ball_keeps_its_speed_and_a_sliding_one_rolls_at_five_sevenths() {
    let rolling = ball_speed_after(true);
    assert!((rolling - 0.01).abs() < 1e-4, "rolling at 1 cm/s, after 4 s: {rolling} m/s");
    let sliding = ball_speed_after(false);
    assert!((sliding - 0.01 * 5.0 / 7.0).abs() < 1e-4, "sliding at 1 cm/s, rolling after 4 s at {sliding} m/s, expected {}", 0.01 * 5.0 / 7.0);
}

/// An ellipsoid (radii 20, 15, 10 mm) lying on its short axis, set rocking about its long one
/// at 3 rad/s: rocking without slip or rolling resistance keeps its swing, less what friction
/// takes. Before rolling pairs were collided half a step ahead, the lever arms of its contact
/// lagged behind the moving contact point and fed the rocking: +27 uJ in 5 s at dt = 2 ms, the
/// swing growing until it rolled over.
#[test]
fn a_rocking_ellipsoid_does_not_gain_energy() {
    let (early, late) = rocking_ellipsoid_swing(false);
    assert!(late > 0.0 && late <= early, "the swing grew from {early} rad/s to {late} rad/s");
}

/// The same on a box floor rocks as on the plane: the ellipsoid's pairs with anything but the
/// ground go through EPA, whose normal was now and then hundredths of a radian off the face's;
/// the swing in the sixth second was 1.225 rad/s on the box against 0.745 on the plane.
#[test]
fn a_rocking_ellipsoid_rocks_on_a_box_as_on_the_plane() {
    let (_, on_plane) = rocking_ellipsoid_swing(false);
    let (_, on_box) = rocking_ellipsoid_swing(true);
    assert!((on_box - on_plane).abs() < 0.02 * on_plane, "swing in the sixth second: {on_box} rad/s on a box, {on_plane} on the plane");
}

/// The fastest swing (peak angular speed) in the second second and in the sixth [rad/s]. (Its
/// energy is of the order of 1 uJ, and a few um more or less of contact depth move its
/// potential energy by as much, so the swing is the measure.)
fn rocking_ellipsoid_swing(on_a_box: bool) -> (f32, f32) {
    let radii = Vec3::new(0.02, 0.015, 0.01);
    let mut b = builder(false);
    let m = material(&mut b, "m", 0.5, 0.0);
    if on_a_box {
        let floor = BodyDef::new("floor", BodyKind::Static, ShapeDef::Box { half_extents: Vec3::new(0.2, 0.2, 0.01) });
        b.add_body(floor.with_material(m).at(Vec3::new(0.0, 0.0, -0.01), Quat::IDENTITY));
    } else {
        ground(&mut b, m);
    }
    let body = dynamic(&mut b, "ellipsoid", ShapeDef::Ellipsoid { radii }, m, Vec3::new(0.0, 0.0, radii.z + 1e-4), Quat::IDENTITY);
    let mut w = world(b);
    let model = w.model.clone();
    w.state.set_body_velocity(&model, body, Vec3::ZERO, Vec3::new(3.0, 0.0, 0.0));
    let peak = |w: &mut World, seconds: f32| {
        let mut most = 0.0f32;
        for _ in 0..steps_for(seconds) {
            w.step();
            most = most.max(w.state.body_angular_velocity[body as usize].length());
        }
        most
    };
    peak(&mut w, 1.0);
    let early = peak(&mut w, 1.0);
    peak(&mut w, 3.0);
    let late = peak(&mut w, 1.0);
    println!("rocking ellipsoid (on a box: {on_a_box}): swing {early:.3} rad/s in the second second, {late:.3} in the sixth");
    (early, late)
}

/// A cylinder (r 15 mm, 60 mm long) lying on the ground, set rolling at 1 cm/s, keeps its
/// speed: rolling has no resistance. A reused manifold keeps its points fixed on both bodies;
/// on a rolling cylinder they lag behind the contact line and push it on, as on a ball: 1 cm/s
/// became 3.8 cm/s in 4 s with the full reuse distance.
#[test]
fn a_rolling_cylinder_keeps_its_speed() {
    let (r, lying) = (0.015, Quat::from_rotation_x(std::f32::consts::FRAC_PI_2));
    let v = speed_after_rolling(ShapeDef::Cylinder { radius: r, half_height: 0.03 }, r, lying, 0.5, true);
    println!("rolling cylinder: {v} m/s after 4 s");
    assert!((v - 0.01).abs() < 1e-4, "rolling at 1 cm/s, after 4 s: {v} m/s");
}
