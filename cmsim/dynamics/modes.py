"""Modal analysis of a drivetrain (the seed's 19-dof pair or a train of several meshes) about its static equilibrium.

The linearised system M q'' + C q' + K q = 0 about the static equilibrium at
a load torque: M and C those of the linear elements
(:func:`cmsim.dynamics.assembly.assemble`: node masses and inertias, shaft,
coupling and bearing dampers); K the linear elements' stiffness plus the
tangents of the non-linear force laws at the equilibrium,
-d(net force)/dq (:func:`cmsim.dynamics.equilibrium.linearized_stiffness`):
the Hertzian balls of the bearings (on the bearing nodes' x and y) and
the meshes (on the gear nodes' x, y and theta; friction included when the
run has it). The meshes turn through their cycles, so the equilibrium and
the tangents are solved at ``cycle_positions`` positions spread evenly over
the meshes' common period (:func:`cycle_span`: one mesh period for one mesh
or for meshes of one frequency, as an idler's; one revolution of the
intermediate shaft of a two-stage reducer); the system is taken with the
meshes averaged over the cycle (``"mean"``: the averaged tangents) or frozen
at the position of least or greatest mesh stiffness (``"min"``, ``"max"``).

Per mode: the undamped natural frequency, the damping ratio from the complex
eigenvalues of the damped first-order system, the shape by named dof
(:data:`cmsim.dynamics.dofs.DOF_NAMES`) and the mode's share of the mesh
strain energy, phi^T K_mesh phi / phi^T K phi (= k_mesh (d^T phi)^2 / phi^T K phi
for a mesh acting along the line of action only, d the mesh's relative
displacement vector, :func:`cmsim.dynamics.equilibrium.mesh_vector`), in all
and per mesh (K_m the tangent of mesh m alone). The mode with the largest
share is the *mesh mode*, overall and of each mesh. The imposed input rotation
(a coupling to the motor's angle) and the bearings hold every dof to ground,
so the model has no rigid-body mode; a mode of (numerically) zero stiffness
would be dropped and counted.

References: the seed paper (*A dynamic model for the study of gear
transmissions*), sections 2-5; M. Geradin & D. Rixen, *Mechanical
Vibrations*, 3rd ed., Wiley 2015, sections 2.3 and 5.1 (modes of damped
systems in state space).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import scipy.linalg
from scipy.optimize import linear_sum_assignment

from ..errors import InputError
from ..nodes import BEARING_NODES, GEAR_NODES
from ..units import rpm_to_hz
from ..validation import check_int, check_real
from . import _layout as K
from .dofs import DOF_NAMES, dof
from .equilibrium import linearized_stiffness, mesh_vector, static_equilibrium, undamped_modes
from .options import RunOptions

__all__ = [
    "MESH_STIFFNESS_CHOICES",
    "Mode",
    "ModalAnalysis",
    "MeshCycle",
    "campbell_excitations",
    "cycle_span",
    "linear_modes",
    "mesh_cycle",
    "mesh_frequency_orders",
    "modal_analysis",
]

#: which mesh stiffness the linearised system takes: averaged over the mesh cycle, or at its extremes
MESH_STIFFNESS_CHOICES = ("mean", "min", "max")

#: the most periods of one mesh in the common period of the meshes sampled (:func:`cycle_span`)
MAX_COMMON_CYCLES = 4096

#: a mode whose omega^2 is below this fraction of the largest is a rigid-body mode (dropped)
RIGID_BODY_TOLERANCE = 1e-12

#: the dofs the mesh acts on (gear centres and rotations) and the bearings act on (bearing nodes' x, y)
MESH_DOFS = tuple(dof(n, c) for n in GEAR_NODES for c in ("x", "y", "theta"))
BEARING_DOFS = tuple(dof(n, c) for n in BEARING_NODES for c in ("x", "y"))


@dataclass(frozen=True, eq=False)
class Mode:
    """One mode of the linearised system.

    Attributes
    ----------
    frequency_hz : float
        Undamped natural frequency [Hz].
    damping_ratio : float
        Damping ratio zeta of its complex eigenvalue lambda, -Re(lambda) / |lambda|.
    mesh_energy_share : float
        Share of the mesh strain energy in the mode's strain energy,
        phi^T K_mesh phi / phi^T K phi, in [0, 1].
    shape : dict
        Mode shape by dof name (:data:`~cmsim.dynamics.dofs.DOF_NAMES`):
        components in SI coordinates (translations [m], rotations [rad]),
        scaled so that the largest in magnitude is +1.
    kinetic_energy_share : dict
        Each dof's share of the mode's kinetic energy, m_i phi_i^2 / phi^T M phi
        (unit-free: translations and rotations compare).
    mesh_energy_shares : dict
        Mesh name to that mesh's share phi^T K_m phi / phi^T K phi (their sum is
        ``mesh_energy_share``); empty when no per-mesh split was asked for.
    """

    frequency_hz: float
    damping_ratio: float
    mesh_energy_share: float
    shape: dict
    kinetic_energy_share: dict = field(default_factory=dict)
    mesh_energy_shares: dict = field(default_factory=dict)

    def dominant_dofs(self, count: int = 3) -> tuple[str, ...]:
        """The ``count`` dofs with the largest kinetic energy share, largest first."""
        order = sorted(self.kinetic_energy_share, key=self.kinetic_energy_share.get, reverse=True)
        return tuple(order[:count])


@dataclass(frozen=True, eq=False)
class MeshCycle:
    """The static equilibrium and the tangent stiffness at positions over the meshes' common period.

    Attributes
    ----------
    times_s : numpy.ndarray
        (P,) times of the positions at the run's input speed [s], evenly from 0 over ``span_s``.
    equilibria : numpy.ndarray
        (P, n) static deviations q [m, rad].
    tangents : numpy.ndarray
        (P, n, n) tangent stiffness -d(net force)/dq [SI] (linear elements, bearings and meshes).
    mesh_tangents, bearing_tangents : numpy.ndarray
        (P, n, n) the meshes' part (rows and columns of the gear dofs) and the
        bearings' part (the rest) of tangents - K_linear.
    mesh_stiffness_n_per_m : numpy.ndarray
        (P,) the first mesh's stiffness along its line of action, d^T K_mesh d / (d^T d)^2 [N/m].
    mesh_names : tuple of str
        The meshes, in the train's order.
    mesh_tangents_by_mesh : numpy.ndarray
        (P, M, n, n) each mesh's own tangent K_m (summing to ``mesh_tangents``).
    mesh_stiffnesses_n_per_m : numpy.ndarray
        (P, M) each mesh's stiffness along its line of action, d_m^T K_m d_m / (d_m^T d_m)^2 [N/m].
    span_s : float
        The time sampled [s] (:func:`cycle_span`).
    mesh_cycles : numpy.ndarray
        (M,) mesh periods of each mesh in ``span_s`` (integers when the span is their common period).
    """

    times_s: np.ndarray
    equilibria: np.ndarray
    tangents: np.ndarray
    mesh_tangents: np.ndarray
    bearing_tangents: np.ndarray
    mesh_stiffness_n_per_m: np.ndarray
    mesh_names: tuple = ()
    mesh_tangents_by_mesh: np.ndarray | None = None
    mesh_stiffnesses_n_per_m: np.ndarray | None = None
    span_s: float = 0.0
    mesh_cycles: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class ModalAnalysis:
    """Modes of the transmission linearised about its static equilibrium at one torque.

    Attributes
    ----------
    modes : tuple of Mode
        Ascending in frequency, rigid-body modes left out.
    mesh_mode_hz : float
        Frequency of the mode with the largest mesh energy share (all meshes together) [Hz].
    torque_nm : float
        Load torque on the output [N m].
    mesh_stiffness : str
        ``"mean"``, ``"min"`` or ``"max"`` (:data:`MESH_STIFFNESS_CHOICES`).
    mesh_stiffness_n_per_m : float
        The first mesh's stiffness in the system analysed [N/m].
    mesh_stiffness_range_n_per_m : tuple of float
        (min, mean, max) of the first mesh's stiffness over the cycle [N/m].
    rigid_body_modes : int
        Modes of zero stiffness dropped (0 for a transmission held by its couplings and bearings).
    mass, damping, stiffness, mesh_matrix : numpy.ndarray
        M (n,), C, K and the meshes' part of K (n, n) of the system analysed [SI].
    cycle : MeshCycle
        The equilibria and tangents over the cycle.
    mesh_modes_hz : dict
        Mesh name to the frequency of the mode with the largest share of that mesh's strain energy [Hz].
    mesh_stiffnesses_n_per_m : dict
        Mesh name to its stiffness in the system analysed [N/m].
    mesh_stiffness_ranges_n_per_m : dict
        Mesh name to (min, mean, max) of its stiffness over the cycle [N/m].
    mesh_frequency_orders : dict
        Mesh name to its mesh frequency per input shaft frequency, z_driver |s_driver| [-].
    dof_names : tuple of str
        The dofs of the shapes.
    """

    modes: tuple
    mesh_mode_hz: float
    torque_nm: float
    mesh_stiffness: str
    mesh_stiffness_n_per_m: float
    mesh_stiffness_range_n_per_m: tuple
    rigid_body_modes: int
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    mesh_matrix: np.ndarray
    cycle: MeshCycle
    mesh_modes_hz: dict = field(default_factory=dict)
    mesh_stiffnesses_n_per_m: dict = field(default_factory=dict)
    mesh_stiffness_ranges_n_per_m: dict = field(default_factory=dict)
    mesh_frequency_orders: dict = field(default_factory=dict)
    dof_names: tuple = DOF_NAMES

    @property
    def mesh_mode(self) -> Mode:
        """The mode with the largest mesh energy share."""
        return max(self.modes, key=lambda m: m.mesh_energy_share)

    def mesh_mode_of(self, mesh: str) -> Mode:
        """The mode with the largest share of mesh ``mesh``'s strain energy."""
        return max(self.modes, key=lambda m: m.mesh_energy_shares.get(mesh, 0.0))

    def to_dict(self) -> dict:
        """Plain JSON-ready numbers: ``modes`` (frequency_hz, damping_ratio, mesh_energy_share, shape),
        ``mesh_mode_hz``, the torque and the mesh stiffness used, and per mesh (``meshes``: mesh_mode_hz,
        mesh_stiffness_n_per_m, mesh_stiffness_cycle_n_per_m, gmf_order, cycles) with
        ``mesh_energy_shares`` (mesh name to its share in each mode, in the order of ``modes``)."""
        low, mean, high = self.mesh_stiffness_range_n_per_m
        meshes = {}
        for k, name in enumerate(self.cycle.mesh_names):
            lo, mid, hi = self.mesh_stiffness_ranges_n_per_m[name]
            meshes[name] = {
                "mesh_mode_hz": self.mesh_modes_hz[name],
                "mesh_stiffness_n_per_m": self.mesh_stiffnesses_n_per_m[name],
                "mesh_stiffness_cycle_n_per_m": {"min": lo, "mean": mid, "max": hi},
                "gmf_order": self.mesh_frequency_orders[name],
                "cycles": float(self.cycle.mesh_cycles[k]),
            }
        return {
            "torque_nm": self.torque_nm,
            "mesh_stiffness": self.mesh_stiffness,
            "mesh_stiffness_n_per_m": self.mesh_stiffness_n_per_m,
            "mesh_stiffness_cycle_n_per_m": {"min": low, "mean": mean, "max": high},
            "rigid_body_modes": self.rigid_body_modes,
            "mesh_mode_hz": self.mesh_mode_hz,
            "cycle_span_s": self.cycle.span_s,
            "cycle_positions": int(self.cycle.times_s.size),
            "meshes": meshes,
            "mesh_energy_shares": {
                name: [m.mesh_energy_shares[name] for m in self.modes] for name in self.cycle.mesh_names
            },
            "modes": [
                {
                    "frequency_hz": m.frequency_hz,
                    "damping_ratio": m.damping_ratio,
                    "mesh_energy_share": m.mesh_energy_share,
                    "shape": dict(m.shape),
                }
                for m in self.modes
            ],
        }


