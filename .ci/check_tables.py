#!/usr/bin/env python3
"""Reads every table of a `mog run` results directory with pyarrow and with polars (and DuckDB
when it is installed) and checks column names, types and row counts.

    python3 .ci/check_tables.py DIR [--shards N]

The expected columns come from README.md's schema section, which a Rust test keeps equal to
the table declarations (scenarios/src/output/sweep_tables.rs), so this script cannot drift
from the code. Row counts: `trials` has the manifest's trial count, with unique trial ids;
`rounds` has sum(trials.rounds) rows; `summary` one row per cell; `observations` (a sweep
with `[record]`) one row per round, with the same (trial_id, round) keys. Exits 1 on the first
mismatch, printing what differs.
"""

import argparse
import pathlib
import re
import sys

import polars as pl
import pyarrow as pa
import pyarrow.dataset as ds
import pyarrow.parquet as pq

ROOT = pathlib.Path(__file__).resolve().parent.parent

ARROW_TYPES = {
    "uint64": pa.uint64(),
    "uint32": pa.uint32(),
    "int64": pa.int64(),
    "int32": pa.int32(),
    "float64": pa.float64(),
    "float32": pa.float32(),
    "bool": pa.bool_(),
    "utf8": pa.string(),
    "list<uint32>": pa.list_(pa.field("item", pa.uint32(), nullable=False)),
    "list<uint16>": pa.list_(pa.field("item", pa.uint16(), nullable=False)),
    "list<float32>": pa.list_(pa.field("item", pa.float32(), nullable=False)),
    "list<pose>": pa.list_(
        pa.field(
            "item",
            pa.struct([pa.field("id", pa.uint32(), nullable=False)] + [pa.field(c, pa.float32(), nullable=False) for c in ("x", "y", "z", "qx", "qy", "qz", "qw")]),
            nullable=False,
        )
    ),
}
POLARS_TYPES = {
    "uint64": pl.UInt64,
    "uint32": pl.UInt32,
    "int64": pl.Int64,
    "int32": pl.Int32,
    "float64": pl.Float64,
    "float32": pl.Float32,
    "bool": pl.Boolean,
    "utf8": pl.String,
    "list<uint32>": pl.List(pl.UInt32),
    "list<uint16>": pl.List(pl.UInt16),
    "list<float32>": pl.List(pl.Float32),
    "list<pose>": pl.List(pl.Struct({"id": pl.UInt32, **{c: pl.Float32 for c in ("x", "y", "z", "qx", "qy", "qz", "qw")}})),
}


