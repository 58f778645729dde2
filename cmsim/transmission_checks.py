"""Checks of a whole transmission that no single part can make: the mesh, and what the integrator can step.

:class:`~cmsim.transmission.Transmission` calls :func:`check_mesh_geometry`
and :func:`check_dynamic_limits` when it is built, so that a transmission the
geometry, the contact analysis or the dynamic model cannot carry is refused
at once, in one line naming the field, instead of failing later.

Mesh geometry (ISO 21771:2007, 5.4, in radii). With base radii r_b1, r_b2,
centre distance a, cos(alpha_w) = (r_b1 + r_b2) / a and the length of the
line of action T1T2 = a sin(alpha_w) = sqrt(a^2 - (r_b1 + r_b2)^2):

- transverse contact ratio with sharp tips,
  eps = (sqrt(r_a1^2 - r_b1^2) + sqrt(r_a2^2 - r_b2^2) - a sin(alpha_w)) / p_b,
  and the generated one, with the involute end radii r_e (where the tip
  rounding takes over, :func:`~cmsim.geometry.tooth.active_flank_radii`) in
  place of r_a: the path of contact the contact analysis uses. Both must be
  >= 1: with less, the pair loses contact once per mesh cycle, which the
  mesh model cannot carry. The largest centre distance is the one with a
  generated ratio of 1: a = sqrt((e_1 + e_2 - p_b)^2 + (r_b1 + r_b2)^2),
  e_i = sqrt(r_ei^2 - r_bi^2);
- no interference: contact must start and end on the involutes, above each
  gear's form radius r_F (the top of its fillet):
  a sin(alpha_w) >= max(f_1 + e_2, f_2 + e_1), f_i = sqrt(r_Fi^2 - r_bi^2).

The closed-form involute relations the gears and the pair are checked with
(tip thickness, zero-backlash centre distance) are here too.

Dynamic limits. The compiled RK4 integrator sets its step from the highest
natural frequency of the linearised system (omega_max h <= 1.5, see
:class:`cmsim.dynamics.options.RunOptions`). Every linear element (shaft
segment, coupling, and the mesh with the ISO 6336-1 stiffness estimate
c_gamma b, c_gamma = 20 N/(mm um) x E / 210 GPa, between the effective
masses m_e = 1 / (r_b1^2 / J_1 + r_b2^2 / J_2 + 1 / m_1 + 1 / m_2)) has a natural frequency
f = sqrt(k (1/m_a + 1/m_b)) / (2 pi) (one mass for the input coupling, which
holds node 1b1 to the imposed rotation) that the system's highest frequency
is at least (Rayleigh quotient of the element's own mode shape); it must be
<= :data:`MAX_ELEMENT_FREQUENCY_HZ`, which keeps the step count per sample
moderate (about 10 at 75 kHz). The dampers are checked on the linear
structure as a whole: M q'' + C q' + K q = 0 with the shafts, couplings and
the mesh estimate in K and every viscous damper in C (bearings to the
housing, shaft segments, couplings, and the squeeze film of the mesh: seed
eq. 2, 12 pi mu b (R / (2 h_min))^1.5 along the line of action at the pitch
point, R = rho_1 rho_2 / (rho_1 + rho_2), rho_i = r_bi tan(alpha_w), h_min the
default film threshold of 1 um, for each of the ceil(eps) pairs in contact).
Its fastest decay rate, the largest |lambda| of the first-order system, must
be at most :data:`MAX_DECAY_RATE_PER_FREQUENCY` times its highest undamped
natural frequency omega_max, a lower bound of the step-setting frequency
(adding the bearings' stiffness only raises it): lightly damped modes have
|lambda| = omega, while an overdamped element decays at up to 2 zeta omega,
and then h |lambda| passes RK4's stability limit of about 2.8 and the
integration diverges. A refusal names the damper with the largest rate c / m
on one coordinate and the largest value that passes, bisected.

The bearings' Hertzian stiffness and the mesh stiffness of the contact
analysis grow with the load; the integrator's step follows them, at the cost
of more steps.
"""

from __future__ import annotations

import functools
import math

from cmsim.errors import InputError
from cmsim.nodes import SHAFT_SEGMENTS
from cmsim.validation import format_number

