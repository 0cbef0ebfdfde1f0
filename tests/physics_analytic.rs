//! Physics against analytic answers, at dt = 2 ms.

mod common;

use common::*;
use mogbench::engine::{Quat, ShapeDef, Vec3};

#[test]
fn free_fall_follows_half_g_t_squared() {
    let mut b = builder(false);
    let m = material(&mut b, "m", 0.5, 0.0);
    let ball = dynamic(&mut b, "ball", ShapeDef::Sphere { radius: 0.02 }, m, Vec3::new(0.0, 0.0, 10.0), Quat::IDENTITY);
    let mut w = world(b);
    w.run_for(1.0);
    let z = w.state.body_position(&w.model, ball).z;
    let expected = 10.0 - 0.5 * G;
    // symplectic Euler over 0.5 ms sub-steps is ahead by g t h / 2 = 2.5 mm
    assert!((z - expected).abs() < 3e-3, "z = {z}, expected {expected}");
    let vz = w.state.body_velocity[ball as usize].z;
    assert!((vz + G).abs() < 1e-3, "vz = {vz}");
}

#[test]
fn ball_bounces_to_e_squared_h() {
    let e = 0.8;
    let h = 0.5;
    let r = 0.02;
    let mut b = builder(false);
    let m = material(&mut b, "bouncy", 0.5, e);
    ground(&mut b, m);
    let ball = dynamic(&mut b, "ball", ShapeDef::Sphere { radius: r }, m, Vec3::new(0.0, 0.0, r + h), Quat::IDENTITY);
    let mut w = world(b);
    // fall, bounce, and track the apex of the first rebound
    let mut bounced = false;
    let mut apex = 0.0f32;
    for _ in 0..steps_for(2.0) {
        w.step();
        let vz = w.state.body_velocity[ball as usize].z;
        let z = w.state.body_position(&w.model, ball).z - r;
        if vz > 0.0 {
            bounced = true;
        }
        if bounced {
            apex = apex.max(z);
            if vz < 0.0 {
                break;
            }
        }
    }
    let expected = e * e * h;
    assert!(bounced, "the ball never bounced");
    assert!((apex - expected).abs() / expected < 0.03, "apex {apex} m, expected {expected} m");
}

#[test]
fn sliding_cube_stops_after_v0_squared_over_two_mu_g() {
    let (mu, v0) = (0.5, 1.0);
    let mut b = builder(false);
    let m = material(&mut b, "m", mu, 0.0);
    ground(&mut b, m);
    let half = 0.0175;
    let c = dynamic(&mut b, "cube", cube(half), m, Vec3::new(0.0, 0.0, half), Quat::IDENTITY);
    let mut w = world(b);
    w.run_for(0.2);
    let x0 = w.state.body_position(&w.model, c).x;
    w.state.set_body_velocity(&w.model, c, Vec3::new(v0, 0.0, 0.0), Vec3::ZERO);
    w.run_for(1.0);
    let dx = w.state.body_position(&w.model, c).x - x0;
    let expected = v0 * v0 / (2.0 * mu * G);
    assert!((dx - expected).abs() / expected < 0.03, "stopped after {dx} m, expected {expected} m");
    assert!(w.state.body_velocity[c as usize].length() < 1e-3);
}

