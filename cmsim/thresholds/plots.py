"""Figures of alarm levels and detection rates (PNG, headless)."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pandas as pd

from cmsim.errors import InputError
from cmsim.plots._common import new_figure, save_figure
from cmsim.plots.labels import column_label, feature_label, feature_unit

from . import _checks as ck
from .rates import PER_BIN, SINGLE

__all__ = [
    "detection_heatmap_figure",
    "feature_levels_figure",
    "harmonics_vs_load_figure",
    "plot_detection_heatmap",
    "plot_feature_levels",
    "plot_harmonics_vs_load",
]


def _class_name(name: str) -> str:
    """A fault class as a figure names it: the severity class ``single`` (one fault, not a compound) reads
    ``single fault``, so that "single" is left to the single (pooled) level."""
    return " / ".join("single fault" if part == "single" else part for part in str(name).split(" / "))


def _png(path) -> Path:
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise InputError("path", f"'{path.name}' is not a .png file; allowed: a path ending in .png")
    if not path.parent.is_dir():
        raise InputError("path", f"folder '{path.parent}' does not exist; allowed: an existing folder")
    return path


def _jitter(x: np.ndarray) -> np.ndarray:
    """A small, reproducible horizontal spread of points that share a ``by`` value."""
    distinct = np.unique(x[np.isfinite(x)])
    if distinct.size < 2:
        return x
    width = np.min(np.diff(distinct)) / 6
    return x + np.random.default_rng(0).uniform(-width, width, x.size)


def _finite_band(low: np.ndarray, high: np.ndarray, y_range: tuple[float, float]):
    """CI bounds with infinite ends cut at the plotted range (an unbounded interval reaches the edge)."""
    return np.clip(low, *y_range), np.clip(high, *y_range)


def plot_feature_levels(
    df: pd.DataFrame,
    levels: pd.DataFrame,
    feature: str,
    path,
    by: str = "torque_nm",
    *,
    label: str = "fault_type",
    healthy: str = "healthy",
) -> Path:
    """Draw :func:`feature_levels_figure` to the PNG ``path``."""
    path = _png(path)
    return save_figure(feature_levels_figure(df, levels, feature, by, label=label, healthy=healthy), path)


def feature_levels_figure(
    df: pd.DataFrame,
    levels: pd.DataFrame,
    feature: str,
    by: str = "torque_nm",
    *,
    label: str = "fault_type",
    healthy: str = "healthy",
):
    """Healthy and faulty records of ``feature`` against ``by``, with the per-bin and the single level.

    Healthy records are grey points (spread a little horizontally where
    they share a value), faulty records coloured by ``label``; the per-bin
    level is a line (value bins) or steps (range bins) with its confidence
    band, the single pooled level a horizontal dashed line with its band.
    An unbounded interval side is drawn to the edge of the plot. Axis labels carry the units
    (:func:`cmsim.plots.labels.column_label`, :func:`cmsim.plots.labels.feature_label`).
    """
    df = ck.check_frame(df)
    feature = ck.check_features(df, [feature])[0]
    x = ck.by_values(df, by)
    hmask = ck.healthy_mask(df, label, healthy)
    lv = levels[levels["feature"] == feature] if "feature" in levels.columns else levels.iloc[:0]
    if len(lv) == 0:
        raise InputError("feature", f"no level of {feature!r} in levels; allowed: a feature of the levels table")
    if str(lv["by"].iloc[0]) not in ("", by):
        raise InputError("by", f"levels are binned by {lv['by'].iloc[0]!r}, not {by!r}; allowed: the same column")
    y = df[feature].to_numpy(dtype=float)
    binned = lv[lv["bin_kind"] != ck.ALL_BIN].sort_values("bin_low")
    single = lv[lv["bin_kind"] == ck.ALL_BIN]

    fig, ax = new_figure(figsize=(8, 5))
    xj = _jitter(x)
    ax.scatter(xj[hmask], y[hmask], s=8, color="0.55", alpha=0.5, label=f"{healthy} ({int(hmask.sum())})", zorder=2)
    faulty = ck.faulty_mask(df, label, healthy)
    colours = iter(f"C{i}" for i in range(1, 100))
    for name in sorted({str(v) for v in df.loc[faulty, label]}):
        m = faulty & (df[label].astype(str) == name).to_numpy()
        ax.scatter(xj[m], y[m], s=10, color=next(colours), alpha=0.7, label=f"{name} ({int(m.sum())})", zorder=3)
    finite_y = y[np.isfinite(y)]
    finite_levels = lv[["level", "level_ci_low", "level_ci_high"]].to_numpy(dtype=float)
    finite_levels = finite_levels[np.isfinite(finite_levels)]
    span = np.concatenate([finite_y, finite_levels])
    lo, hi = (float(span.min()), float(span.max())) if span.size else (0.0, 1.0)
    pad = 0.05 * (hi - lo or 1.0)
    y_range = (lo - pad, hi + pad)
    if len(binned):
        method = str(lv["method"].iloc[0]) if "method" in lv.columns else ""
        lev = binned["level"].to_numpy(dtype=float)
        ci_low, ci_high = _finite_band(
            binned["level_ci_low"].to_numpy(dtype=float), binned["level_ci_high"].to_numpy(dtype=float), y_range
        )
        if (binned["bin_kind"] == "range").all():
            for low, high, v, a, b in zip(binned["bin_low"], binned["bin_high"], lev, ci_low, ci_high, strict=True):
                ax.plot([low, high], [v, v], color="C0", lw=2, zorder=4)
                ax.fill_between([low, high], [a, a], [b, b], color="C0", alpha=0.2, lw=0, zorder=1)
            ax.plot([], [], color="C0", lw=2, label=f"per-bin level ({method})")
        else:
            xb = binned["bin_low"].to_numpy(dtype=float)
            ax.plot(xb, lev, "-o", color="C0", lw=2, ms=4, label=f"per-bin level ({method})", zorder=4)
            ax.fill_between(
                xb,
                ci_low,
                ci_high,
                color="C0",
                alpha=0.2,
                lw=0,
                zorder=1,
                label=f"{float(binned['confidence'].iloc[0]):.0%} CI" if "confidence" in binned else "CI",
            )
        few = binned[~np.isfinite(lev)]
        for kind, low, high in zip(few["bin_kind"], few["bin_low"], few["bin_high"], strict=True):
            if kind == "range":
                ax.axvspan(low, high, color="C3", alpha=0.08, lw=0, zorder=0)
            else:
                ax.axvline(low, color="C3", lw=0.8, ls=":", zorder=1)
        if len(few):
            ax.plot([], [], color="C3", lw=0.8, ls=":", label=f"no level ({len(few)} bin(s), see status)")
    if len(single) and np.isfinite(single["level"].iloc[0]):
        s = single.iloc[0]
        ax.axhline(s["level"], color="k", ls="--", lw=1.5, label=f"single level (n={int(s['n_healthy'])})", zorder=4)
        a, b = _finite_band(np.array([s["level_ci_low"]], float), np.array([s["level_ci_high"]], float), y_range)
        ax.axhspan(a[0], b[0], color="k", alpha=0.08, lw=0, zorder=0)
    ax.set_ylim(*y_range)
    ax.set_xlabel(column_label(by))
    ax.set_ylabel(feature_label(feature))
    ax.set_title(f"alarm levels of {feature} against {column_label(by).split(' [')[0]}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def plot_detection_heatmap(rates: pd.DataFrame, path) -> Path:
    """Draw :func:`detection_heatmap_figure` to the PNG ``path``."""
    path = _png(path)
    return save_figure(detection_heatmap_figure(rates), path)


def detection_heatmap_figure(rates: pd.DataFrame):
    """Detection rate [%] by fault class (rows) and bin (columns), one heat map per feature.

    The columns are the bins with their per-bin levels, then ``all (per-bin levels)``
    (each record against its own bin's level) and ``all (single level)`` (the
    pooled level). Cells are annotated with the rate in percent, the colour bar
    in percent (0-100); grey cells have no level; bins without records of a
    class are blank. The severity class ``single`` (not a compound fault) reads
    ``single fault``.
    """
    if not isinstance(rates, pd.DataFrame) or not {
        "feature",
        "fault_class",
        "bin",
        "level_kind",
        "detection_rate",
    } <= set(rates.columns):
        raise InputError("rates", "allowed: the table of detection_rates")
    features = list(dict.fromkeys(rates["feature"]))
    ncols = min(3, max(1, len(features)))
    nrows = max(1, math.ceil(len(features) / ncols))
    classes = sorted(set(rates["fault_class"]))
    fig, axes = new_figure(
        nrows, ncols, figsize=(4.8 * ncols, 0.9 + 0.45 * max(2, len(classes)) * nrows + 0.8), squeeze=False
    )
    import matplotlib

    cmap = matplotlib.colormaps["viridis"].with_extremes(bad="0.85")
    image = None
    for ax, feature in zip(axes.ravel(), features, strict=False):
        r = rates[rates["feature"] == feature]
        per = r[(r["level_kind"] == PER_BIN) & (r["bin"] != ck.ALL_BIN)]
        order = per.drop_duplicates("bin").sort_values("bin_low")["bin"].tolist()
        columns = [(b, PER_BIN) for b in order] + [(ck.ALL_BIN, PER_BIN), (ck.ALL_BIN, SINGLE)]
        names = order + ["all (per-bin levels)", "all (single level)"]
        grid = np.full((len(classes), len(columns)), np.nan)
        present = np.zeros_like(grid, dtype=bool)
        lookup = {
            (c, b, kind): v
            for c, b, kind, v in zip(r["fault_class"], r["bin"], r["level_kind"], r["detection_rate"], strict=True)
        }
        for i, cls in enumerate(classes):
            for j, (b, kind) in enumerate(columns):
                if (cls, b, kind) in lookup:
                    present[i, j] = True
                    grid[i, j] = lookup[(cls, b, kind)]
        shown = np.ma.masked_invalid(100.0 * grid)
        image = ax.imshow(shown, cmap=cmap, vmin=0, vmax=100, aspect="auto")
        for i, j in zip(*np.nonzero(~present), strict=True):
            ax.add_patch(matplotlib.patches.Rectangle((j - 0.5, i - 0.5), 1, 1, color="white", zorder=2))
        if grid.size <= 400:
            for i, j in zip(*np.nonzero(np.isfinite(grid)), strict=True):
                ax.text(
                    j,
                    i,
                    f"{100 * grid[i, j]:.0f}",
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="white" if grid[i, j] < 0.6 else "black",
                )
        ax.axvline(len(order) - 0.5, color="white", lw=2)
        ax.set_xticks(range(len(names)), names, rotation=60, ha="right", fontsize=7)
        ax.set_yticks(range(len(classes)), [_class_name(c) for c in classes], fontsize=7)
        ax.set_title(feature, fontsize=9)
    for ax in axes.ravel()[len(features) :]:
        ax.set_visible(False)
    if image is not None:
        fig.colorbar(image, ax=axes, shrink=0.8, label="detection rate [%]")
    if not features:
        axes[0, 0].set_visible(True)
        axes[0, 0].text(0.5, 0.5, "no faulty records", ha="center", va="center")
    fig.suptitle("detection rate [%] by fault class and bin")
    return fig


def plot_harmonics_vs_load(
    df: pd.DataFrame,
    features,
    path,
    by: str = "torque_nm",
    *,
    bins=None,
    label: str = "fault_type",
    healthy: str = "healthy",
) -> Path:
    """Draw :func:`harmonics_vs_load_figure` to the PNG ``path``."""
    path = _png(path)
    return save_figure(harmonics_vs_load_figure(df, features, by, bins=bins, label=label, healthy=healthy), path)


def harmonics_vs_load_figure(
    df: pd.DataFrame,
    features,
    by: str = "torque_nm",
    *,
    bins=None,
    label: str = "fault_type",
    healthy: str = "healthy",
):
    """Grouped bars: the mean healthy amplitude of each feature (GMF harmonic) at each value or bin of ``by``.

    Error bars are one standard deviation of the healthy records; the legend
    uses the part of each name after ``"__"`` (``GMF2``).
    """
    df = ck.check_frame(df)
    features = ck.check_features(df, features)
    x = ck.by_values(df, by)
    hmask = ck.healthy_mask(df, label, healthy)
    if bins is None:
        groups = np.unique(x[hmask & np.isfinite(x)])
        names = [f"{v:g}" for v in groups]
        masks = [hmask & (x == v) for v in groups]
    else:
        edges = ck.check_edges(bins)
        names = [
            f"[{ck.format_edge(a)}, {ck.format_edge(b)}{']' if i == edges.size - 2 else ')'}"
            for i, (a, b) in enumerate(itertools.pairwise(edges))
        ]
        masks = [hmask & ck.bin_mask(x, "range", a, b, edges[-1]) for a, b in itertools.pairwise(edges)]
    if not names:
        raise InputError("by", f"no healthy record has a finite {by!r}; allowed: a column with values")
    fig, ax = new_figure(figsize=(max(6, 0.25 * len(names) * len(features) + 2), 4.5))
    width = 0.8 / len(features)
    pos = np.arange(len(names))
    for i, feature in enumerate(features):
        y = df[feature].to_numpy(dtype=float)
        mean = np.array([np.nanmean(y[m]) if np.isfinite(y[m]).any() else np.nan for m in masks])
        std = np.array([np.nanstd(y[m], ddof=1) if np.isfinite(y[m]).sum() > 1 else np.nan for m in masks])
        ax.bar(
            pos + (i - (len(features) - 1) / 2) * width,
            mean,
            width,
            yerr=std,
            capsize=2,
            label=feature.split("__")[-1],
            color=f"C{i % 10}",
            error_kw={"lw": 0.8},
        )
    ax.set_xticks(pos, names)
    ax.set_xlabel(column_label(by))
    prefix = {f.split("__")[0] for f in features if "__" in f}
    units = {feature_unit(f) for f in features} - {""}
    unit = f" [{units.pop()}]" if len(units) == 1 else ""
    ax.set_ylabel(f"mean healthy amplitude{' of ' + prefix.pop() if len(prefix) == 1 else ''}{unit}")
    ax.set_title(f"healthy harmonic amplitudes against {column_label(by).split(' [')[0]}")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=8, ncol=min(len(features), 5))
    return fig
