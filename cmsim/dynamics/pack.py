"""Pack a transmission, a mesh table and a run's options into the kernel's flat arrays."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..faults.bearing import BallDefect, ExtraClearance, RaceDefect, Waviness, defect_depth_m, validate_bearing_faults
from ..geometry.bearing import orders_of_bearing
from ..stiffness.table import MeshTable
from ..units import deg_to_rad, rpm_to_rad_s
from . import _kernels as K
from .assembly import LinearSystem, assemble
from .dofs import BEARING_NODES, N_DOF, THETA_OUT, dof
from .options import RunOptions

__all__ = ["Packed", "ball_slip", "pack_bearing_faults", "pack_parameters", "place_load_zone_defects"]

#: pairs farther apart than this carry neither contact nor noticeable squeeze-film force [m]
SQUEEZE_CUTOFF_M = 50e-6


@dataclass(frozen=True, eq=False)
class Packed:
    """The kernel's parameter tuple and what produced it."""

    params: tuple
    linear: LinearSystem
    table: MeshTable
    slots: int
    line_of_action: np.ndarray  # unit vector from gear 1 into gear 2 on the working side
    base_radius1_m: float
    base_radius2_m: float
    ratio: float  # z1 / z2
    bearing_cage_speed_rad_s: np.ndarray
    mesh_stiffness_guess_n_per_m: float = 0.0  # a start for the static equilibrium
    mesh_model: str = "precalculated"


def _csr(matrix: np.ndarray):
    index, pointer, data = [], [0], []
    for row in matrix:
        nz = np.nonzero(row)[0]
        index.extend(nz)
        data.extend(row[nz])
        pointer.append(len(index))
    return np.asarray(data, float), np.asarray(index, np.int64), np.asarray(pointer, np.int64)


def ball_slip(
    rng: np.random.Generator,
    balls: int,
    sigma_rad: float,
    correlation_s: float,
    span_s: float,
    knots_per_correlation: int = 16,
) -> tuple[np.ndarray, float]:
    """Random sliding of each ball against its cage: stationary Ornstein-Uhlenbeck angles.

    s_{k+1} = a s_k + sqrt(1 - a^2) sigma xi_k, a = exp(-dt / tau), s_0 ~ N(0, sigma^2):
    zero mean, standard deviation sigma [rad], correlation exp(-|t| / tau).
    Returns the angles (balls, knots) and the knot spacing dt [s].
    """
    dt = correlation_s / knots_per_correlation
    knots = int(math.ceil(span_s / dt)) + 2
    if sigma_rad == 0.0:
        return np.zeros((balls, 2)), dt
    a = math.exp(-dt / correlation_s)
    xi = rng.standard_normal((balls, knots))
    s = np.empty((balls, knots))
    s[:, 0] = sigma_rad * xi[:, 0]
    b = math.sqrt(1.0 - a * a) * sigma_rad
    for k in range(1, knots):
        s[:, k] = a * s[:, k - 1] + b * xi[:, k]
    return s, dt


