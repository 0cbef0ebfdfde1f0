//! What a round keeps for its dataset record (`TrialSpec::record`): the last look into a bin
//! before the grasp (what the strategy was given, the true poses at that moment, the camera's
//! image) and, after the hold, what the hand feels. Nothing here draws from the trial's
//! random stream, so a trial does the same with recording on or off.

use std::cell::{Cell, RefCell};

use super::world::TrialWorld;
use crate::camera::{DepthCamera, DepthImage};
use crate::recording::{ObjectPose, RecordedDepth, Recording, RoundObservation};
use crate::rng::{name_key, Rng};
use crate::strategies::Observation;

/// A trial's recorder: what it records and the last look it keeps. Looks are taken through
/// `&TrialWorld` (observing changes nothing), hence the cells.
#[derive(Debug, Default)]
pub struct Recorder {
    pub recording: Recording,
    /// the last look into a bin while the trial records: a round's record without the hand's
    /// readings, which come after the hold
    last_look: RefCell<Option<RoundObservation>>,
    /// looks taken so far: the key of a recorded image's noise
    looks: Cell<u32>,
}

/// A recorder's last look at some moment (`Recorder::mark`).
pub(super) struct Mark(Option<Option<RoundObservation>>);

impl Recorder {
    pub fn new(recording: Recording) -> Recorder {
        Recorder { recording, ..Recorder::default() }
    }

    /// Keeps the look that produced `observation` for the round's record, when the trial
    /// records one. `image` is the one the strategy perceived, if it observed through the
    /// camera; otherwise, with `[record] depth`, `camera` takes one for the record alone, its
    /// noise drawn from a stream of the trial's seed and the look's number.
    pub(super) fn keep_look(world: &TrialWorld, observation: &Observation, camera: &DepthCamera, image: Option<&DepthImage>) {
        let recorder = &world.recorder;
        let number = recorder.looks.get();
        recorder.looks.set(number + 1);
        let recording = recorder.recording;
        if !recording.any() {
            return;
        }
        let (model, state) = (world.model(), &world.state);
        let mut look = RoundObservation::default();
        if recording.observations {
            look.seen = observation.objects.iter().map(|o| ObjectPose { id: o.id, position: o.position, rotation: o.rotation }).collect();
            look.truth = world
                .objects()
                .iter()
                .enumerate()
                .map(|(id, &b)| ObjectPose { id: id as u32, position: state.body_position(model, b), rotation: state.body_rotation[b as usize] })
                .collect();
        }
        look.depth = recording.depth.then(|| match image {
            Some(image) => RecordedDepth::of(image),
            None => {
                let scene = world.shared.scene.range();
                let mut rng = Rng::derived(world.seed, &[name_key("record_depth"), number as u64]);
                RecordedDepth::of(&camera.render_filtered(model, state, |b| scene.contains(&b), &mut rng))
            }
        });
        *recorder.last_look.borrow_mut() = Some(look);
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
        let mut record = world.recorder.last_look.borrow_mut().take().unwrap_or_default();
        if recording.hand {
            let (model, state, hand) = (world.model(), &world.state, &world.shared.hand);
            (record.joint_position, record.joint_effort) = hand.joint_readings(state).into_iter().map(|r| (r.position, r.effort)).unzip();
            record.tactile = hand.tactile(model, state);
        }
        Some(Box::new(record))
    }
}
