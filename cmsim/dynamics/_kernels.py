"""Compiled kernels of the dynamic model: plain arrays and scalars only.

Everything numba compiles lives here and in the private modules this one
re-exports (so that callers see one namespace, ``K``): ``_layout`` (the
indices below), ``_time_kernels`` (time terms: ball angles, fault terms, the
mesh table at the input angle), ``_contact_kernels`` (the original mesh
model's load sharing) and ``_profile_kernels`` (operating profiles); this
module holds the force laws, the right-hand side, the energy audit and the
integrator. The state is y = (q, dq/dt), the n
deviations from the nominal rigid-body motion and their rates
(:mod:`cmsim.dynamics.dofs`). ``p`` is the named tuple
:class:`~cmsim.dynamics._layout.Params` of parameter groups packed by
:func:`cmsim.dynamics.pack.pack_parameters`, each a named tuple of arrays read
by name (``p.linear.minv``, ``p.mesh.reals``), their columns by the constants
of ``_layout``:

- p.linear: minv (n,): 1 / mass; [K | C] (n x 2n, acting on y) as CSR (kc_*),
  C alone as CSR (c_*, for the dissipated power); f_ext (n,): constant
  external forces.
- p.roles: speed_factor (n,): each dof's nominal speed over the input speed
  (0 on lateral dofs); rotation (n,): True on rotations; input_dof, the dof
  the input coupling acts on; load_dof, the dof the load torque acts on;
  load_sign, the load's generalised force per unit load torque (+1 on a load
  turning negatively, -1 on one turning positively). The
  kinetic energy, the inertial term of the nominal acceleration, the powers
  and the divergence test use these, never the dof numbers.
- p.rows: where the parts of an output row start (R_*) and its width.
- p.bearings.ints (B, 3 + 2 F): x-dof of the node (BI_DOF), number of balls, number of
  faults f <= F (F the most on any bearing), then (kind FK_*, ball) of each
  fault; p.bearings.reals (B, 7 + FAULT_REAL F): Hertz constant, radial play (its
  extra clearance included), cage speed, cage phase, viscous damping, cos and
  sin of the ball spacing 2 pi / Z, then of each fault: the angle of its
  reference at t = 0 and its rate (defect centre, crest of the waviness or
  the ball's spin angle) [rad, rad/s], the half-width of the defect [rad] or
  the order of the waviness, the depth reached or the waviness amplitude [m], and for an edged race
  defect the ball radius and the race radius [m] (0, 0: the half-sine profile), its kinks' offset
  [rad], its impacts' impulse [N s] and duration [s] (0 0 0: none)
  (:func:`fault_terms`; packed by :mod:`cmsim.dynamics.pack` from
  :mod:`cmsim.faults.bearing`); p.bearings.slip (B, Zmax, knots): each ball's slip angle
  at the knots t_k = k * p.drive.reals[OP_SLIP_DT], interpolated linearly.
- p.drive: ints (OP_TORQUE_VARIES, OP_SPEED_VARIES, OP_TABLES) and reals (the
  reference input speed, the constant load torque, the input coupling, the
  slip knots' spacing): the run's operating point.
- p.mesh: a row per mesh on a leading mesh axis (M meshes; 1 for the paper),
  every array padded to the largest of the meshes with each mesh's own counts
  in its ints. ints (M, N_MESH_INT): positions per pitch N, samples per curve, slots, pair curves Q,
  teeth z1, first slot j_min, period of the pairs (pitches after which the
  same teeth meet again; curve = pair mod Q), the mesh model; reals (M, N_MESH_REAL): see the M_*
  indices, among them the orientation of the mesh's frame (cos, sin of its
  line of centres from the kernel's +y, handedness +-1); dofs (M, 6): the x, y,
  theta dofs of the driver and of the driven gear (MD_*); curves (M, tables T,
  2 flanks, Q, samples, fields): the mesh tables' pair curves
  (:mod:`cmsim.stiffness.table`, fields last for locality), interpolated by
  the same Catmull-Rom rule; T > 1 tables at the load torques p.mesh.table_torques
  (T,) [N m] when the torque varies: their stiffness is interpolated linearly
  in the instantaneous torque (the other fields are geometry, the same in all).
- p.mesh.compliance (M, 2, Q, samples, 2 + 2 (2 S - 1)), the original model only
  (I_MODEL = 1; a (2, 1, 1, 1) placeholder otherwise): per pair curve
  the Weber-Banaschek coefficients alpha [m/N], beta [m/N] of its local law
  delta_H = F (alpha - beta ln F), then its global compliance [m/N] with the
  pair d slots away on flank f' (f' = 0, 1; d = -(S-1) .. S-1)
  (:mod:`cmsim.stiffness.compliance_table`).
- p.contact_work: the work array of the original model's contact solve
  (:func:`contact_work_size`; the kernel allocates nothing in the rhs).
- p.profiles: torque [N m], speed [rad/s]: packed operating profiles
  (:mod:`cmsim.dynamics.profiles`). The imposed rotation of gear 1 is the
  integral Phi(t) of the speed; every kinematic angle (cages, races, ball
  spin, slip knots) runs on the kinematic time tau = Phi(t) / omega_ref, so
  that with a constant speed tau = t and nothing changes. The deviations q are
  taken from the nominal motion Phi(t), whose angular acceleration enters as
  the inertial term -J alpha(t) s_i on each rotation i (s_i its speed factor).

Each mesh's table angle is its driver's nominal rotation, hand s_driver Phi(t)
(:func:`_slot_fields`, which also turns the table's normals, contact points and
lever arms into the kernel's frame), and each mesh has its own slot cache
(M, 2, slots, C_SIZE), diagnostics row and contact solve. One force kernel and
one energy kernel per group: :func:`linear_forces` (its energy, with the kinetic
energy, in :func:`mechanical_energy`), :func:`bearing_forces` and
:func:`bearing_energy`, :func:`mesh_forces` and :func:`mesh_energy`; the
shaft-locked forces of p.forces (unbalance, coupling misalignment: a row per
force, :mod:`cmsim.dynamics._force_kernels`) are imposed, their power in the
parametric power.

The hot functions that take the parameter tuple in the steady loop
(:func:`rhs_cached_steady`, :func:`mesh_forces_steady`, :func:`mesh_forces`,
:func:`mesh_terms_steady`) are inlined into their callers: a compiled call
passes the tuple's arrays one by one, which cost the constant-speed kernel
about 40 % of its speed (0.68 against 0.42 s per simulated second, measured).

numba counts a reference to every array a compiled function receives or slices
(an atomic increment and decrement each), and to every array of a tuple passed
on: the hot loops index the full arrays with all their indices (the mesh's, the
flank's, the slot's, the sample's) instead of taking rows, the inlined helpers
take the arrays they read rather than ``p``, and :func:`rhs_cached` and
:func:`mesh_terms`, which allocate nothing, are compiled without reference
counting (``_nrt=False``; an allocation there fails to compile). The counts had
cost the original model's run about two thirds of its time (0.74 against 0.25 s
per simulated second of its kernel, measured).

Force laws: the seed's mesh force k max(delta - g_e, 0) along each pair's normal
(pre-calculated model: k the table's tangent pair stiffness, g_e its elastic gap,
:mod:`cmsim.stiffness.table`), or the load sharing of the original model: the forces
F_j >= 0 of all candidate contacts with
delta_j - g_j - (C F)_j - F_j (alpha_j - beta_j ln F_j) = 0 where F_j > 0 and
<= 0 where F_j = 0 (:func:`solve_contacts`, seed section 3),
Coulomb friction smoothed by tanh(v / v0) (seed eq. 1), squeeze-film damping
12 pi eta b (R' / (2 h))^1.5 v_n with h >= h_min (seed eq. 2); Hertzian balls
K delta^1.5 with radial play (seed section 2; DESIGN section 4), the
deflection reduced by each ball's fault term e_j (:mod:`cmsim.faults.bearing`).
"""

