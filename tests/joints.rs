//! Joints, motors, springs, limits and couplings against analytic answers.

mod common;

use common::*;
use mogbench::engine::{BodyDef, BodyKind, CouplingDef, Frame, JointDef, JointKind, MassDef, ModelBuilder, MotorCommand, Quat, ShapeDef, SpringDef, Vec3};

/// `common::add_pendulum` in a world of its own; returns the builder, the rod and the joint.
fn pendulum(len: f32, start_angle: f32) -> (ModelBuilder, u32, u32) {
    let mut b = builder(false);
    let (rod, j) = add_pendulum(&mut b, len, start_angle);
    (b, rod, j)
}

#[test]
fn physical_pendulum_has_period_two_pi_root_two_l_over_three_g() {
    let len = 0.2;
    let (b, _rod, j) = pendulum(len, 5f32.to_radians());
    let mut w = world(b);
    // times of downward zero crossings of the joint angle
    w.step();
    let start = w.state.joint_position[j as usize];
    let crossings = downward_crossings(&mut w, j, 4.0, |_| {});
    assert!(crossings.len() >= 3, "{crossings:?} (start angle {start})");
    let period = mean_period(&crossings);
    let expected = rod_pendulum_period(len);
    assert!((period - expected).abs() / expected < 0.02, "period {period} s, expected {expected} s");
    // the anchors stay together
    let model = w.model.clone();
    let rod_top = w.state.body_position(&model, 1) + w.state.body_rotation[1] * Vec3::new(0.0, 0.0, 0.5 * len);
    assert!((rod_top - Vec3::new(0.0, 0.0, 1.0)).length() < 1e-4, "joint drifted to {rod_top:?}");
}

#[test]
fn a_limit_stops_the_joint() {
    // released at 10 degrees with limits [-0.35, 0.05] rad: the rod is caught at the upper
    // limit, swings down and back against the lower limit, and stays between
    let (mut b, _rod, j) = pendulum(0.2, 10f32.to_radians());
    let limited = b.joint_mut(j).clone().with_limits(-0.35, 0.05);
    *b.joint_mut(j) = limited;
    let mut w = world(b);
    let (mut lowest, mut highest) = (f32::INFINITY, f32::NEG_INFINITY);
    for step in 0..steps_for(2.0) {
        w.step();
        let q = w.state.joint_position[j as usize];
        if step > 50 {
            highest = highest.max(q);
            lowest = lowest.min(q);
        }
    }
    assert!(highest < 0.05 + 0.005, "went past the upper limit: {highest}");
    assert!(lowest > -0.35 - 0.005, "went past the lower limit: {lowest}");
}

/// The Barrett finger case (issue 15): a thin link of `link_mass` on a revolute joint from a
/// kinematic palm turning about world z at `spin` rad/s, its motor (2 N m) driving it at
/// 3 rad/s into its upper limit and holding it there, for 10 s. Gives how far past the limit
/// it went [rad] and its largest joint speed over the last 8 s [rad/s]; panics if the world
/// diverges.
fn link_held_at_its_limit(spin: f32, link_mass: f32) -> (f32, f32) {
    const UPPER: f32 = 0.6;
    let mut b = builder(false);
    let m = material(&mut b, "m", 0.5, 0.0);
    let palm = b.add_body(
        BodyDef::new("palm", BodyKind::Kinematic, ShapeDef::Box { half_extents: Vec3::new(0.04, 0.04, 0.01) })
            .with_material(m)
            .at(Vec3::new(0.0, 0.0, 0.5), Quat::IDENTITY),
    );
    // 50 x 12 x 12 mm out along x from a hinge about y at the palm's edge: its inertia across
    // its length is nine times that along it
    let link = b.add_body(
        BodyDef::new("link", BodyKind::Dynamic, ShapeDef::Box { half_extents: Vec3::new(0.025, 0.006, 0.006) })
            .with_material(m)
            .with_mass(MassDef::Mass(link_mass))
            .at(Vec3::new(0.065, 0.0, 0.5), Quat::IDENTITY),
    );
    let axis = Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    let hinge =
        JointDef::new("hinge", JointKind::Revolute, palm, link, Frame::new(Vec3::new(0.04, 0.0, 0.0), axis), Frame::new(Vec3::new(-0.025, 0.0, 0.0), axis))
            .with_limits(-0.1, UPPER)
            .with_motor(2.0);
    let j = b.add_joint(hinge);
    let mut w = world(b);
    let model = w.model.clone();
    w.state.set_joint_motor(&model, j, MotorCommand::Velocity(3.0));
    let (mut overshoot, mut speed) = (0.0f32, 0.0f32);
    for step in 0..steps_for(10.0) {
        w.state.set_body_velocity(&model, palm, Vec3::ZERO, Vec3::new(0.0, 0.0, spin));
        w.step();
        assert!(w.state.status.is_running(), "spin {spin} rad/s, link {link_mass} kg: {}", w.state.status);
        overshoot = overshoot.max(w.state.joint_position[j as usize] - UPPER);
        if step > steps_for(2.0) {
            speed = speed.max(w.state.joint_velocity[j as usize].abs());
        }
    }
    (overshoot, speed)
}

