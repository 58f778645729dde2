"""Detection and false-alarm rates of alarm levels, per fault class, feature and bin.

A faulty record is detected by a feature when its value is strictly above the
level of its bin; a healthy record above the level is a false alarm. Rates
come with Clopper-Pearson (exact binomial) intervals (Clopper & Pearson,
Biometrika 26, 1934).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd
from scipy import stats

from cmsim.errors import InputError
from cmsim.validation import check_real

from . import _checks as ck

__all__ = ["FALSE_ALARM_COLUMNS", "GAIN_COLUMNS", "RATE_COLUMNS", "detection_rates", "false_alarm_rates", "level_gain"]

PER_BIN = "per-bin"
SINGLE = "single"
UNKNOWN = "unknown"
RATE_COLUMNS = (
    "feature",
    "fault_class",
    "bin",
    "bin_kind",
    "bin_low",
    "bin_high",
    "level_kind",
    "level",
    "status",
    "n",
    "n_detected",
    "detection_rate",
    "detection_ci_low",
    "detection_ci_high",
    "n_healthy",
    "n_false_alarms",
    "false_alarm_rate",
    "false_alarm_ci_low",
    "false_alarm_ci_high",
)
GAIN_COLUMNS = (
    "feature",
    "fault_class",
    "n_bins",
    "n",
    "detection_per_bin",
    "detection_single",
    "gain",
    "n_healthy",
    "false_alarm_per_bin",
    "false_alarm_single",
)
FALSE_ALARM_COLUMNS = (
    "feature",
    "bin",
    "bin_kind",
    "bin_low",
    "bin_high",
    "level_kind",
    "level",
    "status",
    "n_healthy",
    "n_false_alarms",
    "false_alarm_rate",
    "false_alarm_ci_low",
    "false_alarm_ci_high",
)
#: the false-alarm columns measured again on held-out healthy records get this suffix
HELDOUT = "_heldout"
_FALSE_ALARM_FIELDS = ("n_healthy", "n_false_alarms", "false_alarm_rate", "false_alarm_ci_low", "false_alarm_ci_high")
_REQUIRED = ("feature", "by", "bin", "bin_kind", "bin_low", "bin_high", "level", "status")


def _clopper_pearson(x: int, n: int, confidence: float) -> tuple[float, float]:
    if n == 0:
        return math.nan, math.nan
    alpha = 1.0 - confidence
    low = 0.0 if x == 0 else float(stats.beta.ppf(alpha / 2, x, n - x + 1))
    high = 1.0 if x == n else float(stats.beta.ppf(1 - alpha / 2, x + 1, n - x))
    return low, high


def _counts(x: np.ndarray, mask: np.ndarray, level: float) -> tuple[int, int | None]:
    n = int(mask.sum())
    if not np.isfinite(level):
        return n, None
    return n, int((x[mask] > level).sum())


def _rate_fields(prefix: str, n: int, hits: int | None, confidence: float) -> dict:
    if hits is None or n == 0:
        return {f"{prefix}_rate": math.nan, f"{prefix}_ci_low": math.nan, f"{prefix}_ci_high": math.nan}
    low, high = _clopper_pearson(hits, n, confidence)
    return {f"{prefix}_rate": hits / n, f"{prefix}_ci_low": low, f"{prefix}_ci_high": high}


def _check_levels(df: pd.DataFrame, levels) -> tuple[pd.DataFrame, str]:
    if not isinstance(levels, pd.DataFrame):
        raise InputError("levels", f"a {type(levels).__name__} is not allowed; allowed: the table of alarm_levels")
    missing = [c for c in _REQUIRED if c not in levels.columns]
    if missing:
        raise InputError("levels", f"missing column(s) {', '.join(missing)}; allowed: the table of alarm_levels")
    if len(levels) == 0:
        raise InputError("levels", "the table has no rows; allowed: the table of alarm_levels")
    names = sorted({str(b) for b in levels["by"]})
    if len(names) != 1:
        raise InputError("levels.by", f"levels binned by several columns ({', '.join(names)}); allowed: one")
    for feature in levels["feature"].unique():
        ck.check_column(df, "levels.feature", feature, "feature")
    return levels, names[0]


def _class_keys(df: pd.DataFrame, class_columns: Sequence[str], label: str) -> tuple[list[str], pd.DataFrame]:
    if isinstance(class_columns, str) or not all(isinstance(c, str) for c in class_columns):
        raise InputError("class_columns", "allowed: a list of column names such as fault_type, fault_location")
    columns = [c for c in class_columns if c in df.columns] or [label]
    keys = pd.DataFrame({c: [UNKNOWN if pd.isna(v) else str(v) for v in df[c]] for c in columns}, index=df.index)
    return columns, keys


def detection_rates(
    df: pd.DataFrame,
    levels: pd.DataFrame,
    *,
    label: str = "fault_type",
    healthy: str = "healthy",
    class_columns: Sequence[str] = ("fault_type", "fault_location", "severity_class"),
    confidence: float = 0.9,
) -> pd.DataFrame:
    """Detection rate of each faulty class and false-alarm rate, per feature and bin, for both kinds of level.

    Parameters
    ----------
    df : pandas.DataFrame
        Features table with healthy and faulty records (need not be the one
        the levels were computed from: a held-out table gives unbiased rates).
    levels : pandas.DataFrame
        The table of :func:`~cmsim.thresholds.alarm_levels`.
    label, healthy : str
        Records with ``df[label] == healthy`` are healthy, records with any
        other present label are faulty; records without a label are left out.
    class_columns : sequence of str
        Columns defining a fault class; those missing from ``df`` are
        skipped (the label column if none exists); a missing value in a
        record is the class value ``"unknown"``.
    confidence : float
        Confidence of the Clopper-Pearson intervals of the rates, in (0, 1).

    Returns
    -------
    pandas.DataFrame
        Per feature, fault class (the class columns as strings and their
        ``" / "``-joined ``fault_class``) and bin of ``levels``, two rows:
        ``level_kind == "per-bin"`` (the bin's level) and ``"single"`` (the
        pooled ``all`` level applied to the same records). Rows with
        ``bin == "all"`` cover every record: ``"single"`` is the pooled level
        over all of them, ``"per-bin"`` each record against its own bin's
        level, over the bins with a level (``level`` NaN). ``n`` faulty
        records with a finite value, ``n_detected``, ``detection_rate`` and
        its interval; ``n_healthy`` healthy records of the same bin,
        ``n_false_alarms``, ``false_alarm_rate`` and its interval. A missing
        level (``status`` not ``"ok"``) gives NaN rates. Bins without
        records of a class are left out. Empty (with the columns) if there
        is no faulty record.
    """
    df = ck.check_frame(df)
    confidence = check_real("confidence", confidence, gt=0, lt=1)
    levels, by = _check_levels(df, levels)
    hmask = ck.healthy_mask(df, label, healthy)
    fmask = ck.faulty_mask(df, label, healthy)
    columns, keys = _class_keys(df, class_columns, label)
    out_columns = [RATE_COLUMNS[0], *columns, *RATE_COLUMNS[1:]]
    if not fmask.any():
        return pd.DataFrame(columns=out_columns)
    values = ck.by_values(df, by) if by else np.zeros(len(df))
    classes = keys[fmask].drop_duplicates().sort_values(columns).itertuples(index=False, name=None)
    classes = list(classes)
    class_masks = [fmask & (keys[columns] == list(c)).all(axis=1).to_numpy() for c in classes]

    rows = []
    for feature, lv in levels.groupby("feature", sort=False):
        x = df[feature].to_numpy(dtype=float)
        finite = np.isfinite(x)
        single = lv[lv["bin_kind"] == ck.ALL_BIN]
        single_level = float(single["level"].iloc[0]) if len(single) else math.nan
        single_status = str(single["status"].iloc[0]) if len(single) else "no single level"
        bins = lv[lv["bin_kind"] != ck.ALL_BIN]
        ranges = bins.loc[bins["bin_kind"] == "range", "bin_high"]
        last_high = float(ranges.max()) if len(ranges) else math.nan
        bin_masks = [
            ck.bin_mask(values, b.bin_kind, b.bin_low, b.bin_high, last_high) & finite for b in bins.itertuples()
        ]
        for cls, cmask in zip(classes, class_masks, strict=True):
            base = dict(feature=feature, **dict(zip(columns, cls, strict=True)), fault_class=" / ".join(cls))
            pooled = [0, 0, 0, 0]  # faulty n, detected, healthy n, false alarms over bins with a level
            for b, bmask in zip(bins.itertuples(), bin_masks, strict=True):
                n, det = _counts(x, cmask & bmask, float(b.level))
                if n == 0:
                    continue
                nh, fa = _counts(x, hmask & bmask, float(b.level))
                _, det1 = _counts(x, cmask & bmask, single_level)
                _, fa1 = _counts(x, hmask & bmask, single_level)
                where = {"bin": b.bin, "bin_kind": b.bin_kind, "bin_low": b.bin_low, "bin_high": b.bin_high}
                for kind, lev, status, d, f in (
                    (PER_BIN, float(b.level), b.status, det, fa),
                    (SINGLE, single_level, single_status, det1, fa1),
                ):
                    rows.append(
                        {
                            **base,
                            **where,
                            "level_kind": kind,
                            "level": lev,
                            "status": status,
                            "n": n,
                            "n_detected": d,
                            **_rate_fields("detection", n, d, confidence),
                            "n_healthy": nh,
                            "n_false_alarms": f,
                            **_rate_fields("false_alarm", nh, f, confidence),
                        }
                    )
                if det is not None:
                    pooled = [pooled[0] + n, pooled[1] + det, pooled[2] + nh, pooled[3] + fa]
            where = {"bin": ck.ALL_BIN, "bin_kind": ck.ALL_BIN, "bin_low": math.nan, "bin_high": math.nan}
            n, det = _counts(x, cmask & finite, single_level)
            if n == 0:
                continue
            nh, fa = _counts(x, hmask & finite, single_level)
            rows.append(
                {
                    **base,
                    **where,
                    "level_kind": SINGLE,
                    "level": single_level,
                    "status": single_status,
                    "n": n,
                    "n_detected": det,
                    **_rate_fields("detection", n, det, confidence),
                    "n_healthy": nh,
                    "n_false_alarms": fa,
                    **_rate_fields("false_alarm", nh, fa, confidence),
                }
            )
            if len(bins):
                ok = pooled[0] > 0
                rows.append(
                    {
                        **base,
                        **where,
                        "level_kind": PER_BIN,
                        "level": math.nan,
                        "status": ck.STATUS_OK if ok else "no bin with a level",
                        "n": pooled[0],
                        "n_detected": pooled[1] if ok else None,
                        **_rate_fields("detection", pooled[0], pooled[1] if ok else None, confidence),
                        "n_healthy": pooled[2],
                        "n_false_alarms": pooled[3] if ok else None,
                        **_rate_fields("false_alarm", pooled[2], pooled[3] if ok else None, confidence),
                    }
                )
    rates = pd.DataFrame(rows, columns=out_columns)
    return rates.astype({"n": "int64", "n_healthy": "int64", "n_detected": "Int64", "n_false_alarms": "Int64"})


def false_alarm_rates(
    df: pd.DataFrame,
    levels: pd.DataFrame,
    *,
    label: str = "fault_type",
    healthy: str = "healthy",
    confidence: float = 0.9,
) -> pd.DataFrame:
    """False-alarm rate of each feature and bin, for both kinds of level, over the healthy records of ``df``.

    A healthy record (finite value) strictly above the level of its bin is a false alarm. Rates
    measured on the records the levels came from are biased low (a record pulls the level towards
    itself; with ``mean + k std`` a sample of n <= k^2 + 1 records cannot exceed its own level at all,
    Samuelson 1968); on held-out records (:func:`~cmsim.thresholds.holdout_split`) they are not.

    Parameters
    ----------
    df : pandas.DataFrame
        Features table; its healthy records are counted (faulty ones are ignored).
    levels : pandas.DataFrame
        The table of :func:`~cmsim.thresholds.alarm_levels`.
    label, healthy : str
        Records with ``df[label] == healthy`` are healthy.
    confidence : float
        Confidence of the Clopper-Pearson intervals, in (0, 1).

    Returns
    -------
    pandas.DataFrame
        Columns :data:`FALSE_ALARM_COLUMNS`; per feature and bin two rows, ``level_kind``
        ``"per-bin"`` (the bin's level) and ``"single"`` (the pooled level on the bin's records),
        then the ``bin == "all"`` rows: ``"single"`` over every healthy record, ``"per-bin"`` each
        record against its own bin's level over the bins with a level. NaN rates where there is no
        level or no healthy record.

    References
    ----------
    .. [1] C. J. Clopper & E. S. Pearson, Biometrika 26 (1934) 404-413 (the intervals).
    .. [2] P. A. Samuelson, "How deviant can you be?", J. Am. Stat. Assoc. 63 (1968) 1522-1525.
    """
    df = ck.check_frame(df)
    confidence = check_real("confidence", confidence, gt=0, lt=1)
    levels, by = _check_levels(df, levels)
    hmask = (df[label] == healthy).to_numpy(dtype=bool) if label in df.columns else np.zeros(len(df), dtype=bool)
    values = ck.by_values(df, by) if by else np.zeros(len(df))
    rows = []
    for feature, lv in levels.groupby("feature", sort=False):
        x = df[feature].to_numpy(dtype=float)
        finite = np.isfinite(x) & hmask
        single = lv[lv["bin_kind"] == ck.ALL_BIN]
        single_level = float(single["level"].iloc[0]) if len(single) else math.nan
        single_status = str(single["status"].iloc[0]) if len(single) else "no single level"
        bins = lv[lv["bin_kind"] != ck.ALL_BIN]
        ranges = bins.loc[bins["bin_kind"] == "range", "bin_high"]
        last_high = float(ranges.max()) if len(ranges) else math.nan
        pooled = [0, 0, False]  # healthy n, false alarms over the bins with a level, any such bin
        for b in bins.itertuples():
            mask = finite & ck.bin_mask(values, b.bin_kind, b.bin_low, b.bin_high, last_high)
            where = {"feature": feature, "bin": b.bin, "bin_kind": b.bin_kind, "bin_low": b.bin_low}
            where["bin_high"] = b.bin_high
            for kind, lev, status in ((PER_BIN, float(b.level), b.status), (SINGLE, single_level, single_status)):
                n, fa = _counts(x, mask, lev)
                rows.append(
                    {**where, "level_kind": kind, "level": lev, "status": status, "n_healthy": n, "n_false_alarms": fa}
                    | _rate_fields("false_alarm", n, fa, confidence)
                )
                if kind == PER_BIN and fa is not None:
                    pooled = [pooled[0] + n, pooled[1] + fa, True]
        where = {"feature": feature, "bin": ck.ALL_BIN, "bin_kind": ck.ALL_BIN, "bin_low": math.nan}
        where["bin_high"] = math.nan
        n, fa = _counts(x, finite, single_level)
        rows.append(
            {**where, "level_kind": SINGLE, "level": single_level, "status": single_status}
            | {"n_healthy": n, "n_false_alarms": fa}
            | _rate_fields("false_alarm", n, fa, confidence)
        )
        if len(bins):
            fa = pooled[1] if pooled[2] else None
            rows.append(
                {**where, "level_kind": PER_BIN, "level": math.nan}
                | {"status": ck.STATUS_OK if pooled[2] else "no bin with a level", "n_healthy": pooled[0]}
                | {"n_false_alarms": fa}
                | _rate_fields("false_alarm", pooled[0], fa, confidence)
            )
    out = pd.DataFrame(rows, columns=list(FALSE_ALARM_COLUMNS))
    return out.astype({"n_healthy": "int64", "n_false_alarms": "Int64"})


def with_heldout(in_sample: pd.DataFrame, heldout: pd.DataFrame, keys) -> pd.DataFrame:
    """``in_sample`` with the false-alarm columns of ``heldout`` (the same rows, other healthy records)
    beside its own, suffixed ``_heldout``."""
    keys = list(keys)
    right = heldout[[*keys, *_FALSE_ALARM_FIELDS]].rename(columns={c: c + HELDOUT for c in _FALSE_ALARM_FIELDS})
    merged = in_sample.merge(right, on=keys, how="left", validate="one_to_one")
    return merged.astype({"n_healthy" + HELDOUT: "Int64", "n_false_alarms" + HELDOUT: "Int64"})


def level_gain(rates: pd.DataFrame) -> pd.DataFrame:
    """Detection with the per-bin levels minus detection with the single level, per feature and fault class.

    Both are counted over the same records: those in the bins where the
    per-bin and the single level both exist (``bin != "all"`` rows of
    :func:`detection_rates`); the false-alarm rates of both, over the healthy
    records of the same bins, are given next to them -- a positive gain
    means better detection only if ``false_alarm_per_bin`` is not above
    ``false_alarm_single``.

    Returns
    -------
    pandas.DataFrame
        Columns ``feature``, the class columns of ``rates``, then
        :data:`GAIN_COLUMNS` from ``fault_class`` on; where ``rates`` has held-out
        false-alarm columns (:func:`~cmsim.thresholds.threshold_study` with ``holdout``), also
        ``n_healthy_heldout``, ``false_alarm_per_bin_heldout`` and ``false_alarm_single_heldout``.
        NaN rates when no bin qualifies (``n == 0``).
    """
    if not isinstance(rates, pd.DataFrame) or not {"level_kind", "bin", "n_detected"} <= set(rates.columns):
        raise InputError("rates", "allowed: the table of detection_rates")
    class_columns = [c for c in rates.columns if c not in RATE_COLUMNS and not c.endswith(HELDOUT)]
    keys = ["feature", *class_columns, "fault_class"]
    heldout = "n_false_alarms" + HELDOUT in rates.columns
    columns = [*keys, *GAIN_COLUMNS[2:]]
    if heldout:
        columns += ["n_healthy" + HELDOUT, "false_alarm_per_bin" + HELDOUT, "false_alarm_single" + HELDOUT]
    out = []
    if len(rates) == 0:
        return pd.DataFrame(columns=columns)
    binned = rates[rates["bin"] != ck.ALL_BIN]
    for key, group in rates.groupby(keys, sort=False):
        part = binned.loc[group.index.intersection(binned.index)]
        per = part[part["level_kind"] == PER_BIN].set_index("bin")
        one = part[part["level_kind"] == SINGLE].set_index("bin")
        both = per.index[per["n_detected"].notna().to_numpy() & one["n_detected"].reindex(per.index).notna().to_numpy()]
        n = int(per.loc[both, "n"].sum())
        nh = int(per.loc[both, "n_healthy"].sum())
        row = dict(zip(keys, key, strict=True), n_bins=len(both), n=n, n_healthy=nh)

        def ratio(num, den):
            return float(num) / den if den else math.nan

        row.update(
            detection_per_bin=ratio(per.loc[both, "n_detected"].sum(), n),
            detection_single=ratio(one.loc[both, "n_detected"].sum(), n),
            false_alarm_per_bin=ratio(per.loc[both, "n_false_alarms"].sum(), nh),
            false_alarm_single=ratio(one.loc[both, "n_false_alarms"].sum(), nh),
        )
        row["gain"] = row["detection_per_bin"] - row["detection_single"]
        if heldout:
            nh_out = int(per.loc[both, "n_healthy" + HELDOUT].sum())
            row["n_healthy" + HELDOUT] = nh_out
            row["false_alarm_per_bin" + HELDOUT] = ratio(per.loc[both, "n_false_alarms" + HELDOUT].sum(), nh_out)
            row["false_alarm_single" + HELDOUT] = ratio(one.loc[both, "n_false_alarms" + HELDOUT].sum(), nh_out)
        out.append(row)
    return pd.DataFrame(out, columns=columns)
