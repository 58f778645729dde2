"""Compiled kernels of the dynamic model: plain arrays and scalars only.

Everything numba compiles lives here. The state is y = (q, dq/dt), the 19
deviations from the nominal rigid-body motion and their rates
(:mod:`cmsim.dynamics.dofs`). ``p`` is the tuple of flat parameter arrays
packed by :func:`cmsim.dynamics.pack.pack_parameters`:

    p = (minv, lin_data, c_data, c_index, c_pointer, lin_index, lin_pointer, f_ext,
         bearing_int, bearing_real, slip, mesh_int, mesh_real, curves,
         compliance_curves, torque_profile, speed_profile, table_torques, contact_work)

- minv (19,): 1 / mass; [K | C] (19 x 38, acting on y) as CSR (lin_*), C
  alone as CSR (c_*, for the dissipated power); f_ext (19,): constant
  external forces.
- bearing_int (4, 3 + 2 F): x-dof of the node, number of balls, number of
  faults f <= F (F the most on any bearing), then (kind FK_*, ball) of each
  fault; bearing_real (4, 7 + FAULT_REAL F): Hertz constant, radial play (its
  extra clearance included), cage speed, cage phase, viscous damping, cos and
  sin of the ball spacing 2 pi / Z, then of each fault: the angle of its
  reference at t = 0 and its rate (defect centre, crest of the waviness or
  the ball's spin angle) [rad, rad/s], the half-width of the defect [rad] or
  the order of the waviness, the depth reached or the waviness amplitude [m]
  (:func:`fault_terms`; packed by :mod:`cmsim.dynamics.pack` from
  :mod:`cmsim.faults.bearing`); slip (4, Zmax, knots): each ball's slip angle
  at the knots t_k = k * mesh_real[SLIP_DT], interpolated linearly.
- mesh_int: positions per pitch N, samples per curve, slots, pair curves Q,
  teeth z1, first slot j_min, period of the pairs (pitches after which the
  same teeth meet again; curve = pair mod Q); mesh_real: see the M_* indices below;
  curves (tables T, 2 flanks, Q, samples, fields): the mesh tables' pair curves
  (:mod:`cmsim.stiffness.table`, fields last for locality), interpolated by
  the same Catmull-Rom rule; T > 1 tables at the load torques table_torques
  (T,) [N m] when the torque varies: their stiffness is interpolated linearly
  in the instantaneous torque (the other fields are geometry, the same in all).
- compliance_curves (2, Q, samples, 2 + 2 (2 S - 1)), the original model only
  (mesh_int[I_MODEL] = 1; a (2, 1, 1, 1) placeholder otherwise): per pair curve
  the Weber-Banaschek coefficients alpha [m/N], beta [m/N] of its local law
  delta_H = F (alpha - beta ln F), then its global compliance [m/N] with the
  pair d slots away on flank f' (f' = 0, 1; d = -(S-1) .. S-1)
  (:mod:`cmsim.stiffness.compliance_table`).
- contact_work: the work array of the original model's contact solve
  (:func:`contact_work_size`; the kernel allocates nothing in the rhs).
- torque_profile [N m], speed_profile [rad/s]: packed operating profiles
  (:mod:`cmsim.dynamics.profiles`). The imposed rotation of gear 1 is the
  integral Phi(t) of the speed; every kinematic angle (cages, races, ball
  spin, slip knots) runs on the kinematic time tau = Phi(t) / omega_ref, so
  that with a constant speed tau = t and nothing changes. The deviations q are
  taken from the nominal motion Phi(t), whose angular acceleration enters as
  the inertial term -J alpha(t) on the rotations.

Force laws: the seed's mesh force k max(delta - g, 0) along each pair's normal
(pre-calculated model), or the load sharing of the original model: the forces
F_j >= 0 of all candidate contacts with
delta_j - g_j - (C F)_j - F_j (alpha_j - beta_j ln F_j) = 0 where F_j > 0 and
<= 0 where F_j = 0 (:func:`solve_contacts`, seed section 3),
Coulomb friction smoothed by tanh(v / v0) (seed eq. 1), squeeze-film damping
12 pi eta b (R' / (2 h))^1.5 v_n with h >= h_min (seed eq. 2); Hertzian balls
K delta^1.5 with radial play (seed section 2; DESIGN section 4), the
deflection reduced by each ball's fault term e_j (:mod:`cmsim.faults.bearing`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

N_DOF = 19
# gear nodes: 1R1 (x, y, theta) and 2R1
G1X, G1Y, G1T = 3, 4, 5
G2X, G2Y, G2T = 12, 13, 14
T_OUT = 18

# bearing_int columns: x-dof, balls, number of faults, then (kind, ball) per fault
BI_FAULTS, BI_FIRST = 2, 3
# bearing_real columns: the healthy bearing's 7, then FAULT_REAL per fault (module doc)
BR_FIRST, FAULT_REAL = 7, 4
# fault kinds: a race defect (the ball column is 1 where its angle follows the load zone), a ball defect, waviness
FK_RACE_DEFECT, FK_BALL_DEFECT, FK_WAVINESS = 1, 2, 3
# ball cache (4, Zmax, N_BALL_CACHE): cos and sin of each ball's angle, its fault term e_j (0 on healthy bearings)
B_E, N_BALL_CACHE = 2, 3

# mesh_real indices
M_OMEGA, M_DU, M_PITCH, M_RATIO, M_FRICTION, M_V0, M_SQUEEZE, M_HMIN = 0, 1, 2, 3, 4, 5, 6, 7
M_CENTRE, M_RB1, M_RB2, M_LOAX, M_LOAY, M_HCUT, M_SLIP_DT, M_TLOAD = 8, 9, 10, 11, 12, 13, 14, 15
M_KIN, M_CIN = 16, 17
N_MESH_REAL = 18
# mesh_int indices
I_N, I_SAMPLES, I_SLOTS, I_CURVES, I_Z1, I_JMIN, I_PERIOD, I_MODEL = 0, 1, 2, 3, 4, 5, 6, 7
# 1 where the load torque / the input speed follow a profile, the number of tables T
I_TORQUE_VARIES, I_SPEED_VARIES, I_TABLES = 8, 9, 10
N_MESH_INT = 11
# mesh models (mesh_int[I_MODEL])
MODEL_PRECALCULATED, MODEL_ORIGINAL = 0, 1
# compliance-curve fields: alpha, beta, then the couplings (module doc)
CC_ALPHA, CC_BETA, CC_FIRST = 0, 1, 2
# curve field indices (cmsim.stiffness.table.FIELDS)
F_K, F_GAP, F_NX, F_NY, F_R1, F_R2, F_P1X, F_P1Y, F_P2X, F_P2Y, F_RHO1, F_RHO2 = range(12)
N_FIELDS_USED = 12
#: added by the packer: 1 where the gap at samples k-1..k+2 all exceed FAR_SKIP_M
F_FAR = 12

# slot cache layout (time terms of one pair slot)
C_VALID, C_TOOTH, C_GAP, C_REFF, C_FIRST = 0, 1, 2, 3, 4
CACHED_FIELDS = (F_K, F_NX, F_NY, F_R1, F_R2, F_P1X, F_P1Y, F_P2X, F_P2Y)
N_CACHED = len(CACHED_FIELDS)
C_K, C_NX, C_NY, C_R1, C_R2, C_P1X, C_P1Y, C_P2X, C_P2Y = range(C_FIRST, C_FIRST + N_CACHED)
C_SQMAX = C_FIRST + N_CACHED
# original model: the solved force (also the next solve's warm start), the pitch count m
# of the slots it belongs to, the local-law coefficients
C_FORCE, C_PITCH, C_ALPHA, C_BETA = C_SQMAX + 1, C_SQMAX + 2, C_SQMAX + 3, C_SQMAX + 4
# time terms of the operating point, kept in row [0, 0] of a cache: omega(t) [rad/s], T(t) [N m],
# d omega / dt [rad/s^2] of the nominal motion
C_OMEGA, C_TORQUE, C_ACCEL = C_SQMAX + 5, C_SQMAX + 6, C_SQMAX + 7
# then the row of global compliances to the 2 slots candidates (flank f' * slots + slot j')
C_ROW = C_SQMAX + 8
C_SIZE = C_ROW
#: displacement tolerance of the contact solve [m]
CONTACT_TOL_M = 1e-15
CONTACT_MAX_ITERATIONS = 60
#: a slot whose gap exceeds this carries no force and is not evaluated [m]
FAR_SKIP_M = 5e-4
# mesh diagnostics: working total, reverse total, squeeze total, friction torques on gear 1, 2,
# power dissipated in the mesh, then the working force of each pair channel
N_MESH_DIAG = 6
# output row layout (after q and dq/dt)
D_BEARING = 2 * N_DOF  # 4 x (fx, fy) on the housing
D_MESH = D_BEARING + 8  # the first 5 mesh diagnostics
D_POWER = D_MESH + 5  # input, output, dissipated, parametric (only with the energy audit)
D_ENERGY = D_POWER + 4  # total mechanical energy (only with the energy audit)
D_PAIRS = D_ENERGY + 1  # working force per pair channel (slots)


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
    (2, slots, C_SIZE): the pair-curve fields of each slot at the imposed
    rotation of gear 1, Phi(t) (the seed's stiffness "as a function of the
    angular position of the gear mounted on shaft 1"), and the operating
    point omega(t), T(t), alpha(t) in row [0, 0].
    """
    tau = kinematic_time(t, p)
    ball_terms(tau, p, balls_cs)
    fault_terms(tau, p, balls_cs)
    mesh_terms(t, p, mesh_cache)


