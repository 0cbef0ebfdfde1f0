//! Writing any `Record` table to Parquet, in row groups of `ROWS_PER_GROUP` rows so memory
//! stays flat however long the run. The file is written as `<name>.parquet.tmp` and renamed
//! to `<name>.parquet` by `finish`; a writer dropped before `finish` (an error, a panic)
//! removes its temporary file, so no half-written table is ever left under the final name.

use std::fs::File;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::builder::ArrayBuilder;
use arrow_array::RecordBatch;
use arrow_schema::SchemaRef;
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use super::table::Record;
use super::OutputError;

/// rows buffered in Arrow builders before they are encoded as one Parquet row group
pub const ROWS_PER_GROUP: usize = 65_536;

pub struct TableWriter<R: Record> {
    path: PathBuf,
    tmp: PathBuf,
    /// `None` once finished
    writer: Option<ArrowWriter<File>>,
    schema: SchemaRef,
    columns: Vec<Box<dyn ArrayBuilder>>,
    /// rows in the builders, not yet written
    pending: usize,
    /// rows pushed in all
    rows: u64,
    /// rows per row group
    group_rows: usize,
    /// rows per Arrow batch handed to the Parquet writer (at most `group_rows`)
    batch_rows: usize,
    /// rows handed to the Parquet writer since the last row group was closed
    in_group: usize,
    _row: PhantomData<fn(&R)>,
}

impl<R: Record> TableWriter<R> {
    /// Starts `dir/<table>.parquet` (as a temporary file). `metadata` goes into the file's
    /// key-value metadata; more can be added before `finish` with `add_metadata`.
    pub fn create(dir: &Path, metadata: &[(String, String)]) -> Result<Self, OutputError> {
        let name = R::TABLE.name;
        Self::create_with_tmp(dir.join(format!("{name}.parquet")), dir.join(format!("{name}.parquet.tmp")), metadata, ROWS_PER_GROUP)
    }

    /// Starts the table at any `path` (a part of a partitioned dataset, say), written as the
    /// hidden temporary `.<file name>.<pid>.tmp` beside it, which dataset readers (pyarrow,
    /// polars, DuckDB) skip while the file is unfinished, and which two processes finishing the
    /// same file never share.
    pub fn create_file(path: &Path, metadata: &[(String, String)]) -> Result<Self, OutputError> {
        Self::create_file_grouped(path, metadata, ROWS_PER_GROUP)
    }

    /// `create_file` with row groups of `group_rows` rows (at least 1): what a writer holds in
    /// memory is one group, so small groups keep many open writers light.
    pub fn create_file_grouped(path: &Path, metadata: &[(String, String)], group_rows: usize) -> Result<Self, OutputError> {
        Self::create_file_batched(path, metadata, group_rows, group_rows)
    }

    /// `create_file_grouped` handing rows to the Parquet writer `batch_rows` at a time. For
    /// wide rows (a depth image each): the encoder's scratch grows with the rows it is given
    /// at once, about fifteen times their size for lists of small integers, so a row group of
    /// images is best built from a few rows at a time.
    pub fn create_file_batched(path: &Path, metadata: &[(String, String)], group_rows: usize, batch_rows: usize) -> Result<Self, OutputError> {
        let file_name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let tmp = path.with_file_name(format!(".{file_name}.{}.tmp", std::process::id()));
        let group_rows = group_rows.max(1);
        let mut writer = Self::create_with_tmp(path.to_path_buf(), tmp, metadata, group_rows)?;
        writer.batch_rows = batch_rows.clamp(1, group_rows);
        Ok(writer)
    }

    fn create_with_tmp(path: PathBuf, tmp: PathBuf, metadata: &[(String, String)], group_rows: usize) -> Result<Self, OutputError> {
        let table = R::TABLE;
        let schema: SchemaRef = Arc::new(table.schema());
        let kv = metadata.iter().map(|(k, v)| KeyValue::new(k.clone(), v.clone())).collect();
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_max_row_group_size(group_rows)
            .set_created_by(format!("mogbench {}", env!("CARGO_PKG_VERSION")))
            .set_key_value_metadata(Some(kv))
            .build();
        let file = File::create(&tmp).map_err(|e| OutputError::io(&tmp, e))?;
        let writer = ArrowWriter::try_new(file, schema.clone(), Some(props)).map_err(|e| OutputError::io(&tmp, e))?;
        Ok(TableWriter {
            path,
            tmp,
            writer: Some(writer),
            schema,
            columns: table.builders(group_rows),
            pending: 0,
            rows: 0,
            group_rows,
            batch_rows: group_rows,
            in_group: 0,
            _row: PhantomData,
        })
    }

    /// Appends one row; every `ROWS_PER_GROUP` rows (or the group size asked for) a row group
    /// is encoded and written.
    pub fn push(&mut self, row: &R) -> Result<(), OutputError> {
        row.append_to(&mut self.columns);
        self.pending += 1;
        self.rows += 1;
        if self.pending == self.batch_rows {
            self.write_pending()?;
        }
        Ok(())
    }

