"""Compiled time terms of the dynamic model: everything that depends on time alone.

Ball angles (cage, ball spacing, slip) and their fault terms, and the mesh
table's pair curves at the imposed rotation of gear 1, evaluated once per
stage time and shared by the stages (:mod:`cmsim.dynamics._kernels`, where
the layout is documented).
"""

from __future__ import annotations

import math

from numba import njit

from . import _numba_cache  # numba's cache folder, before any njit; the no-refcount option
from ._contact_kernels import shift_warm_start
from ._layout import *  # noqa: F403
from ._profile_kernels import (  # noqa: F401
    PK_CONSTANT,
    PK_RAMP,
    PK_RUNUP,
    PR_FIRST,
    profile_integral,
    profile_rate,
    profile_value,
)

# ruff: noqa: F405  (the layout constants)


@njit(cache=True)
def catmull_rom_weights(t):
    """Weights of samples k-1, k, k+1, k+2 of the Catmull-Rom cubic at k + t (0 <= t < 1)."""
    t2 = t * t
    t3 = t2 * t
    return (-0.5 * t3 + t2 - 0.5 * t, 1.5 * t3 - 2.5 * t2 + 1.0, -1.5 * t3 + 2.0 * t2 + 0.5 * t, 0.5 * t3 - 0.5 * t2)


@njit(cache=True)
def _cos_sin_small(s):
    """cos and sin of an angle, by their series when it is small (|s| < 0.1: error < 3e-13)."""
    if abs(s) >= 0.1:
        return math.cos(s), math.sin(s)
    s2 = s * s
    c = 1.0 - s2 * (0.5 - s2 * (1.0 / 24.0 - s2 * (1.0 / 720.0 - s2 / 40320.0)))
    sn = s * (1.0 - s2 * (1.0 / 6.0 - s2 * (1.0 / 120.0 - s2 * (1.0 / 5040.0 - s2 / 362880.0))))
    return c, sn


@njit(cache=True)
def time_terms(t, p, balls_cs, mesh_cache):
    """Everything that depends on time alone: ball angles and the mesh table at the input angle.

    balls_cs (4, Zmax, 3): cos and sin of each ball's angle, its fault term; mesh_cache
    (M, 2, slots, C_SIZE): the pair-curve fields of each mesh's slots at its
    driver's nominal rotation, s_driver Phi(t) (the seed's stiffness "as a
    function of the angular position of the gear mounted on shaft 1"), and the
    operating point omega(t), T(t), alpha(t) in row [0, 0] of every mesh.
    """
    tau = kinematic_time(t, p)
    ball_terms(tau, p, balls_cs)
    fault_terms(tau, p, balls_cs)
    mesh_terms(t, p, mesh_cache)


@njit(cache=True)
def kinematic_time(t, p):
    """tau = Phi(t) / omega_ref [s]: the time at which the constant reference speed reaches the same angle."""
    if p.drive.ints[OP_SPEED_VARIES] == 0:
        return t
    return profile_integral(p.profiles.speed, t) / p.drive.reals[OP_OMEGA]


@njit(cache=True)
def operating_point(t, p):
    """Imposed rotation Phi(t) [rad], speed omega(t) [rad/s], acceleration [rad/s^2] and load torque T(t) [N m]."""
    d_int, d_real = p.drive.ints, p.drive.reals
    if d_int[OP_SPEED_VARIES] == 0:
        theta = d_real[OP_OMEGA] * t
        omega = d_real[OP_OMEGA]
        accel = 0.0
    else:
        speed = p.profiles.speed
        theta = profile_integral(speed, t)
        omega = profile_value(speed, t)
        accel = profile_rate(speed, t)
    load = d_real[OP_TLOAD] if d_int[OP_TORQUE_VARIES] == 0 else profile_value(p.profiles.torque, t)
    return theta, omega, accel, load


