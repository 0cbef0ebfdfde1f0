//! The results directory of a sweep, and the rules that keep it whole.
//!
//! ```text
//! DIR/manifest.toml                      which sweep (hash), in how many shards, skipped cells
//! DIR/sweep.toml                         the sweep file's text, as run
//! DIR/trials/shard=K/part-NNNNN.parquet  one row per trial
//! DIR/rounds/shard=K/part-NNNNN.parquet  one row per OPO round, same part numbers
//! DIR/observations/shard=K/part-NNNNN... one row per OPO round, with `[record]` only
//! DIR/summary.parquet                    one row per cell, once every shard is complete
//! DIR/report.md                          `mog report DIR`
//! ```
//!
//! An unsharded run is shard 0 of 1 (`shard=0`). The partition directories make the two tables
//! Hive-partitioned datasets: pyarrow, polars, pandas and DuckDB read each as one table, with
//! `shard` as an extra column.
//!
//! Rules:
//! - A finished part is immutable. Parts are written under a hidden temporary name
//!   (`.part-NNNNN.parquet.tmp`, which dataset readers skip) and renamed when complete: the
//!   observations and rounds parts first, then the trials part. A trial is done when its row
//!   is in a finished trials part; a rounds or observations part without its trials part is
//!   the trace of a crash between the renames and is removed on resume, its trials being run
//!   again.
//! - `--resume` deletes the temporary files a crash left, reads the trial ids of the finished
//!   trials parts of its shard, and runs only the others, into new parts: no trial lost, none
//!   twice.
//! - Shards of one sweep may share a directory: each writes only its `shard=K` partitions, and
//!   the manifest makes sure they are shards of the same sweep (same hash, same N).
//! - An existing output directory is never silently overwritten: another sweep's results, a
//!   shard that already has results, or files that are not a sweep's are refused (exit 2)
//!   unless `--force` (replace) or, for the shard's own results, `--resume`.

use std::collections::BTreeSet;
use std::fs::File;
use std::path::{Path, PathBuf};

use arrow_array::{Array, UInt64Array};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ProjectionMask;
use parquet::file::reader::{FileReader, SerializedFileReader};
use serde::{Deserialize, Serialize};

use super::file::{key_text, Sweep};
use super::plan::{Plan, Shard};
use super::SweepError;

pub const MANIFEST: &str = "manifest.toml";
pub const SWEEP_FILE: &str = "sweep.toml";
pub const SUMMARY_FILE: &str = "summary.parquet";
pub const REPORT_FILE: &str = "report.md";
pub const HTML_FILE: &str = "report.html";
/// the report's SVG plots, one file per figure
pub const PLOTS_DIR: &str = "plots";
/// the partitioned tables: `trials` first (its part commits the others), `observations`
/// only in a sweep that records (`[record]`)
pub const TABLES: [&str; 3] = ["trials", "rounds", OBSERVATIONS];
pub const OBSERVATIONS: &str = "observations";

/// `DIR/manifest.toml`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub mogbench_version: String,
    pub sweep_name: String,
    pub sweep_hash: String,
    /// the N of `--shard K/N` (1 unsharded)
    pub shards: u32,
    /// trials in the whole sweep, all shards
    pub trials: u64,
    /// the trial runner that ran the sweep
    pub runner: String,
    /// its records are made up, not simulated (a test double's)
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub synthetic: bool,
    #[serde(default)]
    pub skipped: Vec<SkippedEntry>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkippedEntry {
    /// `protocol/hand/object/scenario/target`
    pub cell: String,
    pub reason: String,
}

impl Manifest {
    pub fn read(dir: &Path) -> Result<Option<Manifest>, SweepError> {
        let path = dir.join(MANIFEST);
        if !path.exists() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(&path).map_err(|e| SweepError::output(format!("cannot read '{}': {e}", path.display())))?;
        toml::from_str(&text).map(Some).map_err(|e| SweepError::input(format!("'{}' is not a mogbench manifest: {}", path.display(), e.message())))
    }
}

/// `DIR/<table>/shard=K`
pub fn shard_dir(dir: &Path, table: &str, k: u32) -> PathBuf {
    dir.join(table).join(format!("shard={k}"))
}

