"""Machine-learning loaders of a dataset: fixed-length windows of its records, and leakage-safe splits.

:func:`windows` cuts every record of the chosen split into windows of
``length`` samples every ``hop`` samples, floor((n - length) / hop) + 1 per
record of n samples, and yields them in batches ``(x, y)``: ``x`` an array
(windows, channels, length) float32 in the channels' units, ``y`` the label
of each window's record. It reads one records shard at a time (each hashed
against the manifest before use, :meth:`cmsim.engine.reader.Dataset.iter_records`),
so memory holds one shard and one batch whatever the dataset's size. A
window never crosses from one record into the next.

:func:`group_split` assigns whole groups (``group_id``: a sweep point's
repeats, or a unit of a population) to splits, so that no group is in two
splits: records of one group share noise-free physics and would leak.

The torch adapter is :class:`cmsim.ml.torch.WindowDataset` (needs torch).
Nothing here is imported by ``import cmsim``.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Iterator, Mapping, Sequence

import numpy as np
import pandas as pd

from ..engine.reader import Dataset, load_dataset
from ..errors import InputError, did_you_mean

__all__ = ["group_split", "window_count", "windows"]


def window_count(samples: int, length: int, hop: int) -> int:
    """Windows of ``length`` samples every ``hop`` samples in a record of ``samples``: floor((n - L) / h) + 1,
    0 when the record is shorter than a window."""
    return 0 if samples < length else (samples - length) // hop + 1


def _positive_int(value, key: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise InputError(key, f"{value!r} is not allowed; allowed: an integer >= 1")
    return int(value)


def _fractions(fractions: Mapping[str, float]) -> dict[str, float]:
    if not isinstance(fractions, Mapping) or not fractions:
        raise InputError("fractions", f"{fractions!r} is not allowed; allowed: a mapping split name -> fraction")
    out = {}
    for name, f in fractions.items():
        if not isinstance(name, str) or not name:
            raise InputError("fractions", f"split name {name!r} is not allowed; allowed: a non-empty string")
        if isinstance(f, bool) or not isinstance(f, int | float) or not (0 <= f <= 1):
            raise InputError(f"fractions.{name}", f"{f!r} is not allowed; allowed: a number from 0 to 1")
        out[name] = float(f)
    if abs(sum(out.values()) - 1.0) > 1e-9:
        raise InputError("fractions", f"add up to {sum(out.values()):g}; allowed: fractions that add up to 1")
    return out


def group_split(
    cases: pd.DataFrame | Dataset | str | os.PathLike[str],
    fractions: Mapping[str, float] | None = None,
    *,
    by: str = "group_id",
    seed: int = 0,
) -> pd.Series:
    """A split of whole groups: record_id -> split name, no value of ``by`` in two splits.

    The groups (sorted values of ``by``) are shuffled with ``seed``
    (``numpy.random.default_rng``) and cut in order into runs of
    round(cumulative fraction x groups) groups, so each split holds its fraction of the groups
    (not of the records: groups may differ in size).

    Parameters
    ----------
    cases : DataFrame, Dataset or path
        cases.parquet (or features.parquet): ``record_id`` and the ``by`` column.
    fractions : mapping, optional
        split name -> fraction of the groups, adding up to 1; default ``{"train": 0.8, "test": 0.2}``.
    by : str
        The group column: ``group_id`` (the unit of a population with several units, else the sweep
        point), or any other column (``unit``, ``torque_nm`` for a held-out load).
    seed : int
        Seed of the shuffle of the groups.

    Returns
    -------
    pandas.Series
        The split of each record, indexed by ``record_id``, in the order of ``cases``.
    """
    if not isinstance(cases, pd.DataFrame):
        cases = load_dataset(cases).cases
    fractions = _fractions({"train": 0.8, "test": 0.2} if fractions is None else fractions)
    if by not in cases.columns:
        raise InputError("by", f"'{by}' is not a column of the cases{did_you_mean(by, list(cases.columns))}")
    groups = np.array(sorted(pd.unique(cases[by]).tolist(), key=str), dtype=object)
    order = groups[np.random.default_rng(seed).permutation(len(groups))]
    edges = np.round(np.cumsum(list(fractions.values())) * len(groups)).astype(int)
    edges[-1] = len(groups)
    assigned, start = {}, 0
    for name, end in zip(fractions, edges, strict=True):
        for g in order[start:end]:
            assigned[g] = name
        start = end
    return pd.Series([assigned[g] for g in cases[by]], index=pd.Index(cases["record_id"], name="record_id"))


def _selected(ds: Dataset, split, assignment: pd.Series | None) -> pd.Series:
    """record_id -> True for the records of ``split`` (all with None)."""
    cases = ds.checked_cases
    ids = cases["record_id"]
    if assignment is None:
        of = pd.Series(cases["split"].to_numpy(), index=ids)
    else:
        if not isinstance(assignment, pd.Series):
            raise InputError("assignment", "is not a pandas Series record_id -> split (see group_split)")
        missing = ~ids.isin(assignment.index)
        if missing.any():
            raise InputError("assignment", f"has no split for record '{ids[missing].iloc[0]}'")
        of = assignment.reindex(ids)
    if split is None:
        return pd.Series(True, index=ids)
    wanted = [split] if isinstance(split, str) else list(split)
    known = sorted({str(v) for v in of})
    for s in wanted:
        if s not in known:
            raise InputError("split", f"'{s}' is not a split of the dataset; allowed: {', '.join(known)}")
    return of.isin(wanted)


def windows(
    dataset: Dataset | str | os.PathLike[str],
    channels: Sequence[str],
    length: int,
    hop: int,
    split: str | Sequence[str] | None = None,
    *,
    label: str = "fault_type",
    assignment: pd.Series | None = None,
    batch_size: int = 256,
    shuffle: bool = False,
    seed: int = 0,
    drop_last: bool = False,
    with_index: bool = False,
    part: tuple[int, int] = (0, 1),
) -> Iterator[tuple[np.ndarray, ...]]:
    """Batches of fixed-length windows of the records of a dataset, streamed shard by shard.

    Parameters
    ----------
    dataset : Dataset or path
        A dataset (:func:`cmsim.load_dataset`; a path is opened and checked).
    channels : sequence of str
        Channel names (``dataset.channels``), stacked in this order on the second axis of ``x``.
    length, hop : int
        Window length and step [samples]; a record of n samples gives floor((n - length) / hop) + 1.
    split : str or sequence of str, optional
        The records of these splits (the ``split`` column, or ``assignment``); None: every record.
    label : str
        The column of cases.parquet given as ``y`` (``fault_type``, ``fault_severity``, ``torque_nm`` ...).
    assignment : pandas.Series, optional
        record_id -> split name replacing the ``split`` column (:func:`group_split`).
    batch_size : int
        Windows per batch; the last batch may be smaller unless ``drop_last``.
    shuffle : bool
        Shuffle the order of the shards and of the windows within each shard (with ``seed``); memory stays
        one shard. The order without it: shards as listed, records in shard order, windows by start.
    seed : int
        Seed of the shuffle (``numpy.random.default_rng``).
    drop_last : bool
        Leave out a last batch smaller than ``batch_size``.
    with_index : bool
        Also yield each window's ``record_id`` (str array) and first sample (int64 array).
    part : (int, int)
        ``(k, n)``: only the shards whose position in the (shuffled) order is k modulo n (one of n workers
        reading disjoint shards); default every shard.

    Returns
    -------
    iterator
        Checked at the call (bad input raises :class:`~cmsim.errors.InputError` then); each item a batch:
    x : numpy.ndarray
        (windows, channels, length) float32 in the channels' units.
    y : numpy.ndarray
        (windows,) the ``label`` of each window's record.
    record_id, start : numpy.ndarray
        Only with ``with_index``.
    """
    ds = load_dataset(dataset)
    length = _positive_int(length, "length")
    hop = _positive_int(hop, "hop")
    batch_size = _positive_int(batch_size, "batch_size")
    if isinstance(channels, str) or not channels:
        raise InputError("channels", f"{channels!r} is not allowed; allowed: a non-empty list of channel names")
    channels = list(channels)
    for c in channels:
        if c not in ds.channels:
            raise InputError("channels", f"'{c}' is not in the dataset{did_you_mean(c, ds.channels)}")
    if length > ds.samples_per_record:
        raise InputError(
            "length", f"{length} samples is longer than a record ({ds.samples_per_record}); allowed: 1 to that"
        )
    if label not in ds.checked_cases.columns:
        cols = list(ds.checked_cases.columns)
        raise InputError("label", f"'{label}' is not a column of cases.parquet{did_you_mean(label, cols)}")
    k, n = part
    if not (isinstance(n, int) and isinstance(k, int) and n >= 1 and 0 <= k < n):
        raise InputError("part", f"{part!r} is not allowed; allowed: (k, n) with 0 <= k < n")
    chosen = _selected(ds, split, assignment)
    labels = pd.Series(ds.checked_cases[label].to_numpy(), index=ds.checked_cases["record_id"])
    # checked now, streamed when iterated
    return _stream(ds, channels, length, hop, chosen, labels, batch_size, shuffle, seed, drop_last, with_index, part)


def _stream(ds, channels, length, hop, chosen, labels, batch_size, shuffle, seed, drop_last, with_index, part):
    k, n = part
    rng = np.random.default_rng(seed)
    per_record = window_count(ds.samples_per_record, length, hop)
    starts = np.arange(per_record, dtype=np.int64) * hop

    shards = [s for s in ds.manifest["shards"] if chosen.reindex(ds.shard_ids[s["path"]]).any()]
    if shuffle:
        shards = [shards[i] for i in rng.permutation(len(shards))]
    shards = shards[k::n]
    carry: list[tuple[np.ndarray, ...]] = []
    carried = 0
    for entry in shards:
        one = dataclasses.replace(ds, manifest={**ds.manifest, "shards": [entry]})
        for ids, arrays in one.iter_records(channels):
            rows = np.flatnonzero(chosen.reindex(ids).to_numpy())
            row = np.repeat(rows, per_record)
            first = np.tile(starts, len(rows))
            if shuffle:
                order = rng.permutation(len(row))
                row, first = row[order], first[order]
            # (records, samples) -> (records, windows, length) per channel: views, no copy
            views = [np.lib.stride_tricks.sliding_window_view(arrays[c], length, axis=1)[:, ::hop] for c in channels]
            rid = np.asarray(ids, dtype=str)[row]
            y = labels.reindex(rid).to_numpy()
            at = 0
            while at < len(row):
                take = min(batch_size - carried, len(row) - at)
                r, w = row[at : at + take], first[at : at + take] // hop
                x = np.stack([v[r, w] for v in views], axis=1).astype(np.float32, copy=False)
                carry.append((x, y[at : at + take], rid[at : at + take], first[at : at + take]))
                del x  # the batch alone holds it
                carried += take
                at += take
                if carried == batch_size:
                    yield _batch(carry, with_index)
                    carry, carried = [], 0
            del arrays, views
    if carried and not drop_last:
        yield _batch(carry, with_index)


def _batch(parts: list[tuple[np.ndarray, ...]], with_index: bool) -> tuple[np.ndarray, ...]:
    joined = parts[0] if len(parts) == 1 else tuple(np.concatenate([p[i] for p in parts]) for i in range(4))
    return joined if with_index else joined[:2]