@njit(cache=True, inline="always")
def load_torque_of(d_int, d_real, base, load_speed, load_angle):
    """The load torque [N m] of the load law: T(t) = ``base`` [N m] times the law's factor at the load's
    speed ``load_speed`` [rad/s] (fan (w / w_r) |w / w_r|, viscous w / w_r) and the ripple
    1 + r sin(k phi_L + phase) at the load's angle ``load_angle`` [rad] (:mod:`cmsim.dynamics.drive`).
    d_int, d_real: p.drive.ints, p.drive.reals (the arrays, not the tuple)."""
    law = d_int[OP_LOAD_LAW]
    torque = base
    if law != LAW_CONSTANT:
        x = load_speed / d_real[OP_LOAD_RATED]
        torque = base * (x * abs(x) if law == LAW_FAN else x)
    ripple = d_real[OP_RIPPLE]
    if ripple != 0.0:
        torque *= 1.0 + ripple * math.sin(d_real[OP_RIPPLE_ORDER] * load_angle + d_real[OP_RIPPLE_PHASE])
    return torque


@njit(cache=True, inline="always")
def nominal_load_of(d_int, d_real, load_factor, base, theta, omega):
    """The load torque [N m] at the nominal motion (input rotation theta [rad], speed omega [rad/s]) from
    the torque T(t) = ``base`` [N m]: the torque of the mesh tables (``base`` itself without a law or
    ripple). ``load_factor``: |s_L|, the load's nominal speed over the input's; the arrays p.drive.ints,
    p.drive.reals, not the parameter tuple (a compiled call counts a reference to each of its arrays)."""
    if d_int[OP_LOAD_DYNAMIC] == 0:
        return base
    return load_torque_of(d_int, d_real, base, load_factor * omega, load_factor * theta)


@njit(cache=True)
def nominal_load(p, theta, omega, base):
    """:func:`nominal_load_of` from the parameter tuple (the energy audit's)."""
    factor = abs(p.roles.speed_factor[p.roles.load_dof])
    return nominal_load_of(p.drive.ints, p.drive.reals, factor, base, theta, omega)


@njit(cache=True)
def ball_rotations(t, p, h, rot_full, rot_half):
    """Rotations advancing every ball by h and by h/2 in the slip-knot interval that holds t.

    Within a knot interval each ball's angle is linear in t (cage speed plus the
    slope of its slip), so its (cos, sin) advances by a fixed rotation per step.
    Returns the end time of the interval.
    """
    b_int, b_real, slip = p.bearings.ints, p.bearings.reals, p.bearings.slip
    slip_dt = p.drive.reals[OP_SLIP_DT]
    knots = slip.shape[2]
    k0 = int(t / slip_dt)
    for b in range(b_int.shape[0]):
        for j in range(b_int[b, BI_BALLS]):
            rate = b_real[b, BR_CAGE_SPEED]
            if k0 + 1 < knots:
                rate += (slip[b, j, k0 + 1] - slip[b, j, k0]) / slip_dt
            rot_full[b, j, 0] = math.cos(rate * h)
            rot_full[b, j, 1] = math.sin(rate * h)
            rot_half[b, j, 0] = math.cos(0.5 * rate * h)
            rot_half[b, j, 1] = math.sin(0.5 * rate * h)
    return (k0 + 1) * slip_dt


@njit(cache=True)
def rotate_balls(a, rot, out):
    """out = a turned by rot, ball by ball (unit vectors as (cos, sin); the fault terms are not touched)."""
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            c = a[i, j, 0]
            sn = a[i, j, 1]
            out[i, j, 0] = c * rot[i, j, 0] - sn * rot[i, j, 1]
            out[i, j, 1] = sn * rot[i, j, 0] + c * rot[i, j, 1]