__all__ = [
    "DEFAULT_FILM_THICKNESS_MIN_M",
    "MAX_DECAY_RATE_PER_FREQUENCY",
    "MAX_ELEMENT_FREQUENCY_HZ",
    "MESH_STIFFNESS_PER_FACE_WIDTH_N_PER_M2",
    "center_distance_range_m",
    "check_dynamic_limits",
    "check_mesh_geometry",
    "check_thinned_tips",
    "contact_ratios",
    "mesh_stiffness_estimate_n_per_m",
    "tight_mesh_center_distance_m",
    "tip_thickness_m",
    "zero_backlash_center_distance_m",
]

#: the highest natural frequency of any linear element [Hz]
MAX_ELEMENT_FREQUENCY_HZ = 100e3
#: the largest decay rate |lambda| of the damped linear structure, per its highest natural frequency omega_max
MAX_DECAY_RATE_PER_FREQUENCY = 1.5
#: ISO 6336-1 mesh stiffness c_gamma of steel spur gears, 20 N/(mm um), per metre of face width [N/m^2]
MESH_STIFFNESS_PER_FACE_WIDTH_N_PER_M2 = 20e9
#: the Young's modulus c_gamma refers to [Pa]
_STEEL_MODULUS_PA = 210e9
#: the default film thickness threshold of the squeeze-film damping, RunOptions.film_thickness_min_m [m]
DEFAULT_FILM_THICKNESS_MIN_M = 1e-6

_GEAR_NODES = {"1R1": "gear1", "2R1": "gear2"}


# --------------------------------------------------------------------------
# mesh geometry
# --------------------------------------------------------------------------


def _inv(angle_rad: float) -> float:
    """The involute function inv(a) = tan(a) - a."""
    return math.tan(angle_rad) - angle_rad


def _inv_inverse(value: float) -> float:
    """The angle a in (0, pi/2) with inv(a) = ``value`` (> 0), by bisection."""
    lo, hi = 0.0, math.pi / 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if _inv(mid) < value:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def tip_thickness_m(gear, x: float) -> float:
    """Tip thickness [m] of ``gear`` with profile shift coefficient ``x`` (<= 0 if pointed).

    s_a = 2 r_a (s / (2 r) + inv(alpha) - inv(alpha_a)), cos(alpha_a) = r_b / r_a (ISO 21771).
    """
    alpha = gear.pressure_angle_rad
    m = gear.module_m
    r = gear.teeth * m / 2.0
    r_a = r + m * (gear.rack_dedendum_coef + x)
    r_b = r * math.cos(alpha)
    if r_a <= r_b:
        return -math.inf
    s = m * (math.pi / 2.0 + 2.0 * x * math.tan(alpha))
    return 2.0 * r_a * (s / (2.0 * r) + _inv(alpha) - _inv(math.acos(r_b / r_a)))


def zero_backlash_center_distance_m(t) -> float:
    """Working centre distance [m] of a zero-backlash mesh from the profile shifts (ISO 21771).

    a_w = (r1 + r2) cos(alpha) / cos(alpha_w), inv(alpha_w) = inv(alpha) + 2 tan(alpha) (x1 + x2) / (z1 + z2).

    Raises
    ------
    InputError
        At ``gear2.profile_shift_coef`` if no working pressure angle solves it.
    """
    g1, g2 = t.gear1, t.gear2
    alpha = g1.pressure_angle_rad
    x_sum = g1.profile_shift_coef + g2.profile_shift_coef
    r_sum = g1.pitch_radius_m + g2.pitch_radius_m
    if x_sum == 0.0:
        return r_sum
    target = _inv(alpha) + 2.0 * math.tan(alpha) * x_sum / (g1.teeth + g2.teeth)
    if not target > 0.0:
        limit = -_inv(alpha) * (g1.teeth + g2.teeth) / (2.0 * math.tan(alpha))
        raise InputError(
            "gear2.profile_shift_coef",
            f"{g2.profile_shift_coef!r} with gear1's {g1.profile_shift_coef!r} gives a "
            f"profile shift sum {format_number(x_sum)} without a zero-backlash working pressure angle; "
            f"allowed: x1 + x2 > {format_number(limit)}, or set center_distance_m",
        )
    alpha_w = _inv_inverse(target)
    return r_sum * math.cos(alpha) / math.cos(alpha_w)