# ruff: noqa: F405  (names from the star imports above)

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import _numba_cache  # numba's cache folder, before any njit; the no-refcount option
from ._contact_kernels import *  # noqa: F403  (re-exported: K.solve_contacts, ...)
from ._force_kernels import shaft_force_power, shaft_forces
from ._layout import *  # noqa: F403  (the layout constants and groups, re-exported: K.Params, K.I_SLOTS, ...)
from ._profile_kernels import *  # noqa: F403  (re-exported: K.profile_values, ...)
from ._time_kernels import *  # noqa: F403  (re-exported: K.time_terms, K.mesh_terms, ...)


@njit(cache=True)
def bearing_forces(q, acc, b_int, b_real, balls_cs, housing):
    """Subtract the Hertzian ball forces from acc; write each housing's force (B, 2)."""
    for b in range(b_int.shape[0]):
        ix = b_int[b, BI_DOF]
        kh = b_real[b, BR_HERTZ]
        play = b_real[b, BR_PLAY]
        x = q[ix]
        y = q[ix + 1]
        fx = 0.0
        fy = 0.0
        for j in range(b_int[b, BI_BALLS]):
            c = balls_cs[b, j, 0]
            sn = balls_cs[b, j, 1]
            pressed = x * c + y * sn - play  # the rings' approach at the ball, past the play
            d = pressed - balls_cs[b, j, B_E]
            f = 0.0
            if pressed > 0.0:  # an edged spall's impact on a ball the rings press into it (0 without)
                f = balls_cs[b, j, B_F]
            if d > 0.0:
                f += kh * d * math.sqrt(d)
            fx += f * c
            fy += f * sn
        acc[ix] -= fx
        acc[ix + 1] -= fy
        housing[b, 0] = fx
        housing[b, 1] = fy


@njit(cache=True)
def contact_normal_force(q, qd, c, m_real, dofs, original=False):
    """Penetration, normal approach rate, elastic force k max(pen, 0) and squeeze-film force of one slot.

    ``c`` is the slot's cache row. pen = approach - gap, the approach from the
    deviations (gear 1 relative to its kinematic position); the elastic force
    is k max(pen - shift, 0), shift = g_e - g the table's elastic gap over
    the gap (:mod:`cmsim.stiffness.table`); the squeeze film
    (seed eq. 2) uses the film thickness -pen, held at the threshold h_min
    in contact. :func:`mesh_forces` writes the same law out in its loop (a
    call there costs a tenth of a run); the energy audit calls this. With
    ``original`` the elastic force is the slot's solved load-sharing force.
    """
    nx, ny, r1, r2 = c[C_NX], c[C_NY], c[C_R1], c[C_R2]
    g1x, g1y, g1t, g2x, g2y, g2t = dofs[MD_X1], dofs[MD_Y1], dofs[MD_T1], dofs[MD_X2], dofs[MD_Y2], dofs[MD_T2]
    pen = (q[g1x] - q[g2x]) * nx + (q[g1y] - q[g2y]) * ny + r1 * q[g1t] - r2 * q[g2t] - c[C_GAP]
    if pen < -m_real[M_HCUT]:
        return pen, 0.0, 0.0, 0.0
    vn = (qd[g1x] - qd[g2x]) * nx + (qd[g1y] - qd[g2y]) * ny + r1 * qd[g1t] - r2 * qd[g2t]
    if original:
        f_el = c[C_FORCE]
    else:
        f_el = c[C_K] * (pen - c[C_SHIFT]) if pen > c[C_SHIFT] else 0.0
    if -pen > m_real[M_HMIN]:  # separated by a film thicker than the threshold
        ratio_h = c[C_REFF] / (-2.0 * pen)
        f_sq = m_real[M_SQUEEZE] * ratio_h * math.sqrt(ratio_h) * vn
    else:
        f_sq = c[C_SQMAX] * vn
    return pen, vn, f_el, f_sq


@njit(cache=True, inline="always")
def _add_pair_forces(q, qd, acc, m_real, dofs, factor, mesh_cache, mesh, diag, with_diag, slots, omega, original):
    """The loop of :func:`mesh_forces` over the valid slots of mesh ``mesh``: normal (elastic + squeeze) and
    friction forces on both gears; the elastic force is the table's k pen, or the solved one (original model).
    m_real, dofs: the meshes' rows (p.mesh.reals, p.mesh.dofs); mesh_cache (M, 2, slots, C_SIZE); diag
    (M, N_MESH_DIAG + slots); every array indexed in full with ``mesh`` (a slice costs numba a reference
    count). ``factor``: the dofs' speed factors (the gears' nominal speeds are factor omega)."""
    mu = m_real[mesh, M_FRICTION]
    v0 = m_real[mesh, M_V0]
    sq = m_real[mesh, M_SQUEEZE]
    hmin = m_real[mesh, M_HMIN]
    hcut = m_real[mesh, M_HCUT]
    g1x, g1y, g1t = dofs[mesh, MD_X1], dofs[mesh, MD_Y1], dofs[mesh, MD_T1]
    g2x, g2y, g2t = dofs[mesh, MD_X2], dofs[mesh, MD_Y2], dofs[mesh, MD_T2]
    dx = q[g1x] - q[g2x]
    dy = q[g1y] - q[g2y]
    dvx = qd[g1x] - qd[g2x]
    dvy = qd[g1y] - qd[g2y]
    w1 = factor[g1t] * omega + qd[g1t]
    w2 = factor[g2t] * omega + qd[g2t]
    for flank in range(2):
        for j in range(slots):
            if mesh_cache[mesh, flank, j, C_VALID] == 0.0:
                continue
            nx = mesh_cache[mesh, flank, j, C_NX]
            ny = mesh_cache[mesh, flank, j, C_NY]
            r1 = mesh_cache[mesh, flank, j, C_R1]
            r2 = mesh_cache[mesh, flank, j, C_R2]
            # the law of contact_normal_force, written out in the hot loop
            pen = dx * nx + dy * ny + r1 * q[g1t] - r2 * q[g2t] - mesh_cache[mesh, flank, j, C_GAP]
            if pen < -hcut:
                continue
            vn = dvx * nx + dvy * ny + r1 * qd[g1t] - r2 * qd[g2t]
            if original:
                f_el = mesh_cache[mesh, flank, j, C_FORCE]
            else:
                shift = mesh_cache[mesh, flank, j, C_SHIFT]
                f_el = mesh_cache[mesh, flank, j, C_K] * (pen - shift) if pen > shift else 0.0
            if -pen > hmin:  # separated by a film thicker than the threshold
                ratio_h = mesh_cache[mesh, flank, j, C_REFF] / (-2.0 * pen)
                f_sq = sq * ratio_h * math.sqrt(ratio_h) * vn
            else:
                f_sq = mesh_cache[mesh, flank, j, C_SQMAX] * vn
            normal = f_el + f_sq
            # friction (seed eq. 1) on gear 1: -mu F tanh(v_s / v0) t, t = n turned +90 deg
            p1x = mesh_cache[mesh, flank, j, C_P1X]
            p1y = mesh_cache[mesh, flank, j, C_P1Y]
            p2x = mesh_cache[mesh, flank, j, C_P2X]
            p2y = mesh_cache[mesh, flank, j, C_P2Y]
            tx = -ny
            ty = nx
            if mu > 0.0 and f_el > 0.0:
                vs = (qd[g1x] - w1 * p1y - qd[g2x] + w2 * p2y) * tx + (qd[g1y] + w1 * p1x - qd[g2y] - w2 * p2x) * ty
                ff = -mu * f_el * math.tanh(vs / v0)
            else:
                vs = 0.0
                ff = 0.0
            ffx = ff * tx
            ffy = ff * ty
            acc[g1x] += -normal * nx + ffx
            acc[g1y] += -normal * ny + ffy
            acc[g1t] += -normal * r1 + (p1x * ffy - p1y * ffx)
            acc[g2x] += normal * nx - ffx
            acc[g2y] += normal * ny - ffy
            acc[g2t] += normal * r2 - (p2x * ffy - p2y * ffx)
            if not with_diag:
                continue
            if flank == 0:
                diag[mesh, 0] += f_el
                diag[mesh, N_MESH_DIAG + int(mesh_cache[mesh, flank, j, C_TOOTH]) % slots] += f_el
            else:
                diag[mesh, 1] += f_el
            diag[mesh, 2] += f_sq
            diag[mesh, 3] += p1x * ffy - p1y * ffx
            diag[mesh, 4] += -(p2x * ffy - p2y * ffx)
            diag[mesh, 5] += f_sq * vn - ff * vs


