"""Figure of mesh tables: STE, per-pair force and per-pair stiffness against the rotation of gear 1."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..stiffness.table import MeshTable
from ._common import new_figure, save_figure

__all__ = ["plot_mesh_tables"]


def plot_mesh_tables(tables: list[MeshTable], path: Path, periods: int = 3) -> Path:
    """Overlay the tables over ``periods`` mesh periods: one colour per torque, one line style per
    compliance method (so that ``cmsim mesh --compare analytic,fe`` puts the methods side by side)."""
    fig, (ax_ste, ax_f, ax_k) = new_figure(3, 1, figsize=(9, 10), sharex=True)
    colours = ["tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown"]
    styles = ["-", "--", ":", "-."]
    torques = sorted({t.torque_nm for t in tables})
    methods = list(dict.fromkeys(t.meta.get("method", "analytic") for t in tables))
    for table in tables:
        c = colours[torques.index(table.torque_nm) % len(colours)]
        method = table.meta.get("method", "analytic")
        ls = styles[methods.index(method) % len(styles)]
        label = f"{table.torque_nm:g} N m" + (f", {method}" if len(methods) > 1 else "")
        base = table.period_rotation_rad - table.start_rad
        angle = np.concatenate([base + p * table.pitch_rad for p in range(periods)])
        deg = np.degrees(angle)
        ax_ste.plot(deg, np.tile(table.transmission_error_m, periods) * 1e6, color=c, ls=ls, label=label)
        # follow each pair (tooth) across the periods: u = angle - i pitch on its own curve
        u = table.curve_rotation_rad - table.start_rad
        force = table.curve("force_n")
        k = table.curve("stiffness_n_per_m")
        share = force / (table.torque_nm / table.base_radius1_m)
        for i in range(-2, periods + 2):
            x = np.degrees(u + i * table.pitch_rad)
            sel = (x >= deg[0]) & (x <= deg[-1])
            loaded = sel & (force > 0)
            ax_f.plot(x[sel], share[sel], color=c, ls=ls, lw=1.2, label=label if i == 0 else None)
            ax_k.plot(x[loaded], k[loaded] / 1e6, color=c, ls=ls, lw=1.2, label=label if i == 0 else None)
    ax_ste.set_ylabel("static transmission error [um]")
    ax_ste.set_title("loaded tooth contact analysis")
    ax_f.set_ylabel("pair force / (T / r_b1)")
    ax_k.set_ylabel("pair stiffness (tangent) [N/um]")
    ax_k.set_xlabel("rotation of gear 1 from the start of a pair's contact [deg]")
    for ax in (ax_ste, ax_f, ax_k):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    return save_figure(fig, path)
