"""Figures of a modal analysis: the modes with their mesh energy, and a Campbell diagram."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..dynamics.modes import ModalAnalysis, campbell_excitations
from ._common import new_figure, save_figure

__all__ = ["plot_modes", "plot_campbell"]


#: one colour per mesh of a train
MESH_COLOURS = ("tab:red", "tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown")


def plot_modes(result: ModalAnalysis, path: Path) -> Path:
    """Each mode's share of the mesh strain energy against its natural frequency (the mesh mode marked),
    its damping ratio, and the kinetic energy of the mesh mode and of the next two by mesh share per dof.

    A train of several meshes: each mesh's share in its colour, each mesh's mesh mode marked, and the
    kinetic energy of the mesh modes per dof."""
    if len(result.cycle.mesh_names) > 1:
        return _plot_train_modes(result, path)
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
    names = result.dof_names
    x = np.arange(len(names))
    width = 0.8 / len(order)
    for j, m in enumerate(order):
        energy = [m.kinetic_energy_share[n] for n in names]
        ax_s.bar(
            x + (j - (len(order) - 1) / 2) * width,
            energy,
            width,
            label=f"{m.frequency_hz:.0f} Hz (mesh share {m.mesh_energy_share:.0%})",
            color="tab:red" if m is mesh else None,
        )
    ax_s.set_xticks(x, names, rotation=60, fontsize=8)
    ax_s.set_ylabel("kinetic energy share [-]")
    ax_s.set_title("mode shapes by dof: the modes with the largest mesh energy shares")
    ax_s.grid(alpha=0.3, axis="y")
    ax_s.legend(fontsize=8)
    return save_figure(fig, path)


def _plot_train_modes(result: ModalAnalysis, path: Path) -> Path:
    names = result.cycle.mesh_names
    fig, (ax_e, ax_z, ax_s) = new_figure(3, 1, figsize=(12, 12), gridspec_kw={"height_ratios": [3, 2, 3]})
    freqs = np.array([m.frequency_hz for m in result.modes])
    zeta = np.array([m.damping_ratio for m in result.modes])
    top = 0.0
    spread = 0.004 * (freqs.max() - freqs.min())
    for k, name in enumerate(names):
        colour = MESH_COLOURS[k % len(MESH_COLOURS)]
        share = np.array([m.mesh_energy_shares[name] for m in result.modes])
        top = max(top, float(share.max()))
        shift = (k - (len(names) - 1) / 2) * spread
        ax_e.vlines(freqs + shift, 0.0, share, color=colour, lw=2.0, label=f"mesh {name}")
        mode = result.mesh_mode_of(name)
        best = mode.mesh_energy_shares[name]
        ax_e.plot([mode.frequency_hz + shift], [best], "o", color=colour, ms=8)
        ax_e.annotate(
            f"{name} mesh mode {mode.frequency_hz:.0f} Hz",
            (mode.frequency_hz + shift, best),
            textcoords="offset points",
            xytext=(-150, 4),
            color=colour,
        )
    ax_e.set_ylim(0.0, max(0.2, top * 1.2))
    ax_e.set_ylabel("share of the mesh's strain energy [-]")
    stiff = ", ".join(f"{n} {result.mesh_stiffnesses_n_per_m[n] / 1e6:.0f}" for n in names)
    ax_e.set_title(f"modes at {result.torque_nm:g} N m, mesh stiffness {result.mesh_stiffness} ({stiff} N/um)")
    ax_z.plot(freqs, zeta, "s", color="0.3")
    ax_z.set_ylabel("damping ratio [-]")
    for ax in (ax_e, ax_z):
        ax.set_xlabel("natural frequency [Hz]")
        ax.grid(alpha=0.3)
    ax_e.legend(fontsize=8, loc="upper left")
    dofs = result.dof_names
    x = np.arange(len(dofs))
    width = 0.8 / len(names)
    for k, name in enumerate(names):
        m = result.mesh_mode_of(name)
        ax_s.bar(
            x + (k - (len(names) - 1) / 2) * width,
            [m.kinetic_energy_share[n] for n in dofs],
            width,
            color=MESH_COLOURS[k % len(MESH_COLOURS)],
            label=f"{name} mesh mode {m.frequency_hz:.0f} Hz",
        )
    ax_s.set_xticks(x, dofs, rotation=70, fontsize=7)
    ax_s.set_ylabel("kinetic energy share [-]")
    ax_s.set_title("mode shapes by dof: the mesh mode of each mesh")
    ax_s.grid(alpha=0.3, axis="y")
    ax_s.legend(fontsize=8)
    return save_figure(fig, path)


def _plot_train_campbell(result: ModalAnalysis, transmission, speed_rpm: tuple[float, float], path: Path) -> Path:
    fig, ax = new_figure(1, 1, figsize=(11, 7.5))
    low, high = speed_rpm
    n = np.linspace(low, high, 200)
    lines = campbell_excitations(transmission)
    names = result.cycle.mesh_names
    top = max(max(lines.values()) * high, max(result.mesh_modes_hz.values())) * 1.05
    for k, name in enumerate(names):
        colour = MESH_COLOURS[k % len(MESH_COLOURS)]
        mode_hz = result.mesh_modes_hz[name]
        ax.axhline(mode_hz, color=colour, lw=2.0, label=f"{name} mesh mode {mode_hz:.0f} Hz")
        for label, per_rpm in lines.items():
            if not label.startswith(f"{name} "):
                continue
            harmonic = int(label.split()[1].rstrip("x"))
            ax.plot(n, per_rpm * n, color=colour, lw=1.4, alpha=1.0 - 0.12 * (harmonic - 1), label=f"{label}")
            speed = mode_hz / per_rpm
            if low <= speed <= high:
                ax.plot([speed], [mode_hz], "o", color=colour, ms=6)
                ax.annotate(f"{speed:.0f}", (speed, mode_hz), textcoords="offset points", xytext=(3, 5), fontsize=7)
    first = True
    for label, per_rpm in lines.items():
        if label.startswith("shaft"):
            ax.plot(n, per_rpm * n, color="0.4", lw=1.0, ls="--", label="shaft speeds (1x)" if first else None)
            first = False
    marked = {id(result.mesh_mode_of(name)) for name in names}
    for m in result.modes:
        if m.frequency_hz <= top and id(m) not in marked:
            ax.axhline(m.frequency_hz, color="0.75", lw=0.6, ls=":")
    ax.set_xlim(low, high)
    ax.set_ylim(0.0, top)
    ax.set_xlabel("input speed [rpm]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title(
        f"Campbell diagram at {result.torque_nm:g} N m: each mesh's GMF harmonics 1-5 and its mesh mode\n"
        "(crossings marked with their input speed [rpm]; dotted: the other modes)"
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", ncol=2)
    return save_figure(fig, path)


def plot_campbell(result: ModalAnalysis, transmission, speed_rpm: tuple[float, float], path: Path) -> Path:
    """Campbell diagram: GMF harmonics 1-5 and each shaft's rotation (1x) against the input speed, over
    horizontal lines at the natural frequencies (the mesh mode in red); crossings of a GMF harmonic
    with the mesh mode are marked with their speed. A train of several meshes: each mesh's GMF
    harmonics and its mesh mode in its colour, each shaft's rotation dashed."""
    if len(result.cycle.mesh_names) > 1:
        return _plot_train_campbell(result, transmission, speed_rpm, path)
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