@njit(cache=True)
def kinematic_time(t, p):
    """tau = Phi(t) / omega_ref [s]: the time at which the constant reference speed reaches the same angle."""
    if p[11][I_SPEED_VARIES] == 0:
        return t
    return profile_integral(p[16], t) / p[12][M_OMEGA]


@njit(cache=True)
def operating_point(t, p):
    """Imposed rotation Phi(t) [rad], speed omega(t) [rad/s], acceleration [rad/s^2] and load torque T(t) [N m]."""
    m_int, m_real = p[11], p[12]
    if m_int[I_SPEED_VARIES] == 0:
        theta = m_real[M_OMEGA] * t
        omega = m_real[M_OMEGA]
        accel = 0.0
    else:
        speed = p[16]
        theta = profile_integral(speed, t)
        omega = profile_value(speed, t)
        accel = profile_rate(speed, t)
    load = m_real[M_TLOAD] if m_int[I_TORQUE_VARIES] == 0 else profile_value(p[15], t)
    return theta, omega, accel, load


@njit(cache=True)
def ball_rotations(t, p, h, rot_full, rot_half):
    """Rotations advancing every ball by h and by h/2 in the slip-knot interval that holds t.

    Within a knot interval each ball's angle is linear in t (cage speed plus the
    slope of its slip), so its (cos, sin) advances by a fixed rotation per step.
    Returns the end time of the interval.
    """
    b_int, b_real, slip, m_real = p[8], p[9], p[10], p[12]
    slip_dt = m_real[M_SLIP_DT]
    knots = slip.shape[2]
    k0 = int(t / slip_dt)
    for b in range(b_int.shape[0]):
        for j in range(b_int[b, 1]):
            rate = b_real[b, 2]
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
    b_int, b_real, slip, m_real = p[8], p[9], p[10], p[12]
    knots = slip.shape[2]
    slip_dt = m_real[M_SLIP_DT]
    pos = t / slip_dt
    k0 = int(pos)
    if k0 >= knots - 1:
        k0 = knots - 1
        w = 0.0
    else:
        w = pos - k0
    k1 = k0 + 1 if k0 + 1 < knots else k0
    for b in range(b_int.shape[0]):
        balls = b_int[b, 1]
        cage = b_real[b, 3] + b_real[b, 2] * t
        cc = math.cos(cage)
        cs = math.sin(cage)
        step_c = b_real[b, 5]
        step_s = b_real[b, 6]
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
    h cos(pi u / (2 a)) for |u| < a; waviness of order n and amplitude A adds
    -A cos(n u); a ball defect adds h cos(pi u / (2 a)) to its ball, u the spin
    angle from the nearer of 0 (outer race) and pi (inner race). Bearings
    without faults are skipped: their e_j stay the 0 of :func:`new_caches`,
    so the force laws subtract e_j without a test (a branch per ball costs a
    healthy run about a third more time).
    """
    b_int, b_real = p[8], p[9]
    for b in range(b_int.shape[0]):
        nf = b_int[b, BI_FAULTS]
        if nf == 0:
            continue
        balls = b_int[b, 1]
        for j in range(balls):
            balls_cs[b, j, B_E] = 0.0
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
            # a defect (a < pi / Z) only acts on balls with cos(u) > cos(a)
            near = math.cos(size) if kind == FK_RACE_DEFECT else -2.0
            for j in range(balls):
                c = balls_cs[b, j, 0]
                sn = balls_cs[b, j, 1]
                dc = c * rc + sn * rs  # cos(psi_j - phi)
                if dc <= near:
                    continue
                u = math.atan2(sn * rc - c * rs, dc)
                if kind == FK_RACE_DEFECT:
                    if abs(u) < size:
                        balls_cs[b, j, B_E] += depth * math.cos(0.5 * math.pi * u / size)
                else:
                    balls_cs[b, j, B_E] -= depth * math.cos(size * u)


@njit(cache=True)
def mesh_terms(t, p, mesh_cache):
    """The pair-curve fields of every slot at the imposed rotation of gear 1, Phi(t).

    With several tables (a varying torque, pre-calculated model) the
    stiffness is interpolated linearly between the two tables around T(t).
    With the original model also the local law and the row of global
    compliances of each slot; the forces of the previous solve stay as the
    next one's warm start, moved with their pairs when the slots turn a pitch.
    """
    m_int, m_real, curves = p[11], p[12], p[13]
    if m_int[I_SPEED_VARIES] == 0 and m_int[I_TORQUE_VARIES] == 0:
        theta = m_real[M_OMEGA] * t
        omega = m_real[M_OMEGA]
        accel = 0.0
        load = m_real[M_TLOAD]
    else:
        theta, omega, accel, load = operating_point(t, p)
    mesh_cache[0, 0, C_OMEGA] = omega
    mesh_cache[0, 0, C_TORQUE] = load
    mesh_cache[0, 0, C_ACCEL] = accel
    original = m_int[I_MODEL] == MODEL_ORIGINAL
    tables = m_int[I_TABLES]
    ta = 0
    tw = 0.0
    if tables > 1:
        grid = p[17]
        while ta < tables - 2 and load > grid[ta + 1]:
            ta += 1
        tw = (load - grid[ta]) / (grid[ta + 1] - grid[ta])
        tw = 0.0 if tw < 0.0 else (1.0 if tw > 1.0 else tw)
    n = m_int[I_N]
    samples = m_int[I_SAMPLES]
    slots = m_int[I_SLOTS]
    ncurves = m_int[I_CURVES]
    z1 = m_int[I_Z1]
    jmin = m_int[I_JMIN]
    period = m_int[I_PERIOD]
    pitch = m_real[M_PITCH]
    m = math.floor(theta / pitch)
    x_base = (theta - m * pitch) / m_real[M_DU]
    first_pair = (jmin - int(m)) % period  # the pair in slot 0
    if original:
        shift_warm_start(mesh_cache, slots, m)
    for flank in range(2):
        for j in range(slots):
            c = mesh_cache[flank, j]
            x = x_base + j * n
            if x < 0.0 or x > samples - 1:
                c[C_VALID] = 0.0
                continue
            k = int(x)
            if k > samples - 2:
                k = samples - 2
            # the pair in slot j: gear-1 tooth (pair mod z1); the same teeth meet again every `period` pitches
            pair = first_pair + j
            if pair >= period:
                pair -= period
            tooth = pair % z1 if pair >= z1 else pair
            data = curves[0, flank, pair if ncurves > 1 else 0]
            if data[k, F_FAR] > 0.5:
                c[C_VALID] = 0.0
                continue
            w0, w1, w2, w3 = catmull_rom_weights(x - k)
            km1 = k - 1 if k > 0 else 0
            kp2 = k + 2 if k + 2 < samples else samples - 1
            r0 = data[km1]
            r1 = data[k]
            r2 = data[k + 1]
            r3 = data[kp2]
            gap = w0 * r0[F_GAP] + w1 * r1[F_GAP] + w2 * r2[F_GAP] + w3 * r3[F_GAP]
            if gap > FAR_SKIP_M:
                c[C_VALID] = 0.0
                c[C_FORCE] = 0.0
                continue
            c[C_VALID] = 1.0
            c[C_TOOTH] = tooth
            c[C_GAP] = gap
            for f in range(N_CACHED):
                fi = CACHED_FIELDS[f]
                c[C_FIRST + f] = w0 * r0[fi] + w1 * r1[fi] + w2 * r2[fi] + w3 * r3[fi]
            if tables > 1:
                other = curves[ta + 1, flank, pair if ncurves > 1 else 0]
                low = curves[ta, flank, pair if ncurves > 1 else 0]
                k_low = w0 * low[km1, F_K] + w1 * low[k, F_K] + w2 * low[k + 1, F_K] + w3 * low[kp2, F_K]
                k_high = w0 * other[km1, F_K] + w1 * other[k, F_K] + w2 * other[k + 1, F_K] + w3 * other[kp2, F_K]
                c[C_K] = (1.0 - tw) * k_low + tw * k_high
            if original:
                cd = p[14][flank, pair if ncurves > 1 else 0]
                s0 = cd[km1]
                s1 = cd[k]
                s2 = cd[k + 1]
                s3 = cd[kp2]
                c[C_ALPHA] = w0 * s0[CC_ALPHA] + w1 * s1[CC_ALPHA] + w2 * s2[CC_ALPHA] + w3 * s3[CC_ALPHA]
                c[C_BETA] = w0 * s0[CC_BETA] + w1 * s1[CC_BETA] + w2 * s2[CC_BETA] + w3 * s3[CC_BETA]
                span = 2 * slots - 1
                for f2 in range(2):
                    for j2 in range(slots):
                        fi = CC_FIRST + f2 * span + (j2 - j + slots - 1)
                        c[C_ROW + f2 * slots + j2] = w0 * s0[fi] + w1 * s1[fi] + w2 * s2[fi] + w3 * s3[fi]
            rho1 = w0 * r0[F_RHO1] + w1 * r1[F_RHO1] + w2 * r2[F_RHO1] + w3 * r3[F_RHO1]
            rho2 = w0 * r0[F_RHO2] + w1 * r1[F_RHO2] + w2 * r2[F_RHO2] + w3 * r3[F_RHO2]
            # the curvature radii jump where a contact moves onto a tip rounding;
            # keep the interpolated value positive
            r_eff = rho1 * rho2 / (rho1 + rho2) if rho1 > 0.0 and rho2 > 0.0 else 0.0
            r_eff = r_eff if r_eff > 1e-6 else 1e-6
            c[C_REFF] = r_eff
            # squeeze-film coefficient at the threshold film thickness
            ratio_h = r_eff / (2.0 * m_real[M_HMIN])
            c[C_SQMAX] = m_real[M_SQUEEZE] * ratio_h * math.sqrt(ratio_h)


@njit(cache=True)
def mesh_terms_steady(t, p, mesh_cache):
    """:func:`mesh_terms` of a run at constant torque and speed with the pre-calculated model: omega t.

    The same numbers from a twin without the branches of profiles, torque tables
    and the original model, which cost the hot loop of such runs half its speed.
    """
    m_int, m_real, curves = p[11], p[12], p[13]
    n = m_int[I_N]
    samples = m_int[I_SAMPLES]
    slots = m_int[I_SLOTS]
    ncurves = m_int[I_CURVES]
    z1 = m_int[I_Z1]
    jmin = m_int[I_JMIN]
    period = m_int[I_PERIOD]
    pitch = m_real[M_PITCH]
    theta = m_real[M_OMEGA] * t
    mesh_cache[0, 0, C_OMEGA] = m_real[M_OMEGA]
    mesh_cache[0, 0, C_TORQUE] = m_real[M_TLOAD]
    m = math.floor(theta / pitch)
    x_base = (theta - m * pitch) / m_real[M_DU]
    first_pair = (jmin - int(m)) % period  # the pair in slot 0
    for flank in range(2):
        for j in range(slots):
            c = mesh_cache[flank, j]
            x = x_base + j * n
            if x < 0.0 or x > samples - 1:
                c[C_VALID] = 0.0
                continue
            k = int(x)
            if k > samples - 2:
                k = samples - 2
            # the pair in slot j: gear-1 tooth (pair mod z1); the same teeth meet again every `period` pitches
            pair = first_pair + j
            if pair >= period:
                pair -= period
            tooth = pair % z1 if pair >= z1 else pair
            data = curves[0, flank, pair if ncurves > 1 else 0]
            if data[k, F_FAR] > 0.5:
                c[C_VALID] = 0.0
                continue
            w0, w1, w2, w3 = catmull_rom_weights(x - k)
            km1 = k - 1 if k > 0 else 0
            kp2 = k + 2 if k + 2 < samples else samples - 1
            r0 = data[km1]
            r1 = data[k]
            r2 = data[k + 1]
            r3 = data[kp2]
            gap = w0 * r0[F_GAP] + w1 * r1[F_GAP] + w2 * r2[F_GAP] + w3 * r3[F_GAP]
            if gap > FAR_SKIP_M:
                c[C_VALID] = 0.0
                continue
            c[C_VALID] = 1.0
            c[C_TOOTH] = tooth
            c[C_GAP] = gap
            for f in range(N_CACHED):
                fi = CACHED_FIELDS[f]
                c[C_FIRST + f] = w0 * r0[fi] + w1 * r1[fi] + w2 * r2[fi] + w3 * r3[fi]
            rho1 = w0 * r0[F_RHO1] + w1 * r1[F_RHO1] + w2 * r2[F_RHO1] + w3 * r3[F_RHO1]
            rho2 = w0 * r0[F_RHO2] + w1 * r1[F_RHO2] + w2 * r2[F_RHO2] + w3 * r3[F_RHO2]
            # the curvature radii jump where a contact moves onto a tip rounding;
            # keep the interpolated value positive
            r_eff = rho1 * rho2 / (rho1 + rho2) if rho1 > 0.0 and rho2 > 0.0 else 0.0
            r_eff = r_eff if r_eff > 1e-6 else 1e-6
            c[C_REFF] = r_eff
            # squeeze-film coefficient at the threshold film thickness
            ratio_h = r_eff / (2.0 * m_real[M_HMIN])
            c[C_SQMAX] = m_real[M_SQUEEZE] * ratio_h * math.sqrt(ratio_h)


@njit(cache=True)
def bearing_forces(q, acc, b_int, b_real, balls_cs, housing):
    """Subtract the Hertzian ball forces from acc; write each housing's force (4, 2)."""
    for b in range(b_int.shape[0]):
        ix = b_int[b, 0]
        kh = b_real[b, 0]
        play = b_real[b, 1]
        x = q[ix]
        y = q[ix + 1]
        fx = 0.0
        fy = 0.0
        for j in range(b_int[b, 1]):
            c = balls_cs[b, j, 0]
            sn = balls_cs[b, j, 1]
            d = x * c + y * sn - play - balls_cs[b, j, B_E]
            if d > 0.0:
                f = kh * d * math.sqrt(d)
                fx += f * c
                fy += f * sn
        acc[ix] -= fx
        acc[ix + 1] -= fy
        housing[b, 0] = fx
        housing[b, 1] = fy


