"""Closed-form involute relations (ISO 21771 notation), SI units.

These are the textbook formulas that the generated tooth is checked against
and that the mesh geometry uses where the involute is exact.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

__all__ = [
    "involute_function",
    "inverse_involute",
    "pressure_angle_at_radius",
    "tooth_thickness_involute",
    "working_pressure_angle",
]


def involute_function(angle_rad: ArrayLike) -> np.ndarray | float:
    """The involute function inv(alpha) = tan(alpha) - alpha.

    Parameters
    ----------
    angle_rad : float or array
        Profile angle alpha [rad].

    Returns
    -------
    float or numpy.ndarray
        inv(alpha) [rad].

    References
    ----------
    .. [1] ISO 21771:2007, *Gears - Cylindrical involute gears and gear
       pairs - Concepts and geometry*, eq. (8).
    """
    return np.tan(angle_rad) - angle_rad


def inverse_involute(value: float) -> float:
    """The profile angle whose involute function is ``value``: inv(alpha) = value, alpha in [0, pi/2).

    Parameters
    ----------
    value : float
        inv(alpha) [rad], >= 0.

    Returns
    -------
    float
        alpha [rad], solved to 1e-15 (Brent's method).

    Raises
    ------
    ValueError
        If ``value`` < 0.

    References
    ----------
    .. [1] ISO 21771:2007, eq. (8) (the involute function inverted).
    """
    if value < 0:
        raise ValueError(f"inverse_involute needs a value >= 0, got {value}")
    if value == 0:
        return 0.0
    return brentq(lambda a: math.tan(a) - a - value, 0.0, math.pi / 2 - 1e-12, xtol=1e-15, rtol=1e-15)


def pressure_angle_at_radius(base_radius_m: float, radius_m: ArrayLike) -> np.ndarray:
    """Profile angle of the involute at a radius: cos(alpha_y) = r_b / r_y.

    Parameters
    ----------
    base_radius_m : float
        Base radius r_b [m].
    radius_m : float or array
        Radius r_y [m]; below r_b the angle is 0.

    Returns
    -------
    numpy.ndarray
        alpha_y [rad].

    References
    ----------
    .. [1] ISO 21771:2007, 5.4 (profile angle at a point of the involute).
    """
    return np.arccos(np.clip(base_radius_m / np.asarray(radius_m, dtype=float), -1.0, 1.0))


def tooth_thickness_involute(
    pitch_radius_m: float,
    base_radius_m: float,
    pitch_thickness_m: float,
    radius_m: ArrayLike,
) -> np.ndarray:
    """Arc tooth thickness at a radius on the involute.

    s_y = 2 r_y (s / (2 r) + inv(alpha) - inv(alpha_y)), with alpha the
    profile angle on the pitch circle and alpha_y at r_y.

    Parameters
    ----------
    pitch_radius_m : float
        Reference (pitch) radius r [m].
    base_radius_m : float
        Base radius r_b [m].
    pitch_thickness_m : float
        Arc tooth thickness s on the pitch circle [m].
    radius_m : float or array
        Radius r_y >= r_b at which the thickness is wanted [m].

    Returns
    -------
    numpy.ndarray
        Arc tooth thickness s_y [m].

    References
    ----------
    .. [1] ISO 21771:2007, 5.4.4.
    """
    alpha = math.acos(base_radius_m / pitch_radius_m)
    alpha_y = pressure_angle_at_radius(base_radius_m, radius_m)
    return (
        2.0
        * np.asarray(radius_m)
        * (pitch_thickness_m / (2.0 * pitch_radius_m) + involute_function(alpha) - involute_function(alpha_y))
    )


def working_pressure_angle(
    pressure_angle_rad: float,
    teeth_1: int,
    teeth_2: int,
    profile_shift_1: float,
    profile_shift_2: float,
) -> float:
    """Working pressure angle of a zero-backlash external spur pair.

    inv(alpha_w) = inv(alpha) + 2 tan(alpha) (x1 + x2) / (z1 + z2).

    Parameters
    ----------
    pressure_angle_rad : float
        Pressure angle alpha of the basic rack [rad].
    teeth_1, teeth_2 : int
        Numbers of teeth z1, z2.
    profile_shift_1, profile_shift_2 : float
        Profile shift coefficients x1, x2 [-].

    Returns
    -------
    float
        alpha_w [rad].

    References
    ----------
    .. [1] ISO 21771:2007, eq. (63).
    """
    inv_w = involute_function(pressure_angle_rad) + 2.0 * math.tan(pressure_angle_rad) * (
        profile_shift_1 + profile_shift_2
    ) / (teeth_1 + teeth_2)
    return inverse_involute(float(inv_w))