@njit(cache=True)
def ball_terms(t, p, balls_cs):
    """cos and sin of every ball's angle at t: cage + 2 pi j / Z + slip_j(t) (the fault terms: :func:`fault_terms`)."""
    b_int, b_real, slip = p.bearings.ints, p.bearings.reals, p.bearings.slip
    knots = slip.shape[2]
    slip_dt = p.drive.reals[OP_SLIP_DT]
    pos = t / slip_dt
    k0 = int(pos)
    if k0 >= knots - 1:
        k0 = knots - 1
        w = 0.0
    else:
        w = pos - k0
    k1 = k0 + 1 if k0 + 1 < knots else k0
    for b in range(b_int.shape[0]):
        balls = b_int[b, BI_BALLS]
        cage = b_real[b, BR_CAGE_PHASE] + b_real[b, BR_CAGE_SPEED] * t
        cc = math.cos(cage)
        cs = math.sin(cage)
        step_c = b_real[b, BR_STEP_COS]
        step_s = b_real[b, BR_STEP_SIN]
        for j in range(balls):
            # ball j without slip at cage + 2 pi j / Z, by rotating the previous one
            if j > 0:
                tmp = cc * step_c - cs * step_s
                cs = cs * step_c + cc * step_s
                cc = tmp
            s = (1.0 - w) * slip[b, j, k0] + w * slip[b, j, k1]
            if s == 0.0:
                balls_cs[b, j, 0] = cc
                balls_cs[b, j, 1] = cs
            else:
                sc, ss = _cos_sin_small(s)
                balls_cs[b, j, 0] = cc * sc - cs * ss
                balls_cs[b, j, 1] = cs * sc + cc * ss


@njit(cache=True)
def fault_terms(t, p, balls_cs):
    """Each ball's loss of deflection e_j at t on the bearings with faults (balls_cs[..., B_E]).

    From the cached (cos, sin) of the ball angles: the angle u of a ball from
    a fault's reference angle phi(t) = phi_0 + rate t by angle addition and one
    atan2. A race defect of half-width a [rad] and depth h adds
    h cos(pi u / (2 a)) for |u| < a (half-sine), or with a ball radius R > 0 in its fifth real and the
    race radius r in its sixth (edged) min(h, R - sqrt(R^2 - s^2)), s = r (a - |u|) the distance from the
    nearer edge, and an edged defect's impacts (seventh to ninth reals: the kinks' offset u_k [rad],
    impulse J [N s], duration t_c [s]) put the force (pi J / (2 t_c)) sin(pi tau / t_c) on the ball for
    0 <= tau = (u -+ u_k) / (cage speed - rate) < t_c in balls_cs[..., B_F]; waviness of order n and amplitude A adds
    -A cos(n u); a ball defect adds h cos(pi u / (2 a)) to its ball, u the spin
    angle from the nearer of 0 (outer race) and pi (inner race). Bearings
    without faults are skipped: their e_j stay the 0 of :func:`new_caches`,
    so the force laws subtract e_j without a test (a branch per ball costs a
    healthy run about a third more time).
    """
    b_int, b_real = p.bearings.ints, p.bearings.reals
    for b in range(b_int.shape[0]):
        nf = b_int[b, BI_FAULTS]
        if nf == 0:
            continue
        balls = b_int[b, BI_BALLS]
        for j in range(balls):
            balls_cs[b, j, B_E] = 0.0
            balls_cs[b, j, B_F] = 0.0
        for f in range(nf):
            kind = b_int[b, BI_FIRST + 2 * f]
            r = BR_FIRST + FAULT_REAL * f
            ref = b_real[b, r] + b_real[b, r + 1] * t
            size = b_real[b, r + 2]
            depth = b_real[b, r + 3]
            if kind == FK_BALL_DEFECT:
                u = ref - math.pi * math.floor(ref / math.pi + 0.5)
                if abs(u) < size:
                    balls_cs[b, b_int[b, BI_FIRST + 2 * f + 1], B_E] += depth * math.cos(0.5 * math.pi * u / size)
                continue
            rc = math.cos(ref)
            rs = math.sin(ref)
            # a defect (a < pi / Z) only acts on balls with cos(u) > cos(a), its impacts up to the angle a
            # ball turns in an impact's duration past the kink
            impulse = b_real[b, r + 7]
            duration = b_real[b, r + 8]
            w_rel = b_real[b, BR_CAGE_SPEED] - b_real[b, r + 1]
            reach = size
            if impulse > 0.0:
                reach = max(size, b_real[b, r + 6] + abs(w_rel) * duration)
            near = math.cos(min(reach, math.pi)) if kind == FK_RACE_DEFECT else -2.0
            for j in range(balls):
                c = balls_cs[b, j, 0]
                sn = balls_cs[b, j, 1]
                dc = c * rc + sn * rs  # cos(psi_j - phi)
                if dc <= near:
                    continue
                u = math.atan2(sn * rc - c * rs, dc)
                if kind == FK_RACE_DEFECT:
                    if abs(u) < size:
                        ball_r = b_real[b, r + 4]
                        if ball_r == 0.0:  # half-sine
                            balls_cs[b, j, B_E] += depth * math.cos(0.5 * math.pi * u / size)
                        else:  # edged: the ball pivots on the nearer edge, down to the bottom
                            s = b_real[b, r + 5] * (size - abs(u))
                            if s < ball_r:
                                balls_cs[b, j, B_E] += min(depth, ball_r - math.sqrt(ball_r * ball_r - s * s))
                            else:
                                balls_cs[b, j, B_E] += depth
                    if impulse > 0.0:  # half-sine impacts past the kinks at -offset and +offset
                        offset = b_real[b, r + 6]
                        peak = 0.5 * math.pi * impulse / duration
                        tau = (u + offset) / w_rel
                        if 0.0 <= tau < duration:
                            balls_cs[b, j, B_F] += peak * math.sin(math.pi * tau / duration)
                        tau = (u - offset) / w_rel
                        if offset > 0.0 and 0.0 <= tau < duration:
                            balls_cs[b, j, B_F] += peak * math.sin(math.pi * tau / duration)
                else:
                    balls_cs[b, j, B_E] -= depth * math.cos(size * u)