def check_thinned_tips(t) -> None:
    """Refuse a backlash that thins a tooth tip below the room its tip rounding needs (InputError at backlash_m)."""
    for name, gear in (("gear1", t.gear1), ("gear2", t.gear2)):
        # Thinning by backlash/2 on the pitch circle turns the flanks by
        # (backlash/2) / r, i.e. thins the tip by (backlash/2) r_a / r.
        scale = gear.tip_radius_m / gear.pitch_radius_m
        thinned = gear.tip_thickness_m - 0.5 * t.backlash_m * scale
        rho = gear.tip_rounding_coef * gear.module_m
        if not thinned > 2.0 * rho:
            limit = 2.0 * (gear.tip_thickness_m - 2.0 * rho) / scale
            raise InputError(
                "backlash_m",
                f"{t.backlash_m!r} thins {name}'s tooth tip to {format_number(thinned)} m, no room "
                f"for its tip rounding of radius {format_number(rho)} m; allowed: >= 0 and < "
                f"{format_number(limit)}",
            )


def _flank_tangents(t) -> dict[str, float]:
    """Base radii, tangent lengths sqrt(r^2 - r_b^2) of tip, involute end and form circle, base pitch."""
    from cmsim.geometry.tooth import active_flank_radii

    out = {}
    for i, gear in ((1, t.gear1), (2, t.gear2)):
        rb = gear.base_radius_m
        form, end = active_flank_radii(gear, thinning_m=t.backlash_m / 2.0)
        out[f"rb{i}"] = rb
        out[f"tip{i}"] = math.sqrt(gear.tip_radius_m**2 - rb**2)
        out[f"end{i}"] = math.sqrt(end**2 - rb**2)
        out[f"form{i}"] = math.sqrt(form**2 - rb**2)
    out["pb"] = t.gear1.base_pitch_m
    return out


def _line_of_action_m(rb_sum: float, a: float) -> float:
    return math.sqrt(max(a * a - rb_sum * rb_sum, 0.0))


def contact_ratios(t, center_distance_m: float | None = None) -> tuple[float, float]:
    """Transverse contact ratios (sharp tips, generated) of ``t`` at a centre distance (module doc).

    Parameters
    ----------
    t : cmsim.transmission.Transmission
        The transmission (its gears and backlash).
    center_distance_m : float, optional
        Centre distance a [m]; default ``t.working_center_distance_m``.

    Returns
    -------
    (float, float)
        eps with sharp tips (ISO 21771) and with the tip roundings
        (involute end radii in place of the tip radii).
    """
    a = t.working_center_distance_m if center_distance_m is None else center_distance_m
    g = _flank_tangents(t)
    loa = _line_of_action_m(g["rb1"] + g["rb2"], a)
    return (g["tip1"] + g["tip2"] - loa) / g["pb"], (g["end1"] + g["end2"] - loa) / g["pb"]


def tight_mesh_center_distance_m(t) -> float:
    """Centre distance [m] at which the thinned teeth of ``t`` touch on both flanks (no backlash).

    a_0 = (r_b1 + r_b2) / cos(alpha_w0) with
    inv(alpha_w0) = inv(alpha) + 2 tan(alpha) (x1 + x2) / (z1 + z2) - j / (m (z1 + z2)), j the
    circumferential backlash of the thinning (ISO 21771: at alpha_w0 the tooth thicknesses on the
    working pitch circles fill its pitch). Closer, the teeth would have to pass through each other.
    """
    g1, g2 = t.gear1, t.gear2
    alpha = g1.pressure_angle_rad
    z_sum = g1.teeth + g2.teeth
    x_sum = g1.profile_shift_coef + g2.profile_shift_coef
    target = _inv(alpha) + 2.0 * math.tan(alpha) * x_sum / z_sum - t.backlash_m / (g1.module_m * z_sum)
    rb_sum = g1.base_radius_m + g2.base_radius_m
    return rb_sum / math.cos(_inv_inverse(target)) if target > 0.0 else rb_sum


