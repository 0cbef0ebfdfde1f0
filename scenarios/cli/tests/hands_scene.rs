//! `[[hand]]` in scene files, end to end through the `mog` binary: the shipped hand scenes
//! grasp and lift their object, `joints.parquet` has its columns and one row per joint per
//! sample, and bad hand tables are one-line input errors (exit 2) that write nothing.

mod scene_support;

use std::path::{Path, PathBuf};

use arrow_schema::DataType;
use scene_support::{run_scene as run, scene_path, text, Table};

fn scratch(name: &str) -> PathBuf {
    scene_support::scratch("hands", name)
}

/// Runs a shipped hand scene and checks its object ends lifted by at least `lift` (it may
/// settle deeper into the hand than where it was grasped) and at rest in the hand; returns
/// the output directory.
fn lifts(scene: &str, seconds: &str, object: &str, z0: f32, lift: f32) -> PathBuf {
    let out = scratch(scene);
    let o = run(&scene_path(&format!("{scene}.toml")), &out, &["--seconds", seconds]);
    assert!(o.status.success(), "{scene}: stderr: {}", text(&o.stderr));
    let t = Table::read(&out.join("trajectory.parquet"));
    let z = t.where_f32("body", object, "z");
    let end = *z.last().unwrap();
    assert!(end > z0 + lift - 0.01 && end < z0 + lift + 0.06, "{scene}: {object} ends at z = {end}, lifted from {z0} by {lift}");
    // at rest in the hand: over the last 0.4 s (the trajectory's last 20 samples, one every
    // 10 steps) it neither slips nor moves faster than 1 mm/s on average; a single sample
    // would judge the contact jitter of the moment instead
    let vz = t.where_f32("body", object, "vz");
    let last = &vz[vz.len().saturating_sub(20)..];
    let rms = (last.iter().map(|v| v * v).sum::<f32>() / last.len() as f32).sqrt();
    assert!(rms < 1e-3, "{scene}: {object} still moving, {rms} m/s rms over the last 0.4 s: {last:?}");
    let slip = z[z.len().saturating_sub(20)..].iter().fold((f32::MAX, f32::MIN), |(lo, hi), &z| (lo.min(z), hi.max(z)));
    assert!(slip.1 - slip.0 < 5e-4, "{scene}: {object} slips {} m over the last 0.4 s", slip.1 - slip.0);
    // hand links are in the trajectory as hand/<link>
    assert!(t.str("body").iter().any(|b| b == "hand/palm"), "{scene}: no hand/palm in the trajectory");
    out
}