@njit(cache=True, inline="always")
def _curve_value(curves, mesh, table, flank, pc, rows, field, w):
    """A field's Catmull-Rom value on pair curve pc of a mesh table: weights w on the samples ``rows``
    (k - 1, k, k + 1, k + 2, clamped), each read from the full array (no row slices: numba counts their
    references, which cost the original model's hot loop more than half its time)."""
    km1, k, kp1, kp2 = rows
    return (
        w[0] * curves[mesh, table, flank, pc, km1, field]
        + w[1] * curves[mesh, table, flank, pc, k, field]
        + w[2] * curves[mesh, table, flank, pc, kp1, field]
        + w[3] * curves[mesh, table, flank, pc, kp2, field]
    )


@njit(cache=True, inline="always")
def _compliance_value(compliance, mesh, flank, pc, rows, field, w):
    """:func:`_curve_value` on the original model's compliance curves (no table axis)."""
    km1, k, kp1, kp2 = rows
    return (
        w[0] * compliance[mesh, flank, pc, km1, field]
        + w[1] * compliance[mesh, flank, pc, k, field]
        + w[2] * compliance[mesh, flank, pc, kp1, field]
        + w[3] * compliance[mesh, flank, pc, kp2, field]
    )


@njit(cache=True, inline="always")
def _between_tables(curves, mesh, ta, flank, pc, rows, field, w, tw):
    """A field's Catmull-Rom value on the curves of tables ta and ta + 1, blended linearly (weight tw)."""
    a = _curve_value(curves, mesh, ta, flank, pc, rows, field, w)
    b = _curve_value(curves, mesh, ta + 1, flank, pc, rows, field, w)
    return (1.0 - tw) * a + tw * b