@njit(cache=True)
def contact_normal_force(q, qd, c, m_real, original=False):
    """Penetration, normal approach rate, elastic force k max(pen, 0) and squeeze-film force of one slot.

    ``c`` is the slot's cache row. pen = approach - gap, the approach from the
    deviations (gear 1 relative to its kinematic position); the squeeze film
    (seed eq. 2) uses the film thickness -pen, held at the threshold h_min
    in contact. :func:`mesh_forces` writes the same law out in its loop (a
    call there costs a tenth of a run); the energy audit calls this. With
    ``original`` the elastic force is the slot's solved load-sharing force.
    """
    nx, ny, r1, r2 = c[C_NX], c[C_NY], c[C_R1], c[C_R2]
    pen = (q[G1X] - q[G2X]) * nx + (q[G1Y] - q[G2Y]) * ny + r1 * q[G1T] - r2 * q[G2T] - c[C_GAP]
    if pen < -m_real[M_HCUT]:
        return pen, 0.0, 0.0, 0.0
    vn = (qd[G1X] - qd[G2X]) * nx + (qd[G1Y] - qd[G2Y]) * ny + r1 * qd[G1T] - r2 * qd[G2T]
    if original:
        f_el = c[C_FORCE]
    else:
        f_el = c[C_K] * pen if pen > 0.0 else 0.0
    if -pen > m_real[M_HMIN]:  # separated by a film thicker than the threshold
        ratio_h = c[C_REFF] / (-2.0 * pen)
        f_sq = m_real[M_SQUEEZE] * ratio_h * math.sqrt(ratio_h) * vn
    else:
        f_sq = c[C_SQMAX] * vn
    return pen, vn, f_el, f_sq


