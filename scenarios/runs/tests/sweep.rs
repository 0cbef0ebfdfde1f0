//! The sweep machinery with a deterministic fake runner (`sweep_support::SeedRunner`): results
//! independent of threads and sharding, resume after a crash, the output-directory rules, the
//! summary. The CLI-level tests (a real SIGKILL, bad input) are in `cli_run.rs`.

mod sweep_support;

use std::path::Path;

use runs::run_sweep;
use runs::sweep::{self, dataset, NoProgress, Plan, RunOptions, Shard, SweepErrorKind};
use sweep_support::{assert_same, float_cell, read_table, scratch, small, Rows, SeedRunner};

fn options(out: &Path, threads: usize) -> RunOptions {
    RunOptions { threads: Some(threads), part_trials: 7, ..RunOptions::new(out) }
}

fn run(out: &Path, options: RunOptions) -> sweep::RunReport {
    let _ = out;
    run_sweep(&small(), &SeedRunner::new(), &options, &mut NoProgress).unwrap()
}

fn tables(out: &Path) -> (Rows, Rows) {
    (read_table(out, "trials"), read_table(out, "rounds"))
}

#[test]
fn one_thread_and_two_threads_give_identical_tables() {
    let (a, b) = (scratch("threads1"), scratch("threads2"));
    let ra = run(&a, options(&a, 1));
    let rb = run(&b, options(&b, 2));
    let plan = Plan::new(&small(), &[]);
    assert_eq!((ra.ran, rb.ran), (plan.total(), plan.total()));
    let (ta, rounds_a) = tables(&a);
    let (tb, rounds_b) = tables(&b);
    assert_eq!(ta.rows.len() as u64, plan.total());
    assert!(rounds_a.rows.len() > ta.rows.len());
    assert_same(&ta, &tb, "trials with --threads 1 and 2");
    assert_same(&rounds_a, &rounds_b, "rounds with --threads 1 and 2");
    // parts of 7 trials: several files, each finished (no temporaries left)
    assert!(ta.files > 3, "{} parts", ta.files);
    for shard in std::fs::read_dir(a.join("trials")).unwrap() {
        for f in std::fs::read_dir(shard.unwrap().path()).unwrap() {
            let name = f.unwrap().file_name().to_string_lossy().into_owned();
            assert!(name.starts_with("part-") && name.ends_with(".parquet"), "{name}");
        }
    }
    // and the summary of each run is the same too
    assert!(ra.complete && rb.complete);
    let sa = sweep_support::read_files(&[a.join("summary.parquet")]);
    let sb = sweep_support::read_files(&[b.join("summary.parquet")]);
    assert_same(&sa, &sb, "summaries");
    assert_eq!(sa.rows.len(), plan.cells.len());
}

#[test]
fn two_shards_together_equal_the_unsharded_run_row_for_row() {
    let (whole, sharded) = (scratch("whole"), scratch("sharded"));
    run(&whole, options(&whole, 2));
    let r0 = run(&sharded, RunOptions { shard: Shard { k: 0, n: 2 }, ..options(&sharded, 2) });
    assert!(!r0.complete && r0.summary.is_none(), "one shard of two is not the whole sweep");
    assert!(!sharded.join("summary.parquet").exists());
    let r1 = run(&sharded, RunOptions { shard: Shard { k: 1, n: 2 }, ..options(&sharded, 1) });
    assert!(r1.complete && sharded.join("summary.parquet").exists());
    assert_eq!(r0.ran + r1.ran, r0.sweep_trials);
    assert!(r0.ran.abs_diff(r1.ran) <= 1, "shards of {} and {} trials", r0.ran, r1.ran);
    assert!(sharded.join("trials/shard=0").is_dir() && sharded.join("trials/shard=1").is_dir());
    let ((tw, rw), (ts, rs)) = (tables(&whole), tables(&sharded));
    assert_same(&tw, &ts, "trials, whole and sharded");
    assert_same(&rw, &rs, "rounds, whole and sharded");
    assert_same(&sweep_support::read_files(&[whole.join("summary.parquet")]), &sweep_support::read_files(&[sharded.join("summary.parquet")]), "summaries");
}

