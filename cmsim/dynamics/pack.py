"""Pack a transmission, a mesh table and a run's options into the kernel's flat arrays."""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from ..faults.bearing import (
    BallDefect,
    ExtraClearance,
    RaceDefect,
    Waviness,
    defect_depth_m,
    edge_impact,
    validate_bearing_faults,
)
from ..geometry.bearing import orders_of_bearing
from ..stiffness.table import MeshTable
from ..units import deg_to_rad, rpm_to_rad_s
from . import _kernels as K
from .assembly import LinearSystem, assemble
from .dofs import BEARING_NODES, GEAR_NODES, INPUT_NODE, paper_layout
from .drive_pack import pack_load_law
from .options import RunOptions
from .shaft_pack import pack_shaft_faults

__all__ = [
    "BearingSite",
    "MeshInput",
    "Packed",
    "PackedMesh",
    "bearing_sites",
    "pack_model",
    "RowLayout",
    "ball_slip",
    "pack_bearing_faults",
    "pack_parameters",
    "place_load_zone_defects",
    "row_layout",
    "stack_padded",
]

#: pairs farther apart than this carry neither contact nor noticeable squeeze-film force [m]
SQUEEZE_CUTOFF_M = 50e-6


@dataclass(frozen=True)
class RowLayout:
    """Where the parts of the kernel's output row start: after q and dq/dt (2 n), the housing forces
    (fx, fy) of each bearing, the mesh totals, the powers (input, output, dissipated, parametric), the
    mechanical energy, the work of the imposed jumps, the working force of each pair slot; ``width``."""

    bearing: int
    mesh: int
    power: int
    energy: int
    jump: int
    pairs: int
    width: int

    def packed(self) -> np.ndarray:
        """The layout as the kernel's ``p.rows`` (the R_* order)."""
        return np.array([self.bearing, self.mesh, self.power, self.energy, self.jump, self.pairs, self.width], np.int64)


def row_layout(dofs: int, bearings: int, slots) -> RowLayout:
    """The output row of a model of ``dofs`` dofs, ``bearings`` bearings and meshes of ``slots`` pair slots
    (a sequence, one count per mesh): the mesh totals N_MESH_OUT per mesh, the pair forces mesh after mesh."""
    counts = [int(s) for s in np.atleast_1d(slots)]
    bearing = 2 * dofs
    mesh = bearing + 2 * bearings
    power = mesh + K.N_MESH_OUT * len(counts)
    energy = power + 4
    jump = energy + 1
    pairs = jump + 1
    return RowLayout(bearing, mesh, power, energy, jump, pairs, pairs + sum(counts))


def stack_padded(arrays) -> np.ndarray:
    """Arrays of one rank stacked on a new leading axis, each padded with zeros to the largest extent
    along every axis (the meshes' curves: each mesh's own counts are in its ints)."""
    shape = tuple(max(a.shape[k] for a in arrays) for k in range(arrays[0].ndim))
    out = np.zeros((len(arrays), *shape), dtype=arrays[0].dtype)
    for i, a in enumerate(arrays):
        out[(i, *(slice(0, n) for n in a.shape))] = a
    return out


@dataclass(frozen=True)
class BearingSite:
    """A bearing of the model: its name (a fault's ``bearing``), its node, the bearing, and its shaft's
    nominal speed over the input speed [-]."""

    name: str
    node: str
    bearing: object
    speed_factor: float


@dataclass(frozen=True, eq=False)
class Packed:
    """The kernel's parameters (:class:`~cmsim.dynamics._layout.Params`) and what produced them.

    ``layout``: the dof layout they were packed from (names, ``index(node, component)``, rotation,
    lateral, speed_factor, shaft_of); ``row``: the output row's layout; ``bearing_nodes``: the name of
    each bearing, in the order of the bearing rows; ``meshes``: each mesh's :class:`PackedMesh`, in the
    order of the mesh rows (``table``, ``slots``, ``line_of_action``, the base radii and ``ratio`` are
    the first's).
    """

    params: K.Params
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
    layout: object = None
    row: RowLayout | None = None
    bearing_nodes: tuple[str, ...] = BEARING_NODES
    meshes: tuple[PackedMesh, ...] = ()
    names: object = None  # a drivetrain's channel naming (cmsim.dynamics.trains.TrainNames); None: the seed's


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


