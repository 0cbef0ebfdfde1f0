//! Pile and surface scenes: layout, placement without overlap, settling, determinism, reuse
//! of a settled scene in a model that also holds a hand, and the scene cache.

use std::sync::Arc;
use std::time::Instant;

use engine::{BodyDef, BodyKind, ModelBuilder, Quat, ShapeDef, State, Vec3, Workspace};
use scenarios::objects::geometry::natural_rest;
use scenarios::objects::Catalogue;
use scenarios::scenes::{add_scene, default_count, Layout, SceneCache, SceneSpec, SettleStatus};
use scenarios::trial::Scenario;

fn spec(object: &str, scenario: Scenario, seed: u64) -> SceneSpec {
    SceneSpec::new(Catalogue::builtin().get(object).unwrap(), scenario, seed)
}

#[test]
fn default_layout_is_as_documented() {
    let l = Layout::default();
    assert_eq!(l.source.centre.to_array(), [0.0, 0.0]);
    assert_eq!(l.source.inner.to_array(), [0.30, 0.20]);
    assert_eq!((l.source.wall_height, l.source.wall_thickness), (0.10, 0.01));
    assert_eq!(l.target.centre.to_array(), [0.0, 0.45]);
    assert_eq!(l.target.inner, l.source.inner);
    l.check().unwrap();
    let mut bad = l;
    bad.target.centre.y = 0.2;
    assert!(bad.check().unwrap_err().contains("overlap"));
    // walls stand just outside the inner floor and close the corners
    let walls = l.source.walls();
    assert!((walls[0].0.x - walls[0].1.x - 0.15).abs() < 1e-6, "+x wall starts at the floor edge");
    assert!((walls[0].1.y - 0.11).abs() < 1e-6, "x walls run the outer depth");
    assert!((walls[2].0.y - walls[2].1.y - 0.10).abs() < 1e-6);
}

#[test]
fn default_counts_shrink_for_large_objects() {
    let c = Catalogue::builtin();
    let l = Layout::default();
    let n = |name: &str, s| default_count(c.get(name).unwrap(), s, &l);
    assert_eq!(n("cube_m_s", Scenario::Pile), 30);
    assert_eq!(n("cube_m_s", Scenario::Surface), 12);
    // 166 cm^3 cubes: 35% of the 6 L bin is 12 of them
    assert_eq!(n("cube_l_r", Scenario::Pile), 12);
    // 107 x 37 mm footprints: 30% of 0.06 m^2 is 4 of them
    assert_eq!(n("cuboid_l_r", Scenario::Surface), 4);
}

#[test]
fn scene_bodies_are_contiguous_and_named() {
    let s = spec("cube_m_s", Scenario::Pile, 1).with_count(7);
    let poses = s.initial_poses().unwrap();
    let mut b = ModelBuilder::new(s.settings.clone());
    b.add_body(BodyDef::new("hand_first", BodyKind::Kinematic, ShapeDef::Sphere { radius: 0.01 }).at(Vec3::new(0.0, 0.0, 1.0), Quat::IDENTITY));
    let bodies = add_scene(&mut b, &s.layout, &s.object, &s.params, &poses);
    let model = b.build().unwrap();
    assert_eq!(bodies.range(), 1..1 + 1 + 8 + 7);
    assert_eq!(bodies.objects.len(), 7);
    assert_eq!(model.body_name()[bodies.ground as usize], "ground");
    assert_eq!(model.body_name()[bodies.source.walls[0] as usize], "source_wall_px");
    assert_eq!(model.body_name()[bodies.target.walls[3] as usize], "target_wall_ny");
    assert_eq!(model.body_name()[bodies.objects[6] as usize], "cube_m_s_6");
    assert_eq!(bodies.statics().count(), 9);
    // objects against the bin at the objects' friction
    let pair = model.combine_materials(bodies.object_material, bodies.bin_material);
    assert_eq!(pair.friction, 0.5);
    let o = model.body_mass()[bodies.objects[0] as usize];
    assert!((o - 0.042875).abs() < 1e-6, "35 mm cube at 1000 kg/m^3: {o}");
}

/// The scene's model at its initial poses, after one narrow phase: (max penetration, touching
/// contact points).
fn initial_overlap(s: &SceneSpec) -> (f32, usize) {
    let poses = s.initial_poses().unwrap();
    let mut b = ModelBuilder::new(s.settings.clone());
    add_scene(&mut b, &s.layout, &s.object, &s.params, &poses);
    let model = b.build().unwrap();
    let mut state = State::new(&model);
    let mut ws = Workspace::new();
    engine::update_contacts(&model, &mut state, &mut ws);
    (state.max_penetration(), state.contact_count())
}