#[test]
fn a_crash_then_resume_gives_every_trial_once_and_the_same_tables() {
    let (clean, crashed) = (scratch("clean"), scratch("crashed"));
    run(&clean, options(&clean, 2));

    // a runner that panics part way: the run stops with an error, finished parts stay
    let err = run_sweep(&small(), &SeedRunner::crashing_after(40), &options(&crashed, 2), &mut NoProgress).unwrap_err();
    assert_eq!(err.kind, SweepErrorKind::Output);
    assert!(err.message.contains("panicked") && err.message.contains("--resume"), "{}", err.message);
    let partial = read_table(&crashed, "trials");
    assert!(!partial.rows.is_empty() && (partial.rows.len() as u64) < Plan::new(&small(), &[]).total());
    // what a kill -9 leaves besides: a temporary part, and a rounds part whose trials part never landed
    let part_dir = crashed.join("trials/shard=0");
    std::fs::write(part_dir.join(".part-00999.parquet.123.tmp"), b"half a file").unwrap();
    std::fs::copy(crashed.join("rounds/shard=0/part-00000.parquet"), crashed.join("rounds/shard=0/part-00998.parquet")).unwrap();

    // without --resume the directory is refused
    let refused = run_sweep(&small(), &SeedRunner::new(), &options(&crashed, 2), &mut NoProgress).unwrap_err();
    assert_eq!(refused.kind, SweepErrorKind::Input);
    assert!(refused.message.contains("--resume"), "{}", refused.message);

    let resumed = run_sweep(&small(), &SeedRunner::new(), &RunOptions { resume: true, ..options(&crashed, 2) }, &mut NoProgress).unwrap();
    assert_eq!(resumed.already_done, partial.rows.len() as u64);
    assert_eq!(resumed.already_done + resumed.ran, resumed.sweep_trials);
    assert!(resumed.complete);
    assert!(!part_dir.join(".part-00999.parquet.123.tmp").exists() && !crashed.join("rounds/shard=0/part-00998.parquet").exists());

    let (trials, rounds) = tables(&crashed);
    let ids = trials.column("trial_id");
    let mut unique = ids.clone();
    unique.dedup();
    assert_eq!(unique.len(), ids.len(), "a trial id appears twice");
    let (clean_trials, clean_rounds) = tables(&clean);
    assert_same(&trials, &clean_trials, "trials, crashed and resumed against clean");
    assert_same(&rounds, &clean_rounds, "rounds, crashed and resumed against clean");

    // resuming a finished shard runs nothing
    let again = run_sweep(&small(), &SeedRunner::new(), &RunOptions { resume: true, ..options(&crashed, 1) }, &mut NoProgress).unwrap();
    assert_eq!((again.ran, again.already_done), (0, again.sweep_trials));
}

