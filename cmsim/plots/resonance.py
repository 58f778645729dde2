"""The resonance curve of a speed sweep: DTE fluctuation, dynamic factor and contact loss against GMF.

One curve per (torque, friction) of the dataset, the natural frequencies of
the linearised system at that torque as vertical lines: the mesh mode (the
mode holding the largest share of the mesh strain energy) labelled, its 1/2
and 1/3 (where the second and third GMF harmonics excite it) dashed and
dotted, the other modes thin grey.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from ..features.resonance import resonance_figures
from ._common import new_figure, save_figure

__all__ = ["dataset_transmission", "plot_resonance", "resonance_figure", "resonance_table", "system_modes"]

#: the channels the curve is computed from ([record].channels groups dte and mesh_forces)
NEEDED = ("dte_m", "mesh_force_n")


def dataset_transmission(ds):
    """The transmission of a dataset: the one of the scenario its manifest stores."""
    import copy

    from ..engine.scenario import scenario_from_mapping

    return scenario_from_mapping(copy.deepcopy(ds.manifest["scenario"])).transmission


def resonance_table(ds, transmission=None) -> pd.DataFrame:
    """The resonance figures of every record of a dataset, with its operating point.

    Parameters
    ----------
    ds : Dataset
        A dataset opened by :func:`cmsim.load_dataset`, keeping the channels
        ``dte_m`` and ``mesh_force_n``, at constant torque and speed.
    transmission : Transmission, optional
        The machine (for z1 / z2 and the base radius of gear 1); default the
        dataset's own.

    Returns
    -------
    pandas.DataFrame
        One row per record, sorted by torque, friction and GMF: ``record_id``,
        ``torque_nm`` [N m], ``friction``, ``speed_rpm`` [rpm], ``gmf_hz``
        [Hz], ``dte_fluctuation_rms_m`` [m], ``dynamic_factor`` [1] and
        ``contact_loss_fraction`` [1]
        (:func:`cmsim.features.resonance.resonance_figures`, with T1 =
        torque_nm x z1 / z2).

    Raises
    ------
    InputError
        ("--kind") when a channel is missing or a record has a torque or
        speed profile.
    """
    lacking = [c for c in NEEDED if c not in ds.channels]
    if lacking:
        raise InputError(
            "--kind",
            f"resonance needs the channels {', '.join(lacking)}: add the groups 'dte' and 'mesh_forces' "
            "to the scenario's record.channels",
        )
    cases = ds.cases.set_index("record_id")
    for key in ("torque_profile", "speed_profile"):
        if key in cases and (cases[key] != "constant").any():
            raise InputError("--kind", f"resonance needs records at constant torque and speed; the dataset has a {key}")
    transmission = dataset_transmission(ds) if transmission is None else transmission
    ratio = transmission.gear1.teeth / transmission.gear2.teeth
    r_b = transmission.gear1.base_radius_m
    rows = []
    for ids, arrays in ds.iter_records(list(NEEDED)):
        sub = cases.loc[ids]
        fig = resonance_figures(arrays["dte_m"], arrays["mesh_force_n"], sub["torque_nm"].to_numpy() * ratio, r_b)
        rows.append(
            pd.DataFrame(
                {
                    "record_id": ids,
                    "torque_nm": sub["torque_nm"].to_numpy(float),
                    "friction": sub["friction"].to_numpy(float),
                    "speed_rpm": sub["speed_rpm"].to_numpy(float),
                    "gmf_hz": sub["gmf_hz"].to_numpy(float),
                    **fig,
                }
            )
        )
    table = pd.concat(rows, ignore_index=True)
    return table.sort_values(["torque_nm", "friction", "gmf_hz"], ignore_index=True)


def system_modes(transmission, torque_nm: float, friction: float) -> tuple[np.ndarray, float]:
    """Natural frequencies [Hz] and the mesh mode [Hz] of the transmission at a load torque and friction.

    The modes of the system linearised about its static equilibrium with the
    mesh averaged over its cycle (:func:`cmsim.dynamics.modes.modal_analysis`);
    the mesh mode is the one with the largest share of the mesh strain energy.
    """
    from ..dynamics.modes import modal_analysis
    from ..dynamics.options import RunOptions

    options = RunOptions(torque_nm=torque_nm, speed_rpm=1000.0, duration_s=0.01, friction=friction)
    analysis = modal_analysis(transmission, torque_nm, options=options)
    return np.array([m.frequency_hz for m in analysis.modes]), float(analysis.mesh_mode_hz)


def plot_resonance(ds, path: Path, transmission=None, modes=system_modes) -> Path:
    """Draw :func:`resonance_figure` to the PNG ``path``; returns ``path``."""
    return save_figure(resonance_figure(ds, transmission, modes), path)


def resonance_figure(ds, transmission=None, modes=system_modes):
    """The resonance curve of a speed-sweep dataset (a matplotlib Figure).

    Parameters
    ----------
    ds : Dataset
        The dataset (see :func:`resonance_table`).
    transmission : Transmission, optional
        The machine; default the dataset's own.
    modes : callable
        ``modes(transmission, torque_nm, friction)`` -> (natural frequencies
        [Hz], mesh-mode frequency [Hz]); default :func:`system_modes`.

    Returns
    -------
    matplotlib.figure.Figure
        Three panels against GMF [Hz]: the RMS of the DTE
        fluctuation [um], the dynamic factor [1] and the contact-loss share
        [%]; one curve per (torque, friction); the natural frequencies within
        the GMF range as vertical lines (the mesh mode in the legend, its 1/2
        and 1/3 as subharmonic excitations).
    """
    transmission = dataset_transmission(ds) if transmission is None else transmission
    table = resonance_table(ds, transmission)
    groups = list(table.groupby(["torque_nm", "friction"], sort=True))
    several_frictions = table["friction"].nunique() > 1
    fig, axes = new_figure(3, 1, figsize=(9, 9), sharex=True)
    lo, hi = table["gmf_hz"].min(), table["gmf_hz"].max()
    for i, ((torque, friction), g) in enumerate(groups):
        color = f"C{i % 10}"
        label = f"{torque:g} N m" + (f", friction {friction:g}" if several_frictions else "")
        axes[0].plot(g["gmf_hz"], g["dte_fluctuation_rms_m"] * 1e6, "o-", ms=2.5, lw=1.0, color=color, label=label)
        axes[1].plot(g["gmf_hz"], g["dynamic_factor"], "o-", ms=2.5, lw=1.0, color=color)
        axes[2].plot(g["gmf_hz"], g["contact_loss_fraction"] * 100.0, "o-", ms=2.5, lw=1.0, color=color)
        freqs, mesh_hz = modes(transmission, float(torque), float(friction))
        for j, ax in enumerate(axes):
            for f in freqs:
                if lo <= f <= hi and not np.isclose(f, mesh_hz):
                    ax.axvline(f, color="0.6", lw=0.5, zorder=0)
            for div, ls, name in ((1, "-", f"mesh mode {mesh_hz:.0f} Hz"), (2, "--", "/ 2"), (3, ":", "/ 3")):
                if lo <= mesh_hz / div <= hi:
                    tag = f"{label}: {name}" if j == len(axes) - 1 else None
                    ax.axvline(mesh_hz / div, color=color, lw=1.2, ls=ls, zorder=1, label=tag)
    axes[0].set_ylabel("DTE fluctuation RMS [um]")
    axes[1].set_ylabel("dynamic factor F_max / (T1 / r_b1) [1]")
    axes[2].set_ylabel("contact loss [% of time]")
    axes[2].set_xlabel("gear-mesh frequency GMF [Hz]")
    axes[0].set_title("resonance curve (grey: natural frequencies of the linearised system)")
    axes[0].legend(fontsize=8, loc="upper left")
    axes[2].legend(fontsize=7, loc="upper right", title="mesh mode and its subharmonic excitations", title_fontsize=7)
    for ax in axes:
        ax.grid(alpha=0.3)
    return fig
