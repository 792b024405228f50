"""Reads a btcs run's histories.parquet with pandas (pyarrow) and polars and checks every value
against the histories.csv of the same scenario, bit for bit; prints the units.

    btcs simulate SCENARIO --out A --format parquet
    btcs simulate SCENARIO --out B
    python bench/parquet/read_back.py A B        # needs pandas, pyarrow, polars
"""
import json
import sys

import pandas as pd
import polars as pl
import pyarrow.parquet as pq

parquet_dir, csv_dir = sys.argv[1], sys.argv[2]
path = f"{parquet_dir}/histories.parquet"
frame = pd.read_parquet(path)
polar = pl.read_parquet(path)
# float_precision="round_trip": the CSV holds shortest round-trip decimals of the same f64s.
csv = pd.read_csv(f"{csv_dir}/histories.csv", float_precision="round_trip")
assert list(frame.columns) == list(csv.columns) == polar.columns, (frame.columns, csv.columns)
assert frame.shape == csv.shape == polar.shape, (frame.shape, csv.shape, polar.shape)
for c in csv.columns:
    assert (frame[c].to_numpy() == csv[c].to_numpy()).all(), c
    assert (polar[c].to_numpy() == csv[c].to_numpy()).all(), c
units = json.loads(pq.read_metadata(path).metadata[b"btcs.units"])
print(f"{path}: {frame.shape[0]} rows x {frame.shape[1]} columns, identical to the CSV in pandas and polars")
print("units:", units)