/// A sweep that records: the observations parts commit with their trials part, so a crash
/// and a resume leave exactly one observation row per round, and the tables equal a clean run's.
#[test]
fn a_recorded_sweep_crashed_and_resumed_has_one_observation_per_round() {
    let recorded =
        || sweep::Sweep::from_toml("recorded", &format!("{}\n[record]\nobservations = true\ndepth = true\nhand = true\n", sweep_support::SMALL)).unwrap();
    let (clean, crashed) = (scratch("rec-clean"), scratch("rec-crashed"));
    run_sweep(&recorded(), &SeedRunner::new(), &options(&clean, 2), &mut NoProgress).unwrap();
    assert!(run_sweep(&recorded(), &SeedRunner::crashing_after(40), &options(&crashed, 2), &mut NoProgress).is_err());
    // a kill -9 between the renames: an observations part whose trials part never landed
    std::fs::copy(crashed.join("observations/shard=0/part-00000.parquet"), crashed.join("observations/shard=0/part-00997.parquet")).unwrap();
    let resumed = run_sweep(&recorded(), &SeedRunner::new(), &RunOptions { resume: true, ..options(&crashed, 2) }, &mut NoProgress).unwrap();
    assert!(resumed.complete && resumed.already_done > 0);
    assert!(!crashed.join("observations/shard=0/part-00997.parquet").exists(), "the orphan observations part is removed on resume");

    for table in ["trials", "rounds", "observations"] {
        assert_same(&read_table(&crashed, table), &read_table(&clean, table), &format!("{table}, crashed and resumed against clean"));
    }
    let rounds = read_table(&clean, "rounds");
    let observations = read_table(&clean, "observations");
    let keys = |t: &Rows| {
        let mut k: Vec<(String, String)> = t.column("trial_id").into_iter().zip(t.column("round")).map(|(a, b)| (a.to_string(), b.to_string())).collect();
        k.sort();
        k
    };
    assert_eq!(keys(&observations), keys(&rounds), "one observation row per round");
    // the rounds of a sweep that records are those of the same sweep without [record]
    let plain = scratch("rec-plain");
    run(&plain, options(&plain, 2));
    assert_same(&read_table(&plain, "rounds"), &rounds, "rounds with and without [record]");
    assert!(!plain.join("observations").exists());
}

