//! The hand models against what they must do (issue 3): grip force, friction-limited
//! holding, closing times, the Barrett breakaway, SoftHand adaptive closing, and a stable
//! squeeze. Every test steps the engine at dt = 2 ms with the default sub-steps.

use std::sync::Arc;

use engine::model::PairMaterial;
use engine::{step, BodyDef, BodyId, BodyKind, MassDef, MaterialDef, MaterialId, Model, ModelBuilder, Quat, Settings, ShapeDef, State, Vec3, Workspace};
use scenarios::hands::{Grip, HandBodies, HandController, HandParams, Opening};

const G: f32 = 9.81;

/// A world being built: settings, a floor, and its material.
struct Scene {
    builder: ModelBuilder,
    material: MaterialId,
}

impl Scene {
    fn new(settings: Settings, friction: f32) -> Scene {
        let mut builder = ModelBuilder::new(settings);
        let material = builder.add_material(MaterialDef::new("object", friction, 0.0));
        builder.add_body(BodyDef::new("floor", BodyKind::Static, ShapeDef::HalfSpace).with_material(material));
        Scene { builder, material }
    }

    fn object(&mut self, name: &str, shape: ShapeDef, mass: f32, position: Vec3) -> BodyId {
        self.builder
            .add_body(BodyDef::new(name, BodyKind::Dynamic, shape).with_material(self.material).with_mass(MassDef::Mass(mass)).at(position, Quat::IDENTITY))
    }

    fn hand(&mut self, model: &str, tcp: Vec3, rotation: Quat) -> HandBodies {
        HandParams::builtin(model).unwrap().add_to(&mut self.builder, tcp, rotation, 1_000)
    }

    fn build(self, hand: HandBodies) -> Sim {
        let model = Arc::new(self.builder.build().expect("model builds"));
        let state = State::new(&model);
        let hand = Arc::new(hand);
        Sim { controller: HandController::new(hand.clone()), hand, model, state, ws: Workspace::new() }
    }
}

struct Sim {
    model: Arc<Model>,
    state: State,
    ws: Workspace,
    hand: Arc<HandBodies>,
    controller: HandController,
}

impl Sim {
    /// One step with the controller; its status.
    fn step(&mut self) -> Grip {
        let status = self.controller.before_step(&self.model, &mut self.state);
        step(&self.model, &mut self.state, &mut self.ws);
        assert!(self.state.status.is_running(), "diverged: {}", self.state.status);
        status.grip
    }

    fn run(&mut self, seconds: f32) {
        for _ in 0..steps(seconds) {
            self.step();
        }
    }

    /// Steps until the grip is no longer closing (at most `limit` s); the time it took [s].
    fn close_until_done(&mut self, limit: f32) -> (f32, Grip) {
        let start = self.state.time;
        for _ in 0..steps(limit) {
            let grip = self.step();
            if grip != Grip::Closing {
                return ((self.state.time - start) as f32, grip);
            }
        }
        panic!("still closing after {limit} s");
    }

    /// Moves the TCP by `offset` with the arm's default limits and steps until it arrives.
    fn move_by(&mut self, offset: Vec3) {
        self.move_by_with(offset, None);
    }

    /// `move_by` with a different acceleration [m/s^2].
    fn move_by_with(&mut self, offset: Vec3, acceleration: Option<f32>) {
        let (p, _) = self.hand.tcp_pose(&self.model, &self.state);
        let mut limits = self.hand.params.arm_limits();
        if let Some(a) = acceleration {
            limits.acceleration = a;
        }
        let (_, end) = self.controller.move_to(p + offset, None, Some(limits), 0.0).unwrap();
        while (self.state.time as f32) < end {
            self.step();
        }
    }

    /// The eight corners of link `name`'s box, world [m].
    fn link_corners(&self, name: &str) -> [Vec3; 8] {
        let i = self.hand.link(name).unwrap_or_else(|| panic!("no link {name}")).body as usize;
        let (c, r, h) = (self.state.body_position(&self.model, i as BodyId), self.state.body_rotation[i], self.model.body_shape()[i].local_half_extents);
        std::array::from_fn(|k| c + r * (h * Vec3::new([-1.0, 1.0][k & 1], [-1.0, 1.0][(k >> 1) & 1], [-1.0, 1.0][k >> 2])))
    }

    fn z(&self, body: BodyId) -> f32 {
        self.state.body_position(&self.model, body).z
    }

