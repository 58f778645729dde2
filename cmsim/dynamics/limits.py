"""Operating limits a run of the dynamic model survives, derived from the model itself.

What breaks, measured on the paper's transmission (1000 rpm, 10 ms records):
up to 10 kN m the run completes; from about 28 kN m it stops at its first step
as "diverged", because the static equilibrium it starts from is already beyond
the integration's divergence limits (:data:`~cmsim.dynamics.simulate.DIVERGENCE_LIMIT_M`
= 1 mm, :data:`~cmsim.dynamics.simulate.DIVERGENCE_LIMIT_RAD` = 0.5 rad): the
largest static deviation grows about linearly with the torque (22.7 um at
100 N m, 442 um at 10 kN m, 1.06 mm at 30 kN m, all at gear 2's node; the
output inertia turns 0.41 rad at 30 kN m). Speed never diverges up to
1e5 rpm, but with one RK4 step per sample the mesh period gets 8 steps at
20 000 rpm and the first GMF harmonic of a bearing force comes out 5 % off
(16 steps: 0.35 %, 32 and more: converged), so the step keeps at least
:data:`~cmsim.dynamics.options.STEPS_PER_MESH_PERIOD` steps per mesh period
(:meth:`~cmsim.dynamics.options.RunOptions.substeps_per_sample`).

The limits:

- **Tooth contact law.** The Weber-Banaschek local approach of a tooth contact
  (:class:`~cmsim.contact.hertz.LocalContactLaw`) is delta(F) = F (alpha -
  beta ln F); its stiffness d delta / dF = alpha - beta (ln F + 1) is positive
  only for F < F* = exp(alpha / beta - 1), where the Hertz half-width has
  grown to about the depth of the reference point (the law is the deep-point
  limit h >> a). Beyond F* the LTCA and the original model would solve a
  contact that softens to a negative stiffness. The gear-1 torque limit is
  the smallest F*_j |lever1_j| over the working-flank contacts of one mesh
  period (the whole load on one pair, as in single contact); for the paper's
  teeth F* = 3.7e5 N, 15.6 kN m.
- **Static deflection.** The static equilibrium at the largest torque must
  exist and keep every deviation below :data:`STATIC_FRACTION` of the
  divergence limits, leaving the other half to the vibration about it.
- **Step rate.** RK4 steps per simulated second (the sample rate times the
  steps per sample that the highest natural frequency and the mesh frequency
  need) at most :data:`MAX_STEP_RATE_HZ`; an explicit ``substeps`` must keep
  omega_max h below RK4's stability limit :data:`RK4_STABILITY`.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "MAX_STEP_RATE_HZ",
    "RK4_STABILITY",
    "STATIC_FRACTION",
    "StaticState",
    "contact_torque_limit_nm",
    "static_state",
]

#: share of the divergence limits the static deviations may take
STATIC_FRACTION = 0.5
#: most RK4 steps per simulated second a run may need: about 20 s of computing per simulated second
#: (0.16 s per 75 000 steps of the paper's model), a highest natural frequency up to 2.4 MHz (omega h = 1.5);
#: the paper's machine needs 75 000 (one step per sample at 75 kHz, highest mode 16 kHz)
MAX_STEP_RATE_HZ = 1.0e7
#: omega h at which classical RK4 becomes unstable on an undamped oscillator (2 sqrt 2)
RK4_STABILITY = 2.0 * math.sqrt(2.0)
#: positions per mesh period of the coarse table of the static check (the deflection is a mean)
_CHECK_POSITIONS = 16


@functools.lru_cache(maxsize=32)
def contact_torque_limit_nm(transmission) -> float:
    """Largest gear-1 torque one tooth contact carries within the range of its local law (module doc).

    min over the working-flank candidates of one mesh period (unloaded separation below the LTCA's
    candidate limit) of exp(alpha / beta - 1) |lever1|; healthy teeth, analytic compliance (the local
    law is the same for the finite-element one).

    Parameters
    ----------
    transmission : Transmission
        The gear pair (geometry [m], materials [Pa], face width [m]).

    Returns
    -------
    float
        The torque on gear 1 [N m]; inf if no contact limits it.

    References
    ----------
    .. [1] C. Weber & K. Banaschek, *Formänderung und Profilrücknahme bei
       gerad- und schrägverzahnten Rädern*, Schriftenreihe Antriebstechnik 11,
       Vieweg 1953 (the local approach delta(F) = F (alpha - beta ln F)).
    """
    from ..contact.candidates import WORKING
    from ..contact.ltca import _GAP_LIMIT_M, ContactModel

    model = ContactModel(transmission)
    pair = model.pair
    pitch = 2.0 * math.pi / pair.tooth1.teeth
    start = pair.gear1_rotation_for_contact_rad(pair.start_of_contact_m)
    theta = start + np.arange(64) * pitch / 64
    geo = model.geometry(theta)
    law = model.local_law(geo, *model.body_loads(geo))
    use = np.isfinite(geo.gap_m) & (geo.gap_m < _GAP_LIMIT_M) & (geo.flank[None, :] == WORKING)
    with np.errstate(over="ignore", invalid="ignore"):
        torque = np.exp(np.broadcast_to(law.alpha, geo.gap_m.shape) / law.beta - 1.0) * np.abs(geo.lever1_m)
    torque = torque[use & np.isfinite(torque)]
    return float(torque.min()) if torque.size else math.inf


@dataclass(frozen=True)
class StaticState:
    """The static equilibrium of a run: its largest deviations and the highest natural frequency."""

    deflection_m: float  # largest translation deviation
    deflection_dof: str
    rotation_rad: float  # largest rotation deviation
    rotation_dof: str
    highest_frequency_hz: float


@functools.lru_cache(maxsize=64)
def static_state(transmission, torque_nm: float, speed_rpm: float, friction: float = 0.0) -> StaticState:
    """Static equilibrium of the healthy transmission (or drivetrain) at a load torque [N m] and input speed [rpm].

    A coarse mesh table (16 positions, analytic compliance) at the run's gear-1 torque; the deviations
    are means over the mesh cycle, which is what the limits compare.

    Raises
    ------
    InputError
        At "equilibrium" if it does not converge.
    """
    from ..geometry.pair import pair_geometry
    from ..stiffness.build import build_mesh_table
    from .equilibrium import natural_frequencies_hz, static_equilibrium
    from .options import RunOptions
    from .pack import pack_parameters
    from .trains import is_drivetrain, pack_drivetrain

    options = RunOptions(
        torque_nm=torque_nm, speed_rpm=speed_rpm, duration_s=1.0, friction=friction, positions=_CHECK_POSITIONS
    )
    if is_drivetrain(transmission) and transmission.as_transmission() is None:
        packed = pack_drivetrain(transmission, dataclasses.replace(options, seed=0))
    else:
        if is_drivetrain(transmission):
            transmission = transmission.as_transmission()
        gear1 = torque_nm * transmission.gear1.teeth / transmission.gear2.teeth
        table = build_mesh_table(transmission, gear1, positions=_CHECK_POSITIONS)
        packed = pack_parameters(transmission, table, options, 0, pair_geometry(transmission))
    q = static_equilibrium(packed)
    rot = packed.params.roles.rotation
    it = int(np.argmax(np.where(rot, 0.0, np.abs(q))))
    ir = int(np.argmax(np.where(rot, np.abs(q), 0.0)))
    highest = float(natural_frequencies_hz(packed, q).max())
    names = packed.layout.names
    return StaticState(float(abs(q[it])), names[it], float(abs(q[ir])), names[ir], highest)
