//! Datasets (`[record]` and `explore`), with real physics on the default scenes (30-object
//! piles, 12-object surfaces), every hand, OPO and APT, pose and depth observations:
//! - recording changes no other table: `trials`, `rounds` and `summary` are the same with
//!   and without `[record]`;
//! - every round of a recorded sweep has exactly one `observations` row, whose `truth` holds
//!   every object of the scene, `held` among them, whose image is the camera's, and whose
//!   hand readings follow the joint and tactile names of the file's metadata;
//! - exploration perturbs the executed grasp and records the plan beside it: an explored
//!   OPO round's plan is the unexplored round's grasp, to the bit.

mod sweep_support;

use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::path::Path;

use arrow_array::{Array, Float32Array, ListArray, StringArray, StructArray, UInt16Array, UInt32Array, UInt64Array};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use runs::sweep::{NoProgress, RunOptions, Sweep};
use runs::ProtocolRunner;
use sweep_support::{assert_same, read_files, read_table, scratch};

const SWEEP: &str = r#"
name = "recorded"
seed = 5
trials = 1
calibrate = false
hands = ["robotiq_2f85", "barrett_bh8", "softhand2"]
objects = ["cube_m_s"]
scenarios = ["pile", "surface"]
[[protocol]]
kind = "opo"
targets = [2]
[[protocol]]
kind = "apt"
targets = [3]
[overrides]
observation = ["poses", "depth"]
explore = [false, true]
"#;

const RECORD: &str = "[record]\nobservations = true\ndepth = true\nhand = true\n";

fn run(text: &str, out: &Path) {
    let sweep = Sweep::from_toml("recorded.toml", text).unwrap();
    let options = RunOptions { threads: Some(2), part_trials: 7, ..RunOptions::new(out) };
    runs::run_sweep(&sweep, &ProtocolRunner::new(), &options, &mut NoProgress).expect("the sweep runs");
}

/// One observations row as the test reads it.
struct Observed {
    bin: String,
    seen: Vec<(u32, [f32; 3])>,
    truth: Vec<(u32, [f32; 3])>,
    depth: Vec<u16>,
    width: u32,
    height: u32,
    joints: usize,
    efforts: usize,
    tactile: usize,
}

fn poses(list: &ListArray, i: usize) -> Vec<(u32, [f32; 3])> {
    let items = list.value(i);
    let s = items.as_any().downcast_ref::<StructArray>().unwrap();
    let id = s.column_by_name("id").unwrap().as_any().downcast_ref::<UInt32Array>().unwrap().clone();
    let f = |name: &str| s.column_by_name(name).unwrap().as_any().downcast_ref::<Float32Array>().unwrap().clone();
    let (x, y, z) = (f("x"), f("y"), f("z"));
    (0..s.len()).map(|k| (id.value(k), [x.value(k), y.value(k), z.value(k)])).collect()
}

/// Every observations row by (trial_id, round), and the parts' `mogbench.hands` metadata.
fn read_observations(dir: &Path) -> (BTreeMap<(u64, u32), Observed>, String) {
    let mut rows = BTreeMap::new();
    let mut hands = String::new();
    for part in std::fs::read_dir(dir.join("observations/shard=0")).unwrap() {
        let path = part.unwrap().path();
        let builder = ParquetRecordBatchReaderBuilder::try_new(File::open(&path).unwrap()).unwrap();
        let kv = builder.metadata().file_metadata().key_value_metadata().unwrap();
        hands = kv.iter().find(|e| e.key == "mogbench.hands").and_then(|e| e.value.clone()).expect("mogbench.hands metadata");
        for batch in builder.build().unwrap() {
            let b = batch.unwrap();
            let col = |name: &str| b.column_by_name(name).unwrap().clone();
            let ids = col("trial_id").as_any().downcast_ref::<UInt64Array>().unwrap().clone();
            let rounds = col("round").as_any().downcast_ref::<UInt32Array>().unwrap().clone();
            let bins = col("bin").as_any().downcast_ref::<StringArray>().unwrap().clone();
            let list = |name: &str| col(name).as_any().downcast_ref::<ListArray>().unwrap().clone();
            let (seen, truth, depth) = (list("seen"), list("truth"), list("depth"));
            let (joints, efforts, tactile) = (list("joint_position"), list("joint_effort"), list("tactile"));
            let width = col("depth_width").as_any().downcast_ref::<UInt32Array>().unwrap().clone();
            let height = col("depth_height").as_any().downcast_ref::<UInt32Array>().unwrap().clone();
            for i in 0..b.num_rows() {
                let image = depth.value(i).as_any().downcast_ref::<UInt16Array>().unwrap().values().to_vec();
                let row = Observed {
                    bin: bins.value(i).to_string(),
                    seen: poses(&seen, i),
                    truth: poses(&truth, i),
                    depth: image,
                    width: width.value(i),
                    height: height.value(i),
                    joints: joints.value(i).len(),
                    efforts: efforts.value(i).len(),
                    tactile: tactile.value(i).len(),
                };
                assert!(rows.insert((ids.value(i), rounds.value(i)), row).is_none(), "two rows for one round");
            }
        }
    }
    (rows, hands)
}