@njit(cache=True)
def mesh_forces(q, qd, acc, m_int, m_real, mesh_cache, diag, with_diag, work):
    """Add the mesh forces to acc; diag (N_MESH_DIAG + slots) gets the mesh diagnostics."""
    slots = m_int[I_SLOTS]
    omega = mesh_cache[0, 0, C_OMEGA]
    ratio = m_real[M_RATIO]
    mu = m_real[M_FRICTION]
    v0 = m_real[M_V0]
    sq = m_real[M_SQUEEZE]
    hmin = m_real[M_HMIN]
    hcut = m_real[M_HCUT]
    centre = m_real[M_CENTRE]
    dx = q[G1X] - q[G2X]
    dy = q[G1Y] - q[G2Y]
    dvx = qd[G1X] - qd[G2X]
    dvy = qd[G1Y] - qd[G2Y]
    w1 = omega + qd[G1T]
    w2 = -ratio * omega + qd[G2T]
    if with_diag:
        for i in range(diag.shape[0]):
            diag[i] = 0.0
    original = m_int[I_MODEL] == MODEL_ORIGINAL
    if original:
        mesh_contact_forces(q, m_int, m_real, mesh_cache, work)
    for flank in range(2):
        for j in range(slots):
            if mesh_cache[flank, j, C_VALID] == 0.0:
                continue
            nx = mesh_cache[flank, j, C_NX]
            ny = mesh_cache[flank, j, C_NY]
            r1 = mesh_cache[flank, j, C_R1]
            r2 = mesh_cache[flank, j, C_R2]
            # the law of contact_normal_force, written out in the hot loop
            pen = dx * nx + dy * ny + r1 * q[G1T] - r2 * q[G2T] - mesh_cache[flank, j, C_GAP]
            if pen < -hcut:
                continue
            vn = dvx * nx + dvy * ny + r1 * qd[G1T] - r2 * qd[G2T]
            if original:
                f_el = mesh_cache[flank, j, C_FORCE]
            else:
                f_el = mesh_cache[flank, j, C_K] * pen if pen > 0.0 else 0.0
            if -pen > hmin:  # separated by a film thicker than the threshold
                ratio_h = mesh_cache[flank, j, C_REFF] / (-2.0 * pen)
                f_sq = sq * ratio_h * math.sqrt(ratio_h) * vn
            else:
                f_sq = mesh_cache[flank, j, C_SQMAX] * vn
            normal = f_el + f_sq
            # friction (seed eq. 1) on gear 1: -mu F tanh(v_s / v0) t, t = n turned +90 deg
            p1x = mesh_cache[flank, j, C_P1X]
            p1y = mesh_cache[flank, j, C_P1Y]
            p2x = mesh_cache[flank, j, C_P2X]
            p2y = mesh_cache[flank, j, C_P2Y] - centre
            tx = -ny
            ty = nx
            if mu > 0.0 and f_el > 0.0:
                vs = (qd[G1X] - w1 * p1y - qd[G2X] + w2 * p2y) * tx + (qd[G1Y] + w1 * p1x - qd[G2Y] - w2 * p2x) * ty
                ff = -mu * f_el * math.tanh(vs / v0)
            else:
                vs = 0.0
                ff = 0.0
            ffx = ff * tx
            ffy = ff * ty
            acc[G1X] += -normal * nx + ffx
            acc[G1Y] += -normal * ny + ffy
            acc[G1T] += -normal * r1 + (p1x * ffy - p1y * ffx)
            acc[G2X] += normal * nx - ffx
            acc[G2Y] += normal * ny - ffy
            acc[G2T] += normal * r2 - (p2x * ffy - p2y * ffx)
            if not with_diag:
                continue
            if flank == 0:
                diag[0] += f_el
                diag[N_MESH_DIAG + int(mesh_cache[flank, j, C_TOOTH]) % slots] += f_el
            else:
                diag[1] += f_el
            diag[2] += f_sq
            diag[3] += p1x * ffy - p1y * ffx
            diag[4] += -(p2x * ffy - p2y * ffx)
            diag[5] += f_sq * vn - ff * vs


