"""The seed paper's figures 3-8, drawn from a :class:`cmsim.studies.paper.PaperStudy`."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..nodes import BEARING_NODES
from ..plots._common import new_figure, save_figure
from .paper import PAIR_CYCLES

__all__ = ["FIGURES", "plot_paper_figures"]

#: file name of each figure, in the seed's numbering
FIGURES = {
    3: "fig3_dte.png",
    4: "fig4_orbits.png",
    5: "fig5_orbits_friction.png",
    6: "fig6_mesh_forces.png",
    7: "fig7_spectra.png",
    8: "fig8_harmonics.png",
}

_CIRCLE = np.linspace(0.0, 2.0 * np.pi, 361)


def plot_paper_figures(study, folder: Path) -> list[Path]:
    """Write the six figures of ``study`` into ``folder``; returns their paths."""
    folder = Path(folder)
    return [
        _figure3(study, folder / FIGURES[3]),
        _figure4(study, folder / FIGURES[4]),
        _figure5(study, folder / FIGURES[5]),
        _figure6(study, folder / FIGURES[6]),
        _figure7(study, folder / FIGURES[7]),
        _figure8(study, folder / FIGURES[8]),
    ]


def _figure3(study, path: Path) -> Path:
    o = study.options
    fig, ax = new_figure(figsize=(8, 4))
    roles = [("dte:original", "original model", "k", "-")] if study.original_model else []
    roles += [
        ("dte:table", f"table at {o.dte_torque_nm:g} N m", "tab:blue", "--" if study.original_model else "-"),
        ("dte:wrong_table", f"table at {o.wrong_table_torque_nm:g} N m", "tab:red", "-"),
    ]
    for role, label, colour, style in roles:
        r = study[role]
        cycles = (r.dte_time_s - r.dte_time_s[0]) * r.gmf_hz
        ax.plot(cycles, r.dte_m * 1e6, color=colour, ls=style, lw=1.1, label=label)
    ax.set_xlabel("mesh cycles")
    ax.set_ylabel("DTE [um]")
    title = f"DTE at {o.dte_torque_nm:g} N m, {o.speed_rpm:g} rpm"
    if not study.original_model:
        title += " (original model not available)"
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


def _torque_colours(torques):
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    span = max(torques) - min(torques) or 1.0
    return [cmap(0.9 * (t - min(torques)) / span) for t in torques]


def _clearance(ax, play_m: float) -> None:
    c = play_m * 1e6
    ax.plot(c * np.cos(_CIRCLE), c * np.sin(_CIRCLE), "k--", lw=0.8, label="clearance")


def _figure4(study, path: Path) -> Path:
    o = study.options
    fig, axes = new_figure(2, 2, figsize=(9.5, 9.5))
    colours = _torque_colours(o.torques_nm)
    for ax, node in zip(axes.ravel(), BEARING_NODES, strict=True):
        _clearance(ax, study.radial_play_m[node])
        for t, colour in zip(o.torques_nm, colours, strict=True):
            xy = study[f"sweep:{t:g}"].orbit_xy_m[node] * 1e6
            ax.plot(xy[0], xy[1], color=colour, lw=0.5, label=f"{t:g} N m")
        last = study[f"sweep:{o.torques_nm[-1]:g}"]
        reach = 1.15 * max(np.abs(last.orbit_xy_m[node]).max() * 1e6, study.radial_play_m[node] * 1e6)
        d = last.line_of_action
        ax.plot([-d[0] * reach, d[0] * reach], [-d[1] * reach, d[1] * reach], color="0.6", lw=0.6, ls=":")
        ax.set_xlim(-reach, reach)
        ax.set_ylim(-reach, reach)
        ax.set_aspect("equal")
        ax.set_title(f"bearing {node}")
        ax.set_xlabel("x [um]")
        ax.set_ylabel("y [um]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=2)
    fig.suptitle(f"bearing orbits for {o.torques_nm[0]:g}-{o.torques_nm[-1]:g} N m (dotted: line of action)")
    return save_figure(fig, path)


def _figure5(study, path: Path) -> Path:
    o = study.options
    node = "1b1"
    fig, axes = new_figure(1, len(o.frictions), figsize=(4 * len(o.frictions), 4.6), squeeze=False)
    orbits = [study[f"friction:{f:g}"].orbit_xy_m[node].astype(float) * 1e6 for f in o.frictions]
    centre = orbits[0].mean(axis=1)
    half = 0.6 * max(np.ptp(xy, axis=1).max() for xy in orbits)
    for ax, f, xy in zip(axes[0], o.frictions, orbits, strict=True):
        _clearance(ax, study.radial_play_m[node])
        ax.plot(xy[0], xy[1], lw=0.25, color="tab:blue", label="orbit")
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_aspect("equal")
        ax.set_title(f"f = {f:g}")
        ax.set_xlabel("x [um]")
        ax.set_ylabel("y [um]")
        ax.grid(alpha=0.3)
    fig.suptitle(f"orbit of bearing {node} at {o.friction_torque_nm:g} N m with mesh friction f (zoomed)")
    return save_figure(fig, path)


def _figure6(study, path: Path) -> Path:
    o = study.options
    fig, axes = new_figure(
        1, len(o.mesh_force_torques_nm), figsize=(6 * len(o.mesh_force_torques_nm), 4.2), squeeze=False
    )
    for ax, t in zip(axes[0], o.mesh_force_torques_nm, strict=True):
        r, q = study[f"mesh:{t:g}"], study[f"quasi_static:{t:g}"]
        start = np.floor(r.pair_position[0])
        span = (r.pair_position[0] - start, r.pair_position[0] - start + PAIR_CYCLES)
        # the quasi-static record holds one more cycle: shifted by whole mesh cycles it covers the span
        qx = q.pair_position - np.floor(q.pair_position[0])
        if qx[0] > span[0]:
            qx -= 1.0
        for j, forces in enumerate(q.pair_forces):
            ax.plot(qx, forces, color="0.55", lw=0.8, ls="--", label="quasi-static" if j == 0 else None)
        for j, forces in enumerate(r.pair_forces):
            if forces.max() > 0.0:
                ax.plot(r.pair_position - start, forces, lw=1.0, label=f"pair {j}")
        ax.axhline(1.0, color="k", lw=0.5)
        ax.set_xlim(*span)
        ax.set_ylim(-0.05, max(1.25, 1.05 * r.pair_forces.max()))
        ax.set_xlabel("rotation of gear 1 [mesh cycles]")
        ax.set_ylabel("pair force / (T / r_b)")
        ax.set_title(f"{t:g} N m, {o.speed_rpm:g} rpm (dashed: {o.quasi_static_rpm:g} rpm)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    return save_figure(fig, path)


def _figure7(study, path: Path) -> Path:
    o = study.options
    torques = list(o.torques_nm)
    runs = [study[f"sweep:{t:g}"] for t in torques]
    max_order = 8.0
    fig, (top, bottom) = new_figure(2, 1, figsize=(9, 3.0 + 0.45 * len(torques) + 3.5), height_ratios=[1.4, 1.0])
    peak = max(float(r.spectrum_n[r.spectrum_orders <= max_order].max()) for r in runs)
    for i, (t, r, colour) in enumerate(zip(torques, runs, _torque_colours(torques), strict=True)):
        keep = r.spectrum_orders <= max_order
        top.plot(r.spectrum_orders[keep], i + 0.95 * r.spectrum_n[keep] / peak, lw=0.7, color=colour)
        top.text(max_order, i + 0.08, f"{t:g} N m", ha="right", fontsize=8)
    top.set_yticks([])
    top.set_xlim(0.0, max_order)
    top.set_ylabel("torque (stacked; linear, common scale)")
    top.set_title(f"spectrum of the bearing 1b1 force along the line of action (peak {peak:.0f} N)")
    orders = runs[0].spectrum_orders
    keep = orders <= max_order
    grid = np.array([np.interp(orders[keep], r.spectrum_orders, r.spectrum_n) for r in runs])
    floor = 1e-3 * grid.max()
    img = bottom.pcolormesh(orders[keep], torques, np.log10(np.maximum(grid, floor)), shading="nearest")
    fig.colorbar(img, ax=bottom, label="log10 amplitude [N]")
    bottom.set_ylabel("torque [N m]")
    for ax in (top, bottom):
        ax.set_xlabel("frequency / GMF")
        for k in range(1, int(max_order) + 1):
            ax.axvline(k, color="tab:red", lw=0.4, alpha=0.35)
    return save_figure(fig, path)


def _figure8(study, path: Path) -> Path:
    o = study.options
    torques = list(o.torques_nm)
    h = np.array([study[f"sweep:{t:g}"].harmonics_n for t in torques])
    fig, ax = new_figure(figsize=(max(6.0, 0.9 * len(torques) + 2.5), 4.5))
    width = 0.8 / h.shape[1]
    x = np.arange(len(torques))
    for k in range(h.shape[1]):
        ax.bar(x + (k - (h.shape[1] - 1) / 2) * width, h[:, k], width, label=f"{k + 1} x GMF")
    ax.set_xticks(x, [f"{t:g}" for t in torques])
    ax.set_xlabel("torque [N m]")
    ax.set_ylabel("amplitude [N]")
    ax.set_title("first five GMF harmonics of the bearing 1b1 force along the line of action")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    return save_figure(fig, path)
