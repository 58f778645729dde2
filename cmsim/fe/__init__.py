"""Plane finite elements of a gear: mapped quadrilateral mesh (:mod:`.gear_mesh`) and plane
elasticity with scikit-fem (:mod:`.elasticity`, imported on first use)."""

from .gear_mesh import GearMesh, gear_mesh

__all__ = ["GearMesh", "gear_mesh"]