/// `part-00003.parquet`
pub fn part_name(seq: u32) -> String {
    format!("part-{seq:05}.parquet")
}

/// The finished parts in a partition directory, by part number.
pub fn finished_parts(dir: &Path) -> Result<Vec<(u32, PathBuf)>, SweepError> {
    let mut parts = Vec::new();
    if !dir.exists() {
        return Ok(parts);
    }
    for entry in std::fs::read_dir(dir).map_err(|e| io(dir, e))? {
        let path = entry.map_err(|e| io(dir, e))?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if let Some(seq) = name.strip_prefix("part-").and_then(|s| s.strip_suffix(".parquet")).and_then(|s| s.parse().ok()) {
            parts.push((seq, path));
        }
    }
    parts.sort();
    Ok(parts)
}

/// The shard numbers with a partition directory in `DIR/<table>`.
pub fn shard_numbers(dir: &Path, table: &str) -> Result<Vec<u32>, SweepError> {
    let root = dir.join(table);
    let mut out = Vec::new();
    if !root.exists() {
        return Ok(out);
    }
    for entry in std::fs::read_dir(&root).map_err(|e| io(&root, e))? {
        let name = entry.map_err(|e| io(&root, e))?.file_name().to_string_lossy().into_owned();
        if let Some(k) = name.strip_prefix("shard=").and_then(|k| k.parse().ok()) {
            out.push(k);
        }
    }
    out.sort();
    Ok(out)
}

/// Every finished trials part of the dataset, all shards.
pub fn all_trial_parts(dir: &Path) -> Result<Vec<PathBuf>, SweepError> {
    all_parts(dir, "trials")
}

/// Every finished part of `table` (`trials`, `rounds`) of the dataset, all shards.
pub fn all_parts(dir: &Path, table: &str) -> Result<Vec<PathBuf>, SweepError> {
    let mut out = Vec::new();
    for k in shard_numbers(dir, table)? {
        out.extend(finished_parts(&shard_dir(dir, table, k))?.into_iter().map(|(_, p)| p));
    }
    Ok(out)
}

/// Rows in a Parquet file, from its footer.
pub fn row_count(path: &Path) -> Result<u64, SweepError> {
    let file = File::open(path).map_err(|e| io(path, e))?;
    let reader = SerializedFileReader::new(file).map_err(|e| SweepError::output(format!("cannot read '{}': {e}", path.display())))?;
    Ok(reader.metadata().file_metadata().num_rows() as u64)
}

/// The `trial_id` column of a finished trials part.
pub fn read_trial_ids(path: &Path) -> Result<Vec<u64>, SweepError> {
    let bad = |e: &dyn std::fmt::Display| SweepError::output(format!("cannot read '{}': {e}", path.display()));
    let file = File::open(path).map_err(|e| io(path, e))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| bad(&e))?;
    let mask = ProjectionMask::columns(builder.parquet_schema(), ["trial_id"]);
    let mut ids = Vec::new();
    for batch in builder.with_projection(mask).build().map_err(|e| bad(&e))? {
        let batch = batch.map_err(|e| bad(&e))?;
        let column = batch
            .column_by_name("trial_id")
            .and_then(|c| c.as_any().downcast_ref::<UInt64Array>().cloned())
            .ok_or_else(|| bad(&"no uint64 trial_id column"))?;
        ids.extend(column.values().iter().take(column.len()));
    }
    Ok(ids)
}

/// Trials finished in the whole dataset (all shards), from the part footers.
pub fn finished_trials(dir: &Path) -> Result<u64, SweepError> {
    all_trial_parts(dir)?.iter().map(|p| row_count(p)).sum()
}

/// Where a shard starts: which trials are already done and the next part number.
pub struct ShardStart {
    /// one bit per sweep index: done in a finished part
    pub done: Vec<u64>,
    pub done_count: u64,
    pub next_part: u32,
    /// the directory had to be created or the manifest written
    pub fresh_dataset: bool,
}

impl ShardStart {
    pub fn is_done(&self, index: u64) -> bool {
        self.done[(index / 64) as usize] & (1 << (index % 64)) != 0
    }
}