    fn joint(&self, name: &str) -> (f32, f32, f32) {
        let r = HandBodies::joint_reading(&self.state, self.hand.joint(name).unwrap_or_else(|| panic!("no joint {name}")));
        (r.position, r.velocity, r.effort)
    }
}

fn steps(seconds: f32) -> usize {
    (seconds / 0.002).round() as usize
}

fn cube(half: f32) -> ShapeDef {
    ShapeDef::Box { half_extents: Vec3::splat(half) }
}

fn robotiq(p: &HandParams) -> &scenarios::hands::RobotiqParams {
    match p {
        HandParams::Robotiq2f85(r) => r,
        _ => unreachable!(),
    }
}

// ----------------------------------------------------------------------------------------
// Robotiq 2F-85

/// A 35 mm cube of `mass` on the floor, the gripper's TCP at its centre (pads 6 mm above the
/// floor), pad-cube friction `mu`.
fn robotiq_on_cube(mass: f32, mu: f32) -> (Sim, BodyId) {
    let mut s = Scene::new(Settings::default(), 0.5);
    let c = s.object("cube", cube(0.0175), mass, Vec3::new(0.0, 0.0, 0.0175));
    let hand = s.hand("robotiq_2f85", Vec3::new(0.0, 0.0, 0.025), Quat::IDENTITY);
    s.builder.set_material_pair(hand.materials[0], s.material, PairMaterial::new(mu, 0.0));
    (s.build(hand), c)
}

#[test]
fn robotiq_pads_press_with_the_grip_force() {
    for force in [20.0f32, 60.0, 120.0] {
        let (mut sim, c) = robotiq_on_cube(0.05, 1.0);
        sim.controller.close(Some(force)).unwrap();
        let (_, grip) = sim.close_until_done(2.0);
        assert_eq!(grip, Grip::Stalled, "F = {force}: the pads stall on the cube");
        sim.run(1.0);
        let pads: Vec<BodyId> = sim.hand.links.iter().map(|l| l.body).collect();
        for &pad in &pads {
            let n = sim.state.pair_normal_force(&sim.model, pad, c);
            assert!((n - force).abs() < 0.1 * force, "F = {force} N: a pad presses with {n} N");
        }
        // each slide's motor is at its cap: the grip force, not half of it
        let (_, _, effort) = sim.joint("slide_left");
        assert!((effort - force).abs() < 0.02 * force, "slide effort {effort} N for F = {force} N");
        // the soft contact gives way in proportion to the force over the pair's effective mass
        // (here 1/(1/0.1 + 1/0.05) kg): 0.5 mm at 60 N, about 1 mm at 120 N
        let penetration = sim.state.max_penetration();
        println!("F = {force} N: pad force within 10 %, penetration {penetration:.2e} m");
        assert!(penetration < 1e-4 + force * 1e-5, "F = {force} N: penetration {penetration} m");
    }
}

/// Closes with F on a cube of `mass`, lifts it 0.1 m and holds 3 s; whether it is still in
/// the hand. The lift accelerates at 0.1 m/s^2, so the friction needed is m (g + 0.1), 1 %
/// above the hold's m g.
fn robotiq_holds(mass: f32, force: f32, mu: f32) -> bool {
    let (mut sim, c) = robotiq_on_cube(mass, mu);
    sim.controller.close(Some(force)).unwrap();
    sim.close_until_done(2.0);
    sim.move_by_with(Vec3::new(0.0, 0.0, 0.1), Some(0.1));
    sim.run(3.0);
    let tcp = sim.hand.tcp_pose(&sim.model, &sim.state).0.z;
    (sim.z(c) - tcp).abs() < 0.01
}

#[test]
fn robotiq_holds_a_cube_exactly_while_two_mu_f_exceeds_m_g() {
    let (force, mu) = (20.0f32, 0.5f32);
    let threshold = 2.0 * mu * force / G;
    // clearly above and clearly below
    assert!(robotiq_holds(0.6 * threshold, force, mu), "a cube of 0.6 x 2 mu F / g slipped");
    assert!(!robotiq_holds(1.4 * threshold, force, mu), "a cube of 1.4 x 2 mu F / g was held");
    // bisection between them: five halvings locate the threshold to 2.5 %
    let (mut held, mut slipped) = (0.6 * threshold, 1.4 * threshold);
    for _ in 0..5 {
        let m = 0.5 * (held + slipped);
        if robotiq_holds(m, force, mu) {
            held = m;
        } else {
            slipped = m;
        }
    }
    let found = 0.5 * (held + slipped);
    println!("holding threshold {found:.3} kg, 2 mu F / g = {threshold:.3} kg");
    assert!((found - threshold).abs() < 0.15 * threshold, "threshold {found} kg, expected {threshold} kg within 15 %");
}

