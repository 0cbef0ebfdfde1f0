//! What a round keeps for its dataset record (`TrialSpec::record`): the last look into a bin
//! before the grasp (what the strategy was given, the true poses at that moment, the camera's
//! image) and, after the hold, what the hand feels. Nothing here draws from the trial's
//! random stream, so a trial does the same with recording on or off.

use super::world::TrialWorld;
use crate::camera::{DepthCamera, DepthImage};
use crate::recording::{Bin, ObjectPose, RecordedDepth, RoundObservation};
use crate::rng::{name_key, Rng};
use crate::strategies::Observation;

/// A look into a bin, as recorded.
#[derive(Clone, Debug, PartialEq)]
pub struct Look {
    pub bin: Bin,
    pub seen: Vec<ObjectPose>,
    pub truth: Vec<ObjectPose>,
    pub depth: Option<RecordedDepth>,
}

/// Keeps the look that produced `observation` for the round's record, when the trial records
/// one. `image` is the one the strategy perceived, if it observed through the camera;
/// otherwise, with `[record] depth`, `camera` takes one for the record alone, its noise drawn
/// from a stream of the trial's seed and the look's number.
pub(super) fn keep_look(world: &TrialWorld, bin: Bin, observation: &Observation, camera: &DepthCamera, image: Option<&DepthImage>) {
    let number = world.looks.get();
    world.looks.set(number + 1);
    let recording = world.recording;
    if !recording.any() {
        return;
    }
    let (model, state) = (world.model(), &world.state);
    let (seen, truth) = if recording.observations {
        let seen = observation.objects.iter().map(|o| ObjectPose { id: o.id, position: o.position, rotation: o.rotation }).collect();
        let truth = world
            .objects()
            .iter()
            .enumerate()
            .map(|(id, &b)| ObjectPose { id: id as u32, position: state.body_position(model, b), rotation: state.body_rotation[b as usize] })
            .collect();
        (seen, truth)
    } else {
        (Vec::new(), Vec::new())
    };
    let depth = recording.depth.then(|| match image {
        Some(image) => RecordedDepth::of(image),
        None => {
            let scene = world.shared.scene.range();
            let mut rng = Rng::derived(world.seed, &[name_key("record_depth"), number as u64]);
            RecordedDepth::of(&camera.render_filtered(model, state, |b| scene.contains(&b), &mut rng))
        }
    });
    *world.last_look.borrow_mut() = Some(Look { bin, seen, truth, depth });
}

/// The round's record after the hold: its last look and what the hand feels now. `None`
/// when the trial records nothing.
pub(super) fn round_observation(world: &TrialWorld) -> Option<Box<RoundObservation>> {
    let recording = world.recording;
    if !recording.any() {
        return None;
    }
    let look = world.last_look.borrow_mut().take().unwrap_or(Look { bin: Bin::Source, seen: Vec::new(), truth: Vec::new(), depth: None });
    let (model, state, hand) = (world.model(), &world.state, &world.shared.hand);
    let (mut joint_position, mut joint_effort, mut tactile) = (Vec::new(), Vec::new(), Vec::new());
    if recording.hand {
        for reading in hand.joint_readings(state) {
            joint_position.push(reading.position);
            joint_effort.push(reading.effort);
        }
        tactile = (0..hand.links.len()).map(|k| hand.link_force(model, state, k)).chain([hand.palm_force(model, state)]).collect();
    }
    Some(Box::new(RoundObservation { bin: look.bin, seen: look.seen, truth: look.truth, depth: look.depth, joint_position, joint_effort, tactile }))
}
