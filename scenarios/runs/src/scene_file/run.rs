//! Simulating one scene and recording it: `trajectory` samples of every body and one `frames`
//! row per step. Recording happens between steps; the step itself never sees the output.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use std::sync::Arc;

use engine::{Model, State, Status, Workspace};

use super::error::SceneError;
use super::scene::Scene;
use crate::output::{self, FrameRow, JointRow, TableWriter, TrajectoryRow};
use scenarios::hands::HandController;

/// trajectory samples are taken every this many steps unless told otherwise (50 Hz at 2 ms)
pub const DEFAULT_EVERY: u32 = 10;

/// What to run and where to write it.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// simulated time [s], rounded to whole steps
    pub seconds: f64,
    /// output directory; created if missing
    pub out: PathBuf,
    /// sample the trajectory every this many steps (and at step 0 and the last step)
    pub every: u32,
    /// write into a non-empty output directory
    pub force: bool,
}

impl RunOptions {
    pub fn new(seconds: f64, out: impl Into<PathBuf>) -> Self {
        RunOptions { seconds, out: out.into(), every: DEFAULT_EVERY, force: false }
    }
}

/// How a run went.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// steps taken (fewer than planned if the world diverged)
    pub steps: u64,
    /// steps asked for
    pub planned_steps: u64,
    /// simulated time at the end [s]
    pub time: f64,
    pub status: Status,
    /// deepest overlap over the whole run [m]
    pub max_penetration: f32,
    pub trajectory_rows: u64,
    pub frame_rows: u64,
    /// rows of `joints.parquet` (0, and no file, when the scene has no joints)
    pub joint_rows: u64,
    /// wall time spent stepping
    pub step_wall: Duration,
    /// wall time of the whole run, output included
    pub wall: Duration,
}

impl RunSummary {
    /// false when the world diverged (the command then exits with code 3)
    pub fn is_ok(&self) -> bool {
        self.status.is_running()
    }
}

impl std::fmt::Display for RunSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let rate = self.steps as f64 / self.step_wall.as_secs_f64().max(1e-9);
        write!(
            f,
            "{} steps, t = {:.4} s, status {}, max penetration {:.3e} m, wall {:.3} s ({:.0} steps/s)",
            self.steps,
            self.time,
            self.status,
            self.max_penetration,
            self.wall.as_secs_f64(),
            rate
        )
    }
}

/// Steps `seconds / dt` rounded, at least one.
fn planned_steps(model: &Model, options: &RunOptions) -> Result<u64, SceneError> {
    if !(options.seconds.is_finite() && options.seconds > 0.0) {
        return Err(SceneError::input(format!("--seconds: must be a positive number of seconds, got {}", options.seconds)));
    }
    if options.every == 0 {
        return Err(SceneError::input("--every: must be at least 1"));
    }
    let dt = model.settings().dt as f64;
    let steps = (options.seconds / dt).round();
    if steps < 1.0 {
        return Err(SceneError::input(format!("--seconds: {} s is less than one step of {dt} s", options.seconds)));
    }
    Ok(steps as u64)
}