// ----------------------------------------------------------------------------------------
// closing times

#[test]
fn closing_on_nothing_takes_the_published_time() {
    let cases: [(&str, Option<f32>, f32); 4] = [
        // Robotiq: the full 85 mm at the set speed (manual: 20-150 mm/s)
        ("robotiq_2f85", Some(0.150), 0.085 / 0.150),
        ("robotiq_2f85", Some(0.040), 0.085 / 0.040),
        // Barrett: ~1.0 s open to close [unverified datasheet figure]
        ("barrett_bh8", None, 1.0),
        // SoftHand: ~1.1 s [unverified qb SoftHand Research figure]
        ("softhand2", None, 1.1),
    ];
    for (model, speed, published) in cases {
        let mut s = Scene::new(Settings::default(), 0.5);
        let hand = s.hand(model, Vec3::new(0.0, 0.0, 0.5), Quat::IDENTITY);
        let mut sim = s.build(hand);
        sim.controller.close_with(None, speed).unwrap();
        let (t, grip) = sim.close_until_done(5.0);
        println!("{model} speed {speed:?}: closed on nothing in {t:.3} s (published {published:.3} s)");
        assert_eq!(grip, Grip::ClosedOnNothing, "{model}");
        assert!((t - published).abs() < 0.1 * published, "{model}: closing took {t} s, published {published} s");
    }
}

#[test]
fn closing_on_nothing_ends_at_the_joint_limits() {
    for model in ["robotiq_2f85", "barrett_bh8"] {
        let mut s = Scene::new(Settings::default(), 0.5);
        let hand = s.hand(model, Vec3::new(0.0, 0.0, 0.5), Quat::IDENTITY);
        let mut sim = s.build(hand);
        sim.controller.close(None).unwrap();
        sim.close_until_done(5.0);
        sim.run(0.2);
        for j in &sim.hand.joints {
            if j.name.starts_with("spread") {
                continue;
            }
            let (q, _, _) = sim.joint(&j.name);
            let (_, upper) = sim.model.joints()[j.id as usize].limits.unwrap();
            assert!((q - upper).abs() < 0.03 * upper.max(0.05), "{model}: {} at {q}, its limit is {upper}", j.name);
        }
    }
}

/// The SoftHand-2's thumb opposes the fingers along the palm's length (TCP y): halfway
/// through a close on nothing its tip is on the wrist side, below the palm, while the
/// fingertips are out along +y; closed, thumb tip and index/middle fingertips meet near the
/// TCP. An object under the palm is then squeezed between thumb and fingers, not swept out.
#[test]
fn softhand_thumb_comes_from_the_wrist_side_to_meet_the_fingertips() {
    let tcp = Vec3::new(0.0, 0.0, 0.5);
    let mut s = Scene::new(Settings::default(), 0.5);
    let hand = s.hand("softhand2", tcp, Quat::IDENTITY);
    let mut sim = s.build(hand);
    let at = |sim: &Sim, name: &str| sim.state.body_position(&sim.model, sim.hand.link(name).unwrap().body) - tcp;
    sim.controller.close(None).unwrap();
    sim.run(0.6);
    let (thumb, index) = (at(&sim, "thumb_distal"), at(&sim, "index_distal"));
    assert!(thumb.y < -0.03 && thumb.z < 0.0, "thumb halfway: {thumb:?}");
    assert!(index.y > 0.04, "index halfway: {index:?}");
    sim.close_until_done(5.0);
    sim.run(0.2);
    let thumb = at(&sim, "thumb_distal");
    let fingers = (at(&sim, "index_distal") + at(&sim, "middle_distal")) * 0.5;
    println!("closed: thumb {thumb:?}, index and middle {fingers:?}");
    assert!(thumb.distance(fingers) < 0.045 && thumb.y < fingers.y, "closed: thumb {thumb:?}, fingertips {fingers:?}");
}

// ----------------------------------------------------------------------------------------
// Barrett BH8: breakaway

