"""The records a dataset figure draws and how it groups them: ``--where``, ``--group`` and the texts that say so.

A figure averages the records of each group; every column that varies within the selection and is not the
grouping is named in the title as "averaged over", so that nothing is averaged silently.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..errors import InputError
from .labels import format_values, short_value

__all__ = ["GROUPINGS", "Selection", "select", "fault_class"]

#: the named groupings of ``group`` (besides any column of the table)
GROUPINGS = ("class", "operating_point")
#: the columns of an operating point, in the order they are named
OPERATING_COLUMNS = ("torque_nm", "speed_rpm", "friction", "cage_slip")
#: the columns whose variation within a group the title reports
DESCRIBED_COLUMNS = ("fault_class", *OPERATING_COLUMNS, "fault_severity")


def fault_class(cases: pd.DataFrame) -> pd.Series:
    """The fault class of each record: ``healthy``, or ``<fault_type> at <fault_location>``."""
    kind = cases["fault_type"].astype(str) if "fault_type" in cases else pd.Series("healthy", index=cases.index)
    where = cases["fault_location"].astype(str) if "fault_location" in cases else pd.Series("none", index=cases.index)
    return pd.Series(
        [k if w in ("none", "", "nan") or k == "healthy" else f"{k} at {w}" for k, w in zip(kind, where, strict=True)],
        index=cases.index,
    )


@dataclass(frozen=True)
class Selection:
    """The records a figure uses, grouped.

    ``table``: one row per record (cases joined with the features), the column ``group_key`` holding each
    record's group; ``groups``: the group keys in the order they are drawn (numbers ascending; ``healthy``
    first, then the classes alphabetically); ``labels``: key -> its legend text; ``grouping``: the text of what
    a group is ("fault class", "torque"); ``averaged``: "averaged over ..." (empty when nothing varies within
    a group); ``where``: the query given or "".
    """

    table: pd.DataFrame
    group_column: str
    groups: tuple
    labels: dict
    grouping: str
    averaged: str
    where: str

    def records(self, key) -> list[str]:
        """The record ids of one group."""
        return list(self.table.loc[self.table["group_key"] == key, "record_id"])

    def counts(self) -> dict:
        return {k: int((self.table["group_key"] == k).sum()) for k in self.groups}

    def subtitle(self, what: str = "each line the mean of its group's records", width: int = 110) -> str:
        """One line: the selection, the number of records and what each line averages."""
        n = len(self.table)
        head = f"{n} record{'s' if n != 1 else ''}" + (f" where {self.where}" if self.where else "")
        import textwrap

        text = f"{head}; {what}" + (f", {self.averaged}" if self.averaged else "")
        return "\n".join(textwrap.wrap(text, width))

    def legend_title(self) -> str:
        return f"{self.grouping} (records)"

    def legend_label(self, key) -> str:
        return f"{self.labels[key]} ({self.counts()[key]})"


def cases_table(ds) -> pd.DataFrame:
    """Cases joined with the feature columns the cases do not have, one row per record, with ``fault_class``."""
    cases = ds.cases
    feats = ds.features
    extra = [c for c in feats.columns if c not in cases.columns]
    if extra and "record_id" in feats:
        cases = cases.merge(feats[["record_id", *extra]], on="record_id", how="left")
    cases["fault_class"] = fault_class(cases)
    return cases.sort_values("record_id", kind="stable").reset_index(drop=True)


def select(
    ds, *, where: str | None = None, group: str | None = None, default_group: str = "class", shown=()
) -> Selection:
    """The records of ``ds`` that ``where`` keeps, grouped by ``group`` (or ``default_group``).

    ``group``: ``"class"`` (fault class), ``"operating_point"`` (the operating-point columns that vary), or a
    column of the cases or features table (``torque_nm``, ``friction``, ``fault_type``, ...). ``default_group``
    ``"auto"``: by class when the selection holds several classes, else by operating point. ``shown``: columns
    the figure puts on an axis (not averaged over).
    """
    table = cases_table(ds)
    text = ""
    if where is not None and str(where).strip():
        text = " ".join(str(where).split())
        try:
            kept = table.query(text, engine="python")
        except Exception as exc:  # noqa: BLE001 - pandas raises many kinds for a bad query; all are bad input
            raise InputError(
                "--where",
                f"'{text}' is not a query on the cases table ({type(exc).__name__}: "
                f"{' '.join(str(exc).split())[:120]}); "
                'allowed: a pandas query on its columns, e.g. "friction == 0.03"',
            ) from None
        if not isinstance(kept, pd.DataFrame) or len(kept) == 0:
            raise InputError("--where", f"'{text}' keeps no record; allowed: a query that keeps at least one")
        table = kept.reset_index(drop=True)
    name = group or default_group
    if name == "auto":
        name = "class" if table["fault_class"].nunique() > 1 else "operating_point"
    if name == "class":
        column, grouping = "fault_class", "fault class"
        keys = table["fault_class"]
    elif name == "operating_point":
        varying = [c for c in OPERATING_COLUMNS if c in table and table[c].nunique() > 1] or ["torque_nm"]
        column, grouping = "operating_point", "operating point"
        keys = pd.Series(list(zip(*(table[c] for c in varying), strict=True)), index=table.index)
        table = table.assign(operating_point=keys)
    elif name in table.columns:
        column, grouping = name, format_values(name, []).strip()
        keys = table[name]
    else:
        allowed = ", ".join([*GROUPINGS, *[c for c in OPERATING_COLUMNS if c in table], "or a column of the cases"])
        raise InputError("--group", f"'{name}' is not allowed; allowed: {allowed}")
    table = table.assign(group_key=keys)
    groups = tuple(sorted(set(table["group_key"]), key=_group_sort_key))
    if name == "operating_point":
        labels = {k: _point_label(varying, k) for k in groups}
    elif column in OPERATING_COLUMNS:
        labels = {k: _point_label([column], (k,)) for k in groups}
    else:
        labels = {k: str(k) for k in groups}
    grouped_by = (set(varying) if name == "operating_point" else {column}) | set(shown)
    within = [*grouped_by & set(table.columns)]
    averaged = []
    for c in DESCRIBED_COLUMNS:
        if c not in table or c in grouped_by:
            continue
        keys = ["group_key", *within] + (["fault_class"] if c == "fault_severity" else [])
        if table.groupby(keys, sort=False)[c].nunique().max() > 1:
            averaged.append(format_values(c, table[c]))
    return Selection(
        table=table,
        group_column=column,
        groups=groups,
        labels=labels,
        grouping=grouping,
        averaged=("averaged over " + "; ".join(averaged)) if averaged else "",
        where=text,
    )


def _point_label(columns, values) -> str:
    return ", ".join(short_value(c, v) for c, v in zip(columns, values, strict=True))


def _group_sort_key(key):
    """Numbers ascending (tuples element-wise), ``healthy`` before the other classes, text alphabetically."""
    if isinstance(key, tuple):
        return tuple(_group_sort_key(k) for k in key)
    if isinstance(key, int | float | np.integer | np.floating) and not isinstance(key, bool):
        return (0, float(key), "")
    return (1, 0.0 if str(key) == "healthy" else 1.0, str(key))