/// Simulates `scene` for `options.seconds` and writes `trajectory.parquet`,
/// `frames.parquet` and, when the scene has joints, `joints.parquet` into `options.out`. The
/// scene is built and the options checked before anything is created. Each hand's commands
/// are given at the step that starts at their `at`, and its controller sets the motors and
/// drives the palm before every step. A world that diverges stops there; its tables are still
/// written and the summary's status says what happened.
pub fn run_scene(scene: &Scene, options: &RunOptions) -> Result<RunSummary, SceneError> {
    let start = Instant::now();
    let (model, hands) = scene.build_with_hands()?;
    let mut state = State::new(&model);
    let mut controllers: Vec<HandController> = hands.into_iter().map(|h| HandController::new(Arc::new(h))).collect();
    let mut scripts: Vec<_> = scene.hands.iter().map(|h| h.script.clone()).collect();
    let steps = planned_steps(&model, options)?;
    let every = options.every as u64;

    // output: checked and opened only once the scene is known to be good
    output::prepare_dir(&options.out, options.force)?;
    let metadata = vec![
        ("mogbench.version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        ("mogbench.scene.source".to_string(), scene.source.clone()),
        ("mogbench.scene.toml".to_string(), scene.text.clone()),
        ("mogbench.seconds".to_string(), options.seconds.to_string()),
        ("mogbench.dt".to_string(), model.settings().dt.to_string()),
        ("mogbench.steps".to_string(), steps.to_string()),
        ("mogbench.every".to_string(), options.every.to_string()),
    ];
    let mut trajectory = TableWriter::<TrajectoryRow>::create(&options.out, &metadata)?;
    let mut frames = TableWriter::<FrameRow>::create(&options.out, &metadata)?;
    let mut joints = if model.joints().is_empty() { None } else { Some(TableWriter::<JointRow>::create(&options.out, &metadata)?) };

    // simulate: sample step 0, every `every` steps and the last step
    let mut ws = Workspace::new();
    let mut step_wall = Duration::ZERO;
    let mut max_penetration = 0.0f32;
    sample(&model, &state, &mut trajectory, joints.as_mut())?;
    while state.step < steps && state.status.is_running() {
        let t0 = Instant::now();
        for (controller, script) in controllers.iter_mut().zip(&mut scripts) {
            script.apply_due(controller, state.time).map_err(|e| SceneError::input(format!("{}: {e}", scene.source)))?;
            controller.before_step(&model, &mut state);
        }
        engine::step(&model, &mut state, &mut ws);
        step_wall += t0.elapsed();

        let penetration = state.max_penetration();
        max_penetration = max_penetration.max(penetration);
        frames.push(&FrameRow {
            time: state.time,
            contacts: state.contact_count() as u32,
            max_penetration: penetration,
            kinetic_energy: state.kinetic_energy(&model),
        })?;
        let last = state.step == steps || !state.status.is_running();
        if state.step % every == 0 || last {
            sample(&model, &state, &mut trajectory, joints.as_mut())?;
        }
    }

    // the outcome goes into both files, then they move into place
    for (key, value) in [("mogbench.steps_taken", state.step.to_string()), ("mogbench.status", state.status.to_string())] {
        trajectory.add_metadata(key, value.clone());
        frames.add_metadata(key, value.clone());
        if let Some(j) = joints.as_mut() {
            j.add_metadata(key, value);
        }
    }
    let (trajectory_rows, frame_rows, joint_rows) = (trajectory.rows(), frames.rows(), joints.as_ref().map_or(0, |j| j.rows()));
    trajectory.finish()?;
    frames.finish()?;
    if let Some(j) = joints {
        j.finish()?;
    }

    Ok(RunSummary {
        steps: state.step,
        planned_steps: steps,
        time: state.time,
        status: state.status.clone(),
        max_penetration,
        trajectory_rows,
        frame_rows,
        joint_rows,
        step_wall,
        wall: start.elapsed(),
    })
}

/// Reads, checks and runs a scene file.
pub fn run_scene_file(path: &std::path::Path, options: &RunOptions) -> Result<RunSummary, SceneError> {
    let scene = Scene::from_file(path)?;
    run_scene(&scene, options)
}

/// One trajectory row per body, and one joints row per joint.
fn sample<'m>(
    model: &'m Model,
    state: &State,
    out: &mut TableWriter<TrajectoryRow<'m>>,
    joints: Option<&mut TableWriter<JointRow<'m>>>,
) -> Result<(), SceneError> {
    if let Some(joints) = joints {
        for (i, j) in model.joints().iter().enumerate() {
            joints.push(&JointRow {
                time: state.time,
                joint: &j.name,
                position: state.joint_position[i],
                velocity: state.joint_velocity[i],
                effort: state.joint_motor_effort[i] + state.joint_spring_effort[i],
            })?;
        }
    }
    for i in 0..model.body_count() {
        let p = state.body_position(model, i as u32);
        let q = state.body_rotation[i];
        let v = state.body_velocity[i];
        let w = state.body_angular_velocity[i];
        out.push(&TrajectoryRow {
            time: state.time,
            body: &model.body_name()[i],
            x: p.x,
            y: p.y,
            z: p.z,
            qx: q.x,
            qy: q.y,
            qz: q.z,
            qw: q.w,
            vx: v.x,
            vy: v.y,
            vz: v.z,
            wx: w.x,
            wy: w.y,
            wz: w.z,
        })?;
    }
    Ok(())
}
