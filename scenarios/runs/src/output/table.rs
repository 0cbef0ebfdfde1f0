//! Column tables declared once.
//!
//! A table is a row struct written with the `table!` macro: each field gives its name, its
//! Rust type, its unit and a doc line. From that one declaration come
//!
//! - the row struct itself (what the recording code fills in, checked by the compiler: a
//!   forgotten column does not compile),
//! - `Record::TABLE`, a `TableDef` describing every column, from which the Arrow schema
//!   (`TableDef::schema`, with `unit` and `doc` in each field's metadata), the column
//!   builders (`TableDef::builders`) and the docs (`TableDef::markdown`) are made,
//! - `Record::append_to`, which pushes one row into those builders.
//!
//! The Rust type picks the Arrow type through `ColumnValue` (`f64` is float64, `&str` is
//! utf8, ...). Adding a table is one `table!` invocation; `TableWriter` writes any of them.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::sync::Arc;

use arrow_array::builder::{
    ArrayBuilder, BooleanBuilder, Float32Builder, Float64Builder, Int32Builder, Int64Builder, ListBuilder, StringBuilder, StructBuilder, UInt16Builder,
    UInt32Builder, UInt64Builder,
};
use arrow_schema::{DataType, Field, Fields, Schema};
use scenarios::recording::ObjectPose;

/// The Arrow types a column can have. All columns are non-nullable.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum ColumnType {
    Float64,
    Float32,
    UInt32,
    UInt64,
    Int32,
    Int64,
    Boolean,
    Utf8,
    /// a list of uint32 per row (ids), its items non-nullable
    ListUInt32,
    /// a list of uint16 per row (a depth image)
    ListUInt16,
    /// a list of float32 per row (joint readings)
    ListFloat32,
    /// a list of object poses per row: structs of `id` (uint32) and `x, y, z, qx, qy, qz, qw`
    /// (float32)
    ListPose,
}

impl ColumnType {
    pub fn data_type(self) -> DataType {
        match self {
            ColumnType::Float64 => DataType::Float64,
            ColumnType::Float32 => DataType::Float32,
            ColumnType::UInt32 => DataType::UInt32,
            ColumnType::UInt64 => DataType::UInt64,
            ColumnType::Int32 => DataType::Int32,
            ColumnType::Int64 => DataType::Int64,
            ColumnType::Boolean => DataType::Boolean,
            ColumnType::Utf8 => DataType::Utf8,
            ColumnType::ListUInt32 => DataType::List(Arc::new(list_item(DataType::UInt32))),
            ColumnType::ListUInt16 => DataType::List(Arc::new(list_item(DataType::UInt16))),
            ColumnType::ListFloat32 => DataType::List(Arc::new(list_item(DataType::Float32))),
            ColumnType::ListPose => DataType::List(Arc::new(list_item(DataType::Struct(pose_fields())))),
        }
    }

    /// Short name for docs: `float64`, `utf8`, ...
    pub fn name(self) -> &'static str {
        match self {
            ColumnType::Float64 => "float64",
            ColumnType::Float32 => "float32",
            ColumnType::UInt32 => "uint32",
            ColumnType::UInt64 => "uint64",
            ColumnType::Int32 => "int32",
            ColumnType::Int64 => "int64",
            ColumnType::Boolean => "bool",
            ColumnType::Utf8 => "utf8",
            ColumnType::ListUInt32 => "list<uint32>",
            ColumnType::ListUInt16 => "list<uint16>",
            ColumnType::ListFloat32 => "list<float32>",
            ColumnType::ListPose => "list<pose>",
        }
    }

    /// An empty Arrow builder for this type.
    pub fn builder(self, capacity: usize) -> Box<dyn ArrayBuilder> {
        match self {
            ColumnType::Float64 => Box::new(Float64Builder::with_capacity(capacity)),
            ColumnType::Float32 => Box::new(Float32Builder::with_capacity(capacity)),
            ColumnType::UInt32 => Box::new(UInt32Builder::with_capacity(capacity)),
            ColumnType::UInt64 => Box::new(UInt64Builder::with_capacity(capacity)),
            ColumnType::Int32 => Box::new(Int32Builder::with_capacity(capacity)),
            ColumnType::Int64 => Box::new(Int64Builder::with_capacity(capacity)),
            ColumnType::Boolean => Box::new(BooleanBuilder::with_capacity(capacity)),
            ColumnType::Utf8 => Box::new(StringBuilder::with_capacity(capacity, 16 * capacity)),
            ColumnType::ListUInt32 => {
                Box::new(ListBuilder::with_capacity(UInt32Builder::with_capacity(4 * capacity), capacity).with_field(list_item(DataType::UInt32)))
            }
            ColumnType::ListUInt16 => Box::new(ListBuilder::with_capacity(UInt16Builder::new(), capacity).with_field(list_item(DataType::UInt16))),
            ColumnType::ListFloat32 => Box::new(ListBuilder::with_capacity(Float32Builder::new(), capacity).with_field(list_item(DataType::Float32))),
            ColumnType::ListPose => {
                let fields = pose_fields();
                let builders: Vec<Box<dyn ArrayBuilder>> = fields
                    .iter()
                    .map(|f| if f.name() == "id" { Box::new(UInt32Builder::new()) as Box<dyn ArrayBuilder> } else { Box::new(Float32Builder::new()) })
                    .collect();
                Box::new(ListBuilder::with_capacity(StructBuilder::new(fields.clone(), builders), capacity).with_field(list_item(DataType::Struct(fields))))
            }
        }
    }
}