#[test]
fn an_existing_directory_is_never_silently_overwritten() {
    let out = scratch("existing");
    run(&out, options(&out, 2));
    let before = read_table(&out, "trials");

    // the same sweep again, another sweep, another shard count: refused, nothing touched
    let same = run_sweep(&small(), &SeedRunner::new(), &options(&out, 2), &mut NoProgress).unwrap_err();
    assert!(same.message.contains("already has results"), "{}", same.message);
    let other = sweep::Sweep::from_toml("other.toml", &sweep_support::SMALL.replace("seed = 11", "seed = 12")).unwrap();
    let e = run_sweep(&other, &SeedRunner::new(), &options(&out, 2), &mut NoProgress).unwrap_err();
    assert!(e.message.contains("holds results of another sweep") && e.kind == SweepErrorKind::Input, "{}", e.message);
    let e = run_sweep(&small(), &SeedRunner::new(), &RunOptions { shard: Shard { k: 0, n: 3 }, ..options(&out, 2) }, &mut NoProgress).unwrap_err();
    assert!(e.message.contains("run in 1 shard(s)"), "{}", e.message);
    assert_eq!(read_table(&out, "trials"), before);

    // a directory with other files in it
    let foreign = scratch("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
    let e = run_sweep(&small(), &SeedRunner::new(), &options(&foreign, 2), &mut NoProgress).unwrap_err();
    assert!(e.message.contains("holds no mogbench sweep"), "{}", e.message);
    assert_eq!(std::fs::read_dir(&foreign).unwrap().count(), 1);

    // --force replaces another sweep's results
    let forced = run_sweep(&other, &SeedRunner::new(), &RunOptions { force: true, ..options(&out, 2) }, &mut NoProgress).unwrap();
    assert!(forced.complete);
    assert_eq!(dataset::Manifest::read(&out).unwrap().unwrap().sweep_hash, other.hash());
    assert_ne!(read_table(&out, "trials"), before);
}

#[test]
fn skipped_cells_are_recorded_with_their_reason() {
    let text = sweep_support::SMALL.replace(r#"hands = ["robotiq_2f85", "barrett_bh8"]"#, r#"hands = ["softhand2"]"#);
    let sweep = sweep::Sweep::from_toml("soft.toml", &text).unwrap();
    let out = scratch("skipped");
    let report = run_sweep(&sweep, &SeedRunner::new(), &options(&out, 2), &mut NoProgress).unwrap();
    assert!(!report.skipped_cells.is_empty() && report.skipped_cells.iter().all(|(cell, reason)| cell.contains("/pile/") && reason.contains("surface")));
    let trials = read_table(&out, "trials");
    let statuses = trials.column("status");
    let scenarios = trials.column("scenario");
    assert!(statuses.iter().zip(&scenarios).all(|(st, sc)| (*st == "skipped") == (*sc == "pile")));
    let summary = sweep_support::read_files(&[out.join("summary.parquet")]);
    let reasons = summary.column("skip_reason");
    assert!(summary.column("scenario").iter().zip(&reasons).all(|(sc, r)| (*sc == "pile") == !r.is_empty()));
}

#[test]
fn the_tables_have_the_declared_columns_and_metadata() {
    let out = scratch("columns");
    run(&out, options(&out, 1));
    let trials = read_table(&out, "trials");
    let names: Vec<&str> = trials.columns.iter().map(|(n, _)| n.as_str()).collect();
    let expected = [
        "trial_id",
        "protocol",
        "hand",
        "object",
        "scenario",
        "target",
        "trial",
        "seed",
        "n_objects",
        "q",
        "success",
        "rounds",
        "t_approach",
        "t_grasp",
        "t_lift",
        "t_opo",
        "t_transfer",
        "t_total",
        "returned",
        "lost",
        "feasible",
        "status",
        "sim_steps",
    ];
    assert_eq!(&names[..expected.len()], expected, "wall_seconds is left out by the reader");
    let trial_ids: Vec<u64> = trials.column("trial_id").iter().map(|s| s.parse().unwrap()).collect();
    let plan = Plan::new(&small(), &[]);
    assert!(trial_ids.iter().all(|&id| plan.index_of(id).is_some()));
    // friction variants: the same seeds (common random numbers), different settings
    let seeds = trials.column("seed");
    let settings = trials.column("settings");
    assert_eq!(settings[0], "friction=0.3,n_objects=6");
    assert_eq!(settings[3], "friction=0.8,n_objects=6");
    assert_eq!(seeds[0], seeds[3]);

    let file = std::fs::File::open(out.join("trials/shard=0/part-00000.parquet")).unwrap();
    let reader = parquet::file::reader::SerializedFileReader::new(file).unwrap();
    let kv = parquet::file::reader::FileReader::metadata(&reader).file_metadata().key_value_metadata().unwrap().clone();
    let get = |k: &str| kv.iter().find(|e| e.key == k).and_then(|e| e.value.clone()).unwrap_or_else(|| panic!("no {k}"));
    assert_eq!(get("mogbench.sweep_hash"), small().hash());
    assert_eq!(get("mogbench.sweep"), sweep_support::SMALL);
    assert_eq!(get("mogbench.seed"), "11");
    assert_eq!(get("mogbench.shard"), "0/1");
    assert!(!get("mogbench.git_revision").is_empty() && !get("mogbench.version").is_empty());
}

/// The summary is `scenarios::metrics`, not a second implementation: every cell's row equals,
/// bit for bit, the metrics computed directly on the runner's records, with the calibration
/// from the cell's OPO p = 1 and APT 1 siblings; and the values are what the SPEC formulas
/// give by hand (k the objects to move).
#[test]
fn the_summary_rows_are_the_metrics_of_the_records() {
    use runs::sweep::{TrialRunner, TRIAL_ID_STRIDE};
    use scenarios::metrics::{cell_metrics, SopCalibration};
    use scenarios::trial::{Protocol, TrialRecord};

    let out = scratch("summary-metrics");
    run(&out, options(&out, 2));
    let summary = sweep_support::read_files(&[out.join("summary.parquet")]);

    // the records again, straight from the runner, by cell
    let plan = Plan::new(&small(), &[]);
    let runner = SeedRunner::new();
    let mut worker = runner.worker();
    let mut by_cell: Vec<Vec<TrialRecord>> = vec![Vec::new(); plan.cells.len()];
    for index in 0..plan.total() {
        let spec = plan.spec(index);
        by_cell[(spec.trial_id / TRIAL_ID_STRIDE) as usize].push(runner.run(&spec, &mut worker));
    }
    let sibling = |c: &sweep::Cell, protocol: Protocol| -> Vec<TrialRecord> {
        let i = plan.cells.iter().position(|o| {
            o.key.protocol == protocol
                && o.key.target == 1
                && o.variant == c.variant
                && (&o.key.hand, &o.key.object, o.key.scenario) == (&c.key.hand, &c.key.object, c.key.scenario)
        });
        i.map(|i| by_cell[i].clone()).unwrap_or_default()
    };

    let columns = ["protocol", "hand", "object", "scenario", "target", "variant"];
    let mut checked = 0;
    let mut dropped_anywhere = 0;
    for (cell, records) in plan.cells.iter().zip(&by_cell) {
        let calibration = SopCalibration::from_records(&[sibling(cell, Protocol::Opo), sibling(cell, Protocol::Apt)].concat());
        let m = cell_metrics(records, Some(&calibration));
        let key = [
            cell.key.protocol.name().to_string(),
            cell.key.hand.clone(),
            cell.key.object.clone(),
            cell.key.scenario.name().to_string(),
            cell.key.target.to_string(),
            cell.variant.to_string(),
        ];
        let rows: Vec<usize> = (0..summary.rows.len()).filter(|&r| columns.iter().zip(&key).all(|(c, v)| summary.column(c)[r] == v)).collect();
        assert_eq!(rows.len(), 1, "one summary row for {key:?}");
        let row = rows[0];
        let what = format!("{} variant {}", cell.key_text(), cell.variant);
        for (column, value) in [
            ("osr", m.osr.value),
            ("osr_lo", m.osr.lo),
            ("osr_hi", m.osr.hi),
            ("cgpu_s", m.cgpu_s.value),
            ("cgpu_s_lo", m.cgpu_s.lo),
            ("cgpu_s_hi", m.cgpu_s.hi),
            ("cgpu_a", m.cgpu_a.value),
            ("cgpu", m.cgpu.value),
            ("pa", m.pa.value),
            ("ar", m.ar.value),
            ("t_sog", m.t_sog),
            ("t_sopt", m.t_sopt),
        ] {
            assert_eq!(summary.column(column)[row], float_cell(value), "{what}: summary {column} against scenarios::metrics ({value})");
        }
        assert_eq!(summary.column("n_used")[row], m.n_total.to_string(), "{what}");
        // what the carried rounds held and did not deliver, every round of every trial
        let dropped: u64 = if cell.key.protocol == Protocol::Opo {
            0
        } else {
            records.iter().flat_map(|r| &r.round_records).map(|round| (round.q - round.delivered) as u64).sum()
        };
        assert_eq!(summary.column("dropped_in_transfer")[row], format!("{dropped:020}"), "{what}");
        dropped_anywhere += dropped;

        // and by hand: OSR = successes / N, CGPU_s = mean rounds / k (k = target, PTA n_objects)
        let used: Vec<&TrialRecord> = records.iter().filter(|r| scenarios::metrics::counts(r)).collect();
        let n = used.len() as f64;
        let osr = used.iter().filter(|r| r.success).count() as f64 / n;
        let k = |r: &TrialRecord| if cell.key.protocol == Protocol::Pta { r.n_objects } else { cell.key.target } as f64;
        let cgpu_s = used.iter().map(|r| r.rounds as f64 / k(r)).sum::<f64>() / n;
        assert_eq!(m.osr.value, osr, "{what}");
        assert!((m.cgpu_s.value - cgpu_s).abs() < 1e-12, "{what}: {} against {cgpu_s}", m.cgpu_s.value);
        assert!(m.t_sog.is_finite() && m.t_sopt.is_finite(), "{what}: the sweep has its calibration cells");
        checked += 1;
    }
    assert_eq!(checked, plan.cells.len());
    assert!(checked > 20, "{checked} cells");
    assert!(dropped_anywhere > 0, "the fake runner's carried rounds drop objects now and then");
}

/// `mog report` warns for every cell that leaves more than 1 % of its trials out of the
/// metrics, and for no other: the fake runner's OPO trials diverge now and then.
#[test]
fn the_report_warns_of_cells_with_more_than_one_percent_of_trials_left_out() {
    use sweep_support::fake::FakeRunner;
    let text = r#"
name = "warn"
seed = 5
trials = 60
calibrate = false
hands = ["robotiq_2f85", "barrett_bh8"]
objects = ["cube_m_s", "sphere_m_s", "cylin_m_s"]
scenarios = ["pile", "surface"]
[[protocol]]
kind = "opo"
targets = [1, 2]
"#;
    let sweep = runs::sweep::Sweep::from_toml("warn.toml", text).unwrap();
    let out = scratch("warn");
    run_sweep(&sweep, &FakeRunner::new("fake", std::time::Duration::ZERO), &options(&out, 2), &mut NoProgress).unwrap();
    let trials = read_table(&out, "trials");
    let (ids, statuses) = (trials.column("trial_id"), trials.column("status"));
    // diverged trials per cell, from the table itself
    let mut per_cell = std::collections::BTreeMap::<u64, u32>::new();
    for (id, status) in ids.iter().zip(&statuses) {
        let cell = id.parse::<u64>().unwrap() / sweep::TRIAL_ID_STRIDE;
        *per_cell.entry(cell).or_default() += (*status == "diverged") as u32;
    }
    let flagged = per_cell.values().filter(|&&n| n as f64 > 0.01 * 60.0).count();
    let quiet = per_cell.values().filter(|&&n| n == 0).count();
    assert!(flagged > 0 && quiet > 0, "the fake's divergences give both kinds of cell: {per_cell:?}");

    let summary = runs::summary::summarise(&out).unwrap();
    let warnings = runs::report::warnings(&summary);
    assert_eq!(warnings.len(), flagged, "{warnings:#?}");
    for w in &warnings {
        assert!(w.contains(" of 60 trials left out of the metrics") && w.contains("diverged"), "{w}");
    }
    let report = runs::report::report(&out).unwrap();
    assert!(report.contains("**Warnings**") && warnings.iter().all(|w| report.contains(w.as_str())), "{report}");
}

/// The sweep files shipped in `data/sweeps/` (the README's tables come from them) read and
/// pass the real runner's checks.
#[test]
fn the_shipped_sweep_files_read_and_validate() {
    use runs::sweep::TrialRunner;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/sweeps");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let text = std::fs::read_to_string(&path).unwrap();
            let sweep = runs::sweep::Sweep::from_toml(&path.display().to_string(), &text).unwrap_or_else(|e| panic!("{e}"));
            runs::ProtocolRunner::new().validate(&sweep).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            seen += 1;
        }
    }
    assert!(seen >= 1, "no sweep files in {}", dir.display());
}

