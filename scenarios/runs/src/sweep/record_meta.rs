//! The `observations` table's file metadata: what its lists mean, so a dataset reads without
//! this code. Values are JSON, in each Parquet file's key-value metadata (Python:
//! `json.loads(pyarrow.parquet.read_metadata(path).metadata[b"mogbench.hands"])`).
//!
//! - `mogbench.hands`: per hand of the sweep, the names of its joints (the order of
//!   `joint_position` and `joint_effort`) and of its tactile cells (the order of `tactile`:
//!   every link, then `palm`).
//! - `mogbench.cameras`: per `[overrides]` variant and bin, the camera a round looking into
//!   that bin used: image size, pinhole intrinsics in pixels, optical centre in the world [m]
//!   and its rotation from the camera frame to the world (x, y, z, w).
//! - `mogbench.camera_frame`, `mogbench.depth_units`, `mogbench.pose_frame`: the conventions.

use std::fmt::Write as _;

use engine::{ModelBuilder, Quat, Settings, Vec3};
use scenarios::camera::DepthCamera;
use scenarios::hands::HandParams;
use scenarios::protocols::TrialSettings;
use scenarios::recording::DEPTH_UNITS_PER_METRE;
use scenarios::scenes::Layout;

use super::file::Sweep;

/// The camera looks straight down: its OpenCV frame (x right, y down, z forward) is the
/// world's turned half a turn about x.
const WORLD_FROM_CAMERA: Quat = Quat::from_xyzw(1.0, 0.0, 0.0, 0.0);

/// The key-value metadata of the `observations` parts of `sweep`.
pub fn observations_metadata(sweep: &Sweep) -> Vec<(String, String)> {
    vec![
        ("mogbench.hands".into(), hands_json(&sweep.hands)),
        ("mogbench.cameras".into(), cameras_json(sweep)),
        (
            "mogbench.camera_frame".into(),
            "OpenCV: x right, y down, z forward; the camera looks along world -z with camera x = world x, camera y = world -y; depth is the distance along camera z; pixel (u, v) is column u, row v, centred on integer coordinates".into(),
        ),
        ("mogbench.depth_units".into(), format!("uint16, {} per metre (0.1 mm); 0: the ray hit nothing", DEPTH_UNITS_PER_METRE)),
        ("mogbench.pose_frame".into(), "world frame; position of the object's shape frame [m], rotation a unit quaternion (qx, qy, qz, qw)".into()),
    ]
}

fn quoted(names: impl IntoIterator<Item = impl AsRef<str>>) -> String {
    let items: Vec<String> = names.into_iter().map(|n| format!("\"{}\"", n.as_ref())).collect();
    format!("[{}]", items.join(", "))
}

/// `{"robotiq_2f85": {"joints": [...], "tactile": [..., "palm"]}, ...}`; hands without a
/// built-in model are left out.
fn hands_json(hands: &[String]) -> String {
    let mut entries = Vec::new();
    for name in hands {
        let Ok(params) = HandParams::builtin(name) else { continue };
        let hand = params.add_to(&mut ModelBuilder::new(Settings::default()), Vec3::ZERO, Quat::IDENTITY, 1);
        let joints = quoted(hand.joints.iter().map(|j| j.name.as_str()));
        let tactile = quoted(hand.tactile_names());
        entries.push(format!("\"{name}\": {{\"joints\": {joints}, \"tactile\": {tactile}}}"));
    }
    format!("{{{}}}", entries.join(", "))
}

/// One entry per variant and bin: `[{"variant": 0, "bin": "source", "width": 160, ...}]`.
fn cameras_json(sweep: &Sweep) -> String {
    let (width, height) = TrialSettings::default().camera_resolution;
    let mut entries = Vec::new();
    for (variant, params) in sweep.variants().iter().enumerate() {
        let layout = Layout::default().with_overrides(&params.scene);
        for (bin, def) in [("source", &layout.source), ("target", &layout.target)] {
            let camera = DepthCamera::over(def).with_resolution(width, height);
            let k = camera.intrinsics();
            let (p, q) = (camera.position, WORLD_FROM_CAMERA);
            let mut e = String::new();
            let _ = write!(
                e,
                "{{\"variant\": {variant}, \"bin\": \"{bin}\", \"width\": {}, \"height\": {}, \"fx\": {}, \"fy\": {}, \"cx\": {}, \"cy\": {}, \"position\": [{}, {}, {}], \"world_from_camera\": [{}, {}, {}, {}]}}",
                k.width,
                k.height,
                k.fx,
                k.fy,
                k.cx,
                k.cy,
                p.x,
                p.y,
                p.z,
                q.x,
                q.y,
                q.z,
                q.w
            );
            entries.push(e);
        }
    }
    format!("[{}]", entries.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hands_list_their_joints_and_tactile_cells_in_the_order_of_the_readings() {
        let json = hands_json(&["robotiq_2f85".into(), "barrett_bh8".into(), "no_such_hand".into()]);
        let robotiq = HandParams::builtin("robotiq_2f85").unwrap().add_to(&mut ModelBuilder::new(Settings::default()), Vec3::ZERO, Quat::IDENTITY, 1);
        let first_joint = format!("\"robotiq_2f85\": {{\"joints\": [\"{}\"", robotiq.joints[0].name);
        assert!(json.starts_with(&format!("{{{first_joint}")), "{json}");
        assert!(json.contains("\"barrett_bh8\": {\"joints\": ["));
        assert!(!json.contains("no_such_hand"));
        assert_eq!(json.matches("\"palm\"]").count(), 2);
    }

    #[test]
    fn every_variant_has_a_camera_per_bin() {
        let text = r#"
name = "c"
seed = 1
trials = 1
hands = ["robotiq_2f85"]
objects = ["cube_m_s"]
scenarios = ["pile"]
[[protocol]]
kind = "opo"
targets = [1]
[overrides]
bin_width = [0.3, 0.6]
"#;
        let json = cameras_json(&Sweep::from_toml("c", text).unwrap());
        assert_eq!(json.matches("\"variant\": ").count(), 4);
        assert_eq!(json.matches("\"bin\": \"target\"").count(), 2);
        // the default camera: 0.6 m over the source bin's floor, 160 x 120
        assert!(json.starts_with("[{\"variant\": 0, \"bin\": \"source\", \"width\": 160, \"height\": 120,"), "{json}");
        assert_eq!(json.matches("\"world_from_camera\": [1, 0, 0, 0]").count(), 4);
    }
}
