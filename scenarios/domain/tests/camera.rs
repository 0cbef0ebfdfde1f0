//! The depth camera and the pose observation: intrinsics, exact depths of simple shapes, the
//! culled renderer against brute-force ray casting, noise, speed, file formats.

use std::sync::Arc;
use std::time::Instant;

use engine::{BodyDef, BodyKind, MaterialDef, Model, ModelBuilder, Quat, Settings, ShapeDef, State, Vec3};
use parry3d::query::Ray;
use scenarios::camera::{observe_poses, raycast, yaw_of, DepthCamera, PoseNoise, NO_HIT};
use scenarios::objects::Catalogue;
use scenarios::rng::Rng;
use scenarios::scenes::{BinDef, SceneSpec};
use scenarios::trial::Scenario;

fn camera() -> DepthCamera {
    DepthCamera::over(&BinDef::standard(glam::Vec2::ZERO)).with_noise(0.0)
}

/// The ground and the given bodies.
fn world(bodies: &[(ShapeDef, Vec3, Quat)]) -> (Arc<Model>, State) {
    let mut b = ModelBuilder::new(Settings::default());
    let m = b.add_material(MaterialDef::new("m", 0.5, 0.0));
    b.add_body(BodyDef::new("ground", BodyKind::Static, ShapeDef::HalfSpace).with_material(m));
    for (k, (shape, p, q)) in bodies.iter().enumerate() {
        b.add_body(BodyDef::new(format!("b{k}"), BodyKind::Dynamic, shape.clone()).at(*p, *q).with_material(m));
    }
    let model = Arc::new(b.build().unwrap());
    let state = State::new(&model);
    (model, state)
}

#[test]
fn intrinsics_follow_the_field_of_view() {
    let c = camera();
    let k = c.intrinsics();
    assert_eq!((k.width, k.height), (160, 120));
    assert!((k.fx - 80.0 / 22.5f32.to_radians().tan()).abs() < 1e-3);
    assert_eq!(k.fx, k.fy);
    assert_eq!((k.cx, k.cy), (79.5, 59.5));
    // a point projects where it unprojects from
    let p = Vec3::new(0.1, -0.05, 0.02);
    let (u, v, d) = c.project(p).unwrap();
    assert!((c.unproject(u, v, d) - p).length() < 1e-6);
    // image x is world +x, image rows run along world -y
    let (u1, v1, _) = c.project(Vec3::new(0.1, 0.0, 0.0)).unwrap();
    let (u2, v2, _) = c.project(Vec3::new(0.0, 0.1, 0.0)).unwrap();
    assert!(u1 > k.cx && (v1 - k.cy).abs() < 1e-4);
    assert!(v2 < k.cy && (u2 - k.cx).abs() < 1e-4);
}

#[test]
fn the_floor_reads_the_camera_height_everywhere() {
    let (model, state) = world(&[]);
    let img = camera().render(&model, &state, &mut Rng::new(1));
    assert_eq!(img.depth.len(), 160 * 120);
    assert!(img.depth.iter().all(|&d| (d - 0.6).abs() < 1e-5), "depth is along the optical axis, not the ray");
    assert!(img.labels.iter().all(|&l| l == 0));
    // the corner pixel sees the floor where the field of view says
    let p = img.point(0, 0).unwrap();
    assert!(p.z.abs() < 1e-5 && p.x < -0.24 && p.y > 0.18, "{p}");
}

