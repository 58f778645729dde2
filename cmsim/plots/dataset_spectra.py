"""Spectral figures of a dataset: mean spectra per group, GMF-harmonic bars, the waterfall, envelope spectra.

Amplitudes are those of :func:`cmsim.features.spectrum.amplitude_spectrum` (Hann window, coherent gain
divided out: a sine of amplitude A on a bin reads A, in the channel's unit; Randall 2011, ch. 3) and of
:func:`cmsim.features.envelope.envelope_spectrum` (Hilbert envelope of a band; Randall & Antoni 2011).
Each group's line is the mean of the amplitude spectra of its records, interpolated onto a common
frequency axis: in Hz, or in orders of each record's GMF (envelope: of its bearing's shaft).
"""

from __future__ import annotations

import re

import numpy as np

from ..errors import InputError
from ..features.envelope import envelope_spectrum
from ..features.spectrum import amplitude_spectrum, harmonic_amplitudes
from ._common import new_figure
from .dataset_select import Selection

__all__ = [
    "DYNAMIC_RANGE_DB",
    "BEARING_LINES",
    "envelope_figure",
    "group_spectra",
    "harmonics_figure",
    "spectrum_figure",
    "waterfall_figure",
]

#: the waterfall's colour range below its peak [dB]
DYNAMIC_RANGE_DB = 60.0
#: the bearing defect frequencies marked on envelope spectra: column suffix -> name
BEARING_LINES = (("bpfo", "BPFO"), ("bpfi", "BPFI"), ("bsf", "BSF"), ("ftf", "FTF"))
_MAX_GMF_ORDER = 12.0


def mesh_columns(table) -> tuple[str, str]:
    """The GMF and shaft columns the spectra are read in: the seed's ``gmf_hz`` and ``shaft1_hz``, or a
    train's first mesh (``gmf_<mesh>_hz``) and its input shaft (the first ``shaft_<s>_hz``)."""
    if "gmf_hz" in table:
        return "gmf_hz", "shaft1_hz"
    gmf = next((c for c in table.columns if c.startswith("gmf_") and c.endswith("_hz")), None)
    shaft = next((c for c in table.columns if c.startswith("shaft") and c.endswith("_hz")), None)
    if gmf is None or shaft is None:
        raise InputError("--x", "the cases have no GMF or shaft frequency column; allowed: --x hz")
    return gmf, shaft


def _check_x(x: str) -> str:
    if x not in ("hz", "orders"):
        raise InputError("--x", f"'{x}' is not allowed; allowed: hz, orders")
    return x


def _records(ds, sel: Selection, channel: str):
    """(record id, samples) of the selected records, shard by shard."""
    wanted = set(sel.table["record_id"])
    for ids, arrays in ds.iter_records([channel]):
        for rid, values in zip(ids, arrays[channel], strict=True):
            if rid in wanted:
                yield rid, np.asarray(values, dtype=float)


def group_spectra(ds, sel: Selection, channel: str, *, x: str = "orders", envelope_band_hz=None, bearing=None):
    """The mean amplitude spectrum of ``channel`` of each group of ``sel``.

    Returns ``(axis, spectra)``: the frequency axis (Hz, or orders of each record's GMF; of its bearing's
    shaft for an envelope) and an array (groups, points) in the channel's unit, rows in ``sel.groups`` order.
    With ``envelope_band_hz`` the spectra are envelope spectra of that band.
    """
    x = _check_x(x)
    table = sel.table.set_index("record_id")
    if x == "orders":
        ref_column = _shaft_of(table, bearing) if envelope_band_hz is not None else mesh_columns(table)[0]
        reference = table[ref_column].astype(float)
    fs = ds.sample_rate_hz
    n = ds.samples_per_record
    df = fs / n
    if envelope_band_hz is not None:
        top_hz = min(fs / 2, 2.0 * (envelope_band_hz[1] - envelope_band_hz[0]))
        columns = [f"{bearing}_{k}_hz" for k, _ in BEARING_LINES if f"{bearing}_{k}_hz" in table]
        lines = [table[c].astype(float).max() for c in columns]
        top_hz = min(top_hz, 3.3 * max(lines)) if lines else top_hz
    else:
        gmf_column = mesh_columns(table)[0] if x == "orders" or any(c.startswith("gmf") for c in table) else None
        top_hz = min(fs / 2, _MAX_GMF_ORDER * table[gmf_column].astype(float).max()) if gmf_column else fs / 2
    if x == "orders":
        top = top_hz / float(reference.min()) if envelope_band_hz is not None else _MAX_GMF_ORDER
        step = df / float(reference.max()) / 2
    else:
        top, step = top_hz, df / 2
    axis = np.linspace(0.0, top, int(min(200_000, max(2400, np.ceil(top / step)))) + 1)
    index = {k: i for i, k in enumerate(sel.groups)}
    sums = np.zeros((len(sel.groups), axis.size))
    counts = np.zeros(len(sel.groups))
    for rid, values in _records(ds, sel, channel):
        if envelope_band_hz is not None:
            f, a = envelope_spectrum(values, fs, band_hz=tuple(envelope_band_hz))
        else:
            f, a = amplitude_spectrum(values, fs)
        if x == "orders":
            f = f / float(reference[rid])
        g = index[table.loc[rid, "group_key"]]
        sums[g] += np.interp(axis, f, a, right=np.nan)
        counts[g] += 1
    return axis, sums / np.maximum(counts, 1)[:, None]