@njit(cache=True, inline="always")
def _slot_fields(p, mesh, mesh_cache, phi, original, tables, ta, tw):
    """The loop of :func:`mesh_terms` over the slots of mesh ``mesh`` (of the stage's cache ``mesh_cache``,
    (M, 2, slots, C_SIZE)) at the input rotation phi: Catmull-Rom fields of each slot's pair curve at the
    mesh's table angle theta = hand s_driver phi + phase, the stiffness and elastic gap between two torque
    tables (ta, weight tw) when ``tables`` > 1, and the original model's local law and compliance row. The
    curves' normals, contact points and lever arms are in the kernel's frame already
    (:func:`cmsim.dynamics.pack.curves_in_kernel_frame`: the turn is linear, so it commutes with the
    interpolation, and is done once when packing); point 2 is cached from the driven gear's centre.
    Every array is indexed in full, never sliced (see :func:`_curve_value`)."""
    m_int, m_real, curves, cd = p.mesh.ints, p.mesh.reals, p.mesh.curves, p.mesh.compliance
    hand = m_real[mesh, M_HAND]
    # the driven gear's centre in the kernel's frame, R (0, a): point 2 is cached from it
    centre_x = -m_real[mesh, M_SIN] * m_real[mesh, M_CENTRE]
    centre_y = m_real[mesh, M_COS] * m_real[mesh, M_CENTRE]
    theta = hand * p.roles.speed_factor[p.mesh.dofs[mesh, MD_T1]] * phi + m_real[mesh, M_PHASE]
    n = m_int[mesh, I_N]
    samples = m_int[mesh, I_SAMPLES]
    slots = m_int[mesh, I_SLOTS]
    ncurves = m_int[mesh, I_CURVES]
    z1 = m_int[mesh, I_Z1]
    jmin = m_int[mesh, I_JMIN]
    period = m_int[mesh, I_PERIOD]
    pitch = m_real[mesh, M_PITCH]
    hmin = m_real[mesh, M_HMIN]
    squeeze = m_real[mesh, M_SQUEEZE]
    m = math.floor(theta / pitch)
    x_base = (theta - m * pitch) / m_real[mesh, M_DU]
    first_pair = (jmin - int(m)) % period  # the pair in slot 0
    if original:
        shift_warm_start(mesh_cache, mesh, slots, m)
    for flank in range(2):
        for j in range(slots):
            x = x_base + j * n
            if x < 0.0 or x > samples - 1:
                mesh_cache[mesh, flank, j, C_VALID] = 0.0
                continue
            k = int(x)
            if k > samples - 2:
                k = samples - 2
            # the pair in slot j: gear-1 tooth (pair mod z1); the same teeth meet again every `period` pitches
            pair = first_pair + j
            if pair >= period:
                pair -= period
            tooth = pair % z1 if pair >= z1 else pair
            pc = pair if ncurves > 1 else 0  # its curve
            if curves[mesh, 0, flank, pc, k, F_FAR] > 0.5:
                mesh_cache[mesh, flank, j, C_VALID] = 0.0
                continue
            w = catmull_rom_weights(x - k)
            rows = (k - 1 if k > 0 else 0, k, k + 1, k + 2 if k + 2 < samples else samples - 1)
            gap = _curve_value(curves, mesh, 0, flank, pc, rows, F_GAP, w)
            if gap > FAR_SKIP_M:
                mesh_cache[mesh, flank, j, C_VALID] = 0.0
                mesh_cache[mesh, flank, j, C_FORCE] = 0.0
                continue
            mesh_cache[mesh, flank, j, C_VALID] = 1.0
            mesh_cache[mesh, flank, j, C_TOOTH] = tooth
            mesh_cache[mesh, flank, j, C_GAP] = gap
            for f in range(N_CACHED):
                mesh_cache[mesh, flank, j, C_FIRST + f] = _curve_value(
                    curves, mesh, 0, flank, pc, rows, CACHED_FIELDS[f], w
                )
            mesh_cache[mesh, flank, j, C_P2X] -= centre_x
            mesh_cache[mesh, flank, j, C_P2Y] -= centre_y
            egap = _curve_value(curves, mesh, 0, flank, pc, rows, F_EGAP, w)
            if tables > 1:
                mesh_cache[mesh, flank, j, C_K] = _between_tables(curves, mesh, ta, flank, pc, rows, F_K, w, tw)
                egap = _between_tables(curves, mesh, ta, flank, pc, rows, F_EGAP, w, tw)
            mesh_cache[mesh, flank, j, C_SHIFT] = egap - gap
            if original:
                mesh_cache[mesh, flank, j, C_ALPHA] = _compliance_value(cd, mesh, flank, pc, rows, CC_ALPHA, w)
                mesh_cache[mesh, flank, j, C_BETA] = _compliance_value(cd, mesh, flank, pc, rows, CC_BETA, w)
                span = 2 * slots - 1
                for f2 in range(2):
                    for j2 in range(slots):
                        fi = CC_FIRST + f2 * span + (j2 - j + slots - 1)
                        mesh_cache[mesh, flank, j, C_ROW + f2 * slots + j2] = _compliance_value(
                            cd, mesh, flank, pc, rows, fi, w
                        )
            rho1 = _curve_value(curves, mesh, 0, flank, pc, rows, F_RHO1, w)
            rho2 = _curve_value(curves, mesh, 0, flank, pc, rows, F_RHO2, w)
            # the curvature radii jump where a contact moves onto a tip rounding;
            # keep the interpolated value positive
            r_eff = rho1 * rho2 / (rho1 + rho2) if rho1 > 0.0 and rho2 > 0.0 else 0.0
            r_eff = r_eff if r_eff > 1e-6 else 1e-6
            mesh_cache[mesh, flank, j, C_REFF] = r_eff
            # squeeze-film coefficient at the threshold film thickness
            ratio_h = r_eff / (2.0 * hmin)
            mesh_cache[mesh, flank, j, C_SQMAX] = squeeze * ratio_h * math.sqrt(ratio_h)


