"""Modal analysis of the 19-dof model linearised about its static equilibrium.

The linearised system M q'' + C q' + K q = 0 about the static equilibrium at
a load torque: M and C those of the linear elements
(:func:`cmsim.dynamics.assembly.assemble`: node masses and inertias, shaft,
coupling and bearing dampers); K the linear elements' stiffness plus the
tangents of the non-linear force laws at the equilibrium,
-d(net force)/dq (:func:`cmsim.dynamics.equilibrium.linearized_stiffness`):
the Hertzian balls of the four bearings (on the bearing nodes' x and y) and
the mesh (on the gear nodes' x, y and theta; friction included when the
run has it). The mesh turns through its cycle, so the equilibrium and both
tangents are solved at ``cycle_positions`` positions spread over one mesh
period; the system is taken with the mesh averaged over the cycle (``"mean"``:
the averaged tangents) or frozen at the position of least or greatest mesh
stiffness (``"min"``, ``"max"``).

Per mode: the undamped natural frequency, the damping ratio from the complex
eigenvalues of the damped first-order system, the shape by named dof
(:data:`cmsim.dynamics.dofs.DOF_NAMES`) and the mode's share of the mesh
strain energy, phi^T K_mesh phi / phi^T K phi (= k_mesh (d^T phi)^2 / phi^T K phi
for a mesh acting along the line of action only, d the mesh's relative
displacement vector, :func:`cmsim.dynamics.equilibrium.mesh_vector`). The
mode with the largest share is the *mesh mode*. The imposed input rotation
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
    "linear_modes",
    "mesh_cycle",
    "modal_analysis",
]

#: which mesh stiffness the linearised system takes: averaged over the mesh cycle, or at its extremes
MESH_STIFFNESS_CHOICES = ("mean", "min", "max")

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
    """

    frequency_hz: float
    damping_ratio: float
    mesh_energy_share: float
    shape: dict
    kinetic_energy_share: dict = field(default_factory=dict)

    def dominant_dofs(self, count: int = 3) -> tuple[str, ...]:
        """The ``count`` dofs with the largest kinetic energy share, largest first."""
        order = sorted(self.kinetic_energy_share, key=self.kinetic_energy_share.get, reverse=True)
        return tuple(order[:count])


@dataclass(frozen=True, eq=False)
class MeshCycle:
    """The static equilibrium and the tangent stiffness at positions over one mesh period.

    Attributes
    ----------
    times_s : numpy.ndarray
        (P,) times of the positions at the run's input speed [s], from 0 over one mesh period.
    equilibria : numpy.ndarray
        (P, 19) static deviations q [m, rad].
    tangents : numpy.ndarray
        (P, 19, 19) tangent stiffness -d(net force)/dq [SI] (linear elements, bearings and mesh).
    mesh_tangents, bearing_tangents : numpy.ndarray
        (P, 19, 19) the mesh's part (rows and columns of the gear dofs) and the
        bearings' part (the rest) of tangents - K_linear.
    mesh_stiffness_n_per_m : numpy.ndarray
        (P,) the mesh's stiffness along the line of action, d^T K_mesh d / (d^T d)^2 [N/m].
    """

    times_s: np.ndarray
    equilibria: np.ndarray
    tangents: np.ndarray
    mesh_tangents: np.ndarray
    bearing_tangents: np.ndarray
    mesh_stiffness_n_per_m: np.ndarray