#[test]
fn simple_shapes_show_their_tops() {
    let h = 0.0175;
    let bodies = [
        (ShapeDef::Box { half_extents: Vec3::splat(h) }, Vec3::new(-0.1, 0.0, h), Quat::IDENTITY),
        (ShapeDef::Sphere { radius: 0.02 }, Vec3::new(0.0, 0.0, 0.02), Quat::IDENTITY),
        (ShapeDef::Ellipsoid { radii: Vec3::new(0.01, 0.01, 0.015) }, Vec3::new(0.1, 0.0, 0.015), Quat::IDENTITY),
        // a cylinder lying along x: its top line at 2 r
        (ShapeDef::Cylinder { radius: 0.013, half_height: 0.03 }, Vec3::new(0.0, 0.1, 0.013), Quat::from_rotation_y(std::f32::consts::FRAC_PI_2)),
        // a cone standing on its base: the apex at H
        (ShapeDef::Cone { radius: 0.02, half_height: 0.028 }, Vec3::new(0.0, -0.1, 0.028), Quat::IDENTITY),
    ];
    let (model, state) = world(&bodies);
    let c = camera();
    let img = c.render(&model, &state, &mut Rng::new(1));
    let at = |p: Vec3| {
        let (u, v, _) = c.project(p).unwrap();
        (u.round() as usize, v.round() as usize)
    };
    // the pixel whose ray passes nearest each top, and the depth of that top
    let tops = [(Vec3::new(-0.1, 0.0, 0.035), 1), (Vec3::new(0.0, 0.0, 0.04), 2), (Vec3::new(0.1, 0.0, 0.03), 3), (Vec3::new(0.0, 0.1, 0.026), 4)];
    for (top, label) in tops {
        let (u, v) = at(top);
        // the pixel's ray passes within half a pixel (1.5 mm) of the top: a fraction of a
        // millimetre lower on the curved ones
        let depth = 0.6 - top.z;
        assert!(img.at(u, v) >= depth - 1e-5 && img.at(u, v) < depth + 0.0005, "body {label}: {} vs {depth}", img.at(u, v));
        assert_eq!(img.label_at(u, v), label);
    }
    let (u, v) = at(Vec3::new(0.0, -0.1, 0.056));
    assert!(img.at(u, v) < 0.6 - 0.05 && img.label_at(u, v) == 5, "the cone's tip region: {}", img.at(u, v));
    // far from everything: the floor
    let (u, v) = at(Vec3::new(0.2, 0.15, 0.0));
    assert_eq!(img.label_at(u, v), 0);
    let counts = img.pixel_counts(&[1, 2, 3, 4, 5]);
    // a 35 mm cube is about 11 px across at 3.1 mm per pixel
    assert!((100..160).contains(&counts[0]), "{counts:?}");
    assert!(counts.iter().all(|&n| n > 10));
}

/// The nearest hit of a world ray over every body, without any culling (the closed-form casts
/// are checked on their own in `camera::raycast`).
fn brute_force(model: &Model, state: &State, origin: Vec3, dir: Vec3) -> (f32, u32) {
    let mut best = (f32::INFINITY, NO_HIT);
    for b in 0..model.body_count() {
        let shape = &model.body_shape()[b];
        let p = state.body_position(model, b as u32);
        let q = state.body_rotation[b];
        let (o, d) = (q.inverse() * (origin - p), q.inverse() * dir);
        let t = match shape.def {
            ShapeDef::Cylinder { .. } | ShapeDef::Cone { .. } | ShapeDef::Capsule { .. } => raycast::cast(&shape.def, o, d, 10.0),
            ShapeDef::Ellipsoid { .. } => shape.ellipsoid.as_ref().unwrap().cast_ray(o, d, 10.0),
            _ => shape.parry.as_ref().unwrap().cast_ray(&shape.parry_pose(p, q), &Ray::new(origin, dir), 10.0, true),
        };
        if let Some(t) = t {
            if t < best.0 {
                best = (t, b as u32);
            }
        }
    }
    best
}

#[test]
fn culled_rendering_matches_brute_force_ray_casting() {
    let catalogue = Catalogue::builtin();
    for name in ["cylin_m_s", "ellip_m_s", "cone_s_r", "cuboid_m_s", "irreg"] {
        let scene = SceneSpec::new(catalogue.get(name).unwrap(), Scenario::Pile, 2).with_count(20).build().unwrap();
        let (model, state) = scene.world();
        let c = camera();
        let img = c.render(&model, &state, &mut Rng::new(0));
        let k = c.intrinsics();
        let mut checked = 0;
        for v in (0..120).step_by(3) {
            for u in (0..160).step_by(3) {
                let dir = c.pixel_dir(&k, u as f32, v as f32);
                let (t, label) = brute_force(&model, &state, c.position, dir);
                assert!((img.at(u, v) - t).abs() < 1e-5, "{name} ({u}, {v}): {} vs {t}", img.at(u, v));
                assert_eq!(img.label_at(u, v), label, "{name} ({u}, {v})");
                checked += 1;
            }
        }
        assert!(checked > 2000);
    }
}