@njit(cache=True)
def mesh_forces_steady(q, qd, acc, m_int, m_real, mesh_cache, diag, with_diag):
    """:func:`mesh_forces` of the pre-calculated model at constant speed (the twin of :func:`mesh_terms_steady`)."""
    slots = m_int[I_SLOTS]
    omega = m_real[M_OMEGA]
    ratio = m_real[M_RATIO]
    mu = m_real[M_FRICTION]
    v0 = m_real[M_V0]
    sq = m_real[M_SQUEEZE]
    hmin = m_real[M_HMIN]
    hcut = m_real[M_HCUT]
    centre = m_real[M_CENTRE]
    dx = q[G1X] - q[G2X]
    dy = q[G1Y] - q[G2Y]
    dvx = qd[G1X] - qd[G2X]
    dvy = qd[G1Y] - qd[G2Y]
    w1 = omega + qd[G1T]
    w2 = -ratio * omega + qd[G2T]
    if with_diag:
        for i in range(diag.shape[0]):
            diag[i] = 0.0
    for flank in range(2):
        for j in range(slots):
            if mesh_cache[flank, j, C_VALID] == 0.0:
                continue
            nx = mesh_cache[flank, j, C_NX]
            ny = mesh_cache[flank, j, C_NY]
            r1 = mesh_cache[flank, j, C_R1]
            r2 = mesh_cache[flank, j, C_R2]
            # the law of contact_normal_force, written out in the hot loop
            pen = dx * nx + dy * ny + r1 * q[G1T] - r2 * q[G2T] - mesh_cache[flank, j, C_GAP]
            if pen < -hcut:
                continue
            vn = dvx * nx + dvy * ny + r1 * qd[G1T] - r2 * qd[G2T]
            f_el = mesh_cache[flank, j, C_K] * pen if pen > 0.0 else 0.0
            if -pen > hmin:  # separated by a film thicker than the threshold
                ratio_h = mesh_cache[flank, j, C_REFF] / (-2.0 * pen)
                f_sq = sq * ratio_h * math.sqrt(ratio_h) * vn
            else:
                f_sq = mesh_cache[flank, j, C_SQMAX] * vn
            normal = f_el + f_sq
            # friction (seed eq. 1) on gear 1: -mu F tanh(v_s / v0) t, t = n turned +90 deg
            p1x = mesh_cache[flank, j, C_P1X]
            p1y = mesh_cache[flank, j, C_P1Y]
            p2x = mesh_cache[flank, j, C_P2X]
            p2y = mesh_cache[flank, j, C_P2Y] - centre
            tx = -ny
            ty = nx
            if mu > 0.0 and f_el > 0.0:
                vs = (qd[G1X] - w1 * p1y - qd[G2X] + w2 * p2y) * tx + (qd[G1Y] + w1 * p1x - qd[G2Y] - w2 * p2x) * ty
                ff = -mu * f_el * math.tanh(vs / v0)
            else:
                vs = 0.0
                ff = 0.0
            ffx = ff * tx
            ffy = ff * ty
            acc[G1X] += -normal * nx + ffx
            acc[G1Y] += -normal * ny + ffy
            acc[G1T] += -normal * r1 + (p1x * ffy - p1y * ffx)
            acc[G2X] += normal * nx - ffx
            acc[G2Y] += normal * ny - ffy
            acc[G2T] += normal * r2 - (p2x * ffy - p2y * ffx)
            if not with_diag:
                continue
            if flank == 0:
                diag[0] += f_el
                diag[N_MESH_DIAG + int(mesh_cache[flank, j, C_TOOTH]) % slots] += f_el
            else:
                diag[1] += f_el
            diag[2] += f_sq
            diag[3] += p1x * ffy - p1y * ffx
            diag[4] += -(p2x * ffy - p2y * ffx)
            diag[5] += f_sq * vn - ff * vs


@njit(cache=True)
def potential_energy(q, p, balls_cs, mesh_cache):
    """Elastic energy of the balls, (2/5) K delta^2.5 (fault terms included), and of the teeth [J].

    The teeth: k pen^2 / 2 (pre-calculated model) or :func:`contact_energy` (original model).
    """
    b_int, b_real, m_int = p[8], p[9], p[11]
    energy = 0.0
    for b in range(b_int.shape[0]):
        ix = b_int[b, 0]
        for j in range(b_int[b, 1]):
            d = q[ix] * balls_cs[b, j, 0] + q[ix + 1] * balls_cs[b, j, 1] - b_real[b, 1] - balls_cs[b, j, B_E]
            if d > 0.0:
                energy += 0.4 * b_real[b, 0] * d * d * math.sqrt(d)
    if m_int[I_MODEL] == MODEL_ORIGINAL:
        return energy + contact_energy(q, m_int, p[12], mesh_cache, p[18])
    dx = q[G1X] - q[G2X]
    dy = q[G1Y] - q[G2Y]
    for flank in range(2):
        for j in range(m_int[I_SLOTS]):
            c = mesh_cache[flank, j]
            if c[C_VALID] == 0.0:
                continue
            pen = dx * c[C_NX] + dy * c[C_NY] + c[C_R1] * q[G1T] - c[C_R2] * q[G2T] - c[C_GAP]
            if pen > 0.0:
                energy += 0.5 * c[C_K] * pen * pen
    return energy


@njit(cache=True)
def rigid_normal_power(q, qd, p, mesh_cache):
    """Power of the normal mesh forces on the nominal rotations, -N omega (r1 + r2 z1/z2) [W].

    Zero on involute contacts (r1 = rb1, r2 = -rb2); the work that the nominal
    motion exchanges with contacts on the tip roundings.
    """
    m_int, m_real = p[11], p[12]
    omega = mesh_cache[0, 0, C_OMEGA]
    ratio = m_real[M_RATIO]
    original = m_int[I_MODEL] == MODEL_ORIGINAL
    if original:
        mesh_contact_forces(q, m_int, m_real, mesh_cache, p[18])
    power = 0.0
    for flank in range(2):
        for j in range(m_int[I_SLOTS]):
            c = mesh_cache[flank, j]
            if c[C_VALID] == 0.0:
                continue
            _, _, f_el, f_sq = contact_normal_force(q, qd, c, m_real, original)
            power -= (f_el + f_sq) * omega * (c[C_R1] + ratio * c[C_R2])
    return power


@njit(cache=True)
def mechanical_energy(y, p, balls_cs, mesh_cache):
    """Kinetic energy of the total motion plus every elastic energy [J]."""
    minv, lin_data, lin_index, lin_pointer, m_real = p[0], p[1], p[5], p[6], p[12]
    omega = mesh_cache[0, 0, C_OMEGA]
    ratio = m_real[M_RATIO]
    energy = potential_energy(y[:N_DOF], p, balls_cs, mesh_cache)
    for i in range(N_DOF):
        nominal = 0.0
        if i % 3 == 2 or i == T_OUT:
            nominal = omega if i < 9 else -ratio * omega
        speed = nominal + y[N_DOF + i]
        energy += 0.5 * speed * speed / minv[i]
        s = 0.0
        for k in range(lin_pointer[i], lin_pointer[i + 1]):
            if lin_index[k] < N_DOF:
                s += lin_data[k] * y[lin_index[k]]
        energy += 0.5 * y[i] * s
    return energy


@njit(cache=True)
def parametric_power(t, y, p, balls_cs, mesh_cache, work_balls, work_mesh):
    """Power the imposed kinematics (cage rotation, mesh-table phase) put into the model [W].

    dE/dt = P_in - P_out - P_dissipated + P_parametric holds for the total
    mechanical energy E: the explicit time derivative of the elastic energy at
    fixed q (central difference) plus :func:`rigid_normal_power`. With a
    varying speed the kinetic energy is that of the total motion, so the
    nominal acceleration's power is part of P_in, P_out and the elastic terms.
    """
    q = y[:N_DOF]
    eps = 1e-7 / max(p[12][M_OMEGA], 1e-9)
    work_mesh[:, :, C_FORCE] = mesh_cache[:, :, C_FORCE]
    work_mesh[0, 0, C_PITCH] = mesh_cache[0, 0, C_PITCH]
    time_terms(t + eps, p, work_balls, work_mesh)
    up = potential_energy(q, p, work_balls, work_mesh)
    time_terms(t - eps, p, work_balls, work_mesh)
    down = potential_energy(q, p, work_balls, work_mesh)
    return (up - down) / (2.0 * eps) + rigid_normal_power(q, y[N_DOF:], p, mesh_cache)


@njit(cache=True)
def rhs_cached(y, dydt, p, balls_cs, mesh_cache, housing, mdiag, with_diag=False):
    """dy/dt (in place) with the time terms already evaluated."""
    minv, lin_data, lin_index, lin_pointer, f_ext = p[0], p[1], p[5], p[6], p[7]
    q = y[:N_DOF]
    qd = y[N_DOF:]
    acc = dydt[N_DOF:]
    for i in range(N_DOF):
        s = f_ext[i]
        for k in range(lin_pointer[i], lin_pointer[i + 1]):
            s -= lin_data[k] * y[lin_index[k]]
        acc[i] = s
        dydt[i] = qd[i]
    m_int = p[11]
    if m_int[I_TORQUE_VARIES] != 0:  # the load torque of the profile instead of the constant one
        acc[T_OUT] += mesh_cache[0, 0, C_TORQUE] - f_ext[T_OUT]
    bearing_forces(q, acc, p[8], p[9], balls_cs, housing)
    mesh_forces(q, qd, acc, m_int, p[12], mesh_cache, mdiag, with_diag, p[18])
    for i in range(N_DOF):
        acc[i] *= minv[i]
    if m_int[I_SPEED_VARIES] != 0:  # inertia of the nominal motion's acceleration
        accel = mesh_cache[0, 0, C_ACCEL]
        ratio = p[12][M_RATIO]
        for i in range(2, N_DOF, 3):
            acc[i] -= accel if i < 9 else -ratio * accel
        acc[T_OUT] += ratio * accel


