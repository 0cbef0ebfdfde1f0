#!/usr/bin/env python3
"""Loads a recorded mogbench sweep (one run with `[record]` in its sweep file) into numpy arrays
and prints their shapes.

    python3 examples/python/load_rounds.py DIR [--check-readers]

Every OPO round of the sweep becomes one sample: the `rounds` row (the executed grasp, the
plan before `explore` perturbed it, the outcome), its trial's keys (hand, object, scenario,
protocol, target), and its `observations` row (what the strategy saw, the true poses, the
depth image, the hand's joints and tactile forces at the end of the hold). Arrays:

- `depth`: (rounds, height, width) uint16 in 0.1 mm as the table keeps it (`depth / 10_000`
  is metres), 0 where the ray hit nothing; a round without an image is all zeros. Kept as
  uint16: the `dataset` preset's 8,000 images are 307 MB so, twice that as float32
- `seen`, `truth`: (rounds, most objects, 8) float32 [id, x, y, z, qx, qy, qz, qw], NaN-padded,
  with `seen_count`, `truth_count` the real lengths
- `in_hand`: (rounds, most objects) bool, from `rounds.held`: which objects the hand held
  after the hold, by scene index (a per-object label for a count or grasp-success model)
- `grasp`, `plan`: (rounds, 4) float64 [x, y, yaw, aperture], executed and planned
- per hand: `joint_position`, `joint_effort` (its rounds, its joints) and `tactile` (its rounds,
  its links + palm), named by the files' `mogbench.hands` metadata
- outcomes: `p`, `q`, `success` (q == p) and `failure` per round

With `--check-readers` it also reads the tables with polars and Hugging Face `datasets` (as
the README shows) and checks they see the same rows. Needs pyarrow and numpy (polars and
datasets for the check).
"""

import argparse
import json
import pathlib
import sys

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.dataset as ds
import pyarrow.parquet as pq

POSE_FIELDS = ["id", "x", "y", "z", "qx", "qy", "qz", "qw"]


def table(out, name):
    return ds.dataset(out / name, format="parquet", partitioning="hive").to_table()


def in_round_order(t):
    """The rows sorted by (trial_id, round), so two tables of rounds line up row for row."""
    return t.take(pc.sort_indices(t, sort_keys=[("trial_id", "ascending"), ("round", "ascending")]))


def padded_poses(column):
    """A list<struct> column as (rows, longest list, 8) float32, NaN past each row's end."""
    column = column.combine_chunks()
    counts = pc.list_value_length(column).to_numpy(zero_copy_only=False).astype(np.int64)
    flat = pc.list_flatten(column)
    items = np.stack([flat.field(f).to_numpy(zero_copy_only=False).astype(np.float32) for f in POSE_FIELDS], axis=1) if len(flat) else np.zeros((0, 8), np.float32)
    out = np.full((len(counts), max(counts.max(initial=0), 1), 8), np.nan, dtype=np.float32)
    starts = np.concatenate([[0], np.cumsum(counts)])
    for i, n in enumerate(counts):
        out[i, :n] = items[starts[i] : starts[i] + n]
    return out, counts


def depth_images(observations):
    """(rounds, height, width) uint16 in 0.1 mm: the table's lists reshaped row-major."""
    widths = observations.column("depth_width").to_numpy()
    heights = observations.column("depth_height").to_numpy()
    recorded = widths > 0
    if not recorded.any():
        return np.zeros((len(widths), 0, 0), np.uint16)
    w, h = int(widths[recorded][0]), int(heights[recorded][0])
    if (widths[recorded] != w).any() or (heights[recorded] != h).any():
        sys.exit("load_rounds: images of more than one size; load them per size")
    flat = pc.list_flatten(observations.column("depth")).to_numpy(zero_copy_only=False)
    images = np.zeros((len(widths), h, w), np.uint16)
    images[recorded] = flat.reshape(-1, h, w)
    return images


