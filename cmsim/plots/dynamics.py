"""Figures of a record, as in the seed: DTE, orbits, per-pair mesh forces, bearing-force spectrum."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..dynamics.record import Record
from ..features.spectrum import amplitude_spectrum
from ..nodes import BEARING_NODES
from ._common import new_figure, save_figure

__all__ = ["plot_record"]


def plot_record(
    record: Record,
    folder: Path,
    *,
    gmf_hz: float,
    radial_play_m: dict[str, float],
    torque_nm: float,
    base_radius1_m: float,
) -> list[Path]:
    """Write dte.png, orbits.png, pair_forces.png and spectrum.png to ``folder``."""
    folder = Path(folder)
    fs = record.sample_rate_hz
    t = record["time_s"]
    cycles = min(len(t), int(round(6 * fs / gmf_hz)))
    paths = []

    fig, ax = new_figure(figsize=(8, 4))
    ax.plot(t[:cycles] * 1e3, record["dte_m"][:cycles] * 1e6)
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("DTE [um]")
    ax.set_title("dynamic transmission error over six mesh cycles")
    ax.grid(alpha=0.3)
    paths.append(save_figure(fig, folder / "dte.png"))

    fig, axes = new_figure(2, 2, figsize=(9, 9))
    circle = np.linspace(0, 2 * np.pi, 200)
    for ax, node in zip(axes.ravel(), BEARING_NODES, strict=True):
        c = radial_play_m[node] * 1e6
        ax.plot(c * np.cos(circle), c * np.sin(circle), "k--", lw=0.8, label="clearance")
        ax.plot(record[f"{node}_x_m"] * 1e6, record[f"{node}_y_m"] * 1e6, lw=0.6, label="orbit")
        ax.set_aspect("equal")
        ax.set_title(f"bearing {node}")
        ax.set_xlabel("x [um]")
        ax.set_ylabel("y [um]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    paths.append(save_figure(fig, folder / "orbits.png"))

    fig, ax = new_figure(figsize=(8, 4))
    norm = torque_nm / base_radius1_m
    span = min(len(t), int(round(4 * fs / gmf_hz)))
    for name in sorted(n for n in record.names if n.startswith("mesh_force_pair")):
        ax.plot(t[:span] * 1e3, record[name][:span] / norm, lw=1.0)
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("pair force / (T / r_b1)")
    ax.set_title("normalised mesh force of each tooth pair")
    ax.grid(alpha=0.3)
    paths.append(save_figure(fig, folder / "pair_forces.png"))

    fig, ax = new_figure(figsize=(9, 4))
    f, a = amplitude_spectrum(record["bearing_1b1_force_loa_n"], fs)
    keep = f <= 12 * gmf_hz
    ax.semilogy(f[keep] / gmf_hz, np.maximum(a[keep], 1e-6), lw=0.7)
    for k in range(1, 13):
        ax.axvline(k, color="tab:red", lw=0.5, alpha=0.4)
    ax.set_xlabel("frequency / GMF")
    ax.set_ylabel("amplitude [N]")
    ax.set_title("spectrum of the bearing 1b1 force along the line of action")
    ax.grid(alpha=0.3, which="both")
    paths.append(save_figure(fig, folder / "spectrum.png"))
    return paths
