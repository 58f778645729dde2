"""The report's tables: the dataset's summary, records per class / operating point / split, its files.

Every text that comes from the dataset (names, descriptions, labels, paths) is
escaped (:func:`html.escape`) before it is put in the page.
"""

from __future__ import annotations

import html
from collections.abc import Iterable, Sequence

import pandas as pd

__all__ = [
    "OPERATING_POINT_COLUMNS",
    "class_split_counts",
    "file_rows",
    "html_table",
    "operating_point_columns",
    "operating_point_counts",
    "summary_rows",
]

#: the columns of cases.parquet an operating point is made of, with their labels
OPERATING_POINT_COLUMNS = {
    "torque_nm": "torque [N m]",
    "speed_rpm": "speed [rpm]",
    "friction": "friction [-]",
    "cage_slip": "cage slip [-]",
}


def esc(value) -> str:
    """``value`` as text safe inside an HTML element or a quoted attribute."""
    return html.escape(str(value), quote=True)


def html_table(header: Sequence[str], rows: Iterable[Sequence], table_id: str, numeric_from: int = 1) -> str:
    """A ``<table id=table_id>`` of escaped cells; the columns from ``numeric_from`` on are right-aligned."""
    head = "".join(f"<th>{esc(h)}</th>" for h in header)
    body = []
    for row in rows:
        cells = "".join(
            f'<td class="num">{esc(v)}</td>' if i >= numeric_from else f"<td>{esc(v)}</td>" for i, v in enumerate(row)
        )
        body.append(f"<tr>{cells}</tr>")
    return f'<table id="{esc(table_id)}"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table>'


def _number(v) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def class_order(cases: pd.DataFrame) -> list[str]:
    """The fault classes of ``cases``: healthy first, then the others in alphabetical order."""
    classes = sorted(str(c) for c in cases["fault_type"].unique())
    return sorted(classes, key=lambda c: c != "healthy")


def class_split_counts(cases: pd.DataFrame) -> tuple[list[str], list[list]]:
    """(header, rows) of the records per class (rows) and split (columns), with totals."""
    splits = sorted(str(s) for s in cases["split"].unique())
    table = pd.crosstab(cases["fault_type"].astype(str), cases["split"].astype(str))
    rows = []
    for cls in class_order(cases):
        counts = [int(table.loc[cls, s]) if s in table.columns else 0 for s in splits]
        rows.append([cls, *counts, sum(counts)])
    totals = [int(table[s].sum()) for s in splits]
    rows.append(["all classes", *totals, sum(totals)])
    return ["class", *splits, "records"], rows


def operating_point_columns(cases: pd.DataFrame) -> list[str]:
    """The operating-point columns of ``cases``: torque and speed always (when present), the others when they
    take more than one value."""
    out = []
    for col in OPERATING_POINT_COLUMNS:
        if col in cases and (col in ("torque_nm", "speed_rpm") or cases[col].nunique() > 1):
            out.append(col)
    return out


def operating_point_counts(cases: pd.DataFrame) -> tuple[list[str], list[list], int]:
    """(header, rows, number of label columns) of the records per operating point (rows) and class (columns)."""
    columns = operating_point_columns(cases)
    classes = class_order(cases)
    if not columns:
        counts = cases["fault_type"].astype(str).value_counts()
        return ["operating point", *classes, "records"], [["all", *[int(counts.get(c, 0)) for c in classes]]], 1
    labelled = cases.assign(_class=cases["fault_type"].astype(str))
    table = labelled.groupby([*columns, "_class"]).size().unstack("_class", fill_value=0)
    rows = []
    for key, counts in table.iterrows():
        key = key if isinstance(key, tuple) else (key,)
        per_class = [int(counts.get(c, 0)) for c in classes]
        rows.append([*(_number(k) for k in key), *per_class, sum(per_class)])
    return [*(OPERATING_POINT_COLUMNS[c] for c in columns), *classes, "records"], rows, len(columns)


def summary_rows(ds) -> list[tuple[str, str]]:
    """(what, value) pairs of the dataset's identity and shape."""
    m = ds.manifest
    scenario = m["scenario"]
    units = ds.units
    duration_s = ds.samples_per_record / ds.sample_rate_hz
    return [
        ("name", m["name"]),
        ("description", scenario.get("description", "") or "(none)"),
        ("root seed", m["root_seed"]),
        ("records", m["records"]),
        ("failed cases", len(m["failures"])),
        ("sample rate [Hz]", f"{ds.sample_rate_hz:g}"),
        ("samples per record", ds.samples_per_record),
        ("record duration [s]", f"{duration_s:g}"),
        ("channels [unit]", ", ".join(f"{c} [{units[c]}]" for c in ds.channels)),
        ("scenario SHA-256", m["scenario_hash"]),
        ("written by", f"cmsim {m['cmsim_version']}, format {m['format_version']}"),
    ]


def file_rows(ds) -> list[list]:
    """[path, rows, size in bytes, SHA-256] of every file the manifest lists (tables, then records shards).

    The hashes are the manifest's, each checked against the file when the dataset was opened.
    """
    rows = []
    for name, entry in sorted(ds.manifest["files"].items()):
        rows.append([name, entry["rows"], (ds.path / name).stat().st_size, entry["sha256"]])
    for entry in ds.manifest["shards"]:
        rows.append([entry["path"], entry["rows"], (ds.path / entry["path"]).stat().st_size, entry["sha256"]])
    return rows