def load(out):
    trials = table(out, "trials")
    rounds = in_round_order(table(out, "rounds"))
    observations = in_round_order(table(out, "observations"))
    if rounds.num_rows == 0:
        sys.exit(f"load_rounds: {out} has no rounds yet")
    for key in ("trial_id", "round"):
        if rounds.column(key) != observations.column(key):
            sys.exit(f"load_rounds: rounds and observations differ in {key}: not one observation per round")
    meta = pq.read_metadata(next((out / "observations").glob("shard=*/part-*.parquet"))).metadata
    hands_meta = json.loads(meta[b"mogbench.hands"])

    # each round's trial keys, by trial id
    keys = ["hand", "object", "scenario", "protocol", "target", "observation", "settings"]
    row_of_trial = {t: i for i, t in enumerate(trials.column("trial_id").to_pylist())}
    rows = pa.array([row_of_trial[t] for t in rounds.column("trial_id").to_pylist()], pa.int64())
    per_round = {k: trials.column(k).take(rows).to_numpy(zero_copy_only=False) for k in keys}
    n_objects = trials.column("n_objects").take(rows).to_numpy()

    seen, seen_count = padded_poses(observations.column("seen"))
    truth, truth_count = padded_poses(observations.column("truth"))
    in_hand = np.zeros((rounds.num_rows, max(int(n_objects.max(initial=0)), 1)), bool)
    for i, held in enumerate(rounds.column("held").to_pylist()):
        in_hand[i, held] = True
    column = lambda t, name: t.column(name).to_numpy()
    data = {
        "depth": depth_images(observations),
        "seen": seen,
        "seen_count": seen_count,
        "truth": truth,
        "truth_count": truth_count,
        "in_hand": in_hand,
        "grasp": np.stack([column(rounds, c) for c in ("x", "y", "yaw", "aperture")], axis=1),
        "plan": np.stack([column(rounds, c) for c in ("plan_x", "plan_y", "plan_yaw", "plan_aperture")], axis=1),
        "p": column(rounds, "p"),
        "q": column(rounds, "q"),
        "success": column(rounds, "q") == column(rounds, "p"),
        "failure": rounds.column("failure").to_numpy(zero_copy_only=False),
        **{k: v for k, v in per_round.items()},
    }
    # the hand's readings: one array per hand, as wide as its joint and link lists
    hands = {}
    for hand, names in hands_meta.items():
        mine = np.flatnonzero(per_round["hand"] == hand)
        if len(mine) == 0:
            continue
        take = pa.array(mine, pa.int64())
        readings = {}
        for name, width in (("joint_position", len(names["joints"])), ("joint_effort", len(names["joints"])), ("tactile", len(names["tactile"]))):
            flat = pc.list_flatten(observations.column(name).take(take)).to_numpy(zero_copy_only=False)
            readings[name] = flat.reshape(len(mine), width) if len(flat) else np.zeros((len(mine), 0), np.float32)
        hands[hand] = {"rounds": mine, "names": names, **readings}
    return data, hands


def check_readers(out, n_rounds):
    """The tables as polars and Hugging Face `datasets` read them, as the README shows."""
    import datasets
    import polars as pl

    frame = pl.read_parquet(str(out / "observations" / "**" / "*.parquet"), hive_partitioning=True)
    if frame.height != n_rounds or frame.schema["depth"] != pl.List(pl.UInt16):
        sys.exit(f"load_rounds: polars read {frame.height} rows, depth {frame.schema['depth']}")
    with_images = frame.filter(pl.col("depth_width") > 0)
    image = ()
    if with_images.height:
        first = with_images.row(0, named=True)
        image = np.asarray(first["depth"], np.uint16).reshape(first["depth_height"], first["depth_width"]).shape
    files = sorted(str(p) for p in (out / "observations").glob("shard=*/part-*.parquet"))
    datasets.disable_progress_bars()
    hf = datasets.load_dataset("parquet", data_files={"train": files}, split="train")
    if hf.num_rows != n_rounds or "seen" not in hf.features:
        sys.exit(f"load_rounds: datasets read {hf.num_rows} rows, features {list(hf.features)}")
    seen = hf[0]["seen"]
    print(f"polars {pl.__version__}: {frame.height} rows, first image {image}; datasets {datasets.__version__}: {hf.num_rows} rows, seen as {type(seen).__name__} of {len(seen)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", type=pathlib.Path)
    parser.add_argument("--check-readers", action="store_true", help="also read the tables with polars and Hugging Face datasets")
    args = parser.parse_args()
    if not any((args.dir / "observations").glob("shard=*/part-*.parquet")):
        sys.exit(f"load_rounds: {args.dir} has no observations parts: run a sweep with a [record] table into it")
    data, hands = load(args.dir)
    n = len(data["p"])
    print(f"{args.dir}: {n} rounds")
    for name, array in data.items():
        print(f"  {name:14} {str(array.dtype):8} {array.shape}")
    for hand, readings in hands.items():
        shapes = ", ".join(f"{k} {readings[k].shape}" for k in ("joint_position", "joint_effort", "tactile"))
        print(f"  {hand}: {len(readings['rounds'])} rounds; {shapes}")
    if args.check_readers:
        check_readers(args.dir, n)


if __name__ == "__main__":
    main()