def center_distance_range_m(t) -> tuple[float, float]:
    """The centre distances a [m] at which the gears of ``t`` mesh: low < a <= high.

    low: the tips clear the roots of the mating gear on the line of centres
    (r_a1 + r_f2 and r_f1 + r_a2), reach no lower than its form circle on
    the line of action (no interference with the fillet, module doc), and
    the teeth do not overlap on their back flanks
    (:func:`tight_mesh_center_distance_m`, where a = low itself is allowed).
    high: the generated contact ratio is 1 (module doc). If low >= high, no
    centre distance works.
    """
    g1, g2 = t.gear1, t.gear2
    g = _flank_tangents(t)
    rb_sum = g["rb1"] + g["rb2"]
    roots = max(g1.tip_radius_m + g2.root_radius_m, g1.root_radius_m + g2.tip_radius_m)
    loa_low = max(g["form1"] + g["end2"], g["form2"] + g["end1"])
    loa_high = g["end1"] + g["end2"] - g["pb"]
    low = max(roots, math.hypot(loa_low, rb_sum), tight_mesh_center_distance_m(t))
    return low, math.hypot(max(loa_high, 0.0), rb_sum)


def check_mesh_geometry(t) -> None:
    """Refuse a centre distance at which the gears of ``t`` collide, interfere or lose contact.

    Raises
    ------
    InputError
        At ``center_distance_m``, saying which (tips on the roots, tips below
        the form circle, contact ratio below 1 or no overlap at all) and the
        allowed range (:func:`center_distance_range_m`).
    """
    g1, g2 = t.gear1, t.gear2
    a = t.working_center_distance_m
    low, high = center_distance_range_m(t)
    tight = tight_mesh_center_distance_m(t)
    at_tight = low == tight
    if (a >= low * (1.0 - 1e-12) if at_tight else a > low) and a <= high:
        return
    given = (
        f"{a!r}"
        if t.center_distance_m is not None
        else f"None: the zero-backlash working centre distance {format_number(a)} m from profile shifts "
        f"{g1.profile_shift_coef!r} and {g2.profile_shift_coef!r}"
    )
    if not low < high:
        raise InputError(
            "center_distance_m",
            f"{given}: no centre distance lets these gears mesh (the tips clear the mating roots and form "
            f"circles only beyond {format_number(low)} m, the contact ratio is 1 at {format_number(high)} m); "
            f"allowed: more teeth, a larger addendum or less tip rounding",
        )
    allowed = (
        f"allowed: >= {format_number(low)} (no backlash: both flanks touch)"
        if at_tight
        else f"allowed: > {format_number(low)} (tips clear the mating roots and form circles)"
    ) + f" and <= {format_number(high)} (contact ratio 1 with the tip roundings)"
    if a > high:
        if a >= g1.tip_radius_m + g2.tip_radius_m:
            why = "the teeth no longer overlap (r_a1 + r_a2)"
        else:
            sharp, generated = contact_ratios(t, a)
            why = (
                f"the transverse contact ratio is {format_number(generated)} with the tip roundings "
                f"({format_number(sharp)} with sharp tips, ISO 21771): below 1, the teeth lose contact every "
                f"mesh cycle"
            )
    elif a <= max(g1.tip_radius_m + g2.root_radius_m, g1.root_radius_m + g2.tip_radius_m):
        why = "the teeth hit the roots of the mating gear"
    elif at_tight:
        why = "the teeth overlap on their back flanks (less than no backlash)"
    else:
        why = "a tooth tip reaches below the form circle of the mating gear (interference with its fillet)"
    raise InputError("center_distance_m", f"{given}: {why}; {allowed}")


# --------------------------------------------------------------------------
# dynamic limits
# --------------------------------------------------------------------------


def mesh_stiffness_estimate_n_per_m(t) -> float:
    """ISO 6336-1 mesh stiffness estimate c_gamma b E_r / 210 GPa [N/m] (module doc).

    b is the smaller face width, E_r = 2 E_1 E_2 / (E_1 + E_2).
    """
    e1, e2 = t.gear1.youngs_modulus_pa, t.gear2.youngs_modulus_pa
    face = min(t.gear1.face_width_m, t.gear2.face_width_m)
    return MESH_STIFFNESS_PER_FACE_WIDTH_N_PER_M2 * face * (2.0 * e1 * e2 / (e1 + e2)) / _STEEL_MODULUS_PA


