"""Every check of a dataset directory against what its manifest promises.

:func:`inspect_dataset` is the one pass that both ``cmsim verify`` and the
checked reader (:func:`cmsim.engine.reader.load_dataset`) run. It checks, each
problem one line:

- the marker, and that the directory holds nothing cmsim did not write
  (:func:`cmsim.io.layout.foreign_entries`) and no records shard the
  manifest does not list;
- the manifest: JSON, every key of :mod:`cmsim.io.manifest` with its type,
  the format version;
- the stored scenario: its SHA-256 (canonical JSON, as ``Scenario.hash``)
  is ``scenario_hash``; it validates (:func:`~cmsim.engine.scenario.scenario_from_mapping`)
  to itself; name, seed, sample rate, samples per record
  (``round(duration_s * sample_rate_hz)``) and channel list agree with it;
- cases.parquet and features.parquet: SHA-256 and rows as listed, readable,
  the columns the commands use, unique record ids, the same ids in both,
  the labels of features.parquet those of cases.parquet, finite numbers;
- the card's split files (:func:`cmsim.io.card.card_problems`): each holds
  exactly the rows of its split of features.parquet;
- every records shard: present, SHA-256 and rows as listed, readable, the
  manifest's channels as ``list<float32>`` columns, schema metadata
  ``cmsim.sample_rate_hz`` and ``cmsim.units`` as in the manifest, record ids
  unique across shards and the same set as cases.parquet, their sum the
  manifest's ``records``; with ``decode_records``, every record holding
  ``samples_per_record`` finite samples of every channel.

Every byte that is checked is read once, hashed and parsed from memory, so
what is parsed is what was hashed.
"""

from __future__ import annotations

import copy
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from ..errors import InputError
from ..io import layout
from ..io.card import card_problems
from ..io.manifest import REQUIRED_FILES, canonical_hash, parse_manifest
from ..io.plainfile import FileProblem, read_plain_file, sha256_bytes
from ..io.storage import as_location
from .channels import expand_channels
from .scenario import scenario_from_mapping

__all__ = ["CASES_COLUMNS", "FREQUENCY_COLUMNS", "Inspection", "channel_values", "inspect_dataset", "shown"]

#: columns of cases.parquet the reading commands use (name -> "text" or "number")
CASES_COLUMNS = {
    "record_id": "text",
    "case_id": "text",
    "group_id": "text",
    "repeat": "number",
    "split": "text",
    "fault_type": "text",
    "torque_nm": "number",
    "speed_rpm": "number",
    "cage_slip_mean": "number",
}
#: the input shaft's and the first mesh's frequency columns: the seed's transmission's, or a train's (any names)
FREQUENCY_COLUMNS = (("shaft1_hz", "gmf_hz"), (re.compile(r"shaft_.+_hz"), re.compile(r"gmf_.+_hz")))
#: columns of cases.parquet that features.parquet does not repeat
NOT_REPEATED = ("case_uid", "root_seed")
#: largest manifest read [bytes]
MANIFEST_LIMIT_BYTES = 256 * 2**20
#: foreign entries listed one per line; the rest are counted
MAX_FOREIGN_LISTED = 20
#: a records shard's file name (the layout's ``records/part-NNNNN.parquet``)
_SHARD_FILE = re.compile(r"part-\d{5}\.parquet")


@dataclass
class Inspection:
    """What :func:`inspect_dataset` found: the problems, and what it read (for the reader)."""

    root: Path
    problems: list[str] = field(default_factory=list)
    manifest: dict | None = None
    cases: pd.DataFrame | None = None
    features: pd.DataFrame | None = None
    #: shard path -> its record ids, in file order
    shard_ids: dict[str, list[str]] = field(default_factory=dict)


def shown(text: str) -> str:
    """A name from disk for a one-line message: as it is, or JSON-quoted if it holds control
    characters or leading / trailing blanks."""
    return text if text and text.isprintable() and text.strip() == text else json.dumps(text)


