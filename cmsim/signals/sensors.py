"""From bearing forces to what an accelerometer on the housing reads.

The transfer path from a bearing's force to the housing acceleration at that
bearing is a single linear mode: a local housing mass m on a stiffness tuned
to the resonance f_n with damping ratio zeta, driven by the force F that the
bearing transmits,

    m (x'' + 2 zeta w_n x' + w_n^2 x) = F,   a = x'',
    H(s) = a / F = s^2 / (m (s^2 + 2 zeta w_n s + w_n^2)),  w_n = 2 pi f_n.

It is discretised by the bilinear transform, pre-warped at f_n, so the
resonance sits where it should on the 75 kHz grid. Defaults: f_n = 4 kHz,
zeta = 0.05, m = 2 kg. Local housing modes near the bearing seats of small
gearboxes lie in the 2-10 kHz range, where envelope analysis looks for
bearing faults, and structural damping ratios of bolted steel housings are a
few per cent (R. B. Randall, *Vibration-based Condition Monitoring*, Wiley
2011, ch. 5; Randall & Antoni, MSSP 25 (2011) 485-520, section 3); 2 kg is
the order of a housing wall's effective mass for a 200 mm gearbox. Sensor
noise is white and Gaussian at a given signal-to-noise ratio.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from ..validation import check_real

__all__ = ["TransferPath", "housing_acceleration", "add_noise", "tacho_pulses"]


@dataclass(frozen=True)
class TransferPath:
    """A single-mode path from bearing force [N] to housing acceleration [m/s^2]."""

    resonance_hz: float = 4000.0
    damping_ratio: float = 0.05
    effective_mass_kg: float = 2.0

    def __post_init__(self):
        object.__setattr__(self, "resonance_hz", check_real("resonance_hz", self.resonance_hz, gt=0.0))
        object.__setattr__(self, "damping_ratio", check_real("damping_ratio", self.damping_ratio, gt=0.0, lt=1.0))
        object.__setattr__(self, "effective_mass_kg", check_real("effective_mass_kg", self.effective_mass_kg, gt=0.0))

    def digital_filter(self, fs: float) -> tuple[np.ndarray, np.ndarray]:
        """(b, a) of the discrete filter at sample rate fs (bilinear, pre-warped at the resonance)."""
        if self.resonance_hz >= fs / 2:
            raise ValueError(f"the resonance {self.resonance_hz} Hz is above the Nyquist frequency {fs / 2} Hz")
        wn = 2.0 * math.pi * self.resonance_hz
        num = (1.0 / self.effective_mass_kg, 0.0, 0.0)
        den = (1.0, 2.0 * self.damping_ratio * wn, wn * wn)
        return _prewarped(num, den, fs, self.resonance_hz)


@lru_cache(maxsize=64)
def _prewarped(num, den, fs, f0):
    """Bilinear transform with the frequency warping corrected at f0 (cached: paths repeat)."""
    k = 2.0 * math.pi * f0 / math.tan(math.pi * f0 / fs)  # replaces 2 fs
    return signal.bilinear(list(num), list(den), fs=k / 2.0)


def housing_acceleration(force_n, fs: float, path: TransferPath = TransferPath(), *, axis: int = -1):
    """Housing acceleration from a bearing force through a single-mode transfer path (see module doc).

    The static part of the force carries no acceleration; the filter starts
    from rest on the mean-removed force.

    Parameters
    ----------
    force_n : array_like
        Bearing force F [N], time along ``axis``.
    fs : float
        Sample rate [Hz]; the resonance must lie below fs / 2.
    path : TransferPath
        Resonance f_n [Hz], damping ratio zeta [-] and effective mass m [kg].
    axis : int
        The time axis.

    Returns
    -------
    numpy.ndarray
        Acceleration a [m/s^2], the shape of ``force_n``.

    Raises
    ------
    ValueError
        If the resonance is at or above the Nyquist frequency.

    References
    ----------
    .. [1] R. B. Randall, *Vibration-based Condition Monitoring*, Wiley 2011,
       ch. 5, doi:10.1002/9780470977668.
    .. [2] R. B. Randall & J. Antoni, "Rolling element bearing diagnostics -
       a tutorial", Mech. Syst. Signal Process. 25 (2011) 485-520, section 3,
       doi:10.1016/j.ymssp.2010.07.017.
    """
    b, a = path.digital_filter(fs)
    f = np.asarray(force_n, dtype=float)
    f = f - f.mean(axis=axis, keepdims=True)
    return signal.lfilter(b, a, f, axis=axis)


def add_noise(x: ArrayLike, snr_db: float, rng: np.random.Generator, *, axis: int = -1) -> np.ndarray:
    """x plus white Gaussian noise whose power is that of x's fluctuation over 10^(snr/10).

    Parameters
    ----------
    x : array_like
        Signal, any unit, time along ``axis``.
    snr_db : float
        Signal-to-noise ratio [dB]: 10 log10(var(x) / sigma^2).
    rng : numpy.random.Generator
        Source of the noise.
    axis : int
        The time axis (the variance is taken along it).

    Returns
    -------
    numpy.ndarray
        x + sigma N(0, 1), in the unit of x.
    """
    x = np.asarray(x, dtype=float)
    power = np.var(x, axis=axis, keepdims=True)
    sigma = np.sqrt(power / 10.0 ** (snr_db / 10.0))
    return x + sigma * rng.standard_normal(x.shape)


def tacho_pulses(angle_rad: ArrayLike, pulses_per_rev: int = 1, width: float = 0.02) -> np.ndarray:
    """A 0/1 pulse train: the leading ``width`` fraction of each 1/pulses_per_rev of a turn is 1.

    Parameters
    ----------
    angle_rad : array_like
        Shaft angle [rad].
    pulses_per_rev : int
        Pulses per revolution.
    width : float
        Fraction of each pulse period that is high [-].

    Returns
    -------
    numpy.ndarray
        The pulse train [-], float64, 0 or 1.
    """
    frac = np.mod(np.asarray(angle_rad) * pulses_per_rev / (2.0 * math.pi), 1.0)
    return (frac < width).astype(np.float64)
