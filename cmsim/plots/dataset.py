"""Figures of a dataset: spectra and GMF harmonics against torque (seed figures 7 and 8), orbits."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..features.spectrum import amplitude_spectrum, harmonic_amplitudes
from ._common import new_figure, save_figure

__all__ = ["plot_dataset", "mean_spectra_by_torque"]


def mean_spectra_by_torque(ds, channel: str, max_order: float = 12.0):
    """Mean amplitude spectrum of ``channel`` per torque, frequency in GMF orders (streams the shards)."""
    cases = ds.cases.set_index("record_id")
    gmf_column, shaft_column = _mesh_columns(cases)
    sums, counts, orders = {}, {}, None
    harmonics = {}
    for ids, arrays in ds.iter_records([channel]):
        for rid, x in zip(ids, arrays[channel], strict=True):
            gmf = float(cases.loc[rid, gmf_column])
            shaft = float(cases.loc[rid, shaft_column])
            torque = float(cases.loc[rid, "torque_nm"])
            f, a = amplitude_spectrum(x, ds.sample_rate_hz)
            grid = np.linspace(0.0, max_order, 2400)
            spec = np.interp(grid, f / gmf, a)
            sums[torque] = sums.get(torque, 0.0) + spec
            counts[torque] = counts.get(torque, 0) + 1
            try:
                h = harmonic_amplitudes(x, ds.sample_rate_hz, gmf, range(1, 6), period_hz=shaft)
            except ValueError:
                h = harmonic_amplitudes(x, ds.sample_rate_hz, gmf, range(1, 6))
            harmonics.setdefault(torque, []).append(h)
            orders = grid
    torques = sorted(sums)
    return (
        torques,
        orders,
        np.array([sums[t] / counts[t] for t in torques]),
        {t: np.mean(harmonics[t], axis=0) for t in torques},
    )


def _mesh_columns(cases) -> tuple[str, str]:
    """The GMF and shaft columns the spectra are read in: the seed's ``gmf_hz`` and ``shaft1_hz``, or a
    train's first mesh (``gmf_<mesh>_hz``) and its input shaft (the first ``shaft_<s>_hz``)."""
    if "gmf_hz" in cases:
        return "gmf_hz", "shaft1_hz"
    gmf = next(c for c in cases.columns if c.startswith("gmf_") and c.endswith("_hz"))
    shaft = next(c for c in cases.columns if c.startswith("shaft_") and c.endswith("_hz"))
    return gmf, shaft


def plot_dataset(ds, kind: str, path: Path, channel: str) -> Path:
    """Draw the figure ``kind`` of dataset ``ds`` to ``path`` (PNG); ``channel`` is the one the spectra use."""
    if kind == "orbit":
        return _orbits(ds, path)
    if kind == "resonance":
        from .resonance import plot_resonance

        return plot_resonance(ds, path)
    torques, orders, spectra, harmonics = mean_spectra_by_torque(ds, channel)
    unit = dict((c["name"], c["unit"]) for c in ds.manifest["channels"])[channel]
    if kind == "spectrum":
        fig, ax = new_figure(figsize=(9, 1.2 + 0.6 * len(torques)))
        peak = spectra.max()
        for i, (t, spec) in enumerate(zip(torques, spectra, strict=True)):
            ax.plot(orders, i + 0.9 * spec / peak, lw=0.7)
            ax.text(orders[-1], i + 0.05, f"{t:g} N m", ha="right", fontsize=8)
        ax.set_yticks([])
        ax.set_xlabel("frequency / GMF")
        ax.set_title(f"mean spectrum of {channel} against torque (scaled)")
    elif kind == "waterfall":
        fig, ax = new_figure(figsize=(9, 5))
        img = ax.pcolormesh(orders, torques, np.log10(np.maximum(spectra, 1e-9 * spectra.max())), shading="nearest")
        fig.colorbar(img, ax=ax, label=f"log10 amplitude [{unit}]")
        ax.set_xlabel("frequency / GMF")
        ax.set_ylabel("torque [N m]")
        ax.set_title(f"spectrum of {channel} against torque")
    elif kind == "harmonics":
        fig, ax = new_figure(figsize=(9, 4.5))
        width = 0.8 / 5
        x = np.arange(len(torques))
        for k in range(5):
            ax.bar(x + (k - 2) * width, [harmonics[t][k] for t in torques], width, label=f"{k + 1} x GMF")
        ax.set_xticks(x, [f"{t:g}" for t in torques])
        ax.set_xlabel("torque [N m]")
        ax.set_ylabel(f"amplitude [{unit}]")
        ax.set_title(f"first five GMF harmonics of {channel}")
        ax.legend(fontsize=8)
    else:
        raise InputError(
            "--kind", f"'{kind}' is not allowed; allowed: spectrum, harmonics, waterfall, orbit, resonance"
        )
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


def _orbits(ds, path: Path) -> Path:
    """Orbits of the first node the dataset keeps the x and y of (1b1 on the seed's transmission), one per torque."""
    node = next((c[: -len("_x_m")] for c in ds.channels if c.endswith("_x_m") and f"{c[:-4]}_y_m" in ds.channels), None)
    if node is None:
        raise InputError("--kind", "orbit needs the 'orbits' channels in the dataset's record.channels")
    need = [f"{node}_x_m", f"{node}_y_m"]
    cases = ds.cases.set_index("record_id")
    fig, ax = new_figure(figsize=(6, 6))
    seen = set()
    for ids, arrays in ds.iter_records(need):
        for i, rid in enumerate(ids):
            t = float(cases.loc[rid, "torque_nm"])
            if t in seen:
                continue
            seen.add(t)
            ax.plot(arrays[need[0]][i] * 1e6, arrays[need[1]][i] * 1e6, lw=0.5, label=f"{t:g} N m")
    ax.set_aspect("equal")
    ax.set_xlabel("x [um]")
    ax.set_ylabel("y [um]")
    ax.set_title(f"orbits of node {node}")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return save_figure(fig, path)
