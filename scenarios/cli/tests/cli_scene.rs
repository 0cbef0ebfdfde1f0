//! End-to-end tests of `mog scene run`: the binary on the shipped scenes and on broken ones,
//! with the Parquet output read back through the arrow reader.

mod scene_support;

use std::path::Path;

use arrow_schema::DataType;
use scene_support::{run_scene, scene_path, text, Table};

fn scratch(name: &str) -> std::path::PathBuf {
    scene_support::scratch("cli", name)
}

#[test]
fn cube_on_floor_writes_trajectory_and_frames() {
    let out = scratch("cube");
    let scene = scene_path("cube_on_floor.toml");
    let o = run_scene(&scene, &out, &["--seconds", "0.5"]);
    assert!(o.status.success(), "stderr: {}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(stdout.contains("250 steps") && stdout.contains("status running"), "summary: {stdout}");

    // trajectory: exact columns, 2 bodies x 26 samples (steps 0, 10, ..., 250)
    let t = Table::read(&out.join("trajectory.parquet"));
    let f32_cols = ["x", "y", "z", "qx", "qy", "qz", "qw", "vx", "vy", "vz", "wx", "wy", "wz"];
    let mut expected = vec![("time".to_string(), DataType::Float64), ("body".to_string(), DataType::Utf8)];
    expected.extend(f32_cols.iter().map(|c| (c.to_string(), DataType::Float32)));
    assert_eq!(t.columns(), expected);
    assert_eq!(t.rows(), 2 * 26);
    let times = t.f64("time");
    assert_eq!(times[0], 0.0);
    assert!((times[times.len() - 1] - 0.5).abs() < 1e-6, "last sample at {}", times[times.len() - 1]);
    assert!(times.windows(2).all(|w| w[1] >= w[0]));
    let bodies = t.str("body");
    assert_eq!(bodies.iter().filter(|b| *b == "cube").count(), 26);
    assert_eq!(bodies.iter().filter(|b| *b == "floor").count(), 26);

    // the cube rests: z within 1 mm of its half height the whole time
    let z = t.body_f32("cube", "z");
    assert_eq!(z.len(), 26);
    for (k, z) in z.iter().enumerate() {
        assert!((z - 0.0175).abs() < 1e-3, "sample {k}: cube z = {z}");
    }
    assert!(t.body_f32("floor", "z").iter().all(|z| *z == -0.01));
    assert!(t.body_f32("cube", "qw").iter().all(|w| (w.abs() - 1.0).abs() < 1e-3));

    // frames: one row per step
    let f = Table::read(&out.join("frames.parquet"));
    assert_eq!(
        f.columns(),
        [
            ("time".to_string(), DataType::Float64),
            ("contacts".to_string(), DataType::UInt32),
            ("max_penetration".to_string(), DataType::Float32),
            ("kinetic_energy".to_string(), DataType::Float64),
        ]
    );
    assert_eq!(f.rows(), 250);
    let ft = f.f64("time");
    assert!((ft[0] - 0.002).abs() < 1e-9 && (ft[249] - 0.5).abs() < 1e-6);
    assert!(f.u32("contacts").iter().any(|&c| c >= 4), "a resting box has a 4-point manifold");
    assert!(f.f32("max_penetration").iter().all(|&p| (0.0..1e-3).contains(&p)));
    assert!(f.f64("kinetic_energy").iter().all(|&e| (0.0..1e-4).contains(&e)));

    // metadata: version, the scene text, the run parameters, the outcome
    let scene_text = std::fs::read_to_string(&scene).unwrap();
    for table in [&t, &f] {
        assert_eq!(table.meta("mogbench.version"), env!("CARGO_PKG_VERSION"));
        assert_eq!(table.meta("mogbench.scene.toml"), scene_text);
        assert_eq!(table.meta("mogbench.seconds"), "0.5");
        assert_eq!(table.meta("mogbench.dt"), "0.002");
        assert_eq!(table.meta("mogbench.every"), "10");
        assert_eq!(table.meta("mogbench.steps_taken"), "250");
        assert_eq!(table.meta("mogbench.status"), "running");
    }
    // nothing but the two tables is left behind
    let mut files: Vec<String> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    files.sort();
    assert_eq!(files, ["frames.parquet", "trajectory.parquet"]);
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn every_samples_step_zero_every_nth_and_the_last_step() {
    let out = scratch("every");
    let o = run_scene(&scene_path("cube_on_floor.toml"), &out, &["--seconds", "0.1", "--every", "7"]);
    assert!(o.status.success(), "stderr: {}", text(&o.stderr));
    // 50 steps: samples at 0, 7, ..., 49 and 50
    let t = Table::read(&out.join("trajectory.parquet"));
    let mut times: Vec<f64> = t.f64("time");
    times.dedup();
    let steps: Vec<u64> = times.iter().map(|t| (t / 0.002f32 as f64).round() as u64).collect();
    assert_eq!(steps, [0, 7, 14, 21, 28, 35, 42, 49, 50]);
    assert_eq!(t.rows(), 2 * 9);
    assert_eq!(Table::read(&out.join("frames.parquet")).rows(), 50);
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn bounce_rebounds_to_about_e_squared_of_the_drop() {
    let out = scratch("bounce");
    let o = run_scene(&scene_path("bounce.toml"), &out, &["--seconds", "1.0", "--every", "1"]);
    assert!(o.status.success(), "stderr: {}", text(&o.stderr));
    let t = Table::read(&out.join("trajectory.parquet"));
    let z = t.body_f32("ball", "z");
    let vz = t.body_f32("ball", "vz");
    // first impact: where the velocity turns upward; then the apex of the first rebound
    let impact = vz.windows(2).position(|w| w[0] < 0.0 && w[1] > 0.0).expect("the ball bounces");
    let apex = (impact + 1..vz.len()).find(|&k| vz[k] <= 0.0).expect("the rebound peaks");
    let (r, drop) = (0.02, 0.5 - 0.02);
    let rebound = z[apex] - r;
    let expected = 0.8f32 * 0.8 * drop;
    assert!((rebound - expected).abs() < 0.05 * expected, "rebound {rebound} m, expected about {expected} m");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn kinematic_pusher_moves_at_its_velocity_and_pushes_the_cubes() {
    let out = scratch("pusher");
    let o = run_scene(&scene_path("kinematic_pusher.toml"), &out, &["--seconds", "1.5"]);
    assert!(o.status.success(), "stderr: {}", text(&o.stderr));
    let t = Table::read(&out.join("trajectory.parquet"));
    let px = t.body_f32("pusher", "x");
    let times = t.f64("time");
    let end = *times.last().unwrap() as f32;
    assert!((px.last().unwrap() - (-0.08 + 0.1 * end)).abs() < 1e-4, "pusher at {}", px.last().unwrap());
    assert!(t.body_f32("pusher", "vx").iter().all(|v| *v == 0.1));
    // every cube ends ahead of the pusher's front face, and has been moved forward
    let front = px.last().unwrap() + 0.01;
    for (cube, x0) in [("cube_0", 0.0), ("cube_1", 0.0), ("cube_2", 0.05)] {
        let x = *t.body_f32(cube, "x").last().unwrap();
        assert!(x > front, "{cube} at x = {x}, pusher front at {front}");
        assert!(x > x0 + 0.01, "{cube} was not pushed: x = {x}");
        let z = *t.body_f32(cube, "z").last().unwrap();
        assert!(z > 0.0 && z < 0.06, "{cube} at z = {z}");
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn mixed_shapes_settle_inside_the_bin() {
    let out = scratch("mixed");
    let o = run_scene(&scene_path("mixed_shapes.toml"), &out, &["--seconds", "2.0"]);
    assert!(o.status.success(), "stderr: {}", text(&o.stderr));
    let t = Table::read(&out.join("trajectory.parquet"));
    for body in ["sphere", "box", "cylinder", "cone", "capsule", "ellipsoid", "wedge", "tetrahedron", "ball"] {
        let (x, y, z) = (t.body_f32(body, "x"), t.body_f32(body, "y"), t.body_f32(body, "z"));
        assert_eq!(x.len(), 101, "{body}: one sample per 10 steps");
        let (x, y, z) = (*x.last().unwrap(), *y.last().unwrap(), *z.last().unwrap());
        assert!(x.abs() < 0.12 && y.abs() < 0.12, "{body} left the bin: ({x}, {y})");
        assert!(z > 0.0 && z < 0.04, "{body} not on the floor: z = {z}");
    }
    let f = Table::read(&out.join("frames.parquet"));
    let energy = f.f64("kinetic_energy");
    assert!(*energy.last().unwrap() < 1e-5, "still moving after 2 s: {} J", energy.last().unwrap());
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_diverging_world_stops_writes_its_tables_and_exits_3() {
    let dir = scratch("diverge");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("fast.toml");
    std::fs::write(
        &scene,
        "[world]\ndivergence_speed = 1.0\n\n[[body]]\nname = \"bullet\"\ntype = \"dynamic\"\nshape = { type = \"sphere\", radius = 0.01 }\nvelocity = [5.0, 0.0, 0.0]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = run_scene(&scene, &out, &["--seconds", "1.0"]);
    assert_eq!(o.status.code(), Some(3), "stdout: {} stderr: {}", text(&o.stdout), text(&o.stderr));
    assert!(text(&o.stdout).contains("diverged at step 1"), "summary: {}", text(&o.stdout));
    let f = Table::read(&out.join("frames.parquet"));
    assert_eq!(f.rows(), 1);
    assert!(f.meta("mogbench.status").starts_with("diverged at step 1"));
    let t = Table::read(&out.join("trajectory.parquet"));
    assert_eq!(t.rows(), 2, "step 0 and the step that diverged");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn rejects(name: &str, scene: &str, expected: &[&str]) {
    scene_support::rejects("cli", name, scene, expected)
}

const GOOD: &str = "[[material]]
name = \"wood\"
friction = 0.5

[[body]]
name = \"floor\"
type = \"static\"
shape = { type = \"halfspace\" }
material = \"wood\"

[[body]]
name = \"cube\"
type = \"dynamic\"
shape = { type = \"box\", half_extents = [0.02, 0.02, 0.02] }
position = [0.0, 0.0, 0.02]
material = \"wood\"
";

#[test]
fn the_good_scene_of_the_bad_input_tests_runs() {
    let dir = scratch("good");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.toml");
    std::fs::write(&path, GOOD).unwrap();
    let o = run_scene(&path, &dir.join("out"), &["--seconds", "0.1"]);
    assert!(o.status.success(), "stderr: {}", text(&o.stderr));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_syntax_error_names_line_and_column() {
    let bad = GOOD.replace("position = [0.0, 0.0, 0.02]", "position = [0.0, 0.0, 0.02)");
    rejects("syntax", &bad, &["scene.toml:15:27: ", "invalid array"]);
}

#[test]
fn an_unknown_key_is_named() {
    let bad = GOOD.replace("position = [0.0, 0.0, 0.02]", "position = [0.0, 0.0, 0.02]\ncolour = \"red\"");
    rejects("unknown-key", &bad, &["scene.toml:16:1: body 'cube' (#1): unknown field `colour`", "`density`"]);
    let bad = GOOD.replace("[[material]]", "[world]\ngravty = [0.0, 0.0, -9.81]\n\n[[material]]");
    rejects("unknown-world-key", &bad, &["scene.toml:2:1: world: unknown field `gravty`", "`gravity`"]);
    let bad = GOOD.replace("half_extents = [0.02, 0.02, 0.02]", "half_extents = [0.02, 0.02, 0.02], radius = 0.1");
    rejects("unknown-shape-key", &bad, &["body 'cube' (#1): shape: unknown field `radius`", "`half_extents`"]);
}

#[test]
fn a_bad_radius_is_named() {
    let bad = GOOD.replace("{ type = \"box\", half_extents = [0.02, 0.02, 0.02] }", "{ type = \"sphere\", radius = -1 }");
    rejects("radius", &bad, &["scene.toml: body 'cube' (#1): shape.radius: must be a positive length in metres, got -1"]);
}

#[test]
fn an_unknown_material_lists_the_known_ones() {
    let bad = GOOD.replace("position = [0.0, 0.0, 0.02]\nmaterial = \"wood\"", "position = [0.0, 0.0, 0.02]\nmaterial = \"wod\"");
    rejects("material", &bad, &["body 'cube' (#1): material: unknown material 'wod'; known materials: 'wood', 'default'"]);
}

#[test]
fn an_unknown_shape_type_lists_the_valid_ones() {
    let bad = GOOD.replace("type = \"halfspace\"", "type = \"plane\"");
    rejects("shape-type", &bad, &["body 'floor' (#0): shape: unknown variant `plane`", "`sphere`", "`convex`", "`halfspace`"]);
}

#[test]
fn wrong_types_and_missing_keys_are_named() {
    let bad = GOOD.replace("position = [0.0, 0.0, 0.02]", "position = [0.0, 0.02]");
    rejects("length", &bad, &["body 'cube' (#1): position: invalid length 2"]);
    let bad = GOOD.replace("type = \"dynamic\"", "type = \"dynamc\"");
    rejects("kind", &bad, &["body 'cube' (#1): type: unknown variant `dynamc`", "`kinematic`"]);
    let bad = GOOD.replace("name = \"cube\"\n", "");
    rejects("missing-name", &bad, &["body #1: missing field `name`"]);
    let bad = GOOD.replace("position = [0.0, 0.0, 0.02]", "density = 1000.0\nmass = 1.0");
    rejects("density-and-mass", &bad, &["body 'cube' (#1): mass: give density or mass, not both"]);
    let bad = GOOD.replace("name = \"floor\"\ntype = \"static\"", "name = \"cube\"\ntype = \"static\"");
    rejects("duplicate-name", &bad, &["body 'cube' (#1): name: body #0 already has this name"]);
    let bad = GOOD.replace("[[material]]", "[world]\ndt = -0.002\n\n[[material]]");
    rejects("dt", &bad, &["scene.toml: world: dt must be positive"]);
}

#[test]
fn a_missing_scene_file_is_an_input_error() {
    let out = scratch("missing");
    let o = run_scene(Path::new("/nonexistent/scene.toml"), &out, &["--seconds", "0.1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("/nonexistent/scene.toml: cannot read the scene file"), "{}", text(&o.stderr));
    assert!(!out.exists());
}

#[test]
fn bad_arguments_exit_2() {
    let out = scratch("args");
    let scene = scene_path("cube_on_floor.toml");
    for extra in [&["--seconds", "-1"][..], &["--seconds", "0.1", "--every", "0"], &["--seconds", "0.0001"], &[]] {
        let o = run_scene(&scene, &out, extra);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", text(&o.stderr));
        assert!(!out.exists(), "{extra:?}");
    }
}

#[test]
fn an_existing_output_directory_needs_force() {
    let out = scratch("exists");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "keep me").unwrap();
    let scene = scene_path("cube_on_floor.toml");
    let o = run_scene(&scene, &out, &["--seconds", "0.1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("is not empty") && text(&o.stderr).contains("--force"), "{}", text(&o.stderr));
    assert!(!out.join("trajectory.parquet").exists() && !out.join("frames.parquet").exists());

    let o = run_scene(&scene, &out, &["--seconds", "0.1", "--force"]);
    assert!(o.status.success(), "stderr: {}", text(&o.stderr));
    assert_eq!(Table::read(&out.join("frames.parquet")).rows(), 50);
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "keep me");

    // an empty directory is fine without --force
    let empty = scratch("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert!(run_scene(&scene, &empty, &["--seconds", "0.1"]).status.success());
    std::fs::remove_dir_all(&out).unwrap();
    std::fs::remove_dir_all(&empty).unwrap();
}
