//! What the `mog scene run` tests share: the shipped scenes, scratch directories, the binary,
//! and a Parquet table read back through the arrow reader.
#![allow(dead_code)]

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use arrow_array::{Array, Float32Array, Float64Array, RecordBatch, StringArray, UInt32Array};
use arrow_schema::DataType;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

pub fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/scenes").join(name)
}

/// A fresh, absent directory for one test; `suite` keeps test files apart.
pub fn scratch(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mogbench-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

pub fn mog(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mog")).args(args).output().expect("run mog")
}

pub fn run_scene(scene: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["scene", "run", scene.to_str().unwrap(), "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    mog(&args)
}

pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Writes `scene` into a scratch directory, runs it, and checks exit code 2, one error line
/// holding every one of `expected`, and that no output directory was made.
pub fn rejects(suite: &str, name: &str, scene: &str, expected: &[&str]) {
    let dir = scratch(suite, name);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene).unwrap();
    let out = dir.join("out");
    let o = run_scene(&path, &out, &["--seconds", "0.1"]);
    let stderr = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{name}: stderr: {stderr}");
    for e in expected {
        assert!(stderr.contains(e), "{name}: expected {e:?} in: {stderr}");
    }
    assert_eq!(stderr.trim().lines().count(), 1, "{name}: one error line, got: {stderr}");
    assert!(!out.exists(), "{name}: the output directory was created");
    std::fs::remove_dir_all(&dir).unwrap();
}

pub struct Table {
    pub batches: Vec<RecordBatch>,
    pub metadata: Vec<(String, String)>,
}

impl Table {
    pub fn read(path: &Path) -> Table {
        let builder = ParquetRecordBatchReaderBuilder::try_new(File::open(path).expect("open table")).expect("parquet");
        let meta = builder.metadata().clone();
        let metadata = meta
            .file_metadata()
            .key_value_metadata()
            .map(|kv| kv.iter().map(|k| (k.key.clone(), k.value.clone().unwrap_or_default())).collect())
            .unwrap_or_default();
        let batches = builder.build().unwrap().collect::<Result<Vec<_>, _>>().unwrap();
        Table { batches, metadata }
    }

    pub fn rows(&self) -> usize {
        self.batches.iter().map(|b| b.num_rows()).sum()
    }

    pub fn meta(&self, key: &str) -> &str {
        self.metadata.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str()).unwrap_or_else(|| panic!("no metadata key {key}"))
    }

    pub fn columns(&self) -> Vec<(String, DataType)> {
        self.batches[0].schema().fields().iter().map(|f| (f.name().clone(), f.data_type().clone())).collect()
    }

    pub fn f64(&self, name: &str) -> Vec<f64> {
        self.batches.iter().flat_map(|b| b.column_by_name(name).unwrap().as_any().downcast_ref::<Float64Array>().unwrap().values().to_vec()).collect()
    }

    pub fn f32(&self, name: &str) -> Vec<f32> {
        self.batches.iter().flat_map(|b| b.column_by_name(name).unwrap().as_any().downcast_ref::<Float32Array>().unwrap().values().to_vec()).collect()
    }

    pub fn u32(&self, name: &str) -> Vec<u32> {
        self.batches.iter().flat_map(|b| b.column_by_name(name).unwrap().as_any().downcast_ref::<UInt32Array>().unwrap().values().to_vec()).collect()
    }

    pub fn str(&self, name: &str) -> Vec<String> {
        self.batches
            .iter()
            .flat_map(|b| {
                let a = b.column_by_name(name).unwrap().as_any().downcast_ref::<StringArray>().unwrap();
                (0..a.len()).map(|i| a.value(i).to_string()).collect::<Vec<_>>()
            })
            .collect()
    }

    /// values of an f32 column where column `key` equals `value`, in time order
    pub fn where_f32(&self, key: &str, value: &str, name: &str) -> Vec<f32> {
        self.str(key).iter().zip(self.f32(name)).filter(|(k, _)| k.as_str() == value).map(|(_, v)| v).collect()
    }

    /// values of an f32 column for one body, in time order
    pub fn body_f32(&self, body: &str, name: &str) -> Vec<f32> {
        self.where_f32("body", body, name)
    }
}
