"""Candidate tooth contacts of the unloaded pair at any rotation of gear 1.

Every tooth pair around the mesh is examined on its working flanks (gear 1's
left flank against gear 2's left flank, see :mod:`cmsim.geometry.pair` for the
frame) and on its reverse flanks (right against right, across the backlash).
The contact-bearing part of each generated flank is its involute followed by
its tip rounding, both exact curves (:class:`~cmsim.geometry.ToothProfile`);
the closest points of two such flanks lie on their common normal, which has a
closed form for each combination of the two segments:

- involute / involute: the common normal is the internal tangent of the two
  base circles (the line of action); the separation is a sin(alpha_w) - L1 - L2
  with L the unwound lengths (the string property of the involute);
- circle / involute: the normal of an involute through a point X is tangent to
  its base circle, which gives the foot of the normal and the separation
  sqrt(|X|^2 - rb^2) - L - rho in closed form;
- circle / circle: along the line of centres.

A combination counts only where both closest points fall inside their
segments; the smallest valid separation is the pair's unloaded separation g.
So contact on the rounded tips, off the line of action, comes out of the
generated geometry, with its own normal and lever arms.

Sign conventions: n is the unit common normal pointing from gear 1 into
gear 2 (the direction of the contact force on gear 2); lever arms are
r1 = ((P1 - O1) x n)_z and r2 = ((P2 - O2) x n)_z, so that a normal force F
puts the torque -F r1 on gear 1 and +F r2 on gear 2; a counter-clockwise
rotation d(theta1) of gear 1 moves its contact point by r1 d(theta1) along n.

Reference: F. L. Litvin & A. Fuentes, *Gear Geometry and Applied Theory*,
2nd ed., 2004, ch. 10 (involute, base circle and line of action).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry.pair import PairGeometry, gear2_rotation_rad

__all__ = ["ContactGeometry", "WORKING", "REVERSE", "candidate_contacts", "pair_slots"]

WORKING, REVERSE = 0, 1
_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class ContactGeometry:
    """Unloaded contact geometry of candidate pairs, arrays of shape (positions, pairs).

    Separations are +inf (and the other fields NaN) where the two flanks do
    not face each other within their involute and tip-rounding segments.
    """

    gear1_rotation_rad: np.ndarray  # (positions,)
    gear2_rotation_rad: np.ndarray  # (positions,)
    tooth1: np.ndarray  # (pairs,) tooth number of gear 1
    tooth2: np.ndarray  # (pairs,) tooth number of gear 2
    flank: np.ndarray  # (pairs,) WORKING or REVERSE
    gap_m: np.ndarray
    normal: np.ndarray  # (positions, pairs, 2)
    point1_m: np.ndarray  # (positions, pairs, 2) world frame
    point2_m: np.ndarray
    lever1_m: np.ndarray
    lever2_m: np.ndarray
    curvature1_m: np.ndarray
    curvature2_m: np.ndarray
    segment1: np.ndarray  # 0 involute, 1 tip rounding
    segment2: np.ndarray

    @property
    def valid(self) -> np.ndarray:
        return np.isfinite(self.gap_m)


def pair_slots(teeth_around: int = 2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tooth numbers (gear 1, gear 2) and flanks of the pairs examined.

    Working pairs: gear-1 tooth i with gear-2 tooth -i; reverse pairs: gear-1
    tooth i with gear-2 tooth 1 - i, for i in [-teeth_around, teeth_around + 1].
    """
    i = np.arange(-teeth_around, teeth_around + 2)
    tooth1 = np.concatenate([i, i])
    tooth2 = np.concatenate([-i, 1 - i])
    flank = np.concatenate([np.full(len(i), WORKING), np.full(len(i), REVERSE)])
    return tooth1, tooth2, flank


def _wrap(angle):
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def _unit(angle):
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1)


def _in_arc(angle, start, span):
    return _wrap(angle - start - 0.5 * span) <= 0.5 * span + _TOL


