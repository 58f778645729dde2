"""The dataset directory: shards, journal, cases, features, manifest (the writers); the readers re-exported.

Layout (DESIGN section 6)::

    DIR/.cmsim-dataset           the marker: cmsim wrote this directory
    DIR/manifest.json            format and cmsim versions, resolved scenario and its hash, root seed,
                                 channels with units and rate, feature definitions, every file with
                                 its rows and SHA-256
    DIR/cases.parquet            one row per record: ids, labels, operating point, frequencies, seeds
    DIR/features.parquet         one row per record: record_id, labels, operating point, features
    DIR/records/part-NNNNN.parquet   one row per record: record_id and a list<float32> per channel
    DIR/.work/                   the journal of finished shards (resume) and their feature rows

Every file is written to a temporary name in its folder and renamed into
place; the manifest is written last, so a directory without one is
incomplete. Temporary files left by a killed run are removed on the next.

Reading is checked, and sits in the engine because it re-validates the stored
scenario: :func:`~cmsim.engine.reader.load_dataset` opens a dataset only after
:mod:`cmsim.engine.integrity` has checked it against its manifest,
:func:`~cmsim.engine.verify.verify_dataset` lists every problem,
:func:`~cmsim.engine.export.export_hdf5` writes the HDF5 file.
The manifest's schema is :mod:`cmsim.io.manifest`.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from .. import __version__
from .atomic import atomic_path, atomic_write_bytes
from .manifest import FORMAT_VERSION
from .records import write_records

__all__ = [
    "FORMAT_VERSION",
    "WORK",
    "atomic_write_bytes",
    "atomic_write_parquet",
    "clean_temporaries",
    "finalize_dataset",
    "parquet_bytes",
    "read_journal",
    "sha256_file",
    "shard_payload",
    "write_journal",
    "write_shard",
]

WORK = ".work"


def _is_object(path) -> bool:
    from .storage import ObjectPath

    return isinstance(path, ObjectPath)


def sha256_file(path) -> str:
    if _is_object(path):
        return hashlib.sha256(path.read_bytes()).hexdigest()
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def atomic_write_parquet(path: Path, table: pa.Table) -> None:
    """Write a zstd-compressed Parquet file atomically."""
    if _is_object(path):
        path.write_bytes(parquet_bytes(table))
        return
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, compression="zstd")


def parquet_bytes(table: pa.Table) -> bytes:
    """The bytes :func:`atomic_write_parquet` writes for ``table`` (to hash them before they are written)."""
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink, compression="zstd")
    return sink.getvalue().to_pybytes()


def _read_parquet(path) -> pd.DataFrame:
    if _is_object(path):
        return pq.read_table(pa.BufferReader(path.read_bytes())).to_pandas()
    return pd.read_parquet(path)


def clean_temporaries(root: Path) -> int:
    """Remove the temporaries of cmsim's own files (``.<name>.<random>.tmp`` of a name the layout owns) that
    a killed run left behind; returns how many. Any other ``.*.tmp`` file is not cmsim's and stays."""
    from .ownership import remove_owned

    return remove_owned(root, temporaries_only=True)


def shard_name(index: int) -> str:
    return f"part-{index:05d}.parquet"


def write_shard(root: Path, index: int, records, record_ids: list[str], feature_rows: list[dict]) -> dict:
    """Write one records shard and its feature rows; return the journal entry."""
    path = root / "records" / shard_name(index)
    entry = {"shard": index, "path": f"records/{shard_name(index)}", "record_ids": record_ids, "rows": len(records)}
    if records:
        write_records(path, records, record_ids)
        entry["sha256"] = sha256_file(path)
    else:
        entry["sha256"] = None
    features = pd.DataFrame(feature_rows)
    if len(features):
        atomic_write_parquet(
            root / WORK / f"features-{index:05d}.parquet", pa.Table.from_pandas(features, preserve_index=False)
        )
    return entry