@njit(cache=True)
def rhs_cached_steady(y, dydt, p, balls_cs, mesh_cache, housing, mdiag, with_diag=False):
    """:func:`rhs_cached` at constant torque and speed (the twin of :func:`mesh_terms_steady`)."""
    minv, lin_data, lin_index, lin_pointer, f_ext = p[0], p[1], p[5], p[6], p[7]
    q = y[:N_DOF]
    qd = y[N_DOF:]
    acc = dydt[N_DOF:]
    for i in range(N_DOF):
        s = f_ext[i]
        for k in range(lin_pointer[i], lin_pointer[i + 1]):
            s -= lin_data[k] * y[lin_index[k]]
        acc[i] = s
        dydt[i] = qd[i]
    bearing_forces(q, acc, p[8], p[9], balls_cs, housing)
    mesh_forces_steady(q, qd, acc, p[11], p[12], mesh_cache, mdiag, with_diag)
    for i in range(N_DOF):
        acc[i] *= minv[i]


@njit(cache=True)
def new_caches(p, count):
    """Work arrays of ``count`` time-term caches."""
    zmax = p[10].shape[1]
    slots = p[11][I_SLOTS]
    return np.zeros((count, 4, zmax, N_BALL_CACHE)), np.zeros((count, 2, slots, C_ROW + 2 * slots))


@njit(cache=True)
def rhs(t, y, dydt, p):
    """dy/dt of the 19-dof model at (t, y), in place (the reference integrator's entry)."""
    balls_cs, mesh_cache = new_caches(p, 1)
    time_terms(t, p, balls_cs[0], mesh_cache[0])
    rhs_cached(y, dydt, p, balls_cs[0], mesh_cache[0], np.zeros((4, 2)), np.zeros(N_MESH_DIAG + p[11][I_SLOTS]))


@njit(cache=True)
def diagnostics(y, p, balls_cs, mesh_cache, out, work, housing, mdiag):
    """Fill one output row: q, dq/dt, housing forces, mesh totals, powers, per-pair forces."""
    rhs_cached(y, work, p, balls_cs, mesh_cache, housing, mdiag, True)
    write_row(y, p, out, housing, mdiag, mesh_cache)


@njit(cache=True)
def write_row(y, p, out, housing, mdiag, mesh_cache):
    """The output row of state y from the housing forces and mesh diagnostics of its rhs."""
    cd, ci, cp, b_int, b_real, m_int, m_real = p[2], p[3], p[4], p[8], p[9], p[11], p[12]
    for i in range(2 * N_DOF):
        out[i] = y[i]
    q = y[:N_DOF]
    qd = y[N_DOF:]
    for b in range(b_int.shape[0]):
        ix = b_int[b, 0]
        c = b_real[b, 4]
        out[D_BEARING + 2 * b] = housing[b, 0] + c * qd[ix]
        out[D_BEARING + 2 * b + 1] = housing[b, 1] + c * qd[ix + 1]
    for i in range(5):
        out[D_MESH + i] = mdiag[i]
    for j in range(m_int[I_SLOTS]):
        out[D_PAIRS + j] = mdiag[N_MESH_DIAG + j]
    omega = mesh_cache[0, 0, C_OMEGA]
    # input: the torque the imposed rotation sends through the coupling, times its speed
    out[D_POWER] = -(m_real[M_KIN] * q[2] + m_real[M_CIN] * qd[2]) * omega
    # output: the load torque absorbs T (ratio omega - dq_out/dt)
    out[D_POWER + 1] = mesh_cache[0, 0, C_TORQUE] * (m_real[M_RATIO] * omega - qd[T_OUT])
    diss = mdiag[5]
    for i in range(N_DOF):
        s = 0.0
        for k in range(cp[i], cp[i + 1]):
            s += cd[k] * qd[ci[k]]
        diss += qd[i] * s
    out[D_POWER + 2] = diss
    out[D_POWER + 3] = 0.0
    out[D_ENERGY] = 0.0


@njit(cache=True)
def _diverged(y, limit_m, limit_rad):
    for i in range(N_DOF):
        v = y[i]
        if not math.isfinite(v) or not math.isfinite(y[N_DOF + i]):
            return True
        lim = limit_rad if (i == T_OUT or i % 3 == 2) else limit_m
        if abs(v) > lim:
            return True
    return False