class _Flank:
    """A gear's left flank (involute + tip rounding) at given world rotations."""

    def __init__(self, tooth, centre, rotation):
        self.t = tooth
        self.centre = np.asarray(centre, dtype=float)
        self.rotation = rotation
        self.rb = tooth.base_radius_m
        self.origin = np.pi / 2 + rotation + tooth.base_half_angle_rad  # involute origin angle
        self.l_min, self.l_max = tooth.form_tangent_m, tooth.involute_end_tangent_m
        c = tooth.tip_rounding_centre_m
        rot = _unit(rotation)
        cx, cy = -c[0], c[1]  # mirrored: left flank
        self.round_centre = self.centre + np.stack(
            [cx * rot[..., 0] - cy * rot[..., 1], cx * rot[..., 1] + cy * rot[..., 0]], axis=-1
        )
        self.rho = tooth.tip_rounding_radius_m
        a0, a1 = tooth.tip_rounding_normal_angles_rad
        lo, hi = np.pi - a1, np.pi - a0  # mirrored normal angles
        self.arc_start = lo + rotation
        self.arc_span = hi - lo

    def point_to_involute(self, x):
        """Foot, normal, unwound length and signed distance from points x to the involute."""
        rel = x - self.centre
        rho_x = np.hypot(rel[..., 0], rel[..., 1])
        beta = np.arctan2(rel[..., 1], rel[..., 0])
        gamma = beta - np.arccos(np.clip(self.rb / rho_x, -1.0, 1.0))
        length = self.rb * (_wrap(self.origin - gamma - 1.0) + 1.0)
        normal = _unit(gamma + np.pi / 2)
        foot = self.centre + self.rb * _unit(gamma) + length[..., None] * normal
        lam = np.sqrt(np.maximum(rho_x**2 - self.rb**2, 0.0))
        ok = (rho_x > self.rb) & (length >= self.l_min - _TOL) & (length <= self.l_max + _TOL)
        return foot, normal, length, lam - length, ok


def _left_pair(tooth1, tooth2, a, theta1, phi2, alpha_w):
    """Closest points of gear 1's and gear 2's left flanks (see module doc)."""
    g1 = _Flank(tooth1, (0.0, 0.0), theta1)
    g2 = _Flank(tooth2, (0.0, a), phi2)
    shape = np.shape(theta1)
    best = {"gap": np.full(shape, np.inf)}
    fields = ("normal", "p1", "p2", "k1", "k2", "s1", "s2")
    for f in fields:
        best[f] = np.full(shape + ((2,) if f in ("normal", "p1", "p2") else ()), np.nan)

    def take(gap, ok, normal, p1, p2, k1, k2, s1, s2):
        better = ok & (gap < best["gap"])
        best["gap"] = np.where(better, gap, best["gap"])
        for f, v in zip(fields, (normal, p1, p2, k1, k2, s1, s2), strict=True):
            v = np.broadcast_to(v, best[f].shape)
            best[f] = np.where(better[..., None] if best[f].ndim > len(shape) else better, v, best[f])

    # involute / involute along the line of action
    d = np.array([-math.cos(alpha_w), math.sin(alpha_w)])
    t1 = tooth1.base_radius_m * np.array([math.sin(alpha_w), math.cos(alpha_w)])
    loa = a * math.sin(alpha_w)
    l1 = tooth1.base_radius_m * (_wrap(theta1 + tooth1.base_half_angle_rad + alpha_w - 1.0) + 1.0)
    l2 = tooth2.base_radius_m * (_wrap(phi2 - np.pi + tooth2.base_half_angle_rad + alpha_w - 1.0) + 1.0)
    ok = (l1 >= g1.l_min - _TOL) & (l1 <= g1.l_max + _TOL) & (l2 >= g2.l_min - _TOL) & (l2 <= g2.l_max + _TOL)
    p1 = t1 + l1[..., None] * d
    p2 = t1 + (loa - l2)[..., None] * d
    take(loa - l1 - l2, ok, d, p1, p2, l1, l2, 0, 0)

    # gear 1 tip rounding / gear 2 involute
    foot, n2, length, dist, ok = g2.point_to_involute(g1.round_centre)
    n = -n2
    ok &= _in_arc(np.arctan2(n[..., 1], n[..., 0]), g1.arc_start, g1.arc_span)
    take(dist - g1.rho, ok, n, g1.round_centre + g1.rho * n, foot, g1.rho, length, 1, 0)

    # gear 1 involute / gear 2 tip rounding
    foot, n1, length, dist, ok = g1.point_to_involute(g2.round_centre)
    ok &= _in_arc(np.arctan2(-n1[..., 1], -n1[..., 0]), g2.arc_start, g2.arc_span)
    take(dist - g2.rho, ok, n1, foot, g2.round_centre - g2.rho * n1, length, g2.rho, 0, 1)

    # tip rounding / tip rounding
    sep = g2.round_centre - g1.round_centre
    dist = np.hypot(sep[..., 0], sep[..., 1])
    n = sep / dist[..., None]
    ang = np.arctan2(n[..., 1], n[..., 0])
    ok = _in_arc(ang, g1.arc_start, g1.arc_span) & _in_arc(ang + np.pi, g2.arc_start, g2.arc_span)
    take(
        dist - g1.rho - g2.rho, ok, n, g1.round_centre + g1.rho * n, g2.round_centre - g2.rho * n, g1.rho, g2.rho, 1, 1
    )
    return best