@njit(cache=True, **_numba_cache.WITHOUT_REFCOUNT)
def mesh_terms(t, p, mesh_cache):
    """The pair-curve fields of every mesh's slots at its driver's nominal rotation, s_driver Phi(t).

    Compiled without reference counting, like :func:`cmsim.dynamics._kernels.rhs_cached` (it allocates
    nothing; the counts on the parameter tuple's arrays cost every stage).

    With several tables (a varying torque, pre-calculated model) the
    stiffness and the elastic gap are interpolated linearly between the two
    tables around T(t).
    With the original model also the local law and the row of global
    compliances of each slot; the forces of the previous solve stay as the
    next one's warm start, moved with their pairs when the slots turn a pitch.
    """
    d_int, d_real = p.drive.ints, p.drive.reals
    if d_int[OP_SPEED_VARIES] == 0 and d_int[OP_TORQUE_VARIES] == 0:
        theta = d_real[OP_OMEGA] * t
        omega = d_real[OP_OMEGA]
        accel = 0.0
        load = d_real[OP_TLOAD]
    else:
        theta, omega, accel, load = operating_point(t, p)
    _mesh_terms_of(p, mesh_cache, theta, omega, accel, load, _supply(t, p.roles.motor_dof, p.profiles.supply))


@njit(cache=True)
def mesh_terms_at(t, p, mesh_cache, load):
    """:func:`mesh_terms` at time t [s] with the load torque ``load`` [N m] instead of T(t).

    The one-sided value at a torque step: the integrator's stage at the end of
    the step before a switch takes the torque before it (:func:`torque_jump`).
    """
    theta, omega, accel, _ = operating_point(t, p)
    _mesh_terms_of(p, mesh_cache, theta, omega, accel, load, _supply(t, p.roles.motor_dof, p.profiles.supply))


@njit(cache=True, inline="always")
def _supply(t, motor_dof, supply):
    """The motor's supply at t [s] (synchronous speed [rad/s] or voltage [V], the packed profile
    ``supply``); 0 without a motor (``motor_dof`` < 0)."""
    return profile_value(supply, t) if motor_dof >= 0 else 0.0


@njit(cache=True, inline="always")
def _mesh_terms_of(p, mesh_cache, theta, omega, accel, load, supply):
    """The slot fields and the operating point in row [0, 0]: ``load`` is T(t) [N m], the tables' torque
    its law's at the nominal motion (:func:`nominal_load`)."""
    tables = p.drive.ints[OP_TABLES]
    factor = abs(p.roles.speed_factor[p.roles.load_dof])
    table_load = nominal_load_of(p.drive.ints, p.drive.reals, factor, load, theta, omega)
    ta, tw = table_weight(tables, p.mesh.table_torques, table_load)
    for m in range(p.mesh.ints.shape[0]):
        mesh_cache[m, 0, 0, C_OMEGA] = omega
        mesh_cache[m, 0, 0, C_TORQUE] = table_load
        mesh_cache[m, 0, 0, C_ACCEL] = accel
        mesh_cache[m, 0, 0, C_PHI] = theta
        mesh_cache[m, 0, 0, C_TBASE] = load
        mesh_cache[m, 0, 0, C_SUPPLY] = supply
        _slot_fields(p, m, mesh_cache, theta, p.mesh.ints[m, I_MODEL] == MODEL_ORIGINAL, tables, ta, tw)


