"""Static equilibrium of the 19-dof model under the same force laws (the start of every run).

The deviations q solve f(q) = f_ext - K q - f_b(q) - f_R(q, 0) = 0 at t = 0 with
every rotation at its imposed speed (dq/dt = 0): the bearing and mesh laws are
those of the kernel, friction included (it acts with the nominal sliding
speeds). A linear estimate (bearings and mesh replaced by springs) starts a
Powell hybrid solve of the non-linear equations (seed section 5: the central
positions of bearings and gears from a quasi-static analysis as initial
conditions).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import root

from ..errors import InputError
from ..nodes import SHAFT_NODES
from . import _kernels as K
from .dofs import BEARING_NODES, N_DOF, dof
from .pack import Packed

__all__ = [
    "static_equilibrium",
    "net_forces",
    "linearized_stiffness",
    "natural_frequencies_hz",
    "mesh_vector",
    "undamped_modes",
]


def net_forces(packed: Packed, q: np.ndarray, t: float = 0.0) -> np.ndarray:
    """Net generalised forces [N, N m] on the 19 dofs at rest in the rotating motion (dq/dt = 0)."""
    y = np.concatenate([q, np.zeros(N_DOF)])
    dydt = np.empty(2 * N_DOF)
    K.rhs(t, y, dydt, packed.params)
    return dydt[N_DOF:] / packed.params[0]


def mesh_vector(packed: Packed) -> np.ndarray:
    """The mesh's relative displacement along the line of action per unit deviation of each dof, d (19,).

    d . q = (u1 - u2) . n + r_b1 theta1 + r_b2 theta2 [m], n the unit line of
    action from gear 1 into gear 2, u the gear centres' translations, theta
    the rotation deviations (gear 2's counted so that a positive one closes
    the working flanks): the approach of the working flanks, the ``dte_m``
    channel without its gap (:func:`cmsim.dynamics.simulate.channels_from_output`).

    Parameters
    ----------
    packed : Packed
        The kernel arrays of a run (line of action, base radii).

    Returns
    -------
    numpy.ndarray
        (19,) [m/m, m/rad].

    References
    ----------
    .. [1] *A dynamic model for the study of gear transmissions* (the seed
       paper), section 2: the mesh deflection along the line of action.
    """
    d = packed.line_of_action
    g = np.zeros(N_DOF)
    g[[K.G1X, K.G1Y]] = d
    g[K.G1T] = packed.base_radius1_m
    g[[K.G2X, K.G2Y]] = -d
    g[K.G2T] = packed.base_radius2_m
    return g


def _linear_guess(packed: Packed, mesh_stiffness: float, bearing_stiffness: float) -> np.ndarray:
    """Equilibrium with springs for the bearings and the mesh, then the bearing clearance taken up.

    The springs give the directions of the bearing loads; each bearing node is
    then moved along its load by the radial play plus the Hertz deflection of
    the most loaded ball (Stribeck: Q_max = 5 F / Z), the gears with their
    shaft's bearings, and shaft 2 is turned so that the mesh approach stays as
    the springs had it.
    """
    k = packed.linear.stiffness.copy()
    for node in BEARING_NODES:
        for comp in ("x", "y"):
            i = dof(node, comp)
            k[i, i] += bearing_stiffness
    g = mesh_vector(packed)
    k += mesh_stiffness * np.outer(g, g)
    q = np.linalg.solve(k, packed.params[7])
    b_int, b_real = packed.params[8], packed.params[9]
    shift = {}
    for b, node in enumerate(BEARING_NODES):
        ix = dof(node, "x")
        disp = q[ix : ix + 2]
        norm = np.linalg.norm(disp)
        if norm == 0.0:
            shift[node] = np.zeros(2)
            continue
        force = bearing_stiffness * norm
        q_max = 5.0 * force / b_int[b, 1]
        travel = b_real[b, 1] + (q_max / b_real[b, 0]) ** (2.0 / 3.0)
        shift[node] = disp / norm * travel - disp
    before = g @ q
    for shaft, nodes in SHAFT_NODES.items():
        mean = 0.5 * (shift[f"{shaft}b1"] + shift[f"{shaft}b2"])
        for node in nodes:
            ix = dof(node, "x")
            q[ix : ix + 2] += shift.get(node, mean)
    # turn shaft 2 (and the output) so that the mesh approach is what the springs gave
    turn = (before - g @ q) / packed.base_radius2_m
    for i in (dof("2b1", "theta"), dof("2R1", "theta"), dof("2b2", "theta"), N_DOF - 1):
        q[i] += turn
    return q


def _scales() -> np.ndarray:
    scale = np.where(np.arange(N_DOF) % 3 == 2, 1e-5, 1e-6)
    scale[-1] = 1e-5
    return scale


def _newton(packed: Packed, q: np.ndarray, tol_n: float, iterations: int = 60, t: float = 0.0) -> np.ndarray:
    """Damped Newton with a backtracking line search on the force residual (tangent by differences)."""
    scale = _scales()
    r = net_forces(packed, q, t)
    for _ in range(iterations):
        if np.max(np.abs(r)) <= tol_n:
            break
        jac = -linearized_stiffness(packed, q, t) * scale[None, :]
        step = np.linalg.lstsq(jac, -r, rcond=1e-14)[0] * scale
        norm = np.linalg.norm(r)
        t = 1.0
        while t > 1e-6:
            trial = q + t * step
            rt = net_forces(packed, trial, t)
            if np.linalg.norm(rt) < (1.0 - 1e-4 * t) * norm:
                q, r = trial, rt
                break
            t *= 0.5
        else:
            break
    return q


def static_equilibrium(packed: Packed, *, tol_n: float = 1e-6, t: float = 0.0) -> np.ndarray:
    """Deviations q [m, rad] of static equilibrium at time t [s] (default 0: the start of a run).

    A Powell hybrid solve from the linear estimate; if it stalls (a bearing at
    the edge of its clearance makes the tangent nearly singular), a damped
    Newton polish, then a continuation that starts at four times the load and
    walks down to it. At t > 0 the mesh and the balls stand where the imposed
    rotation has carried them (another position in the mesh cycle).

    Raises
    ------
    InputError
        If no strategy converges.
    """
    k_mesh = packed.mesh_stiffness_guess_n_per_m
    f_ext = packed.params[7]
    tol = tol_n * max(1.0, float(np.abs(f_ext).max()))
    scale = _scales()

    def solve(q_start):
        sol = root(
            lambda z: net_forces(packed, z * scale, t) / 1e3,
            q_start / scale,
            method="hybr",
            options={"xtol": 1e-13, "maxfev": 20000},
        )
        q = sol.x * scale
        if not np.all(np.isfinite(q)):
            return q_start
        if np.max(np.abs(net_forces(packed, q, t))) > tol:
            q = _newton(packed, q, tol, t=t)
        return q

    def ok(q):
        return np.all(np.isfinite(q)) and np.max(np.abs(net_forces(packed, q, t))) <= tol

    q = solve(_linear_guess(packed, k_mesh, 2e8))
    if not ok(q):
        original = f_ext.copy()
        try:
            q = _linear_guess(packed, k_mesh, 2e8) * 4.0
            for factor in (4.0, 3.0, 2.2, 1.6, 1.3, 1.1, 1.0):
                f_ext[:] = original * factor
                q = solve(q)
        finally:
            f_ext[:] = original
        q = solve(q)
    if not ok(q):
        err = np.max(np.abs(net_forces(packed, q, t)))
        raise InputError("equilibrium", f"the static equilibrium did not converge (residual {err:.3g} N)")
    return q


def linearized_stiffness(packed: Packed, q: np.ndarray, t: float = 0.0) -> np.ndarray:
    """Tangent stiffness -d(net forces)/dq at q [SI], by central differences (bearings and mesh linearised)."""
    jac = np.zeros((N_DOF, N_DOF))
    for j in range(N_DOF):
        step = 1e-9 if (j % 3 != 2 and j != N_DOF - 1) else 1e-8
        e = np.zeros(N_DOF)
        e[j] = step
        jac[:, j] = -(net_forces(packed, q + e, t) - net_forces(packed, q - e, t)) / (2.0 * step)
    return jac


def undamped_modes(stiffness: np.ndarray, mass: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Squared circular frequencies and mass-normalised mode shapes of K phi = omega^2 M phi, M diagonal.

    The symmetric part of K is taken (friction makes the tangent slightly
    unsymmetric); the problem is solved as the symmetric M^-1/2 K M^-1/2.

    Parameters
    ----------
    stiffness : numpy.ndarray
        (n, n) stiffness [SI].
    mass : numpy.ndarray
        (n,) masses [kg] and inertias [kg m^2].

    Returns
    -------
    tuple of numpy.ndarray
        omega^2 (n,) [rad^2/s^2], ascending (negative for an unstable
        tangent), and the shapes (n, n) as columns with phi^T M phi = 1.

    References
    ----------
    .. [1] M. Geradin & D. Rixen, *Mechanical Vibrations: Theory and
       Application to Structural Dynamics*, 3rd ed., Wiley 2015, section 2.3
       (the generalised eigenproblem of an undamped system).
    """
    k = 0.5 * (stiffness + stiffness.T)
    root = np.sqrt(mass)
    w2, vec = np.linalg.eigh(k / np.outer(root, root))
    return w2, vec / root[:, None]


def natural_frequencies_hz(packed: Packed, q: np.ndarray) -> np.ndarray:
    """Undamped natural frequencies [Hz] of the system linearised at q, ascending."""
    w2, _ = undamped_modes(linearized_stiffness(packed, q), packed.linear.mass)
    return np.sqrt(np.clip(w2, 0.0, None)) / (2.0 * np.pi)
