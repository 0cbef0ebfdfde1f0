//! Shared by the sweep tests: a deterministic fake trial runner (a test double: its record comes
//! from the spec's seed through the project's RNG, nothing is simulated) and a reader that turns
//! a results table into sorted, comparable rows.

#![allow(dead_code)]

pub mod fake;

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use arrow_array::{Array, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array};
use arrow_schema::DataType;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use runs::sweep::{check_sweep, SkippedCell, Sweep, SweepError, TrialRunner};
use scenarios::protocols::Counting;
use scenarios::recording::{ObjectPose, RecordedDepth, RoundObservation};
use scenarios::rng::Rng;
use scenarios::strategies::ObservationKind;
use scenarios::trial::{Protocol, RoundFailure, RoundRecord, Scenario, TrialRecord, TrialSpec, TrialStatus};

/// A small sweep: 2 hands x 2 objects x 2 scenarios x (OPO 1, 2, APT 1, 3, PTA) x 3 trials,
/// with a friction override of two values and softhand2 absent (nothing skipped).
pub const SMALL: &str = r#"
name = "small"
seed = 11
trials = 3
hands = ["robotiq_2f85", "barrett_bh8"]
objects = ["cube_m_s", "sphere_m_s"]
scenarios = ["pile", "surface"]
[[protocol]]
kind = "opo"
targets = [2]
[[protocol]]
kind = "apt"
targets = [3]
[[protocol]]
kind = "pta"
[overrides]
friction = [0.3, 0.8]
n_objects = 6
"#;

pub fn small() -> Sweep {
    Sweep::from_toml("small.toml", SMALL).unwrap()
}

/// A fresh, absent directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mogbench-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The test double: rounds and counts from the seed; `panic_after` trials it panics (a crash).
pub struct SeedRunner {
    pub panic_after: Option<u64>,
    pub runs: AtomicU64,
}

impl SeedRunner {
    pub fn new() -> Self {
        SeedRunner { panic_after: None, runs: AtomicU64::new(0) }
    }
    pub fn crashing_after(n: u64) -> Self {
        SeedRunner { panic_after: Some(n), runs: AtomicU64::new(0) }
    }
}

impl TrialRunner for SeedRunner {
    /// scratch reused across trials; the record never depends on it
    type Worker = Vec<RoundRecord>;

    fn worker(&self) -> Vec<RoundRecord> {
        Vec::new()
    }

    fn run(&self, spec: &TrialSpec, scratch: &mut Vec<RoundRecord>) -> TrialRecord {
        let n = self.runs.fetch_add(1, Ordering::SeqCst);
        if self.panic_after.is_some_and(|limit| n >= limit) {
            panic!("simulated crash");
        }
        let mut rng = Rng::new(spec.seed);
        scratch.clear();
        let rounds = match spec.cell.protocol {
            Protocol::Opo => 1,
            _ => 1 + rng.below(4) as u32,
        };
        for round in 0..rounds {
            let t = [rng.range_f64(1.0, 2.0), rng.range_f64(0.5, 1.0), rng.range_f64(0.5, 1.0)];
            scratch.push(RoundRecord {
                round,
                p: spec.cell.target.max(1),
                q: rng.below(4) as u32,
                t_approach: t[0],
                t_grasp: t[1],
                t_lift: t[2],
                t_opo: t[0] + t[1] + t[2],
                t_transfer: if spec.cell.protocol == Protocol::Opo { 0.0 } else { 2.5 },
                x: rng.f64(),
                y: rng.f64(),
                z: rng.f64(),
                yaw: rng.f64(),
                aperture: rng.f64(),
                grip_force: 20.0,
                feasible: rng.f64() < 0.8,
                pushes: 0,
                returning: false,
                failure: RoundFailure::None,
                delivered: 0,
                held: Vec::new(),
                grasp_depth: 0.05,
                approach_force: 0.0,
                descents: 1,
                plan_x: 0.0,
                plan_y: 0.0,
                plan_yaw: 0.0,
                plan_aperture: 0.0,
                observation: spec.record.any().then(|| Box::new(seed_observation(&mut Rng::derived(spec.seed, &[round as u64])))),
            });
        }
        let q = scratch.iter().map(|r| r.q).sum::<u32>();
        let sum = |f: fn(&RoundRecord) -> f64| scratch.iter().map(f).sum::<f64>();
        TrialRecord {
            spec: spec.clone(),
            strategy: "seed_test",
            counting: Counting::Supported,
            observation: ObservationKind::Depth,
            n_objects: 6,
            q,
            success: q == spec.cell.target,
            rounds,
            t_approach: sum(|r| r.t_approach),
            t_grasp: sum(|r| r.t_grasp),
            t_lift: sum(|r| r.t_lift),
            t_opo: sum(|r| r.t_opo),
            t_transfer: sum(|r| r.t_transfer),
            t_total: sum(|r| r.t_opo + r.t_transfer),
            returned: 0,
            lost: rng.below(2) as u32,
            feasible: scratch[0].feasible,
            status: if rng.f64() < 0.1 { TrialStatus::RoundLimit } else { TrialStatus::Ok },
            message: String::new(),
            sim_steps: rng.next_u64() % 100_000,
            // differs run to run, as real wall time does
            wall_seconds: n as f64 * 1e-3,
            round_records: scratch.clone(),
        }
    }

    /// The sweep's checks; this double cannot do SoftHand-2 on a pile.
    fn validate(&self, sweep: &Sweep) -> Result<Vec<SkippedCell>, SweepError> {
        check_sweep(sweep)?;
        let soft_piles = sweep.cells().into_iter().filter(|c| c.variant == 0 && c.key.hand == "softhand2" && c.key.scenario == Scenario::Pile);
        Ok(soft_piles.map(|c| SkippedCell { cell: c.key, reason: "the test double keeps softhand2 to surfaces".into(), variant: None }).collect())
    }