@njit(cache=True)
def integrate(y, t0, sample_dt, n_samples, substeps, p, out, record, limit_m, limit_rad):
    """Classical RK4 with ``substeps`` equal steps per sample interval (see :func:`_integrate`).

    A run at constant torque and speed with the pre-calculated model goes
    through the steady twins :func:`mesh_terms_steady` and
    :func:`rhs_cached_steady`, every other run through the general functions.
    """
    m_int = p[11]
    steady = (
        m_int[I_SPEED_VARIES] == 0
        and m_int[I_TORQUE_VARIES] == 0
        and m_int[I_MODEL] == MODEL_PRECALCULATED
        and m_int[I_TABLES] == 1
    )
    return _integrate(y, t0, sample_dt, n_samples, substeps, p, out, record, limit_m, limit_rad, steady)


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
    """
    n = y.shape[0]
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    tmp = np.empty(n)
    work = np.empty(n)
    housing = np.zeros((4, 2))
    mdiag = np.zeros(N_MESH_DIAG + p[11][I_SLOTS])
    balls_cs, mesh_cache = new_caches(p, 3)
    audit_balls, audit_mesh = new_caches(p, 1)
    h = sample_dt / substeps
    rot_full = np.zeros_like(balls_cs[0])
    rot_half = np.zeros_like(balls_cs[0])
    faulty = False
    for b in range(p[8].shape[0]):
        if p[8][b, BI_FAULTS] > 0:
            faulty = True
    steady = p[11][I_SPEED_VARIES] == 0
    interval_end = -1.0
    now, mid, end = 0, 1, 2
    time_terms(t0, p, balls_cs[now], mesh_cache[now])
    for s in range(n_samples - 1):
        base = t0 + s * sample_dt
        for sub in range(substeps):
            t = base + sub * h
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
            first = record > 0 and sub == 0
            if fast:
                rhs_cached_steady(y, k1, p, balls_cs[now], mesh_cache[now], housing, mdiag, first)
            else:
                rhs_cached(y, k1, p, balls_cs[now], mesh_cache[now], housing, mdiag, first)
            if first:  # the first stage at a sample is that sample's output
                write_row(y, p, out[s], housing, mdiag, mesh_cache[now])
                if record == 2:
                    out[s, D_POWER + 3] = parametric_power(
                        base, y, p, balls_cs[now], mesh_cache[now], audit_balls[0], audit_mesh[0]
                    )
                    out[s, D_ENERGY] = mechanical_energy(y, p, balls_cs[now], mesh_cache[now])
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
        if _diverged(y, limit_m, limit_rad):
            return s + 1, base + sample_dt
    if record > 0:
        last = t0 + (n_samples - 1) * sample_dt
        diagnostics(y, p, balls_cs[now], mesh_cache[now], out[n_samples - 1], work, housing, mdiag)
        if record == 2:
            out[n_samples - 1, D_POWER + 3] = parametric_power(
                last, y, p, balls_cs[now], mesh_cache[now], audit_balls[0], audit_mesh[0]
            )
            out[n_samples - 1, D_ENERGY] = mechanical_energy(y, p, balls_cs[now], mesh_cache[now])
    return -1, t0 + (n_samples - 1) * sample_dt


# ---------------------------------------------------------------------------
# operating profiles (cmsim.dynamics.profiles): prof = [kind, knots, parameters...]
PK_CONSTANT, PK_RAMP, PK_SINE, PK_RUNUP, PK_TABLE = 0, 1, 2, 3, 4
#: first parameter of a packed profile
PR_FIRST = 2


@njit(cache=True)
def _blend(prof, t):
    """Blend s(t) in [0, 1], its integral from 0 and its rate, of a ramp (linear) or run-up (smoothstep) profile."""
    t0 = prof[PR_FIRST + 2]
    t1 = prof[PR_FIRST + 3]
    d = t1 - t0
    if t < t0:
        return 0.0, 0.0, 0.0
    if t >= t1:
        return 1.0, (0.5 * d if d > 0.0 else 0.0) + (t - t1), 0.0
    x = (t - t0) / d
    if prof[0] == PK_RAMP:
        return x, 0.5 * d * x * x, 1.0 / d
    return x * x * (3.0 - 2.0 * x), d * x * x * x * (1.0 - 0.5 * x), 6.0 * x * (1.0 - x) / d


@njit(cache=True)
def _table_interval(prof, t):
    """Knots n of a table profile and the k with t_k <= t < t_k+1 (-1 before the first; bisection)."""
    n = int(prof[1])
    if t < prof[PR_FIRST]:
        return n, -1
    lo = 0
    hi = n
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if prof[PR_FIRST + mid] <= t:
            lo = mid
        else:
            hi = mid
    return n, lo


@njit(cache=True)
def profile_value(prof, t):
    """Value of a packed operating profile at time t [s] (units of the profile)."""
    kind = prof[0]
    if kind == PK_CONSTANT:
        return prof[PR_FIRST]
    if kind == PK_RAMP or kind == PK_RUNUP:
        s, _, _ = _blend(prof, t)
        return prof[PR_FIRST] + (prof[PR_FIRST + 1] - prof[PR_FIRST]) * s
    if kind == PK_SINE:
        w = 2.0 * math.pi * prof[PR_FIRST + 2]
        return prof[PR_FIRST] + prof[PR_FIRST + 1] * math.sin(w * t + prof[PR_FIRST + 3])
    n, k = _table_interval(prof, t)
    tv = PR_FIRST
    vv = PR_FIRST + n
    if k < 0:
        return prof[vv]
    if k >= n - 1:
        return prof[vv + n - 1]
    x = (t - prof[tv + k]) / (prof[tv + k + 1] - prof[tv + k])
    return prof[vv + k] + (prof[vv + k + 1] - prof[vv + k]) * x


@njit(cache=True)
def profile_integral(prof, t):
    """Integral of a packed profile from 0 to t [units x s], exact for every kind."""
    kind = prof[0]
    if kind == PK_CONSTANT:
        return prof[PR_FIRST] * t
    if kind == PK_RAMP or kind == PK_RUNUP:
        _, r, _ = _blend(prof, t)
        return prof[PR_FIRST] * t + (prof[PR_FIRST + 1] - prof[PR_FIRST]) * r
    if kind == PK_SINE:
        w = 2.0 * math.pi * prof[PR_FIRST + 2]
        phase = prof[PR_FIRST + 3]
        return prof[PR_FIRST] * t - prof[PR_FIRST + 1] / w * (math.cos(w * t + phase) - math.cos(phase))
    n, k = _table_interval(prof, t)
    tv = PR_FIRST
    vv = PR_FIRST + n
    cv = PR_FIRST + 2 * n
    if k < 0:
        return prof[vv] * t
    if k >= n - 1:
        return prof[cv + n - 1] + prof[vv + n - 1] * (t - prof[tv + n - 1])
    dt = t - prof[tv + k]
    slope = (prof[vv + k + 1] - prof[vv + k]) / (prof[tv + k + 1] - prof[tv + k])
    return prof[cv + k] + prof[vv + k] * dt + 0.5 * slope * dt * dt


@njit(cache=True)
def profile_rate(prof, t):
    """Time derivative of a packed profile at t [units / s] (0 at a step)."""
    kind = prof[0]
    if kind == PK_CONSTANT:
        return 0.0
    if kind == PK_RAMP or kind == PK_RUNUP:
        _, _, ds = _blend(prof, t)
        return (prof[PR_FIRST + 1] - prof[PR_FIRST]) * ds
    if kind == PK_SINE:
        w = 2.0 * math.pi * prof[PR_FIRST + 2]
        return prof[PR_FIRST + 1] * w * math.cos(w * t + prof[PR_FIRST + 3])
    n, k = _table_interval(prof, t)
    if k < 0 or k >= n - 1:
        return 0.0
    tv = PR_FIRST
    vv = PR_FIRST + n
    return (prof[vv + k + 1] - prof[vv + k]) / (prof[tv + k + 1] - prof[tv + k])


@njit(cache=True)
def profile_values(prof, times, which):
    """Value (which 0), integral (1) or rate (2) of a packed profile at each time of an array."""
    out = np.empty(times.shape[0])
    for i in range(times.shape[0]):
        if which == 0:
            out[i] = profile_value(prof, times[i])
        elif which == 1:
            out[i] = profile_integral(prof, times[i])
        else:
            out[i] = profile_rate(prof, times[i])
    return out


# ---------------------------------------------------------------------------
# original mesh model: load sharing of the candidate contacts at every evaluation


@njit(cache=True)
def shift_warm_start(mesh_cache, slots, m):
    """Move the cached forces with their pairs: a pair in slot j at pitch count m0 is in slot j + m - m0 at m."""
    old = mesh_cache[0, 0, C_PITCH]
    if old == m:
        return
    d = int(m - old)
    for flank in range(2):
        if d >= slots or -d >= slots:
            for j in range(slots):
                mesh_cache[flank, j, C_FORCE] = 0.0
        elif d > 0:
            for j in range(slots - 1, -1, -1):
                mesh_cache[flank, j, C_FORCE] = mesh_cache[flank, j - d, C_FORCE] if j - d >= 0 else 0.0
        else:
            for j in range(slots):
                mesh_cache[flank, j, C_FORCE] = mesh_cache[flank, j - d, C_FORCE] if j - d < slots else 0.0
    mesh_cache[0, 0, C_PITCH] = m


# work array of the contact solve (p[18], one vector of W_SLOTS blocks of length c = 2 slots, then two c x c
# matrices): approach, alpha, beta, force, room, right-hand side, candidate index, active index; C; Jacobian
W_APPROACH, W_ALPHA, W_BETA, W_FORCE, W_ROOM, W_RHS, W_INDEX, W_ACTIVE = 0, 1, 2, 3, 4, 5, 6, 7
W_SLOTS = 8


def contact_work_size(candidates):
    """Length of the contact solve's work array for up to ``candidates`` contacts."""
    return W_SLOTS * candidates + 2 * candidates * candidates