#[test]
fn barrett_inner_link_stops_on_a_sphere_and_the_outer_link_wraps_it() {
    let p = HandParams::builtin("barrett_bh8").unwrap();
    let HandParams::BarrettBh8(bp) = &p else { unreachable!() };
    let g = &bp.geometry;
    // a fixed 40 mm sphere in front of finger 3's inner link: it touches 45 mm out along the
    // link when the link has turned 30 degrees
    let (r, s_touch, q_touch) = (0.02f32, 0.045f32, 30f32.to_radians());
    let tcp = Vec3::new(0.0, 0.0, 0.4);
    let j3 = tcp + Vec3::new(0.0, g.finger_radius, bp.tcp_depth() - g.joint_height);
    let dir = Vec3::new(0.0, q_touch.cos(), -q_touch.sin());
    let inward = Vec3::new(0.0, -q_touch.sin(), -q_touch.cos());
    let centre = j3 + s_touch * dir + (r + g.link_half_thickness + 0.001) * inward;
    let mut s = Scene::new(Settings::default(), 0.5);
    s.builder.add_body(BodyDef::new("sphere", BodyKind::Static, ShapeDef::Sphere { radius: r }).with_material(s.material).at(centre, Quat::IDENTITY));
    let hand = s.hand("barrett_bh8", tcp, Quat::IDENTITY);
    let mut sim = s.build(hand);
    sim.controller.close(None).unwrap();

    // the joint readings over the closing
    let mut trace = Vec::new();
    let grip = loop {
        let grip = sim.step();
        trace.push((sim.state.time as f32, sim.joint("f3_proximal"), sim.joint("f3_distal")));
        if grip != Grip::Closing || trace.len() > steps(3.0) {
            break grip;
        }
    };
    assert_eq!(grip, Grip::Stalled, "finger 3 is on the sphere");

    // the inner link stopped on the sphere, well before its limit, pushing at the breakaway
    let d = &bp.drive;
    let stop = trace.iter().position(|(_, (q, v, _), _)| *q > 0.2 && v.abs() < d.stall_speed).expect("the proximal link stops");
    let (t_stop, (q_stop, _, effort_stop), (q3_stop, _, _)) = trace[stop];
    assert!((q_stop - q_touch).abs() < 0.15, "the inner link stopped at {q_stop} rad, the sphere is at {q_touch}");
    assert!(effort_stop > 0.9 * d.breakaway_torque, "stopped with {effort_stop} N m, breakaway {}", d.breakaway_torque);
    // after it, the proximal stays put while the distal goes on turning: the breakaway
    let (t_end, (q_end, _, _), (q3_end, _, effort3_end)) = *trace.last().unwrap();
    println!("breakaway: proximal stopped at {q_stop:.3} rad at t = {t_stop:.3} s; distal {q3_stop:.3} -> {q3_end:.3} rad by t = {t_end:.3} s");
    assert!((q_end - q_stop).abs() < 0.02, "the proximal link moved on from {q_stop} to {q_end}");
    assert!(q3_end > q3_stop + 0.3, "the distal link did not wrap: {q3_stop} -> {q3_end} rad");
    // and stalled on the sphere, short of its own limit, at the fingertip torque
    assert!(q3_end < d.distal_max - 0.02, "the distal link reached its limit {q3_end}: it missed the sphere");
    let cap = d.fingertip_force * g.distal_length;
    assert!((effort3_end - cap).abs() < 0.05 * cap, "distal effort {effort3_end}, cap {cap}");
    // fingers 1 and 2 touched nothing and closed to their limits
    for f in ["f1", "f2"] {
        let (q, _, _) = sim.joint(&format!("{f}_proximal"));
        assert!(q > d.proximal_max - 0.05, "{f} proximal at {q}");
    }
    // tactile: finger 3's links feel the sphere, the palm nothing
    let f3 = sim.hand.links.iter().position(|l| l.name == "f3_proximal").unwrap();
    assert!(sim.hand.link_force(&sim.model, &sim.state, f3) > 1.0);
    assert!(sim.hand.fingertip_forces(&sim.model, &sim.state)[2] > 1.0, "finger 3's fingertip touches the sphere");
    assert_eq!(sim.hand.palm_force(&sim.model, &sim.state), 0.0);
}

