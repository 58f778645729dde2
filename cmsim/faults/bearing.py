"""Bearing faults: localized defects, waviness and wear of the 2-D Hertzian ball bearing.

The bearing model (:mod:`cmsim.dynamics._kernels`) puts ball j at the angle
psi_j(t) = cage angle + 2 pi j / Z + slip_j(t) and gives it the deflection

    delta_j = x cos psi_j + y sin psi_j - c - e_j(t),   force K delta_j^1.5 if delta_j > 0,

with (x, y) the deviation of the bearing node (the kernel's x and y, y the
line of centres), c the radial play and e_j the fault term of this module:
a loss of deflection where the ball meets a defect (e_j >= 0), or the
waviness of a race (either sign). Angles are measured from the x axis
towards y, in the fixed (housing) frame.

Faults
------
:class:`RaceDefect`
    A localized defect (spall) of angular width w / r on a race of radius
    r = race diameter / 2. On the outer race it is fixed at ``angle_deg``
    (default: in the load zone, the direction of the bearing's static load,
    resolved by :func:`cmsim.dynamics.simulate.prepare` after the static
    equilibrium); on the inner race it turns with its shaft (``angle_deg`` at
    t = 0, then the nominal shaft rotation: omega on shaft 1,
    -omega z1 / z2 on shaft 2). A ball at angular distance u from the
    defect's centre loses

        e = h cos(pi u / (w / r))   for |u| < w / (2 r),  else 0,

    a half-sine over the defect's width, of depth h = min(depth, s) with
    s = D/2 - sqrt((D/2)^2 - (w/2)^2) the sagitta of the ball over the
    defect: a ball cannot reach the bottom of a defect narrower than itself
    (N. Sawalhi & R. B. Randall, "Simulating gear and bearing interactions in
    the presence of faults, Part I", MSSP 22 (2008) 1924-1951, section 3.2;
    the race is taken as flat at the scale of the defect).

    ``profile = "edged"`` gives a spall its sharp edges instead: the ball
    pivots on the nearer edge, its centre dropping by R - sqrt(R^2 - s^2)
    (R = D/2, s = r (w / (2 r) - |u|) the distance from that edge along the
    race), until it reaches the bottom h:

        e = min(h, R - sqrt(R^2 - s^2))   for |u| < w / (2 r),  else 0.

    The entry and exit take a length sqrt(2 R h) whatever the width, so a
    wider spall keeps its steep edges and holds the ball off longer (the
    rectangular spall of Sawalhi & Randall 2008 with the ball's path over its
    edges; A. Moazen Ahmadi, D. Petersen & C. Howard, "A nonlinear dynamic
    vibration model of defective bearings - the importance of modelling the
    finite size of rolling elements", MSSP 52-53 (2015) 309-326).
    The half-sine instead widens its slopes with the width: a growing spall
    is the edged one. Where the edged path kinks (at the centre of a spall
    the ball does not bottom in, else where it lands on the bottom and where
    it leaves it) the ball's radial velocity jumps, and the race gives its
    mass that momentum in a Hertzian impact (:func:`edge_impact`): a
    half-sine force of that impulse and Hertz's contact time, added to the
    ball's contact force while the rings press the ball (their approach
    at it exceeds the play: a ball out of the load zone is not driven
    along the path). The balls are otherwise massless (their force
    passes to both rings at once), and the impact's size and duration are
    those of the run's reference speed.
:class:`BallDefect`
    A defect on one ball, turning with the ball's spin relative to the cage
    at the ball spin frequency BSF (:func:`cmsim.geometry.bearing.orders_of_bearing`,
    with the run's mean cage slip). It faces the outer race when the spin
    angle phi = BSF t (2 pi BSF t in rad with BSF in Hz) is 0 and the inner race
    when it is pi, so it strikes twice per spin revolution (2 x BSF): the same
    half-sine of depth min(depth, s) over the angular width w / (D/2) of phi
    around 0 and pi.
:class:`Waviness`
    e_j = -A cos(n (psi_j - phi_0)) on the outer race, and
    e_j = -A cos(n (psi_j - phi_0 - Omega t)) on the inner race (turning with
    its shaft at Omega): a positive amplitude A is a bump at phi_0 that adds
    to the deflection of the ball on it. With balls loaded alike, only
    orders n = k Z +- 1 exert a net radial force on the rings, at k Z FTF for
    the outer race and at k Z (f_s - FTF) +- f_s for the inner race
    (H. Yhland, "A linear theory of vibrations caused by ball bearings with
    form errors operating at moderate speed", ASME J. Tribology 114 (1992)
    348-359; N. Tandon & A. Choudhury, Tribology Int. 32 (1999) 469-480,
    table 1). Under a radial load only the balls of the load zone carry, so
    other orders act too, most strongly those near k Z (k Z itself included);
    on the fixed outer race every line stays at a multiple of Z FTF.
:class:`ExtraClearance`
    Added to the radial play c of every ball (wear).

Labels
------
``label()`` gives (fault_type, fault_location, severity, severity_unit) for
dataset labels. The severity of a localized defect is its depth [m], the
severity key of a scenario's ``outer_race``, ``inner_race`` and ``ball``
faults (``depth_um``); the depth a ball reaches is the smaller of it and the
sagitta of the width (:func:`defect_depth_m`). Waviness is graded by its
amplitude [m], wear by the extra clearance [m].
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ..errors import InputError, did_you_mean
from ..nodes import BEARING_NODES
from ..validation import check_int, check_real, describe, range_error

__all__ = [
    "BEARING_FAULT_TYPES",
    "BALL_STEEL",
    "DEFECT_PROFILES",
    "BallDefect",
    "EdgeImpact",
    "ExtraClearance",
    "RaceDefect",
    "Waviness",
    "defect_depth_m",
    "edge_impact",
    "validate_bearing_faults",
]

RACES = ("outer", "inner")
#: a race defect's profiles (module doc)
DEFECT_PROFILES = ("half_sine", "edged")
#: a bearing's name: a letter or digit, then letters, digits, '_' or '-', at most 40 characters
_BEARING_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_\-]{0,39}")
#: the largest extra clearance accepted [m]
MAX_EXTRA_CLEARANCE_M = 1e-3
#: the largest waviness order accepted
MAX_WAVINESS_ORDER = 1000


def _check_node(value) -> str:
    """A bearing's name: on the seed's transmission its node (1b1, 1b2, 2b1, 2b2), on a drivetrain the name
    of one of its bearings (checked against the machine by :func:`validate_bearing_faults`)."""
    if not isinstance(value, str) or not _BEARING_NAME.fullmatch(value):
        raise InputError(
            "bearing",
            f"{describe(value)}, expected the name of a bearing; allowed: {', '.join(BEARING_NODES)} on the "
            "seed's transmission, a [[bearings]] name on a drivetrain",
        )
    return value


def _check_race(value) -> str:
    if not isinstance(value, str) or value not in RACES:
        shown = repr(value) if isinstance(value, str) else describe(value)
        hint = did_you_mean(value, RACES) if isinstance(value, str) else ""
        raise InputError("race", f"{shown} is not a race{hint}; allowed: 'outer', 'inner'")
    return value


def _set(obj, name, value):
    object.__setattr__(obj, name, value)


#: the balls' and races' steel (AISI 52100): Young's modulus [Pa], Poisson's ratio, density [kg/m^3]
BALL_STEEL = (208e9, 0.3, 7810.0)


@dataclass(frozen=True)
class EdgeImpact:
    """The impacts of a ball on an edged spall: kink offset [rad] (0: one kink at the centre, else two at
    +-offset from it), impulse [N s] and duration [s] of each (:func:`edge_impact`)."""

    offset_rad: float
    impulse_n_s: float
    duration_s: float


def edge_impact(
    width_m: float,
    depth_m: float,
    ball_diameter_m: float,
    race_diameter_m: float,
    relative_speed_rad_s: float,
) -> EdgeImpact:
    """The impacts a ball of mass m takes where its path over an edged spall kinks.

    The path (module doc, ``profile = "edged"``) has a slope dE/ds = s / sqrt(R^2 - s^2) at s from an
    edge. Where its slope jumps by Delta, the ball's radial velocity jumps by V = Delta v, with
    v = r |omega| the speed of its contact along the race (r the race radius, omega the ball's angular
    speed about the defect): the race gives it the impulse J = m V. A spall no deeper than the ball's
    sagitta over it (h = sagitta) kinks once, at its centre, where the ball passes from the leading edge
    to the trailing one: Delta = 2 c / sqrt(R^2 - c^2), c = w / 2 (its strike on the trailing edge, which
    grows with the width; A. Moazen Ahmadi, D. Petersen & C. Howard, MSSP 52-53 (2015) 309-326). A
    shallower one kinks twice, where the ball lands on the bottom and where it leaves it against the
    trailing edge, at s_b = sqrt(2 R h - h^2) from each edge: Delta = s_b / (R - h).

    Each impact lasts Hertz's time of a sphere on a flat at approach speed V,
    t_c = 2.87 (m^2 / (R E*^2 V))^(1/5), 1/E* = 2 (1 - nu^2) / E (K. L. Johnson, *Contact
    Mechanics*, 1985, eq. 11.24); the race's mass is taken as infinite and the ball's as that of a steel
    sphere (:data:`BALL_STEEL`).

    Parameters
    ----------
    width_m, depth_m : float
        The spall's width along the race and depth [m].
    ball_diameter_m, race_diameter_m : float
        Ball D and raceway diameters [m].
    relative_speed_rad_s : float
        The ball's angular speed about the spall's centre [rad/s] (cage speed less the race's).

    Returns
    -------
    EdgeImpact
        Offset of the kinks from the centre [rad of the race], impulse [N s] and duration [s] of each.
    """
    e, nu, rho = BALL_STEEL
    radius, race_r = 0.5 * ball_diameter_m, 0.5 * race_diameter_m
    h = defect_depth_m(width_m, depth_m, ball_diameter_m)
    half = min(0.5 * width_m, radius)
    sagitta = radius - math.sqrt(radius * radius - half * half)
    if h >= sagitta:  # the ball never reaches the bottom: one kink at the centre
        offset = 0.0
        jump = 2.0 * half / max(math.sqrt(radius * radius - half * half), 1e-12 * radius)
    else:
        s_b = math.sqrt(2.0 * radius * h - h * h)
        offset = 0.5 * width_m / race_r - s_b / race_r
        jump = s_b / (radius - h)
    speed = jump * race_r * abs(relative_speed_rad_s)
    mass = rho * math.pi * ball_diameter_m**3 / 6.0
    if speed <= 0.0:
        return EdgeImpact(offset, 0.0, 0.0)
    e_star = e / (2.0 * (1.0 - nu * nu))
    duration = 2.87 * (mass * mass / (radius * e_star * e_star * speed)) ** 0.2
    return EdgeImpact(offset, mass * speed, duration)


def defect_depth_m(width_m: float, depth_m: float, ball_diameter_m: float) -> float:
    """Depth a ball reaches in a defect: min(depth, D/2 - sqrt((D/2)^2 - (w/2)^2)) [m] (module doc)."""
    r = 0.5 * ball_diameter_m
    half = 0.5 * width_m
    sagitta = r - math.sqrt(max(r * r - half * half, 0.0))
    return min(depth_m, sagitta)


@dataclass(frozen=True)
class RaceDefect:
    """A localized defect (spall) on a race (see the module doc for the profile).

    Parameters
    ----------
    bearing : str
        Bearing node: "1b1", "1b2", "2b1" or "2b2".
    race : {"outer", "inner"}
        The race that carries the defect.
    width_m : float
        Width along the rolling direction [m], > 0 and narrower than the
        race circumference / Z (checked against the transmission by
        :func:`validate_bearing_faults`).
    depth_m : float
        Depth [m], > 0 and < the ball radius; the ball reaches at most the
        sagitta of the width.
    angle_deg : float or None
        Angle of the defect's centre [deg] from the x axis towards y: fixed
        for the outer race, at t = 0 for the inner race. None: for the outer
        race, the direction of the bearing's static load (the load zone); for
        the inner race, 0.
    profile : {"half_sine", "edged"}
        The ball's loss of deflection over the defect (module doc): a
        half-sine over the width, or the path of the ball over a spall's
        sharp edges.
    """

    bearing: str
    race: str
    width_m: float
    depth_m: float
    angle_deg: float | None = None
    profile: str = "half_sine"

    def __post_init__(self):
        _set(self, "bearing", _check_node(self.bearing))
        _set(self, "race", _check_race(self.race))
        _set(self, "width_m", check_real("width_m", self.width_m, gt=0.0))
        _set(self, "depth_m", check_real("depth_m", self.depth_m, gt=0.0))
        if self.angle_deg is not None:
            _set(self, "angle_deg", check_real("angle_deg", self.angle_deg))
        if self.profile not in DEFECT_PROFILES:
            shown = repr(self.profile) if isinstance(self.profile, str) else describe(self.profile)
            hint = did_you_mean(self.profile, DEFECT_PROFILES) if isinstance(self.profile, str) else ""
            raise InputError("profile", f"{shown} is not a defect profile{hint}; allowed: 'half_sine', 'edged'")

    def label(self) -> tuple[str, str, float, str]:
        """("outer_race_defect" or "inner_race_defect", "<node>:<race>", depth [m], "m")."""
        return f"{self.race}_race_defect", f"{self.bearing}:{self.race}", self.depth_m, "m"


@dataclass(frozen=True)
class BallDefect:
    """A localized defect on one ball, meeting the outer race at spin angle 0 and the inner at pi.

    Parameters
    ----------
    bearing : str
        Bearing node: "1b1", "1b2", "2b1" or "2b2".
    width_m : float
        Width [m], > 0 and narrower than half the ball's circumference
        (pi D / 2, so that the two strikes of a spin revolution stay apart).
    depth_m : float
        Depth [m], > 0 and < the ball radius; at most the sagitta of the width is reached.
    ball : int
        Index of the ball, in [0, Z) (ball j sits at cage angle + 2 pi j / Z).
    """

    bearing: str
    width_m: float
    depth_m: float
    ball: int = 0

    def __post_init__(self):
        _set(self, "bearing", _check_node(self.bearing))
        _set(self, "width_m", check_real("width_m", self.width_m, gt=0.0))
        _set(self, "depth_m", check_real("depth_m", self.depth_m, gt=0.0))
        _set(self, "ball", check_int("ball", self.ball, ge=0))

    def label(self) -> tuple[str, str, float, str]:
        """("ball_defect", "<node>:ball<j>", depth [m], "m")."""
        return "ball_defect", f"{self.bearing}:ball{self.ball}", self.depth_m, "m"


@dataclass(frozen=True)
class Waviness:
    """Waviness of order n of a race: e_j = -A cos(n (psi_j - phase)) (module doc).

    Parameters
    ----------
    bearing : str
        Bearing node: "1b1", "1b2", "2b1" or "2b2".
    race : {"outer", "inner"}
        Outer race (fixed) or inner race (turning with its shaft).
    order : int
        Number of waves around the race, >= 1.
    amplitude_m : float
        Amplitude A [m], >= 0 and < half the ball diameter; positive is a
        bump at ``phase_deg``.
    phase_deg : float
        Angle of a crest [deg] (for the inner race at t = 0).
    """

    bearing: str
    race: str
    order: int
    amplitude_m: float
    phase_deg: float = 0.0

    def __post_init__(self):
        _set(self, "bearing", _check_node(self.bearing))
        _set(self, "race", _check_race(self.race))
        _set(self, "order", check_int("order", self.order, ge=1, le=MAX_WAVINESS_ORDER))
        _set(self, "amplitude_m", check_real("amplitude_m", self.amplitude_m, ge=0.0))
        _set(self, "phase_deg", check_real("phase_deg", self.phase_deg))

    def label(self) -> tuple[str, str, float, str]:
        """("outer_race_waviness" or "inner_race_waviness", "<node>:<race>", amplitude [m], "m")."""
        return f"{self.race}_race_waviness", f"{self.bearing}:{self.race}", self.amplitude_m, "m"


@dataclass(frozen=True)
class ExtraClearance:
    """Extra radial play of a bearing (wear), added to every ball's play.

    Parameters
    ----------
    bearing : str
        Bearing node: "1b1", "1b2", "2b1" or "2b2".
    clearance_m : float
        Extra radial play [m], >= 0 and < 1 mm.
    """

    bearing: str
    clearance_m: float

    def __post_init__(self):
        _set(self, "bearing", _check_node(self.bearing))
        _set(self, "clearance_m", check_real("clearance_m", self.clearance_m, ge=0.0, lt=MAX_EXTRA_CLEARANCE_M))

    def label(self) -> tuple[str, str, float, str]:
        """("extra_clearance", "<node>", clearance [m], "m")."""
        return "extra_clearance", self.bearing, self.clearance_m, "m"


#: the fault classes a run accepts in ``RunOptions.bearing_faults``
BEARING_FAULT_TYPES = (RaceDefect, BallDefect, Waviness, ExtraClearance)


def check_fault_tuple(faults, field: str = "bearing_faults") -> tuple:
    """``faults`` as a tuple of bearing faults (a list is accepted), else InputError at ``field[i]``."""
    if isinstance(faults, (str, bytes)) or not isinstance(faults, (tuple, list)):
        raise InputError(
            field, f"{describe(faults)}, expected a tuple of RaceDefect, BallDefect, Waviness or ExtraClearance"
        )
    for i, fault in enumerate(faults):
        if not isinstance(fault, BEARING_FAULT_TYPES):
            raise InputError(
                f"{field}[{i}]", f"{describe(fault)}, expected a RaceDefect, BallDefect, Waviness or ExtraClearance"
            )
    return tuple(faults)


def validate_bearing_faults(faults, transmission, field: str = "bearing_faults") -> tuple:
    """Check the faults against the bearings of ``transmission``; return them as a tuple.

    Raises
    ------
    InputError
        At ``<field>[i].<name>``: a defect wider than the ball spacing (race
        circumference / Z) or, on a ball, than half its circumference; deeper
        than the ball radius; a ball index not in [0, Z); a waviness
        amplitude not below half the ball diameter.
    """
    faults = check_fault_tuple(faults, field)
    for i, fault in enumerate(faults):
        where = f"{field}[{i}]"
        if fault.bearing not in transmission.bearings:
            names = tuple(transmission.bearings)
            raise InputError(
                f"{where}.bearing",
                f"{fault.bearing!r} is not a bearing of the machine{did_you_mean(fault.bearing, names)}; "
                f"allowed: {', '.join(names)}",
            )
        brg = transmission.bearings[fault.bearing]
        z = brg.balls
        radius = 0.5 * brg.ball_diameter_m
        if isinstance(fault, RaceDefect):
            d_race = brg.outer_race_diameter_m if fault.race == "outer" else brg.inner_race_diameter_m
            spacing = math.pi * d_race / z
            if not fault.width_m < spacing:
                raise range_error(
                    f"{where}.width_m",
                    fault.width_m,
                    f"is a defect wider than the spacing of the balls on the {fault.race} race of bearing "
                    f"{fault.bearing} "
                    f"(pi x race diameter / {z} balls)",
                    gt=0.0,
                    lt=spacing,
                )
        if isinstance(fault, BallDefect):
            limit = 0.5 * math.pi * brg.ball_diameter_m
            if not fault.width_m < limit:
                raise range_error(
                    f"{where}.width_m",
                    fault.width_m,
                    f"is a defect wider than half the circumference of a ball of bearing {fault.bearing}",
                    gt=0.0,
                    lt=limit,
                )
            if not fault.ball < z:
                raise range_error(
                    f"{where}.ball", fault.ball, f"is not a ball of bearing {fault.bearing} ({z} balls)", ge=0, le=z - 1
                )
        if isinstance(fault, (RaceDefect, BallDefect)) and not fault.depth_m < radius:
            raise range_error(
                f"{where}.depth_m",
                fault.depth_m,
                f"is a defect deeper than the ball radius of bearing {fault.bearing}",
                gt=0.0,
                lt=radius,
            )
        if isinstance(fault, Waviness) and not fault.amplitude_m < radius:
            raise range_error(
                f"{where}.amplitude_m",
                fault.amplitude_m,
                f"is not below half the ball diameter of bearing {fault.bearing}",
                ge=0.0,
                lt=radius,
            )
    return faults
