//! A light pad pressing hard (issue 15): a 10 g pad on a prismatic joint of a heavy carriage,
//! itself fixed to a kinematic base, squeezes a 35 mm cube against a wall with 100 N. This is
//! a fingertip on a hand: grams of link against tens of newtons.
//!
//! By default a contact's softness scales with the pair's effective mass, so it settles at an
//! overlap of about F / (m_eff w^2) (w: `contact_hertz`): 0.47 mm with a 1 kg pad, 0.86 mm
//! with 100 g, and the 10 g pad (8 g against the cube) sank through the cube to the wall; more
//! sub-steps did not change it (4 to 32: the same overlaps). A floor on the stiffness of every
//! contact held the pad but shook stacks and kept piles awake (`tests/physics_piles.rs`: 5e5
//! N/m shook a stack of ten 35 mm cubes by 1.07 mm). So the stiffness belongs to the pad's
//! material (`MaterialDef::stiffness`), as a rubber pad's is its own: the pad's contacts alone
//! are that stiff, and the cube against the wall keeps the default softness.
//!
//! Run with one pad material without a stiffness, the test fails as described; the pad's
//! `PAD_STIFFNESS` is a rubber pad's order of magnitude (E A / t = 5 MPa x 20 x 20 mm / 4 mm,
//! 5e5 N/m [assumption: E and t]).

mod common;

use common::*;
use mogbench::engine::{BodyDef, BodyKind, Frame, JointDef, JointKind, MassDef, MaterialDef, MotorCommand, Quat, ShapeDef, Vec3};

const PRESS: f32 = 100.0;
/// the wall's face [m]
const WALL_FACE: f32 = 0.095;
const HALF_CUBE: f32 = 0.0175;
const HALF_PAD: f32 = 0.0025;
/// the pad material's contact stiffness [N/m]
const PAD_STIFFNESS: f32 = 5e5;

struct Pressed {
    /// the pad's largest offset off its slide axis [m]
    joint_error: f32,
    /// deepest overlap of any contact [m]
    penetration: f32,
    /// the largest speed of the pad or the cube [m/s]
    speed: f32,
    /// the wall's push on the cube, the least and the most [N]
    wall_force: (f32, f32),
}

/// Presses for `seconds` after a second to close; measures over the pressing.
fn press(pad_mass: f32, carriage_mass: f32, seconds: f32) -> Pressed {
    let mut b = builder(false);
    let m = material(&mut b, "m", 0.6, 0.0);
    let rubber = b.add_material(MaterialDef { stiffness: PAD_STIFFNESS, ..MaterialDef::new("pad", 0.6, 0.0) });
    ground(&mut b, m);
    let wall = b.add_body(
        BodyDef::new("wall", BodyKind::Static, ShapeDef::Box { half_extents: Vec3::new(0.005, 0.1, 0.1) })
            .with_material(m)
            .at(Vec3::new(WALL_FACE + 0.005, 0.0, 0.1), Quat::IDENTITY),
    );
    let z = HALF_CUBE + 0.0005;
    let base = b.add_body(BodyDef::new("base", BodyKind::Kinematic, cube(0.01)).with_material(m).at(Vec3::new(-0.05, 0.0, z + 0.06), Quat::IDENTITY));
    let carriage = b.add_body(
        BodyDef::new("carriage", BodyKind::Dynamic, cube(0.015))
            .with_material(m)
            .with_mass(MassDef::Mass(carriage_mass))
            .at(Vec3::new(-0.05, 0.0, z + 0.035), Quat::IDENTITY),
    );
    b.add_joint(JointDef::new("mount", JointKind::Fixed, base, carriage, Frame::new(Vec3::new(0.0, 0.0, -0.025), Quat::IDENTITY), Frame::IDENTITY));
    // the pad hangs 35 mm below the carriage and slides along world x, starting 5 mm from the cube
    let pad_at = Vec3::new(WALL_FACE - 2.0 * HALF_CUBE - 0.005 - HALF_PAD, 0.0, z);
    let pad = b.add_body(
        BodyDef::new("pad", BodyKind::Dynamic, ShapeDef::Box { half_extents: Vec3::new(HALF_PAD, 0.01, 0.01) })
            .with_material(rubber)
            .with_mass(MassDef::Mass(pad_mass))
            .at(pad_at, Quat::IDENTITY),
    );
    let slide = b.add_joint(slide_along_x(carriage, pad, Vec3::new(pad_at.x + 0.05, 0.0, -0.035), Vec3::ZERO, PRESS, 0.05));
    let block = b.add_body(
        BodyDef::new("cube", BodyKind::Dynamic, cube(HALF_CUBE))
            .with_material(m)
            .at(Vec3::new(WALL_FACE - HALF_CUBE - 0.0002, 0.0, HALF_CUBE + 0.0001), Quat::IDENTITY),
    );
    let mut w = world(b);
    let model = w.model.clone();
    w.state.set_joint_motor(&model, slide, MotorCommand::Velocity(0.05));
    let mut out = Pressed { joint_error: 0.0, penetration: 0.0, speed: 0.0, wall_force: (f32::INFINITY, 0.0) };
    for step in 0..steps_for(1.0 + seconds) {
        w.step();
        assert!(w.state.status.is_running(), "pad {pad_mass} kg, carriage {carriage_mass} kg: {}", w.state.status);
        if step < steps_for(1.0) {
            continue;
        }
        let (c, p) = (w.state.body_position(&model, carriage), w.state.body_position(&model, pad));
        out.joint_error = out.joint_error.max(Vec3::new(0.0, p.y - c.y, p.z - (c.z - 0.035)).length());
        out.penetration = out.penetration.max(w.state.max_penetration());
        out.speed = out.speed.max(w.state.body_velocity[pad as usize].length()).max(w.state.body_velocity[block as usize].length());
        let f = w.state.pair_normal_force(&model, wall, block);
        out.wall_force = (out.wall_force.0.min(f), out.wall_force.1.max(f));
    }
    out
}

#[test]
fn a_ten_gram_pad_presses_a_cube_against_a_wall_with_100_n_and_holds_still() {
    for carriage_mass in [1.0, 10.0] {
        let r = press(0.01, carriage_mass, 5.0);
        let what = format!("10 g pad, {carriage_mass} kg carriage");
        assert!(r.joint_error < 0.0002, "{what}: the pad strays {:.3} mm off its slide", r.joint_error * 1e3);
        assert!(r.penetration < 0.0005, "{what}: {:.3} mm of overlap", r.penetration * 1e3);
        assert!(r.speed < 0.001, "{what}: moves at {:.2} mm/s", r.speed * 1e3);
        assert!(r.wall_force.0 > 0.9 * PRESS && r.wall_force.1 < 1.1 * PRESS, "{what}: the wall pushes {:?} N", r.wall_force);
    }
}