def _masses(t) -> dict[tuple[str, str], tuple[str, float]]:
    """(node, "x" or "theta") -> (field path, mass [kg] or inertia [kg m^2])."""
    out = {}
    for node, b in t.bearings.items():
        out[(node, "x")] = (f"bearings.{node}.node_mass_kg", b.node_mass_kg)
        out[(node, "theta")] = (f"bearings.{node}.node_inertia_kg_m2", b.node_inertia_kg_m2)
    for node, name in _GEAR_NODES.items():
        gear = getattr(t, name)
        out[(node, "x")] = (f"{name}.mass_kg", gear.mass_kg)
        out[(node, "theta")] = (f"{name}.inertia_kg_m2", gear.inertia_kg_m2)
    out[("out", "theta")] = ("output_inertia_kg_m2", t.output_inertia_kg_m2)
    return out


def _frequency_hz(k: float, masses: list[float]) -> float:
    return math.sqrt(k * sum(1.0 / m for m in masses)) / (2.0 * math.pi)


def _check_frequency(stiffness_field: str, k: float, what: str, masses: list[tuple[str, float]], unit: str) -> None:
    """Refuse an element whose natural frequency exceeds the limit, naming its lightest mass."""
    f = _frequency_hz(k, [m for _, m in masses])
    if f <= MAX_ELEMENT_FREQUENCY_HZ:
        return
    field, lightest = min(masses, key=lambda item: item[1])
    others = sum(1.0 / m for name, m in masses if name != field)
    # smallest mass of `field` that brings the frequency to the limit
    need = (2.0 * math.pi * MAX_ELEMENT_FREQUENCY_HZ) ** 2 / k - others
    allowed = f">= {format_number(1.0 / need)}" if need > 0.0 else "none at this stiffness (the others are too light)"
    raise InputError(
        field,
        f"{lightest!r} with {what} ({stiffness_field} = {format_number(k)} {unit}) gives a natural frequency of "
        f"{format_number(f)} Hz, above the {format_number(MAX_ELEMENT_FREQUENCY_HZ)} Hz the integrator is "
        f"set up to step; allowed: {allowed} at this stiffness",
    )


def _squeeze_coefficient_per_viscosity(t) -> float:
    """Squeeze-film damping per unit viscosity of the mesh [N s/m / Pa s] (module doc).

    At the pitch point and the default film threshold, times the number of pairs that can be in contact
    at once (the sharp-tip contact ratio rounded up): each contact carries its own film.
    """
    rb1, rb2 = t.gear1.base_radius_m, t.gear2.base_radius_m
    alpha_w = math.acos(min(1.0, (rb1 + rb2) / t.working_center_distance_m))
    rho1, rho2 = rb1 * math.tan(alpha_w), rb2 * math.tan(alpha_w)
    r_eff = rho1 * rho2 / (rho1 + rho2)
    face = min(t.gear1.face_width_m, t.gear2.face_width_m)
    ratio = r_eff / (2.0 * DEFAULT_FILM_THICKNESS_MIN_M)
    pairs = math.ceil(contact_ratios(t)[0])
    return pairs * 12.0 * math.pi * face * ratio * math.sqrt(ratio)


def check_dynamic_limits(t) -> None:
    """Refuse element frequencies and damping the integrator cannot step (module doc).

    Raises
    ------
    InputError
        Naming the lightest mass of an element above
        :data:`MAX_ELEMENT_FREQUENCY_HZ`, or the damping coefficient (or the
        oil viscosity) that contributes most to a decay rate of the linear
        structure above :data:`MAX_DECAY_RATE_PER_FREQUENCY` times its highest
        natural frequency, with the largest value that would pass.
    """
    _dynamic_limits_hold(t)


