"""The dataset card: ``README.md`` of a dataset directory, in the Hugging Face datasets card format.

The card's YAML front matter names two configurations that the ``datasets``
package (``datasets.load_dataset(DIR)``) and a dataset hub read with no glue:

- ``features`` (the default): one row per record, labels, operating point and
  features, one Parquet file per value of the ``split`` column
  (``features-<split>.parquet``, the rows of ``features.parquet`` of that
  split, in its order);
- ``records``: the records shards ``records/part-*.parquet`` (``record_id`` and
  one ``list<float32>`` column per channel), one split ``full``: a shard holds
  records of every split; a record's split is the ``split`` of its
  ``record_id`` in the features.

The body describes the scenario, the channels, the labels and the features
with their units, and the cmsim version that wrote the dataset. The card and
the split files are derived from ``manifest.json`` and ``features.parquet``:
they are written just before the manifest (so a complete dataset has its
card), are not listed in it (``cmsim card DIR`` rewrites them without
touching it), and ``cmsim verify`` checks that the split files hold exactly
the rows of their split. YAML is written by hand: every string is a JSON
string, which YAML reads as the same string.
"""

from __future__ import annotations

import io
import json
import re
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from .atomic import atomic_write_bytes
from .layout import CARD, SPLIT_FILE

__all__ = [
    "CARD",
    "DEFAULT_LICENSE",
    "RECORDS_SPLIT",
    "card_problems",
    "card_text",
    "split_file_name",
    "split_frames",
    "write_card",
]

#: the licence of a card no one gave one (the Hugging Face identifier of an unstated licence)
DEFAULT_LICENSE = "unknown"
#: the one split of the ``records`` configuration
RECORDS_SPLIT = "full"
#: a split name the card can give a file of its own (the Hugging Face split names ``\w+``, lower case)
SPLIT_NAME = re.compile(r"[a-z][a-z0-9_]*")
_LICENSE_LINE = re.compile(r"^license: (?P<value>.+)$", re.MULTILINE)

#: label and operating-point columns -> what they hold [unit]
LABELS = {
    "record_id": "the record's id: its case_id and repeat",
    "case_id": "the sweep point's id (hash of its parameters and settings)",
    "group_id": "the leakage-safe group: the unit where a population has several, else the point (all its repeats)",
    "repeat": "repeat of the point (new noise and random phases)",
    "split": "train or test, by the scenario's [split]",
    "fault_type": "the fault class (healthy, outer_race_defect, ...)",
    "fault_location": "where the fault sits (gear1:tooth0, 1b1:outer, none)",
    "fault_severity": "the fault's severity key in SI units (depth_um = 10 gives 1e-5) [SI unit of the key]",
    "severity_class": "single, a list's class, or none",
    "is_compound": "true for a fault of several parts",
    "torque_nm": "input torque [N m]",
    "speed_rpm": "input shaft speed [rpm]",
    "friction": "tooth friction coefficient [1]",
    "cage_slip": "bearing cage slip of the record [1]",
    "cage_slip_mean": "mean cage slip of the point [1]",
    "mesh_torque_nm": "torque of the mesh stiffness table (0: none) [N m]",
    "mesh_model": "mesh stiffness model",
    "unit": "the unit (machine) of a population",
}
#: a column name's unit suffix -> the unit
_SUFFIX_UNITS = (("_hz", "Hz"), ("_nm", "N m"), ("_rpm", "rpm"), ("_m_s2", "m/s^2"), ("_mm", "mm"), ("_um", "um"))


def _location(root):
    """A dataset directory: a local path, or a prefix on object storage as it is."""
    from .storage import ObjectPath

    return root if isinstance(root, ObjectPath) else Path(root)


def split_file_name(split: str) -> str:
    """``features-<split>.parquet``: the features rows of one split (a derived file of the card)."""
    return f"features-{split}.parquet"


#: splits listed first, in this order; any other after them, sorted
_SPLIT_ORDER = ("train", "validation", "test")


def _splits(features: pd.DataFrame) -> list[str]:
    values = {str(v) for v in features["split"]} if "split" in features else set()
    ordered = [s for s in _SPLIT_ORDER if s in values] + sorted(values - set(_SPLIT_ORDER))
    return [v for v in ordered if SPLIT_NAME.fullmatch(v)]


