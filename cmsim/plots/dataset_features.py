"""A feature of a dataset against load, one colour per group (fault class): where an alarm study starts."""

from __future__ import annotations

import numpy as np

from ..errors import InputError, did_you_mean
from ._common import new_figure
from .dataset_select import Selection
from .labels import column_label, feature_label

__all__ = ["feature_figure", "feature_name"]


def feature_name(ds, feature: str | None, channel: str | None) -> str:
    """The feature column drawn: ``feature`` as named, or ``<channel>__<feature>``; default ``<channel>__RMS``,
    else the first feature. Refused, with the closest names, when the features table lacks it."""
    columns = [c for c in ds.features.columns if "__" in c]
    if not columns:
        raise InputError("--kind", "features needs a features table with feature columns (<channel>__<Metric>)")
    if feature is None:
        wanted = f"{channel}__RMS" if channel else None
        return wanted if wanted in columns else columns[0]
    for name in (feature, f"{channel}__{feature}" if channel else None):
        if name in columns:
            return name
    metrics = sorted({c.split("__", 1)[1] for c in columns})
    hint = did_you_mean(feature, columns) or did_you_mean(feature, metrics)
    raise InputError(
        "--feature",
        f"'{feature}' is not a feature of the dataset{hint}; allowed: <channel>__<Metric> or a metric of the "
        f"channel ({', '.join(metrics[:12])}{', ...' if len(metrics) > 12 else ''})",
    )


def feature_figure(ds, sel: Selection, feature: str, *, by: str = "torque_nm"):
    """``feature`` of every selected record against ``by`` (points, spread a little where they share a value),
    and the mean of each group at each value (line)."""
    table = sel.table
    if by not in table:
        raise InputError("--kind", f"features needs the column '{by}' in the cases")
    definitions = ds.manifest.get("feature_definitions", {})
    definitions = definitions if isinstance(definitions, dict) else {}
    x = table[by].to_numpy(dtype=float)
    y = table[feature].to_numpy(dtype=float)
    distinct = np.unique(x[np.isfinite(x)])
    width = np.min(np.diff(distinct)) / 40 if distinct.size > 1 else 0.0
    offsets = np.linspace(-width, width, max(1, len(sel.groups))) if len(sel.groups) > 1 else [0.0]
    fig, ax = new_figure(figsize=(9, 5.5))
    for i, key in enumerate(sel.groups):
        m = (table["group_key"] == key).to_numpy()
        colour = f"C{i % 10}"
        ax.scatter(x[m] + offsets[i], y[m], s=14, color=colour, alpha=0.6, zorder=3)
        xs = np.unique(x[m])
        means = [np.nanmean(y[m & (x == v)]) for v in xs]
        ax.plot(xs + offsets[i], means, "-", color=colour, lw=1.4, label=sel.legend_label(key), zorder=4)
    ax.set_xlabel(column_label(by))
    ax.set_ylabel(feature_label(feature, ds.units, definitions))
    ax.set_title(
        f"{feature} against {column_label(by).split(' [')[0]}, one colour per {sel.grouping}\n"
        + sel.subtitle("points: records, lines: the mean of each group at each value", 100),
        fontsize=9,
        loc="left",
    )
    ax.legend(fontsize=8, title=sel.legend_title(), title_fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(alpha=0.3)
    return fig