/// The tripod opening (`Opening::Tripod`, the lab's 120-degree pre-grasp): at a spread of 60
/// degrees the three closing lines meet Aw cot(60) from the palm axis towards finger 3, and
/// the three fingertips open to the same distance from there. Opened alike, finger 3's tip
/// stands 43 mm nearer that point than the others' and reaches an object there first.
#[test]
fn barrett_tripod_opening_stands_the_fingertips_equally_far_from_where_they_close_to() {
    let p = HandParams::builtin("barrett_bh8").unwrap();
    let HandParams::BarrettBh8(bp) = &p else { unreachable!() };
    let spread = 60f32.to_radians();
    let meeting = glam::Vec2::new(0.0, bp.geometry.knuckle_offset / spread.tan());
    // each fingertip's nearest corner to the meeting point, in the plane [m]
    let reach = |opening: Opening| -> Vec<f32> {
        let mut s = Scene::new(Settings { gravity: Vec3::ZERO, ..Settings::default() }, 0.5);
        let hand = s.hand("barrett_bh8", Vec3::new(0.0, 0.0, 0.4), Quat::IDENTITY);
        let mut sim = s.build(hand);
        sim.controller.set_spread(spread).unwrap();
        sim.run(1.0);
        sim.controller.open(opening).unwrap();
        sim.run(1.5);
        assert_eq!(sim.step(), Grip::Open);
        ["f1_distal", "f2_distal", "f3_distal"]
            .iter()
            .map(|name| sim.link_corners(name).map(|q| q.truncate().distance(meeting)).into_iter().fold(f32::INFINITY, f32::min))
            .collect()
    };
    let tripod = reach(Opening::Tripod(0.09));
    println!("tripod opening 0.09: fingertips {tripod:?} m from the meeting point");
    assert!((tripod[0] - tripod[1]).abs() < 0.001, "{tripod:?}");
    assert!((tripod[0] - tripod[2]).abs() < 0.003, "{tripod:?}");
    assert!((tripod[2] - 0.045).abs() < 0.01, "{tripod:?}");
    let alike = reach(Opening::Aperture(0.09));
    println!("alike at 0.09: {alike:?}");
    assert!(alike[0] - alike[2] > 0.03, "{alike:?}");
    // no meeting point at spread 0; fingers 1 and 2 cannot open nearer it than their axes
    let e = bp.tripod_angles(0.09, 0.0).unwrap_err();
    assert!(e.contains("spread") && e.contains("(0, pi)"), "{e}");
    let e = bp.tripod_angles(0.03, spread).unwrap_err();
    assert!(e.contains("fingers 1 and 2") && e.contains("0.03"), "{e}");
}

/// The planner keeps the Barrett's TCP high enough that the open fingers clear the floor by
/// `BarrettParams::edge_below`: the built hand's distal links must hang that far below the TCP,
/// whatever the opening (at 60 mm the old fixed allowance, 27.5 mm, kept the fingertips 6 mm
/// higher than needed and a 20 mm lying cuboid was gripped above its middle).
#[test]
fn barrett_open_fingers_hang_as_far_below_the_tcp_as_the_planner_allows_for() {
    let p = HandParams::builtin("barrett_bh8").unwrap();
    let HandParams::BarrettBh8(bp) = &p else { unreachable!() };
    let mut s = Scene::new(Settings { gravity: Vec3::ZERO, ..Settings::default() }, 0.5);
    let hand = s.hand("barrett_bh8", Vec3::new(0.0, 0.0, 0.4), Quat::IDENTITY);
    let mut sim = s.build(hand);
    for aperture in [0.03, 0.054, 0.09, 0.13] {
        sim.controller.open(Opening::Aperture(aperture)).unwrap();
        sim.run(1.5);
        assert_eq!(sim.step(), Grip::Open);
        let tcp = sim.hand.tcp_pose(&sim.model, &sim.state).0.z;
        let lowest = ["f1_distal", "f2_distal", "f3_distal"].map(|name| sim.link_corners(name).map(|q| q.z).into_iter().fold(f32::INFINITY, f32::min));
        let expected = bp.edge_below(aperture).unwrap();
        println!("aperture {aperture}: distal links' lowest {:?} m below the TCP, expected {expected}", lowest.map(|z| tcp - z));
        for z in lowest {
            assert!((tcp - z - expected).abs() < 0.0005, "aperture {aperture}: a distal link {} m below the TCP, expected {expected}", tcp - z);
        }
    }
    // the fingertips sink as the hand closes from wide open, then rise to the TCP
    let (wide, mid, narrow) = (bp.edge_below(0.2).unwrap(), bp.edge_below(0.11).unwrap(), bp.edge_below(0.03).unwrap());
    assert!(wide < mid && narrow < mid, "edge below the TCP at 200, 110, 30 mm: {wide}, {mid}, {narrow}");
}

// ----------------------------------------------------------------------------------------
// SoftHand-2: adaptive closing

