//! A step in which nothing moves (every dynamic body asleep, every kinematic body standing
//! still) skips the pipeline (`still_step` in `engine/src/step/mod.rs`); the states must be
//! what the full pipeline gives, to the bit, through falling asleep, staying asleep and being
//! woken again. A bin of twelve objects of every shape settles and sleeps beside a jointed
//! finger on a kinematic base (resting on its limit, as a hand's links rest); the base then
//! comes down into the objects, stops, and the world settles again.

mod common;

use common::*;
use mogbench::engine::{BodyDef, BodyKind, Frame, JointDef, JointKind, Quat, ShapeDef, Vec3, World};

fn scene() -> (World, u32) {
    let mut b = builder(true);
    let m = material(&mut b, "m", 0.6, 0.0);
    ground(&mut b, m);
    bin(&mut b, m, 0.3, 0.2, 0.1);
    let shapes = [
        cube(0.0175),
        ShapeDef::Sphere { radius: 0.0175 },
        ShapeDef::Cylinder { radius: 0.015, half_height: 0.03 },
        ShapeDef::Cone { radius: 0.0075, half_height: 0.0175 },
        ShapeDef::Capsule { radius: 0.01, half_height: 0.02 },
        ShapeDef::Ellipsoid { radii: Vec3::new(0.02, 0.015, 0.01) },
    ];
    for k in 0..12 {
        let at = Vec3::new(-0.1 + 0.04 * (k % 6) as f32, if k < 6 { -0.04 } else { 0.04 }, 0.04 + 0.01 * (k / 6) as f32);
        // tilted, but the ellipsoids flat: dropped on another axis one rocks for seconds
        let tilt = if k % 6 == 5 { Quat::IDENTITY } else { Quat::from_rotation_x(0.3 * k as f32) };
        dynamic(&mut b, &format!("o{k}"), shapes[k % 6].clone(), m, at, tilt);
    }
    let base = b.add_body(BodyDef::new("base", BodyKind::Kinematic, cube(0.01)).with_material(m).at(Vec3::new(0.0, 0.0, 0.2), Quat::IDENTITY));
    let finger = dynamic(&mut b, "finger", ShapeDef::Box { half_extents: Vec3::new(0.025, 0.008, 0.004) }, m, Vec3::new(0.035, 0.0, 0.2), Quat::IDENTITY);
    // about world y; gravity holds it on its lower limit
    let axis = Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    b.add_joint(
        JointDef::new("hinge", JointKind::Revolute, base, finger, Frame::new(Vec3::new(0.01, 0.0, 0.0), axis), Frame::new(Vec3::new(-0.025, 0.0, 0.0), axis))
            .with_limits(-0.3, 0.3),
    );
    (world(b), base)
}

#[test]
fn a_step_in_which_nothing_moves_leaves_the_state_as_the_full_pipeline_does() {
    let (mut shortcut, base) = scene();
    let (mut full, _) = scene();
    full.workspace.full_steps_when_still = true;
    let mut still = 0;
    for step in 0..steps_for(7.0) {
        let t = step as f32 * 0.002;
        // the base comes down 0.16 m into the bin over 1 s from t = 3 s, then stands
        let v = if (3.0..4.0).contains(&t) { Vec3::new(0.0, 0.0, -0.16) } else { Vec3::ZERO };
        for w in [&mut shortcut, &mut full] {
            w.state.set_body_velocity(&w.model, base, v, Vec3::ZERO);
        }
        if shortcut.state.awake_count(&shortcut.model) == 0 && v == Vec3::ZERO {
            still += 1;
        }
        shortcut.step();
        full.step();
        assert_eq!(format!("{:?}", shortcut.state), format!("{:?}", full.state), "step {step}");
    }
    // asleep before the base comes down and after it stops (0.9 s and 1.2 s when written)
    assert!(still > steps_for(1.0), "{still} still steps");
}