#[test]
fn depth_noise_is_seeded_gaussian_with_the_set_deviation() {
    let (model, state) = world(&[]);
    let clean = camera().render(&model, &state, &mut Rng::new(5));
    let noisy = camera().with_noise(0.001).render(&model, &state, &mut Rng::new(5));
    let again = camera().with_noise(0.001).render(&model, &state, &mut Rng::new(5));
    assert_eq!(noisy, again);
    let e: Vec<f64> = noisy.depth.iter().zip(&clean.depth).map(|(a, b)| (a - b) as f64).collect();
    let mean = e.iter().sum::<f64>() / e.len() as f64;
    let std = (e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / e.len() as f64).sqrt();
    assert!(mean.abs() < 3e-5, "{mean}");
    assert!((std - 0.001).abs() < 3e-5, "{std}");
}

#[test]
fn out_of_range_pixels_read_zero() {
    let (model, state) = world(&[]);
    let mut c = camera();
    c.max_depth = 0.5;
    let img = c.render(&model, &state, &mut Rng::new(1));
    assert!(img.depth.iter().all(|&d| d == 0.0) && img.labels.iter().all(|&l| l == NO_HIT));
    assert_eq!(img.point(3, 3), None);
}

#[test]
fn a_160x120_image_of_a_30_object_pile_takes_a_few_ms() {
    let scene = SceneSpec::new(Catalogue::builtin().get("cylin_m_s").unwrap(), Scenario::Pile, 1).build().unwrap();
    let (model, state) = scene.world();
    let c = DepthCamera::over(&scene.spec.layout.source);
    let mut rng = Rng::new(0);
    c.render(&model, &state, &mut rng);
    let clock = Instant::now();
    let n = 20;
    for _ in 0..n {
        c.render(&model, &state, &mut rng);
    }
    let ms = clock.elapsed().as_secs_f64() * 1e3 / n as f64;
    eprintln!("160x120 depth image of 30 cylin_m_s: {ms:.2} ms");
    assert!(ms < 30.0, "{ms} ms per image");
}

