"""The channels a record can keep and the groups that [record].channels names: the one table of them.

A group stands for its channels in a fixed order; ``mesh_forces`` stands for
:data:`MESH_FORCE_CHANNELS` and one channel ``mesh_force_pair<k>_n`` per tooth-pair slot of the mesh
tables (:func:`pair_slot_count`). :data:`CHANNELS` lists every other channel a record can keep.
"""

from __future__ import annotations

import re

from ..nodes import BEARING_NODES, NODES

__all__ = [
    "BEARING_CHANNEL_GROUPS",
    "CHANNELS",
    "CHANNEL_GROUPS",
    "MESH_FORCE_CHANNELS",
    "PAIR_CHANNEL",
    "expand_channels",
    "kept_channels",
    "pair_slot_count",
]

#: the resultant mesh forces that the group mesh_forces holds besides the per-pair forces
MESH_FORCE_CHANNELS = ("mesh_force_n", "mesh_force_reverse_n")

#: groups of [record].channels -> their channels, in the order a record keeps them
CHANNEL_GROUPS: dict[str, tuple[str, ...]] = {
    "bearing_forces": tuple(f"bearing_{n}_force_{c}_n" for n in BEARING_NODES for c in ("x", "y", "loa", "oloa")),
    "housing_accel": tuple(f"accel_{n}_m_s2" for n in BEARING_NODES),
    "dte": ("dte_m", "te_angular_m"),
    "tacho": ("tacho1", "tacho2"),
    "mesh_forces": MESH_FORCE_CHANNELS,
    "orbits": tuple(f"{n}_{c}_m" for n in NODES for c in ("x", "y")),
    "speeds": ("gear1_angle_rad", "gear1_speed_rad_s", "gear2_angle_rad", "gear2_speed_rad_s"),
    "power": ("input_torque_nm", "power_input_w", "power_output_w", "power_dissipated_w"),
    "operating": ("torque_nm", "speed_rpm"),
}

#: the groups of channels measured at a bearing ([features].channels)
BEARING_CHANNEL_GROUPS = ("bearing_forces", "housing_accel")

#: every channel a record can keep but the per-pair mesh forces (mesh_force_pair<k>_n: one per pair slot)
CHANNELS = (
    "time_s",
    *CHANNEL_GROUPS["operating"],
    *CHANNEL_GROUPS["speeds"],
    *CHANNEL_GROUPS["dte"],
    *MESH_FORCE_CHANNELS,
    "mesh_squeeze_force_n",
    "mesh_friction_torque_gear1_nm",
    "mesh_friction_torque_gear2_nm",
    *CHANNEL_GROUPS["power"],
    *CHANNEL_GROUPS["tacho"],
    *CHANNEL_GROUPS["bearing_forces"],
    *CHANNEL_GROUPS["housing_accel"],
    *CHANNEL_GROUPS["orbits"],
)

#: the name of a per-pair mesh force channel; group 1 is the pair slot
PAIR_CHANNEL = re.compile(r"mesh_force_pair(0|[1-9][0-9]*)_n")


def pair_slot_count() -> int:
    """Tooth-pair slots of every mesh table (the channels mesh_force_pair0_n ...): the gear-1 teeth
    around the mesh that the candidate contacts examine (:func:`cmsim.contact.candidates.pair_slots`)."""
    from ..contact.candidates import pair_slots

    return len(set(pair_slots()[0].tolist()))


def expand_channels(names, available) -> list[str]:
    """Channel names from groups and exact names, in a stable order, checked against ``available``."""
    out: list[str] = []
    for name in names:
        if name == "mesh_forces":
            group = [*MESH_FORCE_CHANNELS, *sorted(a for a in available if a.startswith("mesh_force_pair"))]
        else:
            group = CHANNEL_GROUPS.get(name, [name])
        for g in group:
            if g not in available:
                from ..errors import InputError, did_you_mean

                raise InputError(
                    "record.channels", f"'{name}' is not a channel or group{did_you_mean(name, available)}"
                )
            if g not in out:
                out.append(g)
    return out


def kept_channels(names) -> list[str]:
    """The channel names that [record].channels ``names`` (groups and names, checked) expand to."""
    pairs = [f"mesh_force_pair{j}_n" for j in range(pair_slot_count())]
    return expand_channels(names, [*CHANNELS, *pairs])
