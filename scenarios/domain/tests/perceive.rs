//! Depth perception (`strategies::perceive`): objects found in the depth image without its
//! body labels, against the settled scenes' true poses and synthetic layouts; its cost; and
//! trials planned from it. The labels are read here only to say which objects are in view.

use std::f32::consts::FRAC_PI_4;
use std::sync::Arc;
use std::time::Instant;

use engine::{BodyDef, BodyKind, MaterialDef, Model, ModelBuilder, Quat, Settings, ShapeDef, State, Vec3, Workspace};
use scenarios::camera::{DepthCamera, NO_HIT};
use scenarios::objects::Catalogue;
use scenarios::params::{SettingValue, TrialParams};
use scenarios::protocols::TrialContext;
use scenarios::rng::Rng;
use scenarios::scenes::{BinDef, SceneSpec, SettledScene};
use scenarios::strategies::ObservationKind;
use scenarios::strategies::{perceive, segment, ObjectHint, Observation};
use scenarios::trial::{scene_seed, CellKey, Protocol, Scenario, TrialSpec};

fn scene(object: &str, scenario: Scenario, seed: u64) -> SettledScene {
    SceneSpec::new(Catalogue::builtin().get(object).unwrap(), scenario, seed).build().unwrap()
}

/// The scene seen by the default camera over its source bin (1 mm noise).
fn look(s: &SettledScene, seed: u64) -> (Observation, scenarios::camera::DepthImage) {
    let (model, state) = s.world();
    let bin = s.spec.layout.source;
    let camera = DepthCamera::over(&bin);
    let image = camera.render(&model, &state, &mut Rng::new(seed));
    (perceive(&image, &camera, &bin, ObjectHint::of(&s.spec.object.shape)), image)
}

/// true centres of the objects over the source floor
fn truth(s: &SettledScene) -> Vec<Vec3> {
    let bin = &s.spec.layout.source;
    s.poses.iter().map(|p| p.position).filter(|&p| bin.over_floor(p)).collect()
}

/// distance from a point to the nearest of some [m]
fn nearest(p: Vec3, of: &[Vec3]) -> f32 {
    of.iter().map(|q| (p - *q).length()).fold(f32::INFINITY, f32::min)
}

#[test]
fn surface_scenes_are_counted_and_located() {
    for object in ["cube_m_s", "sphere_m_s"] {
        let mut exact = 0;
        let mut worst = 0f32;
        for seed in 0..10 {
            let s = scene(object, Scenario::Surface, seed);
            let (obs, _) = look(&s, seed);
            let t = truth(&s);
            assert_eq!(obs.kind, ObservationKind::Depth);
            exact += (obs.objects.len() == t.len()) as u32;
            for o in &obs.objects {
                let e = nearest(o.position, &t);
                worst = worst.max(e);
                assert!(e <= 0.006, "{object} seed {seed}: a perceived centre {:?} is {:.1} mm from every true one", o.position, e * 1e3);
            }
        }
        eprintln!("{object} surface: count exact in {exact}/10 scenes, worst centre error {:.1} mm", worst * 1e3);
        assert!(exact >= 9, "{object}: the count was exact in only {exact} of 10 scenes");
    }
}

#[test]
fn the_top_of_a_pile_is_found() {
    // sphere piles settle into one layer; cylinders stack like the cubes
    for object in ["cube_m_s", "sphere_m_s", "cylin_m_s"] {
        let (mut top, mut top_ok, mut visible, mut visible_found, mut seen, mut seen_ok) = (0, 0, 0, 0, 0, 0);
        // 30 piles: with 10, one unlucky set of cylinder piles put the top-layer share at
        // 81 % where 30 give 93 %
        for seed in 0..30 {
            let s = scene(object, Scenario::Pile, seed);
            let (obs, image) = look(&s, seed);
            let t = truth(&s);
            // the planner's top layer: tops within half an object of the highest
            let highest = obs.objects.iter().map(|o| o.top()).fold(f32::NEG_INFINITY, f32::max);
            for o in &obs.objects {
                let e = nearest(o.position, &t);
                seen += 1;
                seen_ok += (e <= 0.008) as u32;
                if o.top() > highest - o.half_extents.z {
                    top += 1;
                    top_ok += (e <= 0.008) as u32;
                }
            }
            // objects in full view (90% of the pixels they show alone) must be found
            let (model, state) = s.world();
            let camera = DepthCamera::over(&s.spec.layout.source);
            let shown = image.pixel_counts(&s.bodies.objects);
            for (k, &b) in s.bodies.objects.iter().enumerate() {
                let alone = camera.render_filtered(&model, &state, |x| x == b, &mut Rng::new(0)).pixel_counts(&[b])[0];
                if alone > 0 && shown[k] as f32 >= 0.9 * alone as f32 {
                    visible += 1;
                    visible_found += obs.objects.iter().any(|o| (o.position - s.poses[k].position).length() <= 0.008) as u32;
                }
            }
        }
        eprintln!(
            "{object} piles: top layer {top_ok}/{top} within 8 mm; objects in full view found {visible_found}/{visible}; all perceived {seen_ok}/{seen} within 8 mm"
        );
        assert!(top >= 10 && visible >= 50, "{object}: too few objects in view to judge ({top} top, {visible} visible)");
        // the planner's top layer nearly all where it is; what is in full view nearly all found
        assert!(top_ok as f32 >= 0.9 * top as f32, "{object}: only {top_ok} of {top} top-layer objects within 8 mm of a true centre");
        assert!(visible_found as f32 >= 0.9 * visible as f32, "{object}: only {visible_found} of {visible} objects in full view found");
    }
}