@njit(cache=True, inline="always")
def mesh_forces(q, qd, acc, m_int, m_real, dofs, factor, work, mesh_cache, diag, with_diag):
    """Add every mesh's forces to acc; diag (M, N_MESH_DIAG + slots) gets each mesh's diagnostics.

    The force kernel of the mesh group: per mesh the original model's contact solve (on the
    work array ``work``, p.contact_work) and the pair forces of its slots. m_int, m_real, dofs:
    p.mesh.ints, reals, dofs; factor: p.roles.speed_factor. The arrays, not the parameter tuple:
    numba counts a reference to every array of a tuple passed on, at each call.
    """
    if with_diag:
        diag[:] = 0.0
    for m in range(m_int.shape[0]):
        original = m_int[m, I_MODEL] == MODEL_ORIGINAL
        if original:
            mesh_contact_forces(q, m_int, m_real, dofs, mesh_cache, m, work)
        omega = mesh_cache[m, 0, 0, C_OMEGA]
        _add_pair_forces(
            q, qd, acc, m_real, dofs, factor, mesh_cache, m, diag, with_diag, m_int[m, I_SLOTS], omega, original
        )


@njit(cache=True, inline="always")
def mesh_forces_steady(q, qd, acc, m_int, m_real, dofs, factor, omega, mesh_cache, diag, with_diag):
    """:func:`mesh_forces` of the pre-calculated model at constant speed omega [rad/s] (the twin of
    :func:`mesh_terms_steady`)."""
    if with_diag:
        diag[:] = 0.0
    for m in range(m_int.shape[0]):
        _add_pair_forces(
            q, qd, acc, m_real, dofs, factor, mesh_cache, m, diag, with_diag, m_int[m, I_SLOTS], omega, False
        )


@njit(cache=True)
def potential_energy(q, p, balls_cs, mesh_cache):
    """Elastic energy of the balls and of the teeth at q [J]: :func:`bearing_energy` + :func:`mesh_energy`."""
    return bearing_energy(q, p, balls_cs) + mesh_energy(q, p, mesh_cache)


@njit(cache=True)
def bearing_energy(q, p, balls_cs):
    """Elastic energy of the balls, (2/5) K delta^2.5 (fault terms included) [J]."""
    b_int, b_real = p.bearings.ints, p.bearings.reals
    energy = 0.0
    for b in range(b_int.shape[0]):
        ix = b_int[b, BI_DOF]
        for j in range(b_int[b, BI_BALLS]):
            d = q[ix] * balls_cs[b, j, 0] + q[ix + 1] * balls_cs[b, j, 1] - b_real[b, BR_PLAY] - balls_cs[b, j, B_E]
            if d > 0.0:
                energy += 0.4 * b_real[b, BR_HERTZ] * d * d * math.sqrt(d)
    return energy


@njit(cache=True)
def mesh_energy(q, p, mesh_cache):
    """Elastic energy of the teeth at q [J], from the slot fields in mesh_cache: the energy kernel of the meshes.

    k (pen - shift)^2 / 2 per slot where positive, pen - shift = approach - g_e (pre-calculated
    model: k the tangent pair stiffness, g_e the elastic gap), or :func:`contact_energy` (original model).
    """
    energy = 0.0
    for m in range(p.mesh.ints.shape[0]):
        m_int = p.mesh.ints[m]
        dofs = p.mesh.dofs[m]
        cache = mesh_cache[m]
        if m_int[I_MODEL] == MODEL_ORIGINAL:
            energy += contact_energy(q, p.mesh.ints, p.mesh.reals, p.mesh.dofs, mesh_cache, m, p.contact_work)
            continue
        g1x, g1y, g1t, g2x, g2y, g2t = dofs[MD_X1], dofs[MD_Y1], dofs[MD_T1], dofs[MD_X2], dofs[MD_Y2], dofs[MD_T2]
        dx = q[g1x] - q[g2x]
        dy = q[g1y] - q[g2y]
        for flank in range(2):
            for j in range(m_int[I_SLOTS]):
                c = cache[flank, j]
                if c[C_VALID] == 0.0:
                    continue
                pen = dx * c[C_NX] + dy * c[C_NY] + c[C_R1] * q[g1t] - c[C_R2] * q[g2t] - c[C_GAP] - c[C_SHIFT]
                if pen > 0.0:
                    energy += 0.5 * c[C_K] * pen * pen
    return energy