/// A cube on a static slab tilted by `theta` about y; returns its displacement along the
/// slope (downhill positive) at `t1` and `t2` seconds.
fn cube_on_incline(theta: f32, mu: f32, t1: f32, t2: f32) -> (f32, f32) {
    let mut b = builder(false);
    let m = material(&mut b, "m", mu, 0.0);
    let tilt = Quat::from_rotation_y(-theta);
    let slab_half = Vec3::new(2.0, 0.5, 0.05);
    b.add_body(
        mogbench::engine::BodyDef::new("slab", mogbench::engine::BodyKind::Static, ShapeDef::Box { half_extents: slab_half })
            .with_material(m)
            .at(Vec3::ZERO, tilt),
    );
    let half = 0.0175;
    let up = tilt * Vec3::Z;
    let start = up * (slab_half.z + half);
    let c = dynamic(&mut b, "cube", cube(half), m, start, tilt);
    let mut w = world(b);
    let downhill = -(tilt * Vec3::X); // Ry(-theta) lifts +x
    let along = |w: &mogbench::engine::World| (w.state.body_position(&w.model, c) - start).dot(downhill);
    w.run_for(t1 as f64);
    let s1 = along(&w);
    w.run_for((t2 - t1) as f64);
    (s1, along(&w))
}

#[test]
fn cube_stays_on_an_incline_below_the_friction_angle() {
    let mu = 0.5f32;
    let theta = (mu - 0.05 - 0.01).atan();
    let (_, s) = cube_on_incline(theta, mu, 0.5, 3.0);
    assert!(s.abs() < 1e-3, "the cube crept {s} m");
}

#[test]
fn cube_slides_down_an_incline_at_g_sin_minus_mu_cos() {
    let mu = 0.5f32;
    let theta = (mu + 0.05 + 0.05).atan();
    let (t1, t2) = (0.2f32, 1.0f32);
    let (s1, s2) = cube_on_incline(theta, mu, t1, t2);
    // from s = s0 + v0 t + a t^2 / 2 with unknown s0, v0 ≈ 0 after the contact forms at rest:
    // use the two samples against the analytic curve from rest
    let a_expected = G * (theta.sin() - mu * theta.cos());
    let a1 = 2.0 * s1 / (t1 * t1);
    let a2 = 2.0 * s2 / (t2 * t2);
    assert!((a2 - a_expected).abs() / a_expected < 0.05, "a = {a2} (early {a1}), expected {a_expected}");
}

#[test]
fn sphere_rolls_down_an_incline_at_five_sevenths_g_sin() {
    let theta = 20f32.to_radians();
    let mut b = builder(false);
    let m = material(&mut b, "m", 0.5, 0.0);
    let tilt = Quat::from_rotation_y(-theta);
    let slab_half = Vec3::new(3.0, 0.5, 0.05);
    b.add_body(
        mogbench::engine::BodyDef::new("slab", mogbench::engine::BodyKind::Static, ShapeDef::Box { half_extents: slab_half })
            .with_material(m)
            .at(Vec3::ZERO, tilt),
    );
    let r = 0.02;
    let up = tilt * Vec3::Z;
    let start = up * (slab_half.z + r);
    let ball = dynamic(&mut b, "ball", ShapeDef::Sphere { radius: r }, m, start, Quat::IDENTITY);
    let mut w = world(b);
    let downhill = -(tilt * Vec3::X); // Ry(-theta) lifts +x
    let t = 1.0;
    w.run_for(t as f64);
    let s = (w.state.body_position(&w.model, ball) - start).dot(downhill);
    let a = 2.0 * s / (t * t);
    let expected = 5.0 / 7.0 * G * theta.sin();
    assert!((a - expected).abs() / expected < 0.05, "a = {a}, expected {expected}");
    // rolling without slipping: v = w r at the contact
    let v = w.state.body_velocity[ball as usize].dot(downhill);
    let spin = w.state.body_angular_velocity[ball as usize].length();
    assert!((v - spin * r).abs() / v < 0.02, "v = {v}, w r = {}", spin * r);
}