/// The fields of an object pose in a `ListPose` column, all non-nullable.
fn pose_fields() -> Fields {
    let float = |name: &str| Field::new(name, DataType::Float32, false);
    Fields::from(vec![Field::new("id", DataType::UInt32, false), float("x"), float("y"), float("z"), float("qx"), float("qy"), float("qz"), float("qw")])
}

/// The item field of a list column: `item`, never null.
fn list_item(data_type: DataType) -> Field {
    Field::new("item", data_type, false)
}

/// One column: name, type, unit (`""` for none) and what it holds.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct ColumnDef {
    pub name: &'static str,
    pub column_type: ColumnType,
    pub unit: &'static str,
    pub doc: &'static str,
}

/// One table: its name (the file is `<name>.parquet`), what a row is, and its columns.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct TableDef {
    pub name: &'static str,
    pub doc: &'static str,
    pub columns: &'static [ColumnDef],
}

impl TableDef {
    /// The Arrow schema: one non-nullable field per column, with `unit` and `doc` in the
    /// field metadata and the table name and doc in the schema metadata.
    pub fn schema(&self) -> Schema {
        let fields: Vec<Field> = self
            .columns
            .iter()
            .map(|c| {
                let mut meta = HashMap::new();
                meta.insert("doc".to_string(), c.doc.trim().to_string());
                if !c.unit.is_empty() {
                    meta.insert("unit".to_string(), c.unit.to_string());
                }
                Field::new(c.name, c.column_type.data_type(), false).with_metadata(meta)
            })
            .collect();
        let mut meta = HashMap::new();
        meta.insert("mogbench.table".to_string(), self.name.to_string());
        meta.insert("mogbench.table_doc".to_string(), self.doc.trim().to_string());
        Schema::new_with_metadata(fields, meta)
    }

    /// One empty builder per column, in column order.
    pub fn builders(&self, capacity: usize) -> Vec<Box<dyn ArrayBuilder>> {
        self.columns.iter().map(|c| c.column_type.builder(capacity)).collect()
    }

    /// The table as Markdown: a heading, the row description, and a column table.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "### `{}.parquet`\n\n{}\n", self.name, self.doc.trim());
        let _ = writeln!(s, "| column | type | unit | description |");
        let _ = writeln!(s, "|---|---|---|---|");
        for c in self.columns {
            let unit = if c.unit.is_empty() { "-" } else { c.unit };
            let _ = writeln!(s, "| `{}` | {} | {} | {} |", c.name, c.column_type.name(), unit, c.doc.trim());
        }
        s
    }
}

/// A row of a table declared with `table!`.
pub trait Record {
    const TABLE: TableDef;
    /// Appends this row to `columns`, which came from `Self::TABLE.builders`.
    fn append_to(&self, columns: &mut [Box<dyn ArrayBuilder>]);
}

/// A Rust value that fills a column: its Arrow type and how it is appended.
pub trait ColumnValue {
    const TYPE: ColumnType;
    fn append_to(&self, builder: &mut dyn ArrayBuilder);
}

fn downcast<B: 'static>(builder: &mut dyn ArrayBuilder) -> &mut B {
    // builders come from `TableDef::builders` with the same `ColumnType`, so this cannot fail
    builder.as_any_mut().downcast_mut::<B>().expect("column builder of the wrong type")
}

macro_rules! column_value {
    ($($ty:ty => $column_type:ident, $builder:ty;)*) => {
        $(
            impl ColumnValue for $ty {
                const TYPE: ColumnType = ColumnType::$column_type;
                fn append_to(&self, builder: &mut dyn ArrayBuilder) {
                    downcast::<$builder>(builder).append_value(*self);
                }
            }
        )*
    };
}