def linear_modes(
    mass: np.ndarray,
    damping: np.ndarray,
    stiffness: np.ndarray,
    mesh_matrix: np.ndarray,
    names: tuple[str, ...] = DOF_NAMES,
    mesh_matrices: dict | None = None,
) -> tuple[tuple[Mode, ...], int]:
    """Modes of M q'' + C q' + K q = 0 (M diagonal) and their shares of the mesh strain energy.

    Frequencies and shapes from the undamped problem K phi = omega^2 M phi
    (symmetric part of K); damping ratios from the eigenvalues lambda of the
    first-order system [[0, I], [-M^-1 K, -M^-1 C]] (scipy.linalg.eig, K as
    given), zeta = -Re(lambda) / |lambda|, each complex mode paired with the
    undamped mode it resembles most (largest modal assurance criterion
    |phi^T M psi|^2 / (phi^T M phi psi^H M psi), one to one). An undamped mode
    left without an oscillating partner (overdamped) gets the modal estimate
    phi^T C phi / (2 omega phi^T M phi).

    Parameters
    ----------
    mass : numpy.ndarray
        (n,) masses [kg] and inertias [kg m^2].
    damping, stiffness : numpy.ndarray
        (n, n) damping [N s/m, N m s/rad] and stiffness [N/m, N m/rad].
    mesh_matrix : numpy.ndarray
        (n, n) the mesh's part of ``stiffness`` (its strain energy phi^T K_mesh phi / 2).
    names : tuple of str
        The dof names of the shapes.
    mesh_matrices : dict, optional
        Mesh name to that mesh's part of ``stiffness`` (n, n): each mode's
        ``mesh_energy_shares``. Default: none (the shares left empty).

    Returns
    -------
    tuple
        The modes ascending in frequency, and the number of rigid-body modes
        (omega^2 <= :data:`RIGID_BODY_TOLERANCE` times the largest) left out.

    References
    ----------
    .. [1] M. Geradin & D. Rixen, *Mechanical Vibrations: Theory and
       Application to Structural Dynamics*, 3rd ed., Wiley 2015, sections 2.3
       and 5.1.
    .. [2] R. J. Allemang, "The modal assurance criterion - twenty years of use
       and abuse", Sound and Vibration 37 (8), 2003, 14-21.
    """
    mass = np.asarray(mass, float)
    n = mass.size
    w2, phi = undamped_modes(stiffness, mass)
    rigid = w2 <= RIGID_BODY_TOLERANCE * float(np.max(np.abs(w2)))
    # damped first-order system
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -stiffness / mass[:, None]
    a[n:, n:] = -damping / mass[:, None]
    lam, vec = scipy.linalg.eig(a)
    oscillating = lam.imag > 0.0
    lam, psi = lam[oscillating], vec[:n, oscillating]
    zeta = np.full(n, np.nan)
    if lam.size:
        mac = np.abs(phi.T @ (mass[:, None] * psi)) ** 2
        mac /= np.real(np.sum(np.conj(psi) * mass[:, None] * psi, axis=0))[None, :]
        rows, cols = linear_sum_assignment(-mac)
        zeta[rows] = -lam[cols].real / np.abs(lam[cols])
    k_sym = 0.5 * (stiffness + stiffness.T)
    m_sym = 0.5 * (mesh_matrix + mesh_matrix.T)
    per_mesh = {name: 0.5 * (km + km.T) for name, km in (mesh_matrices or {}).items()}
    modes = []
    for i in np.flatnonzero(~rigid):
        v = phi[:, i]
        omega = math.sqrt(max(w2[i], 0.0))
        z = zeta[i] if np.isfinite(zeta[i]) else float(v @ damping @ v) / (2.0 * omega)
        strain = float(v @ k_sym @ v)
        share = float(v @ m_sym @ v) / strain if strain > 0.0 else 0.0
        shares = {
            name: min(max(float(v @ km @ v) / strain if strain > 0.0 else 0.0, 0.0), 1.0)
            for name, km in per_mesh.items()
        }
        big = int(np.argmax(np.abs(v)))
        shape = v / v[big]
        kinetic = mass * v**2
        kinetic /= kinetic.sum()
        modes.append(
            Mode(
                frequency_hz=omega / (2.0 * math.pi),
                damping_ratio=float(z),
                mesh_energy_share=min(max(share, 0.0), 1.0),
                shape={name: float(c) for name, c in zip(names, shape, strict=True)},
                kinetic_energy_share={name: float(e) for name, e in zip(names, kinetic, strict=True)},
                mesh_energy_shares=shares,
            )
        )
    return tuple(modes), int(rigid.sum())