@njit(cache=True)
def table_weight(tables, grid, load):
    """The torque tables around the load torque ``load`` [N m]: (index ta of the lower one, weight tw in [0, 1]).

    ``tables`` the number of tables (p.drive.ints[OP_TABLES]), ``grid`` their torques (p.mesh.table_torques)
    [N m]: the arrays alone, not the parameter tuple, whose every array a compiled call would count a reference
    to. The fields of the tables ta and ta + 1 are blended as (1 - tw) low + tw high
    (:func:`_slot_fields`); tw is linear in the torque between two table torques
    and held at 0 or 1 outside the tables' range. (0, 0.0) with one table.
    """
    ta = 0
    tw = 0.0
    if tables > 1:
        while ta < tables - 2 and load > grid[ta + 1]:
            ta += 1
        tw = (load - grid[ta]) / (grid[ta + 1] - grid[ta])
        tw = 0.0 if tw < 0.0 else (1.0 if tw > 1.0 else tw)
    return ta, tw


@njit(cache=True)
def mesh_fields(p, mesh_cache, theta, ta, tw):
    """The slot fields of :func:`mesh_terms` at input rotation ``theta`` [rad] and table weight (ta, tw).

    Every mesh at its own table angle (hand s_driver theta). The operating point
    in row [0, 0] is left as it is. tw may lie slightly outside [0, 1] (the blend
    is then extrapolated linearly): the energy audit differentiates the fields in
    the weight at fixed rotation.
    """
    tables = p.drive.ints[OP_TABLES]
    for m in range(p.mesh.ints.shape[0]):
        _slot_fields(p, m, mesh_cache, theta, p.mesh.ints[m, I_MODEL] == MODEL_ORIGINAL, tables, ta, tw)


@njit(cache=True)
def torque_jump(p):
    """(time [s], torque before, torque after [N m]) of the load torque's jump, or (-1, 0, 0) when it has none.

    A step or run-up of the load-torque profile whose rise takes no time
    (:class:`cmsim.dynamics.profiles.Step` with ``rise_s = 0``) jumps at its
    time; every other profile is continuous. The profile is right-continuous:
    T(time) is the torque after the jump.
    """
    if p.drive.ints[OP_TORQUE_VARIES] == 0:
        return -1.0, 0.0, 0.0
    prof = p.profiles.torque
    kind = prof[0]
    if kind == PK_RAMP or kind == PK_RUNUP:
        t0 = prof[PR_FIRST + 2]
        if prof[PR_FIRST + 3] == t0 and prof[PR_FIRST + 1] != prof[PR_FIRST]:
            return t0, prof[PR_FIRST], prof[PR_FIRST + 1]
    return -1.0, 0.0, 0.0


@njit(cache=True, inline="always")
def mesh_terms_steady(t, p, mesh_cache):
    """:func:`mesh_terms` of a run at constant torque and speed with the pre-calculated model: omega t.

    The same numbers without the branches of profiles, which cost the hot loop of such runs
    half its speed; the slot loop is the same, inlined with one table and no original model. Such a run
    has no load law, motor or shaft-locked forces: the rotation C_PHI and T(t) C_TBASE are not written.
    """
    d_real = p.drive.reals
    for m in range(p.mesh.ints.shape[0]):
        mesh_cache[m, 0, 0, C_OMEGA] = d_real[OP_OMEGA]
        mesh_cache[m, 0, 0, C_TORQUE] = d_real[OP_TLOAD]
        _slot_fields(p, m, mesh_cache, d_real[OP_OMEGA] * t, False, 1, 0, 0.0)
