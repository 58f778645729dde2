"""Mass and polar moment of inertia of a gear body from its generated outline.

The gear is the prism of face width b over the plane region between the
outline of all z generated teeth (:func:`~cmsim.geometry.tooth.generate_tooth`:
trochoidal fillets, involutes, tip roundings, tip lands) and the bore circle.
With the outline as a polygon of vertices p_i = (x_i, y_i), each tooth's
sector (from the middle of one tooth space to the next) is a fan of triangles
(0, p_i, p_i+1) with c_i = x_i y_i+1 - x_i+1 y_i and

    A = z sum c_i / 2 - pi r_bore^2,
    J_O = z sum c_i (x_i^2 + x_i x_i+1 + x_i+1^2 + y_i^2 + y_i y_i+1 + y_i+1^2) / 12 - pi r_bore^4 / 2,

the area [m^2] and polar second moment of area about the axis [m^4] (the
polygon formulas of e.g. W. D. Pilkey, *Analysis and Design of Elastic Beams*,
Wiley 2002, ch. 1); the mass is m = rho b A and the inertia J = rho b J_O.
The curve is dense (spacing m / 400 by default), so the polygon's chords miss
a relative area of order (spacing / radius)^2.
"""

from __future__ import annotations

import math

import numpy as np

from .tooth import generate_tooth

__all__ = ["gear_mass_properties", "outline_area_moments"]


def outline_area_moments(gear, *, spacing_m: float | None = None) -> tuple[float, float]:
    """Area [m^2] and polar second moment of area about the axis [m^4] of the gear's face, bore removed.

    Parameters
    ----------
    gear : cmsim.transmission.SpurGear
        Teeth, module, pressure angle, rack and tip-rounding coefficients,
        profile shift and bore radius are used (no backlash thinning).
    spacing_m : float, optional
        Spacing of the points of the generated flank [m]; default module / 400.

    Returns
    -------
    area_m2 : float
        A [m^2].
    polar_moment_m4 : float
        J_O [m^4].

    References
    ----------
    .. [1] W. D. Pilkey, *Analysis and Design of Elastic Beams*, Wiley 2002,
       ch. 1 (area and second moments of a polygon).
    """
    flank = generate_tooth(gear, spacing_m=spacing_m).points_m
    left = flank[::-1] * np.array([-1.0, 1.0])
    sector = np.concatenate([flank, left[1:]])  # space middle, up the right flank, down the left one
    x0, y0 = sector[:-1, 0], sector[:-1, 1]
    x1, y1 = sector[1:, 0], sector[1:, 1]
    cross = x0 * y1 - x1 * y0  # counter-clockwise: from x > 0 over the tip to x < 0
    area = gear.teeth * 0.5 * float(cross.sum())
    polar = gear.teeth * float(cross @ (x0 * x0 + x0 * x1 + x1 * x1 + y0 * y0 + y0 * y1 + y1 * y1)) / 12.0
    r_bore = gear.bore_radius_m
    return area - math.pi * r_bore**2, polar - 0.5 * math.pi * r_bore**4


def gear_mass_properties(
    gear, density_kg_m3: float | None = None, *, spacing_m: float | None = None
) -> tuple[float, float]:
    """Mass [kg] and polar moment of inertia about the axis [kg m^2] of the gear body (module doc).

    Parameters
    ----------
    gear : cmsim.transmission.SpurGear
        The gear; its ``face_width_m``, ``bore_radius_m`` and generated
        outline are used.
    density_kg_m3 : float, optional
        Density rho [kg/m^3]; default ``gear.density_kg_m3``.
    spacing_m : float, optional
        Spacing of the points of the generated flank [m]; default module / 400.

    Returns
    -------
    mass_kg : float
        m = rho b A [kg].
    inertia_kg_m2 : float
        J = rho b J_O [kg m^2].

    References
    ----------
    .. [1] W. D. Pilkey, *Analysis and Design of Elastic Beams*, Wiley 2002,
       ch. 1 (area and second moments of a polygon).
    """
    rho = gear.density_kg_m3 if density_kg_m3 is None else float(density_kg_m3)
    area, polar = outline_area_moments(gear, spacing_m=spacing_m)
    return rho * gear.face_width_m * area, rho * gear.face_width_m * polar
