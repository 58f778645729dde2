"""Gear-tooth generation by rack, gear-pair mesh geometry and bearing kinematics."""

from .bearing import BearingOrders, bearing_orders, orders_of_bearing
from .involute import inverse_involute, involute_function, tooth_thickness_involute, working_pressure_angle
from .mass import gear_mass_properties, outline_area_moments
from .pair import PairGeometry, contact_ratio_iso21771, gear2_rotation_rad, gear_outline, pair_geometry
from .tooth import (
    FILLET,
    INVOLUTE,
    ROOT,
    SEGMENT_NAMES,
    TIP_LAND,
    TIP_ROUNDING,
    ToothProfile,
    active_flank_radii,
    generate_tooth,
)

__all__ = [
    "FILLET",
    "INVOLUTE",
    "ROOT",
    "SEGMENT_NAMES",
    "TIP_LAND",
    "TIP_ROUNDING",
    "BearingOrders",
    "PairGeometry",
    "ToothProfile",
    "active_flank_radii",
    "bearing_orders",
    "contact_ratio_iso21771",
    "gear2_rotation_rad",
    "gear_mass_properties",
    "gear_outline",
    "generate_tooth",
    "inverse_involute",
    "involute_function",
    "orders_of_bearing",
    "outline_area_moments",
    "pair_geometry",
    "tooth_thickness_involute",
    "working_pressure_angle",
]