/// a cube on the floor: centre x, y [m] and rotation
type Cube = (f32, f32, Quat);

/// The ground and cubes of half edge `h` resting on it.
fn boxes(h: f32, at: &[Cube]) -> (Arc<Model>, State) {
    let mut b = ModelBuilder::new(Settings::default());
    let m = b.add_material(MaterialDef::new("m", 0.5, 0.0));
    b.add_body(BodyDef::new("ground", BodyKind::Static, ShapeDef::HalfSpace).with_material(m));
    for (k, &(x, y, q)) in at.iter().enumerate() {
        let shape = ShapeDef::Box { half_extents: Vec3::splat(h) };
        let z = scenarios::objects::geometry::support(&shape, q, -Vec3::Z);
        b.add_body(BodyDef::new(format!("b{k}"), BodyKind::Dynamic, shape).at(Vec3::new(x, y, z), q).with_material(m));
    }
    let model = Arc::new(b.build().unwrap());
    let state = State::new(&model);
    (model, state)
}

#[test]
fn touching_cubes_split_and_a_tilted_cube_does_not() {
    let h = 0.0175;
    let hint = ObjectHint::of(&ShapeDef::Box { half_extents: Vec3::splat(h) });
    let bin = BinDef::standard(glam::Vec2::ZERO);
    let camera = DepthCamera::over(&bin);
    let flat = Quat::IDENTITY;
    // on an edge and turned: a silhouette of about 1.65 faces, which area alone would split
    let tilted = Quat::from_rotation_x(FRAC_PI_4) * Quat::from_rotation_y(0.45);
    // three in a row along an axis turned 0.4 rad, touching
    let (c, sn) = (0.4f32.cos(), 0.4f32.sin());
    let row: Vec<Cube> = (0..3).map(|i| (-0.04 + i as f32 * 2.0 * h * c, -0.05 + i as f32 * 2.0 * h * sn, Quat::from_rotation_z(0.4))).collect();
    let layouts: Vec<(&str, Vec<Cube>)> = vec![
        ("two side by side", vec![(-0.05, 0.0, flat), (-0.05 + 2.0 * h, 0.0, flat)]),
        ("a 2 x 2 block", vec![(0.0, 0.0, flat), (2.0 * h, 0.0, flat), (0.0, 2.0 * h, flat), (2.0 * h, 2.0 * h, flat)]),
        ("three in a row, turned", row),
        ("one tilted on an edge", vec![(0.02, 0.03, tilted)]),
    ];
    for (name, at) in layouts {
        let (model, state) = boxes(h, &at);
        let image = camera.render(&model, &state, &mut Rng::new(3));
        let found = segment(&image, &camera, &bin, hint);
        assert_eq!(found.len(), at.len(), "{name}: found {found:?}");
        for &(x, y, _) in &at {
            let e = found.iter().map(|f| f.centre.truncate().distance(glam::Vec2::new(x, y))).fold(f32::INFINITY, f32::min);
            assert!(e < 0.003, "{name}: the cube at ({x}, {y}) is {:.1} mm from every segment", e * 1e3);
        }
        if name.starts_with("one") {
            assert!(found[0].area > 1.5 * hint.footprint, "{:?}", found[0]);
            // its centre height from its enlarged silhouette, within 5 mm (11 mm if it were
            // taken to lie flat; its ridge top reads a little low)
            let z = scenarios::objects::geometry::support(&ShapeDef::Box { half_extents: Vec3::splat(h) }, tilted, -Vec3::Z);
            assert!((found[0].centre.z - z).abs() < 0.005, "tilted cube centre at {} for {z}: {:?}", found[0].centre.z, found[0]);
        }
        if name.starts_with("three") {
            let yaw = found.iter().map(|f| f.yaw.rem_euclid(std::f32::consts::FRAC_PI_2)).sum::<f32>() / 3.0;
            assert!((yaw - 0.4).abs() < 0.06, "the row's cubes are turned 0.4 rad, seen {yaw}");
        }
    }
}

#[test]
fn perception_does_not_read_the_labels() {
    let s = scene("cube_m_s", Scenario::Pile, 4);
    let (model, state) = s.world();
    let bin = s.spec.layout.source;
    let camera = DepthCamera::over(&bin);
    let hint = ObjectHint::of(&s.spec.object.shape);
    let mut image = camera.render(&model, &state, &mut Rng::new(1));
    let before = perceive(&image, &camera, &bin, hint);
    image.labels.iter_mut().for_each(|l| *l = NO_HIT);
    assert_eq!(perceive(&image, &camera, &bin, hint), before);
    // and the depth is what it reads: an empty bin shows nothing
    image.depth.iter_mut().for_each(|d| *d = 0.6);
    assert!(perceive(&image, &camera, &bin, hint).objects.is_empty());
}