#[test]
fn a_light_link_held_at_its_limit_on_a_spinning_palm_stays_still() {
    // before the lock rows turned with the joint frame, a spin of 0.5 rad/s or more blew the
    // 20 g link up within 0.3-1.5 s of reaching its limit
    for spin in [0.0, 0.5, 2.0, 10.0] {
        for link_mass in [0.02, 0.2] {
            let (overshoot, speed) = link_held_at_its_limit(spin, link_mass);
            // the soft limit yields under the motor's 2 N m in inverse proportion to the
            // link's inertia (0.046 rad at 20 g, 0.0047 rad at 200 g), the same at any spin
            assert!(overshoot < 0.001 / link_mass, "spin {spin} rad/s, link {link_mass} kg: {overshoot} rad past the limit");
            assert!(speed < 0.05, "spin {spin} rad/s, link {link_mass} kg: the joint still moves at {speed} rad/s");
        }
    }
}

#[test]
fn a_capped_motor_closes_at_its_speed_then_holds_at_its_cap() {
    let cap = 20.0;
    let (mut w, j, pusher, block) = piston(cap, 0.005, 0.05);
    let model = w.model.clone();
    w.state.set_joint_motor(&model, j, MotorCommand::Velocity(0.05));
    // free travel at the commanded speed
    w.run_for(0.2);
    let v = w.state.joint_velocity[j as usize];
    assert!((v - 0.05).abs() < 2e-3, "free speed {v}");
    // pinned: the block against the wall carries the motor's cap
    w.run_for(3.0);
    let force = w.state.pair_normal_force(&model, pusher, block);
    assert!((force - cap).abs() / cap < 0.05, "contact force {force} N, cap {cap} N");
    assert!((w.state.joint_motor_effort[j as usize] - cap).abs() / cap < 0.02);
    assert!(w.state.body_velocity[block as usize].length() < 1e-3);
}

#[test]
fn a_spring_sags_by_torque_over_stiffness() {
    // a horizontal rod held by a spring at a hinge about y: k q = m g L / 2
    let (len, k, mass) = (0.1f32, 2.0f32, 0.05f32);
    let mut b = builder(false);
    let m = material(&mut b, "m", 0.5, 0.0);
    let anchor = b.add_body(BodyDef::new("anchor", BodyKind::Static, cube(0.01)).with_material(m).at(Vec3::new(0.0, 0.0, 1.0), Quat::IDENTITY));
    let rod = b.add_body(
        BodyDef::new("rod", BodyKind::Dynamic, ShapeDef::Box { half_extents: Vec3::new(0.5 * len, 0.005, 0.005) })
            .with_material(m)
            .with_mass(MassDef::Mass(mass))
            .at(Vec3::new(0.5 * len, 0.0, 1.0), Quat::IDENTITY),
    );
    let axis = Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    let j = b.add_joint(
        JointDef::new("hinge", JointKind::Revolute, anchor, rod, Frame::new(Vec3::ZERO, axis), Frame::new(Vec3::new(-0.5 * len, 0.0, 0.0), axis))
            .with_spring(SpringDef { stiffness: k, damping: 0.02, max_effort: 10.0 }),
    );
    let mut w = world(b);
    w.run_for(3.0);
    let q = w.state.joint_position[j as usize];
    // rotating z onto y about x by -90 degrees: positive q about +y lowers +x, so q > 0 is down
    let torque = mass * G * 0.5 * len * q.cos();
    assert!((k * q.abs() - torque).abs() / torque < 0.02, "k q = {} vs m g L/2 cos q = {torque} (q = {q})", k * q);
    assert!((w.state.joint_spring_effort[j as usize].abs() - torque).abs() / torque < 0.02);
}