#[test]
fn softhand_fingers_stop_where_they_touch_and_hold_a_cylinder() {
    // a 40 mm x 70 mm cylinder standing on the floor; the hand from the side, palm facing +x,
    // thumb up, palm face 1 mm from the cylinder (as data/scenes/softhand_cylinder.toml)
    let p = HandParams::builtin("softhand2").unwrap();
    let HandParams::SoftHand2(sp) = &p else { unreachable!() };
    let t = sp.tcp_in_palm();
    let (r, hh) = (0.02f32, 0.035f32);
    let rotation = Quat::from_rotation_y(-std::f32::consts::FRAC_PI_2);
    let tcp = Vec3::new(0.0, 0.0, 0.045) - rotation * Vec3::new(-t.x, 0.0, -t.z - (r + 0.001));
    let mut s = Scene::new(Settings::default(), 0.5);
    let cyl = s.object("cylinder", ShapeDef::Cylinder { radius: r, half_height: hh }, 0.08, Vec3::new(0.0, 0.0, hh));
    let hand = s.hand("softhand2", tcp, rotation);
    let mut sim = s.build(hand);
    sim.controller.close(None).unwrap();
    let (t_close, grip) = sim.close_until_done(3.0);
    assert_eq!(grip, Grip::Stalled, "the hand stops on the cylinder");

    // a finger that touches stops with its springs deflected and pressing; a finger that
    // touches nothing closes on to its rest angles
    let touching: Vec<&str> =
        sim.hand.links.iter().enumerate().filter(|(k, _)| sim.hand.link_force(&sim.model, &sim.state, *k) > 0.5).map(|(_, l)| l.name.as_str()).collect();
    let mut wrapping = Vec::new();
    for finger in ["index", "middle", "ring", "little", "thumb"] {
        let joints: Vec<(String, f32, f32)> = sim
            .hand
            .joints
            .iter()
            .filter(|j| j.name.starts_with(finger) && !j.name.ends_with("abduction"))
            .map(|j| {
                let (q, _, effort) = sim.joint(&j.name);
                (j.name.clone(), sim.state.joint_spring_rest[j.id as usize] - q, effort)
            })
            .collect();
        let touches = touching.iter().any(|l| l.starts_with(finger));
        println!("{finger}: touches {touches}, (joint, rest - q, effort) {joints:?}");
        if touches {
            assert!(joints.iter().any(|(_, d, e)| *d > 0.05 && *e > 0.0), "{finger} touches the cylinder but no joint of it is held back: {joints:?}");
            wrapping.push(finger);
        } else {
            assert!(joints.iter().all(|(_, d, _)| d.abs() < 0.05), "{finger} touches nothing but stops short of its rest: {joints:?}");
        }
    }
    println!("closed in {t_close:.3} s; links touching: {touching:?}");
    assert!(wrapping.len() >= 3 && wrapping.contains(&"thumb"), "the thumb and at least two fingers wrap the cylinder: {wrapping:?}");

    // lift 0.1 m and hold 3 s. The held cylinder trembles at a few mm/s (its contacts with the
    // links go through parry's general manifold: issue 15) until its island sleeps, if it
    // does; an earlier check of its speed at the end, under 1 mm/s, passed only because it
    // happened to be asleep by then. Held means: at the lifted height, drifting less than a
    // millimetre over the last 2 s, never faster than 2 cm/s (measured: at rest, its island
    // asleep, in 2 s windows from 1 to 3 s into the hold; before cylinders on the ground were
    // collided every step it trembled at 2.4-2.8 mm/s rms in those windows and up to 3.8 cm/s
    // from 2 s in; 5.9 cm/s before the joints' lock rows turned with their frames).
    sim.move_by(Vec3::new(0.0, 0.0, 0.1));
    sim.run(1.0);
    let z_start = sim.z(cyl);
    let mut fastest = 0.0f32;
    for _ in 0..steps(2.0) {
        sim.step();
        fastest = fastest.max(sim.state.body_velocity[cyl as usize].length());
    }
    let z = sim.z(cyl);
    assert!((z - (hh + 0.1)).abs() < 0.01, "the cylinder is at z = {z}, lifted from {hh}");
    assert!((z - z_start).abs() < 1e-3 && fastest < 0.02, "the held cylinder drifted {} m in 2 s, at up to {fastest} m/s", z - z_start);
}

// ----------------------------------------------------------------------------------------
// stability: a squeeze of two objects

