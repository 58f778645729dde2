"""Orbits of a node of a dataset: one record per torque, its last revolutions, the bearing's clearance circle."""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ._common import new_figure
from .dataset_select import Selection
from .labels import format_values

__all__ = ["REVOLUTIONS", "orbit_figure", "orbit_node", "radial_play_m"]

#: revolutions of the slowest shaft drawn at the end of each record
REVOLUTIONS = 3
#: the columns fixed to one value before one record per torque is drawn
_FIXED = ("fault_class", "speed_rpm", "friction", "cage_slip", "fault_severity")


def orbit_node(channels, channel: str | None) -> str:
    """The node whose orbit is drawn: ``channel`` (a node name, or its ``<node>_x_m`` / ``<node>_y_m``),
    else the first node the dataset keeps x and y of; refused, listing the nodes there are."""
    nodes = [c[: -len("_x_m")] for c in channels if c.endswith("_x_m") and f"{c[: -len('_x_m')]}_y_m" in channels]
    if not nodes:
        raise InputError("--kind", "orbit needs the 'orbits' channels in the dataset's record.channels")
    if channel is None:
        return nodes[0]
    name = channel.removesuffix("_x_m").removesuffix("_y_m")
    if name not in nodes:
        allowed = ", ".join(nodes)
        raise InputError("--channel", f"'{channel}' is not a node with an orbit in the dataset; allowed: {allowed}")
    return name


def radial_play_m(machine, node: str) -> float | None:
    """The radial play [m] of the bearing at ``node`` (a Transmission's or a Drivetrain's); None elsewhere."""
    bearings = getattr(machine, "bearings", None)
    if isinstance(bearings, dict) or hasattr(bearings, "items"):
        b = dict(bearings).get(node)
        return None if b is None else float(b.radial_play_m)
    for b in bearings or ():
        if node in (getattr(b, "node", None), getattr(b, "name", None)):
            return float(b.bearing.radial_play_m)
    return None


def _value_key(value):
    """``healthy`` first, then numbers ascending, then text alphabetically."""
    if str(value) == "healthy":
        return (0, 0.0, "")
    if isinstance(value, int | float | np.integer | np.floating):
        return (1, float(value), "")
    return (2, 0.0, str(value))


def _slowest_shaft_hz(table) -> np.ndarray:
    """Per record, the slowest shaft frequency [Hz] among the cases' ``shaft*_hz`` columns."""
    columns = [c for c in table.columns if c.startswith("shaft") and c.endswith("_hz")]
    if not columns:
        raise InputError("--kind", "orbit needs the shaft frequencies of the cases (shaft*_hz columns)")
    return table[columns].astype(float).min(axis=1).to_numpy()


def orbit_figure(ds, sel: Selection, node: str, machine=None):
    """The orbit of ``node`` at each torque: one record each, of one value of every other operating column.

    Of each column that varies in the selection (fault class, speed, friction, cage slip, severity) the first
    value is kept (``healthy`` first) and named in the title; ``--where`` chooses others. Each orbit is the
    last :data:`REVOLUTIONS` revolutions of the slowest shaft; the clearance circle is the bearing's radial
    play (:attr:`cmsim.transmission.BallBearing.radial_play_m`).
    """
    table = sel.table
    chosen = []
    for column in _FIXED:
        if column in table and table[column].nunique() > 1:
            values = sorted(set(table[column]), key=_value_key)
            table = table[table[column] == values[0]]
            chosen.append(f"{format_values(column, [values[0]])} (of {len(values)})")
        elif column in table and len(table):
            chosen.append(format_values(column, [table[column].iloc[0]]))
    table = table.sort_values(["torque_nm", "record_id"]).drop_duplicates("torque_nm")
    need = [f"{node}_x_m", f"{node}_y_m"]
    slowest = dict(zip(table["record_id"], _slowest_shaft_hz(table), strict=True))
    fs = ds.sample_rate_hz
    orbits = {}
    for ids, arrays in ds.iter_records(need):
        for i, rid in enumerate(ids):
            if rid in slowest:
                span = int(round(REVOLUTIONS * fs / slowest[rid]))
                orbits[rid] = (arrays[need[0]][i][-span:] * 1e6, arrays[need[1]][i][-span:] * 1e6, span)
    fig, ax = new_figure(figsize=(7, 6.5))
    play = radial_play_m(machine, node) if machine is not None else None
    if play is not None:
        circle = np.linspace(0.0, 2.0 * np.pi, 361)
        r_um = play * 1e6
        ax.plot(r_um * np.cos(circle), r_um * np.sin(circle), "k--", lw=0.9, label=f"clearance {r_um:.3g} um")
    for i, (rid, torque) in enumerate(zip(table["record_id"], table["torque_nm"], strict=True)):
        xs, ys, _ = orbits[rid]
        ax.plot(xs, ys, lw=0.7, color=f"C{i % 10}", label=f"{float(torque):g} N m")
    revs = min([REVOLUTIONS, *(ds.samples_per_record * f / fs for f in slowest.values())])
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"{node} x [um]")
    ax.set_ylabel(f"{node} y [um]")
    ax.set_title(
        f"orbit of node {node}: last {revs:.3g} revolutions of the slowest shaft, one record per torque\n"
        + "; ".join(chosen)
        + (f"; where {sel.where}" if sel.where else ""),
        fontsize=9,
        loc="left",
    )
    ax.legend(fontsize=8, title="torque", title_fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(alpha=0.3)
    return fig