def shard_payload(index: int, records, record_ids: list[str], feature_rows: list[dict]) -> dict[str, bytes]:
    """The files :func:`write_shard` writes for a shard (relative path -> bytes), built in memory."""
    from .records import records_bytes

    files = {}
    if records:
        files[f"records/{shard_name(index)}"] = records_bytes(records, record_ids)
    features = pd.DataFrame(feature_rows)
    if len(features):
        files[f"{WORK}/features-{index:05d}.parquet"] = parquet_bytes(
            pa.Table.from_pandas(features, preserve_index=False)
        )
    return files


def write_journal(root: Path, index: int, entry: dict) -> None:
    atomic_write_bytes(root / WORK / f"shard-{index:05d}.json", json.dumps(entry, sort_keys=True).encode())


def read_journal(root: Path, index: int) -> dict | None:
    """The journal entry of a finished shard whose files are intact, else None."""
    path = root / WORK / f"shard-{index:05d}.json"
    try:
        entry = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if entry.get("rows", 0) > 0:
        shard = root / entry["path"]
        if not shard.exists() or sha256_file(shard) != entry.get("sha256"):
            return None
        if not (root / WORK / f"features-{index:05d}.parquet").exists():
            return None
    return entry


def finalize_dataset(
    root: Path,
    scenario,
    cases_frame: pd.DataFrame,
    entries: list[dict],
    channels: list[str],
    units: dict,
    samples: int,
    feature_definitions: dict,
    failures: list[dict],
    population: dict | None = None,
) -> dict:
    """Write cases.parquet, features.parquet and, last, manifest.json (in a directory claimed by
    :func:`cmsim.io.ownership.claim_directory`, which wrote the marker first); ``population``: the
    distributions of a fleet's units, stored as the manifest's ``population``."""
    from .mesh_tables import TABLE_VERSIONS  # the tables' code, only where a dataset is written

    done = {rid for e in entries for rid in e["record_ids"]}
    cases_frame = cases_frame[cases_frame["record_id"].isin(done)].sort_values("record_id").reset_index(drop=True)
    atomic_write_parquet(root / "cases.parquet", pa.Table.from_pandas(cases_frame, preserve_index=False))
    parts = [root / WORK / f"features-{e['shard']:05d}.parquet" for e in entries if e["rows"] > 0]
    feats = (
        pd.concat([_read_parquet(p) for p in parts], ignore_index=True) if parts else pd.DataFrame({"record_id": []})
    )
    label_cols = [c for c in cases_frame.columns if c not in ("case_uid", "root_seed")]
    feats = cases_frame[label_cols].merge(feats, on="record_id", how="inner").sort_values("record_id")
    atomic_write_parquet(
        root / "features.parquet", pa.Table.from_pandas(feats.reset_index(drop=True), preserve_index=False)
    )
    manifest = {
        "format_version": FORMAT_VERSION,
        "cmsim_version": __version__,
        "table_versions": TABLE_VERSIONS,
        "name": scenario.name,
        "scenario": scenario.resolved,
        "scenario_hash": scenario.hash,
        "root_seed": scenario.seed,
        "sample_rate_hz": scenario.sample_rate_hz,
        "samples_per_record": samples,
        "channels": [{"name": c, "unit": units[c]} for c in channels],
        "feature_definitions": feature_definitions,
        "records": len(cases_frame),
        "shards": [{"path": e["path"], "rows": e["rows"], "sha256": e["sha256"]} for e in entries if e["rows"] > 0],
        "files": {
            name: {"rows": rows, "sha256": sha256_file(root / name)}
            for name, rows in (("cases.parquet", len(cases_frame)), ("features.parquet", len(feats)))
        },
        "failures": failures,
        **({"population": population} if population is not None else {}),
    }
    from .card import write_card

    write_card(root, manifest, _read_parquet(root / "features.parquet"))  # the card, before the manifest
    atomic_write_bytes(root / "manifest.json", json.dumps(manifest, indent=2, sort_keys=True).encode())
    return manifest