def bearing_sites(transmission, layout) -> tuple[BearingSite, ...]:
    """The four bearings of the seed's transmission as sites (named by their nodes, in BEARING_NODES order)."""
    return tuple(
        BearingSite(node, node, transmission.bearings[node], float(layout.speed_factor[layout.index(node, "theta")]))
        for node in BEARING_NODES
    )


def pack_bearing_faults(
    transmission, options: RunOptions, layout=None, sites: tuple[BearingSite, ...] | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The faults of ``options.bearing_faults`` as kernel columns (layout in :mod:`cmsim.dynamics._kernels`).

    Returns the bearing_int columns from BI_FAULTS on (B, 1 + 2 F), the
    bearing_real columns from BR_FIRST on (B, FAULT_REAL F) and the extra
    radial play of each bearing (B,) [m], F the most faults on one bearing
    (extra clearance is not a fault term: it is added to the play). An
    outer-race defect without an angle gets NaN and the load-zone flag in its
    ball column: :func:`place_load_zone_defects` gives it its angle.
    ``sites``: the bearings in the order of their rows (default: the seed's four, :func:`bearing_sites`);
    a fault's ``bearing`` names one of them.
    """
    if sites is None:
        sites = bearing_sites(transmission, paper_layout(transmission) if layout is None else layout)
    names = [site.name for site in sites]
    faults = validate_bearing_faults(
        options.bearing_faults, SimpleNamespace(bearings=dict(zip(names, (s.bearing for s in sites), strict=True)))
    )
    omega = options.speed_rad_s
    play = np.zeros(len(sites))
    terms: list[list[tuple[int, int, tuple[float, float, float, float]]]] = [[] for _ in sites]
    for fault in faults:
        b = names.index(fault.bearing)
        brg = sites[b].bearing
        shaft_speed = sites[b].speed_factor * omega
        if isinstance(fault, ExtraClearance):
            play[b] += fault.clearance_m
            continue
        if isinstance(fault, RaceDefect):
            radius = 0.5 * (brg.outer_race_diameter_m if fault.race == "outer" else brg.inner_race_diameter_m)
            load_zone = fault.race == "outer" and fault.angle_deg is None
            angle = math.nan if load_zone else deg_to_rad(fault.angle_deg or 0.0)
            rate = 0.0 if fault.race == "outer" else shaft_speed
            depth = defect_depth_m(fault.width_m, fault.depth_m, brg.ball_diameter_m)
            edge = (0.0,) * 5
            if fault.profile == "edged":
                cage = orders_of_bearing(brg, options.cage_slip_mean).ftf * shaft_speed
                hit = edge_impact(fault.width_m, fault.depth_m, brg.ball_diameter_m, 2.0 * radius, cage - rate)
                edge = (0.5 * brg.ball_diameter_m, radius, hit.offset_rad, hit.impulse_n_s, hit.duration_s)
            half = 0.5 * fault.width_m / radius
            terms[b].append((K.FK_RACE_DEFECT, int(load_zone), (angle, rate, half, depth, *edge)))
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
    f_int = np.zeros((len(sites), 1 + 2 * most), np.int64)
    f_real = np.zeros((len(sites), K.FAULT_REAL * most))
    for b, bearing_terms in enumerate(terms):
        f_int[b, 0] = len(bearing_terms)
        for f, (kind, ball, values) in enumerate(bearing_terms):
            f_int[b, 1 + 2 * f : 3 + 2 * f] = (kind, ball)
            f_real[b, K.FAULT_REAL * f : K.FAULT_REAL * f + len(values)] = values
    return f_int, f_real, play


def place_load_zone_defects(packed: Packed, solve) -> bool:
    """Put each outer-race defect that follows the load zone at the direction of its bearing's static load.

    ``solve(packed)`` returns the static deviations q (the static
    equilibrium); it is called once with the fault terms switched off. The
    direction of a bearing node's deviation (x, y) is where its balls are
    compressed most. Returns whether any defect was placed.
    """
    b_int, b_real = packed.params.bearings.ints, packed.params.bearings.reals
    slots = [
        (b, f)
        for b in range(b_int.shape[0])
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
        ix = b_int[b, K.BI_DOF]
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


def curves_in_kernel_frame(curves: np.ndarray, cos: float, sin: float, hand: float) -> np.ndarray:
    """A mesh's pair curves (..., samples, fields) with their vectors in the kernel's frame.

    The table is in the mesh's own frame (driver at the origin turning
    positively, the driven gear's centre at (0, centre_m)); the kernel's frame
    is that one mirrored (x -> -x) when ``hand`` is -1 (a driver turning
    negatively) and turned by the line of centres (cos, sin). Normals and
    contact points (both from the driver's centre) turn as R diag(hand, 1) v;
    lever arms, moments, change sign under the mirror. Every map is linear
    and the interpolation's weights sum to 1, so turning the samples once
    here equals turning every interpolated value (the kernel then measures
    point 2 from the driven gear's centre, R (0, a)).

    Parameters
    ----------
    curves : numpy.ndarray
        Pair curves, the fields of :mod:`cmsim.stiffness.table` last [SI].
    cos, sin : float
        Direction of the mesh frame's +y in the kernel's frame, turned from the kernel's +y [-].
    hand : float
        +1, or -1 for a mirrored frame.

    Returns
    -------
    numpy.ndarray
        A turned copy.
    """
    out = np.array(curves, dtype=float, copy=True)
    rot = np.array([[cos, -sin], [sin, cos]])
    for fx, fy in ((K.F_NX, K.F_NY), (K.F_P1X, K.F_P1Y), (K.F_P2X, K.F_P2Y)):
        v = np.stack([hand * curves[..., fx], curves[..., fy]], axis=-1)
        turned = v @ rot.T
        out[..., fx], out[..., fy] = turned[..., 0], turned[..., 1]
    out[..., K.F_R1] = hand * curves[..., K.F_R1]
    out[..., K.F_R2] = hand * curves[..., K.F_R2]
    return out


@dataclass(frozen=True)
class MeshInput:
    """What one mesh row is packed from: its pair (a one-stage ``Transmission``: gear1 the driver, gear2 the
    driven gear), the pair's geometry, its table (or tables across a varying torque, or the compliance
    table of the original model), the torque on its driver [N m] at the run's load torque, its gears'
    six dofs, the orientation of its frame, its table angle at t = 0 (its phase) and its name and gears' names."""

    pair: object
    geometry: object
    table: MeshTable | None
    tables: list | None = None
    compliance: object = None
    driver_torque_nm: float = 0.0
    dofs: tuple[int, ...] = ()
    cos: float = 1.0
    sin: float = 0.0
    hand: float = 1.0
    phase_rad: float = 0.0
    name: str = "m1"
    driver: str = "g1"
    driven: str = "g2"


@dataclass(frozen=True, eq=False)
class PackedMesh:
    """One packed mesh: its name and gears, its table, pair slots, working line of action in the kernel's
    frame (unit vector from the driver into the driven gear), base radii [m], tooth ratio z_driver /
    z_driven, handedness, gear dofs and the stiffness that starts the static equilibrium [N/m]."""

    name: str
    driver: str
    driven: str
    table: MeshTable
    slots: int
    line_of_action: np.ndarray
    base_radius1_m: float
    base_radius2_m: float
    ratio: float
    hand: float
    dofs: tuple[int, ...]
    stiffness_guess_n_per_m: float
    driver_teeth: int


def _streams(seed) -> tuple[np.random.Generator, np.random.Generator]:
    """Two independent streams of a run's seed: the cage phases, and the ball slip."""
    phase_seq, slip_seq = (
        np.random.SeedSequence(seed).spawn(2) if not isinstance(seed, np.random.SeedSequence) else seed.spawn(2)
    )
    return np.random.default_rng(phase_seq), np.random.default_rng(slip_seq)


def _slip_span_s(options: RunOptions, omega: float, speed_prof: np.ndarray) -> float:
    """The time the ball-slip processes must cover [s] (on tau = Phi(t) / omega_ref under a speed profile)."""
    span = options.settle_s + options.duration_s + 1.0 / options.sample_rate_hz
    if options.speed_profile is not None:
        span = max(float(K.profile_integral(speed_prof, span)) / omega, 1.0 / options.sample_rate_hz)
    return span


def _pack_bearings(transmission, sites, layout, options: RunOptions, phase_rng, slip_rng, span: float):
    """The bearing group (ints, reals, slip angles), the slip knots' spacing [s] and the cage speeds [rad/s]."""
    omega = options.speed_rad_s
    n_bearings = len(sites)
    zmax = max(site.bearing.balls for site in sites)
    f_int, f_real, extra_play = pack_bearing_faults(transmission, options, layout, sites)
    b_int = np.zeros((n_bearings, K.BI_FAULTS + f_int.shape[1]), np.int64)
    b_real = np.zeros((n_bearings, K.BR_FIRST + f_real.shape[1]))
    b_int[:, K.BI_FAULTS :] = f_int
    b_real[:, K.BR_FIRST :] = f_real
    slips = []
    cage_speeds = np.zeros(n_bearings)
    for b, site in enumerate(sites):
        brg = site.bearing
        shaft_speed = site.speed_factor * omega
        ftf = orders_of_bearing(brg, options.cage_slip_mean).ftf
        cage_speed = ftf * shaft_speed
        cage_speeds[b] = cage_speed
        b_int[b, K.BI_DOF] = layout.index(site.node, "x")
        b_int[b, K.BI_BALLS] = brg.balls
        b_real[b, K.BR_HERTZ] = brg.contact_stiffness_n_per_m1_5
        b_real[b, K.BR_PLAY] = brg.radial_play_m + extra_play[b]
        b_real[b, K.BR_CAGE_SPEED] = cage_speed
        b_real[b, K.BR_CAGE_PHASE] = phase_rng.uniform(0.0, 2.0 * math.pi / brg.balls)
        b_real[b, K.BR_DAMPING] = brg.damping_n_s_per_m
        b_real[b, K.BR_STEP_COS] = math.cos(2.0 * math.pi / brg.balls)
        b_real[b, K.BR_STEP_SIN] = math.sin(2.0 * math.pi / brg.balls)
        tau = options.cage_slip_correlation_s or 2.0 * math.pi / abs(cage_speed)
        s, dt = ball_slip(slip_rng, brg.balls, options.cage_slip * 2.0 * math.pi / brg.balls, tau, span)
        slips.append((s, dt))
    # one knot spacing for all bearings: the smallest, each process resampled onto it
    slip_dt = min(dt for _, dt in slips)
    knots = max(int(math.ceil(span / slip_dt)) + 2, 2)
    slip = np.zeros((n_bearings, zmax, knots))
    grid = np.arange(knots) * slip_dt
    for b, (s, dt) in enumerate(slips):
        t_own = np.arange(s.shape[1]) * dt
        for j in range(s.shape[0]):
            slip[b, j] = np.interp(grid, t_own, s[j])
    return K.Bearings(ints=b_int, reals=b_real, slip=slip), slip_dt, cage_speeds


def _pack_mesh(mesh: MeshInput, options: RunOptions):
    """One mesh row: its ints, reals, table curves (T, 2, Q, S, fields) in the kernel's frame, the original
    model's compliance curves, and its :class:`PackedMesh`."""
    pair, geometry, table, tables, compliance = mesh.pair, mesh.geometry, mesh.table, mesh.tables, mesh.compliance
    if compliance is not None:
        table = compliance.mesh
    z1, z2 = pair.gear1.teeth, pair.gear2.teeth
    ratio = z1 / z2
    alpha = geometry.working_pressure_angle_rad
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
        ],
        np.int64,
    )
    m_real = np.zeros(K.N_MESH_REAL)
    face = min(pair.gear1.face_width_m, pair.gear2.face_width_m)
    m_real[K.M_DU] = table.step_rad
    m_real[K.M_PITCH] = table.pitch_rad
    m_real[K.M_RATIO] = ratio
    m_real[K.M_FRICTION] = options.friction_of(pair)
    m_real[K.M_V0] = options.friction_threshold_m_s
    m_real[K.M_SQUEEZE] = 12.0 * math.pi * pair.oil_viscosity_pa_s * face
    m_real[K.M_HMIN] = options.film_thickness_min_m
    m_real[K.M_CENTRE] = geometry.center_distance_m
    m_real[K.M_RB1] = geometry.tooth1.base_radius_m
    m_real[K.M_RB2] = geometry.tooth2.base_radius_m
    m_real[K.M_LOAX], m_real[K.M_LOAY] = loa
    m_real[K.M_HCUT] = SQUEEZE_CUTOFF_M
    m_real[K.M_COS], m_real[K.M_SIN], m_real[K.M_HAND] = mesh.cos, mesh.sin, mesh.hand
    m_real[K.M_PHASE] = mesh.phase_rad
    curves = np.swapaxes(table.curves[:, :, : K.N_FIELDS_USED, :], 2, 3)
    far = curves[..., 1] > K.FAR_SKIP_M  # gap field
    pad = np.concatenate([far[..., :1], far, far[..., -1:], far[..., -1:]], axis=-1)
    far_all = pad[..., :-3] & pad[..., 1:-2] & pad[..., 2:-1] & pad[..., 3:]
    curves = np.concatenate([curves, far_all[..., None].astype(float)], axis=-1)
    curves = curves_in_kernel_frame(curves, m_real[K.M_COS], m_real[K.M_SIN], m_real[K.M_HAND])
    if tables:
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
        guess = 1.6 * compliance.single_pair_stiffness_n_per_m(mesh.driver_torque_nm / geometry.tooth1.base_radius_m)
    else:
        ccurves = np.zeros((2, 1, 1, 1))
        guess = table.mesh_stiffness_mean_n_per_m
    rot = np.array([[mesh.cos, -mesh.sin], [mesh.sin, mesh.cos]])
    packed = PackedMesh(
        name=mesh.name,
        driver=mesh.driver,
        driven=mesh.driven,
        table=table,
        slots=int(m_int[K.I_SLOTS]),
        line_of_action=rot @ np.array([mesh.hand * loa[0], loa[1]]),
        base_radius1_m=geometry.tooth1.base_radius_m,
        base_radius2_m=geometry.tooth2.base_radius_m,
        ratio=ratio,
        hand=float(mesh.hand),
        dofs=tuple(int(i) for i in mesh.dofs),
        stiffness_guess_n_per_m=float(guess),
        driver_teeth=int(z1),
    )
    return m_int, m_real, curves, ccurves, packed


def pack_model(
    machine,
    linear: LinearSystem,
    layout,
    sites: tuple[BearingSite, ...],
    meshes: list[MeshInput],
    options: RunOptions,
    seed,
    *,
    input_dof: int,
    input_coupling,
    table_torques=None,
) -> Packed:
    """All kernel arrays of a run of any layout (see :mod:`cmsim.dynamics._kernels` for the layout).

    ``machine``: what the bearing faults are checked against (bearings, friction); ``linear``: its
    assembled M, C, K; ``layout``: its dof layout (names, ``index(node, component)``, rotation,
    speed_factor, shaft_of), with the load inertia's dof ``out_theta``; ``sites``: the bearings, in the
    order of their rows; ``meshes``: one :class:`MeshInput` per mesh; ``input_dof`` and
    ``input_coupling``: the dof the imposed input angle reaches and its coupling; ``table_torques``: the
    load torques [N m] of the tables across a varying torque (shared by the meshes), default the run's.
    ``seed`` (an int, a sequence of ints or a SeedSequence) gives two independent streams: the cage
    phases of the bearings, and the ball slip, so that changing the slip leaves the phases as they were.
    """
    n_dof = len(layout.names)
    phase_rng, slip_rng = _streams(seed)
    omega = options.speed_rad_s
    load_dof = layout.index("out", "theta")
    # the load opposes the output's nominal rotation
    load_sign = -1.0 if layout.speed_factor[load_dof] > 0.0 else 1.0
    f_ext = np.zeros(n_dof)
    f_ext[load_dof] = load_sign * options.torque_nm
    cd, ci, cp = _csr(linear.damping)
    torque_prof, speed_prof = pack_profiles(options)
    span = _slip_span_s(options, omega, speed_prof)
    bearings, slip_dt, cage_speeds = _pack_bearings(machine, sites, layout, options, phase_rng, slip_rng, span)
    d_int = np.zeros(K.N_DRIVE_INT, np.int64)
    d_int[K.OP_TORQUE_VARIES] = int(options.torque_profile is not None)
    d_int[K.OP_SPEED_VARIES] = int(options.speed_profile is not None)
    d_int[K.OP_TABLES] = len(meshes[0].tables) if meshes[0].tables else 1
    d_real = np.zeros(K.N_DRIVE_REAL)
    d_real[K.OP_OMEGA] = omega
    d_real[K.OP_SLIP_DT] = slip_dt
    d_real[K.OP_TLOAD] = options.torque_nm
    d_real[K.OP_KIN] = input_coupling.torsion_stiffness_n_m_per_rad
    d_real[K.OP_CIN] = input_coupling.torsion_damping_n_m_s_per_rad
    pack_load_law(options, layout, d_int, d_real)
    rows = [_pack_mesh(mesh, options) for mesh in meshes]
    grid = np.array([options.torque_nm]) if table_torques is None else np.asarray(table_torques, dtype=float)
    ld, li, lp = _csr(np.hstack([linear.stiffness, linear.damping]))
    slot_counts = [int(m_int[K.I_SLOTS]) for m_int, *_ in rows]
    row = row_layout(n_dof, len(sites), slot_counts)
    params = K.Params(
        linear=K.Linear(
            minv=1.0 / linear.mass,
            kc_data=ld,
            kc_index=li,
            kc_pointer=lp,
            c_data=cd,
            c_index=ci,
            c_pointer=cp,
            f_ext=f_ext,
        ),
        roles=K.Roles(
            speed_factor=np.ascontiguousarray(layout.speed_factor, dtype=float),
            rotation=np.ascontiguousarray(layout.rotation, dtype=np.bool_),
            input_dof=int(input_dof),
            load_dof=int(load_dof),
            load_sign=load_sign,
            motor_dof=-1,  # a motor's rotor is added once the equilibrium is solved (drive_pack.with_motor)
        ),
        bearings=bearings,
        mesh=K.Meshes(
            ints=np.array([r[0] for r in rows], np.int64),
            reals=np.array([r[1] for r in rows], float),
            dofs=np.array([mesh.dofs for mesh in meshes], np.int64),
            curves=stack_padded([r[2] for r in rows]),
            compliance=stack_padded([r[3] for r in rows]),
            table_torques=np.ascontiguousarray(grid),
        ),
        drive=K.Drive(ints=d_int, reals=d_real),
        profiles=K.Profiles(torque=torque_prof, speed=speed_prof, supply=np.array([K.PK_CONSTANT, 0.0, 0.0])),
        rows=row.packed(),
        contact_work=np.zeros(K.contact_work_size(2 * max(slot_counts))),
        forces=pack_shaft_faults(machine, linear, layout, options),
    )
    packed_meshes = tuple(r[4] for r in rows)
    first = packed_meshes[0]
    return Packed(
        params=params,
        linear=linear,
        table=first.table,
        slots=first.slots,
        line_of_action=first.line_of_action,
        base_radius1_m=first.base_radius1_m,
        base_radius2_m=first.base_radius2_m,
        ratio=first.ratio,
        bearing_cage_speed_rad_s=cage_speeds,
        mesh_stiffness_guess_n_per_m=first.stiffness_guess_n_per_m,
        mesh_model="original" if meshes[0].compliance is not None else "precalculated",
        layout=layout,
        row=row,
        bearing_nodes=tuple(site.name for site in sites),
        meshes=packed_meshes,
    )


def pack_parameters(
    transmission,
    table: MeshTable | None,
    options: RunOptions,
    seed,
    pair_geometry,
    *,
    tables: list | None = None,
    compliance=None,
    layout=None,
) -> Packed:
    """All kernel arrays for one run of the seed's transmission (see :mod:`cmsim.dynamics._kernels`).

    ``seed`` (an int, a sequence of ints or a SeedSequence) gives two
    independent streams: the cage phases of the four bearings, and the ball
    slip, so that changing the slip leaves the phases as they were.

    ``tables``: (load torque [N m], MeshTable) pairs, ascending, for a varying
    torque with the pre-calculated model (``table`` is then the first);
    ``compliance``: the :class:`~cmsim.stiffness.compliance_table.ComplianceTable`
    of the original model (its geometric table replaces ``table``); ``layout``: the dof layout
    (default :func:`cmsim.dynamics.dofs.paper_layout` of ``transmission``), whose ``speed_factor``,
    ``rotation`` and ``index`` give the packed dof roles.
    """
    if layout is None:
        layout = paper_layout(transmission)
    ratio = transmission.gear1.teeth / transmission.gear2.teeth
    # the paper's one mesh, gear 1 on 1R1 driving gear 2 on 2R1; its frame is the kernel's: line of
    # centres along +y, the driver turning positively
    mesh = MeshInput(
        pair=transmission,
        geometry=pair_geometry,
        table=table,
        tables=tables,
        compliance=compliance,
        driver_torque_nm=options.torque_nm * ratio,
        dofs=tuple(layout.index(node, c) for node in GEAR_NODES for c in ("x", "y", "theta")),
    )
    return pack_model(
        transmission,
        assemble(transmission),
        layout,
        bearing_sites(transmission, layout),
        [mesh],
        options,
        seed,
        input_dof=layout.index(INPUT_NODE, "theta"),
        input_coupling=transmission.input_coupling,
        table_torques=[t for t, _ in tables] if tables else None,
    )