#[test]
fn no_object_overlaps_another_at_the_start() {
    for name in Catalogue::builtin().names() {
        for scenario in Scenario::ALL {
            let s = spec(name, scenario, 11);
            let (penetration, touching) = initial_overlap(&s);
            assert_eq!(penetration, 0.0, "{name} {}: objects overlap at the start", scenario.name());
            assert_eq!(touching, 0, "{name} {}: objects touch at the start", scenario.name());
            for p in s.initial_poses().unwrap() {
                assert!(s.layout.source.over_floor(p.position), "{name} {}: starts outside the bin", scenario.name());
            }
        }
    }
}

#[test]
fn placement_is_deterministic_from_the_seed() {
    for scenario in Scenario::ALL {
        let a = spec("cylin_m_s", scenario, 5).initial_poses().unwrap();
        let b = spec("cylin_m_s", scenario, 5).initial_poses().unwrap();
        let c = spec("cylin_m_s", scenario, 6).initial_poses().unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}

#[test]
fn a_30_cube_pile_settles_inside_the_bin_in_well_under_a_second() {
    let s = spec("cube_m_s", Scenario::Pile, 3);
    assert_eq!(s.n_objects, 30);
    let clock = Instant::now();
    let scene = s.build().unwrap();
    let wall = clock.elapsed().as_secs_f64();
    assert!(scene.settled(), "{:?}", scene.report);
    assert!(scene.outside.is_empty(), "objects outside: {:?}", scene.outside);
    // a heap may rise a little above the rim, never far
    assert!(scene.in_source() >= 28, "{} objects below the rim", scene.in_source());
    assert!(scene.poses.iter().all(|p| p.position.z < s.layout.source.wall_height + 0.035));
    assert!(scene.max_penetration < 0.001, "penetration {}", scene.max_penetration);
    assert!(scene.settle_time() > 0.2 && scene.settle_time() < s.settle.max_time);
    assert!(wall < 1.0, "settling took {wall} s of wall time");
    // a pile: several layers
    let top = scene.poses.iter().map(|p| p.position.z).fold(0.0f32, f32::max);
    assert!(top > 0.05, "the highest cube centre is only {top} m up");
    eprintln!("30 cube_m_s: {} in {:.2} s simulated, {:.0} ms wall", scene.report.status.name(), scene.settle_time(), 1000.0 * wall);
}

#[test]
fn piles_of_every_shape_family_settle() {
    for name in ["sphere_m_s", "cylin_l_r", "cuboid_l_r", "cone_m_s", "ellip_m_s", "irreg", "cube_l_r"] {
        let s = spec(name, Scenario::Pile, 8);
        let scene = s.build().unwrap();
        assert!(!matches!(scene.report.status, SettleStatus::Diverged(_)), "{name}: {:?}", scene.report.status);
        assert!(scene.settled(), "{name}: {:?}", scene.report);
        assert!(scene.max_penetration < 0.002, "{name}: penetration {}", scene.max_penetration);
        assert!(scene.outside.len() <= 1, "{name}: outside {:?}", scene.outside);
        eprintln!("{name} x{}: {:.2} s, {:.0} ms wall", s.n_objects, scene.settle_time(), 1000.0 * scene.report.wall_seconds);
    }
}

#[test]
fn surface_objects_rest_in_one_layer_on_their_natural_face() {
    for name in Catalogue::builtin().names() {
        let s = spec(name, Scenario::Surface, 4);
        let scene = s.build().unwrap_or_else(|e| panic!("{e}"));
        assert!(scene.settled(), "{name}: {:?}", scene.report);
        assert!(scene.outside.is_empty(), "{name}: {:?}", scene.outside);
        let rest = natural_rest(&s.object.shape);
        for (k, p) in scene.poses.iter().enumerate() {
            // frame origin at the resting height (a lying cone or cylinder may roll, not rise)
            assert!((p.position.z - rest.origin_height).abs() < 0.001, "{name} #{k}: z {} vs rest {}", p.position.z, rest.origin_height);
        }
    }
}

#[test]
fn too_many_surface_objects_is_an_error_that_says_so() {
    let s = spec("cube_l_r", Scenario::Surface, 1).with_count(40);
    let e = s.build().unwrap_err().to_string();
    assert!(e.contains("objects fit in one layer") && e.contains("cube_l_r"), "{e}");
}

#[test]
fn settling_is_deterministic() {
    let a = spec("cube_s_s", Scenario::Pile, 9).with_count(20).build().unwrap();
    let b = spec("cube_s_s", Scenario::Pile, 9).with_count(20).build().unwrap();
    assert_eq!(a.poses, b.poses);
    assert_eq!(a.report.steps, b.report.steps);
}

#[test]
fn a_restored_scene_stays_put_beside_a_hand() {
    let scene = spec("cube_m_s", Scenario::Pile, 3).build().unwrap();
    // a model with a "hand" added before the scene, so every scene id is shifted by one
    let mut b = ModelBuilder::new(scene.spec.settings.clone());
    let hand =
        b.add_body(BodyDef::new("hand", BodyKind::Kinematic, ShapeDef::Box { half_extents: Vec3::splat(0.02) }).at(Vec3::new(0.0, 0.0, 0.5), Quat::IDENTITY));
    let bodies = scene.add_to(&mut b);
    assert_eq!(bodies.ground, hand + 1);
    let model = Arc::new(b.build().unwrap());
    let mut state = State::new(&model);
    scene.restore(&bodies, &model, &mut state);
    let start: Vec<Vec3> = bodies.objects.iter().map(|&o| state.body_position(&model, o)).collect();
    for (p, q) in start.iter().zip(&scene.poses) {
        assert_eq!(*p, q.position);
    }
    // the settled scene starts asleep: nothing moves until something wakes it
    assert_eq!(state.awake_count(&model), 0);
    let mut ws = Workspace::new();
    for _ in 0..50 {
        engine::step(&model, &mut state, &mut ws);
    }
    assert!(bodies.objects.iter().zip(&start).all(|(&o, p)| state.body_position(&model, o) == *p));
    // woken, the pile carries its weight from the first step and stays put
    for &o in &bodies.objects {
        state.wake(&model, o);
    }
    for _ in 0..250 {
        engine::step(&model, &mut state, &mut ws);
    }
    let drift = bodies.objects.iter().zip(&start).map(|(&o, p)| (state.body_position(&model, o) - *p).length()).fold(0.0f32, f32::max);
    assert!(drift < 0.0005, "objects drifted {drift} m in 0.5 s");
}

#[test]
fn the_cache_settles_each_key_once() {
    let cache = SceneCache::new();
    let s = spec("sphere_s_s", Scenario::Surface, 2);
    let a = cache.get(&s).unwrap();
    let b = cache.get(&s.clone()).unwrap();
    assert!(Arc::ptr_eq(&a, &b));
    let c = cache.get(&spec("sphere_s_s", Scenario::Surface, 3)).unwrap();
    assert!(!Arc::ptr_eq(&a, &c));
    let mut slippery = s.params;
    slippery.friction = 0.2;
    let d = cache.get(&s.clone().with_params(slippery)).unwrap();
    assert!(!Arc::ptr_eq(&a, &d));
    assert_eq!(cache.len(), 3);
    assert_eq!(cache.stats(), (1, 3));
    // many workers, one key: one build
    let cache = SceneCache::new();
    let scenes: Vec<_> = (0..8).map(|_| s.clone()).collect::<Vec<_>>();
    let got: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = scenes.iter().map(|s| scope.spawn(|| cache.get(s).unwrap())).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert!(got.iter().all(|g| Arc::ptr_eq(g, &got[0])));
    assert_eq!(cache.stats().1, 1);
    // errors are cached as errors
    let bad = spec("cube_l_r", Scenario::Surface, 1).with_count(40);
    assert!(cache.get(&bad).is_err() && cache.get(&bad).is_err());
}

#[test]
fn a_full_cache_evicts_the_least_recently_used_scene_and_rebuilds_it_the_same() {
    let cache = SceneCache::with_capacity(2);
    let (s1, s2, s3) = (spec("sphere_s_s", Scenario::Surface, 1), spec("sphere_s_s", Scenario::Surface, 2), spec("sphere_s_s", Scenario::Surface, 3));
    let first = cache.get(&s1).unwrap();
    cache.get(&s2).unwrap();
    cache.get(&s1).unwrap(); // s2 is now the least recently used
    cache.get(&s3).unwrap();
    assert_eq!(cache.len(), 2);
    assert_eq!(cache.stats(), (1, 3));
    // s1 stayed; s2 went and settles again, to the same poses
    assert!(Arc::ptr_eq(&first, &cache.get(&s1).unwrap()));
    let again = cache.get(&s2).unwrap();
    assert_eq!(cache.stats(), (2, 4));
    assert_eq!(again.poses, spec("sphere_s_s", Scenario::Surface, 2).build().unwrap().poses);
}
