"""Global tooth compliance: influence coefficients of contact loads on a gear.

The interface (:class:`ToothCompliance`) returns, for a set of loads on the
teeth of one gear, the matrix C with C[i, j] the displacement [m] of load
point i along its own direction caused by a unit load [N] at point j. The
analytic implementation (:class:`AnalyticCompliance`) models each tooth as a
cantilever of the generated profile on an elastic gear body:

- bending, shear and axial compression of the tooth by the unit-load method
  along its centre line, from the root circle up, with the half-thickness
  h(y) of the generated flank (fillet, involute, tip rounding):

      C_ij = int [M_i M_j / (E' I) + kappa V_i V_j / (G A) + N_i N_j / (E' A)] dy,

  I = (2h)^3 b / 12, A = 2 h b, kappa = 6/5, G = E / (2 (1 + nu)),
  E' = E/(1 - nu^2) in plane strain, E in plane stress;
- the fillet-foundation (gear body) compliance of Sainsot, Velex & Duverger,

      delta_f = F cos^2(a_m) / (E b) [L* (u/S)^2 + M* (u/S) + P* (1 + Q* tan^2 a_m)],

  with its polynomial fits in h_fi = r_f / r_bore and theta_f, extended
  bilinearly to two loads on one tooth.

Loads on different teeth do not interact in this model (the analytic
compliance cannot see coupling through the rim); a plane finite-element
implementation behind the same interface can.

References: C. Weber, "The deformation of loaded gears and the effect on their
load-carrying capacity", Sponsored Res. (Germany), Rep. 3, DSIR London 1949;
R. W. Cornell, J. Mech. Des. 103 (1981) 447-459; P. Sainsot, P. Velex &
O. Duverger, "Contribution of gear body to tooth deflections - a new
bidimensional analytical formula", J. Mech. Des. 126 (2004) 748-752.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from ..geometry.tooth import FILLET, TIP_LAND, ToothProfile

__all__ = [
    "ToothCompliance",
    "AnalyticCompliance",
    "ToothwiseCompliance",
    "compliance_for_gear",
    "sainsot_coefficients",
    "PLANE_STRAIN",
    "PLANE_STRESS",
]

PLANE_STRAIN, PLANE_STRESS = "plane_strain", "plane_stress"
SHEAR_FACTOR = 1.2  # kappa of a rectangular section

# Sainsot et al. (2004), Table 1: X* = A/theta^2 + B h^2 + C h/theta + D/theta + E h + F
_SAINSOT = {
    "L": (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
    "M": (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
    "P": (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
    "Q": (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904),
}


def sainsot_coefficients(h_fi: float, theta_f_rad: float) -> dict[str, float]:
    """Coefficients L*, M*, P*, Q* of the fillet-foundation compliance of Sainsot et al.

    X* = A / theta_f^2 + B h_fi^2 + C h_fi / theta_f + D / theta_f + E h_fi + F,
    with the constants A-F of each coefficient from the paper's Table 1.

    Parameters
    ----------
    h_fi : float
        r_f / r_int: root-circle radius over bore radius [-]; the fits were made
        for 1.4 <= h_fi <= 7.
    theta_f_rad : float
        Half-angle theta_f of the tooth at the root circle [rad]; the fits
        were made for 0.01 <= theta_f <= 0.12 rad.

    Returns
    -------
    dict of str to float
        ``{"L": L*, "M": M*, "P": P*, "Q": Q*}`` [-].

    References
    ----------
    .. [1] P. Sainsot, P. Velex & O. Duverger, "Contribution of gear body to
       tooth deflections - a new bidimensional analytical formula", J. Mech.
       Des. 126 (2004) 748-752, Table 1, doi:10.1115/1.1758252.
    """
    out = {}
    for name, (a, b, c, d, e, f) in _SAINSOT.items():
        out[name] = a / theta_f_rad**2 + b * h_fi**2 + c * h_fi / theta_f_rad + d / theta_f_rad + e * h_fi + f
    return out


class ToothCompliance(Protocol):
    """Influence coefficients of loads on the teeth of one gear."""

    def matrix(self, teeth: np.ndarray, points_m: np.ndarray, directions: np.ndarray) -> np.ndarray:
        """C (n, n) [m/N] for loads of unit directions (n, 2) at points (n, 2),
        both in the body frame of each load's own tooth (tooth centred on +y),
        on the given tooth numbers (n,)."""


class AnalyticCompliance:
    """Beam (bending, shear, axial) plus Sainsot fillet-foundation compliance of one gear.

    Parameters
    ----------
    tooth : ToothProfile
        The generated tooth of the gear.
    youngs_modulus_pa, poisson_ratio, face_width_m, bore_radius_m : float
        Material, face width and bore radius of the gear body.
    plane : {"plane_strain", "plane_stress"}
        The plane model of the tooth's beam compliance.
    crack : (depth_m, angle_rad), optional
        A root crack (:class:`cmsim.faults.RootCrack`) starting where the
        fillet meets the involute: above it, on the loaded side, the section's
        half-thickness is limited to h_q = h_c - q sin(nu) (h_c: the
        half-thickness at the crack's start).
    """

    def __init__(
        self,
        tooth: ToothProfile,
        youngs_modulus_pa: float,
        poisson_ratio: float,
        face_width_m: float,
        bore_radius_m: float,
        plane: str = PLANE_STRAIN,
        crack: tuple[float, float] | None = None,
    ):
        if plane not in (PLANE_STRAIN, PLANE_STRESS):
            raise ValueError(f"plane must be '{PLANE_STRAIN}' or '{PLANE_STRESS}', got {plane!r}")
        e, nu, b = youngs_modulus_pa, poisson_ratio, face_width_m
        self.e, self.b = e, b
        e_beam = e / (1.0 - nu**2) if plane == PLANE_STRAIN else e
        g = e / (2.0 * (1.0 + nu))
        # half-thickness along the centre line, from where the fillet leaves the root circle
        start = np.where(tooth.segment == FILLET)[0][0]
        stop = np.where(tooth.segment == TIP_LAND)[0][0]  # contact ends with the tip rounding
        pts = tooth.points_m[start:stop]
        y, h = pts[:, 1], pts[:, 0]
        keep = np.concatenate([[True], np.diff(y) > 0])
        y, h = y[keep], h[keep]
        self.y0 = y[0]
        grid = np.linspace(y[0], y[-1], 4001)
        half = np.interp(grid, y, h)
        eta = grid - self.y0
        thickness = 2.0 * half
        if crack is not None:
            # the crack starts where the fillet meets the involute (near the base circle, as in
            # Wu, Zuo & Parey 2008) and runs inwards; above it the cracked side carries up to h_q
            depth, angle = crack
            y_c, h_c = np.interp(tooth.form_radius_m, np.hypot(pts[:, 0], pts[:, 1]), y), None
            h_c = float(np.interp(y_c, y, h))
            h_q = h_c - depth * np.sin(angle)
            cracked = np.maximum(np.minimum(half, h_q), 0.05 * half)
            thickness = np.where(grid >= y_c, half + cracked, thickness)
        inertia = thickness**3 * b / 12.0
        area = thickness * b
        integrands = [eta**k / (e_beam * inertia) for k in range(3)]
        integrands.append(SHEAR_FACTOR / (g * area))
        integrands.append(1.0 / (e_beam * area))
        d_eta = np.diff(eta)
        self._eta = eta
        self._cum = [np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * d_eta)]) for f in integrands]
        # Sainsot foundation
        self.root_radius = tooth.root_radius_m
        theta_f = float(np.arctan2(pts[0, 0], pts[0, 1]))
        self.sf = 2.0 * tooth.root_radius_m * theta_f
        self.h_fi = tooth.root_radius_m / bore_radius_m
        self.theta_f = theta_f
        self.coef = sainsot_coefficients(self.h_fi, theta_f)

    def _integral(self, k: int, y_m):
        return np.interp(y_m - self.y0, self._eta, self._cum[k])

    def beam(self, points_m, directions, points_j=None, directions_j=None):
        """Beam part of the influence coefficients between loads i and j on one tooth [m/N]."""
        pi, fi = np.asarray(points_m), np.asarray(directions)
        pj = pi if points_j is None else np.asarray(points_j)
        fj = fi if directions_j is None else np.asarray(directions_j)
        pi, fi, pj, fj = (a[:, None, :] if k < 2 else a[None, :, :] for k, a in enumerate((pi, fi, pj, fj)))
        # M(y) = (P - (0, y)) x f = m + eta f_x with eta = y - y0
        mi = pi[..., 0] * fi[..., 1] - (pi[..., 1] - self.y0) * fi[..., 0]
        mj = pj[..., 0] * fj[..., 1] - (pj[..., 1] - self.y0) * fj[..., 0]
        top = np.minimum(pi[..., 1], pj[..., 1])
        i0, i1, i2, shear, axial = (self._integral(k, top) for k in range(5))
        fxi, fxj, fyi, fyj = fi[..., 0], fj[..., 0], fi[..., 1], fj[..., 1]
        return mi * mj * i0 + (mi * fxj + mj * fxi) * i1 + fxi * fxj * i2 + fxi * fxj * shear + fyi * fyj * axial

    def foundation(self, points_m, directions):
        """Sainsot fillet-foundation part, bilinear in the two loads [m/N]."""
        p, f = np.asarray(points_m), np.asarray(directions)
        fx = np.where(np.abs(f[:, 0]) > 1e-12, f[:, 0], 1e-12)
        crossing = p[:, 1] - p[:, 0] * f[:, 1] / fx  # load line meets the centre line
        u = (crossing - self.root_radius) / self.sf
        tan_am = -f[:, 1] / np.abs(fx)
        c = self.coef
        bracket = (
            c["L"] * np.outer(u, u)
            + c["M"] * 0.5 * (u[:, None] + u[None, :])
            + c["P"] * (1.0 + c["Q"] * np.outer(tan_am, tan_am))
        )
        return np.outer(f[:, 0], f[:, 0]) / (self.e * self.b) * bracket

    def matrix(self, teeth, points_m, directions):
        teeth = np.asarray(teeth)
        same = teeth[:, None] == teeth[None, :]
        c = self.beam(points_m, directions) + self.foundation(points_m, directions)
        return np.where(same, c, 0.0)

    def depth_to_centre_line(self, points_m, directions):
        """Distance [m] from each load point to the tooth centre line along its load line."""
        p, f = np.asarray(points_m), np.asarray(directions)
        return np.abs(p[:, 0]) / np.maximum(np.abs(f[:, 0]), 1e-12)


def compliance_for_gear(
    tooth: ToothProfile, gear, plane: str = PLANE_STRAIN, crack: tuple[float, float] | None = None
) -> AnalyticCompliance:
    """:class:`AnalyticCompliance` of a :class:`cmsim.transmission.SpurGear` and its generated tooth.

    Parameters
    ----------
    tooth : ToothProfile
        The gear's generated tooth.
    gear : SpurGear
        Its Young's modulus [Pa], Poisson's ratio [-], face width [m] and bore
        radius [m] are used.
    plane : {"plane_strain", "plane_stress"}
        The plane model of the tooth's beam compliance.
    crack : (depth_m, angle_rad), optional
        A root crack: depth [m] and angle [rad].

    Returns
    -------
    AnalyticCompliance
        Influence coefficients [m/N] of loads on the gear's teeth.

    References
    ----------
    .. [1] C. Weber, "The deformation of loaded gears and the effect on their
       load-carrying capacity", Sponsored Res. (Germany), Rep. 3, DSIR London
       1949 (beam compliance).
    .. [2] R. W. Cornell, "Compliance and stress sensitivity of spur gear
       teeth", J. Mech. Des. 103 (1981) 447-459.
    .. [3] P. Sainsot, P. Velex & O. Duverger, "Contribution of gear body to
       tooth deflections - a new bidimensional analytical formula", J. Mech.
       Des. 126 (2004) 748-752, doi:10.1115/1.1758252.
    """
    return AnalyticCompliance(
        tooth, gear.youngs_modulus_pa, gear.poisson_ratio, gear.face_width_m, gear.bore_radius_m, plane, crack
    )


class ToothwiseCompliance:
    """A gear's compliance with some teeth different (cracked): the same interface, tooth by tooth."""

    def __init__(self, default: AnalyticCompliance, overrides: dict[int, AnalyticCompliance]):
        self.default = default
        self.overrides = dict(overrides)

    def matrix(self, teeth, points_m, directions):
        teeth = np.asarray(teeth)
        c = self.default.matrix(teeth, points_m, directions)
        for tooth, comp in self.overrides.items():
            idx = np.where(teeth == tooth)[0]
            if len(idx):
                sub = comp.matrix(teeth[idx], np.asarray(points_m)[idx], np.asarray(directions)[idx])
                c[np.ix_(idx, idx)] = sub
        return c
