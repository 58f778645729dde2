"""Plane linear elasticity on a quadrilateral mesh with biquadratic elements (scikit-fem).

The displacement field u (m) of a plate of thickness b under in-plane loads
solves, for all virtual fields v,

    b * int [lambda* div u div v + 2 mu eps(u) : eps(v)] dA = f . v,

with mu = E / (2 (1 + nu)) and lambda* = E nu / ((1 + nu)(1 - 2 nu)) in plane
strain, lambda* = E nu / (1 - nu^2) in plane stress (the plane-stress Lame
constant, 2 lambda mu / (lambda + 2 mu)). Elements: scikit-fem's 9-node
Lagrange quadrilateral (ElementQuad2) for each component. The stiffness matrix
is factorised once (SuperLU) and solved for many load cases.

References: O. C. Zienkiewicz, R. L. Taylor & J. Z. Zhu, *The Finite Element
Method: Its Basis and Fundamentals*, 7th ed., 2013, ch. 6 (plane elasticity);
T. Gustafsson & G. D. McBain, "scikit-fem: a Python package for finite element
assembly", J. Open Source Softw. 5 (2020) 2369.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse.linalg import splu
from skfem import Basis, ElementQuad2, ElementVector, MeshQuad, asm, condense
from skfem.models.elasticity import linear_elasticity

__all__ = ["PLANE_STRAIN", "PLANE_STRESS", "PlaneElasticBody", "lame_constants"]

PLANE_STRAIN, PLANE_STRESS = "plane_strain", "plane_stress"


def lame_constants(youngs_modulus_pa: float, poisson_ratio: float, plane: str) -> tuple[float, float]:
    """(lambda*, mu) [Pa] of the plane model: plane strain or plane stress (see module doc)."""
    e, nu = youngs_modulus_pa, poisson_ratio
    mu = e / (2.0 * (1.0 + nu))
    if plane == PLANE_STRAIN:
        return e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), mu
    if plane == PLANE_STRESS:
        return e * nu / (1.0 - nu**2), mu
    raise ValueError(f"plane must be '{PLANE_STRAIN}' or '{PLANE_STRESS}', got {plane!r}")


class PlaneElasticBody:
    """A plane elastic body: mesh, material, thickness and the nodes held fixed.

    Parameters
    ----------
    points_m : array (n, 2)
        Mesh vertices [m].
    quads : array (m, 4)
        Vertex indices of each quadrilateral, counter-clockwise.
    fixed : callable
        ``fixed(x)`` with x of shape (2, k) returns True on the boundary
        facets whose displacement is zero (all their nodes, midsides included).
    youngs_modulus_pa, poisson_ratio, thickness_m : float
    plane : {"plane_strain", "plane_stress"}
    """

    def __init__(self, points_m, quads, fixed, youngs_modulus_pa, poisson_ratio, thickness_m, plane=PLANE_STRAIN):
        self.mesh = MeshQuad(
            np.ascontiguousarray(np.asarray(points_m, dtype=float).T),
            np.ascontiguousarray(np.asarray(quads, dtype=np.int64).T),
        )
        self.basis = Basis(self.mesh, ElementVector(ElementQuad2()))
        lam, mu = lame_constants(youngs_modulus_pa, poisson_ratio, plane)
        stiffness = thickness_m * asm(linear_elasticity(lam, mu), self.basis)
        facets = self.mesh.facets_satisfying(fixed, boundaries_only=True)
        if len(facets) == 0:
            raise ValueError("no boundary facet is fixed: the body would be free")
        self.fixed_dofs = self.basis.get_dofs(facets).flatten()
        self.free_dofs = np.setdiff1d(np.arange(self.basis.N), self.fixed_dofs)
        reduced = condense(stiffness, D=self.fixed_dofs, expand=False)
        self._lu = splu(reduced.tocsc(), permc_spec="COLAMD")

    @property
    def dofs(self) -> int:
        return int(self.basis.N)

    def node_dofs(self, points_m) -> np.ndarray:
        """(k, 2) x and y dof numbers of the nodes (vertices or edge midpoints) at the given points."""
        pts = np.atleast_2d(np.asarray(points_m, dtype=float))
        locs = self.basis.doflocs
        out = np.empty((len(pts), 2), dtype=np.int64)
        x_dofs = np.concatenate([self.basis.nodal_dofs[0], self.basis.facet_dofs[0]])
        y_dofs = np.concatenate([self.basis.nodal_dofs[1], self.basis.facet_dofs[1]])
        loc = locs[:, x_dofs]
        scale = np.ptp(locs, axis=1).max()
        for i, p in enumerate(pts):
            d = np.hypot(loc[0] - p[0], loc[1] - p[1])
            k = int(np.argmin(d))
            if d[k] > 1e-9 * scale:
                raise ValueError(f"no mesh node at {p}")
            out[i] = x_dofs[k], y_dofs[k]
        return out

    def solve_nodal_loads(self, dofs, values) -> np.ndarray:
        """Displacements (N, cases) for nodal loads: case c puts ``values[c]`` [N] on dof ``dofs[c]``."""
        dofs = np.asarray(dofs, dtype=np.int64)
        rhs = np.zeros((self.basis.N, len(dofs)))
        rhs[dofs, np.arange(len(dofs))] = values
        u = np.zeros_like(rhs)
        u[self.free_dofs] = self._lu.solve(np.ascontiguousarray(rhs[self.free_dofs]))
        return u

    def probe(self, points_m, displacements) -> np.ndarray:
        """Displacement vectors (k, 2, cases) [m] at interior points for each load case."""
        pts = np.atleast_2d(np.asarray(points_m, dtype=float))
        values = self.basis.probes(pts.T) @ displacements  # (2k, cases): all x, then all y
        k = len(pts)
        return np.stack([values[:k], values[k:]], axis=1)
