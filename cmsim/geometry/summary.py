"""The geometry of a transmission as one plain, JSON-ready dictionary."""

from __future__ import annotations

from ..units import rad_to_deg
from .bearing import orders_of_bearing
from .pair import PairGeometry, pair_geometry

__all__ = ["geometry_summary"]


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