#[test]
fn cylinder_rests_on_its_flat_face_and_on_its_side() {
    let (r, hh) = (0.0175, 0.0175);
    let mut b = builder(false);
    let m = material(&mut b, "m", 0.5, 0.0);
    ground(&mut b, m);
    let upright = dynamic(&mut b, "upright", ShapeDef::Cylinder { radius: r, half_height: hh }, m, Vec3::new(-0.1, 0.0, hh + 0.001), Quat::IDENTITY);
    let lying_rot = Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
    let lying = dynamic(&mut b, "lying", ShapeDef::Cylinder { radius: r, half_height: hh }, m, Vec3::new(0.1, 0.0, r + 0.001), lying_rot);
    let mut w = world(b);
    w.run_for(3.0);
    let p = w.state.body_position(&w.model, upright);
    let axis = w.state.body_rotation[upright as usize] * Vec3::Z;
    assert!((p.z - hh).abs() < 3e-4, "upright cylinder at z = {}", p.z);
    assert!(axis.z > 0.9998, "upright axis tilted: {axis:?}");
    assert!((p.truncate() - glam::Vec2::new(-0.1, 0.0)).length() < 1e-3);
    let q = w.state.body_position(&w.model, lying);
    let axis = w.state.body_rotation[lying as usize] * Vec3::Z;
    assert!((q.z - r).abs() < 3e-4, "lying cylinder at z = {}", q.z);
    assert!(axis.z.abs() < 0.02, "lying axis not horizontal: {axis:?}");
    assert!(w.state.body_velocity[lying as usize].length() < 1e-3, "lying cylinder still moving");
}

#[test]
fn nothing_tunnels_through_a_thin_wall_at_two_metres_per_second() {
    let mut b = builder(false);
    let m = material(&mut b, "m", 0.5, 0.0);
    ground(&mut b, m);
    // a 10 mm wall at x = 0.1
    b.add_body(
        mogbench::engine::BodyDef::new("wall", mogbench::engine::BodyKind::Static, ShapeDef::Box { half_extents: Vec3::new(0.005, 0.3, 0.1) })
            .with_material(m)
            .at(Vec3::new(0.1, 0.0, 0.1), Quat::IDENTITY),
    );
    let shapes = [
        ShapeDef::Sphere { radius: 0.004 },
        cube(0.004),
        ShapeDef::Capsule { radius: 0.003, half_height: 0.004 },
        ShapeDef::Ellipsoid { radii: Vec3::new(0.006, 0.004, 0.003) },
        ShapeDef::Cylinder { radius: 0.004, half_height: 0.004 },
    ];
    let mut ids = Vec::new();
    for (k, s) in shapes.into_iter().enumerate() {
        let y = -0.2 + 0.1 * k as f32;
        ids.push(dynamic(&mut b, &format!("s{k}"), s, m, Vec3::new(0.0, y, 0.05), Quat::IDENTITY));
    }
    let mut w = world(b);
    for &i in &ids {
        let model = w.model.clone();
        w.state.set_body_velocity(&model, i, Vec3::new(2.0, 0.0, 0.0), Vec3::ZERO);
    }
    w.run_for(0.5);
    for &i in &ids {
        let x = w.state.body_position(&w.model, i).x;
        assert!(x < 0.095, "body {i} went through the wall: x = {x}");
    }
}

/// A free box 100 x 40 x 20 mm in zero gravity, spun nearly about its intermediate (y) axis.
fn spinning_box(w0: Vec3) -> (mogbench::engine::World, u32) {
    let mut b = mogbench::engine::ModelBuilder::new(mogbench::engine::Settings { gravity: Vec3::ZERO, sleeping: false, ..Default::default() });
    let m = material(&mut b, "m", 0.5, 0.0);
    let body = dynamic(&mut b, "box", ShapeDef::Box { half_extents: Vec3::new(0.05, 0.02, 0.01) }, m, Vec3::ZERO, Quat::IDENTITY);
    let mut w = world(b);
    w.state.set_body_velocity(&w.model, body, Vec3::ZERO, w0);
    (w, body)
}

fn momentum_and_energy(w: &mogbench::engine::World, body: u32) -> (Vec3, f32) {
    let i = body as usize;
    let r = mogbench::engine::Mat3::from_quat(w.state.body_rotation[i]);
    let inertia = r * w.model.body_inertia()[i] * r.transpose();
    let omega = w.state.body_angular_velocity[i];
    let l = inertia * omega;
    (l, 0.5 * omega.dot(l))
}