column_value! {
    f64 => Float64, Float64Builder;
    f32 => Float32, Float32Builder;
    u32 => UInt32, UInt32Builder;
    u64 => UInt64, UInt64Builder;
    i32 => Int32, Int32Builder;
    i64 => Int64, Int64Builder;
    bool => Boolean, BooleanBuilder;
}

impl ColumnValue for &str {
    const TYPE: ColumnType = ColumnType::Utf8;
    fn append_to(&self, builder: &mut dyn ArrayBuilder) {
        downcast::<StringBuilder>(builder).append_value(self);
    }
}

impl ColumnValue for String {
    const TYPE: ColumnType = ColumnType::Utf8;
    fn append_to(&self, builder: &mut dyn ArrayBuilder) {
        downcast::<StringBuilder>(builder).append_value(self);
    }
}

/// Lists of plain values: the item builder's values appended in one slice.
macro_rules! list_value {
    ($($ty:ty => $column_type:ident, $builder:ty;)*) => {
        $(
            impl ColumnValue for Vec<$ty> {
                const TYPE: ColumnType = ColumnType::$column_type;
                fn append_to(&self, builder: &mut dyn ArrayBuilder) {
                    let list = downcast::<ListBuilder<$builder>>(builder);
                    list.values().append_slice(self);
                    list.append(true);
                }
            }
        )*
    };
}

list_value! {
    u32 => ListUInt32, UInt32Builder;
    u16 => ListUInt16, UInt16Builder;
    f32 => ListFloat32, Float32Builder;
}

impl ColumnValue for Vec<ObjectPose> {
    const TYPE: ColumnType = ColumnType::ListPose;
    fn append_to(&self, builder: &mut dyn ArrayBuilder) {
        let list = downcast::<ListBuilder<StructBuilder>>(builder);
        let poses = list.values();
        for pose in self {
            let (p, q) = (pose.position, pose.rotation);
            poses.field_builder::<UInt32Builder>(0).expect("id").append_value(pose.id);
            for (k, v) in [p.x, p.y, p.z, q.x, q.y, q.z, q.w].into_iter().enumerate() {
                poses.field_builder::<Float32Builder>(k + 1).expect("pose coordinate").append_value(v);
            }
            poses.append(true);
        }
        list.append(true);
    }
}

impl ColumnValue for Arc<str> {
    const TYPE: ColumnType = ColumnType::Utf8;
    fn append_to(&self, builder: &mut dyn ArrayBuilder) {
        downcast::<StringBuilder>(builder).append_value(self);
    }
}