#[test]
fn pgm_and_npy_files_have_the_right_layout() {
    let (model, state) = world(&[(ShapeDef::Sphere { radius: 0.02 }, Vec3::new(0.0, 0.0, 0.02), Quat::IDENTITY)]);
    let img = camera().with_resolution(64, 48).render(&model, &state, &mut Rng::new(1));
    let pgm = img.to_pgm();
    let header = "P5\n# depth in units of 0.1 mm; 0 = no return\n64 48\n65535\n";
    assert!(pgm.starts_with(header.as_bytes()));
    assert_eq!(pgm.len(), header.len() + 2 * 64 * 48);
    // the floor at 0.6 m = 6000 tenths of a millimetre, big-endian
    assert_eq!(u16::from_be_bytes([pgm[header.len()], pgm[header.len() + 1]]), 6000);

    let npy = img.to_npy();
    assert_eq!(&npy[..8], b"\x93NUMPY\x01\x00");
    let len = u16::from_le_bytes([npy[8], npy[9]]) as usize;
    assert_eq!((10 + len) % 64, 0);
    let dict = std::str::from_utf8(&npy[10..10 + len]).unwrap();
    assert!(dict.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (48, 64), }") && dict.ends_with('\n'));
    assert_eq!(npy.len(), 10 + len + 4 * 64 * 48);
    let first = f32::from_le_bytes(npy[10 + len..14 + len].try_into().unwrap());
    assert_eq!(first, img.depth[0]);

    let dir = std::env::temp_dir().join(format!("mog-camera-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    img.write_pgm(dir.join("d.pgm")).unwrap();
    img.write_npy(dir.join("d.npy")).unwrap();
    assert_eq!(std::fs::read(dir.join("d.pgm")).unwrap(), pgm);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pose_observations_carry_the_set_noise() {
    let scene = SceneSpec::new(Catalogue::builtin().get("cube_m_s").unwrap(), Scenario::Surface, 1).build().unwrap();
    let (model, state) = scene.world();
    let objects = &scene.bodies.objects;
    let exact = observe_poses(&model, &state, objects, &PoseNoise::NONE, &mut Rng::new(3));
    for (o, &b) in exact.iter().zip(objects) {
        assert_eq!(o.body, b);
        assert_eq!(o.position, state.body_position(&model, b));
        assert!((o.yaw - yaw_of(state.body_rotation[b as usize])).abs() < 1e-6);
    }
    // many draws: the errors have the set deviations
    let noise = PoseNoise::default();
    let mut rng = Rng::new(4);
    let (mut ex, mut eyaw, mut n) = (0.0f64, 0.0f64, 0);
    for _ in 0..400 {
        for (o, e) in observe_poses(&model, &state, objects, &noise, &mut rng).iter().zip(&exact) {
            ex += ((o.position.x - e.position.x) as f64).powi(2);
            let mut d = (o.yaw - e.yaw) as f64;
            d = (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
            eyaw += d * d;
            n += 1;
        }
    }
    let (sx, syaw) = ((ex / n as f64).sqrt(), (eyaw / n as f64).sqrt());
    assert!((sx - 0.002).abs() < 0.0001, "{sx}");
    assert!((syaw - 2f64.to_radians()).abs() < 0.002, "{syaw}");
}

#[test]
fn yaw_is_the_heading_about_world_z() {
    assert!((yaw_of(Quat::from_rotation_z(0.7)) - 0.7).abs() < 1e-6);
    assert!((yaw_of(Quat::from_rotation_z(-2.0)) + 2.0).abs() < 1e-6);
    // tilted a little: still the heading
    let q = Quat::from_rotation_z(1.0) * Quat::from_rotation_x(0.3);
    assert!((yaw_of(q) - 1.0).abs() < 1e-5);
    // local x straight up: the heading of local y, less a quarter turn
    let up = Quat::from_rotation_z(0.5) * Quat::from_rotation_y(-std::f32::consts::FRAC_PI_2);
    assert!((up * Vec3::X).z > 0.99);
    assert!((yaw_of(up) - 0.5).abs() < 1e-5);
    let up = Quat::from_rotation_z(-3.0) * Quat::from_rotation_y(-std::f32::consts::FRAC_PI_2);
    assert!((yaw_of(up) + 3.0).abs() < 1e-5);
}

/// The default camera keeps 0.6 m over the default bin and rises over a larger one, so that
/// the bin's outer corners stay in view, at the floor and at the rim.
#[test]
fn the_camera_over_a_bin_sees_all_of_it() {
    let standard = BinDef::standard(glam::Vec2::ZERO);
    assert_eq!(DepthCamera::over(&standard).position.z, 0.6);
    for inner in [glam::Vec2::new(0.30, 0.20), glam::Vec2::new(0.6, 0.4), glam::Vec2::new(1.2, 0.3)] {
        let bin = BinDef { inner, centre: glam::Vec2::new(0.1, 0.45), ..standard };
        let camera = DepthCamera::over(&bin);
        let outer = 0.5 * inner + glam::Vec2::splat(bin.wall_thickness);
        for (sx, sy) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
            let corner = bin.centre + outer * glam::Vec2::new(sx, sy);
            for z in [0.0, bin.wall_height] {
                let (u, v, _) = camera.project(corner.extend(z)).unwrap();
                let (w, h) = (camera.width as f32, camera.height as f32);
                assert!(u >= 0.0 && u <= w && v >= 0.0 && v <= h, "{inner:?}: corner {corner:?} at z {z} projects to ({u}, {v}) of {w} x {h}");
            }
        }
    }
}