    /// rows pushed so far
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// the final path, `dir/<table>.parquet`
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Adds a key-value pair to the file metadata (written by `finish`).
    pub fn add_metadata(&mut self, key: &str, value: String) {
        if let Some(w) = self.writer.as_mut() {
            w.append_key_value_metadata(KeyValue::new(key.to_string(), value));
        }
    }

    /// Writes the last rows and the footer, then moves the file to its final name.
    pub fn finish(mut self) -> Result<PathBuf, OutputError> {
        self.write_pending()?;
        let writer = self.writer.take().expect("finish runs once");
        let file = writer.into_inner().map_err(|e| OutputError::io(&self.tmp, e))?;
        file.sync_all().map_err(|e| OutputError::io(&self.tmp, e))?;
        drop(file);
        std::fs::rename(&self.tmp, &self.path).map_err(|e| OutputError::io(&self.path, e))?;
        Ok(self.path.clone())
    }

    fn write_pending(&mut self) -> Result<(), OutputError> {
        if self.pending == 0 {
            return Ok(());
        }
        let arrays = self.columns.iter_mut().map(|b| b.finish()).collect();
        let batch = RecordBatch::try_new(self.schema.clone(), arrays).map_err(|e| OutputError::io(&self.tmp, e))?;
        let writer = self.writer.as_mut().expect("not finished");
        writer.write(&batch).map_err(|e| OutputError::io(&self.tmp, e))?;
        self.in_group += self.pending;
        self.pending = 0;
        // close the row group once full, so at most one group is ever held in memory
        if self.in_group >= self.group_rows {
            writer.flush().map_err(|e| OutputError::io(&self.tmp, e))?;
            self.in_group = 0;
        }
        Ok(())
    }
}

impl<R: Record> Drop for TableWriter<R> {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::FrameRow;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("mogbench-writer-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn row(k: usize) -> FrameRow {
        FrameRow { time: k as f64, contacts: k as u32, max_penetration: 0.0, kinetic_energy: 0.5 * k as f64 }
    }

    #[test]
    fn rows_go_out_in_groups_of_64k_and_come_back_in_order() {
        let dir = scratch("groups");
        let n = 2 * ROWS_PER_GROUP + 5;
        let mut w = TableWriter::<FrameRow>::create(&dir, &[("k".into(), "v".into())]).unwrap();
        assert!(dir.join("frames.parquet.tmp").exists() && !dir.join("frames.parquet").exists());
        for k in 0..n {
            w.push(&row(k)).unwrap();
        }
        w.add_metadata("late", "yes".into());
        assert_eq!(w.rows(), n as u64);
        let path = w.finish().unwrap();
        assert_eq!(path, dir.join("frames.parquet"));
        assert!(!dir.join("frames.parquet.tmp").exists());

        let reader = ParquetRecordBatchReaderBuilder::try_new(File::open(&path).unwrap()).unwrap();
        let meta = reader.metadata().clone();
        let groups: Vec<i64> = meta.row_groups().iter().map(|g| g.num_rows()).collect();
        assert_eq!(groups, [ROWS_PER_GROUP as i64, ROWS_PER_GROUP as i64, 5]);
        let kv = meta.file_metadata().key_value_metadata().unwrap();
        let get = |key: &str| kv.iter().find(|e| e.key == key).and_then(|e| e.value.clone());
        assert_eq!((get("k"), get("late")), (Some("v".into()), Some("yes".into())));
        let mut next = 0u32;
        for batch in reader.build().unwrap() {
            let batch = batch.unwrap();
            let contacts = batch.column(1).as_any().downcast_ref::<arrow_array::UInt32Array>().unwrap();
            for c in contacts.values() {
                assert_eq!(*c, next);
                next += 1;
            }
        }
        assert_eq!(next as usize, n);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Rows handed over a few at a time still make row groups of the asked size.
    #[test]
    fn batched_rows_fill_whole_row_groups() {
        let dir = scratch("batched");
        let mut w = TableWriter::<FrameRow>::create_file_batched(&dir.join("f.parquet"), &[], 64, 8).unwrap();
        for k in 0..150 {
            w.push(&row(k)).unwrap();
        }
        let path = w.finish().unwrap();
        let reader = ParquetRecordBatchReaderBuilder::try_new(File::open(&path).unwrap()).unwrap();
        let groups: Vec<i64> = reader.metadata().row_groups().iter().map(|g| g.num_rows()).collect();
        assert_eq!(groups, [64, 64, 22]);
        let contacts: Vec<u32> =
            reader.build().unwrap().flat_map(|b| b.unwrap().column(1).as_any().downcast_ref::<arrow_array::UInt32Array>().unwrap().values().to_vec()).collect();
        assert_eq!(contacts, (0..150).collect::<Vec<u32>>());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_writer_dropped_unfinished_leaves_nothing() {
        let dir = scratch("drop");
        let mut w = TableWriter::<FrameRow>::create(&dir, &[]).unwrap();
        w.push(&row(1)).unwrap();
        drop(w);
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