def candidate_contacts(
    pair: PairGeometry,
    gear1_rotation_rad,
    *,
    teeth_around: int = 2,
    gear2_offset_rad: float = 0.0,
    profiles1: dict | None = None,
    profiles2: dict | None = None,
) -> ContactGeometry:
    """Unloaded contact geometry of all candidate pairs at the given rotations of gear 1.

    Parameters
    ----------
    pair : PairGeometry
        The generated pair (:func:`cmsim.geometry.pair_geometry`).
    gear1_rotation_rad : array_like
        Rotations of gear 1 [rad]; gear 2 follows kinematically with its
        working flanks closed (:func:`~cmsim.geometry.gear2_rotation_rad`).
    teeth_around : int
        How many teeth on each side of tooth 0 are examined.
    gear2_offset_rad : float
        Extra rotation of gear 2 [rad] on top of the kinematic one.
    profiles1, profiles2 : dict, optional
        Tooth number (as in the returned ``tooth1`` / ``tooth2``) -> the
        :class:`~cmsim.geometry.ToothProfile` of that tooth, where it differs
        from the gear's (a chipped tip, say).
    """
    theta1 = np.atleast_1d(np.asarray(gear1_rotation_rad, dtype=float))
    theta2 = np.array([gear2_rotation_rad(pair, t) for t in theta1]) + gear2_offset_rad
    z1, z2 = pair.tooth1.teeth, pair.tooth2.teeth
    tooth1, tooth2, flank = pair_slots(teeth_around)
    rot1 = theta1[:, None] + 2 * np.pi * tooth1[None, :] / z1
    rot2 = theta2[:, None] + 2 * np.pi * tooth2[None, :] / z2
    # reverse flanks: the mirror x -> -x maps right flanks onto left flanks
    mirror = np.where(flank == REVERSE, -1.0, 1.0)[None, :]
    best = _left_pair(
        pair.tooth1, pair.tooth2, pair.center_distance_m, rot1 * mirror, rot2 * mirror, pair.working_pressure_angle_rad
    )
    special = {}
    for j in range(len(tooth1)):
        t1 = (profiles1 or {}).get(int(tooth1[j]))
        t2 = (profiles2 or {}).get(int(tooth2[j]))
        if t1 is not None or t2 is not None:
            special.setdefault((id(t1), id(t2)), (t1 or pair.tooth1, t2 or pair.tooth2, []))[2].append(j)
    for t1, t2, cols in special.values():
        sub = _left_pair(
            t1,
            t2,
            pair.center_distance_m,
            (rot1 * mirror)[:, cols],
            (rot2 * mirror)[:, cols],
            pair.working_pressure_angle_rad,
        )
        for key, value in sub.items():
            best[key][:, cols] = value
    flip = np.stack([mirror, np.ones_like(mirror)], axis=-1)
    normal, p1, p2 = best["normal"] * flip, best["p1"] * flip, best["p2"] * flip
    o2 = np.array([0.0, pair.center_distance_m])
    lever1 = p1[..., 0] * normal[..., 1] - p1[..., 1] * normal[..., 0]
    rel2 = p2 - o2
    lever2 = rel2[..., 0] * normal[..., 1] - rel2[..., 1] * normal[..., 0]
    return ContactGeometry(
        gear1_rotation_rad=theta1,
        gear2_rotation_rad=theta2,
        tooth1=tooth1,
        tooth2=tooth2,
        flank=flank,
        gap_m=best["gap"],
        normal=normal,
        point1_m=p1,
        point2_m=p2,
        lever1_m=lever1,
        lever2_m=lever2,
        curvature1_m=best["k1"],
        curvature2_m=best["k2"],
        segment1=best["s1"],
        segment2=best["s2"],
    )
