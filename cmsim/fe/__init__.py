"""Plane finite elements of a gear: mapped quadrilateral mesh and plane elasticity (scikit-fem)."""

from .elasticity import PLANE_STRAIN, PLANE_STRESS, PlaneElasticBody, lame_constants
from .gear_mesh import GearMesh, gear_mesh

__all__ = ["PLANE_STRAIN", "PLANE_STRESS", "PlaneElasticBody", "lame_constants", "GearMesh", "gear_mesh"]