    fn name(&self) -> &str {
        "seed_test"
    }
}

/// A made-up round observation: six objects, three seen, a 4 x 3 image, a two-joint hand.
fn seed_observation(rng: &mut Rng) -> RoundObservation {
    let pose = |id: u32, rng: &mut Rng| ObjectPose { id, position: engine::Vec3::new(rng.f32(), rng.f32(), rng.f32()), rotation: engine::Quat::IDENTITY };
    let truth: Vec<ObjectPose> = (0..6).map(|id| pose(id, rng)).collect();
    RoundObservation {
        seen: truth[..3].to_vec(),
        truth,
        depth: Some(RecordedDepth { width: 4, height: 3, depth: (0..12).map(|_| rng.below(7000) as u16).collect() }),
        joint_position: vec![rng.f32(), rng.f32()],
        joint_effort: vec![rng.f32(), rng.f32()],
        tactile: vec![rng.f32(), rng.f32(), rng.f32()],
    }
}

/// A float as `Rows` holds it: its bits in hex, so that equal tables compare equal to the bit.
pub fn float_cell(x: f64) -> String {
    format!("{:016x}", x.to_bits())
}

/// The float a `Rows` cell holds (`float_cell`'s inverse).
pub fn cell_float(cell: &str) -> f64 {
    f64::from_bits(u64::from_str_radix(cell, 16).unwrap_or_else(|_| panic!("not a float cell: {cell}")))
}

/// A table read back: its columns (name, type) and its rows as text (floats by their bits), sorted.
#[derive(Debug, PartialEq)]
pub struct Rows {
    pub columns: Vec<(String, DataType)>,
    pub rows: Vec<Vec<String>>,
    pub files: usize,
}

impl Rows {
    /// the values of one column, in row order
    pub fn column(&self, name: &str) -> Vec<&str> {
        let i = self.columns.iter().position(|(n, _)| n == name).unwrap_or_else(|| panic!("no column {name}"));
        self.rows.iter().map(|r| r[i].as_str()).collect()
    }

    /// the values of one float column, in row order
    pub fn floats(&self, name: &str) -> Vec<f64> {
        self.column(name).into_iter().map(cell_float).collect()
    }
}

/// Asserts two tables are equal, saying where they differ (not printing them whole).
#[track_caller]
pub fn assert_same(a: &Rows, b: &Rows, what: &str) {
    assert_eq!(a.columns, b.columns, "{what}: columns differ");
    assert_eq!(a.rows.len(), b.rows.len(), "{what}: {} rows against {}", a.rows.len(), b.rows.len());
    if let Some((i, (x, y))) = a.rows.iter().zip(&b.rows).enumerate().find(|(_, (x, y))| x != y) {
        panic!("{what}: row {i} differs:\n{x:?}\n{y:?}");
    }
}

/// Every finished part of `DIR/<table>/shard=*/`, `wall_seconds` left out, rows sorted.
pub fn read_table(dir: &Path, table: &str) -> Rows {
    let mut files = Vec::new();
    let root = dir.join(table);
    for shard in std::fs::read_dir(&root).unwrap_or_else(|e| panic!("{}: {e}", root.display())) {
        let shard = shard.unwrap().path();
        for f in std::fs::read_dir(&shard).unwrap() {
            let f = f.unwrap().path();
            if f.extension().is_some_and(|e| e == "parquet") {
                files.push(f);
            }
        }
    }
    files.sort();
    read_files(&files)
}

pub fn read_files(files: &[PathBuf]) -> Rows {
    let mut columns = Vec::new();
    let mut rows = Vec::new();
    for f in files {
        let reader = ParquetRecordBatchReaderBuilder::try_new(File::open(f).unwrap()).unwrap().build().unwrap();
        for batch in reader {
            let batch = batch.unwrap();
            columns = batch.schema().fields().iter().filter(|f| f.name() != "wall_seconds").map(|f| (f.name().clone(), f.data_type().clone())).collect();
            rows.extend(batch_rows(&batch));
        }
    }
    rows.sort();
    Rows { columns, rows, files: files.len() }
}

fn batch_rows(batch: &RecordBatch) -> Vec<Vec<String>> {
    let schema = batch.schema();
    let mut out = vec![Vec::new(); batch.num_rows()];
    for (field, column) in schema.fields().iter().zip(batch.columns()) {
        if field.name() == "wall_seconds" {
            continue;
        }
        let any = column.as_any();
        for (i, row) in out.iter_mut().enumerate() {
            let cell = if let Some(a) = any.downcast_ref::<UInt64Array>() {
                format!("{:020}", a.value(i))
            } else if let Some(a) = any.downcast_ref::<UInt32Array>() {
                a.value(i).to_string()
            } else if let Some(a) = any.downcast_ref::<Float64Array>() {
                float_cell(a.value(i))
            } else if let Some(a) = any.downcast_ref::<BooleanArray>() {
                a.value(i).to_string()
            } else if let Some(a) = any.downcast_ref::<StringArray>() {
                a.value(i).to_string()
            } else if let Some(a) = any.downcast_ref::<arrow_array::ListArray>() {
                let items = a.value(i);
                match items.as_any().downcast_ref::<UInt32Array>() {
                    Some(ids) => format!("{:?}", ids.values().to_vec()),
                    // lists of poses, images, readings: their values as Arrow prints them
                    None => format!("{items:?}"),
                }
            } else {
                panic!("unexpected column type {:?}", field.data_type())
            };
            row.push(cell);
        }
    }
    out
}
