//! What a trial records for datasets beyond its rows in `trials` and `rounds`: per round, what
//! the robot saw (the object poses its strategy was given, the depth image), the true poses
//! at that moment, and what the hand felt at the end of the hold (joint positions and
//! efforts, tactile forces). A sweep's `[record]` table turns each part on; all are off by
//! default and cost nothing then.
//!
//! The observation of a round is the last one taken before its grasp: the one the executed
//! plan came from (after a plan's pushes, the look that re-planned the grasp).

use engine::{Quat, Vec3};

use crate::camera::DepthImage;

/// Which parts of a round a trial records (the sweep's `[record]` table, read as it is: each
/// key off unless set, no others).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Recording {
    /// the object poses as the strategy saw them, and the true poses
    pub observations: bool,
    /// the depth image the camera took for the round
    pub depth: bool,
    /// joint positions and efforts and tactile readings at the end of the hold
    pub hand: bool,
}

impl Recording {
    /// whether anything is recorded: then every round has a `RoundObservation`
    pub fn any(&self) -> bool {
        self.observations || self.depth || self.hand
    }

    /// the parts recorded, by their `[record]` keys: `observations,depth`
    pub fn text(&self) -> String {
        let parts = [(self.observations, "observations"), (self.depth, "depth"), (self.hand, "hand")];
        parts.iter().filter(|(on, _)| *on).map(|(_, name)| *name).collect::<Vec<_>>().join(",")
    }
}

/// An object's pose in a round's record: its id, centre and orientation.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ObjectPose {
    /// the scene index of the object (`truth`, pose estimates) or the depth segment's number
    pub id: u32,
    /// [m]
    pub position: Vec3,
    pub rotation: Quat,
}

/// depth in the recorded image: units of 0.1 mm, so a uint16 reaches 6.5535 m
pub const DEPTH_UNITS_PER_METRE: f32 = 10_000.0;

/// A depth image as recorded: row-major uint16 in 0.1 mm, 0 where the ray hit nothing.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedDepth {
    pub width: u32,
    pub height: u32,
    pub depth: Vec<u16>,
}

impl RecordedDepth {
    /// The image in 0.1 mm steps, rounded to the nearest; depths beyond 6.5535 m read the
    /// largest value (the camera's range is 3 m).
    pub fn of(image: &DepthImage) -> RecordedDepth {
        let depth = image.depth.iter().map(|&d| (d * DEPTH_UNITS_PER_METRE).round().clamp(0.0, u16::MAX as f32) as u16).collect();
        RecordedDepth { width: image.intrinsics.width, height: image.intrinsics.height, depth }
    }
}

/// One round's record for a dataset. Parts the sweep does not record are empty. Which bin
/// the round looked into is the round's own (`RoundRecord::returning`: the target bin).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RoundObservation {
    /// the objects as the strategy saw them (`[record] observations`)
    pub seen: Vec<ObjectPose>,
    /// every object of the scene at the same moment, by scene index (`[record] observations`)
    pub truth: Vec<ObjectPose>,
    /// the camera's image (`[record] depth`)
    pub depth: Option<RecordedDepth>,
    /// the hand's joints at the end of the hold, in the hand's joint order (`[record] hand`):
    /// angles [rad] or slides [m]
    pub joint_position: Vec<f32>,
    /// motor plus spring effort of each joint [N m or N]
    pub joint_effort: Vec<f32>,
    /// contact normal force on each link, in the hand's link order, then the palm [N]
    pub tactile: Vec<f32>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{DepthCamera, Intrinsics};

    #[test]
    fn depth_is_kept_to_a_tenth_of_a_millimetre() {
        let camera = DepthCamera::over(&crate::scenes::Layout::default().source).with_resolution(2, 2);
        let intrinsics = Intrinsics { width: 2, height: 2, ..camera.intrinsics() };
        let image = DepthImage { intrinsics, camera, depth: vec![0.0, 0.612_34, 0.599_96, 9.0], labels: vec![0; 4] };
        let recorded = RecordedDepth::of(&image);
        assert_eq!(recorded.depth, [0, 6123, 6000, u16::MAX]);
        assert_eq!((recorded.width, recorded.height), (2, 2));
        for (&d, &r) in image.depth[..3].iter().zip(&recorded.depth) {
            assert!((d - r as f32 / DEPTH_UNITS_PER_METRE).abs() <= 0.5 / DEPTH_UNITS_PER_METRE + 1e-7);
        }
    }

    #[test]
    fn the_text_names_the_parts_recorded() {
        assert_eq!(Recording::default().text(), "");
        assert!(!Recording::default().any());
        let two = Recording { observations: true, hand: true, ..Recording::default() };
        assert_eq!(two.text(), "observations,hand");
        assert!(two.any());
    }
}
