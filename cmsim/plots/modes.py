"""Figures of a modal analysis: the modes with their mesh energy, and a Campbell diagram."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..dynamics.dofs import DOF_NAMES
from ..dynamics.modes import ModalAnalysis, campbell_excitations
from ._common import new_figure, save_figure

__all__ = ["plot_modes", "plot_campbell"]


def plot_modes(result: ModalAnalysis, path: Path) -> Path:
    """Each mode's share of the mesh strain energy against its natural frequency (the mesh mode marked),
    its damping ratio, and the kinetic energy of the mesh mode and of the next two by mesh share per dof."""
    fig, (ax_e, ax_z, ax_s) = new_figure(3, 1, figsize=(10, 11), gridspec_kw={"height_ratios": [3, 2, 3]})
    freqs = np.array([m.frequency_hz for m in result.modes])
    share = np.array([m.mesh_energy_share for m in result.modes])
    zeta = np.array([m.damping_ratio for m in result.modes])
    mesh = result.mesh_mode
    ax_e.vlines(freqs, 0.0, share, color="tab:blue", lw=2.5)
    ax_e.plot(freqs, share, "o", color="tab:blue", ms=4)
    ax_e.plot([mesh.frequency_hz], [mesh.mesh_energy_share], "o", color="tab:red", ms=9, label="mesh mode")
    ax_e.annotate(
        f"mesh mode {mesh.frequency_hz:.0f} Hz",
        (mesh.frequency_hz, mesh.mesh_energy_share),
        textcoords="offset points",
        xytext=(8, 4),
        color="tab:red",
    )
    for i, (f, s) in enumerate(zip(freqs, share, strict=True), start=1):
        ax_e.annotate(str(i), (f, s), textcoords="offset points", xytext=(0, 5), ha="center", fontsize=7)
    ax_e.set_ylim(0.0, max(1.0, float(share.max()) * 1.15))
    ax_e.set_ylabel("mesh strain energy share [-]")
    ax_e.set_title(
        f"modes at {result.torque_nm:g} N m, mesh stiffness {result.mesh_stiffness} "
        f"{result.mesh_stiffness_n_per_m / 1e6:.1f} N/um"
    )
    ax_z.plot(freqs, zeta, "s", color="tab:green")
    ax_z.set_ylabel("damping ratio [-]")
    for ax in (ax_e, ax_z):
        ax.set_xlabel("natural frequency [Hz]")
        ax.grid(alpha=0.3)
    ax_e.legend(fontsize=8, loc="upper left")
    order = sorted(result.modes, key=lambda m: m.mesh_energy_share, reverse=True)[:3]
    x = np.arange(len(DOF_NAMES))
    width = 0.8 / len(order)
    for j, m in enumerate(order):
        energy = [m.kinetic_energy_share[n] for n in DOF_NAMES]
        ax_s.bar(
            x + (j - (len(order) - 1) / 2) * width,
            energy,
            width,
            label=f"{m.frequency_hz:.0f} Hz (mesh share {m.mesh_energy_share:.0%})",
            color="tab:red" if m is mesh else None,
        )
    ax_s.set_xticks(x, DOF_NAMES, rotation=60, fontsize=8)
    ax_s.set_ylabel("kinetic energy share [-]")
    ax_s.set_title("mode shapes by dof: the modes with the largest mesh energy shares")
    ax_s.grid(alpha=0.3, axis="y")
    ax_s.legend(fontsize=8)
    return save_figure(fig, path)


def plot_campbell(result: ModalAnalysis, transmission, speed_rpm: tuple[float, float], path: Path) -> Path:
    """Campbell diagram: GMF harmonics 1-5 and each shaft's rotation (1x) against the input speed, over
    horizontal lines at the natural frequencies (the mesh mode in red); crossings of a GMF harmonic
    with the mesh mode are marked with their speed."""
    fig, ax = new_figure(1, 1, figsize=(10, 7))
    low, high = speed_rpm
    n = np.linspace(low, high, 200)
    lines = campbell_excitations(transmission)
    top = max(lines.values()) * high * 1.05
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:gray", "tab:olive"]
    for (label, per_rpm), c in zip(lines.items(), colours, strict=False):
        ax.plot(n, per_rpm * n, color=c, lw=1.5, ls="-" if "GMF" in label else "--", label=label)
    mesh = result.mesh_mode
    for m in result.modes:
        if m.frequency_hz > top:
            continue
        is_mesh = m is mesh
        ax.axhline(
            m.frequency_hz,
            color="tab:red" if is_mesh else "0.6",
            lw=2.0 if is_mesh else 0.8,
            ls="-" if is_mesh else ":",
            label=f"mesh mode {m.frequency_hz:.0f} Hz" if is_mesh else None,
        )
    if mesh.frequency_hz <= top:
        for k, (label, per_rpm) in enumerate(lines.items()):
            if "GMF" not in label:
                continue
            speed = mesh.frequency_hz / per_rpm
            if low <= speed <= high:
                ax.plot([speed], [mesh.frequency_hz], "o", color="tab:red", ms=7)
                ax.annotate(
                    f"{speed:.0f} rpm",
                    (speed, mesh.frequency_hz),
                    textcoords="offset points",
                    xytext=(4, 6 if k % 2 else -14),
                    fontsize=8,
                    color="tab:red",
                )
    ax.set_xlim(low, high)
    ax.set_ylim(0.0, top)
    ax.set_xlabel("input speed [rpm]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title(
        f"Campbell diagram at {result.torque_nm:g} N m (dotted: the other natural frequencies, mesh "
        f"stiffness {result.mesh_stiffness})"
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    return save_figure(fig, path)
