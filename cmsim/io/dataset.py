"""The dataset directory: shards, journal, cases, features, manifest; readers, verification, HDF5 export.

Layout (DESIGN section 6)::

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
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from .. import __version__
from ..errors import InputError
from .atomic import atomic_path, atomic_write_bytes
from .records import write_records

__all__ = [
    "FORMAT_VERSION",
    "Dataset",
    "load_dataset",
    "sha256_file",
    "write_shard",
    "write_journal",
    "read_journal",
    "finalize_dataset",
    "verify_dataset",
    "export_hdf5",
    "clean_temporaries",
    "atomic_write_bytes",
    "atomic_write_parquet",
]

FORMAT_VERSION = 1
WORK = ".work"


def sha256_file(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def atomic_write_parquet(path: Path, table: pa.Table) -> None:
    """Write a zstd-compressed Parquet file atomically."""
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, compression="zstd")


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
) -> dict:
    """Write cases.parquet, features.parquet and, last, manifest.json."""
    done = {rid for e in entries for rid in e["record_ids"]}
    cases_frame = cases_frame[cases_frame["record_id"].isin(done)].sort_values("record_id").reset_index(drop=True)
    atomic_write_parquet(root / "cases.parquet", pa.Table.from_pandas(cases_frame, preserve_index=False))
    parts = [root / WORK / f"features-{e['shard']:05d}.parquet" for e in entries if e["rows"] > 0]
    feats = (
        pd.concat([pd.read_parquet(p) for p in parts], ignore_index=True) if parts else pd.DataFrame({"record_id": []})
    )
    label_cols = [c for c in cases_frame.columns if c not in ("case_uid", "root_seed")]
    feats = cases_frame[label_cols].merge(feats, on="record_id", how="inner").sort_values("record_id")
    atomic_write_parquet(
        root / "features.parquet", pa.Table.from_pandas(feats.reset_index(drop=True), preserve_index=False)
    )
    manifest = {
        "format_version": FORMAT_VERSION,
        "cmsim_version": __version__,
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
    }
    atomic_write_bytes(root / "manifest.json", json.dumps(manifest, indent=2, sort_keys=True).encode())
    return manifest


@dataclass(frozen=True, eq=False)
class Dataset:
    """A dataset directory opened for reading."""

    path: Path
    manifest: dict

    @property
    def cases(self) -> pd.DataFrame:
        return pd.read_parquet(self.path / "cases.parquet")

    @property
    def features(self) -> pd.DataFrame:
        return pd.read_parquet(self.path / "features.parquet")

    @property
    def channels(self) -> list[str]:
        return [c["name"] for c in self.manifest["channels"]]

    @property
    def sample_rate_hz(self) -> float:
        return float(self.manifest["sample_rate_hz"])

    def shard_paths(self) -> list[Path]:
        return [self.path / s["path"] for s in self.manifest["shards"]]

    def iter_records(self, channels: list[str] | None = None):
        """(record_ids, {channel: array (rows, samples)}) for each shard in turn."""
        cols = channels or self.channels
        for path in self.shard_paths():
            table = pq.read_table(path, columns=["record_id", *cols])
            ids = table.column("record_id").to_pylist()
            arrays = {}
            for c in cols:
                col = table.column(c).combine_chunks()
                arrays[c] = col.values.to_numpy(zero_copy_only=False).reshape(len(ids), -1)
            yield ids, arrays

    def channel(self, name: str) -> tuple[list[str], np.ndarray]:
        """All records of one channel: (record ids, array (records, samples) float32)."""
        ids, parts = [], []
        for rid, arrays in self.iter_records([name]):
            ids.extend(rid)
            parts.append(arrays[name])
        return ids, np.concatenate(parts) if parts else np.empty((0, self.manifest["samples_per_record"]))


def load_dataset(path) -> Dataset:
    """Open a dataset directory (it must be complete: a manifest exists)."""
    root = Path(path)
    try:
        manifest = json.loads((root / "manifest.json").read_text())
    except FileNotFoundError:
        raise InputError("dataset", f"'{path}' is not a complete cmsim dataset (no manifest.json)") from None
    except (OSError, ValueError) as exc:
        raise InputError("dataset", f"cannot read the manifest of '{path}': {exc}") from None
    if manifest.get("format_version") != FORMAT_VERSION:
        raise InputError(
            "dataset", f"format version {manifest.get('format_version')!r} is not supported; allowed: {FORMAT_VERSION}"
        )
    return Dataset(root, manifest)


def verify_dataset(path) -> list[str]:
    """Problems found: hashes, row counts, schema, non-finite values. Empty when all is well."""
    try:
        ds = load_dataset(path)
    except InputError as exc:
        return [str(exc)]
    problems = []
    for s in ds.manifest["shards"]:
        p = ds.path / s["path"]
        if not p.exists():
            problems.append(f"{s['path']}: missing")
            continue
        if sha256_file(p) != s["sha256"]:
            problems.append(f"{s['path']}: SHA-256 differs from the manifest")
            continue
        try:
            meta = pq.read_metadata(p)
            table = pq.read_table(p)
        except (OSError, pa.ArrowInvalid) as exc:
            problems.append(f"{s['path']}: unreadable ({exc})")
            continue
        if meta.num_rows != s["rows"]:
            problems.append(f"{s['path']}: {meta.num_rows} rows, the manifest says {s['rows']}")
        missing = [c for c in ds.channels if c not in table.column_names]
        if missing:
            problems.append(f"{s['path']}: missing channels {', '.join(missing)}")
        for c in ds.channels:
            if c in table.column_names:
                values = table.column(c).combine_chunks().values.to_numpy(zero_copy_only=False)
                if not np.all(np.isfinite(values)):
                    problems.append(f"{s['path']}: non-finite values in {c}")
                if len(values) != s["rows"] * ds.manifest["samples_per_record"]:
                    problems.append(
                        f"{s['path']}: {c} does not hold {ds.manifest['samples_per_record']} samples per record"
                    )
    for name, info in ds.manifest["files"].items():
        p = ds.path / name
        if not p.exists() or sha256_file(p) != info["sha256"]:
            problems.append(f"{name}: missing or its SHA-256 differs from the manifest")
    if not problems:
        feats = ds.features
        numeric = feats.select_dtypes("number")
        if not np.all(np.isfinite(numeric.to_numpy(dtype=float))):
            bad = [c for c in numeric if not np.all(np.isfinite(numeric[c]))]
            problems.append(f"features.parquet: non-finite values in {', '.join(bad[:5])}")
        if len(feats) != ds.manifest["records"]:
            problems.append("features.parquet: row count differs from the manifest")
    return problems


def export_hdf5(path, out) -> Path:
    """One HDF5 file: a dataset per channel (records x samples, chunked, gzip), labels alongside.

    h5py and MATLAB (h5read) read it; string labels are stored as UTF-8
    variable-length strings, numbers as float64 / int64 columns under /cases.
    """
    import h5py

    ds = load_dataset(path)
    out = Path(out)
    cases = ds.cases.sort_values("record_id").reset_index(drop=True)
    n = len(cases)
    samples = ds.manifest["samples_per_record"]
    with atomic_path(out, field="--output") as tmp, h5py.File(tmp, "w") as h5:
        h5.attrs["sample_rate_hz"] = ds.sample_rate_hz
        h5.attrs["scenario_hash"] = ds.manifest["scenario_hash"]
        h5.attrs["name"] = ds.manifest["name"]
        index = {rid: i for i, rid in enumerate(cases["record_id"])}
        chans = {}
        for c in ds.manifest["channels"]:
            d = h5.create_dataset(
                f"channels/{c['name']}",
                shape=(n, samples),
                dtype="f4",
                chunks=(1, min(samples, 65536)),
                compression="gzip",
                compression_opts=4,
            )
            d.attrs["unit"] = c["unit"]
            chans[c["name"]] = d
        for ids, arrays in ds.iter_records():
            rows = [index[r] for r in ids]
            for name, values in arrays.items():
                for row, v in zip(rows, values):
                    chans[name][row] = v
        grp = h5.create_group("cases")
        for col in cases.columns:
            values = cases[col]
            if values.dtype == object or pd.api.types.is_string_dtype(values):
                grp.create_dataset(
                    col, data=values.astype(str).to_numpy(dtype=object), dtype=h5py.string_dtype("utf-8")
                )
            elif values.dtype == bool:
                grp.create_dataset(col, data=values.to_numpy(dtype=np.int8))
            else:
                grp.create_dataset(col, data=values.to_numpy(dtype=float if values.dtype.kind == "f" else np.int64))
    return out
