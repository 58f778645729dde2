"""A threshold study in one call: levels, rates, gains, and optionally files and figures."""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from cmsim.errors import InputError
from cmsim.io.atomic import atomic_path

from . import _checks as ck
from .levels import alarm_levels, holdout_split
from .plots import plot_detection_heatmap, plot_feature_levels, plot_harmonics_vs_load
from .rates import RATE_COLUMNS, detection_rates, false_alarm_rates, level_gain, with_heldout

__all__ = ["LABEL_COLUMNS", "NON_FEATURE_COLUMNS", "ThresholdReport", "default_features", "threshold_study"]

LABEL_COLUMNS = ("fault_type", "fault_location", "fault_severity", "severity_class", "is_compound", "split")
OPERATING_COLUMNS = (
    "torque_nm",
    "speed_rpm",
    "friction",
    "cage_slip",
    "cage_slip_mean",
    "mesh_torque_nm",
    "sample_rate_hz",
    "duration_s",
    "settle_s",
)
ID_COLUMNS = ("record_id", "case_id", "group_id", "case_uid", "seed", "root_seed", "repeat", "run_id", "replicate")
NON_FEATURE_COLUMNS = LABEL_COLUMNS + OPERATING_COLUMNS + ID_COLUMNS
_HARMONIC = re.compile(r"^(?P<channel>.+)__GMF(?P<order>\d+)$")


@dataclass(frozen=True, eq=False)
class ThresholdReport:
    """Result of :func:`threshold_study`.

    Attributes
    ----------
    levels : pandas.DataFrame
        :func:`~cmsim.thresholds.alarm_levels`.
    rates : pandas.DataFrame
        :func:`~cmsim.thresholds.detection_rates` (empty without faulty records).
    gain : pandas.DataFrame
        :func:`~cmsim.thresholds.level_gain`.
    paths : tuple of pathlib.Path
        Files written (empty without ``out_dir``).
    false_alarms : pandas.DataFrame or None
        :func:`~cmsim.thresholds.false_alarm_rates` of the healthy records the levels came from,
        with the same counts on the held-out records (columns suffixed ``_heldout``) when the study
        had a ``holdout``.
    heldout : numpy.ndarray or None
        The held-out healthy records (:func:`~cmsim.thresholds.holdout_split`), None without ``holdout``.
    """

    levels: pd.DataFrame
    rates: pd.DataFrame
    gain: pd.DataFrame
    paths: tuple[Path, ...] = ()
    false_alarms: pd.DataFrame | None = None
    heldout: np.ndarray | None = None


def default_features(df: pd.DataFrame, exclude: Sequence[str] = ()) -> list[str]:
    """Float columns that are not labels, operating points or ids.

    Left out: :data:`NON_FEATURE_COLUMNS`, ``exclude``, names ending in
    ``_id``, ``_uid`` or ``_seed``, and reference frequencies (names ending
    in ``_hz`` without the ``"__"`` of a cmsim feature name
    ``<channel>__<Metric>``, e.g. ``gmf_hz``, ``1b1_bpfo_hz``).
    """
    skip = set(NON_FEATURE_COLUMNS) | set(exclude)

    def is_feature(c) -> bool:
        if not isinstance(c, str) or c in skip or c.endswith(("_id", "_uid", "_seed")):
            return False
        if c.endswith("_hz") and "__" not in c:
            return False
        return pd.api.types.is_float_dtype(df[c])

    return [c for c in df.columns if is_feature(c)]


def _file_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def _write_parquet(frame: pd.DataFrame, path: Path) -> Path:
    with atomic_path(path) as tmp:
        frame.to_parquet(tmp, index=False)
    return path


def _harmonic_groups(features: Sequence[str]) -> dict[str, list[str]]:
    groups: dict[str, list[tuple[int, str]]] = {}
    for f in features:
        m = _HARMONIC.match(f)
        if m:
            groups.setdefault(m["channel"], []).append((int(m["order"]), f))
    return {ch: [f for _, f in sorted(items)] for ch, items in groups.items()}


