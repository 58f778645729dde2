"""Alarm levels of features from healthy records, per bin of an operating point and pooled.

:func:`alarm_levels` works on any features table (a pandas DataFrame with one
row per record): a label column (``fault_type``, ``"healthy"`` for healthy
records), an operating-point column to bin by (``torque_nm``) and one numeric
column per feature. The statistics and their confidence intervals are those
of :mod:`cmsim.thresholds.stats`.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pandas as pd

from cmsim.errors import InputError, did_you_mean
from cmsim.validation import check_int, check_real

from . import _checks as ck
from .stats import EXTREME_MIN_MAXIMA, extreme_level, percentile_level, sigma_level

__all__ = ["LEVEL_COLUMNS", "METHODS", "alarm_levels", "holdout_split"]

METHODS = ("sigma", "percentile", "extreme")
LEVEL_COLUMNS = (
    "feature",
    "by",
    "bin",
    "bin_kind",
    "bin_low",
    "bin_high",
    "n_healthy",
    "level",
    "level_ci_low",
    "level_ci_high",
    "confidence",
    "method",
    "status",
    "detail",
)
_METHOD_MIN = {"sigma": 2, "percentile": 2, "extreme": EXTREME_MIN_MAXIMA}


def _value_labels(values: np.ndarray) -> list[str]:
    labels = [f"{v:g}" for v in values]
    if len(set(labels)) < len(labels):
        labels = [repr(float(v)) for v in values]
    return labels


def _bin_table(df: pd.DataFrame, by: str | None, bins) -> list[tuple[str, str, float, float]]:
    """(label, kind, low, high) of each bin, then the pooled ``all`` bin."""
    table = []
    if by is not None:
        values = ck.by_values(df, by)
        if bins is None:
            distinct = np.unique(values[np.isfinite(values)])
            if distinct.size == 0:
                raise InputError("by", f"column {by!r} has no finite value; allowed: a numeric operating-point column")
            table = [
                (lab, "value", float(v), float(v)) for lab, v in zip(_value_labels(distinct), distinct, strict=True)
            ]
        else:
            edges = ck.check_edges(bins)
            for i, (low, high) in enumerate(itertools.pairwise(edges)):
                close = "]" if i == edges.size - 2 else ")"
                table.append(
                    (f"[{ck.format_edge(low)}, {ck.format_edge(high)}{close}", "range", float(low), float(high))
                )
    elif bins is not None:
        raise InputError("bins", "bins need a column to bin by; allowed: bins=None when by=None")
    table.append((ck.ALL_BIN, ck.ALL_BIN, math.nan, math.nan))
    return table


def alarm_levels(
    df: pd.DataFrame,
    features,
    *,
    by: str | None = "torque_nm",
    bins=None,
    method: str = "sigma",
    k: float = 3.0,
    percentile: float = 99.5,
    min_records: int = 5,
    confidence: float = 0.9,
    healthy: str = "healthy",
    label: str = "fault_type",
) -> pd.DataFrame:
    """Alarm level of each feature in each bin of ``by``, and the single pooled level.

    Parameters
    ----------
    df : pandas.DataFrame
        Features table, one row per record.
    features : str or list of str
        Feature columns (numeric).
    by : str or None
        Numeric operating-point column to bin by; None for the pooled level only.
    bins : list of float, optional
        Bin edges: ranges ``[e0, e1), [e1, e2), ..., [e_{m-1}, e_m]``. By
        default one bin per distinct finite value of ``by`` (over all
        records, so a load with faulty but no healthy records shows up as a
        bin with too few healthy records).
    method : {"sigma", "percentile", "extreme"}
        ``mean + k std``; the empirical ``percentile``; or the ``percentile``
        quantile of an extreme-value fit to block maxima
        (see :mod:`cmsim.thresholds.stats`).
    k : float
        Standard deviations of the ``sigma`` method, > 0.
    percentile : float
        Percentile of the ``percentile`` and ``extreme`` methods, in (50, 100).
    min_records : int
        Fewest healthy records (finite values) a bin needs for a level, >= 2
        (``extreme`` needs at least 3).
    confidence : float
        Two-sided confidence of the level intervals, in (0, 1).
    healthy, label : str
        Records with ``df[label] == healthy`` are the healthy ones.

    Returns
    -------
    pandas.DataFrame
        One row per (feature, bin), the bins in increasing order and the
        pooled ``bin == "all"`` row last, with columns :data:`LEVEL_COLUMNS`:
        ``bin_kind`` is ``"value"`` (``bin_low == bin_high ==`` the value),
        ``"range"`` or ``"all"`` (NaN limits, every record);
        ``level_ci_low``/``level_ci_high`` bound the true level;
        ``status`` is ``"ok"``, ``"too few healthy records"`` or
        ``"fit failed"`` (``extreme``), with NaN levels in the last two;
        ``detail`` states the statistic, n and the interval used.
        NaN feature values are left out of every count.

    Raises
    ------
    InputError
        For a missing or non-numeric column (with a did-you-mean), no healthy
        record, an unknown method, ``k <= 0``, ``percentile`` outside
        (50, 100), bad bin edges, or when no bin of any feature has
        ``min_records`` healthy records.
    """
    df = ck.check_frame(df)
    if method not in METHODS:
        hint = did_you_mean(method, METHODS) if isinstance(method, str) else ""
        raise InputError("method", f"{method!r} is not a method{hint}; allowed: {', '.join(METHODS)}")
    k = check_real("k", k, gt=0)
    percentile = check_real("percentile", percentile, gt=50, lt=100)
    min_records = check_int("min_records", min_records, ge=2)
    confidence = check_real("confidence", confidence, gt=0, lt=1)
    features = ck.check_features(df, features)
    hmask = ck.healthy_mask(df, label, healthy)
    table = _bin_table(df, by, bins)
    values = ck.by_values(df, by) if by is not None else np.zeros(len(df))
    last_high = max((high for _, kind, _, high in table if kind == "range"), default=math.nan)
    masks = [hmask & ck.bin_mask(values, kind, low, high, last_high) for _, kind, low, high in table]
    need = max(min_records, _METHOD_MIN[method])

    rows = []
    for feature in features:
        x = df[feature].to_numpy(dtype=float)
        finite = np.isfinite(x)
        for (name, kind, low, high), mask in zip(table, masks, strict=True):
            sample = x[mask & finite]
            n = int(sample.size)
            row = {
                "feature": feature,
                "by": by or "",
                "bin": name,
                "bin_kind": kind,
                "bin_low": low,
                "bin_high": high,
                "n_healthy": n,
                "confidence": confidence,
                "method": method,
            }
            if n < need:
                row.update(
                    level=math.nan,
                    level_ci_low=math.nan,
                    level_ci_high=math.nan,
                    status=ck.STATUS_FEW,
                    detail=f"n_healthy={n} < {need} needed (min_records={min_records}, method {method})",
                )
            else:
                if method == "sigma":
                    est = sigma_level(sample, k, confidence)
                elif method == "percentile":
                    est = percentile_level(sample, percentile, confidence)
                else:
                    est = extreme_level(sample, percentile, confidence)
                row.update(
                    level=est.level,
                    level_ci_low=est.ci_low,
                    level_ci_high=est.ci_high,
                    status=ck.STATUS_OK if np.isfinite(est.level) else ck.STATUS_FIT,
                    detail=est.detail,
                )
            rows.append(row)
    levels = pd.DataFrame(rows, columns=list(LEVEL_COLUMNS))
    if not (levels["n_healthy"] >= need).any():
        raise InputError(
            "min_records",
            f"no bin of any feature has {need} healthy records with a finite value "
            f"(most: {int(levels['n_healthy'].max())}); allowed: at least one such bin",
        )
    return levels.astype({"n_healthy": "int64"})


def holdout_split(
    df: pd.DataFrame,
    fraction: float,
    *,
    by: str | None = "torque_nm",
    bins=None,
    group: str | None = None,
    seed: int = 0,
    healthy: str = "healthy",
    label: str = "fault_type",
) -> np.ndarray:
    """The healthy records held out of the levels: a seeded random ``fraction`` of the groups of each bin.

    The healthy records of each bin of ``by`` (the bins of :func:`alarm_levels`, then the records in
    no bin) are put in groups by ``group``; a random ``round(fraction * groups)`` of the groups (at
    least one and at most all but one, where the bin has two groups or more; none where it has one) is
    held out, whole: the repeats of one case never straddle the two parts. A group met in several bins
    (a machine of a population run at several loads) is drawn in the first of them.

    Parameters
    ----------
    df : pandas.DataFrame
        Features table, one row per record.
    fraction : float
        Part of the groups held out, in (0, 1).
    by, bins, healthy, label
        As in :func:`alarm_levels`.
    group : str, optional
        Column of the groups; None: ``group_id`` where the table has it (cmsim's datasets: the case,
        all its repeats, or the unit of a population), else each record is its own group.
    seed : int
        Seed of the draw (``numpy.random.default_rng``), >= 0.

    Returns
    -------
    numpy.ndarray of bool
        True for the held-out healthy records; False for the others and every faulty record.
    """
    df = ck.check_frame(df)
    fraction = check_real("holdout", fraction, gt=0, lt=1)
    seed = check_int("holdout_seed", seed, ge=0)
    hmask = ck.healthy_mask(df, label, healthy)
    if group is None:
        keys = df["group_id"].astype(str).to_numpy() if "group_id" in df.columns else np.arange(len(df)).astype(str)
    else:
        ck.check_column(df, "group", group, "group")
        keys = df[group].astype(str).to_numpy()
    table = _bin_table(df, by, bins)[:-1]  # the bins, not the pooled one
    values = ck.by_values(df, by) if by is not None else np.zeros(len(df))
    last_high = max((high for _, kind, _, high in table if kind == "range"), default=math.nan)
    strata = [hmask & ck.bin_mask(values, kind, low, high, last_high) for _, kind, low, high in table]
    in_bin = np.zeros(len(df), dtype=bool)
    for stratum in strata:
        in_bin |= stratum
    strata.append(hmask & ~in_bin)
    rng = np.random.default_rng(seed)
    drawn: set[str] = set()
    held: set[str] = set()
    for stratum in strata:
        groups = sorted(set(keys[stratum]) - drawn)
        drawn.update(groups)
        if len(groups) < 2:
            continue
        n_hold = min(max(int(round(fraction * len(groups))), 1), len(groups) - 1)
        held.update(groups[i] for i in rng.permutation(len(groups))[:n_hold])
    return hmask & np.fromiter((k in held for k in keys), dtype=bool, count=len(keys))