def fail(message):
    print(f"check_tables: FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def declared_columns():
    """{table: [(column, type)]} from the README's generated schema section."""
    readme = (ROOT / "README.md").read_text()
    begin = readme.index("<!-- sweep-tables:begin")
    end = readme.index("<!-- sweep-tables:end -->")
    tables, current = {}, None
    for line in readme[begin:end].splitlines():
        heading = re.match(r"### `(\w+)\.parquet`", line)
        if heading:
            current = heading.group(1)
            tables[current] = []
            continue
        row = re.match(r"\| `(\w+)` \| ([\w<>]+) \|", line)
        if row and current:
            tables[current].append((row.group(1), row.group(2)))
    if set(tables) != {"trials", "rounds", "observations", "summary"}:
        fail(f"README schema section has tables {sorted(tables)}")
    return tables


def check_arrow_schema(what, schema, expected, extra=()):
    names = [f.name for f in schema if f.name not in extra]
    if names != [c for c, _ in expected]:
        fail(f"{what}: columns {names} != declared {[c for c, _ in expected]}")
    for column, kind in expected:
        got = schema.field(column).type
        if got != ARROW_TYPES[kind]:
            fail(f"{what}: column {column} is {got}, declared {kind}")


def check_polars_schema(what, frame, expected, extra=()):
    names = [c for c in frame.columns if c not in extra]
    if names != [c for c, _ in expected]:
        fail(f"{what}: columns {names} != declared {[c for c, _ in expected]}")
    for column, kind in expected:
        got = frame.schema[column]
        if got != POLARS_TYPES[kind]:
            fail(f"{what}: column {column} is {got}, declared {kind}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", type=pathlib.Path)
    parser.add_argument("--shards", type=int, default=None, help="expected shard partitions")
    args = parser.parse_args()
    out = args.dir
    declared = declared_columns()

    manifest = (out / "manifest.toml").read_text()
    total = int(re.search(r"^trials = (\d+)$", manifest, re.M).group(1))
    shards = sorted(p.name for p in (out / "trials").iterdir())
    if args.shards is not None and len(shards) != args.shards:
        fail(f"expected {args.shards} shard partitions, found {shards}")

    # pyarrow: each partitioned table as one dataset, `shard` from the directory names
    counts = {}
    for table in ("trials", "rounds"):
        dataset = ds.dataset(out / table, format="parquet", partitioning="hive")
        check_arrow_schema(f"pyarrow {table}", dataset.schema, declared[table], extra=("shard",))
        t = dataset.to_table()
        counts[table] = t.num_rows
        if table == "trials":
            ids = t.column("trial_id").to_pylist()
            if len(ids) != total or len(set(ids)) != total:
                fail(f"pyarrow trials: {len(ids)} rows, {len(set(ids))} unique ids, manifest says {total}")
            rounds_expected = sum(t.column("rounds").to_pylist())
            cells = len({i // 1_000_000 for i in ids})
    if counts["rounds"] != rounds_expected:
        fail(f"pyarrow rounds: {counts['rounds']} rows, trials say {rounds_expected}")
    recorded = (out / "observations").is_dir()
    if recorded:
        dataset = ds.dataset(out / "observations", format="parquet", partitioning="hive")
        check_arrow_schema("pyarrow observations", dataset.schema, declared["observations"], extra=("shard",))
        keys = lambda name: sorted(zip(*(ds.dataset(out / name, format="parquet", partitioning="hive").to_table(columns=["trial_id", "round"]).column(c).to_pylist() for c in ("trial_id", "round"))))
        if keys("observations") != keys("rounds"):
            fail("pyarrow observations: not exactly one row per round of the rounds table")
    summary = pq.read_table(out / "summary.parquet")
    check_arrow_schema("pyarrow summary", summary.schema, declared["summary"])
    if summary.num_rows != cells:
        fail(f"pyarrow summary: {summary.num_rows} rows for {cells} cells")
    meta = pq.read_metadata(next((out / "trials").glob("shard=*/part-*.parquet"))).metadata
    for key in (b"mogbench.version", b"mogbench.sweep", b"mogbench.sweep_hash", b"mogbench.seed", b"mogbench.git_revision"):
        if key not in meta:
            fail(f"trials parts lack the {key.decode()} metadata")

    # polars: the same, through hive-partitioned globs
    for table, expected_rows in (("trials", total), ("rounds", rounds_expected)) + ((("observations", rounds_expected),) if recorded else ()):
        frame = pl.read_parquet(str(out / table / "**" / "*.parquet"), hive_partitioning=True)
        check_polars_schema(f"polars {table}", frame, declared[table], extra=("shard",))
        if frame.height != expected_rows:
            fail(f"polars {table}: {frame.height} rows, expected {expected_rows}")
    frame = pl.read_parquet(out / "summary.parquet")
    check_polars_schema("polars summary", frame, declared["summary"])
    if frame.height != cells:
        fail(f"polars summary: {frame.height} rows for {cells} cells")

    # DuckDB, when there
    try:
        import duckdb
    except ImportError:
        duckdb = None
    if duckdb is not None:
        n = duckdb.sql(f"select count(*) from read_parquet('{out}/trials/*/*.parquet', hive_partitioning = true)").fetchone()[0]
        if n != total:
            fail(f"duckdb trials: {n} rows, expected {total}")

    print(
        f"check_tables: {out}: trials {total} rows, rounds {rounds_expected} rows{', observations as many' if recorded else ''}, summary {cells} rows in {len(shards)} shard(s); "
        f"columns and types as declared; read by pyarrow {pa.__version__}, polars {pl.__version__}" + (", duckdb" if duckdb else "")
    )


if __name__ == "__main__":
    main()
