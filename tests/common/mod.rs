//! Scene helpers shared by the physics tests.
#![allow(dead_code)]

use std::sync::Arc;

use mogbench::engine::{
    BodyDef, BodyKind, Frame, JointDef, JointKind, MassDef, MaterialDef, MaterialId, Model, ModelBuilder, Quat, Settings, ShapeDef, Vec3, World,
};

pub const G: f32 = 9.81;

pub fn builder(sleeping: bool) -> ModelBuilder {
    ModelBuilder::new(Settings { sleeping, ..Settings::default() })
}

pub fn material(b: &mut ModelBuilder, name: &str, friction: f32, restitution: f32) -> MaterialId {
    b.add_material(MaterialDef::new(name, friction, restitution))
}

/// The ground: a static half-space at z = 0.
pub fn ground(b: &mut ModelBuilder, m: MaterialId) -> u32 {
    b.add_body(BodyDef::new("ground", BodyKind::Static, ShapeDef::HalfSpace).with_material(m))
}

pub fn dynamic(b: &mut ModelBuilder, name: &str, shape: ShapeDef, m: MaterialId, position: Vec3, rotation: Quat) -> u32 {
    b.add_body(BodyDef::new(name, BodyKind::Dynamic, shape).with_material(m).at(position, rotation))
}

pub fn cube(half: f32) -> ShapeDef {
    ShapeDef::Box { half_extents: Vec3::splat(half) }
}

/// An open bin of four static walls 0.01 m thick around an inner floor `w` x `d`.
pub fn bin(b: &mut ModelBuilder, m: MaterialId, w: f32, d: f32, height: f32) {
    bin_at(b, m, "wall", 0.0, w, d, height);
}

/// `bin`'s walls (named `name_0` .. `name_3`) around an inner floor centred at (0, `y`).
pub fn bin_at(b: &mut ModelBuilder, m: MaterialId, name: &str, y: f32, w: f32, d: f32, height: f32) {
    let t = 0.005;
    let hz = 0.5 * height;
    let walls = [
        (Vec3::new(0.5 * w + t, y, hz), Vec3::new(t, 0.5 * d + 2.0 * t, hz)),
        (Vec3::new(-0.5 * w - t, y, hz), Vec3::new(t, 0.5 * d + 2.0 * t, hz)),
        (Vec3::new(0.0, y + 0.5 * d + t, hz), Vec3::new(0.5 * w, t, hz)),
        (Vec3::new(0.0, y - 0.5 * d - t, hz), Vec3::new(0.5 * w, t, hz)),
    ];
    for (k, (p, h)) in walls.into_iter().enumerate() {
        b.add_body(BodyDef::new(format!("{name}_{k}"), BodyKind::Static, ShapeDef::Box { half_extents: h }).with_material(m).at(p, Quat::IDENTITY));
    }
}

pub fn world(b: ModelBuilder) -> World {
    World::new(Arc::new(b.build().expect("model builds")))
}

pub fn model(b: ModelBuilder) -> Arc<Model> {
    Arc::new(b.build().expect("model builds"))
}

pub fn steps_for(seconds: f32) -> usize {
    (seconds / 0.002).round() as usize
}

/// A rod of length `len` hanging from a static anchor at (0, 0, 1) by a revolute joint about
/// world y at its top end, tilted by `start_angle`; returns the rod and the joint.
pub fn add_pendulum(b: &mut ModelBuilder, len: f32, start_angle: f32) -> (u32, u32) {
    let m = material(b, "m", 0.5, 0.0);
    let anchor = b.add_body(BodyDef::new("anchor", BodyKind::Static, cube(0.01)).with_material(m).at(Vec3::new(0.0, 0.0, 1.0), Quat::IDENTITY));
    let tilt = Quat::from_rotation_y(start_angle);
    let centre = Vec3::new(0.0, 0.0, 1.0) + tilt * Vec3::new(0.0, 0.0, -0.5 * len);
    let rod = b
        .add_body(BodyDef::new("rod", BodyKind::Dynamic, ShapeDef::Box { half_extents: Vec3::new(0.005, 0.005, 0.5 * len) }).with_material(m).at(centre, tilt));
    // joint frame z along world y: rotate z onto y
    let axis = Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    let frame_a = Frame::new(Vec3::ZERO, axis);
    let frame_b = Frame::new(Vec3::new(0.0, 0.0, 0.5 * len), axis);
    let j = b.add_joint(JointDef::new("pivot", JointKind::Revolute, anchor, rod, frame_a, frame_b));
    (rod, j)
}

