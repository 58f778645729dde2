"""The mesh table: per-pair stiffness, gap, normal and lever arms over the mesh period.

This is what the pre-calculated dynamic model consumes (seed section 4). A
table is computed by the LTCA at one torque (:func:`cmsim.stiffness.build.build_mesh_table`)
and holds, for each flank (working, reverse) and each distinct tooth pair, a
*pair curve*: the pair's properties as a function of the rotation u of its
gear-1 tooth, on a uniform grid of step du = (2 pi / z1) / N over the window
in which the pair can touch. Every pair of identical teeth follows the same
curve, shifted by its tooth's angular pitch; per-tooth tables (faults) give
each gear-1 tooth its own curve (``pair_curves`` > 1) in the same structure.

The force law the table stands for is linear about the static solution:
a pair's normal force is k max(approach - g_e, 0), with k its tangent
stiffness under the common approach of the loaded pairs (the Hertzian
tangent and, with the FE compliance, the coupling of the loaded teeth
through the gear bodies; :func:`cmsim.contact.ltca.tangent_pair_stiffness})
and g_e = approach - F / k the elastic gap that returns the static force F
at the static approach. Pairs unloaded at the table's torque keep their
unloaded gap and an onset secant stiffness. So the table gives the static
forces of the LTCA at its torque, and their first-order change with the
gears' relative motion, as the original model does.

One interpolation rule, :func:`interpolate_curves`: cubic Hermite
(Catmull-Rom) on the uniform grid, C1-continuous so that the forces carry no
spurious spectral lines at the grid frequency; outside the window a pair is
out of mesh (stiffness 0, gap :data:`FAR_GAP_M`). The dynamic kernel repeats
exactly this rule.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["FIELDS", "FAR_GAP_M", "MeshTable", "interpolate_curves"]

#: per-sample fields of a pair curve, in this order
FIELDS = (
    "stiffness_n_per_m",  # tangent k under the loaded pairs' common approach; onset secant where unloaded
    "gap_m",  # unloaded separation g along the common normal
    "normal_x",  # unit common normal, from gear 1 into gear 2 (world frame)
    "normal_y",
    "lever1_m",  # ((P1 - O1) x n)_z
    "lever2_m",  # ((P2 - O2) x n)_z
    "point1_x_m",  # contact point on gear 1 (world frame, kinematic position)
    "point1_y_m",
    "point2_x_m",
    "point2_y_m",
    "curvature1_m",  # radii of curvature of the two flanks at the contact
    "curvature2_m",
    "elastic_gap_m",  # g_e: force k max(approach - g_e, 0); approach - F / k where loaded, else g
    "sliding_factor_m",  # (v1 - v2) . t per unit gear-1 speed, t = n rotated +90 deg
    "rolling_factor_m",  # (v1 + v2) . t / 2 per unit gear-1 speed
    "force_n",  # static normal force at the table's torque
)
_INDEX = {name: i for i, name in enumerate(FIELDS)}

#: separation given to a pair out of mesh [m]
FAR_GAP_M = 1e-3


@dataclass(frozen=True, eq=False)
class MeshTable:
    """Pre-calculated mesh of one transmission at one torque.

    Attributes
    ----------
    torque_nm : float
        Torque on gear 1 at which the LTCA was solved [N m].
    teeth1, teeth2 : int
        Numbers of teeth.
    positions_per_pitch : int
        N, samples per mesh period.
    start_rad : float
        Rotation of gear 1 at which the period begins (tooth 0 enters contact).
    curves : ndarray, shape (flanks=2, pair_curves, len(FIELDS), samples)
        Pair curves on the grid u_k = start_rad + (first_sample + k) du.
    first_sample : int
        Index of the first curve sample relative to start_rad (negative).
    transmission_error_m, rotation_rad : ndarray (N,)
        Static transmission error along the line of action and rigid rotation of
        gear 1 over the period.
    pairs_loaded : ndarray of int (N,)
        Number of loaded pairs over the period.
    torque_error : ndarray (N,)
        Relative torque balance error of the LTCA at each position.
    meta : dict
        What the table was computed from (method, plane, spacing, version, ...).
    """

    torque_nm: float
    teeth1: int
    teeth2: int
    positions_per_pitch: int
    start_rad: float
    curves: np.ndarray
    first_sample: int
    transmission_error_m: np.ndarray
    rotation_rad: np.ndarray
    pairs_loaded: np.ndarray
    torque_error: np.ndarray
    base_radius1_m: float
    meta: dict = field(default_factory=dict)

    @property
    def pitch_rad(self) -> float:
        """Angular pitch of gear 1, 2 pi / z1 [rad]."""
        return 2.0 * np.pi / self.teeth1

    @property
    def step_rad(self) -> float:
        """Grid step du [rad]."""
        return self.pitch_rad / self.positions_per_pitch

    @property
    def period_rotation_rad(self) -> np.ndarray:
        """Rotations of gear 1 at the N positions of the period [rad]."""
        return self.start_rad + np.arange(self.positions_per_pitch) * self.step_rad

    def curve(self, name: str, flank: int = 0, pair_curve: int = 0) -> np.ndarray:
        """One field of one pair curve."""
        return self.curves[flank, pair_curve, _INDEX[name]]

    @property
    def curve_rotation_rad(self) -> np.ndarray:
        """Tooth rotations u [rad] of the pair-curve samples."""
        n = self.curves.shape[-1]
        return self.start_rad + (self.first_sample + np.arange(n)) * self.step_rad

    def pair_values(self, name: str, flank: int = 0, period: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """A field for every pair slot over one mesh period: (slot offsets (S,), values (N, S)).

        Slot i is the pair of gear-1 tooth i - period (tooth 0 enters at
        start_rad); ``period`` counts mesh periods from there (per-tooth tables).
        """
        n = self.positions_per_pitch
        samples = self.curves.shape[-1]
        curves = self.curves.shape[1]
        offsets = np.arange(self.first_sample // n, (self.first_sample + samples) // n)
        k = np.arange(n)[:, None] + offsets[None, :] * n - self.first_sample
        data = self.curves[flank, :, _INDEX[name]]
        return offsets, data[(offsets[None, :] - period) % curves, k]

    def load_sharing_ratio(self, flank: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Each slot's share of the total normal load over the period: (offsets (S,), ratio (N, S))."""
        offsets, force = self.pair_values("force_n", flank)
        _, other = self.pair_values("force_n", 1 - flank)
        total = force.sum(axis=1) + other.sum(axis=1)
        return offsets, force / total[:, None]

    @property
    def mesh_stiffness_mean_n_per_m(self) -> float:
        """Transmitted normal load over the mean approach along the line of action [N/m]."""
        return self.torque_nm / self.base_radius1_m / float(np.mean(self.transmission_error_m))

    @property
    def contact_ratio_loaded(self) -> float:
        """1 + the fraction of the period with two or more loaded pairs."""
        return 1.0 + float(np.mean(self.pairs_loaded >= 2))

    def to_arrays(self) -> dict[str, np.ndarray]:
        """Plain arrays for storage (:func:`from_arrays` inverts it; meta kept apart)."""
        return {
            "scalars": np.array(
                [
                    self.torque_nm,
                    self.teeth1,
                    self.teeth2,
                    self.positions_per_pitch,
                    self.start_rad,
                    self.first_sample,
                    self.base_radius1_m,
                ]
            ),
            "curves": self.curves,
            "transmission_error_m": self.transmission_error_m,
            "rotation_rad": self.rotation_rad,
            "pairs_loaded": self.pairs_loaded,
            "torque_error": self.torque_error,
        }

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, np.ndarray], meta: dict | None = None) -> MeshTable:
        s = arrays["scalars"]
        return cls(
            torque_nm=float(s[0]),
            teeth1=int(s[1]),
            teeth2=int(s[2]),
            positions_per_pitch=int(s[3]),
            start_rad=float(s[4]),
            first_sample=int(s[5]),
            base_radius1_m=float(s[6]),
            curves=np.asarray(arrays["curves"]),
            transmission_error_m=np.asarray(arrays["transmission_error_m"]),
            rotation_rad=np.asarray(arrays["rotation_rad"]),
            pairs_loaded=np.asarray(arrays["pairs_loaded"]),
            torque_error=np.asarray(arrays["torque_error"]),
            meta=dict(meta or {}),
        )