/// Speeds of `objects` over the last `seconds` of a run of the hand holding them, the
/// deepest penetration over that time, with sleeping off so nothing is hidden.
fn squeeze(sim: &mut Sim, objects: &[BodyId], seconds: f32) -> (f32, f32) {
    let (mut speed, mut penetration) = (0.0f32, 0.0f32);
    for _ in 0..steps(seconds) {
        sim.step();
        for &o in objects {
            speed = speed.max(sim.state.body_velocity[o as usize].length());
        }
        penetration = penetration.max(sim.state.max_penetration());
    }
    (speed, penetration)
}

#[test]
fn a_finger_squeezing_two_cubes_together_is_still_for_5_s() {
    let settings = Settings { sleeping: false, ..Settings::default() };
    // Barrett, no gravity: finger 3's light links press a 30 mm cube into a second one
    // and that into a static wall, in the direction the inner link pushes when it has turned
    // 30 degrees
    let p = HandParams::builtin("barrett_bh8").unwrap();
    let HandParams::BarrettBh8(bp) = &p else { unreachable!() };
    let g = &bp.geometry;
    let q = 30f32.to_radians();
    let j3 = Vec3::new(0.0, g.finger_radius, bp.tcp_depth() - g.joint_height);
    let (dir, push) = (Vec3::new(0.0, q.cos(), -q.sin()), Vec3::new(0.0, -q.sin(), -q.cos()));
    let turn = Quat::from_rotation_x(-q);
    let half = 0.015;
    let first = j3 + 0.045 * dir + (half + g.link_half_thickness + 0.001) * push;
    let second = first + (2.0 * half + 0.0005) * push;
    let wall = second + (half + 0.005 + 0.0005) * push;
    let mut s = Scene::new(Settings { gravity: Vec3::ZERO, ..settings.clone() }, 0.5);
    let a = s.builder.add_body(BodyDef::new("a", BodyKind::Dynamic, cube(half)).with_material(s.material).with_mass(MassDef::Mass(0.03)).at(first, turn));
    let b = s.builder.add_body(BodyDef::new("b", BodyKind::Dynamic, cube(half)).with_material(s.material).with_mass(MassDef::Mass(0.03)).at(second, turn));
    s.builder.add_body(
        BodyDef::new("wall", BodyKind::Static, ShapeDef::Box { half_extents: Vec3::new(0.05, 0.05, 0.005) }).with_material(s.material).at(wall, turn),
    );
    let hand = s.hand("barrett_bh8", Vec3::ZERO, Quat::IDENTITY);
    let mut sim = s.build(hand);
    sim.controller.close(None).unwrap();
    let (_, grip) = sim.close_until_done(3.0);
    assert_eq!(grip, Grip::Stalled);
    sim.run(0.5);
    let (speed, penetration) = squeeze(&mut sim, &[a, b], 5.0);
    let pair = sim.state.pair_normal_force(&sim.model, a, b);
    println!("barrett squeeze: cube-cube force {pair:.2} N, max speed {speed:.2e} m/s, max penetration {penetration:.2e} m");
    assert!(pair > 2.0, "the cubes are pressed together: {pair} N");
    assert!(speed < 1e-3, "jitter: an object moves at {speed} m/s");
    assert!(penetration < 1e-3, "penetration {penetration} m");

    // Robotiq: the pads squeeze two 35 mm cubes side by side with 60 N
    let mut s = Scene::new(settings, 0.5);
    let a = s.object("a", cube(0.0175), 0.05, Vec3::new(-0.018, 0.0, 0.0175));
    let b = s.object("b", cube(0.0175), 0.05, Vec3::new(0.018, 0.0, 0.0175));
    let hand = s.hand("robotiq_2f85", Vec3::new(0.0, 0.0, 0.025), Quat::IDENTITY);
    let mut sim = s.build(hand);
    sim.controller.close(Some(60.0)).unwrap();
    let (_, grip) = sim.close_until_done(2.0);
    assert_eq!(grip, Grip::Stalled);
    sim.run(0.5);
    let (speed, penetration) = squeeze(&mut sim, &[a, b], 5.0);
    let pair = sim.state.pair_normal_force(&sim.model, a, b);
    println!("robotiq squeeze: cube-cube force {pair:.2} N, max speed {speed:.2e} m/s, max penetration {penetration:.2e} m");
    assert!((pair - 60.0).abs() < 6.0, "the cubes carry the grip force: {pair} N");
    assert!(speed < 1e-3, "jitter: an object moves at {speed} m/s");
    assert!(penetration < 1e-3, "penetration {penetration} m");
    let _ = robotiq;
}

