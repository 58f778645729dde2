"""The figures of a threshold report on a cmsim dataset, for a readable subset of its features."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from .plots import plot_detection_heatmap, plot_feature_levels, plot_harmonics_vs_load

__all__ = ["report_figures", "headline_features"]

_HEADLINE = ("RMS", "Kurtosis", "GMF1", "GMF2", "GMF5", "ENV_BPFO", "ENV_BPFI", "FM4")


def headline_features(levels: pd.DataFrame) -> list[str]:
    """At most eight features to draw: the headline metrics of the first channel that has them."""
    names = list(dict.fromkeys(levels["feature"]))
    channels = list(dict.fromkeys(n.split("__")[0] for n in names if "__" in n))
    if not channels:
        return names[:8]
    chosen = [f"{channels[0]}__{m}" for m in _HEADLINE if f"{channels[0]}__{m}" in names]
    return chosen or names[:8]


def report_figures(table: pd.DataFrame, report, out: Path, *, by: str = "torque_nm") -> list[Path]:
    """Levels against load for the headline features, the detection heat map, the GMF-harmonic bars."""
    out = Path(out)
    paths = []
    features = headline_features(report.levels)
    for feature in features:
        paths.append(plot_feature_levels(table, report.levels, feature, out / f"levels_{feature}.png", by=by))
    rates = report.rates[report.rates["feature"].isin(features)]
    if len(rates):
        paths.append(plot_detection_heatmap(rates, out / "detection_heatmap.png", by=by))
    channels = list(dict.fromkeys(f.split("__")[0] for f in features))
    for channel in channels[:1]:
        harmonics = [c for c in table.columns if c.startswith(f"{channel}__GMF") and "_SB" not in c]
        if harmonics:
            paths.append(plot_harmonics_vs_load(table, harmonics, out / f"harmonics_{channel}.png", by=by))
    return paths
