"""The 19 degrees of freedom of the seed paper's transmission and their names.

Order (seed eq. 3): q = {q_1b1, q_1R1, q_1b2, q_2b1, q_2R1, q_2b2, theta_out}
with q_node = {x, y, theta}; y is the line of centres. The dynamic model
integrates the deviations of these coordinates from the nominal rigid-body
motion (every rotation at its shaft's imposed speed), so that no coordinate
grows with time.
"""

from __future__ import annotations

__all__ = ["NODES", "BEARING_NODES", "GEAR_NODES", "N_DOF", "THETA_OUT", "dof", "DOF_NAMES", "shaft_of"]

from ..nodes import BEARING_NODES, GEAR_NODES, NODES

N_DOF = 19
THETA_OUT = 18


def dof(node: str, component: str) -> int:
    """Index of ``component`` ('x', 'y' or 'theta') of ``node`` ('1b1', ..., or 'out' for theta_out)."""
    if node == "out":
        if component != "theta":
            raise ValueError("the output inertia has only a 'theta' degree of freedom")
        return THETA_OUT
    return 3 * NODES.index(node) + ("x", "y", "theta").index(component)


def shaft_of(node: str) -> int:
    """1 for nodes on the input shaft, 2 for the output shaft and the output inertia."""
    return 2 if node == "out" else int(node[0])


DOF_NAMES = tuple(f"{n}_{c}" for n in NODES for c in ("x", "y", "theta")) + ("out_theta",)