@njit(cache=True)
def rigid_normal_power(q, qd, p, mesh_cache):
    """Power of the normal mesh forces on the nominal rotations, -N omega (s1 r1 - s2 r2) [W].

    s1, s2 the gears' speed factors (1 and -z1/z2 for the paper: -N omega (r1 + r2 z1/z2)).
    Zero on involute contacts (r1 = rb1, r2 = -rb2); the work that the nominal
    motion exchanges with contacts on the tip roundings.
    """
    factor = p.roles.speed_factor
    omega = mesh_cache[0, 0, 0, C_OMEGA]
    power = 0.0
    for m in range(p.mesh.ints.shape[0]):
        m_int, m_real, dofs = p.mesh.ints[m], p.mesh.reals[m], p.mesh.dofs[m]
        cache = mesh_cache[m]
        f1 = factor[dofs[MD_T1]]
        f2 = factor[dofs[MD_T2]]
        original = m_int[I_MODEL] == MODEL_ORIGINAL
        if original:
            mesh_contact_forces(q, p.mesh.ints, p.mesh.reals, p.mesh.dofs, mesh_cache, m, p.contact_work)
        for flank in range(2):
            for j in range(m_int[I_SLOTS]):
                c = cache[flank, j]
                if c[C_VALID] == 0.0:
                    continue
                _, _, f_el, f_sq = contact_normal_force(q, qd, c, m_real, dofs, original)
                power -= (f_el + f_sq) * omega * (f1 * c[C_R1] - f2 * c[C_R2])
    return power


@njit(cache=True)
def mechanical_energy(y, p, balls_cs, mesh_cache):
    """Kinetic energy of the total motion plus every elastic energy [J]."""
    lin = p.linear
    minv, lin_data, lin_index, lin_pointer = lin.minv, lin.kc_data, lin.kc_index, lin.kc_pointer
    factor = p.roles.speed_factor
    n = minv.shape[0]
    omega = mesh_cache[0, 0, 0, C_OMEGA]
    energy = potential_energy(y[:n], p, balls_cs, mesh_cache)
    for i in range(n):
        # the nominal speed of the dof (0 on lateral dofs) plus its deviation
        speed = factor[i] * omega + y[n + i]
        energy += 0.5 * speed * speed / minv[i]
        s = 0.0
        for k in range(lin_pointer[i], lin_pointer[i + 1]):
            if lin_index[k] < n:
                s += lin_data[k] * y[lin_index[k]]
        energy += 0.5 * y[i] * s
    return energy


@njit(cache=True, inline="always")
def _warm_start(mesh_cache, work_mesh):
    """Copy the original model's solved forces and their pitch count (the next solve's warm start)."""
    work_mesh[:, :, :, C_FORCE] = mesh_cache[:, :, :, C_FORCE]
    work_mesh[:, 0, 0, C_PITCH] = mesh_cache[:, 0, 0, C_PITCH]


@njit(cache=True)
def parametric_power(t, y, p, balls_cs, mesh_cache, work_balls, work_mesh):
    """Power the imposed kinematics (cage rotation, mesh-table phase, table torque) put into the model [W].

    dE/dt = P_in - P_out - P_dissipated + P_parametric holds for the total
    mechanical energy E wherever the imposed motion is smooth, with
    P_parametric the explicit time derivative of the elastic energy U at fixed
    q plus :func:`rigid_normal_power`. The derivative is taken term by term,
    each by a central difference in its own variable, so that none straddles
    a switch:

    - the balls: dU_b/dt through the ball angles, slip and fault terms
      (continuous in t; the difference is taken in t, +- 1e-7 / omega_ref);
    - the mesh, angle part: dU_m/dtheta at the table weight of T(t) times the
      imposed speed omega(t), the difference taken in the rotation theta of
      gear 1 (+- 1e-7 rad) of the Catmull-Rom fields (C1 in theta);
    - the mesh, torque part (pre-calculated model with several tables):
      dU_m/dw at fixed theta times dw/dT dT/dt, w the weight between the two
      tables around T(t) (every field the blend of the tables produces, not
      only the stiffness), dT/dt the profile's rate (0 at a step, and 0
      outside the tables' range where the weight is held).

    The power of the shaft-locked forces (unbalance, coupling misalignment:
    :func:`cmsim.dynamics._force_kernels.shaft_force_power`), imposed
    functions of time like the kinematics, is counted here too.

    A jump of T (a step without rise time) changes U at fixed q by a finite
    amount: that discrete work is :func:`torque_jump_work`, not a power. With
    a varying speed the kinetic energy is that of the total motion, so the
    nominal acceleration's power is part of P_in, P_out and the elastic terms.
    """
    q = y[: p.linear.minv.shape[0]]
    tables = p.drive.ints[OP_TABLES]
    theta, omega, _, load = operating_point(t, p)
    # the balls: their angles and fault terms at t +- eps
    eps = 1e-7 / max(p.drive.reals[OP_OMEGA], 1e-9)
    faulty = False
    for b in range(p.bearings.ints.shape[0]):
        if p.bearings.ints[b, BI_FAULTS] > 0:
            faulty = True
    ball_terms(kinematic_time(t + eps, p), p, work_balls)
    if faulty:
        fault_terms(kinematic_time(t + eps, p), p, work_balls)
    up = bearing_energy(q, p, work_balls)
    ball_terms(kinematic_time(t - eps, p), p, work_balls)
    if faulty:
        fault_terms(kinematic_time(t - eps, p), p, work_balls)
    power = (up - bearing_energy(q, p, work_balls)) / (2.0 * eps)
    # the mesh, angle part: dU/dtheta omega at the table weight of the tables' torque at t
    load = nominal_load(p, theta, omega, load)
    ta, tw = table_weight(tables, p.mesh.table_torques, load)
    dtheta = 1e-7
    _warm_start(mesh_cache, work_mesh)
    mesh_fields(p, work_mesh, theta + dtheta, ta, tw)
    up = mesh_energy(q, p, work_mesh)
    _warm_start(mesh_cache, work_mesh)
    mesh_fields(p, work_mesh, theta - dtheta, ta, tw)
    power += (up - mesh_energy(q, p, work_mesh)) / (2.0 * dtheta) * omega
    # the mesh, torque part: dU/dw dw/dT dT/dt between the tables around T(t)
    # (tables only with the pre-calculated model: the original model's energy does not depend on them)
    if tables > 1 and p.mesh.ints[0, I_MODEL] == MODEL_PRECALCULATED:
        grid = p.mesh.table_torques
        rate = profile_rate(p.profiles.torque, t) if p.drive.ints[OP_TORQUE_VARIES] != 0 else 0.0
        if p.drive.ints[OP_LOAD_DYNAMIC] != 0:  # the law's torque moves with the nominal motion too
            dt = 1e-7
            th1, w1, _, b1 = operating_point(t + dt, p)
            th0, w0, _, b0 = operating_point(t - dt, p)
            rate = (nominal_load(p, th1, w1, b1) - nominal_load(p, th0, w0, b0)) / (2.0 * dt)
        if rate != 0.0 and grid[0] <= load <= grid[tables - 1]:
            dw = 1e-6
            mesh_fields(p, work_mesh, theta, ta, tw + dw)
            up = mesh_energy(q, p, work_mesh)
            mesh_fields(p, work_mesh, theta, ta, tw - dw)
            du_dw = (up - mesh_energy(q, p, work_mesh)) / (2.0 * dw)
            power += du_dw * rate / (grid[ta + 1] - grid[ta])
    qd = y[q.shape[0] :]
    shafts = shaft_force_power(qd, p.roles.speed_factor, p.forces.ints, p.forces.reals, mesh_cache)
    return power + rigid_normal_power(q, qd, p, mesh_cache) + shafts + impact_power(q, qd, p, balls_cs)