/// How many names the `mogbench.hands` JSON lists for `hand` under `key`.
fn names_in(hands: &str, hand: &str, key: &str) -> usize {
    let entry = &hands[hands.find(&format!("\"{hand}\"")).unwrap()..];
    let list = &entry[entry.find(&format!("\"{key}\": [")).unwrap()..];
    list[..list.find(']').unwrap()].matches('"').count() / 2 - 1
}

#[test]
fn recording_changes_no_other_table_and_gives_every_round_one_observation() {
    let (plain, recorded) = (scratch("rec-plain"), scratch("rec-recorded"));
    run(SWEEP, &plain);
    run(&format!("{SWEEP}{RECORD}"), &recorded);

    for table in ["trials", "rounds"] {
        assert_same(&read_table(&plain, table), &read_table(&recorded, table), &format!("{table} with and without [record]"));
    }
    let summary = |dir: &Path| read_files(&[dir.join("summary.parquet")]);
    assert_same(&summary(&plain), &summary(&recorded), "summary with and without [record]");
    assert!(!plain.join("observations").exists(), "a sweep that records nothing writes no observations table");

    let trials = read_table(&recorded, "trials");
    let rounds = read_table(&recorded, "rounds");
    let (observed, hands) = read_observations(&recorded);
    let key = |id: &str, round: &str| (id.parse::<u64>().unwrap(), round.parse::<u32>().unwrap());
    let round_keys: BTreeSet<(u64, u32)> = rounds.column("trial_id").into_iter().zip(rounds.column("round")).map(|(i, r)| key(i, r)).collect();
    assert_eq!(round_keys.len(), rounds.rows.len());
    assert_eq!(observed.keys().copied().collect::<BTreeSet<_>>(), round_keys, "exactly one observation row per round");
    assert!(observed.len() >= 30, "{} rounds", observed.len());

    let by_trial = |column: &str| -> BTreeMap<u64, String> {
        trials.column("trial_id").into_iter().zip(trials.column(column)).map(|(i, v)| (i.parse().unwrap(), v.to_string())).collect()
    };
    let (n_objects, hand_of, observation_of) = (by_trial("n_objects"), by_trial("hand"), by_trial("observation"));
    let columns = ["trial_id", "round", "q", "held", "returning"].map(|c| rounds.column(c));
    let (mut depth_seen, mut poses_seen) = (0, 0);
    for i in 0..rounds.rows.len() {
        let k = key(columns[0][i], columns[1][i]);
        let o = &observed[&k];
        let n: u32 = n_objects[&k.0].parse().unwrap();
        // truth: every object of the scene, by scene index; held among them, q of them
        assert_eq!(o.truth.iter().map(|t| t.0).collect::<Vec<_>>(), (0..n).collect::<Vec<_>>(), "{k:?}");
        let held: Vec<u32> = columns[3][i].trim_matches(['[', ']']).split(", ").filter(|s| !s.is_empty()).map(|s| s.parse().unwrap()).collect();
        assert_eq!(held.len(), columns[2][i].parse::<usize>().unwrap(), "{k:?}");
        assert!(held.iter().all(|h| *h < n), "{k:?}: held {held:?}");
        assert_eq!(o.bin, if columns[4][i] == "true" { "target" } else { "source" }, "{k:?}");

        // the seen poses: the estimator's are within its noise (2 mm, 5 sigma) of the truth
        // of the same id; the camera's segments are somewhere in the bin
        assert!(!o.seen.is_empty(), "{k:?}: nothing seen");
        if observation_of[&k.0] == "poses" {
            poses_seen += 1;
            for (id, p) in &o.seen {
                let t = o.truth[*id as usize].1;
                let off = ((p[0] - t[0]).powi(2) + (p[1] - t[1]).powi(2) + (p[2] - t[2]).powi(2)).sqrt();
                assert!(off < 0.017, "{k:?}: object {id} seen {off} m from where it is");
            }
        } else {
            depth_seen += 1;
            assert!(o.seen.iter().all(|(_, p)| p[0].abs() < 0.2 && p[2] > 0.0 && p[2] < 0.2), "{k:?}: {:?}", o.seen);
        }

        // the image: 160 x 120, the floor 0.6 m below the camera (6000 in 0.1 mm, 1 mm of
        // noise) where no object stands, nothing nearer than the rim above the floor
        assert_eq!((o.width, o.height, o.depth.len()), (160, 120, 160 * 120), "{k:?}");
        let floor = o.depth.iter().filter(|&&d| (5950..=6050).contains(&d)).count();
        assert!(floor > o.depth.len() / 4, "{k:?}: {floor} floor pixels");
        assert!(o.depth.iter().all(|&d| d == 0 || (4900..6100).contains(&d)), "{k:?}: a depth outside the bin");

        // the hand: one reading per named joint, one force per named link and the palm
        let hand = &hand_of[&k.0];
        assert_eq!((o.joints, o.efforts), (names_in(&hands, hand, "joints"), names_in(&hands, hand, "joints")), "{k:?} {hand}");
        assert_eq!(o.tactile, names_in(&hands, hand, "tactile"), "{k:?} {hand}");
    }
    assert!(depth_seen > 0 && poses_seen > 0);

    // exploration: the explored OPO round's plan is the plain round's grasp (where both came
    // down once), and its grasp differs; without exploration the two are the same. Variants: (poses, false), (poses,
    // true), (depth, false), (depth, true); trial ids are cell * 1e6, cells sorted by key then
    // variant, so an explored cell follows its plain twin.
    let ids = rounds.column("trial_id");
    let field = |name: &str, i: usize| rounds.column(name)[i].to_string();
    let row_of: BTreeMap<u64, usize> = ids.iter().enumerate().filter(|(i, _)| columns[1][*i] == "0").map(|(i, id)| (id.parse().unwrap(), i)).collect();
    let settings = by_trial("settings");
    let protocol = by_trial("protocol");
    // every yaw the rounds table records lies in [-pi, pi), the Barrett's turned grasps too
    // (pi as f32 is 9e-8 past pi as f64)
    let pi = std::f32::consts::PI as f64;
    for name in ["yaw", "plan_yaw"] {
        for yaw in rounds.floats(name) {
            assert!((-pi..pi).contains(&yaw), "{name} {yaw} outside [-pi, pi)");
        }
    }
    // the Robotiq, the same hand turned half round, comes down with its closing axis turned a
    // quarter turn at most from where its wrist stood, whichever way the planner laid it: yaw
    // 0 at home before a trial's first round, the last round's yaw after it (the transfer
    // keeps the wrist's yaw)
    let (yaws, descents) = (rounds.floats("yaw"), rounds.column("descents"));
    let round_of: BTreeMap<(u64, u32), usize> = (0..rounds.rows.len()).map(|i| ((columns[0][i].parse().unwrap(), columns[1][i].parse().unwrap()), i)).collect();
    let mut from_home = 0;
    let mut from_last = 0;
    for (&(id, round), &i) in &round_of {
        if hand_of[&id] == "robotiq_2f85" && settings[&id].contains("explore=false") && descents[i] == "1" {
            let stood = if round == 0 { 0.0 } else { yaws[round_of[&(id, round - 1)]] };
            let turn = scenarios::strategies::wrapped_yaw((yaws[i] - stood) as f32).abs() as f64;
            assert!(turn <= std::f64::consts::FRAC_PI_2 + 1e-5, "trial {id} round {round}: the Robotiq turned {turn} rad from {stood}");
            if round == 0 {
                from_home += 1;
            } else {
                from_last += 1;
            }
        }
    }
    assert!(from_last >= 5, "{from_last} later Robotiq rounds came down once");
    assert!(from_home >= 5, "{from_home} first Robotiq rounds came down once");
    let mut explored = 0;
    for (&id, &i) in &row_of {
        if protocol[&id] != "opo" {
            continue;
        }
        let pairs = [("x", "plan_x"), ("y", "plan_y"), ("yaw", "plan_yaw"), ("aperture", "plan_aperture")];
        if settings[&id].contains("explore=false") {
            assert!(pairs.iter().all(|(a, b)| field(a, i) == field(b, i)), "trial {id}: unexplored plan differs from the grasp");
            let twin = id + 1_000_000;
            assert!(settings[&twin].contains("explore=true"), "{}", settings[&twin]);
            let j = row_of[&twin];
            // a round that came down again planned again, from another look
            if field("descents", i) != "1" || field("descents", j) != "1" {
                continue;
            }
            for (a, b) in pairs {
                assert_eq!(field(a, i), field(b, j), "trial {twin}: its {b} is not the unexplored trial's {a}");
            }
            assert_ne!(field("x", j), field("plan_x", j), "trial {twin}: explored but not moved");
            explored += 1;
        }
    }
    // of 10 pairs; the rest came down again in one of the two (6 of 10 when written)
    assert!(explored >= 5, "{explored} explored OPO pairs that came down once");
}
