"""Plane finite elements of a gear: the mapped quadrilateral mesh (:mod:`.gear_mesh`) and plane
elasticity with scikit-fem (:mod:`.elasticity`, imported on first use)."""