@dataclass(frozen=True, eq=False)
class ModalAnalysis:
    """Modes of the transmission linearised about its static equilibrium at one torque.

    Attributes
    ----------
    modes : tuple of Mode
        Ascending in frequency, rigid-body modes left out.
    mesh_mode_hz : float
        Frequency of the mode with the largest mesh energy share [Hz].
    torque_nm : float
        Load torque on the output [N m].
    mesh_stiffness : str
        ``"mean"``, ``"min"`` or ``"max"`` (:data:`MESH_STIFFNESS_CHOICES`).
    mesh_stiffness_n_per_m : float
        The mesh stiffness of the system analysed [N/m].
    mesh_stiffness_range_n_per_m : tuple of float
        (min, mean, max) of the mesh stiffness over the cycle [N/m].
    rigid_body_modes : int
        Modes of zero stiffness dropped (0 for a transmission held by its couplings and bearings).
    mass, damping, stiffness, mesh_matrix : numpy.ndarray
        M (19,), C, K and the mesh's part of K (19, 19) of the system analysed [SI].
    cycle : MeshCycle
        The equilibria and tangents over the mesh cycle.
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

    @property
    def mesh_mode(self) -> Mode:
        """The mode with the largest mesh energy share."""
        return max(self.modes, key=lambda m: m.mesh_energy_share)

    def to_dict(self) -> dict:
        """Plain JSON-ready numbers: ``modes`` (frequency_hz, damping_ratio, mesh_energy_share, shape),
        ``mesh_mode_hz``, the torque and the mesh stiffness used."""
        low, mean, high = self.mesh_stiffness_range_n_per_m
        return {
            "torque_nm": self.torque_nm,
            "mesh_stiffness": self.mesh_stiffness,
            "mesh_stiffness_n_per_m": self.mesh_stiffness_n_per_m,
            "mesh_stiffness_cycle_n_per_m": {"min": low, "mean": mean, "max": high},
            "rigid_body_modes": self.rigid_body_modes,
            "mesh_mode_hz": self.mesh_mode_hz,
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
    modes = []
    for i in np.flatnonzero(~rigid):
        v = phi[:, i]
        omega = math.sqrt(max(w2[i], 0.0))
        z = zeta[i] if np.isfinite(zeta[i]) else float(v @ damping @ v) / (2.0 * omega)
        strain = float(v @ k_sym @ v)
        share = float(v @ m_sym @ v) / strain if strain > 0.0 else 0.0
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
            )
        )
    return tuple(modes), int(rigid.sum())


def mesh_cycle(packed, positions: int, q0: np.ndarray | None = None) -> MeshCycle:
    """The static equilibrium and its tangent stiffness at ``positions`` evenly spread over one mesh period.

    Position k is the time t_k = k T_mesh / P of the run (T_mesh = 2 pi / (z1
    omega), the mesh and the cages where the imposed rotation has carried
    them). The tangent beyond the linear elements is split by dofs: the mesh
    acts on the gear nodes only and the balls on the bearing nodes only, so
    the rows and columns of the gear dofs are the mesh's part, the rest the
    bearings'. The mesh stiffness along the line of action is
    d^T K_mesh d / (d^T d)^2 (exactly k for K_mesh = k d d^T).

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
    omega = float(packed.params.drive.reals[K.OP_OMEGA])
    z1 = int(packed.params.mesh.ints[0, K.I_Z1])
    period = 2.0 * math.pi / (z1 * omega)
    times = np.arange(positions) * period / positions
    k_lin = packed.linear.stiffness
    d = mesh_vector(packed)
    gear = np.zeros(len(packed.params.linear.minv), bool)
    gear[packed.params.mesh.dofs.ravel()] = True
    block = np.outer(gear, gear)
    eq, tan, mesh, bear, k = [], [], [], [], []
    for i, t in enumerate(times):
        q = q0 if (i == 0 and q0 is not None) else static_equilibrium(packed, t=float(t))
        kt = linearized_stiffness(packed, q, float(t))
        extra = kt - k_lin
        km = np.where(block, extra, 0.0)
        eq.append(q)
        tan.append(kt)
        mesh.append(km)
        bear.append(extra - km)
        k.append(float(d @ km @ d) / float(d @ d) ** 2)
    return MeshCycle(
        times_s=times,
        equilibria=np.array(eq),
        tangents=np.array(tan),
        mesh_tangents=np.array(mesh),
        bearing_tangents=np.array(bear),
        mesh_stiffness_n_per_m=np.array(k),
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
    (:func:`cmsim.dynamics.simulate.prepare`: the mesh table at the run's
    gear-1 torque, the bearings, the couplings), the static equilibrium and
    its tangent are solved over the mesh cycle (:func:`mesh_cycle`) and the
    system M, C, K (:mod:`cmsim.dynamics.modes`) is solved by :func:`linear_modes`.

    Parameters
    ----------
    transmission : Transmission
        The machine (SI units).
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
        Positions over the mesh period, 1 to 4096 (1: the start of a run only).
    get_table, get_compliance : callable, optional
        The mesh table at a gear-1 torque [N m] and the compliance table (the
        CLI passes its cached readers); default: built.

    Returns
    -------
    ModalAnalysis

    Raises
    ------
    InputError
        For a torque, choice or option out of range, or an equilibrium that
        does not converge.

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
    k = cycle.mesh_stiffness_n_per_m
    k_lin = packed.linear.stiffness
    if mesh_stiffness == "mean":
        km = cycle.mesh_tangents.mean(axis=0)
        stiffness = k_lin + cycle.bearing_tangents.mean(axis=0) + km
        k_used = float(k.mean())
    else:
        i = int(np.argmin(k) if mesh_stiffness == "min" else np.argmax(k))
        km = cycle.mesh_tangents[i]
        stiffness = cycle.tangents[i]
        k_used = float(k[i])
    mass, damping = packed.linear.mass, packed.linear.damping
    modes, rigid = linear_modes(mass, damping, stiffness, km)
    mesh_mode = max(modes, key=lambda m: m.mesh_energy_share)
    return ModalAnalysis(
        modes=modes,
        mesh_mode_hz=mesh_mode.frequency_hz,
        torque_nm=torque_nm,
        mesh_stiffness=mesh_stiffness,
        mesh_stiffness_n_per_m=k_used,
        mesh_stiffness_range_n_per_m=(float(k.min()), float(k.mean()), float(k.max())),
        rigid_body_modes=rigid,
        mass=mass,
        damping=damping,
        stiffness=stiffness,
        mesh_matrix=km,
        cycle=cycle,
    )


def campbell_excitations(transmission, harmonics: int = 5) -> dict[str, float]:
    """The excitation frequencies of a Campbell diagram per unit input speed [Hz/rpm].

    The gear mesh frequency GMF = z1 n / 60 and its harmonics 2 ... ``harmonics``,
    and the rotation of each shaft (1x): n / 60 and (z1 / z2) n / 60, n the input speed [rpm].

    Parameters
    ----------
    transmission : Transmission
        Its numbers of teeth.
    harmonics : int
        Highest GMF harmonic, >= 1.

    Returns
    -------
    dict
        Label (``"1x GMF"``, ..., ``"shaft 1 (1x)"``, ``"shaft 2 (1x)"``) to Hz per rpm.

    References
    ----------
    .. [1] R. B. Randall, *Vibration-based Condition Monitoring*, Wiley 2011,
       section 2.2 (gear mesh and shaft frequencies).
    """
    z1, z2 = transmission.gear1.teeth, transmission.gear2.teeth
    per_rpm = rpm_to_hz(1.0)  # shaft 1's rotation frequency per rpm [Hz]
    lines = {f"{h}x GMF": h * z1 * per_rpm for h in range(1, harmonics + 1)}
    lines["shaft 1 (1x)"] = per_rpm
    lines["shaft 2 (1x)"] = z1 / z2 * per_rpm
    return lines