def pack_bearing_faults(transmission, options: RunOptions) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The faults of ``options.bearing_faults`` as kernel columns (layout in :mod:`cmsim.dynamics._kernels`).

    Returns the bearing_int columns from BI_FAULTS on (4, 1 + 2 F), the
    bearing_real columns from BR_FIRST on (4, FAULT_REAL F) and the extra
    radial play of each bearing (4,) [m], F the most faults on one bearing
    (extra clearance is not a fault term: it is added to the play). An
    outer-race defect without an angle gets NaN and the load-zone flag in its
    ball column: :func:`place_load_zone_defects` gives it its angle.
    """
    faults = validate_bearing_faults(options.bearing_faults, transmission)
    omega = options.speed_rad_s
    ratio = transmission.gear1.teeth / transmission.gear2.teeth
    play = np.zeros(4)
    terms: list[list[tuple[int, int, tuple[float, float, float, float]]]] = [[] for _ in BEARING_NODES]
    for fault in faults:
        b = BEARING_NODES.index(fault.bearing)
        brg = transmission.bearings[fault.bearing]
        shaft_speed = omega if fault.bearing[0] == "1" else -ratio * omega
        if isinstance(fault, ExtraClearance):
            play[b] += fault.clearance_m
            continue
        if isinstance(fault, RaceDefect):
            radius = 0.5 * (brg.outer_race_diameter_m if fault.race == "outer" else brg.inner_race_diameter_m)
            load_zone = fault.race == "outer" and fault.angle_deg is None
            angle = math.nan if load_zone else deg_to_rad(fault.angle_deg or 0.0)
            rate = 0.0 if fault.race == "outer" else shaft_speed
            depth = defect_depth_m(fault.width_m, fault.depth_m, brg.ball_diameter_m)
            terms[b].append((K.FK_RACE_DEFECT, int(load_zone), (angle, rate, 0.5 * fault.width_m / radius, depth)))
        elif isinstance(fault, BallDefect):
            spin = orders_of_bearing(brg, options.cage_slip_mean).bsf * abs(shaft_speed)
            depth = defect_depth_m(fault.width_m, fault.depth_m, brg.ball_diameter_m)
            terms[b].append((K.FK_BALL_DEFECT, fault.ball, (0.0, spin, fault.width_m / brg.ball_diameter_m, depth)))
        elif isinstance(fault, Waviness):
            rate = 0.0 if fault.race == "outer" else shaft_speed
            terms[b].append(
                (K.FK_WAVINESS, 0, (deg_to_rad(fault.phase_deg), rate, float(fault.order), fault.amplitude_m))
            )
    most = max(len(t) for t in terms)
    f_int = np.zeros((4, 1 + 2 * most), np.int64)
    f_real = np.zeros((4, K.FAULT_REAL * most))
    for b, bearing_terms in enumerate(terms):
        f_int[b, 0] = len(bearing_terms)
        for f, (kind, ball, values) in enumerate(bearing_terms):
            f_int[b, 1 + 2 * f : 3 + 2 * f] = (kind, ball)
            f_real[b, K.FAULT_REAL * f : K.FAULT_REAL * (f + 1)] = values
    return f_int, f_real, play


def place_load_zone_defects(packed: Packed, solve) -> bool:
    """Put each outer-race defect that follows the load zone at the direction of its bearing's static load.

    ``solve(packed)`` returns the static deviations q (the static
    equilibrium); it is called once with the fault terms switched off. The
    direction of a bearing node's deviation (x, y) is where its balls are
    compressed most. Returns whether any defect was placed.
    """
    b_int, b_real = packed.params[8], packed.params[9]
    slots = [
        (b, f)
        for b in range(4)
        for f in range(b_int[b, K.BI_FAULTS])
        if b_int[b, K.BI_FIRST + 2 * f] == K.FK_RACE_DEFECT and b_int[b, K.BI_FIRST + 2 * f + 1] == 1
    ]
    if not slots:
        return False
    counts = b_int[:, K.BI_FAULTS].copy()
    try:
        b_int[:, K.BI_FAULTS] = 0
        q = solve(packed)
    finally:
        b_int[:, K.BI_FAULTS] = counts
    for b, f in slots:
        ix = b_int[b, 0]
        b_real[b, K.BR_FIRST + K.FAULT_REAL * f] = math.atan2(q[ix + 1], q[ix])
    return True


def pack_profiles(options: RunOptions) -> tuple[np.ndarray, np.ndarray]:
    """The packed load-torque [N m] and input-speed [rad/s] profiles of a run (constant ones when None)."""
    torque = (
        options.torque_profile.packed()
        if options.torque_profile is not None
        else np.array([K.PK_CONSTANT, 0.0, options.torque_nm])
    )
    speed = (
        options.speed_profile.packed(rpm_to_rad_s(1.0))
        if options.speed_profile is not None
        else np.array([K.PK_CONSTANT, 0.0, options.speed_rad_s])
    )
    return np.ascontiguousarray(torque, dtype=float), np.ascontiguousarray(speed, dtype=float)


def pack_parameters(
    transmission,
    table: MeshTable | None,
    options: RunOptions,
    seed,
    pair_geometry,
    *,
    tables: list | None = None,
    compliance=None,
) -> Packed:
    """All kernel arrays for one run (see :mod:`cmsim.dynamics._kernels` for the layout).

    ``seed`` (an int, a sequence of ints or a SeedSequence) gives two
    independent streams: the cage phases of the four bearings, and the ball
    slip, so that changing the slip leaves the phases as they were.

    ``tables``: (load torque [N m], MeshTable) pairs, ascending, for a varying
    torque with the pre-calculated model (``table`` is then the first);
    ``compliance``: the :class:`~cmsim.stiffness.compliance_table.ComplianceTable`
    of the original model (its geometric table replaces ``table``).
    """
    if compliance is not None:
        table = compliance.mesh
    phase_seq, slip_seq = (
        np.random.SeedSequence(seed).spawn(2) if not isinstance(seed, np.random.SeedSequence) else seed.spawn(2)
    )
    phase_rng, slip_rng = np.random.default_rng(phase_seq), np.random.default_rng(slip_seq)
    lin = assemble(transmission)
    omega = options.speed_rad_s
    z1, z2 = transmission.gear1.teeth, transmission.gear2.teeth
    ratio = z1 / z2
    f_ext = np.zeros(N_DOF)
    f_ext[THETA_OUT] = options.torque_nm  # the load opposes the output's (negative) rotation
    cd, ci, cp = _csr(lin.damping)
    # bearings
    zmax = max(transmission.bearings[n].balls for n in BEARING_NODES)
    f_int, f_real, extra_play = pack_bearing_faults(transmission, options)
    b_int = np.zeros((4, K.BI_FAULTS + f_int.shape[1]), np.int64)
    b_real = np.zeros((4, K.BR_FIRST + f_real.shape[1]))
    b_int[:, K.BI_FAULTS :] = f_int
    b_real[:, K.BR_FIRST :] = f_real
    torque_prof, speed_prof = pack_profiles(options)
    span = options.settle_s + options.duration_s + 1.0 / options.sample_rate_hz
    if options.speed_profile is not None:  # the kinematic angles run on tau = Phi(t) / omega_ref
        span = max(float(K.profile_integral(speed_prof, span)) / omega, 1.0 / options.sample_rate_hz)
    slips, slip_dt = [], None
    cage_speeds = np.zeros(4)
    for b, node in enumerate(BEARING_NODES):
        brg = transmission.bearings[node]
        shaft_speed = omega if node[0] == "1" else -ratio * omega
        ftf = orders_of_bearing(brg, options.cage_slip_mean).ftf
        cage_speed = ftf * shaft_speed
        cage_speeds[b] = cage_speed
        b_int[b, :2] = (dof(node, "x"), brg.balls)
        phase = phase_rng.uniform(0.0, 2.0 * math.pi / brg.balls)
        b_real[b, : K.BR_FIRST] = (
            brg.contact_stiffness_n_per_m1_5,
            brg.radial_play_m + extra_play[b],
            cage_speed,
            phase,
            brg.damping_n_s_per_m,
            math.cos(2.0 * math.pi / brg.balls),
            math.sin(2.0 * math.pi / brg.balls),
        )
        tau = options.cage_slip_correlation_s or 2.0 * math.pi / abs(cage_speed)
        s, dt = ball_slip(slip_rng, brg.balls, options.cage_slip * 2.0 * math.pi / brg.balls, tau, span)
        slips.append((s, dt))
    # one knot spacing for all bearings: the smallest, each process resampled onto it
    slip_dt = min(dt for _, dt in slips)
    knots = max(int(math.ceil(span / slip_dt)) + 2, 2)
    slip = np.zeros((4, zmax, knots))
    grid = np.arange(knots) * slip_dt
    for b, (s, dt) in enumerate(slips):
        t_own = np.arange(s.shape[1]) * dt
        for j in range(s.shape[0]):
            slip[b, j] = np.interp(grid, t_own, s[j])
    # mesh
    alpha = pair_geometry.working_pressure_angle_rad
    loa = np.array([-math.cos(alpha), math.sin(alpha)])
    n = table.positions_per_pitch
    samples = table.curves.shape[-1]
    if samples < 4 or samples % n:
        raise ValueError("a mesh table needs whole periods of at least 4 samples")
    period = z1 if table.curves.shape[1] == 1 else table.curves.shape[1]
    m_int = np.array(
        [
            n,
            samples,
            samples // n,
            table.curves.shape[1],
            z1,
            table.first_sample // n,
            period,
            K.MODEL_ORIGINAL if compliance is not None else K.MODEL_PRECALCULATED,
            int(options.torque_profile is not None),
            int(options.speed_profile is not None),
            len(tables) if tables else 1,
        ],
        np.int64,
    )
    m_real = np.zeros(K.N_MESH_REAL)
    face = min(transmission.gear1.face_width_m, transmission.gear2.face_width_m)
    m_real[K.M_OMEGA] = omega
    m_real[K.M_DU] = table.step_rad
    m_real[K.M_PITCH] = table.pitch_rad
    m_real[K.M_RATIO] = ratio
    m_real[K.M_FRICTION] = options.friction_of(transmission)
    m_real[K.M_V0] = options.friction_threshold_m_s
    m_real[K.M_SQUEEZE] = 12.0 * math.pi * transmission.oil_viscosity_pa_s * face
    m_real[K.M_HMIN] = options.film_thickness_min_m
    m_real[K.M_CENTRE] = pair_geometry.center_distance_m
    m_real[K.M_RB1] = pair_geometry.tooth1.base_radius_m
    m_real[K.M_RB2] = pair_geometry.tooth2.base_radius_m
    m_real[K.M_LOAX], m_real[K.M_LOAY] = loa
    m_real[K.M_HCUT] = SQUEEZE_CUTOFF_M
    m_real[K.M_SLIP_DT] = slip_dt
    m_real[K.M_TLOAD] = options.torque_nm
    m_real[K.M_KIN] = transmission.input_coupling.torsion_stiffness_n_m_per_rad
    m_real[K.M_CIN] = transmission.input_coupling.torsion_damping_n_m_s_per_rad
    curves = np.swapaxes(table.curves[:, :, : K.N_FIELDS_USED, :], 2, 3)
    far = curves[..., 1] > K.FAR_SKIP_M  # gap field
    pad = np.concatenate([far[..., :1], far, far[..., -1:], far[..., -1:]], axis=-1)
    far_all = pad[..., :-3] & pad[..., 1:-2] & pad[..., 2:-1] & pad[..., 3:]
    curves = np.concatenate([curves, far_all[..., None].astype(float)], axis=-1)
    grid = np.array([options.torque_nm])
    if tables:
        grid = np.array([t for t, _ in tables], dtype=float)
        stack = np.repeat(curves[None], len(tables), axis=0)
        for i, (_, tab) in enumerate(tables):
            stack[i, ..., K.F_K] = tab.curves[:, :, K.F_K, :]
            stack[i, ..., K.F_EGAP] = tab.curves[:, :, K.F_EGAP, :]
        curves = stack
    else:
        curves = curves[None]
    curves = np.ascontiguousarray(curves)
    if compliance is not None:
        ccurves = np.ascontiguousarray(np.swapaxes(compliance.curves, 2, 3))
        guess = 1.6 * compliance.single_pair_stiffness_n_per_m(
            options.torque_nm * ratio / pair_geometry.tooth1.base_radius_m
        )
    else:
        ccurves = np.zeros((2, 1, 1, 1))
        guess = table.mesh_stiffness_mean_n_per_m
    ld, li, lp = _csr(np.hstack([lin.stiffness, lin.damping]))
    params = (
        1.0 / lin.mass,
        ld,
        cd,
        ci,
        cp,
        li,
        lp,
        f_ext,
        b_int,
        b_real,
        slip,
        m_int,
        m_real,
        curves,
        ccurves,
        torque_prof,
        speed_prof,
        np.ascontiguousarray(grid),
        np.zeros(K.contact_work_size(2 * int(m_int[K.I_SLOTS]))),
    )
    return Packed(
        params=params,
        linear=lin,
        table=table,
        slots=int(m_int[K.I_SLOTS]),
        line_of_action=loa,
        base_radius1_m=pair_geometry.tooth1.base_radius_m,
        base_radius2_m=pair_geometry.tooth2.base_radius_m,
        ratio=ratio,
        bearing_cage_speed_rad_s=cage_speeds,
        mesh_stiffness_guess_n_per_m=float(guess),
        mesh_model="original" if compliance is not None else "precalculated",
    )