/// Declares a table: a row struct plus its `Record` impl (see the module docs).
///
/// ```ignore
/// table! {
///     /// One row per body per sample.
///     pub struct TrajectoryRow<'a> in "trajectory" {
///         /// simulated time
///         time: f64 ["s"],
///         /// body name
///         body: &'a str [""],
///     }
/// }
/// ```
///
/// A table whose rows are made from other values says, column by column, where the value
/// comes from, and gains `from_source` taking those values: the column list, its docs and
/// what fills it stay in one place.
///
/// ```ignore
/// table! {
///     /// One row per trial.
///     pub struct TrialRow in "trials" from (r: &TrialRecord, variant: u32) {
///         /// the trial's id
///         trial_id: u64 [""] = r.spec.trial_id,
///         /// which override combination
///         variant: u32 [""] = variant,
///     }
/// }
/// ```
macro_rules! table {
    (
        $(#[doc = $table_doc:literal])*
        $vis:vis struct $row:ident in $table:literal from ($($arg:ident : $arg_ty:ty),* $(,)?) {
            $(
                $(#[doc = $doc:literal])*
                $field:ident : $ty:ty [$unit:literal] = $value:expr
            ),* $(,)?
        }
    ) => {
        table! {
            $(#[doc = $table_doc])*
            $vis struct $row in $table {
                $(
                    $(#[doc = $doc])*
                    $field : $ty [$unit]
                ),*
            }
        }

        impl $row {
            /// The row of these values, each column filled as its declaration says.
            pub fn from_source($($arg: $arg_ty),*) -> $row {
                $row { $($field: $value),* }
            }
        }
    };
    (
        $(#[doc = $table_doc:literal])*
        $vis:vis struct $row:ident $(<$lt:lifetime>)? in $table:literal {
            $(
                $(#[doc = $doc:literal])*
                $field:ident : $ty:ty [$unit:literal]
            ),* $(,)?
        }
    ) => {
        $(#[doc = $table_doc])*
        #[doc = concat!("\n\nWritten to `", $table, ".parquet`; the columns are `Record::TABLE`.")]
        #[derive(Clone, Debug, PartialEq)]
        $vis struct $row $(<$lt>)? {
            $(
                $(#[doc = $doc])*
                pub $field: $ty,
            )*
        }

        impl $(<$lt>)? $crate::output::Record for $row $(<$lt>)? {
            const TABLE: $crate::output::TableDef = $crate::output::TableDef {
                name: $table,
                doc: concat!($($table_doc),*),
                columns: &[
                    $(
                        $crate::output::ColumnDef {
                            name: stringify!($field),
                            column_type: <$ty as $crate::output::ColumnValue>::TYPE,
                            unit: $unit,
                            doc: concat!($($doc),*),
                        },
                    )*
                ],
            };

            fn append_to(&self, columns: &mut [Box<dyn arrow_array::builder::ArrayBuilder>]) {
                let mut columns = columns.iter_mut();
                $(
                    $crate::output::ColumnValue::append_to(&self.$field, &mut **columns.next().expect("one builder per column"));
                )*
            }
        }
    };
}

pub(crate) use table;

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_array::RecordBatch;

    table! {
        /// A test table.
        pub struct TestRow<'a> in "test" {
            /// a time
            t: f64 ["s"],
            /// a name
            who: &'a str [""],
            /// a count
            n: u32 [""],
            /// a flag
            ok: bool [""],
            /// some ids
            ids: Vec<u32> [""],
            /// some poses
            poses: Vec<ObjectPose> [""],
        }
    }

    #[test]
    fn schema_follows_the_declaration() {
        let schema = TestRow::TABLE.schema();
        let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
        assert_eq!(names, ["t", "who", "n", "ok", "ids", "poses"]);
        assert_eq!(schema.field(0).data_type(), &DataType::Float64);
        assert_eq!(schema.field(1).data_type(), &DataType::Utf8);
        assert_eq!(schema.field(2).data_type(), &DataType::UInt32);
        assert_eq!(schema.field(3).data_type(), &DataType::Boolean);
        assert_eq!(schema.field(0).metadata()["unit"], "s");
        assert_eq!(schema.field(0).metadata()["doc"], "a time");
        assert!(!schema.field(1).metadata().contains_key("unit"));
        assert_eq!(schema.metadata()["mogbench.table"], "test");
    }

    #[test]
    fn rows_fill_the_builders_in_column_order() {
        let mut columns = TestRow::TABLE.builders(4);
        let pose = |id: u32, x: f32| ObjectPose { id, position: glam::Vec3::new(x, 0.5, -1.0), rotation: glam::Quat::from_xyzw(0.0, 0.0, 0.6, 0.8) };
        TestRow { t: 0.5, who: "a", n: 3, ok: true, ids: vec![4, 2], poses: vec![pose(7, 0.25), pose(9, 0.75)] }.append_to(&mut columns);
        TestRow { t: 1.5, who: "b", n: 4, ok: false, ids: vec![], poses: vec![] }.append_to(&mut columns);
        let arrays = columns.iter_mut().map(|b| b.finish()).collect();
        let batch = RecordBatch::try_new(Arc::new(TestRow::TABLE.schema()), arrays).unwrap();
        assert_eq!(batch.num_rows(), 2);
        let who = batch.column(1).as_any().downcast_ref::<arrow_array::StringArray>().unwrap();
        assert_eq!(who.value(1), "b");
        let ids = batch.column(4).as_any().downcast_ref::<arrow_array::ListArray>().unwrap();
        let first = ids.value(0);
        assert_eq!(first.as_any().downcast_ref::<arrow_array::UInt32Array>().unwrap().values().to_vec(), [4, 2]);
        assert_eq!(ids.value(1).len(), 0);
        let poses = batch.column(5).as_any().downcast_ref::<arrow_array::ListArray>().unwrap();
        let first = poses.value(0);
        let first = first.as_any().downcast_ref::<arrow_array::StructArray>().unwrap();
        let column = |name: &str| first.column_by_name(name).unwrap().clone();
        assert_eq!(column("id").as_any().downcast_ref::<arrow_array::UInt32Array>().unwrap().values().to_vec(), [7, 9]);
        assert_eq!(column("x").as_any().downcast_ref::<arrow_array::Float32Array>().unwrap().values().to_vec(), [0.25, 0.75]);
        assert_eq!(column("qw").as_any().downcast_ref::<arrow_array::Float32Array>().unwrap().values().to_vec(), [0.8, 0.8]);
        assert_eq!(poses.value(1).len(), 0);
        assert_eq!(batch.schema().field(4).data_type(), &ColumnType::ListUInt32.data_type());
    }

    #[test]
    fn markdown_lists_every_column() {
        let md = TestRow::TABLE.markdown();
        assert!(md.contains("### `test.parquet`"));
        assert!(md.contains("| `t` | float64 | s | a time |"));
        assert!(md.contains("| `who` | utf8 | - | a name |"));
    }
}