@functools.lru_cache(maxsize=512)
def _dynamic_limits_hold(t) -> bool:
    """:func:`check_dynamic_limits`, once per distinct transmission (an equal one was checked already)."""
    masses = _masses(t)
    for key, (a, b) in SHAFT_SEGMENTS.items():
        s = t.shafts[key]
        path, what = f"shafts.{key}", f"shaft segment {key}"
        pair_x = [masses[(a, "x")], masses[(b, "x")]]
        pair_t = [masses[(a, "theta")], masses[(b, "theta")]]
        _check_frequency(f"{path}.flexion_stiffness_n_per_m", s.flexion_stiffness_n_per_m, what, pair_x, "N/m")
        _check_frequency(
            f"{path}.torsion_stiffness_n_m_per_rad", s.torsion_stiffness_n_m_per_rad, what, pair_t, "N m/rad"
        )
    for name, nodes in (
        ("input_coupling", [("1b1", "theta")]),
        ("output_coupling", [("2b2", "theta"), ("out", "theta")]),
    ):
        k = getattr(t, name).torsion_stiffness_n_m_per_rad
        pair = [masses[n] for n in nodes]
        _check_frequency(f"{name}.torsion_stiffness_n_m_per_rad", k, f"the {name.replace('_', ' ')}", pair, "N m/rad")
    _check_mesh_frequency(t)
    _check_decay_rates(t)
    return True


def _check_mesh_frequency(t) -> None:
    k_mesh = mesh_stiffness_estimate_n_per_m(t)
    terms = _mesh_mass_terms(t)
    f_mesh = _frequency_hz(k_mesh, [m for _, m in terms])
    if f_mesh <= MAX_ELEMENT_FREQUENCY_HZ:
        return
    field, lightest = min(terms, key=lambda item: item[1])
    value = _field_value(t, field)
    need = (2.0 * math.pi * MAX_ELEMENT_FREQUENCY_HZ) ** 2 / k_mesh - sum(1.0 / m for n, m in terms if n != field)
    scale = value / lightest  # r_b^2 for an inertia, 1 for a mass
    allowed = f">= {format_number(scale / need)}" if need > 0.0 else "none (the other gear is too light)"
    raise InputError(
        field,
        f"{value!r} gives the mesh (ISO 6336-1 stiffness estimate {format_number(k_mesh)} N/m) a natural "
        f"frequency of {format_number(f_mesh)} Hz, above the {format_number(MAX_ELEMENT_FREQUENCY_HZ)} Hz the "
        f"integrator is set up to step; allowed: {allowed} at this face width and Young's modulus",
    )


def _mesh_mass_terms(t) -> list[tuple[str, float]]:
    """The masses the mesh moves along its line of action: J / r_b^2 and m of both gears [kg]."""
    g1, g2 = t.gear1, t.gear2
    return [
        ("gear1.inertia_kg_m2", g1.inertia_kg_m2 / g1.base_radius_m**2),
        ("gear2.inertia_kg_m2", g2.inertia_kg_m2 / g2.base_radius_m**2),
        ("gear1.mass_kg", g1.mass_kg),
        ("gear2.mass_kg", g2.mass_kg),
    ]


def _linear_structure(t):
    """M (19,), K (19, 19) with the mesh estimate, and the dampers: (field, value, unit matrix of C)."""
    import numpy as np

    from cmsim.dynamics.assembly import assemble
    from cmsim.dynamics.dofs import N_DOF, THETA_OUT, dof

    system = assemble(t)
    alpha_w = math.acos(min(1.0, (t.gear1.base_radius_m + t.gear2.base_radius_m) / t.working_center_distance_m))
    g = np.zeros(N_DOF)  # the mesh approach along the line of action, as the kernel has it
    g[[dof("1R1", "x"), dof("1R1", "y")]] = (-math.cos(alpha_w), math.sin(alpha_w))
    g[dof("1R1", "theta")] = t.gear1.base_radius_m
    g[[dof("2R1", "x"), dof("2R1", "y")]] = (math.cos(alpha_w), -math.sin(alpha_w))
    g[dof("2R1", "theta")] = t.gear2.base_radius_m
    stiffness = system.stiffness + mesh_stiffness_estimate_n_per_m(t) * np.outer(g, g)

    def between(pairs):
        unit = np.zeros((N_DOF, N_DOF))
        for i, j in pairs:
            if j is None:
                unit[i, i] += 1.0
            else:
                unit[np.ix_([i, j], [i, j])] += np.array([[1.0, -1.0], [-1.0, 1.0]])
        return unit

    dampers = []
    for key, (a, b) in SHAFT_SEGMENTS.items():
        s = t.shafts[key]
        xy = [(dof(a, c), dof(b, c)) for c in ("x", "y")]
        dampers.append((f"shafts.{key}.flexion_damping_n_s_per_m", s.flexion_damping_n_s_per_m, between(xy)))
        rot = [(dof(a, "theta"), dof(b, "theta"))]
        dampers.append((f"shafts.{key}.torsion_damping_n_m_s_per_rad", s.torsion_damping_n_m_s_per_rad, between(rot)))
    c_in, c_out = t.input_coupling.torsion_damping_n_m_s_per_rad, t.output_coupling.torsion_damping_n_m_s_per_rad
    dampers.append(("input_coupling.torsion_damping_n_m_s_per_rad", c_in, between([(dof("1b1", "theta"), None)])))
    pair = [(dof("2b2", "theta"), THETA_OUT)]
    dampers.append(("output_coupling.torsion_damping_n_m_s_per_rad", c_out, between(pair)))
    for node, bearing in t.bearings.items():
        ground = [(dof(node, "x"), None), (dof(node, "y"), None)]
        dampers.append((f"bearings.{node}.damping_n_s_per_m", bearing.damping_n_s_per_m, between(ground)))
    dampers.append(("oil_viscosity_pa_s", t.oil_viscosity_pa_s, _squeeze_coefficient_per_viscosity(t) * np.outer(g, g)))
    return system.mass, stiffness, dampers