def mesh_frequency_orders(packed) -> np.ndarray:
    """Each mesh's frequency per input shaft frequency, z_driver |s_driver| [-] (M,).

    Parameters
    ----------
    packed : Packed
        The kernel arrays (each mesh's driver teeth and the speed factor of its driver's rotation).

    Returns
    -------
    numpy.ndarray
        (M,) the gear mesh frequency orders over the input shaft.

    References
    ----------
    .. [1] R. B. Randall, *Vibration-based Condition Monitoring*, Wiley 2011,
       section 2.2 (the gear mesh frequency: teeth times shaft speed).
    """
    factor = packed.params.roles.speed_factor
    return np.array([m.driver_teeth * abs(float(factor[m.dofs[2]])) for m in packed.meshes])


def cycle_span(packed, max_cycles: int = MAX_COMMON_CYCLES) -> tuple[float, np.ndarray]:
    """The time over which the meshes are sampled [s], and how many periods of each mesh it holds.

    The common period of the meshes: the least time in which every mesh
    completes a whole number of its periods. The mesh frequency orders
    z_driver |s_driver| (:func:`mesh_frequency_orders`) are ratios of tooth
    counts; their greatest common divisor g (of the fractions) gives the span
    2 pi / (g omega). One mesh, or meshes of one frequency (an idler train):
    one mesh period. A two-stage reducer: one revolution of the intermediate
    shaft (z_wheel1 periods of stage 1, z_pinion2 of stage 2). When the orders
    are not recovered as fractions of denominators up to 1e7, or the common
    period holds more than ``max_cycles`` periods of a mesh (a train whose
    common period is a long hunting period), the span is one revolution of the
    slowest shaft carrying a mesh instead: each mesh then runs through at least
    its driven gear's teeth count of periods (not always a whole number; the
    average over the span is then the cycle average to about one period in
    that many).

    Parameters
    ----------
    packed : Packed
        The kernel arrays of a run at constant speed.
    max_cycles : int
        The most periods of one mesh the common period may hold.

    Returns
    -------
    tuple
        The span [s] and (M,) the periods of each mesh in it.

    References
    ----------
    .. [1] J. E. Shigley, C. R. Mischke & R. G. Budynas, *Mechanical
       Engineering Design*, 7th ed., McGraw-Hill 2004, section 13-13 (speed
       ratios of gear trains); hunting-tooth periods: J. D. Smith, *Gear Noise
       and Vibration*, 2nd ed., Marcel Dekker 2003, section 2.6.
    """
    omega = float(packed.params.drive.reals[K.OP_OMEGA])
    orders = mesh_frequency_orders(packed)
    fractions = [Fraction(float(o)).limit_denominator(10**7) for o in orders]
    exact = all(abs(float(f) - o) <= 1e-9 * o for f, o in zip(fractions, orders, strict=True))
    if exact:
        num = 0
        den = 1
        for f in fractions:
            den = den * f.denominator // math.gcd(den, f.denominator)
        for f in fractions:
            num = math.gcd(num, f.numerator * (den // f.denominator))
        common = Fraction(num, den)
        cycles = np.array([float(f / common) for f in fractions])
        if cycles.max() <= max_cycles:
            return 2.0 * math.pi / (float(common) * omega), cycles
    factor = packed.params.roles.speed_factor
    slowest = min(abs(float(factor[m.dofs[k]])) for m in packed.meshes for k in (2, 5))
    return 2.0 * math.pi / (slowest * omega), orders / slowest


def _without_mesh(packed, mesh: int):
    """The kernel arrays with mesh row ``mesh`` left out (the others as they are)."""
    p = packed.params
    rows = p.mesh.ints.shape[0]
    keep = [k for k in range(rows) if k != mesh]

    def cut(a):
        return a[keep] if a.ndim and a.shape[0] == rows else a

    meshes = p.mesh._replace(
        ints=cut(p.mesh.ints),
        reals=cut(p.mesh.reals),
        dofs=cut(p.mesh.dofs),
        curves=cut(p.mesh.curves),
        compliance=cut(p.mesh.compliance),
    )
    return dataclasses.replace(packed, params=p._replace(mesh=meshes))


def mesh_cycle(packed, positions: int, q0: np.ndarray | None = None) -> MeshCycle:
    """The static equilibrium and its tangent stiffness at ``positions`` evenly spread over the meshes' period.

    Position k is the time t_k = k T / P of the run, T the span of
    :func:`cycle_span` (one mesh period T_mesh = 2 pi / (z1 omega) for one
    mesh), the meshes and the cages where the imposed rotation has carried
    them. A mesh completing N periods in T is seen at P / gcd(P, N) phases of
    its own cycle (all P when N is prime to P). The tangent beyond the linear
    elements is split by dofs: the meshes act on the gear nodes only and the
    balls on the bearing nodes only, so the rows and columns of the gear dofs
    are the meshes' part, the rest the bearings'. With several meshes, each
    mesh's own tangent K_m is the full tangent less that of the run without
    mesh m (the mesh forces add). The stiffness along a line of action is
    d^T K_m d / (d^T d)^2 (exactly k for K_m = k d d^T).

    Parameters
    ----------
    packed : Packed
        The kernel arrays of a run at constant torque and speed.
    positions : int
        P >= 1.
    q0 : numpy.ndarray, optional
        The equilibrium at t = 0, if already solved.

    Returns
    -------
    MeshCycle

    Raises
    ------
    InputError
        If an equilibrium does not converge.

    References
    ----------
    .. [1] *A dynamic model for the study of gear transmissions* (the seed
       paper), sections 2 and 5 (the static equilibrium and the force laws).
    """
    span, cycles = cycle_span(packed)
    times = np.arange(positions) * span / positions
    k_lin = packed.linear.stiffness
    count = len(packed.meshes)
    vectors = [mesh_vector(packed, m) for m in range(count)]
    gear = np.zeros(len(packed.params.linear.minv), bool)
    gear[packed.params.mesh.dofs.ravel()] = True
    block = np.outer(gear, gear)
    others = [_without_mesh(packed, m) for m in range(count)] if count > 1 else []
    eq, tan, mesh, bear, own, k = [], [], [], [], [], []
    for i, t in enumerate(times):
        q = q0 if (i == 0 and q0 is not None) else static_equilibrium(packed, t=float(t))
        kt = linearized_stiffness(packed, q, float(t))
        extra = kt - k_lin
        km = np.where(block, extra, 0.0)
        if count == 1:
            parts = [km]
        else:
            parts = [kt - linearized_stiffness(other, q, float(t)) for other in others]
        eq.append(q)
        tan.append(kt)
        mesh.append(km)
        bear.append(extra - km)
        own.append(parts)
        k.append([float(d @ part @ d) / float(d @ d) ** 2 for d, part in zip(vectors, parts, strict=True)])
    k = np.array(k)
    return MeshCycle(
        times_s=times,
        equilibria=np.array(eq),
        tangents=np.array(tan),
        mesh_tangents=np.array(mesh),
        bearing_tangents=np.array(bear),
        mesh_stiffness_n_per_m=k[:, 0].copy(),
        mesh_names=tuple(m.name for m in packed.meshes),
        mesh_tangents_by_mesh=np.array(own),
        mesh_stiffnesses_n_per_m=k,
        span_s=float(span),
        mesh_cycles=np.asarray(cycles, float),
    )


def modal_analysis(
    transmission,
    torque_nm: float,
    *,
    mesh_stiffness: str = "mean",
    options: RunOptions | None = None,
    cycle_positions: int = 64,
    get_table: Callable | None = None,
    get_compliance: Callable | None = None,
) -> ModalAnalysis:
    """Natural frequencies, damping ratios, mode shapes and mesh energy shares at a load torque.

    The run's kernel arrays are packed as for a dynamic run at ``torque_nm``
    (:func:`cmsim.dynamics.simulate.prepare`: each mesh's table at the torque
    on its driver, the bearings, the couplings), the static equilibrium and
    its tangent are solved over the meshes' cycles (:func:`mesh_cycle`, over
    the common period of :func:`cycle_span`) and the system M, C, K
    (:mod:`cmsim.dynamics.modes`) is solved by :func:`linear_modes`, with each
    mesh's share of every mode's strain energy and each mesh's mesh mode.

    Parameters
    ----------
    transmission : Transmission or Drivetrain
        The machine (SI units): the seed's pair, or a train of any number of
        meshes (:class:`cmsim.drivetrain.Drivetrain`).
    torque_nm : float
        Load torque on the output [N m], > 0 (as ``cmsim simulate --torque-nm``).
    mesh_stiffness : {"mean", "min", "max"}
        The mesh averaged over its cycle (the averaged tangents of mesh and
        bearings), or the system frozen at the position of least or greatest
        mesh stiffness.
    options : RunOptions, optional
        Friction, mesh model, table positions, seed (the cage phases) and input
        speed of the run linearised (the speed only sets where the cages
        stand at each position); its torque is replaced by ``torque_nm``.
        Default: ``RunOptions(torque_nm, speed_rpm=1000, duration_s=0.01)``.
        Faults and operating profiles are refused (the modes are those of the
        healthy transmission at a constant operating point).
    cycle_positions : int
        Positions over the common period of the meshes, 1 to 4096 (1: the start
        of a run only). Take it prime to each mesh's periods in the span
        (``result.cycle.mesh_cycles``) to see every mesh at that many phases.
    get_table, get_compliance : callable, optional
        The mesh table at a gear-1 torque [N m] and the compliance table (the
        CLI passes its cached readers); for a train
        ``get_table(mesh_name, pair, torque_nm, faults)`` and
        ``get_compliance(mesh_name, pair, faults)``
        (:func:`cmsim.dynamics.trains.pack_drivetrain`); default: built.

    Returns
    -------
    ModalAnalysis

    Raises
    ------
    InputError
        For a torque, choice or option out of range (faults, operating
        profiles), or an equilibrium that does not converge.

    References
    ----------
    .. [1] *A dynamic model for the study of gear transmissions* (the seed
       paper), sections 2-5.
    .. [2] M. Geradin & D. Rixen, *Mechanical Vibrations: Theory and
       Application to Structural Dynamics*, 3rd ed., Wiley 2015, sections 2.3
       and 5.1.

    Examples
    --------
    The paper's transmission at 100 N m (building the mesh table takes about 10 s):

    >>> import cmsim
    >>> result = cmsim.modal_analysis(cmsim.paper_transmission(), 100.0)  # doctest: +SKIP
    >>> round(result.mesh_mode_hz), result.rigid_body_modes, len(result.modes)  # doctest: +SKIP
    (6160, 0, 19)
    """
    from .simulate import prepare

    torque_nm = check_real("torque_nm", torque_nm, gt=0.0, le=1e6)
    if mesh_stiffness not in MESH_STIFFNESS_CHOICES:
        allowed = ", ".join(map(repr, MESH_STIFFNESS_CHOICES))
        raise InputError("mesh_stiffness", f"{mesh_stiffness!r} is not allowed; allowed: {allowed}")
    cycle_positions = check_int("cycle_positions", cycle_positions, ge=1, le=4096)
    if options is None:
        options = RunOptions(torque_nm=torque_nm, speed_rpm=1000.0, duration_s=0.01)
    else:
        if not isinstance(options, RunOptions):
            raise InputError("options", f"{options!r} is not allowed; allowed: a RunOptions or None")
        if options.torque_profile is not None or options.speed_profile is not None:
            raise InputError("options", "operating profiles are not allowed; allowed: a constant torque and speed")
        if options.gear_faults or options.bearing_faults:
            raise InputError("options", "faults are not allowed; the modes are those of the healthy transmission")
        options = dataclasses.replace(options, torque_nm=torque_nm)
    packed, y0, _ = prepare(transmission, options, get_table=get_table, get_compliance=get_compliance)
    cycle = mesh_cycle(packed, cycle_positions, q0=y0[: len(packed.params.linear.minv)])
    k_all = cycle.mesh_stiffnesses_n_per_m
    k_lin = packed.linear.stiffness
    if mesh_stiffness == "mean":
        km = cycle.mesh_tangents.mean(axis=0)
        own = cycle.mesh_tangents_by_mesh.mean(axis=0)
        stiffness = k_lin + cycle.bearing_tangents.mean(axis=0) + km
        k_used = k_all.mean(axis=0)
    else:
        # one mesh: its least or greatest stiffness; several: the least or greatest sum of k_m / mean(k_m)
        relative = (k_all / k_all.mean(axis=0)).sum(axis=1)
        i = int(np.argmin(relative) if mesh_stiffness == "min" else np.argmax(relative))
        km = cycle.mesh_tangents[i]
        own = cycle.mesh_tangents_by_mesh[i]
        stiffness = cycle.tangents[i]
        k_used = k_all[i]
    mass, damping = packed.linear.mass, packed.linear.damping
    names = tuple(packed.layout.names)
    mesh_names = cycle.mesh_names
    modes, rigid = linear_modes(
        mass, damping, stiffness, km, names, mesh_matrices=dict(zip(mesh_names, own, strict=True))
    )
    mesh_mode = max(modes, key=lambda m: m.mesh_energy_share)
    by_mesh = {name: max(modes, key=lambda m, n=name: m.mesh_energy_shares[n]) for name in mesh_names}
    ranges = {
        name: (float(k_all[:, j].min()), float(k_all[:, j].mean()), float(k_all[:, j].max()))
        for j, name in enumerate(mesh_names)
    }
    orders = mesh_frequency_orders(packed)
    return ModalAnalysis(
        modes=modes,
        mesh_mode_hz=mesh_mode.frequency_hz,
        torque_nm=torque_nm,
        mesh_stiffness=mesh_stiffness,
        mesh_stiffness_n_per_m=float(k_used[0]),
        mesh_stiffness_range_n_per_m=ranges[mesh_names[0]],
        rigid_body_modes=rigid,
        mass=mass,
        damping=damping,
        stiffness=stiffness,
        mesh_matrix=km,
        cycle=cycle,
        mesh_modes_hz={name: m.frequency_hz for name, m in by_mesh.items()},
        mesh_stiffnesses_n_per_m={name: float(k_used[j]) for j, name in enumerate(mesh_names)},
        mesh_stiffness_ranges_n_per_m=ranges,
        mesh_frequency_orders={name: float(o) for name, o in zip(mesh_names, orders, strict=True)},
        dof_names=names,
    )


def campbell_excitations(transmission, harmonics: int = 5) -> dict[str, float]:
    """The excitation frequencies of a Campbell diagram per unit input speed [Hz/rpm].

    One-stage transmission: the gear mesh frequency GMF = z1 n / 60 and its
    harmonics 2 ... ``harmonics``, and the rotation of each shaft (1x): n / 60
    and (z1 / z2) n / 60, n the input speed [rpm]. Train of several meshes:
    each mesh's GMF z_driver |s_driver| n / 60 and its harmonics, and each
    shaft's rotation |s| n / 60, s the shafts' speed factors.

    Parameters
    ----------
    transmission : Transmission or Drivetrain
        Its numbers of teeth (and a train's speed factors).
    harmonics : int
        Highest GMF harmonic, >= 1.

    Returns
    -------
    dict
        Label (``"1x GMF"``, ..., ``"shaft 1 (1x)"``, ``"shaft 2 (1x)"``; for a train
        ``"m1 1x GMF"``, ..., ``"shaft in (1x)"``, ...) to Hz per rpm.

    References
    ----------
    .. [1] R. B. Randall, *Vibration-based Condition Monitoring*, Wiley 2011,
       section 2.2 (gear mesh and shaft frequencies).
    """
    per_rpm = rpm_to_hz(1.0)  # the input shaft's rotation frequency per rpm [Hz]
    if hasattr(transmission, "meshes") and hasattr(transmission, "speed_factors"):
        one_stage = transmission.as_transmission()
        if one_stage is None:
            factors = transmission.speed_factors()
            lines = {}
            for m in transmission.meshes:
                driver = transmission.gear(m.driver)
                order = driver.gear.teeth * abs(factors[driver.shaft])
                lines.update({f"{m.name} {h}x GMF": h * order * per_rpm for h in range(1, harmonics + 1)})
            for shaft, s in factors.items():
                lines[f"shaft {shaft} (1x)"] = abs(s) * per_rpm
            return lines
        transmission = one_stage
    z1, z2 = transmission.gear1.teeth, transmission.gear2.teeth
    lines = {f"{h}x GMF": h * z1 * per_rpm for h in range(1, harmonics + 1)}
    lines["shaft 1 (1x)"] = per_rpm
    lines["shaft 2 (1x)"] = z1 / z2 * per_rpm
    return lines
