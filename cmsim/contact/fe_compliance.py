"""Global tooth compliance from a plane finite-element model of the gear (Andersson-Vedmar split).

The tooth deflection under a contact load is split, as in Andersson & Vedmar
(2003) and the seed paper's model, into a *local* part near the contact,
given by the Weber-Banaschek formula (:mod:`cmsim.contact.hertz`), and a
*global* part: the displacement of a reference point inside the tooth,
computed here by plane elasticity (:mod:`cmsim.fe`) on a mesh of the whole
gear (or a sector) down to the bore, which is held fixed. The reference point
of a contact is on its load line at the depth where the local part takes over,
the tooth centre line (Weber 1949, Cornell 1981): the Weber-Banaschek
approach is that of the surface relative to this point, so no deflection is
counted twice; the same depth enters the local law.

Unit loads (x and y) are put on the nodes of both flanks of one tooth, from
just below the form circle to the tip rounding; the displacements of the
reference points of all those nodes on the loaded tooth and its neighbours
give the influence tensor

    G[d, flank_i, flank_j, i, j, a, c] = u_a(reference point of node i on tooth d | unit load c at node j on tooth 0),

in each tooth's own body frame [m/N]. Between nodes it is interpolated
bilinearly in the radii of the response and load points; for loads f_i, f_j
the influence coefficient is C_ij = f_i . G f_j. Teeth farther apart than
``neighbours`` do not interact. The tensor depends on geometry, material,
plane model and mesh only, not on the torque; :mod:`cmsim.io.fe_cache` keeps it
on disk.

References: A. Andersson & L. Vedmar, "A dynamic model to determine
vibrations in involute helical gears", J. Sound Vib. 260 (2003) 195-212;
L. Vedmar, "On the design of external involute helical gears", Trans. Machine
Elements Div., Lund Inst. Technol., 1981; C. Weber, DSIR Rep. 3, 1949;
R. W. Cornell, J. Mech. Des. 103 (1981) 447-459.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..fe.gear_mesh import LEFT, RIGHT, gear_mesh
from ..geometry.tooth import ToothProfile

__all__ = [
    "FE_MODEL_VERSION",
    "FECompliance",
    "FEInfluence",
    "FESettings",
    "fe_influence",
    "gear_fe_influence",
    "reference_points",
    "same_gear_body",
]

#: bump when a change alters the influence numbers (invalidates the cache)
FE_MODEL_VERSION = "fe-1"


@dataclass(frozen=True)
class FESettings:
    """Settings of the finite-element compliance.

    Attributes
    ----------
    density : int
        Mesh density (:func:`cmsim.fe.gear_mesh.gear_mesh`), >= 1.
    sector_teeth : int or None
        Teeth meshed around the loaded one (odd, >= 2 neighbours + 1), cut
        faces fixed; None: the whole gear.
    neighbours : int
        Teeth on each side of a loaded tooth whose deflection is kept, >= 1
        (at most z/2 are kept).
    """

    density: int = 2
    sector_teeth: int | None = None
    neighbours: int = 3

    def __post_init__(self):
        from ..validation import check_int

        object.__setattr__(self, "density", check_int("fe_density", self.density, ge=1, le=16))
        object.__setattr__(self, "neighbours", check_int("fe_neighbours", self.neighbours, ge=1, le=20))
        if self.sector_teeth is not None:
            st = check_int("fe_sector_teeth", self.sector_teeth, ge=3)
            if st % 2 == 0 or st < 2 * self.neighbours + 1:
                raise InputError(
                    "fe_sector_teeth",
                    f"{st} is not allowed; allowed: an odd number >= 2 neighbours + 1 = {2 * self.neighbours + 1}",
                )
            object.__setattr__(self, "sector_teeth", st)


@dataclass(frozen=True, eq=False)
class FEInfluence:
    """Influence tensor of one gear (see module doc) and the node radii it is sampled at."""

    radius_m: np.ndarray  # (K,) increasing
    tensor: np.ndarray  # (2 D + 1, 2, 2, K, K, 2, 2) [m/N]
    teeth: int
    meta: dict

    @property
    def neighbours(self) -> int:
        return (self.tensor.shape[0] - 1) // 2

    def to_arrays(self):
        return {"radius_m": self.radius_m, "tensor": self.tensor, "teeth": np.array(self.teeth)}, self.meta

    @classmethod
    def from_arrays(cls, arrays, meta):
        return cls(arrays["radius_m"], arrays["tensor"], int(arrays["teeth"]), dict(meta))


def _profile_along_radius(tooth: ToothProfile, radius):
    """Points and outward normals of the right flank at the given radii (involute to tip rounding)."""
    r = tooth.radius_m
    keep = np.concatenate([[True], np.diff(r) > 0])
    r, pts, nrm = r[keep], tooth.points_m[keep], tooth.normals[keep]
    p = np.stack([np.interp(radius, r, pts[:, 0]), np.interp(radius, r, pts[:, 1])], axis=-1)
    n = np.stack([np.interp(radius, r, nrm[:, 0]), np.interp(radius, r, nrm[:, 1])], axis=-1)
    return p, n / np.linalg.norm(n, axis=-1, keepdims=True)


def reference_points(points_m: np.ndarray, inward_m: np.ndarray, lowest_y_m: float) -> np.ndarray:
    """Reference points [m]: on each load line, at the tooth centre line (x = 0) of the tooth's body frame.

    ``inward_m`` are unit directions into the tooth; the depth is |x| / |n_x|
    (the depth of the Weber-Banaschek law, :meth:`ContactModel.local_law`),
    kept above ``lowest_y_m``.
    """
    depth = np.abs(points_m[:, 0]) / np.maximum(np.abs(inward_m[:, 0]), 1e-12)
    ref = points_m + depth[:, None] * inward_m
    ref[:, 0] = 0.0
    ref[:, 1] = np.maximum(ref[:, 1], lowest_y_m)
    return ref


def _rotation(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def fe_influence(
    tooth: ToothProfile,
    youngs_modulus_pa: float,
    poisson_ratio: float,
    face_width_m: float,
    bore_radius_m: float,
    plane: str,
    settings: FESettings | None = None,
) -> FEInfluence:
    """Compute the influence tensor of one gear by plane finite elements (see module doc)."""
    settings = settings or FESettings()
    from ..fe.elasticity import PlaneElasticBody  # scikit-fem, imported when needed

    mesh = gear_mesh(tooth, bore_radius_m, density=settings.density, sector_teeth=settings.sector_teeth)
    z = tooth.teeth
    d_max = min(settings.neighbours, z // 2)  # a small gear has fewer teeth to either side
    body = PlaneElasticBody(
        mesh.points_m, mesh.quads, mesh.fixed, youngs_modulus_pa, poisson_ratio, face_width_m, plane
    )
    # load nodes of the right flank of tooth 0: vertices and edge midpoints, from the last node
    # below the form circle up to the tip rounding; the left flank mirrors them
    right = mesh.points_m[mesh.flank_vertices[(0, RIGHT)]]
    mids = 0.5 * (right[1:] + right[:-1])
    nodes = np.empty((2 * len(right) - 1, 2))
    nodes[0::2], nodes[1::2] = right, mids
    radius = np.hypot(nodes[:, 0], nodes[:, 1])
    first = max(0, int(np.searchsorted(radius, tooth.form_radius_m)) - 1)
    nodes, radius = nodes[first:], radius[first:]
    if np.any(np.diff(radius) <= 0):
        raise InputError("fe_density", "the flank nodes are not ordered by radius; the tooth cannot be meshed")
    _, outward = _profile_along_radius(tooth, np.clip(radius, tooth.form_radius_m, tooth.tip_radius_m))
    mirror = np.array([-1.0, 1.0])
    flank_nodes = {RIGHT: nodes, LEFT: nodes * mirror}
    flank_inward = {RIGHT: -outward, LEFT: -outward * mirror}
    lowest = bore_radius_m + 0.5 * (tooth.root_radius_m - bore_radius_m)
    k = len(radius)
    # loads: every node of both flanks of tooth 0, x then y
    dofs = np.concatenate([body.node_dofs(flank_nodes[f]) for f in (LEFT, RIGHT)])  # (2K, 2)
    cases = np.concatenate([dofs[:, 0], dofs[:, 1]])
    u = body.solve_nodal_loads(cases, np.ones(len(cases)))
    pitch = 2.0 * math.pi / z
    tensor = np.empty((2 * d_max + 1, 2, 2, k, k, 2, 2))
    for di, d in enumerate(range(-d_max, d_max + 1)):
        rot = _rotation(d * pitch)
        for fi in (LEFT, RIGHT):
            ref = reference_points(flank_nodes[fi], flank_inward[fi], lowest)
            disp = body.probe(ref @ rot.T, u)  # (K, 2, cases) world frame
            local = np.einsum("ba,kbc->kac", rot, disp)  # back to tooth d's frame
            for fj in (LEFT, RIGHT):
                cols = slice(fj * k, (fj + 1) * k)
                ux = local[:, :, : 2 * k][:, :, cols]  # unit x loads at flank fj nodes
                uy = local[:, :, 2 * k :][:, :, cols]
                tensor[di, fi, fj] = np.stack([ux, uy], axis=-1).transpose(0, 2, 1, 3)
    meta = {
        "dofs": body.dofs,
        "elements": len(mesh.quads),
        "teeth_meshed": len(mesh.teeth),
        "fillet_turn_deg": mesh.fillet_turn_deg,
        "model_version": FE_MODEL_VERSION,
    }
    return FEInfluence(radius, tensor, z, meta)


def gear_fe_influence(tooth: ToothProfile, gear, plane: str, settings: FESettings | None = None) -> FEInfluence:
    """:func:`fe_influence` of a :class:`~cmsim.transmission.SpurGear` (its material, face width and bore)."""
    return fe_influence(
        tooth, gear.youngs_modulus_pa, gear.poisson_ratio, gear.face_width_m, gear.bore_radius_m, plane, settings
    )


def same_gear_body(tooth1: ToothProfile, gear1, tooth2: ToothProfile, gear2) -> bool:
    """Whether two gears have one influence tensor: equal parameters and the same generated tooth."""
    return gear1 == gear2 and np.array_equal(tooth1.points_m, tooth2.points_m)


class FECompliance:
    """The :class:`~cmsim.contact.compliance.ToothCompliance` of one gear from its FE influence tensor."""

    def __init__(self, influence: FEInfluence):
        self.influence = influence
        self.radius = influence.radius_m
        self.z = influence.teeth

    def _bracket(self, radius):
        r = self.radius
        i = np.clip(np.searchsorted(r, radius) - 1, 0, len(r) - 2)
        w = np.clip((radius - r[i]) / (r[i + 1] - r[i]), 0.0, 1.0)
        return i, w

    def matrix(self, teeth, points_m, directions):
        teeth = np.asarray(teeth)
        p, f = np.asarray(points_m, dtype=float), np.asarray(directions, dtype=float)
        n = len(teeth)
        half = self.z // 2
        d = (teeth[:, None] - teeth[None, :] + half) % self.z - half
        near = np.abs(d) <= self.influence.neighbours
        di = np.where(near, d, 0) + self.influence.neighbours
        flank = np.where(p[:, 0] > 0, RIGHT, LEFT)
        ii, wi = self._bracket(np.hypot(p[:, 0], p[:, 1]))
        fi = np.broadcast_to(flank[:, None], (n, n))
        fj = np.broadcast_to(flank[None, :], (n, n))
        g = self.influence.tensor
        total = np.zeros((n, n, 2, 2))
        for a in (0, 1):
            wa = (wi if a else 1.0 - wi)[:, None]
            for c in (0, 1):
                wc = (wi if c else 1.0 - wi)[None, :]
                total += (wa * wc)[..., None, None] * g[di, fi, fj, (ii + a)[:, None], (ii + c)[None, :]]
        c_ij = np.einsum("ia,ijac,jc->ij", f, total, f)
        return np.where(near, c_ij, 0.0)