#[test]
fn a_free_box_spinning_near_its_intermediate_axis_keeps_its_angular_momentum_and_energy() {
    let (mut w, body) = spinning_box(Vec3::new(0.05, 5.0, 0.05));
    let (l0, e0) = momentum_and_energy(&w, body);
    let (mut worst_l, mut worst_e) = (0.0f32, 0.0f32);
    for _ in 0..steps_for(2.0) {
        w.step();
        let (l, e) = momentum_and_energy(&w, body);
        worst_l = worst_l.max((l - l0).length() / l0.length());
        worst_e = worst_e.max((e - e0).abs() / e0);
    }
    println!("over 2 s: |dL|/|L| at most {:.3} %, |dE|/E at most {:.3} %", 100.0 * worst_l, 100.0 * worst_e);
    assert!(worst_l < 0.01, "|dL|/|L| reached {worst_l}");
    assert!(worst_e < 0.01, "|dE|/E reached {worst_e}");
}

/// Euler's equations for a free body, I dw/dt = -w x I w in the body frame, by RK4 at 10 us:
/// the reference the step is checked against.
fn euler_rk4(inertia: Vec3, w0: Vec3, seconds: f32, mut each: impl FnMut(f32, Vec3)) {
    let rate = |w: Vec3| -w.cross(inertia * w) / inertia;
    let h = 1e-5f32;
    let mut w = w0;
    for k in 0..(seconds / h) as usize {
        let (a, b) = (rate(w), rate(w + 0.5 * h * rate(w)));
        let c = rate(w + 0.5 * h * b);
        let d = rate(w + h * c);
        w += h / 6.0 * (a + 2.0 * b + 2.0 * c + d);
        each((k + 1) as f32 * h, w);
    }
}

#[test]
fn a_box_spun_about_its_intermediate_axis_flips_at_the_period_of_eulers_equations() {
    // the tennis-racket effect: spin about y, nudged, reverses every half period
    let w0 = Vec3::new(0.05, 6.0, 0.05);
    let (mut w, body) = spinning_box(w0);
    let i = body as usize;
    let inertia = Vec3::new(w.model.body_inertia()[i].x_axis.x, w.model.body_inertia()[i].y_axis.y, w.model.body_inertia()[i].z_axis.z);
    let seconds = 8.0;
    // times at which the body-frame y spin changes sign
    let flips = |samples: &[(f32, f32)]| samples.windows(2).filter(|p| p[0].1.signum() != p[1].1.signum()).map(|p| p[1].0).collect::<Vec<f32>>();
    let mut reference = Vec::new();
    euler_rk4(inertia, w0, seconds, |t, w| reference.push((t, w.y)));
    let mut simulated = Vec::new();
    for _ in 0..steps_for(seconds) {
        w.step();
        let r = mogbench::engine::Mat3::from_quat(w.state.body_rotation[i]);
        simulated.push((w.state.time as f32, (r.transpose() * w.state.body_angular_velocity[i]).y));
    }
    let (expected, got) = (flips(&reference), flips(&simulated));
    println!("flips of the y spin: Euler's equations {expected:?}, simulated {got:?}");
    assert!(expected.len() >= 2, "the reference flips at least twice in {seconds} s: {expected:?}");
    assert!(got.len() >= 2, "the box flips: {got:?}");
    let period = |f: &[f32]| f[1] - f[0];
    let (p_ref, p_sim) = (period(&expected), period(&got));
    assert!((p_sim - p_ref).abs() < 0.1 * p_ref, "flip period {p_sim:.3} s against {p_ref:.3} s");
    assert!((got[0] - expected[0]).abs() < 0.1 * p_ref, "first flip at {:.3} s against {:.3} s", got[0], expected[0]);
}