def _x_label(x: str, envelope_shaft: str | None = None) -> str:
    if x == "hz":
        return "frequency [Hz]"
    if envelope_shaft is not None:
        return f"frequency / {envelope_shaft.removesuffix('_hz')} frequency [orders]"
    return "frequency / GMF [orders]"


def _title(ax, head: str, sel: Selection, what: str) -> None:
    width = int(ax.figure.get_figwidth() * 12)
    ax.set_title(f"{head}\n{sel.subtitle(what, width)}", fontsize=9, loc="left")


def spectrum_figure(ds, sel: Selection, channel: str, *, x: str = "orders"):
    """Mean amplitude spectrum of ``channel`` per group, one line each, amplitude in the channel's unit (log)."""
    unit = ds.units[channel]
    axis, spectra = group_spectra(ds, sel, channel, x=x)
    fig, ax = new_figure(figsize=(10, 5.5))
    floor = np.nanmax(spectra) * 10 ** (-DYNAMIC_RANGE_DB / 20) if np.isfinite(spectra).any() else 1e-12
    for i, key in enumerate(sel.groups):
        ax.semilogy(axis, np.maximum(spectra[i], floor), lw=0.8, color=f"C{i % 10}", label=sel.legend_label(key))
    if x == "orders":
        for k in range(1, int(_MAX_GMF_ORDER) + 1):
            ax.axvline(k, color="0.5", lw=0.4, alpha=0.4, zorder=0)
    ax.set_ylim(bottom=floor)
    ax.set_xlim(axis[0], axis[-1])
    ax.set_xlabel(_x_label(x))
    ax.set_ylabel(f"amplitude [{unit}]")
    _title(ax, f"mean spectrum of {channel}, one line per {sel.grouping}", sel, "each line the mean of its group")
    ax.legend(fontsize=8, title=sel.legend_title(), title_fontsize=8, loc="upper right", framealpha=0.85)
    ax.grid(alpha=0.3, which="both")
    return fig


def waterfall_figure(ds, sel: Selection, channel: str, *, x: str = "orders"):
    """One row per group: the mean spectrum in dB below its peak, down to :data:`DYNAMIC_RANGE_DB`."""
    unit = ds.units[channel]
    axis, spectra = group_spectra(ds, sel, channel, x=x)
    peak = float(np.nanmax(spectra))
    db = 20 * np.log10(np.maximum(spectra, peak * 1e-12) / peak)
    db = np.maximum(db, -DYNAMIC_RANGE_DB)
    fig, ax = new_figure(figsize=(10, 1.8 + 0.45 * max(3, len(sel.groups))))
    rows = np.arange(len(sel.groups))
    img = ax.pcolormesh(axis, rows, db, shading="nearest", vmin=-DYNAMIC_RANGE_DB, vmax=0.0, cmap="magma")
    fig.colorbar(img, ax=ax, label=f"amplitude [dB re {peak:.3g} {unit}]", pad=0.01)
    ax.set_yticks(rows, [sel.legend_label(k) for k in sel.groups], fontsize=8)
    ax.set_ylabel(sel.legend_title())
    ax.set_xlabel(_x_label(x))
    _title(
        ax,
        f"spectrum of {channel} per {sel.grouping} (dB below the peak, {DYNAMIC_RANGE_DB:g} dB range)",
        sel,
        "each row the mean of its group",
    )
    return fig