/// Checks that `dir` can take shard `shard` of `sweep`, without writing anything (but what
/// `force` asks to remove); see the module docs for the rules.
pub fn check_dir(dir: &Path, sweep: &Sweep, plan: &Plan, shard: Shard, resume: bool, force: bool) -> Result<ShardStart, SweepError> {
    let shown = dir.display();
    if dir.exists() && !dir.is_dir() {
        return Err(SweepError::input(format!("output '{shown}' exists and is not a directory")));
    }
    let mut fresh_dataset = true;
    match Manifest::read(dir)? {
        Some(m) if m.sweep_hash == sweep.hash() && m.shards == shard.n => fresh_dataset = false,
        Some(m) if m.sweep_hash == sweep.hash() => {
            if !force {
                return Err(SweepError::input(format!(
                    "output directory '{shown}' holds sweep '{}' run in {} shard(s); this run asks for {} (--shard {shard}); use the same N, another --out, or --force to replace the results",
                    m.sweep_name, m.shards, shard.n
                )));
            }
            remove_outputs(dir)?;
        }
        Some(m) => {
            if !force {
                return Err(SweepError::input(format!(
                    "output directory '{shown}' holds results of another sweep ('{}', hash {}; this sweep '{}' is {}); choose another --out, or pass --force to replace them",
                    m.sweep_name,
                    m.sweep_hash,
                    sweep.name,
                    sweep.hash()
                )));
            }
            remove_outputs(dir)?;
        }
        None => {
            let not_empty = dir.exists() && std::fs::read_dir(dir).map_err(|e| io(dir, e))?.next().is_some();
            if not_empty && !force {
                return Err(SweepError::input(format!(
                    "output directory '{shown}' is not empty and holds no mogbench sweep; choose another --out, or pass --force to write into it"
                )));
            }
            if not_empty {
                remove_outputs(dir)?;
            }
        }
    }

    // this shard's own partitions
    let mut start = ShardStart { done: vec![0; plan.total().div_ceil(64) as usize], done_count: 0, next_part: 0, fresh_dataset };
    let partitions: Vec<PathBuf> = TABLES.iter().map(|t| shard_dir(dir, t, shard.k)).collect();
    let has_content = partitions.iter().any(|p| p.exists() && std::fs::read_dir(p).map(|mut d| d.next().is_some()).unwrap_or(false));
    if !has_content {
        return Ok(start);
    }
    if force {
        for p in &partitions {
            if p.exists() {
                std::fs::remove_dir_all(p).map_err(|e| io(p, e))?;
            }
        }
        remove_summary(dir)?;
        return Ok(start);
    }
    if !resume {
        return Err(SweepError::input(format!(
            "shard {shard} of sweep '{}' already has results in '{shown}'; pass --resume to finish it, --force to run it again, or choose another --out",
            sweep.name
        )));
    }

    // resume: drop the temporaries of a crash and rounds parts whose trials part never landed
    let trial_parts = finished_parts(&partitions[0])?;
    let committed: BTreeSet<u32> = trial_parts.iter().map(|(s, _)| *s).collect();
    for p in &partitions {
        if !p.exists() {
            continue;
        }
        for entry in std::fs::read_dir(p).map_err(|e| io(p, e))? {
            let path = entry.map_err(|e| io(p, e))?.path();
            let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            if name.starts_with('.') && name.ends_with(".tmp") {
                std::fs::remove_file(&path).map_err(|e| io(&path, e))?;
            }
        }
    }
    for partition in &partitions[1..] {
        for (seq, path) in finished_parts(partition)? {
            if !committed.contains(&seq) {
                std::fs::remove_file(&path).map_err(|e| io(&path, e))?;
            }
        }
    }

    // the trials already done
    for (seq, path) in &trial_parts {
        start.next_part = start.next_part.max(seq + 1);
        for id in read_trial_ids(path)? {
            let index = plan.index_of(id).filter(|&i| shard.contains(i)).ok_or_else(|| {
                SweepError::input(format!(
                    "'{}' holds trial {id}, which is not a trial of shard {shard} of this sweep; the results directory is damaged",
                    path.display()
                ))
            })?;
            let (word, bit) = ((index / 64) as usize, 1u64 << (index % 64));
            if start.done[word] & bit != 0 {
                return Err(SweepError::input(format!("trial {id} appears twice in '{}'; the results directory is damaged", partitions[0].display())));
            }
            start.done[word] |= bit;
            start.done_count += 1;
        }
    }
    Ok(start)
}