@njit(cache=True)
def impact_power(q, qd, p, balls_cs):
    """Power of the edged spalls' impacts on the shaft nodes [W]: -sum_j F_j (u_j . n_j), n_j the ball's
    direction, F_j its impact force (balls_cs[..., B_F], on the balls the rings press: :func:`bearing_forces`;
    an imposed force, like the kinematics')."""
    b_int, b_real = p.bearings.ints, p.bearings.reals
    power = 0.0
    for b in range(b_int.shape[0]):
        if b_int[b, BI_FAULTS] == 0:
            continue
        ix = b_int[b, BI_DOF]
        for j in range(b_int[b, BI_BALLS]):
            f = balls_cs[b, j, B_F]
            c, sn = balls_cs[b, j, 0], balls_cs[b, j, 1]
            if f != 0.0 and q[ix] * c + q[ix + 1] * sn - b_real[b, BR_PLAY] > 0.0:
                power -= f * (qd[ix] * c + qd[ix + 1] * sn)
    return power


@njit(cache=True)
def torque_jump_work(t, y, p, work_mesh, before, after):
    """Work [J] the imposed jump of the load torque from ``before`` to ``after`` [N m] at time t does.

    With the pre-calculated model the tables are blended at the load torque,
    so a jump of the torque changes every blended field (the stiffness, and
    whatever else differs between the tables) at fixed q: the elastic energy
    jumps by Delta U = U(q, theta(t), after) - U(q, theta(t), before), work
    the imposed change of the operating point does on the model at that
    instant (the limit of the parametric power int dU/dT dT/dt dt as the rise
    time goes to 0). Zero for the original model, whose energy does not
    depend on the table torque, and for one table.
    """
    tables = p.drive.ints[OP_TABLES]
    if tables == 1 or p.mesh.ints[0, I_MODEL] == MODEL_ORIGINAL:
        return 0.0
    q = y[: p.linear.minv.shape[0]]
    theta, omega, _, _ = operating_point(t, p)
    # the tables' torque is linear in T(t): the law's factor at the nominal motion times the jump's ends
    factor = nominal_load(p, theta, omega, 1.0)
    before *= factor
    after *= factor
    ta, tw = table_weight(tables, p.mesh.table_torques, after)
    mesh_fields(p, work_mesh, theta, ta, tw)
    high = mesh_energy(q, p, work_mesh)
    ta, tw = table_weight(tables, p.mesh.table_torques, before)
    mesh_fields(p, work_mesh, theta, ta, tw)
    return high - mesh_energy(q, p, work_mesh)


@njit(cache=True, inline="always")
def linear_forces(y, dydt, p):
    """The force kernel of the linear group: dq/dt = qd, and acc = f_ext - [K | C] y into dydt[n:]."""
    lin = p.linear
    lin_data, lin_index, lin_pointer, f_ext = lin.kc_data, lin.kc_index, lin.kc_pointer, lin.f_ext
    n = f_ext.shape[0]
    for i in range(n):
        s = f_ext[i]
        for k in range(lin_pointer[i], lin_pointer[i + 1]):
            s -= lin_data[k] * y[lin_index[k]]
        dydt[n + i] = s
        dydt[i] = y[n + i]


@njit(cache=True, inline="always")
def applied_load_torque(qd, d_int, d_real, speed_factor, load_dof, load_sign, mesh_cache):
    """The load torque [N m] at the state: the tables' (C_TORQUE) without a law or ripple, else the law at
    the load's actual speed (its nominal |s_L| omega plus its deviation along its sense of rotation) and
    ripple at its nominal angle."""
    if d_int[OP_LOAD_DYNAMIC] == 0:
        return mesh_cache[0, 0, 0, C_TORQUE]
    factor = abs(speed_factor[load_dof])
    speed = factor * mesh_cache[0, 0, 0, C_OMEGA] - load_sign * qd[load_dof]
    return load_torque_of(d_int, d_real, mesh_cache[0, 0, 0, C_TBASE], speed, factor * mesh_cache[0, 0, 0, C_PHI])


@njit(cache=True, inline="always")
def motor_torque(d_int, d_real, supply, speed):
    """The motor's torque [N m] at rotor speed ``speed`` [rad/s] and supply ``supply``: the Kloss curve
    2 T_b w w_b / (w^2 + w_b^2) of the slip speed w = omega_s - omega (induction motor, supply omega_s
    [rad/s]) or k (V - k omega) / R (DC motor, supply V [V]) (:mod:`cmsim.dynamics.drive`)."""
    a = d_real[OP_MOTOR_A]
    b = d_real[OP_MOTOR_B]
    if d_int[OP_DRIVE] == DRIVE_INDUCTION:
        w = supply - speed
        return 2.0 * a * w * b / (w * w + b * b)
    return a * (supply - a * speed) / b


@njit(cache=True, **_numba_cache.WITHOUT_REFCOUNT)
def rhs_cached(y, dydt, p, balls_cs, mesh_cache, housing, mdiag, with_diag=False):
    """dy/dt (in place) with the time terms already evaluated.

    Compiled without numba's reference counting (``_nrt=False``): it allocates nothing, and a
    compiled function otherwise counts a reference to every array of the parameter tuple at each
    call (a third of the original model's time, measured); an allocation here fails to compile.
    """
    minv, f_ext = p.linear.minv, p.linear.f_ext
    n = minv.shape[0]
    q = y[:n]
    qd = y[n:]
    acc = dydt[n:]
    linear_forces(y, dydt, p)
    d_int = p.drive.ints
    roles = p.roles
    if d_int[OP_TORQUE_VARIES] != 0 or d_int[OP_LOAD_DYNAMIC] != 0:  # the load torque instead of the constant one
        load = roles.load_dof
        torque = applied_load_torque(qd, d_int, p.drive.reals, roles.speed_factor, load, roles.load_sign, mesh_cache)
        acc[load] += roles.load_sign * torque - f_ext[load]
    if roles.motor_dof >= 0:  # the motor's torque on its rotor (speed factor 1)
        md = roles.motor_dof
        speed = mesh_cache[0, 0, 0, C_OMEGA] + qd[md]
        acc[md] += motor_torque(d_int, p.drive.reals, mesh_cache[0, 0, 0, C_SUPPLY], speed)
    bearing_forces(q, acc, p.bearings.ints, p.bearings.reals, balls_cs, housing)
    mesh = p.mesh
    m_int, m_real, dofs, factor = mesh.ints, mesh.reals, mesh.dofs, p.roles.speed_factor
    mesh_forces(q, qd, acc, m_int, m_real, dofs, factor, p.contact_work, mesh_cache, mdiag, with_diag)
    shaft_forces(q, qd, acc, p.forces.ints, p.forces.reals, mesh_cache)
    for i in range(n):
        acc[i] *= minv[i]
    if d_int[OP_SPEED_VARIES] != 0:  # inertia of the nominal motion's acceleration: -J alpha(t) s_i on each rotation
        accel = mesh_cache[0, 0, 0, C_ACCEL]
        rotation = p.roles.rotation
        factor = p.roles.speed_factor
        for i in range(n):
            if rotation[i]:
                acc[i] -= factor[i] * accel


