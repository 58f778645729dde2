"""The report's figures: example waveforms per class (drawn here) and the dataset figures of
:func:`cmsim.plots.dataset.dataset_figure` (spectra, envelope spectra, features against load), each
rendered to a PNG embedded in the page."""

from __future__ import annotations

import base64
import io
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .tables import class_order, operating_point_columns

__all__ = ["ReportFigure", "figure_png", "report_channel", "report_figures", "waveform_figure", "waveform_window_s"]

#: the features drawn against load, when the dataset has them (metric of the report's channel)
FEATURE_METRICS = ("RMS", "Kurtosis", "ENV_BPFO", "ENV_BPFI")
#: shortest window of the example waveforms [s] (the whole record when it is shorter)
WAVEFORM_WINDOW_S = 0.025
#: outer-race defect periods the example waveforms span at least (when the cases give a BPFO)
WAVEFORM_BPFO_PERIODS = 3.0


@dataclass(frozen=True)
class ReportFigure:
    """One figure of the page: its heading, a caption, and its PNG (or why it was not drawn)."""

    title: str
    caption: str
    png: bytes | None = None
    missing: str | None = None

    def data_uri(self) -> str:
        return "data:image/png;base64," + base64.b64encode(self.png or b"").decode("ascii")


def figure_png(fig, dpi: int = 100) -> bytes:
    """The PNG bytes of matplotlib figure ``fig`` (closed afterwards)."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=dpi)
    finally:
        plt.close(fig)
    return buf.getvalue()


def report_channel(ds) -> str:
    """The channel the report draws: the first housing acceleration with features, else the first channel with
    features, else the first bearing force or acceleration, else the first channel."""
    columns = set(ds.checked_features.columns)
    with_features = [c for c in ds.channels if f"{c}__RMS" in columns]
    for pool in (
        [c for c in with_features if c.endswith("_m_s2")],
        with_features,
        [c for c in ds.channels if c.startswith(("accel_", "bearing_"))],
        ds.channels,
    ):
        if pool:
            return pool[0]
    raise InputError("dataset", "keeps no channel to draw")


def example_records(cases) -> list[tuple[str, str, str]]:
    """(class, record id, operating point) of one record per class, at one operating point they share when
    there is one (the one most classes have, the first of those in sorted order), else each class's first."""
    if cases.empty:
        return []
    columns = operating_point_columns(cases)
    classes = class_order(cases)
    labelled = cases.assign(_class=cases["fault_type"].astype(str)).sort_values([*columns, "record_id"])
    shared = None
    if columns:
        per_point = labelled.groupby(columns)["_class"].nunique()
        shared = per_point.index[int(np.argmax(per_point.to_numpy()))]
        shared = shared if isinstance(shared, tuple) else (shared,)
    out = []
    for cls in classes:
        rows = labelled[labelled["_class"] == cls]
        if shared is not None:
            at = rows
            for col, value in zip(columns, shared, strict=True):
                at = at[at[col] == value]
            rows = at if len(at) else rows
        row = rows.iloc[0]
        point = ", ".join(f"{row[c]:g} {_UNIT[c]}".rstrip() for c in columns)
        out.append((cls, str(row["record_id"]), point))
    return out


_UNIT = {"torque_nm": "N m", "speed_rpm": "rpm", "friction": "friction", "cage_slip": "slip"}


def waveform_window_s(cases) -> float:
    """The example waveforms' length [s]: :data:`WAVEFORM_WINDOW_S`, or longer to span
    :data:`WAVEFORM_BPFO_PERIODS` periods of the lowest outer-race defect frequency of the cases
    (``<bearing>_bpfo_hz`` columns), so that a bearing defect shows several impacts."""
    bpfo = [float(cases[c].min()) for c in cases.columns if c.endswith("_bpfo_hz")]
    bpfo = [f for f in bpfo if np.isfinite(f) and f > 0]
    return max(WAVEFORM_WINDOW_S, WAVEFORM_BPFO_PERIODS / min(bpfo)) if bpfo else WAVEFORM_WINDOW_S


def waveform_figure(ds, channel: str, window_s: float | None = None):
    """The first ``window_s`` [s] (default :func:`waveform_window_s`) of one record per fault class of
    ``channel``, one panel per class on a shared amplitude axis in the channel's unit; time in ms from the
    record's start (after the settle time).

    Returns a matplotlib Figure (headless); the records are those of :func:`example_records`.
    """
    from ..plots._common import new_figure

    examples = example_records(ds.checked_cases)
    if not examples:
        raise InputError("dataset", "holds no records to draw")
    if window_s is None:
        window_s = waveform_window_s(ds.checked_cases)
    wanted = {rid for _, rid, _ in examples}
    found = {}
    for ids, arrays in ds.iter_records([channel]):
        for rid, x in zip(ids, arrays[channel], strict=True):
            if rid in wanted:
                found[rid] = x
        if len(found) == len(wanted):
            break
    n = max(1, min(ds.samples_per_record, int(round(window_s * ds.sample_rate_hz))))
    t_ms = np.arange(n) / ds.sample_rate_hz * 1e3
    unit = ds.units[channel]
    fig, axes = new_figure(len(examples), 1, figsize=(9, 0.4 + 1.5 * len(examples)), sharex=True, sharey=True)
    axes = np.atleast_1d(axes)
    for ax, (cls, rid, point) in zip(axes, examples, strict=True):
        ax.plot(t_ms, found[rid][:n], lw=0.6, color="C0")
        ax.set_title(f"{cls}: record {rid}" + (f" ({point})" if point else ""), loc="left", fontsize=9)
        ax.set_ylabel(f"[{unit}]")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [ms]")
    fig.suptitle(f"{channel} [{unit}]: first {n / ds.sample_rate_hz * 1e3:g} ms of one record per class", fontsize=10)
    return fig


def _drawn(title: str, caption: str, draw) -> ReportFigure:
    """The figure ``draw()`` returns, rendered; a figure the dataset cannot give (InputError) is noted instead."""
    try:
        fig = draw()
    except InputError as exc:
        return ReportFigure(title, caption, missing=" ".join(str(exc).split()))
    return ReportFigure(title, caption, png=figure_png(fig))


def report_figures(ds, channel: str | None = None) -> list[ReportFigure]:
    """Every figure of the report of ``ds``, drawn from ``channel`` (default :func:`report_channel`)."""
    channel = channel or report_channel(ds)
    figures = [
        _drawn(
            "Example waveforms",
            f"One record per class of {channel}, at an operating point the classes share.",
            lambda: waveform_figure(ds, channel),
        )
    ]
    if ds.checked_cases.empty:
        return figures
    from ..plots.dataset import dataset_figure as draw

    figures.append(
        _drawn(
            "Spectra per class",
            f"Mean amplitude spectrum of {channel} per class, frequency in orders of each record's GMF.",
            lambda: draw(ds, "spectrum", channel=channel, group="class"),
        )
    )
    figures.append(
        _drawn(
            "Envelope spectra per class",
            f"Mean envelope spectrum of {channel} per class with the bearing defect frequencies marked.",
            lambda: draw(ds, "envelope", channel=channel, x="hz"),
        )
    )
    columns = set(ds.checked_features.columns)
    for metric in FEATURE_METRICS:
        name = f"{channel}__{metric}"
        if name in columns:
            figures.append(
                _drawn(
                    f"Feature {metric} against load",
                    f"{name} per class against load, one point per record.",
                    lambda name=name: draw(ds, "features", channel=channel, feature=name),
                )
            )
    return figures
