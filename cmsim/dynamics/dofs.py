"""The 19 degrees of freedom of the seed paper's transmission and their names.

Order (seed eq. 3): q = {q_1b1, q_1R1, q_1b2, q_2b1, q_2R1, q_2b2, theta_out}
with q_node = {x, y, theta}; y is the line of centres. The dynamic model
integrates the deviations of these coordinates from the nominal rigid-body
motion (every rotation at its shaft's imposed speed), so that no coordinate
grows with time.
"""

from __future__ import annotations

__all__ = [
    "NODES",
    "BEARING_NODES",
    "GEAR_NODES",
    "N_DOF",
    "THETA_OUT",
    "dof",
    "DOF_NAMES",
    "shaft_of",
    "INPUT_NODE",
    "PaperLayout",
    "paper_layout",
]

from dataclasses import dataclass

import numpy as np

from ..nodes import BEARING_NODES, GEAR_NODES, NODES

_COMPONENTS = ("x", "y", "theta")

DOF_NAMES = tuple(f"{n}_{c}" for n in NODES for c in _COMPONENTS) + ("out_theta",)
N_DOF = len(DOF_NAMES)
THETA_OUT = DOF_NAMES.index("out_theta")
#: the node whose rotation the input coupling joins to the imposed input angle
INPUT_NODE = "1b1"


def dof(node: str, component: str) -> int:
    """Index of ``component`` ('x', 'y' or 'theta') of ``node`` ('1b1', ..., or 'out' for theta_out)."""
    if node == "out":
        if component != "theta":
            raise ValueError("the output inertia has only a 'theta' degree of freedom")
        return THETA_OUT
    return 3 * NODES.index(node) + _COMPONENTS.index(component)


def shaft_of(node: str) -> int:
    """1 for nodes on the input shaft, 2 for the output shaft and the output inertia."""
    return 2 if node == "out" else int(node[0])


@dataclass(frozen=True, eq=False)
class PaperLayout:
    """The dof layout of the seed's 19-dof model, with the attributes of a drivetrain's ``DofLayout``.

    ``names`` as :data:`DOF_NAMES`; ``rotation`` and ``lateral`` (n,) bool;
    ``speed_factor`` (n,): each dof's nominal speed over the input shaft's
    (1 on shaft 1's rotations, -z1/z2 on shaft 2's and on the output inertia,
    0 on x and y); ``shaft_of`` (n,): the shaft name of each dof ("1", "2").
    """

    names: tuple[str, ...]
    rotation: np.ndarray
    lateral: np.ndarray
    speed_factor: np.ndarray
    shaft_of: tuple[str, ...]

    def index(self, node: str, component: str) -> int:
        """Index of ``component`` ('x', 'y', 'theta') of ``node`` (KeyError if that dof does not exist)."""
        name = f"{node}_{component}"
        if name not in self.names:
            raise KeyError(name)
        return self.names.index(name)

    def __len__(self) -> int:
        return len(self.names)


def paper_layout(transmission) -> PaperLayout:
    """The 19-dof layout of ``transmission`` (a seed-form Transmission: gear1 drives gear2).

    Parameters
    ----------
    transmission : Transmission
        Its gears' tooth counts give the output shaft's speed factor -z1/z2.

    Returns
    -------
    PaperLayout
        Names, rotation and lateral masks, speed factors [-], shafts.

    References
    ----------
    .. [1] *A dynamic model for the study of gear transmissions* (the seed
       paper), eq. (3): q = {q_1b1, q_1R1, q_1b2, q_2b1, q_2R1, q_2b2, theta_out}.
    """
    rotation = np.array([name.endswith("_theta") for name in DOF_NAMES])
    shafts = tuple(shaft_of(name.rsplit("_", 1)[0]) for name in DOF_NAMES)
    ratio = transmission.gear1.teeth / transmission.gear2.teeth
    factor = np.where(rotation, np.where(np.array(shafts) == 1, 1.0, -ratio), 0.0)
    for a in (rotation, factor):
        a.flags.writeable = False
    lateral = ~rotation
    lateral.flags.writeable = False
    return PaperLayout(DOF_NAMES, rotation, lateral, factor, tuple(str(s) for s in shafts))
