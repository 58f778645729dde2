"""Recompute the features of a finished dataset from its records (``cmsim features DIR``)."""

from __future__ import annotations

import copy
import json

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from ..dynamics.record import Record
from ..io.card import write_card
from ..io.dataset import atomic_write_bytes, parquet_bytes
from ..io.layout import FEATURES, MANIFEST
from ..io.plainfile import sha256_bytes
from .case_run import case_features
from .reader import load_dataset
from .scenario import scenario_from_mapping

__all__ = ["recompute_features"]


def recompute_features(path) -> int:
    """Rewrite features.parquet and the manifest's entry for it; returns the number of records.

    The dataset is checked first (:func:`~cmsim.engine.reader.load_dataset`) and every shard
    again before its records are used, so a damaged dataset is refused before anything
    is written. Then features.parquet and, last, manifest.json are each replaced atomically.
    """
    ds = load_dataset(path)
    scenario = scenario_from_mapping(copy.deepcopy(ds.manifest["scenario"]))
    cases = ds.cases
    by_id = cases.set_index("record_id")
    units = ds.units
    rows = []
    for ids, arrays in ds.iter_records():
        for i, rid in enumerate(ids):
            rec = Record(ds.sample_rate_hz, {c: a[i] for c, a in arrays.items()}, units)
            c = by_id.loc[rid]
            params = {"speed_rpm": float(c["speed_rpm"]), "cage_slip_mean": float(c["cage_slip_mean"])}
            rows.append({"record_id": rid, **case_features(rec, scenario, params)})
    feats = pd.DataFrame(rows)
    labels = cases.drop(columns=["case_uid", "root_seed"], errors="ignore")
    out = labels.merge(feats, on="record_id", how="inner").sort_values("record_id").reset_index(drop=True)
    data = parquet_bytes(pa.Table.from_pandas(out, preserve_index=False))
    manifest = copy.deepcopy(ds.manifest)
    manifest["files"][FEATURES] = {"rows": len(out), "sha256": sha256_bytes(data)}
    atomic_write_bytes(ds.path / FEATURES, data)
    write_card(ds.path, manifest, pq.read_table(pa.BufferReader(data)).to_pandas())  # its split files follow
    atomic_write_bytes(ds.path / MANIFEST, json.dumps(manifest, indent=2, sort_keys=True).encode())
    return len(out)
