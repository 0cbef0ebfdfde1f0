//! Rolling resistance (`solver::rolling`): a ball on a slope stays where it is put while the
//! slope is below the rolling angle, tan(theta) < b / r, and rolls beyond it; with no
//! resistance it rolls on any slope.

mod common;

use common::*;
use mogbench::engine::{BodyDef, BodyKind, MaterialDef, Quat, ShapeDef, Vec3};

const R: f32 = 0.0175;

/// How far a ball of radius R set on a plane tilted by `slope` [rad] about x, with rolling
/// resistance `lever` [m] on the plane, travels in `seconds` [m].
fn travel(slope: f32, lever: f32, seconds: f32) -> f32 {
    let mut b = builder(false);
    let m = b.add_material(MaterialDef { rolling: lever, ..MaterialDef::new("m", 0.8, 0.0) });
    let tilt = Quat::from_rotation_x(slope);
    // a thick static slab as the slope, its top face through the origin
    b.add_body(
        BodyDef::new("slope", BodyKind::Static, ShapeDef::Box { half_extents: Vec3::new(1.0, 1.0, 0.05) })
            .with_material(m)
            .at(tilt * Vec3::new(0.0, 0.0, -0.05), tilt),
    );
    let start = tilt * Vec3::new(0.0, 0.0, R);
    let ball = dynamic(&mut b, "ball", ShapeDef::Sphere { radius: R }, m, start, Quat::IDENTITY);
    let mut w = world(b);
    for _ in 0..steps_for(seconds) {
        w.step();
    }
    assert!(w.state.status.is_running());
    (w.state.body_position(&w.model, ball) - start).length()
}

#[test]
fn a_ball_rests_on_a_slope_below_the_rolling_angle_and_rolls_above_it() {
    let lever = 2e-4;
    let critical = (lever / R).atan();
    let below = travel(0.5 * critical, lever, 2.0);
    let above = travel(2.0 * critical, lever, 2.0);
    let free = travel(0.5 * critical, 0.0, 2.0);
    println!(
        "slope {:.2} deg: {below:.2e} m; {:.2} deg: {above:.3} m; no resistance at {:.2} deg: {free:.3} m",
        0.5 * critical.to_degrees(),
        2.0 * critical.to_degrees(),
        0.5 * critical.to_degrees()
    );
    assert!(below < 2e-4, "below the rolling angle the ball crept {below} m");
    // beyond it: rolling under g sin(theta) less the resisting torque, (5/7) g (sin - b/r cos)
    let g_eff = 5.0 / 7.0 * G * ((2.0 * critical).sin() - lever / R * (2.0 * critical).cos());
    let expected = 0.5 * g_eff * 4.0;
    assert!((above - expected).abs() < 0.25 * expected, "rolled {above} m, expected about {expected} m");
    let g_free = 5.0 / 7.0 * G * (0.5 * critical).sin();
    assert!((free - 0.5 * g_free * 4.0).abs() < 0.25 * 0.5 * g_free * 4.0, "a free ball rolled {free} m");
}

/// A ball spun about the vertical on a floor with rolling resistance b slows at the rate the
/// patch's torque b m g gives against its inertia (2/5) m r^2, and stops; without it, it
/// spins on.
#[test]
fn a_spinning_ball_slows_at_b_g_over_two_fifths_r_squared() {
    let spin_after = |lever: f32, seconds: f32| {
        let mut b = builder(false);
        let m = b.add_material(MaterialDef { rolling: lever, ..MaterialDef::new("m", 0.8, 0.0) });
        ground(&mut b, m);
        let ball = dynamic(&mut b, "ball", ShapeDef::Sphere { radius: R }, m, Vec3::new(0.0, 0.0, R), Quat::IDENTITY);
        let mut w = world(b);
        // settle onto the floor, then spin
        for _ in 0..steps_for(0.1) {
            w.step();
        }
        let model = w.model.clone();
        w.state.set_body_velocity(&model, ball, Vec3::ZERO, Vec3::new(0.0, 0.0, 10.0));
        for _ in 0..steps_for(seconds) {
            w.step();
        }
        w.state.body_angular_velocity[ball as usize].z
    };
    let lever = 2e-4;
    let decel = lever * G / (0.4 * R * R);
    let at = spin_after(lever, 0.3);
    let expected = 10.0 - decel * 0.3;
    println!("spin after 0.3 s: {at:.2} rad/s, expected {expected:.2} (deceleration {decel:.1} rad/s^2)");
    assert!((at - expected).abs() < 0.1 * 10.0, "{at} rad/s against {expected}");
    assert!(spin_after(lever, 1.0).abs() < 0.05, "it stops");
    assert!(spin_after(0.0, 1.0) > 9.5, "without resistance it spins on");
}