/// A shipped sweep file and the `baselines` preset it is a part of.
fn baselines_part(file: &str) -> (runs::sweep::Sweep, runs::sweep::Sweep) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/sweeps").join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let part = runs::sweep::Sweep::from_toml(file, &text).unwrap();
    let preset = runs::sweep::presets::preset("baselines").unwrap();
    // a trial's seeds come from the sweep's seed, its cell and its index, so the same seed and
    // cells give the preset's trials
    assert_eq!((part.seed, part.trials), (preset.seed, preset.trials));
    assert_eq!((&part.hands, &part.scenarios), (&preset.hands, &preset.scenarios));
    assert!(part.objects.iter().all(|o| preset.objects.contains(o)), "{:?}", part.objects);
    assert!(part.overrides.is_empty() && preset.overrides.is_empty());
    (part, preset)
}

fn targets(sweep: &runs::sweep::Sweep, kind: scenarios::trial::Protocol) -> Vec<u32> {
    sweep.protocols.iter().filter(|p| p.kind == kind).flat_map(|p| p.targets.clone()).collect()
}

/// `data/sweeps/baselines_opo.toml`, whose report is `data/results/baselines_opo.md`, is the
/// OPO half of the `baselines` preset: its whole grid, OPO only.
#[test]
fn the_baselines_opo_sweep_is_the_presets_opo_half() {
    use scenarios::trial::Protocol;
    let (half, preset) = baselines_part("baselines_opo.toml");
    assert_eq!(half.objects, preset.objects);
    assert_eq!(targets(&half, Protocol::Opo), targets(&preset, Protocol::Opo));
    assert!(half.protocols.iter().all(|p| p.kind == Protocol::Opo), "{:?}", half.protocols);
}

