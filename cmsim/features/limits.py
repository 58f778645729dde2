"""Which lines the features can read from a record, known before the record exists.

:func:`~cmsim.features.extract.extract_features` reads every line from a
spectrum of the record; a line out of that spectrum's reach comes out NaN.
These pure functions give the reach from the record length n and the sample
rate fs [Hz] alone, so that a request beyond it can be refused before any
integration:

- GMF harmonics and their sidebands (:func:`.spectrum._lines_from_rfft`): a
  line f is read only for 0 < f < fs / 2 (the Nyquist frequency).
- Envelope lines (:func:`.envelope._peak_in_tolerance`): the envelope of the
  band has M samples (:func:`.envelope.envelope_length`), its spectrum bins of
  df = fs / n up to f_top = (M // 2) df; a line f is searched within
  +-max(ENV_MIN_BINS df, ENV_REL_TOL f), which must end at or below f_top, so
  f <= min(f_top - ENV_MIN_BINS df, f_top / (1 + ENV_REL_TOL)).
- The record itself: the flat-top kernel reads the bins k - 4 .. k + 4 of
  each line (five cosine terms, :data:`.spectrum.FLATTOP_COEFFICIENTS`), so
  the one-sided spectrum needs at least 9 bins (n >= 16 samples); and the
  envelope band must hold at least one bin, which bins of df <= f_hi - f_lo
  (a record of at least 1 / (f_hi - f_lo) seconds) always do.
"""

from __future__ import annotations

from .envelope import band_bins, envelope_length
from .extract import ENV_MIN_BINS, ENV_REL_TOL
from .spectrum import FLATTOP_COEFFICIENTS

__all__ = [
    "MIN_FEATURE_SAMPLES",
    "band_holds_a_bin",
    "envelope_line_limit_hz",
    "mesh_line_limit_hz",
]

#: shortest record [samples] whose one-sided spectrum holds the flat-top kernel of one line (2 x 4 + 1 bins)
MIN_FEATURE_SAMPLES = 4 * (len(FLATTOP_COEFFICIENTS) - 1)


def mesh_line_limit_hz(fs: float) -> float:
    """The Nyquist frequency fs / 2 [Hz]: every GMF harmonic and sideband must lie strictly below it."""
    return 0.5 * fs


def band_holds_a_bin(n: int, fs: float, band_hz) -> bool:
    """Whether the envelope band (low, high) [Hz] holds an rfft bin (DC excluded) of n samples at fs [Hz]."""
    k_lo, k_hi = band_bins(n, fs, band_hz)
    return k_hi >= k_lo


def envelope_line_limit_hz(n: int, fs: float, band_hz) -> float:
    """Highest envelope line [Hz] the envelope spectrum of an n-sample record at fs [Hz] can read (module doc)."""
    df = fs / n
    top = (envelope_length(n, fs, band_hz) // 2) * df
    return min(top - ENV_MIN_BINS * df, top / (1.0 + ENV_REL_TOL))
