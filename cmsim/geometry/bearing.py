"""Kinematic frequencies of a rolling bearing with a rotating inner ring.

With the outer ring fixed, the inner ring turning at f_r, pitch diameter d_m,
ball diameter D, contact angle beta and gamma = D cos(beta) / d_m (rolling
without slip):

    FTF  = f_r (1 - gamma) / 2                  cage (fundamental train)
    BPFO = Z FTF = Z f_r (1 - gamma) / 2        ball pass, outer race
    BPFI = Z (f_r - FTF) = Z f_r (1 + gamma)/2  ball pass, inner race
    BSF  = f_r d_m (1 - gamma^2) / (2 D)        ball spin

Cage slip s (mean fraction by which the cage lags its kinematic speed) turns
the cage speed into (1 - s) FTF; the lines that follow the cage
(BPFO = Z FTF, BPFI = Z (f_r - FTF)) move with it, and the ball spin, which
follows the ball's rolling against the cage, is taken as (1 - s) BSF.

References: T. A. Harris & M. N. Kotzalas, *Rolling Bearing Analysis*, 5th ed.,
CRC 2007, vol. 1, ch. 8; R. B. Randall & J. Antoni, "Rolling element bearing
diagnostics - a tutorial", Mech. Syst. Signal Process. 25 (2011) 485-520, eqs. (1)-(4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..units import deg_to_rad

__all__ = ["BearingOrders", "bearing_orders", "orders_of_bearing"]


@dataclass(frozen=True)
class BearingOrders:
    """Bearing defect frequencies as orders of the shaft (inner ring) speed [-]."""

    ftf: float
    bpfo: float
    bpfi: float
    bsf: float

    def hz(self, shaft_hz: float) -> dict[str, float]:
        """The frequencies [Hz] at a shaft rotation frequency [Hz]."""
        return {
            "ftf_hz": self.ftf * shaft_hz,
            "bpfo_hz": self.bpfo * shaft_hz,
            "bpfi_hz": self.bpfi * shaft_hz,
            "bsf_hz": self.bsf * shaft_hz,
        }


def bearing_orders(
    balls: int,
    ball_diameter_m: float,
    pitch_diameter_m: float,
    contact_angle_rad: float = 0.0,
    cage_slip: float = 0.0,
) -> BearingOrders:
    """Bearing defect frequencies FTF, BPFO, BPFI and BSF as orders of the shaft speed (see module doc).

    Parameters
    ----------
    balls : int
        Number of rolling elements Z.
    ball_diameter_m, pitch_diameter_m : float
        Ball diameter D and pitch diameter d_m [m].
    contact_angle_rad : float
        Contact angle beta [rad].
    cage_slip : float
        Mean cage slip s in [0, 1) [-]: 0 is pure rolling.

    Returns
    -------
    BearingOrders
        The four frequencies as orders of the inner-ring speed [-]
        (:meth:`BearingOrders.hz` gives them in Hz).

    Raises
    ------
    ValueError
        If ``cage_slip`` is not in [0, 1).

    References
    ----------
    .. [1] T. A. Harris & M. N. Kotzalas, *Rolling Bearing Analysis*, 5th ed.,
       CRC 2007, vol. 1, ch. 8.
    .. [2] R. B. Randall & J. Antoni, "Rolling element bearing diagnostics -
       a tutorial", Mech. Syst. Signal Process. 25 (2011) 485-520, eqs.
       (1)-(4), doi:10.1016/j.ymssp.2010.07.017.

    Examples
    --------
    >>> orders = bearing_orders(8, 0.0079375, 0.03904)
    >>> round(orders.bpfo, 4), round(orders.bpfi, 4)
    (3.1867, 4.8133)
    """
    if not 0.0 <= cage_slip < 1.0:
        raise ValueError(f"cage_slip must be in [0, 1), got {cage_slip}")
    gamma = ball_diameter_m * math.cos(contact_angle_rad) / pitch_diameter_m
    ftf = 0.5 * (1.0 - gamma) * (1.0 - cage_slip)
    return BearingOrders(
        ftf=ftf,
        bpfo=balls * ftf,
        bpfi=balls * (1.0 - ftf),
        bsf=pitch_diameter_m / (2.0 * ball_diameter_m) * (1.0 - gamma**2) * (1.0 - cage_slip),
    )


def orders_of_bearing(bearing, cage_slip: float = 0.0) -> BearingOrders:
    """:func:`bearing_orders` of a :class:`cmsim.transmission.BallBearing` (its contact angle in degrees).

    Parameters
    ----------
    bearing : BallBearing
        Balls, ball and pitch diameters [m], contact angle [deg].
    cage_slip : float
        Mean cage slip s in [0, 1) [-].

    Returns
    -------
    BearingOrders
        FTF, BPFO, BPFI and BSF as orders of the shaft speed [-].

    References
    ----------
    .. [1] T. A. Harris & M. N. Kotzalas, *Rolling Bearing Analysis*, 5th ed.,
       CRC 2007, vol. 1, ch. 8.
    """
    return bearing_orders(
        bearing.balls,
        bearing.ball_diameter_m,
        bearing.pitch_diameter_m,
        deg_to_rad(bearing.contact_angle_deg),
        cage_slip,
    )