@njit(cache=True, inline="always")
def rhs_cached_steady(y, dydt, p, balls_cs, mesh_cache, housing, mdiag, with_diag=False):
    """:func:`rhs_cached` at constant torque and speed without a load law, a motor or shaft-locked forces (the
    twin of :func:`mesh_terms_steady`)."""
    minv = p.linear.minv
    n = minv.shape[0]
    q = y[:n]
    qd = y[n:]
    acc = dydt[n:]
    linear_forces(y, dydt, p)
    bearing_forces(q, acc, p.bearings.ints, p.bearings.reals, balls_cs, housing)
    mesh = p.mesh
    m_int, m_real, dofs, factor = mesh.ints, mesh.reals, mesh.dofs, p.roles.speed_factor
    omega = p.drive.reals[OP_OMEGA]
    mesh_forces_steady(q, qd, acc, m_int, m_real, dofs, factor, omega, mesh_cache, mdiag, with_diag)
    for i in range(n):
        acc[i] *= minv[i]


@njit(cache=True)
def new_caches(p, count):
    """Work arrays of ``count`` time-term caches: balls (count, B, Zmax, N_BALL_CACHE) and meshes
    (count, M, 2, slots, C_SIZE + 2 slots), slots the most of any mesh."""
    bearings, zmax = p.bearings.slip.shape[0], p.bearings.slip.shape[1]
    slots = max_slots(p)
    meshes = p.mesh.ints.shape[0]
    return (
        np.zeros((count, bearings, zmax, N_BALL_CACHE)),
        np.zeros((count, meshes, 2, slots, C_ROW + 2 * slots)),
    )


@njit(cache=True)
def max_slots(p):
    """The most pair slots of any mesh."""
    slots = 0
    for m in range(p.mesh.ints.shape[0]):
        slots = max(slots, p.mesh.ints[m, I_SLOTS])
    return slots


@njit(cache=True)
def new_diagnostics(p):
    """Work arrays of the housing forces (B, 2) and of the mesh diagnostics (M, N_MESH_DIAG + slots)."""
    return np.zeros((p.bearings.ints.shape[0], 2)), np.zeros((p.mesh.ints.shape[0], N_MESH_DIAG + max_slots(p)))


@njit(cache=True)
def rhs(t, y, dydt, p):
    """dy/dt of the model at (t, y), in place (the reference integrator's entry)."""
    balls_cs, mesh_cache = new_caches(p, 1)
    time_terms(t, p, balls_cs[0], mesh_cache[0])
    housing, mdiag = new_diagnostics(p)
    rhs_cached(y, dydt, p, balls_cs[0], mesh_cache[0], housing, mdiag)


@njit(cache=True)
def diagnostics(y, p, balls_cs, mesh_cache, out, work, housing, mdiag):
    """Fill one output row: q, dq/dt, housing forces, mesh totals, powers, per-pair forces."""
    rhs_cached(y, work, p, balls_cs, mesh_cache, housing, mdiag, True)
    write_row(y, p, out, housing, mdiag, mesh_cache)


@njit(cache=True)
def write_row(y, p, out, housing, mdiag, mesh_cache):
    """The output row of state y from the housing forces and mesh diagnostics of its rhs."""
    cd, ci, cp = p.linear.c_data, p.linear.c_index, p.linear.c_pointer
    b_int, b_real, m_int, d_real = p.bearings.ints, p.bearings.reals, p.mesh.ints, p.drive.reals
    rows = p.rows
    n = cp.shape[0] - 1
    for i in range(2 * n):
        out[i] = y[i]
    q = y[:n]
    qd = y[n:]
    d_bearing = rows[R_BEARING]
    for b in range(b_int.shape[0]):
        ix = b_int[b, BI_DOF]
        c = b_real[b, BR_DAMPING]
        out[d_bearing + 2 * b] = housing[b, 0] + c * qd[ix]
        out[d_bearing + 2 * b + 1] = housing[b, 1] + c * qd[ix + 1]
    # each mesh's totals, then after the powers each mesh's pair forces, mesh after mesh
    pairs = rows[R_PAIRS]
    diss = 0.0
    for m in range(m_int.shape[0]):
        for i in range(N_MESH_OUT):
            out[rows[R_MESH] + N_MESH_OUT * m + i] = mdiag[m, i]
        for j in range(m_int[m, I_SLOTS]):
            out[pairs + j] = mdiag[m, N_MESH_DIAG + j]
        pairs += m_int[m, I_SLOTS]
        diss += mdiag[m, 5]
    omega = mesh_cache[0, 0, 0, C_OMEGA]
    factor = p.roles.speed_factor
    d_power = rows[R_POWER]
    roles = p.roles
    if roles.motor_dof >= 0:  # input: the motor's torque times its rotor's speed
        speed = omega + qd[roles.motor_dof]
        out[d_power] = motor_torque(p.drive.ints, d_real, mesh_cache[0, 0, 0, C_SUPPLY], speed) * speed
    else:  # input: the torque the imposed rotation sends through the coupling, times its speed
        i_in = roles.input_dof
        out[d_power] = -(d_real[OP_KIN] * q[i_in] + d_real[OP_CIN] * qd[i_in]) * (factor[i_in] * omega)
    # output: the load torque T absorbs -T times the load's speed (nominal s omega plus its deviation)
    i_load = roles.load_dof
    torque = applied_load_torque(qd, p.drive.ints, d_real, factor, i_load, roles.load_sign, mesh_cache)
    out[d_power + 1] = -roles.load_sign * torque * (factor[i_load] * omega + qd[i_load])
    for i in range(n):
        s = 0.0
        for k in range(cp[i], cp[i + 1]):
            s += cd[k] * qd[ci[k]]
        diss += qd[i] * s
    out[d_power + 2] = diss
    out[d_power + 3] = 0.0
    out[rows[R_ENERGY]] = 0.0
    out[rows[R_JUMP]] = 0.0


@njit(cache=True)
def drive_knot(y, k1, t, p, mesh_cache):
    """With a motor, the nominal motion's next knot from the state at the sample time t [s].

    The nominal motion of a motor-driven run is the speed table p.profiles.speed with a knot per
    sample, written as the run goes: at each sample t_k the rigid-body motion of the state (the
    rotations' deviations projected on the speed factors s, weighted by their inertias m: speed
    omega_k + sum s m qd / J, angle sum s m q / J, J = sum s^2 m) and its acceleration (from the
    forces of k1, the stage's dy/dt) give omega_k+1 = its speed + its acceleration dt, plus a
    twentieth of its angle per sample (the nominal motion catches up with the rigid-body part of
    the deviations, which decays by that fraction per sample); omega_k+2
    is extrapolated (the stage at t_k+1 sees the interval's acceleration). The equations of the
    deviations hold in any nominal motion (its acceleration is their inertial term): only the mesh
    tables' angle and the kinematic angles follow it. The acceleration of the interval replaces the
    one k1 was computed with, in k1 and in the stage's cache row. Nothing is written past the
    table's end.
    """
    prof = p.profiles.speed
    knots = int(prof[1])
    dt = p.drive.reals[OP_KNOT_DT]
    k = int(t / dt + 0.5)
    if k + 2 >= knots:
        return
    minv, factor, rotation = p.linear.minv, p.roles.speed_factor, p.roles.rotation
    j_rigid = p.drive.reals[OP_RIGID_J]
    n = minv.shape[0]
    vv = PR_FIRST + knots
    cv = PR_FIRST + 2 * knots
    alpha_old = mesh_cache[0, 0, 0, C_ACCEL]
    angle = 0.0
    momentum = 0.0
    force = 0.0
    for i in range(n):
        if rotation[i]:
            m = factor[i] / minv[i]
            angle += m * y[i]
            momentum += m * y[n + i]
            force += m * (k1[n + i] + factor[i] * alpha_old)
    w_next = prof[vv + k] + (momentum + force * dt + angle / (20.0 * dt)) / j_rigid
    prof[vv + k + 1] = w_next
    prof[vv + k + 2] = 2.0 * w_next - prof[vv + k]
    prof[cv + k + 1] = prof[cv + k] + 0.5 * dt * (prof[vv + k] + w_next)
    prof[cv + k + 2] = prof[cv + k + 1] + 0.5 * dt * (w_next + prof[vv + k + 2])
    alpha = (w_next - prof[vv + k]) / dt
    for m in range(mesh_cache.shape[0]):
        mesh_cache[m, 0, 0, C_ACCEL] = alpha
    for i in range(n):
        if rotation[i]:
            k1[n + i] -= factor[i] * (alpha - alpha_old)