def threshold_study(
    df: pd.DataFrame,
    features: Sequence[str] | None = None,
    *,
    by: str | None = "torque_nm",
    bins: Sequence[float] | None = None,
    method: str = "sigma",
    k: float = 3.0,
    percentile: float = 99.5,
    min_records: int = 5,
    confidence: float = 0.9,
    healthy: str = "healthy",
    label: str = "fault_type",
    class_columns: Sequence[str] = ("fault_type", "fault_location", "severity_class"),
    out_dir: str | os.PathLike[str] | None = None,
    figures: bool = True,
    holdout: float | None = None,
    holdout_seed: int = 0,
    group: str | None = None,
) -> ThresholdReport:
    """Alarm levels of features per bin of an operating point and pooled, their detection rates and gain.

    Parameters
    ----------
    df : pandas.DataFrame
        Features table, one row per record, healthy and faulty.
    features : list of str, optional
        Feature columns; by default :func:`default_features` (``by``, the
        label and the class columns excluded too).
    by, bins, method, k, percentile, min_records, confidence, healthy, label
        As in :func:`~cmsim.thresholds.alarm_levels`.
    class_columns
        As in :func:`~cmsim.thresholds.detection_rates`.
    out_dir : path, optional
        Folder (created if missing) for ``levels.parquet``, ``rates.parquet``,
        ``gain.parquet`` and, with ``figures``, ``levels_<feature>.png`` (one
        per feature, when ``by`` is given), ``detection_heatmap.png`` (when
        there are faulty records) and ``harmonics_<channel>.png`` (for the
        ``<channel>__GMF<n>`` features, when ``by`` is given). Each file is
        written under a temporary name and renamed into place.
    figures : bool
        Draw the figures when ``out_dir`` is given.
    holdout : float, optional
        Part of the healthy records, in (0, 1), kept out of the levels to measure the false-alarm
        rates on (:func:`~cmsim.thresholds.holdout_split`: per bin, whole groups, seeded); the rates
        then hold both the in-sample counts (the records the levels came from) and the held-out
        ones (``*_heldout`` columns). None: every healthy record sets the levels and the
        false-alarm rates are in-sample only (biased low).
    holdout_seed : int
        Seed of the held-out draw.
    group : str, optional
        Column of the groups that are held out whole (default ``group_id`` where present).

    Returns
    -------
    ThresholdReport
        ``levels`` (per feature and bin: the level in the feature's unit, its
        confidence interval, the healthy count), ``rates`` (detection and
        false-alarm rates per fault class with Clopper-Pearson intervals),
        ``gain`` (detection with the per-bin levels minus detection with the
        pooled level, per feature and fault class, with both false-alarm
        rates), ``false_alarms`` (per feature and bin, in-sample and held-out) and the
        ``paths`` written (``false_alarms.parquet`` besides the others).

    Raises
    ------
    InputError
        If the table, a column, a bin or a setting is not allowed (named in
        the message), or a bin holds a single healthy record.

    References
    ----------
    .. [1] G. J. Hahn & W. Q. Meeker, *Statistical Intervals: A Guide for
       Practitioners*, Wiley 1991, ch. 4-5 (normal tolerance factors;
       distribution-free quantile bounds), doi:10.1002/9780470316771.
    .. [2] R. J. Hyndman & Y. Fan, "Sample quantiles in statistical
       packages", Am. Stat. 50 (1996) 361-365,
       doi:10.1080/00031305.1996.10473566.
    .. [3] C. J. Clopper & E. S. Pearson, "The use of confidence or fiducial
       limits illustrated in the case of the binomial", Biometrika 26 (1934)
       404-413, doi:10.1093/biomet/26.4.404.

    Examples
    --------
    Healthy and spalled records at two loads, one feature:

    >>> import numpy as np
    >>> import pandas as pd
    >>> import cmsim
    >>> rng = np.random.default_rng(0)
    >>> faults = (["healthy"] * 16 + ["spall"] * 4) * 2
    >>> rms = rng.normal(1.0, 0.1, 40) + np.array([f == "spall" for f in faults])
    >>> df = pd.DataFrame({"torque_nm": np.repeat([10.0, 100.0], 20), "fault_type": faults, "rms_m_s2": rms})
    >>> report = cmsim.threshold_study(df, ["rms_m_s2"], class_columns=("fault_type",))
    >>> report.levels[["bin", "n_healthy"]].values.tolist()
    [['10', 16], ['100', 16], ['all', 32]]
    >>> report.rates["detection_rate"].tolist()
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    """
    df = ck.check_frame(df)
    if features is None:
        features = default_features(df, exclude=[c for c in (by, label, *class_columns) if isinstance(c, str)])
        if not features:
            raise InputError("features", "the table has no float feature column; allowed: a list of feature columns")
    held = None
    fit = df
    if holdout is not None:
        held = holdout_split(
            df, holdout, by=by, bins=bins, group=group, seed=holdout_seed, healthy=healthy, label=label
        )
        fit = df[~held]
    levels = alarm_levels(
        fit,
        features,
        by=by,
        bins=bins,
        method=method,
        k=k,
        percentile=percentile,
        min_records=min_records,
        confidence=confidence,
        healthy=healthy,
        label=label,
    )
    single = levels[(levels["bin"] != "all") & (levels["n_healthy"] == 1)]
    if len(single):
        raise InputError(
            str(by),
            f"bin {single['bin'].iloc[0]} holds one healthy record; a level needs at least two "
            f"(allowed: coarser bins or more repeats)",
        )
    rates = detection_rates(
        fit, levels, label=label, healthy=healthy, class_columns=class_columns, confidence=confidence
    )
    false_alarms = false_alarm_rates(fit, levels, label=label, healthy=healthy, confidence=confidence)
    if held is not None:
        other = df[held | ck.faulty_mask(df, label, healthy)]
        rates_out = detection_rates(
            other, levels, label=label, healthy=healthy, class_columns=class_columns, confidence=confidence
        )
        class_keys = [c for c in rates.columns if c not in RATE_COLUMNS]
        rates = with_heldout(rates, rates_out, ["feature", *class_keys, "fault_class", "bin", "level_kind"])
        false_alarms = with_heldout(
            false_alarms,
            false_alarm_rates(df[held], levels, label=label, healthy=healthy, confidence=confidence),
            ["feature", "bin", "level_kind"],
        )
    gain = level_gain(rates)
    if out_dir is None:
        return ThresholdReport(levels, rates, gain, false_alarms=false_alarms, heldout=held)

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("out_dir", f"'{out}' is a file; allowed: a folder (created if missing)")
    out.mkdir(parents=True, exist_ok=True)
    paths = [
        _write_parquet(levels, out / "levels.parquet"),
        _write_parquet(rates, out / "rates.parquet"),
        _write_parquet(gain, out / "gain.parquet"),
        _write_parquet(false_alarms, out / "false_alarms.parquet"),
    ]
    if figures:
        features = list(dict.fromkeys(levels["feature"]))
        if by is not None:
            for feature in features:
                paths.append(
                    plot_feature_levels(
                        df,
                        levels,
                        feature,
                        out / f"levels_{_file_name(feature)}.png",
                        by=by,
                        label=label,
                        healthy=healthy,
                    )
                )
        if len(rates):
            paths.append(plot_detection_heatmap(rates, out / "detection_heatmap.png"))
        if by is not None and np.isfinite(ck.by_values(df, by)).any():
            for channel, harmonics in _harmonic_groups(features).items():
                paths.append(
                    plot_harmonics_vs_load(
                        df,
                        harmonics,
                        out / f"harmonics_{_file_name(channel)}.png",
                        by=by,
                        bins=bins,
                        label=label,
                        healthy=healthy,
                    )
                )
    return ThresholdReport(levels, rates, gain, tuple(paths), false_alarms=false_alarms, heldout=held)