@njit(cache=True)
def _solve_contacts_work(w, c, n, tol, max_iterations):
    """:func:`solve_contacts` on the work array w (capacity c, n contacts); no allocation (it runs in the rhs)."""
    a0 = W_APPROACH * c
    al = W_ALPHA * c
    be = W_BETA * c
    fo = W_FORCE * c
    ro = W_ROOM * c
    rh = W_RHS * c
    ac = W_ACTIVE * c
    cm = W_SLOTS * c
    ja = cm + c * c
    for it in range(max_iterations):
        entered = False
        for i in range(n):
            s = w[a0 + i]
            for k in range(n):
                s -= w[cm + i * c + k] * w[fo + k]
            w[ro + i] = s
        for i in range(n):
            room = w[ro + i]
            if w[fo + i] <= 0.0 and room > tol:
                f = 2e8 * room
                for _ in range(4):
                    f = room / (w[cm + i * c + i] + w[al + i] - w[be + i] * math.log(f))
                w[fo + i] = f
                entered = True
        if entered:
            continue
        m = 0
        worst = 0.0
        for i in range(n):
            f = w[fo + i]
            if f > 0.0:
                r = w[ro + i] - f * (w[al + i] - w[be + i] * math.log(f))
                w[ac + m] = i
                w[rh + m] = -r
                worst = max(worst, abs(r))
                m += 1
        if m == 0 or worst <= tol:
            return it
        for a in range(m):
            i = int(w[ac + a])
            for b in range(m):
                w[ja + a * c + b] = -w[cm + i * c + int(w[ac + b])]
            w[ja + a * c + a] -= w[al + i] - w[be + i] * (math.log(w[fo + i]) + 1.0)
        # Gaussian elimination with partial pivoting on the m x m Jacobian
        for col in range(m):
            piv = col
            for r in range(col + 1, m):
                if abs(w[ja + r * c + col]) > abs(w[ja + piv * c + col]):
                    piv = r
            if piv != col:
                for k in range(m):
                    tmp = w[ja + col * c + k]
                    w[ja + col * c + k] = w[ja + piv * c + k]
                    w[ja + piv * c + k] = tmp
                tmp = w[rh + col]
                w[rh + col] = w[rh + piv]
                w[rh + piv] = tmp
            inv = 1.0 / w[ja + col * c + col]
            for r in range(col + 1, m):
                f = w[ja + r * c + col] * inv
                if f != 0.0:
                    for k in range(col, m):
                        w[ja + r * c + k] -= f * w[ja + col * c + k]
                    w[rh + r] -= f * w[rh + col]
        for r in range(m - 1, -1, -1):
            acc = w[rh + r]
            for k in range(r + 1, m):
                acc -= w[ja + r * c + k] * w[rh + k]
            w[rh + r] = acc / w[ja + r * c + r]
        for a in range(m):
            i = int(w[ac + a])
            f = w[fo + i] + w[rh + a]
            if f > 0.0:
                w[fo + i] = f
            elif w[ro + i] + w[cm + i * c + i] * w[fo + i] <= 0.0:
                w[fo + i] = 0.0
            else:
                w[fo + i] *= 0.1
    return max_iterations


@njit(cache=True)
def solve_contacts(approach, cmat, alpha, beta, force, n, tol, max_iterations):
    """Load sharing of n candidate contacts for given approaches: forces >= 0 (in place), iterations used.

    Solves the complementarity problem of the seed's quasi-static model (its
    section 3; :mod:`cmsim.contact.load_sharing` with the approach imposed
    instead of the torque):

        r_j = a_j - (C F)_j - F_j (alpha_j - beta_j ln F_j) = 0   where F_j > 0,
        s_j = a_j - (C F)_j <= 0                                 where F_j = 0,

    a_j = delta_j - g_j [m] the approach beyond the unloaded gap, C [m/N] the
    global compliance among the candidates, delta_H = F (alpha - beta ln F)
    the Weber-Banaschek local approach. Newton's method on the active set from
    the forces given (in the kernel the previous step's: one or two
    iterations suffice); a contact whose room s_j > tol [m] at zero force
    enters with the force its own compliance gives, one whose Newton step
    ends at F <= 0 leaves when its room without its own force is <= 0 and is
    otherwise shrunk tenfold. The kernel runs the same iteration on its work
    array (:func:`_solve_contacts_work`); this entry allocates one.
    """
    w = np.zeros(W_SLOTS * n + 2 * n * n)
    for i in range(n):
        w[W_APPROACH * n + i] = approach[i]
        w[W_ALPHA * n + i] = alpha[i]
        w[W_BETA * n + i] = beta[i]
        w[W_FORCE * n + i] = force[i]
        for k in range(n):
            w[W_SLOTS * n + i * n + k] = cmat[i, k]
    it = _solve_contacts_work(w, n, n, tol, max_iterations)
    for i in range(n):
        force[i] = w[W_FORCE * n + i]
    return it


@njit(cache=True)
def mesh_contact_forces(q, m_int, m_real, mesh_cache, w):
    """Solve the original model's load sharing at q; each valid slot's force goes to its C_FORCE.

    w: the work array (p[18]) of capacity 2 slots.
    """
    slots = m_int[I_SLOTS]
    hcut = m_real[M_HCUT]
    c = 2 * slots
    dx = q[G1X] - q[G2X]
    dy = q[G1Y] - q[G2Y]
    n = 0
    for flank in range(2):
        for j in range(slots):
            if mesh_cache[flank, j, C_VALID] == 0.0:
                mesh_cache[flank, j, C_FORCE] = 0.0
                continue
            pen = (
                dx * mesh_cache[flank, j, C_NX]
                + dy * mesh_cache[flank, j, C_NY]
                + mesh_cache[flank, j, C_R1] * q[G1T]
                - mesh_cache[flank, j, C_R2] * q[G2T]
                - mesh_cache[flank, j, C_GAP]
            )
            if pen < -hcut:
                mesh_cache[flank, j, C_FORCE] = 0.0
                continue
            w[W_INDEX * c + n] = flank * slots + j
            w[W_APPROACH * c + n] = pen
            w[W_ALPHA * c + n] = mesh_cache[flank, j, C_ALPHA]
            w[W_BETA * c + n] = mesh_cache[flank, j, C_BETA]
            w[W_FORCE * c + n] = max(0.0, mesh_cache[flank, j, C_FORCE])
            n += 1
    if n == 0:
        return
    cm = W_SLOTS * c
    for a in range(n):
        ia = int(w[W_INDEX * c + a])
        for b in range(n):
            w[cm + a * c + b] = mesh_cache[ia // slots, ia % slots, C_ROW + int(w[W_INDEX * c + b])]
    _solve_contacts_work(w, c, n, CONTACT_TOL_M, CONTACT_MAX_ITERATIONS)
    for a in range(n):
        ia = int(w[W_INDEX * c + a])
        mesh_cache[ia // slots, ia % slots, C_FORCE] = w[W_FORCE * c + a]


@njit(cache=True)
def contact_energy(q, m_int, m_real, mesh_cache, w):
    """Elastic energy [J] of the original model's contacts at q: max over F >= 0 of F.a - W*(F).

    W*(F) = F.C F / 2 + sum_j F_j^2 / 2 (alpha_j - beta_j ln F_j + beta_j / 2) is the
    complementary energy of the global compliance and of the Weber-Banaschek
    law (int_0^F f (alpha - beta ln f) df); the maximum is at the solved forces,
    whose error therefore enters only to second order.
    """
    mesh_contact_forces(q, m_int, m_real, mesh_cache, w)
    slots = m_int[I_SLOTS]
    dx = q[G1X] - q[G2X]
    dy = q[G1Y] - q[G2Y]
    energy = 0.0
    for flank in range(2):
        for j in range(slots):
            c = mesh_cache[flank, j]
            f = c[C_FORCE]
            if c[C_VALID] == 0.0 or f <= 0.0:
                continue
            pen = dx * c[C_NX] + dy * c[C_NY] + c[C_R1] * q[G1T] - c[C_R2] * q[G2T] - c[C_GAP]
            energy += f * pen - 0.5 * f * f * (c[C_ALPHA] - c[C_BETA] * math.log(f) + 0.5 * c[C_BETA])
            for f2 in range(2):
                for j2 in range(slots):
                    g = mesh_cache[f2, j2, C_FORCE]
                    if g > 0.0 and mesh_cache[f2, j2, C_VALID] != 0.0:
                        energy -= 0.5 * f * c[C_ROW + f2 * slots + j2] * g
    return energy