@njit(cache=True, inline="always")
def _at_sample(y, k1, t, p, b_now, m_now, row, housing, mdiag, record, driven, audit_balls, audit_mesh, pending):
    """What a sample time t [s] does after its first stage k1: with a motor the nominal motion's next knot
    (:func:`drive_knot`), and when recording the sample's output ``row`` (with the energy audit its
    parametric power, mechanical energy and the jumps' work ``pending`` since the last sample). Returns the
    work still pending."""
    if driven:
        drive_knot(y, k1, t, p, m_now)
    if record == 0:
        return pending
    write_row(y, p, row, housing, mdiag, m_now)
    if record == 2:
        row[p.rows[R_POWER] + 3] = parametric_power(t, y, p, b_now, m_now, audit_balls, audit_mesh)
        row[p.rows[R_ENERGY]] = mechanical_energy(y, p, b_now, m_now)
        row[p.rows[R_JUMP]] = pending
        return 0.0
    return pending


@njit(cache=True)
def _diverged(y, rotation, limit_m, limit_rad):
    n = rotation.shape[0]
    for i in range(n):
        v = y[i]
        if not math.isfinite(v) or not math.isfinite(y[n + i]):
            return True
        lim = limit_rad if rotation[i] else limit_m
        if abs(v) > lim:
            return True
    return False


@njit(cache=True)
def integrate(y, t0, sample_dt, n_samples, substeps, p, out, record, limit_m, limit_rad):
    """Classical RK4 with ``substeps`` equal steps per sample interval (see :func:`_integrate`).

    A run at constant torque and speed with the pre-calculated model (without a load law, a motor or
    shaft-locked forces) goes through the steady twins :func:`mesh_terms_steady` and
    :func:`rhs_cached_steady`, every other run through the general functions.
    """
    d_int = p.drive.ints
    steady = d_int[OP_SPEED_VARIES] == 0 and d_int[OP_TORQUE_VARIES] == 0 and d_int[OP_TABLES] == 1
    # (a load law, a motor or shaft-locked forces: the general functions; inlined into the loop, the steady
    # twins would count references to the arrays those read at every stage)
    steady = steady and d_int[OP_LOAD_DYNAMIC] == 0 and p.roles.motor_dof < 0 and p.forces.ints.shape[0] == 0
    for m in range(p.mesh.ints.shape[0]):
        if p.mesh.ints[m, I_MODEL] != MODEL_PRECALCULATED:
            steady = False
    return _integrate(y, t0, sample_dt, n_samples, substeps, p, out, record, limit_m, limit_rad, steady)


@njit(cache=True)
def _exact_terms(t, p, balls_cs, mesh_cache, faulty, left, left_load):
    """Ball angles, fault terms and mesh terms at t, each from its own formula (no rotation of a
    previous stage); with ``left`` the load torque is ``left_load`` (the value before a jump at t)."""
    tau = kinematic_time(t, p)
    ball_terms(tau, p, balls_cs)
    if faulty:
        fault_terms(tau, p, balls_cs)
    if left:
        mesh_terms_at(t, p, mesh_cache, left_load)
    else:
        mesh_terms(t, p, mesh_cache)


@njit(cache=True)
def _rk4_piece(
    y,
    k1,
    t,
    h,
    p,
    b_now,
    m_now,
    b_mid,
    m_mid,
    b_end,
    m_end,
    k2,
    k3,
    k4,
    tmp,
    housing,
    mdiag,
    first_done,
    faulty,
    left,
    left_load,
):
    """One RK4 step of length h from t with the general right-hand side (:func:`rhs_cached`).

    The stage terms at t + h/2 and t + h are evaluated exactly; with ``left`` the stage at t + h
    takes the load torque ``left_load``. k1 is computed here unless ``first_done``.
    """
    n = y.shape[0]
    _exact_terms(t + 0.5 * h, p, b_mid, m_mid, faulty, False, 0.0)
    _exact_terms(t + h, p, b_end, m_end, faulty, left, left_load)
    if not first_done:
        rhs_cached(y, k1, p, b_now, m_now, housing, mdiag, False)
    for i in range(n):
        tmp[i] = y[i] + 0.5 * h * k1[i]
    rhs_cached(tmp, k2, p, b_mid, m_mid, housing, mdiag, False)
    for i in range(n):
        tmp[i] = y[i] + 0.5 * h * k2[i]
    rhs_cached(tmp, k3, p, b_mid, m_mid, housing, mdiag, False)
    for i in range(n):
        tmp[i] = y[i] + h * k3[i]
    rhs_cached(tmp, k4, p, b_end, m_end, housing, mdiag, False)
    for i in range(n):
        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True)
