"""The LTCA's loads over a mesh cycle for the growth laws: Archard flank wear and the largest root stress.

One tooth pair is followed through its whole contact (gear-1 tooth 0's working pair, from the start
to the end of the path of contact, the neighbours sharing the load as the LTCA says). At each
position the pair's force F, contact point, curvature radii and the flanks' tangential speeds give

- the worn depth of each flank point per pass, h_i = k p s_i (:func:`cmsim.faults.growth.archard_pass_depth_m`)
  with p = F / (2 a_H b) the mean Hertz pressure and s_i = 2 a_H |v_1 - v_2| / v_i the single point
  observation's sliding distance (A. Flodin & S. Andersson, Wear 207 (1997) 16-23; P. Bajpai,
  A. Kahraman & N. E. Anderson, J. Tribol. 126 (2004) 597-605);
- the tooth root stress of the load at its radius (:func:`cmsim.faults.growth.root_bending_stress_pa`),
  whose maximum over the cycle is the Paris law's stress range (one pulsating cycle per revolution).

The flank speeds are the tangential components (perpendicular to the contact normal) of the teeth's
material velocities at the contact; on the involute the contact point itself moves along the normal,
so v_i = omega_i rho_i. Only involute contacts wear: a tip-rounding corner slides over a band of the
other flank and back, which the single point observation does not describe (their loads still count in
the root stress). Speeds enter as ratios: the depths per pass do not depend on the speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import InputError
from ..faults.gear import FlankWear
from ..faults.growth import ArchardWear, archard_pass_depth_m, root_bending_stress_pa
from ..validation import check_int, check_real
from .candidates import WORKING
from .hertz import hertz_half_width
from .ltca import ContactModel

__all__ = ["MeshCycleLoads", "flank_pass_depths", "flank_wear_profiles", "grow_flank_wear", "mesh_cycle_loads"]

#: positions over the contact of :func:`flank_pass_depths` (fixed: a worn profile's radii are these positions')
PASS_POSITIONS = 81


@dataclass(frozen=True, eq=False)
class MeshCycleLoads:
    """One tooth pair through its contact, arrays (positions,); depths per pass of the contact."""

    torque_nm: float
    gear1_rotation_rad: np.ndarray
    force_n: np.ndarray  # 0 where the pair carries nothing
    radius1_m: np.ndarray  # contact radius on gear 1
    radius2_m: np.ndarray
    roll1_rad: np.ndarray  # roll angle tan(alpha) = rho / r_b on gear 1 (involute)
    roll2_rad: np.ndarray
    half_width_m: np.ndarray  # Hertz a_H
    pressure_mean_pa: np.ndarray  # F / (2 a_H b)
    sliding_speed: np.ndarray  # v_1 - v_2 per unit gear-1 speed [m/rad]
    flank_speed1: np.ndarray  # v_1, v_2 per unit gear-1 speed [m/rad]
    flank_speed2: np.ndarray
    depth1_m: np.ndarray  # worn depth per pass on gear 1's flank
    depth2_m: np.ndarray
    root_stress1_pa: np.ndarray  # root bending stress of the load on gear 1's tooth
    root_stress2_pa: np.ndarray
    involute: np.ndarray  # bool: both flanks meet on their involutes (no tip-rounding contact)

    @property
    def pressure_max_pa(self) -> float:
        """Largest maximum Hertz pressure p0 = (4 / pi) p_mean of the involute contacts over the cycle [Pa]
        (a tip-rounding corner's pressure is left out: its small radius is an idealisation)."""
        return float(4.0 / math.pi * np.max(np.where(self.involute, self.pressure_mean_pa, 0.0)))

    def root_stress_max_pa(self, gear: int) -> float:
        """Largest root bending stress of gear 1's or gear 2's tooth over the cycle [Pa]."""
        return float(np.max(self.root_stress1_pa if gear == 1 else self.root_stress2_pa))


def _sweep(model: ContactModel, positions: int):
    pair = model.pair
    lo = pair.gear1_rotation_for_contact_rad(pair.start_of_contact_m)
    hi = pair.gear1_rotation_for_contact_rad(pair.end_of_contact_m)
    margin = 0.02 * (hi - lo)  # past the ends: tip-rounding contact under load
    return np.linspace(lo - margin, hi + margin, positions)


def mesh_cycle_loads(
    model: ContactModel, torque_nm: float, *, wear: ArchardWear | None = None, positions: int = 81
) -> MeshCycleLoads:
    """Follow one tooth pair through its contact at ``torque_nm`` on gear 1: forces, wear per pass, root stress.

    Parameters
    ----------
    model : ContactModel
        The LTCA of the pair (its faults, a :class:`~cmsim.faults.gear.FlankWear` among them, apply).
    torque_nm : float
        Torque on gear 1 [N m], > 0.
    wear : ArchardWear, optional
        Archard's coefficient; None: the default :class:`~cmsim.faults.growth.ArchardWear`.
    positions : int
        Positions over the contact, >= 9.

    Returns
    -------
    MeshCycleLoads

    References
    ----------
    .. [1] A. Flodin & S. Andersson, "Simulation of mild wear in spur gears", Wear 207 (1997) 16-23.
    .. [2] K. L. Johnson, *Contact Mechanics*, CUP 1985, eq. (4.43) (a_H) and (4.45) (p0 = 4 p_mean / pi).
    .. [3] ISO 6336-3:2006 (the root stress, method B, of each position's load).
    """
    positions = check_int("positions", positions, ge=9, le=4096)
    wear = wear or ArchardWear()
    res = model.solve(_sweep(model, positions), torque_nm)
    geo = res.geometry
    j = int(np.where((geo.tooth1 == 0) & (geo.flank == WORKING))[0][0])
    pair, tr = model.pair, model.transmission
    ratio = pair.tooth1.teeth / pair.tooth2.teeth
    force = np.where(np.isfinite(res.force_n[:, j]), res.force_n[:, j], 0.0)
    p1, p2, n = geo.point1_m[:, j], geo.point2_m[:, j], geo.normal[:, j]
    rel2 = p2 - np.array([0.0, pair.center_distance_m])
    t = np.stack([-n[:, 1], n[:, 0]], axis=-1)
    v1 = (np.stack([-p1[:, 1], p1[:, 0]], axis=-1) * t).sum(-1)  # gear 1 at +1 rad/s
    v2 = (-ratio * np.stack([-rel2[:, 1], rel2[:, 0]], axis=-1) * t).sum(-1)  # gear 2 clockwise
    involute = (geo.segment1[:, j] == 0) & (geo.segment2[:, j] == 0)
    loaded = force > 0
    worn = loaded & involute  # a tip-rounding corner slides over the flank and back: not a single pass
    b = model.face_width_m
    g1, g2 = tr.gear1, tr.gear2
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.where(
            loaded,
            hertz_half_width(
                force,
                b,
                geo.curvature1_m[:, j],
                geo.curvature2_m[:, j],
                g1.youngs_modulus_pa,
                g1.poisson_ratio,
                g2.youngs_modulus_pa,
                g2.poisson_ratio,
            ),
            0.0,
        )
        p_mean = np.where(loaded, force / (2.0 * np.where(loaded, a, 1.0) * b), 0.0)
        k = wear.coefficient_m2_per_n
        h1 = np.where(worn, archard_pass_depth_m(k, p_mean, a, v1 - v2, np.where(worn, v1, 1.0)), 0.0)
        h2 = np.where(worn, archard_pass_depth_m(k, p_mean, a, v1 - v2, np.where(worn, v2, 1.0)), 0.0)
    r1 = np.hypot(p1[:, 0], p1[:, 1])
    r2 = np.hypot(rel2[:, 0], rel2[:, 1])
    stress = []
    for tooth, radius in ((pair.tooth1, r1), (pair.tooth2, r2)):
        s = np.zeros(positions)
        for i in np.where(loaded)[0]:
            r = min(max(float(radius[i]), tooth.form_radius_m), tooth.involute_end_radius_m)
            s[i] = root_bending_stress_pa(tooth, b, force[i], r)
        stress.append(s)
    roll = [
        np.sqrt(np.maximum(r**2 - tooth.base_radius_m**2, 0.0)) / tooth.base_radius_m
        for r, tooth in ((r1, pair.tooth1), (r2, pair.tooth2))
    ]

    def nan0(x):
        return np.where(loaded, x, 0.0)

    return MeshCycleLoads(
        float(torque_nm),
        geo.gear1_rotation_rad,
        force,
        r1,
        r2,
        roll[0],
        roll[1],
        a,
        p_mean,
        nan0(v1 - v2),
        nan0(v1),
        nan0(v2),
        h1,
        h2,
        stress[0],
        stress[1],
        involute,
    )


def flank_wear_profiles(loads: MeshCycleLoads, revolutions1: float, *, gear_ratio: float) -> tuple:
    """The worn profiles of both gears after ``revolutions1`` of gear 1 at the loads' per-pass depths.

    A flank point of gear 1 is passed once per revolution of gear 1, one of gear 2 once per revolution
    of gear 2 (revolutions1 z1 / z2, ``gear_ratio`` = z1 / z2).

    Returns
    -------
    (FlankWear, FlankWear)
        Of gear 1 and gear 2: the loaded positions' radii (increasing) and depths [m].
    """
    n1 = check_real("revolutions1", revolutions1, ge=0.0)
    out = []
    for gear, radius, depth, passes in (
        (1, loads.radius1_m, loads.depth1_m, n1),
        (2, loads.radius2_m, loads.depth2_m, n1 * gear_ratio),
    ):
        use = np.where(loads.involute & (loads.force_n > 0))[0]
        order = use[np.argsort(radius[use])]
        r, d = radius[order], depth[order] * passes
        keep = np.concatenate([[True], np.diff(r) > 0])
        out.append(FlankWear(gear, tuple(r[keep]), tuple(np.minimum(d[keep], 0.999e-3))))
    return tuple(out)


def grow_flank_wear(
    transmission,
    torque_nm: float,
    revolutions1: float,
    *,
    steps: int = 10,
    wear: ArchardWear | None = None,
    positions: int = 81,
    faults: tuple = (),
) -> tuple:
    """Archard wear of both gears' flanks over ``revolutions1`` of gear 1, the geometry updated in steps.

    Each of ``steps`` equal steps solves the LTCA with the wear so far (a :class:`FlankWear` of each
    gear), adds the per-pass depths times the step's passes on a fixed radius grid, and goes on: the
    wear changes the load sharing and the pressures (the extrapolation of Flodin & Andersson 1997).

    Parameters
    ----------
    transmission : Transmission
        The gear pair.
    torque_nm : float
        Torque on gear 1 [N m].
    revolutions1 : float
        Revolutions of gear 1 (its load cycles) [-].
    steps : int
        Geometry updates, >= 1.
    wear : ArchardWear, optional
        Archard's coefficient; None: the default.
    positions : int
        Positions over the contact of each step.
    faults : tuple
        Other gear faults of the pair (kept through the steps).

    Returns
    -------
    (FlankWear, FlankWear)
        The worn profiles of gear 1 and gear 2.

    References
    ----------
    .. [1] A. Flodin & S. Andersson, Wear 207 (1997) 16-23.
    """
    steps = check_int("steps", steps, ge=1, le=10000)
    n1 = check_real("revolutions1", revolutions1, ge=0.0)
    if any(isinstance(f, FlankWear) for f in faults):
        raise InputError("faults", "already hold flank wear; allowed: the other gear faults (the wear is grown here)")
    model = ContactModel(transmission, faults=tuple(faults))
    first = mesh_cycle_loads(model, torque_nm, wear=wear, positions=positions)
    grids = []
    on = (first.force_n > 0) & first.involute
    for radius in (first.radius1_m, first.radius2_m):
        grids.append(np.linspace(radius[on].min(), radius[on].max(), 64))
    ratio = model.pair.tooth1.teeth / model.pair.tooth2.teeth
    depth = [np.zeros(64), np.zeros(64)]
    loads = first
    for step in range(steps):
        if step:
            current = tuple(FlankWear(g, tuple(grids[g - 1]), tuple(depth[g - 1])) for g in (1, 2))
            model = ContactModel(transmission, faults=tuple(faults) + current)
            loads = mesh_cycle_loads(model, torque_nm, wear=wear, positions=positions)
        for g, radius, per_pass, passes in (
            (1, loads.radius1_m, loads.depth1_m, n1 / steps),
            (2, loads.radius2_m, loads.depth2_m, n1 * ratio / steps),
        ):
            use = np.where(loads.involute & (loads.force_n > 0))[0]
            order = use[np.argsort(radius[use])]
            added = np.interp(grids[g - 1], radius[order], per_pass[order], left=0.0, right=0.0)
            depth[g - 1] = np.minimum(depth[g - 1] + added * passes, 0.999e-3)
    return tuple(FlankWear(g, tuple(grids[g - 1]), tuple(depth[g - 1])) for g in (1, 2))


@lru_cache(maxsize=256)
def flank_pass_depths(transmission, gear: int, torque_nm: float) -> tuple[tuple, tuple]:
    """Archard depth per pass and per unit wear coefficient along one gear's working flank [m / (m^2/N)].

    The pair's unworn flanks at ``torque_nm`` on gear 1 (:func:`mesh_cycle_loads`, :data:`PASS_POSITIONS`
    positions, Archard's k = 1e-17 m^2/N divided out): h_i / k = p s_i at the radii of the involute
    contacts of the sweep, increasing. The radii are those of the rigid contact geometry at the sweep's
    rotations, the same at every torque, so that the wear of several loads adds point by point: after
    N_j passes at torques T_j the worn depth is k sum_j N_j h(T_j) / k (Archard's law at fixed geometry).
    Points the load does not reach at this torque have 0.

    Parameters
    ----------
    transmission : Transmission
        The gear pair (a drivetrain's :meth:`~cmsim.drivetrain.Drivetrain.mesh_pair`).
    gear : int
        1 or 2: the worn gear of the pair.
    torque_nm : float
        Torque on gear 1 [N m], > 0.

    Returns
    -------
    (tuple, tuple)
        Radii [m] on that gear (increasing) and depths per pass per unit k [m / (m^2/N)].

    References
    ----------
    .. [1] J. F. Archard, J. Appl. Phys. 24 (1953) 981-988; A. Flodin & S. Andersson, Wear 207 (1997) 16-23.
    """
    gear = check_int("gear", gear, ge=1, le=2)
    wear = ArchardWear()
    loads = mesh_cycle_loads(
        ContactModel(transmission), check_real("torque_nm", torque_nm, gt=0.0), wear=wear, positions=PASS_POSITIONS
    )
    radius = loads.radius1_m if gear == 1 else loads.radius2_m
    depth = loads.depth1_m if gear == 1 else loads.depth2_m
    use = np.where(loads.involute)[0]
    order = use[np.argsort(radius[use], kind="stable")]
    r, d = radius[order], depth[order] / wear.coefficient_m2_per_n
    keep = np.concatenate([[True], np.diff(r) > 0])
    return tuple(float(x) for x in r[keep]), tuple(float(x) for x in d[keep])