/// Creates the directory and its shard's partitions (`observations` when the sweep `records`)
/// and, for a new dataset, writes the manifest and the sweep text (each to a temporary name,
/// then renamed).
pub fn create_dataset(dir: &Path, manifest: &Manifest, sweep_text: &str, shard: Shard, records: bool) -> Result<(), SweepError> {
    for t in TABLES.into_iter().filter(|&t| records || t != OBSERVATIONS) {
        let p = shard_dir(dir, t, shard.k);
        std::fs::create_dir_all(&p).map_err(|e| SweepError::output(format!("cannot create '{}': {e}", p.display())))?;
    }
    if !dir.join(MANIFEST).exists() {
        let text = format!(
            "# written by `mog run`; the sweep's identity, checked by every shard and by --resume\n{}",
            toml::to_string(manifest).expect("manifest serialises")
        );
        write_atomic(&dir.join(SWEEP_FILE), sweep_text.as_bytes())?;
        write_atomic(&dir.join(MANIFEST), text.as_bytes())?;
    }
    Ok(())
}

/// Writes `path` through a temporary file unique to this process, then renames it.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    let file_name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{file_name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io(path, e))
}

/// How the manifest names a skipped cell: its key, and its variant when the sweep has several.
pub fn skipped_key_text(cell: &super::file::Cell) -> String {
    if cell.params.is_default() {
        key_text(&cell.key)
    } else {
        format!("{} variant {}", key_text(&cell.key), cell.variant)
    }
}

/// The manifest entries for skipped cells.
pub fn skipped_entries(plan: &Plan) -> Vec<SkippedEntry> {
    let mut out: Vec<SkippedEntry> = Vec::new();
    for (cell, reason) in plan.cells.iter().zip(&plan.skipped) {
        if let Some(reason) = reason {
            let cell = skipped_key_text(cell);
            if out.last().map(|e| e.cell != cell).unwrap_or(true) {
                out.push(SkippedEntry { cell, reason: reason.clone() });
            }
        }
    }
    out
}

/// Removes the summary and report, which a re-run shard makes stale.
fn remove_summary(dir: &Path) -> Result<(), SweepError> {
    remove_files(dir, &[SUMMARY_FILE, REPORT_FILE, HTML_FILE])?;
    remove_plots(dir)
}

/// Removes those of `names` that exist in `dir`.
fn remove_files(dir: &Path, names: &[&str]) -> Result<(), SweepError> {
    for f in names {
        let p = dir.join(f);
        if p.exists() {
            std::fs::remove_file(&p).map_err(|e| io(&p, e))?;
        }
    }
    Ok(())
}

/// Removes the SVG files of `DIR/plots/` (a report writes them anew; other files stay).
pub fn remove_plots(dir: &Path) -> Result<(), SweepError> {
    let plots = dir.join(PLOTS_DIR);
    let Ok(entries) = std::fs::read_dir(&plots) else { return Ok(()) };
    for entry in entries {
        let p = entry.map_err(|e| io(&plots, e))?.path();
        if p.extension().is_some_and(|e| e == "svg") {
            std::fs::remove_file(&p).map_err(|e| io(&p, e))?;
        }
    }
    Ok(())
}

/// Removes what a sweep writes in `dir` (for `--force`); other files stay.
fn remove_outputs(dir: &Path) -> Result<(), SweepError> {
    for t in TABLES {
        let p = dir.join(t);
        if p.exists() {
            std::fs::remove_dir_all(&p).map_err(|e| io(&p, e))?;
        }
    }
    remove_files(dir, &[MANIFEST, SWEEP_FILE])?;
    remove_summary(dir)
}

fn io(path: &Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::output(format!("'{}': {e}", path.display()))
}