/// `data/sweeps/baselines_apt.toml` (`data/results/baselines_apt.md`) holds the preset's APT
/// cells for the objects the acceptance names, with the calibration CGPU needs.
#[test]
fn the_baselines_apt_sweep_is_the_presets_apt_cells_for_cubes_and_spheres() {
    use scenarios::trial::Protocol;
    let (part, preset) = baselines_part("baselines_apt.toml");
    assert_eq!(part.objects, ["cube_m_s", "sphere_m_s"]);
    assert!(part.calibrate && preset.calibrate);
    assert_eq!(targets(&part, Protocol::Apt), targets(&preset, Protocol::Apt));
    assert!(part.protocols.iter().all(|p| p.kind == Protocol::Apt), "{:?}", part.protocols);
}

/// Results written before the rounds table had `delivered` still summarise: their drops in the
/// transfer are not counted, and the report says how many rounds that leaves out. The fake
/// runner's rounds parts, rewritten without the column, stand for such a directory.
#[test]
fn rounds_written_before_delivered_still_summarise_and_are_flagged() {
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    use parquet::arrow::ArrowWriter;

    let out = scratch("before-delivered");
    run(&out, options(&out, 2));
    let fresh = runs::summary::summarise(&out).unwrap();
    assert!(fresh.rounds_without_delivered == 0 && fresh.cells.iter().any(|c| c.dropped_in_transfer > 0));
    let mut rounds = 0;
    for part in dataset::all_parts(&out, "rounds").unwrap() {
        let reader = ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(&part).unwrap()).unwrap();
        let metadata = reader.metadata().file_metadata().key_value_metadata().cloned();
        let batches: Vec<_> = reader.build().unwrap().map(|b| b.unwrap()).collect();
        let keep: Vec<usize> = (0..batches[0].num_columns()).filter(|&i| batches[0].schema().field(i).name() != "delivered").collect();
        let old: Vec<_> = batches.iter().map(|b| b.project(&keep).unwrap()).collect();
        let props = parquet::file::properties::WriterProperties::builder().set_key_value_metadata(metadata).build();
        let mut w = ArrowWriter::try_new(std::fs::File::create(&part).unwrap(), old[0].schema(), Some(props)).unwrap();
        for b in &old {
            rounds += b.num_rows() as u64;
            w.write(b).unwrap();
        }
        w.close().unwrap();
    }
    let old = runs::summary::summarise(&out).unwrap();
    assert_eq!(old.rounds_without_delivered, rounds);
    assert!(old.cells.iter().all(|c| c.dropped_in_transfer == 0));
    // everything else is as it was
    for (a, b) in fresh.cells.iter().zip(&old.cells) {
        assert_eq!((&a.metrics, a.failures), (&b.metrics, b.failures), "{}", a.cell.key_text());
    }
    let warnings = runs::report::warnings(&old);
    assert!(warnings.iter().any(|w| w.starts_with(&format!("{rounds} rounds were written before the rounds table had `delivered`"))), "{warnings:#?}");
}