def harmonics_figure(ds, sel: Selection, channel: str, *, count: int = 5):
    """The first ``count`` GMF harmonics of ``channel``, mean of each group's records (flat-top amplitudes)."""
    unit = ds.units[channel]
    table = sel.table.set_index("record_id")
    gmf_column, shaft_column = mesh_columns(table)
    values = {k: [] for k in sel.groups}
    for rid, x in _records(ds, sel, channel):
        gmf, shaft = float(table.loc[rid, gmf_column]), float(table.loc[rid, shaft_column])
        try:
            h = harmonic_amplitudes(x, ds.sample_rate_hz, gmf, range(1, count + 1), period_hz=shaft)
        except ValueError:
            h = harmonic_amplitudes(x, ds.sample_rate_hz, gmf, range(1, count + 1))
        values[table.loc[rid, "group_key"]].append(h)
    fig, ax = new_figure(figsize=(max(7, 1.2 + 0.9 * len(sel.groups)), 5))
    width = 0.8 / count
    pos = np.arange(len(sel.groups))
    for k in range(count):
        ax.bar(
            pos + (k - (count - 1) / 2) * width,
            [np.mean(values[g], axis=0)[k] for g in sel.groups],
            width,
            label=f"{k + 1} x GMF",
        )
    ax.set_xticks(pos, [sel.legend_label(g).replace(", ", "\n") for g in sel.groups], fontsize=8)
    ax.set_xlabel(sel.legend_title())
    ax.set_ylabel(f"amplitude [{unit}]")
    _title(ax, f"first {count} GMF harmonics of {channel} per {sel.grouping}", sel, "each bar the mean of its group")
    ax.legend(fontsize=8, ncol=count, loc="upper left")
    ax.grid(alpha=0.3, axis="y")
    return fig


def bearing_of(channel: str, table) -> str | None:
    """The bearing a channel is measured at (``accel_1b1_m_s2``, ``bearing_1b1_force_loa_n`` -> ``1b1``), when
    the cases hold its defect frequencies; else the bearing of the first bearing fault, else the first bearing."""
    found = re.match(r"^(?:accel_(.+)_m_s2|bearing_(.+)_force_[a-z]+_n)$", channel)
    name = next((g for g in found.groups() if g), None) if found else None
    if name is not None and f"{name}_bpfo_hz" in table:
        return name
    if "fault_location" in table:
        for loc in table["fault_location"].astype(str):
            if f"{loc}_bpfo_hz" in table:
                return loc
    return next((c[: -len("_bpfo_hz")] for c in table.columns if c.endswith("_bpfo_hz")), None)


def _shaft_of(table, bearing) -> str:
    """The shaft-frequency column of a bearing's shaft: ``shaft<k>_hz`` for a seed node ``<k>b<j>``, else the
    first shaft column."""
    if bearing and f"shaft{bearing[0]}_hz" in table:
        return f"shaft{bearing[0]}_hz"
    return mesh_columns(table)[1]


def envelope_figure(ds, sel: Selection, channel: str, *, x: str = "orders", band_hz=(2000.0, 8000.0)):
    """Envelope spectrum of ``channel`` per group, the defect frequencies of its bearing marked (1, 2, 3 x)."""
    unit = ds.units[channel]
    table = sel.table
    bearing = bearing_of(channel, table)
    axis, spectra = group_spectra(ds, sel, channel, x=x, envelope_band_hz=band_hz, bearing=bearing)
    fig, ax = new_figure(figsize=(11, 5.5))
    for i, key in enumerate(sel.groups):
        ax.plot(axis, spectra[i], lw=0.8, color=f"C{i % 10}", label=sel.legend_label(key))
    shaft = _shaft_of(table, bearing) if x == "orders" else None
    styles = (("--", "tab:red"), ("-.", "tab:purple"), (":", "tab:brown"), ((0, (5, 1, 1, 1)), "0.4"))
    if bearing is not None:
        for (key, name), (style, colour) in zip(BEARING_LINES, styles, strict=True):
            column = f"{bearing}_{key}_hz"
            if column not in table:
                continue
            hz = float(table[column].astype(float).mean())
            where = hz / float(table[shaft].astype(float).mean()) if shaft else hz
            text = f"{name} {bearing} {hz:.4g} Hz" + (f" = {where:.4g} x" if shaft else "") + " (1, 2, 3 x)"
            for m in (1, 2, 3):
                if where * m <= axis[-1]:
                    ax.axvline(where * m, color=colour, lw=0.9, ls=style, alpha=0.8, label=text if m == 1 else None)
    ax.set_xlim(axis[0], axis[-1])
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel(_x_label(x, shaft))
    ax.set_ylabel(f"envelope amplitude [{unit}]")
    _title(
        ax,
        f"envelope spectrum of {channel} (band {band_hz[0]:g}-{band_hz[1]:g} Hz) per {sel.grouping}",
        sel,
        "each line the mean of its group",
    )
    ax.legend(fontsize=7, title=sel.legend_title(), title_fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(alpha=0.3)
    return fig