def _decay_rate(mass, stiffness, damping) -> float:
    """The largest |lambda| [1/s] of M q'' + C q' + K q = 0."""
    import numpy as np

    n = len(mass)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -stiffness / mass[:, None]
    a[n:, n:] = -damping / mass[:, None]
    if not np.all(np.isfinite(a)):
        return math.inf
    return float(np.max(np.abs(np.linalg.eigvals(a))))


def _check_decay_rates(t) -> None:
    """Refuse dampers that make the linear structure decay faster than the integrator's step can follow."""
    import numpy as np

    mass, stiffness, dampers = _linear_structure(t)
    scaled = stiffness / np.sqrt(np.outer(mass, mass))
    omega_max = math.sqrt(max(float(np.max(np.linalg.eigvalsh(0.5 * (scaled + scaled.T)))), 0.0))
    limit = MAX_DECAY_RATE_PER_FREQUENCY * omega_max

    def rate(values) -> float:
        return _decay_rate(mass, stiffness, sum(v * unit for v, (_, _, unit) in zip(values, dampers, strict=True)))

    values = [value for _, value, _ in dampers]
    found = rate(values)
    if found <= limit:
        return
    # the damper with the largest rate c / m on one dof (Gershgorin) is named; the largest value that passes
    # is bisected for it and for the dampers of the same kind that are no smaller (as [bearings.all] sets them)
    shares = [value * float(np.max(np.abs(unit).sum(axis=1) / mass)) for _, value, unit in dampers]
    k = int(np.argmax(shares))
    field, value, _ = dampers[k]
    kind = (field.split(".")[0], field.split(".")[-1])
    group = [i for i, (f, v, _) in enumerate(dampers) if (f.split(".")[0], f.split(".")[-1]) == kind and v >= value]

    def capped(cap: float) -> list[float]:
        return [min(v, cap) if i in group else v for i, v in enumerate(values)]

    if rate(capped(0.0)) > limit:
        allowed = "none with the other dampers as they are"
    else:
        lo, hi = 0.0, value
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if rate(capped(mid)) <= limit else (lo, mid)
        alike = f" (here and at {', '.join(dampers[i][0] for i in group if i != k)})" if len(group) > 1 else ""
        allowed = f">= 0 and <= {format_number(lo)}{alike} with the other dampers as they are"
    raise InputError(
        field,
        f"{value!r} makes the linear structure decay at {format_number(found)} 1/s, more than "
        f"{MAX_DECAY_RATE_PER_FREQUENCY} times its highest natural frequency ({format_number(omega_max)} rad/s), "
        f"from which the integrator's step is set: overdamped, it would diverge; allowed: {allowed}",
    )


def _field_value(t, path: str) -> float:
    obj = t
    for part in path.split("."):
        obj = getattr(obj, part)
    return obj