def _integrate(y, t0, sample_dt, n_samples, substeps, p, out, record, limit_m, limit_rad, fast):
    """Classical RK4 with ``substeps`` equal steps per sample interval.

    ``terms(t, p, mesh_cache)`` evaluates the mesh time terms and
    ``rhs_stage`` the right-hand side with them (:func:`rhs_cached`).

    Advances y in place from t0 over n_samples - 1 intervals (n_samples
    outputs including t0). The time terms are evaluated once per distinct
    stage time (t, t + h/2, t + h) and shared by the stages. With ``record``
    the diagnostics of each sample are written to out[k]. Returns (-1, t) on
    success or (k, t) with the sample at which the solution diverged.

    A step of the load torque without rise time (:func:`torque_jump`) is
    never straddled: the step that holds the switch time t_j is split into
    an RK4 step to t_j, whose last stage takes the torque before the jump,
    and one from t_j with the torque after it, so that each sees a smooth
    right-hand side. With the energy audit (``record`` 2) the work of the
    jump at fixed q (:func:`torque_jump_work`, at the state at t_j) goes to
    column rows[R_JUMP] of the first sample after it (the jump of an interval
    that ends a call is in its last row, the one the next call starts from).
    """
    n = y.shape[0]
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    tmp = np.empty(n)
    work = np.empty(n)
    housing, mdiag = new_diagnostics(p)
    balls_cs, mesh_cache = new_caches(p, 3)
    audit_balls, audit_mesh = new_caches(p, 1)
    h = sample_dt / substeps
    rot_full = np.zeros_like(balls_cs[0])
    rot_half = np.zeros_like(balls_cs[0])
    faulty = False
    for b in range(p.bearings.ints.shape[0]):
        if p.bearings.ints[b, BI_FAULTS] > 0:
            faulty = True
    steady = p.drive.ints[OP_SPEED_VARIES] == 0
    driven = p.roles.motor_dof >= 0
    interval_end = -1.0
    now, mid, end = 0, 1, 2
    t_jump, t_before, t_after = torque_jump(p)
    pending = 0.0  # the work of a jump since the last sample written
    time_terms(t0, p, balls_cs[now], mesh_cache[now])
    for s in range(n_samples - 1):
        base = t0 + s * sample_dt
        for sub in range(substeps):
            t = base + sub * h
            if t < t_jump <= t + h:  # the switch is in this step: two pieces, one on each side
                first = record > 0 and sub == 0
                rhs_cached(y, k1, p, balls_cs[now], mesh_cache[now], housing, mdiag, first)
                if sub == 0:
                    pending = _at_sample(
                        y,
                        k1,
                        base,
                        p,
                        balls_cs[now],
                        mesh_cache[now],
                        out[s],
                        housing,
                        mdiag,
                        record,
                        driven,
                        audit_balls[0],
                        audit_mesh[0],
                        pending,
                    )
                h1 = t_jump - t
                _rk4_piece(
                    y,
                    k1,
                    t,
                    h1,
                    p,
                    balls_cs[now],
                    mesh_cache[now],
                    balls_cs[mid],
                    mesh_cache[mid],
                    balls_cs[end],
                    mesh_cache[end],
                    k2,
                    k3,
                    k4,
                    tmp,
                    housing,
                    mdiag,
                    True,
                    faulty,
                    True,
                    t_before,
                )
                _exact_terms(t_jump, p, balls_cs[now], mesh_cache[now], faulty, False, 0.0)
                if record == 2:  # the step's work at fixed q, at the state of the switch
                    pending += torque_jump_work(t_jump, y, p, audit_mesh[0], t_before, t_after)
                h2 = t + h - t_jump
                if h2 > 0.0:
                    _rk4_piece(
                        y,
                        k1,
                        t_jump,
                        h2,
                        p,
                        balls_cs[now],
                        mesh_cache[now],
                        balls_cs[mid],
                        mesh_cache[mid],
                        balls_cs[end],
                        mesh_cache[end],
                        k2,
                        k3,
                        k4,
                        tmp,
                        housing,
                        mdiag,
                        False,
                        faulty,
                        False,
                        0.0,
                    )
                else:
                    _exact_terms(t + h, p, balls_cs[end], mesh_cache[end], faulty, False, 0.0)
                now, end = end, now
                continue
            # the first stage (k1; at a sample, that sample's output), before the stage terms: with a
            # motor, its forces give the nominal motion of the interval that the stage terms follow
            first = record > 0 and sub == 0
            if fast:
                rhs_cached_steady(y, k1, p, balls_cs[now], mesh_cache[now], housing, mdiag, first)
            else:
                rhs_cached(y, k1, p, balls_cs[now], mesh_cache[now], housing, mdiag, first)
            if sub == 0:
                pending = _at_sample(
                    y,
                    k1,
                    base,
                    p,
                    balls_cs[now],
                    mesh_cache[now],
                    out[s],
                    housing,
                    mdiag,
                    record,
                    driven,
                    audit_balls[0],
                    audit_mesh[0],
                    pending,
                )
            if not steady:  # the kinematic angles are not linear in t: evaluated at the stage times
                tau_mid = kinematic_time(t + 0.5 * h, p)
                tau_end = kinematic_time(t + h, p)
                ball_terms(tau_mid, p, balls_cs[mid])
                ball_terms(tau_end, p, balls_cs[end])
                if faulty:
                    fault_terms(tau_mid, p, balls_cs[mid])
                    fault_terms(tau_end, p, balls_cs[end])
            elif t + h < interval_end:
                # inside a slip-knot interval the balls turn at constant rates
                rotate_balls(balls_cs[now], rot_half, balls_cs[mid])
                rotate_balls(balls_cs[now], rot_full, balls_cs[end])
                if faulty:  # fault terms are not rotations: evaluated at the stage times
                    fault_terms(t + 0.5 * h, p, balls_cs[mid])
                    fault_terms(t + h, p, balls_cs[end])
            else:  # at a knot: exact angles, and the rates of the next interval
                ball_terms(t + 0.5 * h, p, balls_cs[mid])
                ball_terms(t + h, p, balls_cs[end])
                interval_end = ball_rotations(t + h, p, h, rot_full, rot_half)
                if faulty:
                    fault_terms(t + 0.5 * h, p, balls_cs[mid])
                    fault_terms(t + h, p, balls_cs[end])
            if fast:
                mesh_terms_steady(t + 0.5 * h, p, mesh_cache[mid])
                mesh_terms_steady(t + h, p, mesh_cache[end])
            else:
                mesh_terms(t + 0.5 * h, p, mesh_cache[mid])
                mesh_terms(t + h, p, mesh_cache[end])
            for i in range(n):
                tmp[i] = y[i] + 0.5 * h * k1[i]
            if fast:
                rhs_cached_steady(tmp, k2, p, balls_cs[mid], mesh_cache[mid], housing, mdiag, False)
            else:
                rhs_cached(tmp, k2, p, balls_cs[mid], mesh_cache[mid], housing, mdiag, False)
            for i in range(n):
                tmp[i] = y[i] + 0.5 * h * k2[i]
            if fast:
                rhs_cached_steady(tmp, k3, p, balls_cs[mid], mesh_cache[mid], housing, mdiag, False)
            else:
                rhs_cached(tmp, k3, p, balls_cs[mid], mesh_cache[mid], housing, mdiag, False)
            for i in range(n):
                tmp[i] = y[i] + h * k3[i]
            if fast:
                rhs_cached_steady(tmp, k4, p, balls_cs[end], mesh_cache[end], housing, mdiag, False)
            else:
                rhs_cached(tmp, k4, p, balls_cs[end], mesh_cache[end], housing, mdiag, False)
            for i in range(n):
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            now, end = end, now
        if _diverged(y, p.roles.rotation, limit_m, limit_rad):
            return s + 1, base + sample_dt
    if record > 0:
        last = t0 + (n_samples - 1) * sample_dt
        diagnostics(y, p, balls_cs[now], mesh_cache[now], out[n_samples - 1], work, housing, mdiag)
        if record == 2:
            out[n_samples - 1, p.rows[R_POWER] + 3] = parametric_power(
                last, y, p, balls_cs[now], mesh_cache[now], audit_balls[0], audit_mesh[0]
            )
            out[n_samples - 1, p.rows[R_ENERGY]] = mechanical_energy(y, p, balls_cs[now], mesh_cache[now])
            out[n_samples - 1, p.rows[R_JUMP]] = pending
    return -1, t0 + (n_samples - 1) * sample_dt
