"""The compliance table: what the original mesh model needs over one mesh period, at no torque.

The original dynamic model (seed section 3, the quasi-static model made
dynamic) solves the load sharing of the candidate contacts at every
evaluation of the equations of motion, for the current relative displacement
of the gears, instead of reading a stiffness computed at one torque. Everything
that this needs and that depends only on the angular position is tabulated
here, in the structure of :class:`~cmsim.stiffness.table.MeshTable` (pair
curves over the tooth rotation u, one per flank and distinct tooth pair,
interpolated by the same Catmull-Rom rule):

- the geometric fields of the mesh table (gap, normal, lever arms, contact
  points, curvature radii; stiffness and force are 0: no torque is involved);
- the coefficients alpha, beta [m/N] of the Weber-Banaschek local approach
  delta_H = F (alpha - beta ln F) (:class:`cmsim.contact.hertz.LocalContactLaw`,
  with a tooth fault's local factor);
- the global compliance [m/N] of both gears between each candidate and the
  candidate d slots away on either flank, from the ContactModel's compliance
  objects (:mod:`cmsim.contact.compliance`), i.e. the matrix C of
  :func:`cmsim.contact.load_sharing.solve_load_sharing` at every position.

Out of its window a curve holds its nearest valid values (the coupling of a
candidate with one out of mesh is 0).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..contact.candidates import WORKING
from ..contact.compliance import PLANE_STRAIN
from ..contact.ltca import ContactModel, LoadedContacts
from ..errors import InputError
from .build import MODEL_VERSION, _fill_out_of_mesh, table_fields
from .table import FAR_GAP_M, FIELDS, MeshTable

__all__ = ["ComplianceTable", "build_compliance_table", "COMPLIANCE_VERSION"]

#: bump when a change alters the numbers of a compliance table (invalidates the cache)
COMPLIANCE_VERSION = "compliance-2"


@dataclass(frozen=True, eq=False)
class ComplianceTable:
    """Torque-independent tables of the original mesh model.

    Attributes
    ----------
    mesh : MeshTable
        Geometric pair curves (its stiffness and force fields are 0, its torque 0).
    curves : ndarray, shape (2, pair_curves, 2 + 2 (2 S - 1), samples)
        Per pair curve: alpha [m/N], beta [m/N], then the compliance [m/N] with
        the pair d slots away on flank f' (index 2 + f' (2 S - 1) + d + S - 1,
        d = -(S-1) .. S-1), S the slots (samples / positions per pitch).
    meta : dict
    """

    mesh: MeshTable
    curves: np.ndarray
    meta: dict = field(default_factory=dict)

    @property
    def slots(self) -> int:
        return self.mesh.curves.shape[-1] // self.mesh.positions_per_pitch

    def single_pair_stiffness_n_per_m(self, force_n: float) -> float:
        """Secant stiffness 1 / (C_jj + alpha - beta ln F) [N/m] of a working pair at mid-window, at a force [N]."""
        s = self.slots
        data = self.curves[0, 0]
        valid = self.mesh.curves[0, 0, FIELDS.index("gap_m")] < FAR_GAP_M
        own = data[2 + (s - 1)]
        compliance = own + data[0] - data[1] * math.log(force_n)
        return float(np.median(1.0 / compliance[valid]))

    def to_arrays(self) -> dict[str, np.ndarray]:
        arrays = {f"mesh_{k}": v for k, v in self.mesh.to_arrays().items()}
        arrays["compliance_curves"] = self.curves
        return arrays

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, np.ndarray], meta: dict | None = None) -> ComplianceTable:
        mesh = MeshTable.from_arrays({k[5:]: v for k, v in arrays.items() if k.startswith("mesh_")}, meta)
        return cls(mesh=mesh, curves=np.asarray(arrays["compliance_curves"]), meta=dict(meta or {}))


def build_compliance_table(
    transmission,
    *,
    positions: int = 128,
    method: str = "analytic",
    plane: str = PLANE_STRAIN,
    spacing_m: float | None = None,
    faults: tuple = (),
    fe=None,
    influence=None,
    model: ContactModel | None = None,
) -> ComplianceTable:
    """The :class:`ComplianceTable` of a transmission (healthy: one period; gear faults: lcm(z1, z2) pitches)."""
    if isinstance(positions, bool) or not isinstance(positions, int | np.integer) or positions < 8:
        raise InputError("positions", f"{positions!r} is not allowed; allowed: an integer >= 8")
    model = model or ContactModel(
        transmission, method=method, plane=plane, spacing_m=spacing_m, faults=faults, fe=fe, influence=influence
    )
    pair = model.pair
    z1, z2 = pair.tooth1.teeth, pair.tooth2.teeth
    pitch = 2.0 * math.pi / z1
    start = pair.gear1_rotation_for_contact_rad(pair.start_of_contact_m)
    theta = start + np.arange(positions) * pitch / positions
    periods = math.lcm(z1, z2) if model.faults is not None else 1
    curves = ccurves = None
    valid_c = None
    for m in range(periods):
        geo = model.geometry(theta, pitch_offset=m)
        npos, npairs = geo.gap_m.shape
        zeros = np.zeros((npos, npairs))
        res = LoadedContacts(geo, 0.0, zeros, np.zeros(npos), zeros, zeros, np.zeros(npos))
        values = table_fields(res, z1 / z2, pair.center_distance_m)
        p1, f1, p2, f2 = model.body_loads(geo)
        law = model.local_law(geo, p1, f1, p2, f2)
        factor = model.faults.local_factor(geo, m) if model.faults is not None else np.ones_like(geo.gap_m)
        alpha = law.alpha * factor
        beta = law.beta * factor
        teeth1, teeth2 = model.physical_teeth(geo, m) if model.faults is not None else (geo.tooth1, geo.tooth2)
        offsets = np.unique(geo.tooth1)
        first = int(offsets.min()) * positions
        slots = int(offsets.max()) - int(offsets.min()) + 1
        samples = slots * positions
        span = 2 * slots - 1
        if curves is None:
            curves = np.full((2, periods, len(FIELDS), samples), np.nan)
            ccurves = np.zeros((2, periods, 2 + 2 * span, samples))
            valid_c = np.zeros((2, periods, samples), bool)
        curve_of = [
            (0 if fl == WORKING else 1, (int(i) - m) % periods) for i, fl in zip(geo.tooth1, geo.flank, strict=True)
        ]
        sample_of = [np.arange(positions) + int(i) * positions - first for i in geo.tooth1]
        for j, (flank, c) in enumerate(curve_of):
            curves[flank, c][:, sample_of[j]] = values[:, j, :].T
        for k in range(npos):
            use = np.where(np.isfinite(geo.gap_m[k]) & (geo.gap_m[k] < FAR_GAP_M))[0]
            if not len(use):
                continue
            cmat = model.compliance1.matrix(teeth1[use], p1[k, use], f1[k, use]) + model.compliance2.matrix(
                teeth2[use], p2[k, use], f2[k, use]
            )
            for a, ja in enumerate(use):
                flank, c = curve_of[ja]
                s = sample_of[ja][k]
                valid_c[flank, c, s] = True
                ccurves[flank, c, 0, s] = alpha[k, ja]
                ccurves[flank, c, 1, s] = beta[k, ja]
                for b, jb in enumerate(use):
                    flank_b = curve_of[jb][0]
                    d = int(geo.tooth1[jb]) - int(geo.tooth1[ja])
                    ccurves[flank, c, 2 + flank_b * span + d + slots - 1, s] = cmat[a, b]
    for f in (0, 1):
        for c in range(periods):
            curves[f, c] = _fill_out_of_mesh(curves[f, c])
            good = np.where(valid_c[f, c])[0]
            bad = np.where(~valid_c[f, c])[0]
            if not len(good):
                ccurves[f, c, 0] = 1e-9
                ccurves[f, c, 2 + f * span + slots - 1] = 1e-9
                continue
            own = 2 + f * span + slots - 1
            for i in (0, 1, own):
                ccurves[f, c, i, bad] = np.interp(bad, good, ccurves[f, c, i, good])
    mesh = MeshTable(
        torque_nm=0.0,
        teeth1=z1,
        teeth2=z2,
        positions_per_pitch=positions,
        start_rad=float(start),
        curves=curves,
        first_sample=first,
        transmission_error_m=np.zeros(positions * periods),
        rotation_rad=np.zeros(positions * periods),
        pairs_loaded=np.zeros(positions * periods, int),
        torque_error=np.zeros(positions * periods),
        base_radius1_m=pair.tooth1.base_radius_m,
        meta={"method": model.method, "plane": model.plane, "model_version": MODEL_VERSION},
    )
    meta = {
        "method": model.method,
        "plane": model.plane,
        "model_version": MODEL_VERSION,
        "compliance_version": COMPLIANCE_VERSION,
        "faults": [repr(f) for f in faults],
    }
    return ComplianceTable(mesh=mesh, curves=ccurves, meta=meta)