def split_frames(features: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """split -> the rows of ``features`` of that split (their order kept, index reset)."""
    return {s: features[features["split"] == s].reset_index(drop=True) for s in _splits(features)}


def _q(text) -> str:
    return json.dumps(str(text), ensure_ascii=False)


def _column_text(column: str) -> str:
    if column in LABELS:
        return LABELS[column]
    for suffix, unit in _SUFFIX_UNITS:
        if column.endswith(suffix):
            return f"{column[: -len(suffix)].replace('_', ' ')} [{unit}]"
    return ""


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def card_text(manifest: dict, features: pd.DataFrame, license: str = DEFAULT_LICENSE) -> str:
    """The card (``README.md``) of the dataset whose manifest and features are given; see the module doc."""
    splits = _splits(features)
    name = manifest.get("name", "")
    scenario = manifest.get("scenario", {})
    definitions = manifest.get("feature_definitions", {})
    channels = manifest.get("channels", [])
    front = [
        "---",
        f"license: {_q(license)}",
        f"pretty_name: {_q(f'cmsim {name}')}",
        "tags:",
        '- "condition-monitoring"',
        '- "vibration"',
        '- "synthetic"',
        '- "gears"',
        '- "bearings"',
        "task_categories:",
        '- "tabular-classification"',
        '- "time-series-forecasting"',
        "configs:",
        '- config_name: "features"',
        "  default: true",
        "  data_files:",
    ]
    for s in splits:
        front += [f"  - split: {_q(s)}", f"    path: {_q(split_file_name(s))}"]
    front += [
        '- config_name: "records"',
        "  data_files:",
        f"  - split: {_q(RECORDS_SPLIT)}",
        '    path: "records/part-*.parquet"',
        "cmsim:",
        f"  cmsim_version: {_q(manifest.get('cmsim_version', ''))}",
        f"  format_version: {int(manifest.get('format_version', 0))}",
        f"  scenario: {_q(name)}",
        f"  scenario_hash: {_q(manifest.get('scenario_hash', ''))}",
        f"  root_seed: {int(manifest.get('root_seed', 0))}",
        f"  sample_rate_hz: {float(manifest.get('sample_rate_hz', 0.0))!r}",
        f"  samples_per_record: {int(manifest.get('samples_per_record', 0))}",
        f"  records: {int(manifest.get('records', 0))}",
        "---",
        "",
    ]
    counts = features["split"].value_counts() if "split" in features else pd.Series(dtype=int)
    fs = float(manifest.get("sample_rate_hz", 0.0))
    n = int(manifest.get("samples_per_record", 0))
    body = [
        f"# cmsim dataset `{name}`",
        "",
        "Synthetic vibration records of a spur-gear transmission on ball bearings, simulated by cmsim "
        f"{manifest.get('cmsim_version', '')} from the scenario `{name}` (root seed {manifest.get('root_seed')}).",
        "",
    ]
    description = scenario.get("description") if isinstance(scenario, dict) else None
    if description:
        body += [str(description), ""]
    body += [
        f"- records: {manifest.get('records')} of {n} samples at {fs:g} Hz ({n / fs if fs else 0:g} s each)",
        "- splits: " + ", ".join(f"{s} {int(counts.get(s, 0))}" for s in splits),
        f"- licence: {license}",
        "",
        "## Loading",
        "",
        "```python",
        "import datasets",
        'features = datasets.load_dataset("path/to/this/folder")  # the features config: train and test splits',
        'records = datasets.load_dataset("path/to/this/folder", "records", split="full")',
        "",
        "import cmsim, cmsim.ml",
        'dataset = cmsim.load_dataset("path/to/this/folder")  # checked against manifest.json',
        f"for x, y in cmsim.ml.windows(dataset, {[c['name'] for c in channels[:1]]!r}, length=1024, hop=512, "
        'split="train"):',
        "    ...  # x: (batch, channels, 1024) float32, y: the fault_type labels",
        "```",
        "",
        "The `features` configuration holds one row per record (labels, operating point, features); "
        f"`records` holds the raw signals (`record_id` and one list of float32 per channel), all in the split "
        f"`{RECORDS_SPLIT}`: join on `record_id` for a record's split and labels. `group_id` groups records that "
        "must stay in one split (a point's repeats, or a unit of a population). `manifest.json` lists every file "
        "with its SHA-256; `cmsim verify` checks them.",
        "",
        "## Channels",
        "",
        "| channel | unit |",
        "| --- | --- |",
        *(f"| `{_cell(c['name'])}` | {_cell(c['unit'])} |" for c in channels),
        "",
        "## Labels and operating point",
        "",
        "| column | meaning [unit] |",
        "| --- | --- |",
        *(f"| `{_cell(c)}` | {_cell(_column_text(c))} |" for c in features.columns if c not in definitions),
        "",
        "## Features",
        "",
        "| feature | definition [unit] |",
        "| --- | --- |",
        *(f"| `{_cell(c)}` | {_cell(definitions[c])} |" for c in features.columns if c in definitions),
        "",
        "## Scenario",
        "",
        "The resolved scenario (all defaults filled in) as stored in `manifest.json`:",
        "",
        "```json",
        json.dumps(scenario, indent=2, sort_keys=True),
        "```",
        "",
    ]
    return "\n".join(front + body)


def _parquet(frame: pd.DataFrame) -> bytes:
    sink = pa.BufferOutputStream()
    pq.write_table(pa.Table.from_pandas(frame, preserve_index=False), sink, compression="zstd")
    return sink.getvalue().to_pybytes()


def existing_license(root) -> str | None:
    """The licence the card in ``root`` names, or None (no card, or none readable)."""
    try:
        text = (_location(root) / CARD).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    if not text.startswith("---\n"):
        return None
    front = text[4:].partition("\n---\n")[0]
    found = _LICENSE_LINE.search(front)
    if not found:
        return None
    try:
        value = json.loads(found["value"])
    except ValueError:
        return None
    return value if isinstance(value, str) and value else None


def write_card(root, manifest: dict, features: pd.DataFrame, license: str | None = None) -> list[str]:
    """Write the split files and the card in the dataset directory ``root`` (atomically, each); the names
    written. ``license`` None keeps the licence of the card already there, else :data:`DEFAULT_LICENSE`."""
    root = _location(root)
    chosen = license or existing_license(root) or DEFAULT_LICENSE
    written = []
    for split, frame in split_frames(features).items():
        atomic_write_bytes(root / split_file_name(split), _parquet(frame))
        written.append(split_file_name(split))
    atomic_write_bytes(root / CARD, card_text(manifest, features, chosen).encode("utf-8"))
    written.append(CARD)
    return written


def card_problems(root, features: pd.DataFrame) -> list[str]:
    """Problems of the card's split files in ``root`` against ``features`` (features.parquet, checked):
    a split file that does not hold exactly its split's rows, or one the card needs that is missing.
    A dataset without a card (written before cards) has none."""
    root = _location(root)
    expected = split_frames(features)
    names = {split_file_name(s) for s in expected}
    present = sorted(p.name for p in root.iterdir() if SPLIT_FILE.fullmatch(p.name))
    if not (root / CARD).exists() and not present:
        return []
    problems = []
    for name in present:
        if name not in names:
            problems.append(f"{name}: a split file of no split of features.parquet (run 'cmsim card' to rewrite)")
    for split, frame in expected.items():
        name = split_file_name(split)
        path = root / name
        if path.is_symlink() or not path.is_file():
            problems.append(f"{name}: missing; the card names it ('cmsim card' writes it)")
            continue
        try:
            found = pq.read_table(io.BytesIO(path.read_bytes())).to_pandas()
        except Exception as exc:  # noqa: BLE001 - any failure to parse is damage, one line
            problems.append(f"{name}: unreadable as Parquet ({' '.join(str(exc).split())[:120]})")
            continue
        if list(found.columns) != list(frame.columns) or not found.equals(frame):
            problems.append(f"{name}: differs from the rows of split '{split}' in features.parquet")
    return problems