/// Two 35 mm balls side by side on the floor, closed on and lifted 10 cm by the Robotiq:
/// where each ball ends up [m] (z of both), with the pads' rolling resistance as in the hand
/// file or replaced by `rolling`.
fn robotiq_lifts_two_balls(rolling: Option<f32>, row_yaw: f32) -> (f32, f32) {
    let r = 0.0175;
    let mut s = Scene::new(Settings::default(), 0.5);
    let m = 1000.0 * 4.0 / 3.0 * std::f32::consts::PI * r * r * r;
    let a = s.object("a", ShapeDef::Sphere { radius: r }, m, Vec3::new(-r - 0.0005, 0.0, r));
    let b = s.object("b", ShapeDef::Sphere { radius: r }, m, Vec3::new(r + 0.0005, 0.0, r));
    let hand = s.hand("robotiq_2f85", Vec3::new(0.0, 0.0, 1.3 * r), Quat::from_rotation_z(row_yaw));
    if let Some(rolling) = rolling {
        s.builder.set_material_pair(hand.materials[0], s.material, PairMaterial { rolling, ..PairMaterial::new(1.0, 0.0) });
    }
    let mut sim = s.build(hand);
    sim.controller.close(None).unwrap();
    let (_, grip) = sim.close_until_done(3.0);
    assert_eq!(grip, Grip::Stalled);
    sim.move_by(Vec3::new(0.0, 0.0, 0.1));
    sim.run(3.0);
    (sim.z(a), sim.z(b))
}

/// Two balls squeezed in a row between flat pads have no equilibrium with point contacts: the
/// pads' friction and the balls' on each other turn them like meshing gears and they roll out
/// downwards however hard the pads press. A rubber pad's contact patch resists the turn
/// (`pad_rolling`, `solver::rolling`): the balls come up with the hand and stay for 3 s, also
/// with the row 17 degrees off the closing axis, which the patch's resistance to spin holds.
#[test]
fn robotiq_lifts_two_balls_in_a_row_only_with_the_pads_rolling_resistance() {
    let r = 0.0175;
    for yaw in [0.0, 0.3] {
        let (a, b) = robotiq_lifts_two_balls(None, yaw);
        assert!(
            a > r + 0.09 && b > r + 0.09,
            "row {yaw} rad off the closing axis: with the pads' rolling resistance both balls rise 10 cm and stay: z {a} and {b}"
        );
    }
    let (a, b) = robotiq_lifts_two_balls(Some(0.0), 0.0);
    assert!(a < r + 0.01 && b < r + 0.01, "point contacts let both roll out: z {a} and {b}");
}

#[test]
fn a_hand_turned_to_any_yaw_stands_still_at_the_end_of_its_move_and_sleeps() {
    // a palm a rounding step off its turn once kept turning at 6e-5 rad/s for ever, woke its
    // fingers every step, and the SoftHand-2 held objects awake through every hold; the
    // moves here are a trial's: one after the other, each turning from where the last ended
    let yaws = [0.52f32, 2.88, -1.3, 3.14, 0.26, 6.02, -2.38, 1.79, 4.07, -0.71];
    for model in ["robotiq_2f85", "barrett_bh8", "softhand2"] {
        let mut scene = Scene::new(Settings { sleeping: true, ..Settings::default() }, 0.5);
        let hand = scene.hand(model, Vec3::new(0.0, 0.0, 0.3), Quat::IDENTITY);
        let mut sim = scene.build(hand);
        let limits = sim.hand.params.arm_limits();
        for (k, yaw) in yaws.into_iter().enumerate() {
            let to = Vec3::new(0.05 * (k % 3) as f32, -0.03 * (k % 2) as f32, 0.25 + 0.01 * k as f32);
            let (_, end) = sim.controller.move_to(to, Some(Quat::from_rotation_z(yaw)), Some(limits), sim.state.time as f32).unwrap();
            while (sim.state.time as f32) < end {
                sim.step();
            }
            sim.run(1.5);
            let palm = sim.hand.palm as usize;
            let (v, w) = (sim.state.body_velocity[palm], sim.state.body_angular_velocity[palm]);
            assert!(v == Vec3::ZERO && w == Vec3::ZERO, "{model}, move {k} to yaw {yaw}: the palm still moves at {v:?} m/s, {w:?} rad/s");
            assert_eq!(sim.state.awake_count(&sim.model), 0, "{model}, move {k} to yaw {yaw}: links awake 1.5 s after the move");
        }
    }
}