def _short(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 160 else text[:157] + "..."


def inspect_dataset(path, *, decode_records: bool = True, storage_options: dict | None = None) -> Inspection:
    """Check the dataset directory ``path`` (see the module doc); problems in ``Inspection.problems``.

    ``path`` may be an fsspec URL (``s3://bucket/prefix``; :func:`cmsim.io.storage.as_location`, with
    ``storage_options``). Raises :class:`~cmsim.errors.InputError` only when ``path`` is no dataset at
    all: not a directory, or no ``manifest.json`` (generation never finished).
    """
    root = as_location(path, storage_options)
    if not root.is_dir():
        raise InputError("dataset", f"'{path}' is not a directory; allowed: a dataset directory")
    if not (root / layout.MANIFEST).exists() and not (root / layout.MANIFEST).is_symlink():
        raise InputError(
            "dataset", f"'{path}' is not a complete cmsim dataset (no {layout.MANIFEST}; a generation not finished?)"
        )
    out = Inspection(root)
    problems = out.problems
    _guarded(problems, "dataset directory", _check_layout, root, problems)
    try:
        raw = read_plain_file(root / layout.MANIFEST, MANIFEST_LIMIT_BYTES)
    except FileProblem as exc:
        problems.append(f"{layout.MANIFEST}: {exc}")
        return out
    manifest, found, bad = parse_manifest(raw)
    problems.extend(found)
    if manifest is None or "format_version" in bad:
        return out
    out.manifest = manifest
    if "shards" not in bad:
        _guarded(problems, layout.RECORDS, _check_unlisted_shards, root, manifest, problems)
    _guarded(problems, f"{layout.MANIFEST} scenario", _check_scenario, manifest, bad, problems)
    if "files" not in bad:
        files = manifest["files"]
        out.cases = _guarded(problems, layout.CASES, _read_table, root, layout.CASES, files[layout.CASES], problems)
        out.features = _guarded(
            problems, layout.FEATURES, _read_table, root, layout.FEATURES, files[layout.FEATURES], problems
        )
        for name in manifest["files"]:
            if name not in REQUIRED_FILES:
                _guarded(problems, layout.MANIFEST, _check_extra_file, root, name, manifest["files"][name], problems)
    if out.cases is not None and not _guarded(problems, layout.CASES, _check_cases, out.cases, problems):
        out.cases = None
    if out.cases is not None and "records" not in bad and len(out.cases) != manifest["records"]:
        problems.append(
            f"{layout.CASES}: {len(out.cases)} records, the manifest's 'records' says {manifest['records']}"
        )
    if out.cases is not None and out.features is not None:
        _guarded(problems, layout.FEATURES, _check_features, out.cases, out.features, problems)
    if out.features is not None:
        problems.extend(_guarded(problems, layout.CARD, card_problems, root, out.features) or [])
    if not ({"shards", "channels", "sample_rate_hz", "samples_per_record"} & bad):
        _guarded(problems, layout.RECORDS, _check_shards, root, manifest, out, decode_records)
        rows = sum(s["rows"] for s in manifest["shards"])
        if "records" not in bad and rows != manifest["records"]:
            problems.append(
                f"{layout.MANIFEST}: the shards listed hold {rows} records, its 'records' says {manifest['records']}"
            )
    return out


def _guarded(problems: list[str], what: str, check, *args):
    """``check(*args)``; whatever it trips on in untrusted content becomes one more problem line (and None)."""
    try:
        return check(*args)
    except Exception as exc:  # noqa: BLE001 - damaged content may break a parser in any way; report, never raise
        problems.append(f"{what}: could not be checked ({type(exc).__name__}: {_short(exc)})")
        return None


# -- the directory ------------------------------------------------------------------------------------------


def _check_layout(root: Path, problems: list[str]) -> None:
    if not layout.is_marked(root):
        problems.append(f"{layout.MARKER}: missing; cmsim writes this marker first in every dataset directory")
        return
    foreign = layout.foreign_entries(root)
    for rel in foreign[:MAX_FOREIGN_LISTED]:
        entry = root / rel.rstrip("/")
        if entry.is_symlink():
            what = "a symbolic link; a dataset holds no links"
        elif rel.endswith("/"):
            what = "a folder cmsim does not write"
        else:
            what = "not a file cmsim writes (not in the dataset layout)"
        problems.append(f"{shown(rel)}: {what}")
    if len(foreign) > MAX_FOREIGN_LISTED:
        problems.append(f"and {len(foreign) - MAX_FOREIGN_LISTED} more entries cmsim does not write")


def _check_unlisted_shards(root: Path, manifest: dict, problems: list[str]) -> None:
    folder = root / layout.RECORDS
    if folder.is_symlink() or not folder.is_dir():
        return
    listed = {s["path"] for s in manifest["shards"]}
    for entry in sorted(folder.iterdir()):
        rel = f"{layout.RECORDS}/{entry.name}"
        if rel not in listed and _SHARD_FILE.fullmatch(entry.name):
            problems.append(f"{shown(rel)}: present but not listed in the manifest")


# -- the manifest and its scenario ----------------------------------------------------------------------------


def _check_scenario(manifest: dict, bad: set[str], problems: list[str]) -> None:
    m = layout.MANIFEST
    if {"scenario", "scenario_hash"} & bad:
        return
    stored = canonical_hash(manifest["scenario"])
    if stored != manifest["scenario_hash"]:
        problems.append(f"{m}: 'scenario_hash' is not the SHA-256 of the stored scenario")
    try:
        scenario = scenario_from_mapping(copy.deepcopy(manifest["scenario"]), source=f"{m} scenario")
    except InputError as exc:
        problems.append(f"{m}: the stored scenario is not valid: {_short(exc)}")
        return
    except Exception as exc:  # noqa: BLE001 - hostile content must end in a problem line, whatever it breaks
        problems.append(f"{m}: the stored scenario is not valid: {type(exc).__name__}: {_short(exc)}")
        return
    if scenario.hash != stored:
        problems.append(f"{m}: the stored scenario is not the resolved scenario it validates to (it was edited)")
    for key, expected in (
        ("name", scenario.name),
        ("root_seed", scenario.seed),
        ("sample_rate_hz", scenario.sample_rate_hz),
        ("samples_per_record", round(scenario.duration_s * scenario.sample_rate_hz)),
    ):
        if key not in bad and manifest[key] != expected:
            problems.append(f"{m}: '{key}' is {manifest[key]!r}, the stored scenario gives {expected!r}")
    if "channels" not in bad:
        names = [c["name"] for c in manifest["channels"]]
        lacking = []
        for group in scenario.channels:
            try:
                expand_channels([group], names, scenario.catalogue)
            except InputError:
                lacking.append(group)
        if lacking:
            problems.append(
                f"{m}: 'channels' lack channels of {', '.join(lacking)}, which the stored scenario's "
                "record.channels names"
            )
            return
        expected = expand_channels(scenario.channels, names, scenario.catalogue)
        if expected != names:
            problems.append(
                f"{m}: 'channels' are {', '.join(names)}; the stored scenario's record.channels give "
                f"{', '.join(expected)}"
            )


# -- cases.parquet and features.parquet -------------------------------------------------------------------------


def _read_table(root: Path, name: str, entry: dict, problems: list[str]) -> pd.DataFrame | None:
    try:
        data = read_plain_file(root / name)
    except FileProblem as exc:
        problems.append(f"{name}: {exc}")
        return None
    if sha256_bytes(data) != entry["sha256"]:
        problems.append(f"{name}: SHA-256 differs from the manifest")
        return None
    try:
        frame = pq.read_table(pa.BufferReader(data)).to_pandas()
    except Exception as exc:  # noqa: BLE001 - any failure to parse the bytes is damage, reported in one line
        problems.append(f"{name}: unreadable as Parquet ({_short(exc)})")
        return None
    if len(frame) != entry["rows"]:
        problems.append(f"{name}: {len(frame)} rows, the manifest says {entry['rows']}")
    return frame


def _check_extra_file(root: Path, name: str, entry: dict, problems: list[str]) -> None:
    if "/" in name or "\\" in name or name.startswith(".") or not name.isprintable():
        problems.append(
            f"{layout.MANIFEST}: 'files' lists {json.dumps(name)}, not a file name of the dataset directory"
        )
        return
    try:
        data = read_plain_file(root / name)
    except FileProblem as exc:
        problems.append(f"{shown(name)}: {exc}")
        return
    if sha256_bytes(data) != entry["sha256"]:
        problems.append(f"{shown(name)}: SHA-256 differs from the manifest")


def _ids_problem(frame: pd.DataFrame, name: str) -> str | None:
    if "record_id" not in frame:
        return f"{name}: column 'record_id' is missing"
    ids = frame["record_id"]
    if ids.isna().any() or not all(isinstance(v, str) for v in ids):
        return f"{name}: 'record_id' holds values that are not strings"
    if not ids.is_unique:
        twice = ids[ids.duplicated()].iloc[0]
        return f"{name}: record {shown(twice)} appears more than once"
    return None


def _check_cases(cases: pd.DataFrame, problems: list[str]) -> bool:
    """Problems of cases.parquet on its own; False if the reading commands cannot use it."""
    problem = _ids_problem(cases, layout.CASES)
    if problem:
        problems.append(problem)
        return False
    usable = True
    (shaft, gmf), (shaft_train, gmf_train) = FREQUENCY_COLUMNS
    required = dict(CASES_COLUMNS)
    train = next((c for c in cases.columns if isinstance(c, str) and shaft_train.fullmatch(c)), None)
    mesh = next((c for c in cases.columns if isinstance(c, str) and gmf_train.fullmatch(c)), None)
    if shaft in cases or gmf in cases or train is None or mesh is None:
        required.update({shaft: "number", gmf: "number"})
    else:
        required.update({train: "number", mesh: "number"})
    for column, kind in required.items():
        if column not in cases:
            problems.append(f"{layout.CASES}: column '{column}' is missing")
            usable = False
        elif kind == "number" and not (
            pd.api.types.is_numeric_dtype(cases[column]) and not pd.api.types.is_bool_dtype(cases[column])
        ):
            problems.append(f"{layout.CASES}: column '{column}' is not numeric")
            usable = False
    numeric = cases.select_dtypes("number")
    if len(numeric.columns) and not np.isfinite(numeric.to_numpy(dtype=float)).all():
        bad = [c for c in numeric if not np.isfinite(numeric[c].to_numpy(dtype=float)).all()]
        problems.append(f"{layout.CASES}: non-finite values in {', '.join(bad[:5])}")
    return usable


def _check_features(cases: pd.DataFrame, features: pd.DataFrame, problems: list[str]) -> None:
    name = layout.FEATURES
    problem = _ids_problem(features, name)
    if problem:
        problems.append(problem)
        return
    have, want = set(features["record_id"]), set(cases["record_id"])
    if have != want:
        problems.append(
            f"{name}: record ids differ from {layout.CASES} ({len(want - have)} of its records missing, "
            f"{len(have - want)} not in it)"
        )
        return
    labels = [c for c in cases.columns if c not in NOT_REPEATED]
    missing = [c for c in labels if c not in features]
    if missing:
        problems.append(f"{name}: label columns of {layout.CASES} missing: {', '.join(missing[:5])}")
    else:
        a = cases[labels].sort_values("record_id").reset_index(drop=True)
        b = features[labels].sort_values("record_id").reset_index(drop=True)
        differ = [c for c in labels if not a[c].equals(b[c])]
        if differ:
            problems.append(f"{name}: labels differ from {layout.CASES} in {', '.join(differ[:5])}")
    numeric = features.select_dtypes("number")
    values = numeric.to_numpy(dtype=float)
    if values.size and not np.isfinite(values).all():
        bad = [c for c in numeric if not np.isfinite(numeric[c].to_numpy(dtype=float)).all()]
        problems.append(f"{name}: non-finite values in {', '.join(bad[:5])}")


# -- the records shards --------------------------------------------------------------------------------------------


def channel_values(column: pa.ChunkedArray | pa.Array, rows: int, samples: int) -> np.ndarray:
    """The ``list<float32>`` column of ``rows`` records as an array (rows, samples) float32.

    Raises ValueError (its text the problem) unless every record holds exactly
    ``samples`` finite values.
    """
    arr = column.combine_chunks() if isinstance(column, pa.ChunkedArray) else column
    if not (pa.types.is_list(arr.type) and arr.type.value_type == pa.float32()):
        raise ValueError(f"is {arr.type}, expected list<float32>")
    if len(arr) != rows or arr.null_count:
        raise ValueError("has missing records")
    lengths = pc.list_value_length(arr).to_numpy(zero_copy_only=False)
    if len(lengths) and not (lengths == samples).all():
        raise ValueError(f"has records of {int(lengths[lengths != samples][0])} samples; the manifest says {samples}")
    flat = arr.flatten()
    if flat.null_count:
        raise ValueError("has missing samples")
    values = flat.to_numpy(zero_copy_only=False).reshape(rows, samples)
    if not np.isfinite(values).all():
        raise ValueError("has non-finite values")
    return values


def _metadata_problem(schema: pa.Schema, manifest: dict) -> str | None:
    meta = schema.metadata or {}
    try:
        fs = float(meta[b"cmsim.sample_rate_hz"])
        units = json.loads(meta[b"cmsim.units"])
    except (KeyError, ValueError, TypeError, UnicodeDecodeError, RecursionError):
        return "schema metadata 'cmsim.sample_rate_hz' / 'cmsim.units' missing or unreadable"
    if not math.isfinite(fs) or fs != float(manifest["sample_rate_hz"]):
        return f"sample rate {fs:g} Hz in its metadata, the manifest says {float(manifest['sample_rate_hz']):g} Hz"
    expected = {c["name"]: c["unit"] for c in manifest["channels"]}
    if not isinstance(units, dict) or {k: units.get(k) for k in expected} != expected:
        return "channel units in its metadata differ from the manifest's"
    return None


def _shard_problem(root: Path, entry: dict, manifest: dict, decode: bool, ids_out: list[str]) -> str | None:
    try:
        data = read_plain_file(root / entry["path"])
    except FileProblem as exc:
        return str(exc)
    if sha256_bytes(data) != entry["sha256"]:
        return "SHA-256 differs from the manifest"
    channels = [c["name"] for c in manifest["channels"]]
    try:
        pf = pq.ParquetFile(pa.BufferReader(data))
        schema = pf.schema_arrow
        rows = pf.metadata.num_rows
    except Exception as exc:  # noqa: BLE001 - any failure to parse the bytes is damage, reported in one line
        return f"unreadable as Parquet ({_short(exc)})"
    if rows != entry["rows"]:
        return f"{rows} rows, the manifest says {entry['rows']}"
    if schema.names != ["record_id", *channels]:
        missing = [c for c in channels if c not in schema.names]
        extra = [c for c in schema.names if c != "record_id" and c not in channels]
        return (
            f"columns differ from the manifest's channels (missing: {', '.join(missing) or 'none'}; "
            f"not in the manifest: {', '.join(extra) or 'none'})"
        )
    problem = _metadata_problem(schema, manifest)
    if problem:
        return problem
    try:
        ids_col = pf.read(columns=["record_id"]).column(0)
    except Exception as exc:  # noqa: BLE001 - any failure to parse the bytes is damage, reported in one line
        return f"unreadable as Parquet ({_short(exc)})"
    if not pa.types.is_string(ids_col.type) or ids_col.null_count:
        return "'record_id' is not a column of strings"
    ids = ids_col.to_pylist()
    ids_out.extend(ids)
    if decode:
        samples = manifest["samples_per_record"]
        for c in channels:
            try:
                channel_values(pf.read(columns=[c]).column(0), rows, samples)
            except ValueError as exc:
                return f"channel '{c}' {exc}"
            except Exception as exc:  # noqa: BLE001 - any failure to parse the bytes is damage, reported in one line
                return f"channel '{c}' unreadable ({_short(exc)})"
    return None


def _check_shards(root: Path, manifest: dict, out: Inspection, decode: bool) -> None:
    if (root / layout.RECORDS).is_symlink():
        return  # reported as foreign; nothing is read through a link
    owner: dict[str, str] = {}
    for entry in manifest["shards"]:
        ids: list[str] = []
        problem = _shard_problem(root, entry, manifest, decode, ids)
        if problem:
            out.problems.append(f"{entry['path']}: {problem}")
            if not ids:
                continue
        out.shard_ids[entry["path"]] = ids
        twice = [r for r in ids if r in owner]
        if len(set(ids)) != len(ids):
            out.problems.append(f"{entry['path']}: holds a record more than once")
        elif twice:
            out.problems.append(
                f"{entry['path']}: {len(twice)} records also in {owner[twice[0]]} (first {shown(twice[0])})"
            )
        owner.update((r, entry["path"]) for r in ids)
    if out.cases is not None and len(out.shard_ids) == len(manifest["shards"]):
        want, have = set(out.cases["record_id"]), set(owner)
        if want != have:
            out.problems.append(
                f"records shards: record ids differ from {layout.CASES} "
                f"({len(want - have)} records without a shard, {len(have - want)} not in {layout.CASES})"
            )