#[test]
fn robotiq_cube_scene_lifts_the_cube() {
    let out = lifts("robotiq_cube", "6", "cube", 0.0175, 0.175);
    // joints.parquet: the exact columns, one row per joint per trajectory sample
    let j = Table::read(&out.join("joints.parquet"));
    assert_eq!(
        j.columns(),
        [
            ("time".to_string(), DataType::Float64),
            ("joint".to_string(), DataType::Utf8),
            ("position".to_string(), DataType::Float32),
            ("velocity".to_string(), DataType::Float32),
            ("effort".to_string(), DataType::Float32),
        ]
    );
    let samples = 3000 / 10 + 1;
    assert_eq!(j.rows(), 2 * samples);
    let times = j.f64("time");
    assert_eq!((times[0], times[1]), (0.0, 0.0));
    assert!((times[times.len() - 1] - 6.0).abs() < 1e-6);
    // the slides stall on the 35 mm cube (25 mm each) pushing with the 20 N grip force
    for joint in ["hand/slide_left", "hand/slide_right"] {
        let q = *j.where_f32("joint", joint, "position").last().unwrap();
        assert!((q - 0.025).abs() < 1e-3, "{joint} at {q} m");
        let effort = *j.where_f32("joint", joint, "effort").last().unwrap();
        assert!((effort - 20.0).abs() < 0.5, "{joint} effort {effort} N");
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn barrett_sphere_scene_lifts_the_sphere() {
    let out = lifts("barrett_sphere", "5", "sphere", 0.02, 0.15);
    let j = Table::read(&out.join("joints.parquet"));
    assert_eq!(j.rows(), 9 * (2500 / 10 + 1), "spread 1 and 2, finger 3's fixed mount, three proximal and three distal joints");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn softhand_cylinder_scene_lifts_the_cylinder() {
    let out = lifts("softhand_cylinder", "5", "cylinder", 0.035, 0.1);
    let j = Table::read(&out.join("joints.parquet"));
    assert_eq!(j.rows(), 19 * (2500 / 10 + 1), "19 joints");
    std::fs::remove_dir_all(&out).unwrap();
}

const FLOOR: &str = "[[body]]\nname = \"floor\"\ntype = \"static\"\nshape = { type = \"halfspace\" }\n";

fn rejects(name: &str, scene: &str, expected: &[&str]) {
    scene_support::rejects("hands", name, scene, expected)
}

fn hand(model: &str, commands: &str) -> String {
    format!("{FLOOR}\n[[hand]]\nmodel = \"{model}\"\nposition = [0.0, 0.0, 0.2]\ncommands = [\n{commands}\n]\n")
}

#[test]
fn an_unknown_hand_model_lists_the_valid_ones() {
    rejects(
        "model",
        &hand("robotiq_2f58", ""),
        &["scene.toml:7:9: hand #0: model: unknown hand model 'robotiq_2f58'", "'robotiq_2f85', 'barrett_bh8', 'softhand2'"],
    );
}

#[test]
fn bad_hand_commands_name_the_command_and_the_field() {
    rejects(
        "force",
        &hand("robotiq_2f85", "{ at = 1.0, close = true, force = 300.0 }"),
        &["hand #0 (robotiq_2f85): commands[0]: force: must be in [20, 235] N"],
    );
    rejects("aperture", &hand("robotiq_2f85", "{ at = 0.0, open = 0.1 }"), &["commands[0]: open: must be in [0, 0.085] m"]);
    rejects("synergies", &hand("robotiq_2f85", "{ at = 0.0, open = [0.5, 0.0] }"), &["commands[0]: open: robotiq_2f85 opens to an aperture"]);
    rejects("spread", &hand("softhand2", "{ at = 0.0, spread = 1.0 }"), &["commands[0]: spread: only barrett_bh8 spreads"]);
    rejects(
        "two",
        &hand("barrett_bh8", "{ at = 0.0, close = true, move_to = [0.0, 0.0, 0.1] }"),
        &["commands[0]: one action per command, got close and move_to"],
    );
    rejects("option", &hand("barrett_bh8", "{ at = 0.0, open = 0.1, force = 3.0 }"), &["commands[0]: force: not an option of this command"]);
    rejects("key", &hand("barrett_bh8", "{ at = 0.0, clos = true }"), &["hand #0 (barrett_bh8): commands: unknown field `clos`"]);
    rejects("speed", &hand("softhand2", "{ at = 0.0, move_to = [0.0, 0.0, 0.1], speed = -1.0 }"), &["commands[0]: move_to: speed must be positive"]);
    rejects("sh-force", &hand("softhand2", "{ at = 0.0, close = true, force = 100.0 }"), &["commands[0]: force: must be in (0, 62] N"]);
}

#[test]
fn a_hand_can_take_its_parameters_from_a_file() {
    let dir = scratch("params");
    std::fs::create_dir_all(&dir).unwrap();
    let shipped = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/hands/robotiq_2f85.toml")).unwrap();
    std::fs::write(dir.join("soft.toml"), shipped.replace("grip_force_max = 235.0", "grip_force_max = 100.0")).unwrap();
    let scene = format!("{FLOOR}\n[[hand]]\nmodel = \"robotiq_2f85\"\nparams = \"soft.toml\"\ncommands = [{{ at = 0.0, close = true, force = 150.0 }}]\n");
    std::fs::write(dir.join("scene.toml"), scene).unwrap();
    let o = run(&dir.join("scene.toml"), &dir.join("out"), &["--seconds", "0.1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("force: must be in [20, 100] N"), "{}", text(&o.stderr));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn several_hands_are_named_hand_hand1() {
    let dir = scratch("two");
    std::fs::create_dir_all(&dir).unwrap();
    let scene =
        format!("{FLOOR}\n[[hand]]\nmodel = \"robotiq_2f85\"\nposition = [0.0, 0.0, 0.2]\n\n[[hand]]\nmodel = \"barrett_bh8\"\nposition = [0.5, 0.0, 0.3]\n");
    std::fs::write(dir.join("scene.toml"), scene).unwrap();
    let out = dir.join("out");
    let o = run(&dir.join("scene.toml"), &out, &["--seconds", "0.1"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let bodies = Table::read(&out.join("trajectory.parquet")).str("body");
    assert!(bodies.iter().any(|b| b == "hand/pad_left") && bodies.iter().any(|b| b == "hand1/f3_distal"), "{bodies:?}");
    let joints = Table::read(&out.join("joints.parquet")).str("joint");
    assert!(joints.iter().any(|j| j == "hand/slide_right") && joints.iter().any(|j| j == "hand1/spread_1"));
    std::fs::remove_dir_all(&dir).unwrap();
}
