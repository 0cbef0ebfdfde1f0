//! What a round keeps for its dataset record (`TrialSpec::record`): the last look into a bin
//! before the grasp (what the strategy was given, the true poses at that moment, the camera's
//! image) and, after the hold, what the hand feels. Nothing here draws from the trial's
//! random stream, so a trial does the same with recording on or off.

use std::cell::{Cell, RefCell};

use super::world::TrialWorld;
use crate::camera::{DepthCamera, DepthImage};
use crate::recording::{Bin, ObjectPose, RecordedDepth, Recording, RoundObservation};
use crate::rng::{name_key, Rng};
use crate::strategies::Observation;

/// A trial's recorder: what it records and the last look it keeps. Looks are taken through
/// `&TrialWorld` (observing changes nothing), hence the cells.
#[derive(Debug, Default)]
pub struct Recorder {
    pub recording: Recording,
    /// the last look into a bin, while the trial records
    last_look: RefCell<Option<Look>>,
    /// looks taken so far: the key of a recorded image's noise
    looks: Cell<u32>,
}

/// A recorder's last look at some moment (`Recorder::mark`).
pub(super) struct Mark(Option<Option<Look>>);

/// A look into a bin, as recorded.
#[derive(Clone, Debug, PartialEq)]
struct Look {
    bin: Bin,
    seen: Vec<ObjectPose>,
    truth: Vec<ObjectPose>,
    depth: Option<RecordedDepth>,
}

impl Recorder {
    pub fn new(recording: Recording) -> Recorder {
        Recorder { recording, ..Recorder::default() }
    }

    /// Keeps the look that produced `observation` for the round's record, when the trial
    /// records one. `image` is the one the strategy perceived, if it observed through the
    /// camera; otherwise, with `[record] depth`, `camera` takes one for the record alone, its
    /// noise drawn from a stream of the trial's seed and the look's number.
    pub(super) fn keep_look(world: &TrialWorld, bin: Bin, observation: &Observation, camera: &DepthCamera, image: Option<&DepthImage>) {
        let recorder = &world.recorder;
        let number = recorder.looks.get();
        recorder.looks.set(number + 1);
        let recording = recorder.recording;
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
        *recorder.last_look.borrow_mut() = Some(Look { bin, seen, truth, depth });
    }

    /// The last look as it is now, to put back (`restore`) when a later look is not the one
    /// a grasp is planned from (a re-plan after pushes that found nothing).
    pub(super) fn mark(&self) -> Mark {
        Mark(self.recording.any().then(|| self.last_look.borrow().clone()))
    }

    pub(super) fn restore(&self, mark: Mark) {
        if let Some(look) = mark.0 {
            *self.last_look.borrow_mut() = look;
        }
    }

    /// The round's record after the hold: its last look and what the hand feels now. `None`
    /// when the trial records nothing.
    pub(super) fn round_observation(world: &TrialWorld) -> Option<Box<RoundObservation>> {
        let recording = world.recorder.recording;
        if !recording.any() {
            return None;
        }
        let look = world.recorder.last_look.borrow_mut().take().unwrap_or(Look { bin: Bin::Source, seen: Vec::new(), truth: Vec::new(), depth: None });
        let mut record = RoundObservation { seen: look.seen, truth: look.truth, depth: look.depth, ..RoundObservation::empty(look.bin) };
        if recording.hand {
            let (model, state, hand) = (world.model(), &world.state, &world.shared.hand);
            for reading in hand.joint_readings(state) {
                record.joint_position.push(reading.position);
                record.joint_effort.push(reading.effort);
            }
            record.tactile = (0..hand.links.len()).map(|k| hand.link_force(model, state, k)).chain([hand.palm_force(model, state)]).collect();
        }
        Some(Box::new(record))
    }
}