#[test]
fn hints_follow_the_catalogue_sizes() {
    let catalogue = Catalogue::builtin();
    let hint = |name: &str| ObjectHint::of(&catalogue.get(name).unwrap().shape);
    let cube = hint("cube_m_s");
    assert!((cube.footprint - 0.035 * 0.035).abs() < 1e-6, "{}", cube.footprint);
    assert!((cube.top_at_rest - 0.0175).abs() < 1e-6 && (cube.origin_at_rest - 0.0175).abs() < 1e-6);
    // a cube's largest silhouette is sqrt(3) faces (corner on), its width the space diagonal
    assert!((cube.max_silhouette / cube.footprint - 3f32.sqrt()).abs() < 0.08, "{}", cube.max_silhouette / cube.footprint);
    assert!((cube.max_width - 0.035 * 3f32.sqrt()).abs() < 0.002, "{}", cube.max_width);
    // and its top rises by its half edge per footprint of extra silhouette
    assert!((cube.tilt_slope - 0.0175).abs() < 0.002, "{}", cube.tilt_slope);
    assert!(cube.steepest < 0.2);
    let sphere = hint("sphere_m_s");
    assert!((sphere.footprint - std::f32::consts::PI * 0.0175 * 0.0175).abs() < 2e-6);
    assert!((sphere.max_silhouette - sphere.footprint).abs() < 0.01 * sphere.footprint && sphere.tilt_slope < 1e-3);
    // a cuboid lies on its largest face, the longer side along x
    let cuboid = hint("cuboid_l_r");
    assert!((cuboid.half_extents - Vec3::new(0.0535, 0.0185, 0.0145)).length() < 1e-5, "{:?}", cuboid.half_extents);
    // the standing cone's flank is steep, H / R = 2.8
    assert!((hint("cone_s_r").steepest - 2.8).abs() < 0.3);
}

#[test]
fn render_and_perceive_cost_a_few_ms() {
    let s = scene("cube_m_s", Scenario::Pile, 1);
    let (model, state) = s.world();
    let bin = s.spec.layout.source;
    let camera = DepthCamera::over(&bin);
    let mut rng = Rng::new(0);
    let scene_bodies = s.bodies.range();
    let n = 20;
    let clock = Instant::now();
    let images: Vec<_> = (0..n).map(|_| camera.render_filtered(&model, &state, |b| scene_bodies.contains(&b), &mut rng)).collect();
    let render = clock.elapsed().as_secs_f64() * 1e3 / n as f64;
    let clock = Instant::now();
    for image in &images {
        std::hint::black_box(perceive(image, &camera, &bin, ObjectHint::of(&s.spec.object.shape)));
    }
    let think = clock.elapsed().as_secs_f64() * 1e3 / n as f64;
    eprintln!("160 x 120, 30 cube_m_s pile: render {render:.2} ms, hint and perceive {think:.2} ms per call");
    assert!(render + think < 40.0, "{render} + {think} ms");
}

fn trial(hand: &str, object: &str, scenario: Scenario, target: u32, trial: u32, params: TrialParams) -> TrialSpec {
    TrialSpec {
        trial_id: trial as u64,
        cell: CellKey { protocol: Protocol::Opo, hand: hand.into(), object: object.into(), scenario, target },
        trial,
        seed: 0xdee9 + trial as u64,
        scene_seed: scene_seed(13, object, scenario, trial),
        params,
        record: Default::default(),
    }
}

#[test]
fn trials_planned_from_depth_say_so_and_pick() {
    let ctx = TrialContext::new();
    let mut ws = Workspace::new();
    let depth = TrialParams::of(&[SettingValue::Observation(ObservationKind::Depth)]);
    let mut ok = 0;
    for k in 0..10 {
        let r = ctx.run(&trial("robotiq_2f85", "cube_m_s", Scenario::Surface, 1, k, depth.clone()), &mut ws);
        assert_eq!(r.observation, ObservationKind::Depth);
        ok += r.success as u32;
    }
    eprintln!("robotiq_2f85 single picks on cube_m_s surfaces planned from depth: {ok}/10");
    assert!(ok >= 9, "only {ok} of 10 single picks succeeded");
    // poses stay the default, and say so
    let r = ctx.run(&trial("robotiq_2f85", "cube_m_s", Scenario::Surface, 1, 0, TrialParams::default()), &mut ws);
    assert_eq!(r.observation, ObservationKind::Poses);
    let r =
        ctx.run(&trial("robotiq_2f85", "cube_m_s", Scenario::Surface, 1, 0, TrialParams::of(&[SettingValue::Observation(ObservationKind::Poses)])), &mut ws);
    assert_eq!(r.observation, ObservationKind::Poses);
}
