"""Figures of a record, as in the seed: DTE, orbits, per-pair mesh forces, bearing-force spectrum; a train's too."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..dynamics.record import Record
from ..features.spectrum import amplitude_spectrum
from ..nodes import BEARING_NODES
from ._common import new_figure, save_figure

__all__ = ["ORBIT_REVOLUTIONS", "plot_record", "plot_train_record"]

#: revolutions of the slowest shaft the orbits of a record show (its last ones)
ORBIT_REVOLUTIONS = 3


def _orbit_grid(record: Record, panels, cols: int, slowest_shaft_hz: float | None):
    """A grid of orbits, one panel per (title, node, radial play [m]), each with its clearance circle; the
    last :data:`ORBIT_REVOLUTIONS` revolutions at ``slowest_shaft_hz``; panels as tall as their data."""
    fs = record.sample_rate_hz
    n = len(record["time_s"])
    span = n if not slowest_shaft_hz else min(n, int(round(ORBIT_REVOLUTIONS * fs / slowest_shaft_hz)))
    circle = np.linspace(0, 2 * np.pi, 200)
    drawn, aspect = [], 0.3
    for title, node, play in panels:
        x, y, c = record[f"{node}_x_m"][-span:] * 1e6, record[f"{node}_y_m"][-span:] * 1e6, play * 1e6
        width = max(c, x.max()) - min(-c, x.min())
        height = max(c, y.max()) - min(-c, y.min())
        aspect = max(aspect, height / width if width > 0 else 1.0)
        drawn.append((title, x, y, c))
    rows = -(-len(panels) // cols)
    fig, axes = new_figure(rows, cols, figsize=(3.8 * cols, 0.9 + (3.2 * aspect + 0.9) * rows), squeeze=False)
    for ax, (title, x, y, c) in zip(axes.ravel(), drawn, strict=False):
        ax.plot(c * np.cos(circle), c * np.sin(circle), "k--", lw=0.8, label=f"clearance (radial play {c:.3g} um)")
        ax.plot(x, y, lw=0.4, label="orbit")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(title)
        ax.set_xlabel("x [um]")
        ax.set_ylabel("y [um]")
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(panels) :]:
        ax.set_visible(False)
    revolutions = span * slowest_shaft_hz / fs if slowest_shaft_hz else None
    shown = f"the last {revolutions:.3g} revolutions of the slowest shaft" if revolutions else "the whole record"
    fig.suptitle(f"bearing orbits: {shown}", fontsize=10)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, ["clearance circle (radial play)", "orbit"], loc="outside lower center", ncol=2, fontsize=8)
    return fig


def plot_record(
    record: Record,
    folder: Path,
    *,
    gmf_hz: float,
    radial_play_m: dict[str, float],
    torque_nm: float,
    base_radius1_m: float,
    slowest_shaft_hz: float | None = None,
) -> list[Path]:
    """Write dte.png, orbits.png, pair_forces.png and spectrum.png to ``folder``.

    The orbits are the last :data:`ORBIT_REVOLUTIONS` revolutions of the shaft turning at
    ``slowest_shaft_hz`` (all of the record without it, or when it is shorter)."""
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

    panels = [(f"bearing {n}", n, radial_play_m[n]) for n in BEARING_NODES]
    paths.append(save_figure(_orbit_grid(record, panels, 2, slowest_shaft_hz), folder / "orbits.png"))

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


def plot_train_record(record: Record, train, folder: Path, *, speed_rpm: float, torque_nm: float) -> list[Path]:
    """Write the four figures of a drivetrain's record to ``folder``: dte.png, orbits.png, pair_forces.png,
    spectrum.png.

    Parameters
    ----------
    record : Record
        A record of ``train`` (the channel names of :mod:`cmsim.dynamics.trains`).
    train : cmsim.drivetrain.Drivetrain
        The train run.
    folder : Path
        An existing folder.
    speed_rpm : float
        Input speed [rpm] (the GMFs).
    torque_nm : float
        Load torque [N m]; each mesh's pair forces are drawn over T_driver / r_b1 of that mesh, T_driver the
        load times the mesh's torque factor (:func:`cmsim.dynamics.trains.mesh_torque_factors`).

    Returns
    -------
    list of Path
        The four files: the DTE of each mesh over six cycles of the slowest mesh; the orbit of every bearing
        node in a grid, each with its clearance circle; each mesh's tooth-pair forces over four of its cycles;
        the spectrum of the force along the line of action of the first bearing on the first mesh's driver
        shaft, the first GMF harmonics of every mesh marked.
    """
    from ..dynamics.trains import mesh_torque_factors
    from ..features.record_summary import mesh_frequencies_hz
    from ..geometry.pair import pair_geometry

    folder = Path(folder)
    fs = record.sample_rate_hz
    t = record["time_s"]
    gmfs = mesh_frequencies_hz(train, speed_rpm)
    factors = mesh_torque_factors(train)
    colours = [f"C{k % 10}" for k in range(len(train.meshes))]
    paths = []

    fig, ax = new_figure(figsize=(8, 4))
    slowest = min(gmfs.values())
    span = min(len(t), int(round(6 * fs / slowest)))
    for m, colour in zip(train.meshes, colours, strict=True):
        ax.plot(t[:span] * 1e3, record[f"{m.name}_dte_m"][:span] * 1e6, color=colour, label=m.name)
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("DTE [um]")
    ax.set_title("dynamic transmission error of each mesh over six cycles of the slowest mesh")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    paths.append(save_figure(fig, folder / "dte.png"))

    bearings = train.bearings
    panels = [(f"bearing {b.name}", b.node, b.bearing.radial_play_m) for b in bearings]
    slowest_shaft = min(
        gmfs[m.name] / max(train.gear(m.driver).gear.teeth, train.gear(m.driven).gear.teeth) for m in train.meshes
    )
    paths.append(save_figure(_orbit_grid(record, panels, min(3, len(bearings)), slowest_shaft), folder / "orbits.png"))

    fig, axes = new_figure(len(train.meshes), 1, figsize=(8, 2.8 * len(train.meshes)), squeeze=False)
    for ax, m in zip(axes[:, 0], train.meshes, strict=True):
        norm = torque_nm * factors[m.name] / pair_geometry(train.mesh_pair(m.name)).tooth1.base_radius_m
        span = min(len(t), int(round(4 * fs / gmfs[m.name])))
        prefix = f"{m.name}_force_pair"
        for name in sorted(n for n in record.names if n.startswith(prefix)):
            ax.plot(t[:span] * 1e3, record[name][:span] / norm, lw=1.0)
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("pair force / (T_driver / r_b1)")
        ax.set_title(f"mesh {m.name} ({m.driver} on {m.driven}): normalised force of each tooth pair")
        ax.grid(alpha=0.3)
    paths.append(save_figure(fig, folder / "pair_forces.png"))

    first = train.meshes[0]
    shaft = train.gear(first.driver).shaft
    bearing = next(b.name for b in bearings if b.shaft == shaft)
    fig, ax = new_figure(figsize=(9, 4))
    f, a = amplitude_spectrum(record[f"bearing_{bearing}_force_loa_n"], fs)
    top = 6.5 * max(gmfs.values())
    keep = f <= top
    ax.semilogy(f[keep], np.maximum(a[keep], 1e-6), lw=0.7, color="0.3")
    for m, colour in zip(train.meshes, colours, strict=True):
        for k in range(1, int(top / gmfs[m.name]) + 1):
            label = f"{m.name}: k x GMF" if k == 1 else None
            ax.axvline(k * gmfs[m.name], color=colour, lw=0.6, alpha=0.5, label=label)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("amplitude [N]")
    ax.set_title(f"spectrum of the bearing {bearing} force along the line of action")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    paths.append(save_figure(fig, folder / "spectrum.png"))
    return paths
