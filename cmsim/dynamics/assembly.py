"""Constant mass, damping and stiffness matrices of the 19-dof model, assembled by dof index.

Each element returns its own small matrices and the dofs they act on:
a lumped node (mass, inertia), a shaft segment (flexion in x and y, torsion),
a torsional coupling (to the imposed input angle, or to the output inertia) and
a bearing's viscous damping (to the fixed housing). The non-linear bearing and
mesh forces are not here (see :mod:`cmsim.dynamics._kernels`).

Reference: the seed paper, section 2, eq. (3) and Tables 1-3.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..nodes import SHAFT_SEGMENTS
from .dofs import BEARING_NODES, INPUT_NODE, N_DOF, THETA_OUT, dof

__all__ = ["LinearSystem", "assemble", "assemble_drivetrain", "spring_element"]


@dataclass(frozen=True, eq=False)
class LinearSystem:
    """M (diagonal), C and K [SI] of the 19 dofs."""

    mass: np.ndarray  # (19,) masses [kg] and inertias [kg m^2]
    damping: np.ndarray  # (19, 19)
    stiffness: np.ndarray  # (19, 19)


def spring_element(k: float) -> np.ndarray:
    """2x2 matrix [[k, -k], [-k, k]] of a spring (or damper) of constant k between two dofs.

    Parameters
    ----------
    k : float
        Stiffness [N/m or N m/rad] or damping [N s/m or N m s/rad].

    Returns
    -------
    numpy.ndarray
        The element matrix, in the unit of k.

    References
    ----------
    .. [1] *A dynamic model for the study of gear transmissions* (the seed
       paper), section 2, eq. (3) and Tables 1-3.
    """
    return np.array([[k, -k], [-k, k]])


def _add(matrix: np.ndarray, dofs: tuple[int, ...], element: np.ndarray) -> None:
    idx = np.asarray(dofs)
    matrix[np.ix_(idx, idx)] += element


def assemble(transmission) -> LinearSystem:
    """Constant mass, damping and stiffness matrices M, C, K of the 19-dof model of ``transmission``.

    Parameters
    ----------
    transmission : Transmission
        Node masses [kg] and inertias [kg m^2], shaft flexion and torsion
        stiffnesses [N/m, N m/rad] and dampings [N s/m, N m s/rad], bearing
        dampings [N s/m] and couplings.

    Returns
    -------
    LinearSystem
        ``mass`` (19,) [kg, kg m^2], ``damping`` and ``stiffness`` (19, 19) [SI].

    References
    ----------
    .. [1] *A dynamic model for the study of gear transmissions* (the seed
       paper), section 2, eq. (3) and Tables 1-3.
    """
    mass = np.zeros(N_DOF)
    c = np.zeros((N_DOF, N_DOF))
    k = np.zeros((N_DOF, N_DOF))
    for node in BEARING_NODES:
        b = transmission.bearings[node]
        mass[[dof(node, "x"), dof(node, "y")]] = b.node_mass_kg
        mass[dof(node, "theta")] = b.node_inertia_kg_m2
        for comp in ("x", "y"):  # bearing damping to the housing
            c[dof(node, comp), dof(node, comp)] += b.damping_n_s_per_m
    for node, gear in (("1R1", transmission.gear1), ("2R1", transmission.gear2)):
        mass[[dof(node, "x"), dof(node, "y")]] = gear.mass_kg
        mass[dof(node, "theta")] = gear.inertia_kg_m2
    mass[THETA_OUT] = transmission.output_inertia_kg_m2
    for key, (a, b) in SHAFT_SEGMENTS.items():
        s = transmission.shafts[key]
        for comp in ("x", "y"):
            pair = (dof(a, comp), dof(b, comp))
            _add(k, pair, spring_element(s.flexion_stiffness_n_per_m))
            _add(c, pair, spring_element(s.flexion_damping_n_s_per_m))
        pair = (dof(a, "theta"), dof(b, "theta"))
        _add(k, pair, spring_element(s.torsion_stiffness_n_m_per_rad))
        _add(c, pair, spring_element(s.torsion_damping_n_m_s_per_rad))
    # input coupling: theta_1b1 to the imposed input angle (a spring to ground in deviations)
    cin = transmission.input_coupling
    i_in = dof(INPUT_NODE, "theta")
    k[i_in, i_in] += cin.torsion_stiffness_n_m_per_rad
    c[i_in, i_in] += cin.torsion_damping_n_m_s_per_rad
    cout = transmission.output_coupling
    pair = (dof("2b2", "theta"), THETA_OUT)
    _add(k, pair, spring_element(cout.torsion_stiffness_n_m_per_rad))
    _add(c, pair, spring_element(cout.torsion_damping_n_m_s_per_rad))
    return LinearSystem(mass=mass, damping=c, stiffness=k)


def assemble_drivetrain(train) -> LinearSystem:
    """Constant M, C, K of any drivetrain, assembled element by element by dof index.

    The elements are those of :func:`assemble`, placed by the train's dof
    layout (:meth:`cmsim.drivetrain.Drivetrain.dof_layout`) instead of fixed
    indices: the lumped masses and inertias of the nodes (node, gear and
    bearing summed), each shaft segment's flexion (x, y) and torsion springs
    and dampers between its two nodes (a torsion element only where both
    nodes have a rotation), each bearing's viscous damping to the housing on
    its node's x and y, the drive's coupling from its node's rotation to the
    imposed input angle (a spring to ground in the deviations), and the load's
    coupling from its node's rotation to the load inertia. For the seed's
    train (:func:`cmsim.drivetrain.paper_drivetrain`) it is :func:`assemble`
    of the paper's transmission.

    Parameters
    ----------
    train : cmsim.drivetrain.Drivetrain
        The train (the dynamics layer takes it as an argument, it does not import it).

    Returns
    -------
    LinearSystem
        ``mass`` (n,) [kg, kg m^2], ``damping`` and ``stiffness`` (n, n) [SI], n the train's dofs.

    References
    ----------
    .. [1] *A dynamic model for the study of gear transmissions* (the seed
       paper), section 2, eq. (3) and Tables 1-3.
    """
    layout = train.dof_layout()
    n = len(layout)
    c = np.zeros((n, n))
    k = np.zeros((n, n))

    def has(node: str, comp: str) -> bool:
        try:
            layout.index(node, comp)
        except KeyError:
            return False
        return True

    for shaft in train.shafts:
        names = shaft.node_names
        for a, b, s in zip(names[:-1], names[1:], shaft.segments, strict=True):
            for comp in ("x", "y"):
                pair = (layout.index(a, comp), layout.index(b, comp))
                _add(k, pair, spring_element(s.flexion_stiffness_n_per_m))
                _add(c, pair, spring_element(s.flexion_damping_n_s_per_m))
            if has(a, "theta") and has(b, "theta"):
                pair = (layout.index(a, "theta"), layout.index(b, "theta"))
                _add(k, pair, spring_element(s.torsion_stiffness_n_m_per_rad))
                _add(c, pair, spring_element(s.torsion_damping_n_m_s_per_rad))
    for at in train.bearings:
        for comp in ("x", "y"):
            i = layout.index(at.node, comp)
            c[i, i] += at.bearing.damping_n_s_per_m
    drive = layout.index(train.drive.node, "theta")
    k[drive, drive] += train.drive.coupling.torsion_stiffness_n_m_per_rad
    c[drive, drive] += train.drive.coupling.torsion_damping_n_m_s_per_rad
    pair = (layout.index(train.load.node, "theta"), layout.index("out", "theta"))
    _add(k, pair, spring_element(train.load.coupling.torsion_stiffness_n_m_per_rad))
    _add(c, pair, spring_element(train.load.coupling.torsion_damping_n_m_s_per_rad))
    return LinearSystem(mass=np.array(layout.mass, dtype=float), damping=c, stiffness=k)