/// The small-swing period of `add_pendulum`'s rod of length `len` (a physical pendulum about
/// its end): 2 pi sqrt(2 len / 3 g) [s].
pub fn rod_pendulum_period(len: f32) -> f32 {
    std::f32::consts::TAU * (2.0 * len / (3.0 * G)).sqrt()
}

/// The mean period between the first and the last of `crossings` (times of one direction's
/// crossings, as `downward_crossings` returns them) [s].
pub fn mean_period(crossings: &[f32]) -> f32 {
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f32
}

/// Steps `w` for `seconds` and returns the times joint `j`'s angle crossed zero going down,
/// interpolated inside the step; `each` sees the world after every step.
pub fn downward_crossings(w: &mut World, j: u32, seconds: f32, mut each: impl FnMut(&World)) -> Vec<f32> {
    let mut crossings = Vec::new();
    let mut prev = w.state.joint_position[j as usize];
    for _ in 0..steps_for(seconds) {
        w.step();
        let q = w.state.joint_position[j as usize];
        if prev > 0.0 && q <= 0.0 {
            crossings.push(w.state.time as f32 - 0.002 * q / (q - prev));
        }
        prev = q;
        each(w);
    }
    crossings
}

/// A prismatic joint "slide" from `a` to `b` along world x, anchored at `at_a` and `at_b` in
/// their frames, its motor capped at `motor_cap` [N] and its travel limited to +-`limit` [m].
pub fn slide_along_x(a: u32, b: u32, at_a: Vec3, at_b: Vec3, motor_cap: f32, limit: f32) -> JointDef {
    // frame z onto world x
    let along_x = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    JointDef::new("slide", JointKind::Prismatic, a, b, Frame::new(at_a, along_x), Frame::new(at_b, along_x)).with_motor(motor_cap).with_limits(-limit, limit)
}

/// A block on a frictionless floor pushed along +x by a pusher on a prismatic joint (motor
/// capped at `motor_cap`, limits +-0.2) into a static wall. The slide reads 0.1 at the start;
/// the pusher meets the block at 0.1625 and the block meets the wall at 0.19. Returns the
/// world, the joint, the pusher and the block.
pub fn piston(motor_cap: f32, pusher_mass: f32, block_mass: f32) -> (World, u32, u32, u32) {
    let mut b = builder(false);
    // a frictionless floor (geometric-mean rule: 0 with anything), grippy everything else
    let ice = material(&mut b, "ice", 0.0, 0.0);
    let m = material(&mut b, "m", 0.8, 0.0);
    ground(&mut b, ice);
    let base = b.add_body(BodyDef::new("base", BodyKind::Static, cube(0.01)).with_material(m).at(Vec3::new(-0.1, 0.0, 0.2), Quat::IDENTITY));
    b.add_body(
        BodyDef::new("wall", BodyKind::Static, ShapeDef::Box { half_extents: Vec3::new(0.005, 0.1, 0.1) })
            .with_material(m)
            .at(Vec3::new(0.1, 0.0, 0.1), Quat::IDENTITY),
    );
    let pusher = b.add_body(
        BodyDef::new("pusher", BodyKind::Dynamic, cube(0.02))
            .with_material(m)
            .with_mass(MassDef::Mass(pusher_mass))
            .at(Vec3::new(-0.05, 0.0, 0.021), Quat::IDENTITY),
    );
    let j = b.add_joint(slide_along_x(base, pusher, Vec3::new(0.0, 0.0, -0.179), Vec3::new(0.05, 0.0, 0.0), motor_cap, 0.2));
    let block = b.add_body(
        BodyDef::new("block", BodyKind::Dynamic, cube(0.0175))
            .with_material(m)
            .with_mass(MassDef::Mass(block_mass))
            .at(Vec3::new(0.05, 0.0, 0.0176), Quat::IDENTITY),
    );
    (world(b), j, pusher, block)
}