#[test]
fn a_coupling_holds_the_follower_at_its_ratio_and_slips_past_its_cap() {
    for (max_effort, expect_slip) in [(f32::INFINITY, false), (0.001, true)] {
        let mut b = builder(false);
        let m = material(&mut b, "m", 0.5, 0.0);
        let base = b.add_body(BodyDef::new("base", BodyKind::Static, cube(0.01)).with_material(m).at(Vec3::new(0.0, 0.0, 1.0), Quat::IDENTITY));
        let wheel = |name: &str, x: f32| {
            BodyDef::new(name, BodyKind::Dynamic, ShapeDef::Cylinder { radius: 0.02, half_height: 0.005 })
                .with_material(m)
                .at(Vec3::new(x, 0.0, 1.0), Quat::IDENTITY)
        };
        let w1 = b.add_body(wheel("driver", 0.1));
        let w2 = b.add_body(wheel("follower", 0.2));
        let j1 = b.add_joint(
            JointDef::new("j1", JointKind::Revolute, base, w1, Frame::new(Vec3::new(0.1, 0.0, 0.0), Quat::IDENTITY), Frame::IDENTITY).with_motor(1.0),
        );
        let j2 =
            b.add_joint(
                JointDef::new("j2", JointKind::Revolute, base, w2, Frame::new(Vec3::new(0.2, 0.0, 0.0), Quat::IDENTITY), Frame::IDENTITY)
                    .with_spring(SpringDef { stiffness: 0.05, damping: 0.0, max_effort: 1.0 }),
            );
        b.add_coupling(CouplingDef { name: "gear".into(), driver: j1, follower: j2, ratio: 0.5, offset: 0.0, max_effort });
        let mut w = world(b);
        let model = w.model.clone();
        w.state.set_joint_motor(&model, j1, MotorCommand::Position { target: 1.0, max_speed: 2.0 });
        w.run_for(2.0);
        let (q1, q2) = (w.state.joint_position[j1 as usize], w.state.joint_position[j2 as usize]);
        assert!((q1 - 1.0).abs() < 0.01, "driver at {q1}");
        if expect_slip {
            // the follower's spring (0.05 N m/rad) beats a 0.001 N m coupling: it stays near 0
            assert!(q2.abs() < 0.05, "slipping coupling still dragged the follower to {q2}");
        } else {
            assert!((q2 - 0.5 * q1).abs() < 0.01, "follower at {q2}, expected {}", 0.5 * q1);
        }
    }
}

#[test]
fn a_link_asleep_at_its_limit_keeps_the_impulses_that_hold_it() {
    // a 50 g link out along x from a hinge about y on a still kinematic palm: gravity holds it
    // on its lower limit, at m g L / 2 about the hinge; the world may sleep
    let (half_len, mass, g) = (0.025f32, 0.05f32, 9.81f32);
    let mut b = builder(true);
    let m = material(&mut b, "m", 0.5, 0.0);
    let palm = b.add_body(BodyDef::new("palm", BodyKind::Kinematic, cube(0.01)).with_material(m).at(Vec3::new(0.0, 0.0, 0.5), Quat::IDENTITY));
    let link = b.add_body(
        BodyDef::new("link", BodyKind::Dynamic, ShapeDef::Box { half_extents: Vec3::new(half_len, 0.006, 0.006) })
            .with_material(m)
            .with_mass(MassDef::Mass(mass))
            .at(Vec3::new(0.01 + half_len, 0.0, 0.5), Quat::IDENTITY),
    );
    // joint z along world -y: a positive angle lifts the link, and the lower limit (0) holds it
    let axis = Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
    let hinge =
        JointDef::new("hinge", JointKind::Revolute, palm, link, Frame::new(Vec3::new(0.01, 0.0, 0.0), axis), Frame::new(Vec3::new(-half_len, 0.0, 0.0), axis))
            .with_limits(0.0, 1.0);
    let j = b.add_joint(hinge) as usize;
    let mut w = world(b);
    let model = w.model.clone();
    let mut slept = None;
    for _ in 0..steps_for(3.0) {
        w.step();
        if slept.is_none() && w.state.awake_count(&model) == 0 {
            slept = Some((w.state.joint_impulses[j], w.state.joint_position[j]));
        }
    }
    let (impulses, position) = slept.expect("the link falls asleep within 3 s");
    // the limit carries the link's weight about the hinge: m g L / 2 per second of sub-step
    let h = model.settings().substep_dt();
    let torque = impulses.lower / h;
    let expected = mass * g * half_len;
    assert!((torque - expected).abs() / expected < 0.05, "limit torque {torque} N m, expected {expected} N m");
    // asleep, nothing solves the joint again: it keeps what held it, bit for bit (a joint
    // solved between two fixed bodies relaxed its soft rows' impulses towards zero, so the
    // link woke held by less than its weight), and reads still
    for _ in 0..steps_for(2.0) {
        w.step();
        assert_eq!(w.state.joint_impulses[j], impulses);
        assert_eq!(w.state.joint_position[j], position);
        assert_eq!(w.state.joint_velocity[j], 0.0);
    }
    // woken, it is held on its limit from the first sub-step
    w.state.wake(&model, link);
    let mut lowest = f32::INFINITY;
    for _ in 0..steps_for(0.2) {
        w.step();
        lowest = lowest.min(w.state.joint_position[j]);
    }
    assert!(lowest > -1e-3, "woken, the link sagged {lowest} rad past its limit");
}