def interpolate_curves(
    table: MeshTable, tooth_rotation_rad: ArrayLike, flank: int = 0, pair_curve: int = 0
) -> np.ndarray:
    """All fields of a pair curve at tooth rotations u (array) by the table's one rule.

    Catmull-Rom cubic Hermite on the uniform grid; outside the sampled window:
    stiffness 0, gaps FAR_GAP_M and the other fields held at the window's edge.

    Parameters
    ----------
    table : MeshTable
        The mesh table.
    tooth_rotation_rad : float or array
        Rotation u of the pair's gear-1 tooth [rad].
    flank : int
        0: working flank, 1: reverse flank.
    pair_curve : int
        Index of the pair curve (0 for healthy teeth).

    Returns
    -------
    numpy.ndarray
        (len(FIELDS), len(u)): the fields of :data:`FIELDS`, each in the unit
        its name carries.

    References
    ----------
    .. [1] E. Catmull & R. Rom, "A class of local interpolating splines", in
       R. E. Barnhill & R. F. Riesenfeld (eds.), *Computer Aided Geometric
       Design*, Academic Press 1974, 317-326.
    """
    u = np.atleast_1d(np.asarray(tooth_rotation_rad, dtype=float))
    data = table.curves[flank, pair_curve]
    n = data.shape[-1]
    x = (u - table.start_rad) / table.step_rad - table.first_sample
    inside = (x >= 0.0) & (x <= n - 1)
    xc = np.clip(x, 0.0, n - 1 - 1e-12)
    k = np.floor(xc).astype(int)
    t = xc - k
    km1, kp1, kp2 = np.maximum(k - 1, 0), np.minimum(k + 1, n - 1), np.minimum(k + 2, n - 1)
    p0, p1, p2, p3 = data[:, km1], data[:, k], data[:, kp1], data[:, kp2]
    m1, m2 = 0.5 * (p2 - p0), 0.5 * (p3 - p1)
    t2, t3 = t * t, t * t * t
    out = (2 * t3 - 3 * t2 + 1) * p1 + (t3 - 2 * t2 + t) * m1 + (-2 * t3 + 3 * t2) * p2 + (t3 - t2) * m2
    out[_INDEX["stiffness_n_per_m"], ~inside] = 0.0
    out[_INDEX["gap_m"], ~inside] = FAR_GAP_M
    out[_INDEX["elastic_gap_m"], ~inside] = FAR_GAP_M
    out[_INDEX["force_n"], ~inside] = 0.0
    return out
