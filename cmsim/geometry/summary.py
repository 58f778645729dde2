"""The geometry of a transmission as one plain, JSON-ready dictionary."""

from __future__ import annotations

from ..units import rad_to_deg
from .bearing import orders_of_bearing
from .pair import PairGeometry, pair_geometry

__all__ = ["geometry_summary", "train_geometry_summary"]


def geometry_summary(transmission) -> tuple[dict, PairGeometry]:
    """Radii of both generated teeth, contact ratios and bearing orders [SI].

    Returns the dictionary printed by ``cmsim geometry --json`` and the
    :class:`PairGeometry` it was read from.
    """
    pair = pair_geometry(transmission)
    gears = {}
    for name, tooth, sap in (
        ("gear1", pair.tooth1, pair.sap_radius_1_m),
        ("gear2", pair.tooth2, pair.sap_radius_2_m),
    ):
        gears[name] = {
            "teeth": tooth.teeth,
            "pitch_radius_m": tooth.pitch_radius_m,
            "base_radius_m": tooth.base_radius_m,
            "tip_radius_m": tooth.tip_radius_m,
            "root_radius_m": tooth.root_radius_m,
            "form_radius_m": tooth.form_radius_m,
            "sap_radius_m": sap,
            "involute_end_radius_m": tooth.involute_end_radius_m,
            "pitch_thickness_m": tooth.pitch_thickness_m,
        }
    bearings = {}
    for node, bearing in transmission.bearings.items():
        orders = orders_of_bearing(bearing)
        bearings[node] = {
            "pitch_diameter_m": bearing.pitch_diameter_m,
            "diametral_clearance_m": bearing.diametral_clearance_m,
            "radial_play_m": bearing.radial_play_m,
            "ftf_order": orders.ftf,
            "bpfo_order": orders.bpfo,
            "bpfi_order": orders.bpfi,
            "bsf_order": orders.bsf,
        }
    summary = {
        **gears,
        "center_distance_m": pair.center_distance_m,
        "working_pressure_angle_deg": rad_to_deg(pair.working_pressure_angle_rad),
        "base_pitch_m": pair.base_pitch_m,
        "contact_ratio": pair.contact_ratio,
        "contact_ratio_sharp_tips": pair.contact_ratio_sharp_tips,
        "length_of_contact_m": pair.length_of_contact_m,
        "single_contact_radius_gear1_m": [
            pair.radius_on_gear1_m(pair.single_contact_start_m),
            pair.radius_on_gear1_m(pair.single_contact_end_m),
        ],
        "bearings": bearings,
    }
    return summary, pair


def train_geometry_summary(train) -> tuple[dict, dict[str, PairGeometry]]:
    """The geometry of every mesh of a drivetrain, its shafts and its bearings [SI].

    Parameters
    ----------
    train : cmsim.drivetrain.Drivetrain
        The train (read through its methods ``mesh_pair``, ``speed_factors``,
        ``shaft_positions``, ``gear``; this layer does not import the train model).

    Returns
    -------
    dict
        ``shafts``: speed factor (signed, over the input shaft's) and centre
        position [m] of each shaft; ``meshes``: per mesh its gears, the
        figures of :func:`geometry_summary` of its pair (driver as
        ``gear1``) without the bearings, and ``gmf_order``, the mesh
        frequency over the input shaft's rotation frequency,
        z_driver |factor of the driver's shaft|; ``bearings``: per bearing
        its shaft, node, the shaft's speed factor and the figures of
        :func:`geometry_summary` (defect orders per revolution of its own
        shaft).
    dict of str to PairGeometry
        The pair of each mesh.
    """
    factors = train.speed_factors()
    positions = train.shaft_positions()
    shafts = {name: {"speed_factor": factors[name], "position_m": list(positions[name])} for name in factors}
    meshes, pairs = {}, {}
    for mesh in train.meshes:
        pair_summary, pairs[mesh.name] = geometry_summary(train.mesh_pair(mesh.name))
        del pair_summary["bearings"]
        driver = train.gear(mesh.driver)
        meshes[mesh.name] = {
            "driver": mesh.driver,
            "driven": mesh.driven,
            "gmf_order": driver.gear.teeth * abs(factors[driver.shaft]),
            **pair_summary,
        }
    bearings = {}
    for b in train.bearings:
        orders = orders_of_bearing(b.bearing)
        bearings[b.name] = {
            "shaft": b.shaft,
            "node": b.node,
            "shaft_speed_factor": factors[b.shaft],
            "pitch_diameter_m": b.bearing.pitch_diameter_m,
            "diametral_clearance_m": b.bearing.diametral_clearance_m,
            "radial_play_m": b.bearing.radial_play_m,
            "ftf_order": orders.ftf,
            "bpfo_order": orders.bpfo,
            "bpfi_order": orders.bpfi,
            "bsf_order": orders.bsf,
        }
    return {"train": train.name, "shafts": shafts, "meshes": meshes, "bearings": bearings}, pairs
