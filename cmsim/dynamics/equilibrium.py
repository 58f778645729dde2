"""Static equilibrium of the dynamic model under the same force laws (the start of every run).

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
from . import _kernels as K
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
    """Net generalised forces [N, N m] on the dofs at rest in the rotating motion (dq/dt = 0)."""
    n = q.shape[0]
    y = np.concatenate([q, np.zeros(n)])
    dydt = np.empty(2 * n)
    K.rhs(t, y, dydt, packed.params)
    return dydt[n:] / packed.params.linear.minv


def mesh_vector(packed: Packed, mesh: int = 0) -> np.ndarray:
    """A mesh's relative displacement along its line of action per unit deviation of each dof, d (n,).

    d . q = (u1 - u2) . n + h (r_b1 theta1 + r_b2 theta2) [m], n the unit line
    of action from the driver into the driven gear (in the kernel's frame), u
    the gear centres' translations, theta the rotation deviations (the driven
    gear's counted so that a positive one closes the working flanks), h the
    mesh's handedness (-1 for a driver turning negatively): the approach of
    the working flanks, the ``dte_m`` channel without its gap
    (:func:`cmsim.dynamics.simulate.channels_from_output`).

    Parameters
    ----------
    packed : Packed
        The kernel arrays of a run (line of action, base radii).
    mesh : int, optional
        The mesh's row (default the first).

    Returns
    -------
    numpy.ndarray
        (n,) [m/m, m/rad].

    References
    ----------
    .. [1] *A dynamic model for the study of gear transmissions* (the seed
       paper), section 2: the mesh deflection along the line of action.
    """
    m = packed.meshes[mesh]
    g1x, g1y, g1t, g2x, g2y, g2t = m.dofs
    g = np.zeros(len(packed.params.linear.minv))
    g[[g1x, g1y]] = m.line_of_action
    g[g1t] = m.hand * m.base_radius1_m
    g[[g2x, g2y]] = -m.line_of_action
    g[g2t] = m.hand * m.base_radius2_m
    return g


def _mesh_order(packed: Packed) -> list[int]:
    """The meshes in the order the drive reaches them: each mesh after the one that drives its driver's shaft."""
    shaft_of = packed.layout.shaft_of
    reached = {shaft_of[packed.params.roles.input_dof]}
    order: list[int] = []
    while len(order) < len(packed.meshes):
        for k, m in enumerate(packed.meshes):
            if k not in order and shaft_of[m.dofs[2]] in reached:
                order.append(k)
                reached.add(shaft_of[m.dofs[5]])
                break
        else:  # a mesh the drive does not reach (the train's check refuses it): keep the rest in order
            order.extend(k for k in range(len(packed.meshes)) if k not in order)
    return order


def _downstream(packed: Packed, mesh: int) -> set[str]:
    """The shafts the drive reaches through ``mesh``: its driven gear's shaft and those it drives on."""
    shaft_of = packed.layout.shaft_of
    found = {shaft_of[packed.meshes[mesh].dofs[5]]}
    upstream = shaft_of[packed.meshes[mesh].dofs[2]]
    changed = True
    while changed:
        changed = False
        for m in packed.meshes:
            a, b = shaft_of[m.dofs[2]], shaft_of[m.dofs[5]]
            if a in found and b not in found and b != upstream:
                found.add(b)
                changed = True
    return found


def _linear_guess(packed: Packed, mesh_stiffness, bearing_stiffness: float) -> np.ndarray:
    """Equilibrium with springs for the bearings and the meshes, then the bearing clearance taken up.

    The springs give the directions of the bearing loads; each bearing node is
    then moved along its load by the radial play plus the Hertz deflection of
    the most loaded ball (Stribeck: Q_max = 5 F / Z), the gears with their
    shaft's bearings, and each mesh's driven shaft (with the shafts it drives),
    mesh after mesh from the drive, is turned so that the mesh approach stays
    as the springs had it. ``mesh_stiffness``: one stiffness per mesh [N/m].
    """
    layout = packed.layout
    b_int, b_real = packed.params.bearings.ints, packed.params.bearings.reals
    k = packed.linear.stiffness.copy()
    for b in range(b_int.shape[0]):
        for i in (b_int[b, K.BI_DOF], b_int[b, K.BI_DOF] + 1):
            k[i, i] += bearing_stiffness
    vectors = [mesh_vector(packed, m) for m in range(len(packed.meshes))]
    for g, k_mesh in zip(vectors, np.atleast_1d(mesh_stiffness), strict=True):
        k += k_mesh * np.outer(g, g)
    q = np.linalg.solve(k, packed.params.linear.f_ext)
    shift = {}  # x-dof of each bearing node -> its shift
    shaft_shifts: dict[str, list[np.ndarray]] = {}
    for b in range(b_int.shape[0]):
        ix = int(b_int[b, K.BI_DOF])
        disp = q[ix : ix + 2]
        norm = np.linalg.norm(disp)
        if norm == 0.0:
            shift[ix] = np.zeros(2)
        else:
            force = bearing_stiffness * norm
            q_max = 5.0 * force / b_int[b, K.BI_BALLS]
            travel = b_real[b, K.BR_PLAY] + (q_max / b_real[b, K.BR_HERTZ]) ** (2.0 / 3.0)
            shift[ix] = disp / norm * travel - disp
        shaft_shifts.setdefault(layout.shaft_of[ix], []).append(shift[ix])
    before = [g @ q for g in vectors]
    # the other nodes of a shaft move with the mean of its bearings
    mean = {shaft: sum(values) / len(values) for shaft, values in shaft_shifts.items()}
    names = layout.names
    for ix in range(len(names)):
        if names[ix].endswith("_x") and layout.shaft_of[ix] in mean:
            q[ix : ix + 2] += shift.get(ix, mean[layout.shaft_of[ix]])
    # turn each driven gear's shaft (and what it drives, the load included) so that its mesh approach is
    # what the springs gave, mesh after mesh from the drive
    for m in _mesh_order(packed):
        g = vectors[m]
        turn = (before[m] - g @ q) / g[packed.meshes[m].dofs[5]]
        shafts = _downstream(packed, m)
        for i in range(len(names)):
            if layout.rotation[i] and layout.shaft_of[i] in shafts:
                q[i] += turn
    return q


def _scales(packed: Packed) -> np.ndarray:
    """Typical deviations: 1e-5 rad on rotations, 1e-6 m on translations."""
    return np.where(packed.params.roles.rotation, 1e-5, 1e-6)


def _newton(packed: Packed, q: np.ndarray, tol_n: float, iterations: int = 60, t: float = 0.0) -> np.ndarray:
    """Damped Newton with a backtracking line search on the force residual (tangent by differences)."""
    scale = _scales(packed)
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
    k_mesh = [m.stiffness_guess_n_per_m for m in packed.meshes]
    f_ext = packed.params.linear.f_ext
    tol = tol_n * max(1.0, float(np.abs(f_ext).max()))
    scale = _scales(packed)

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
    n = q.shape[0]
    rotation = packed.params.roles.rotation
    jac = np.zeros((n, n))
    for j in range(n):
        step = 1e-8 if rotation[j] else 1e-9
        e = np.zeros(n)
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
    w2, vec = np.linalg.eigh(_mass_scaled(stiffness, mass))
    return w2, vec / np.sqrt(mass)[:, None]


def _mass_scaled(stiffness: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """M^-1/2 sym(K) M^-1/2 for a diagonal M (friction makes the tangent slightly unsymmetric)."""
    k = 0.5 * (stiffness + stiffness.T)
    return k / np.sqrt(np.outer(mass, mass))


def natural_frequencies_hz(packed: Packed, q: np.ndarray) -> np.ndarray:
    """Undamped natural frequencies [Hz] of the system linearised at q, ascending."""
    w2 = np.linalg.eigvalsh(_mass_scaled(linearized_stiffness(packed, q), packed.linear.mass))
    return np.sqrt(np.clip(w2, 0.0, None)) / (2.0 * np.pi)
