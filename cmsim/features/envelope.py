"""Envelope analysis of records: band-pass, Hilbert envelope and its spectrum, fault-line amplitudes.

The method is the one of R. B. Randall & J. Antoni, "Rolling element bearing
diagnostics - a tutorial", MSSP 25 (2011) 485-520 (envelope analysis):

1. One FFT of the mean-removed record, X[k] (k = 0..n/2).
2. Band-pass and analytic signal in one step: the bins with
   f_lo <= k fs / n <= f_hi are kept and doubled, all others (the negative
   frequencies included) are zero, so the inverse FFT is the analytic signal
   of the band-passed record (ideal "brick-wall" filter, circular).
3. The kept bins are moved down to start at bin 0 before the inverse FFT.
   Multiplying an analytic signal by exp(-2 pi i f_lo t) leaves its modulus
   unchanged, so the envelope |z| is the same, only sampled at the lower rate
   fs_env = M / T with M >= 4 x (number of kept bins) (T the record length):
   the squared envelope |z|^2, whose spectrum lies within +-(f_hi - f_lo), is
   free of aliasing with a margin of 2, and the envelope |z| (not band-limited)
   agrees with the full-rate one to about 1e-3 of its largest line. This cuts
   the inverse FFT to a fraction of n for the usual bands.
4. The envelope spectrum is the amplitude-correct one-sided spectrum of the
   envelope with its mean removed, with the flat-top window
   (:data:`cmsim.features.spectrum.FLATTOP_COEFFICIENTS`): a line of the
   envelope of amplitude A reads A [unit of x] within 0.12 % wherever it lies
   between bins. Its resolution is 1 / T, as for the record.

Randall & Antoni recommend the squared envelope for detection; here the
envelope itself (unit of x) is analysed, as is common for feature tables.

Fault-line amplitudes are the maximum of the envelope spectrum over the bins
whose frequency lies within +-max(2 bins, 1 % of the fault frequency) of the
nominal frequency: the 1 % covers the random slip of rolling elements
(Randall & Antoni: 1-2 %), the 2 bins the resolution.
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.typing import ArrayLike
from scipy import fft as sp_fft

from .spectrum import FLATTOP_COEFFICIENTS, _as_records

__all__ = ["envelope_line_amplitudes", "envelope_signal", "envelope_spectrum"]


def _check_band(band_hz, fs: float) -> tuple[float, float]:
    lo, hi = (float(v) for v in band_hz)
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo < 0.0 or lo >= hi:
        raise ValueError(f"band must be 0 <= low < high, got ({lo}, {hi}) Hz")
    if hi > 0.5 * fs:
        raise ValueError(f"band upper edge {hi} Hz is above the Nyquist frequency {0.5 * fs} Hz")
    return lo, hi


def band_bins(n: int, fs: float, band_hz) -> tuple[int, int]:
    """First and last rfft bin (k_lo, k_hi) of an n-sample record at fs [Hz] inside the band [Hz];
    k_hi < k_lo when the band holds no bin (DC excluded)."""
    lo, hi = band_hz
    k_lo = max(int(np.ceil(lo * n / fs - 1e-9)), 1)
    k_hi = min(int(np.floor(hi * n / fs + 1e-9)), n // 2)
    return k_lo, k_hi


def envelope_length(n: int, fs: float, band_hz) -> int:
    """Samples M of the envelope of an n-sample record (step 3 of the module doc): at least 4 x the kept
    bins (and 16), a fast FFT length, at most n; its rate is M fs / n, its spectrum M // 2 + 1 bins of fs / n."""
    k_lo, k_hi = band_bins(n, fs, band_hz)
    return min(sp_fft.next_fast_len(max(4 * (k_hi - k_lo + 1), 16)), n)


def _envelope_from_rfft(spec, n: int, fs: float, band_hz):
    """Envelope (R, M) at rate fs_env from the rfft (R, n//2+1) of the records; returns (fs_env, env)."""
    lo, hi = band_hz
    k_lo, k_hi = band_bins(n, fs, band_hz)
    if k_hi < k_lo:
        raise ValueError(f"band ({lo}, {hi}) Hz holds no frequency bin of a {n}-sample record")
    nb = k_hi - k_lo + 1
    m = envelope_length(n, fs, band_hz)
    z = np.zeros((spec.shape[0], m), dtype=np.complex128)
    z[:, :nb] = spec[:, k_lo : k_hi + 1]
    z[:, :nb] *= 2.0 * m / n
    if n % 2 == 0 and k_hi == n // 2:
        z[:, nb - 1] *= 0.5  # the Nyquist bin is its own mirror: not doubled
    env = np.abs(sp_fft.ifft(z, axis=-1, overwrite_x=True))
    return m * fs / n, env


@functools.lru_cache(maxsize=8)
def _flattop_window(m: int) -> np.ndarray:
    """Periodic flat-top window of m points (read-only, cached)."""
    phase = 2.0 * np.pi * np.arange(m) / m
    w = sum((-1) ** j * a * np.cos(j * phase) for j, a in enumerate(FLATTOP_COEFFICIENTS))
    w.flags.writeable = False
    return w


def _flattop_spectrum(e):
    """Amplitude-correct flat-top spectrum of the rows of e (mean removed)."""
    m = e.shape[-1]
    amp = np.abs(sp_fft.rfft((e - e.mean(axis=-1, keepdims=True)) * _flattop_window(m), axis=-1))
    amp *= 2.0 / (m * FLATTOP_COEFFICIENTS[0])
    amp[:, 0] *= 0.5
    if m % 2 == 0:
        amp[:, -1] *= 0.5
    return amp


def _peak_in_tolerance(amp, df: float, freqs_hz, rel_tol: float, min_bins: float):
    """Max of amp (R, nbins) within +-max(min_bins df, rel_tol f) of each freqs_hz (R, m); NaN if out of range."""
    freqs = np.asarray(freqs_hz, dtype=np.float64)
    nbins = amp.shape[-1]
    with np.errstate(invalid="ignore"):
        tol = np.maximum(min_bins * df, rel_tol * np.abs(freqs))
        valid = np.isfinite(freqs) & (freqs > 0.0) & (freqs + tol <= (nbins - 1) * df)
    f = np.where(valid, freqs, df)
    tol = np.where(valid, tol, df)
    half = int(np.ceil(np.max(tol) / df)) + 1
    k0 = np.rint(f / df).astype(np.int64)
    offsets = np.arange(-half, half + 1)
    bins = k0[..., None] + offsets
    inside = np.abs(bins * df - f[..., None]) <= tol[..., None] + 1e-9 * df
    bins = np.clip(bins, 0, nbins - 1)
    r = amp.shape[0]
    vals = np.take_along_axis(amp, bins.reshape(r, -1), axis=-1).reshape(bins.shape)
    peak = np.where(inside, vals, -np.inf).max(axis=-1)
    return np.where(valid, peak, np.nan)


def envelope_signal(
    x: ArrayLike, fs: float, *, band_hz: tuple[float, float] = (2000.0, 8000.0), axis: int = -1
) -> tuple[float, np.ndarray]:
    """Hilbert envelope of the band-passed records, at a reduced sample rate.

    See the module docstring for the method (Randall & Antoni 2011).

    Parameters
    ----------
    x : array_like
        Records, time along ``axis``.
    fs : float
        Sample rate [Hz].
    band_hz : (float, float)
        Band-pass edges (low, high) [Hz], 0 <= low < high <= fs / 2.

    Returns
    -------
    fs_env : float
        Sample rate of the envelope [Hz]: about min(4 (high - low), fs).
    envelope : ndarray
        |analytic signal| of the band-passed records, in the unit of x, time
        along the last axis (record shape + (M,)); it spans the record length.

    References
    ----------
    .. [1] R. B. Randall & J. Antoni, "Rolling element bearing diagnostics -
       a tutorial", Mech. Syst. Signal Process. 25 (2011) 485-520,
       doi:10.1016/j.ymssp.2010.07.017.
    """
    xr, lead = _as_records(x, axis)
    n = xr.shape[-1]
    band = _check_band(band_hz, fs)
    spec = sp_fft.rfft(xr - xr.mean(axis=-1, keepdims=True), axis=-1)
    fs_env, env = _envelope_from_rfft(spec, n, fs, band)
    return fs_env, env.reshape(lead + env.shape[-1:])


def envelope_spectrum(
    x: ArrayLike, fs: float, *, band_hz: tuple[float, float] = (2000.0, 8000.0), axis: int = -1
) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude spectrum of the Hilbert envelope of the band-passed records.

    Randall & Antoni, MSSP 25 (2011) 485-520; method and window in the
    module docstring.

    Parameters
    ----------
    x : array_like
        Records, time along ``axis``.
    fs : float
        Sample rate [Hz].
    band_hz : (float, float)
        Band-pass edges (low, high) [Hz], 0 <= low < high <= fs / 2.

    Returns
    -------
    freqs : ndarray
        Frequencies [Hz], spacing fs / n_samples, up to fs_env / 2 (about min(2 (high - low), fs / 2)).
    amplitude : ndarray
        Envelope amplitudes [unit of x], shape record shape + (len(freqs),).

    References
    ----------
    .. [1] R. B. Randall & J. Antoni, "Rolling element bearing diagnostics -
       a tutorial", Mech. Syst. Signal Process. 25 (2011) 485-520,
       doi:10.1016/j.ymssp.2010.07.017.
    """
    xr, lead = _as_records(x, axis)
    n = xr.shape[-1]
    band = _check_band(band_hz, fs)
    spec = sp_fft.rfft(xr - xr.mean(axis=-1, keepdims=True), axis=-1)
    _, env = _envelope_from_rfft(spec, n, fs, band)
    amp = _flattop_spectrum(env)
    freqs = np.arange(amp.shape[-1]) * (fs / n)
    return freqs, amp.reshape(lead + amp.shape[-1:])


def envelope_line_amplitudes(
    x: ArrayLike,
    fs: float,
    freqs_hz: ArrayLike,
    *,
    band_hz: tuple[float, float] = (2000.0, 8000.0),
    rel_tol: float = 0.01,
    min_bins: float = 2.0,
    axis: int = -1,
) -> np.ndarray:
    """Envelope-spectrum amplitudes at fault frequencies, max within a tolerance, per record.

    The amplitude at each frequency f is the maximum of :func:`envelope_spectrum`
    over the bins within +-max(``min_bins`` bins, ``rel_tol`` f) of f (default
    +-max(2 bins, 1 %): slip of the rolling elements, Randall & Antoni 2011).

    Parameters
    ----------
    x : array_like
        Records, time along ``axis``.
    fs : float
        Sample rate [Hz].
    freqs_hz : array_like
        Fault frequencies [Hz], shape ``(..., m)`` broadcasting against the
        record shape (e.g. ``(n_records, m)`` columns FTF, BPFO, BPFI, BSF).
    band_hz : (float, float)
        Band-pass edges (low, high) [Hz].
    rel_tol, min_bins : float
        Relative tolerance [-] and minimum half-width [bins of fs / n].

    Returns
    -------
    ndarray
        Amplitudes [unit of x], record shape + (m,); NaN for a frequency <= 0
        or beyond the envelope spectrum.

    References
    ----------
    .. [1] R. B. Randall & J. Antoni, "Rolling element bearing diagnostics -
       a tutorial", Mech. Syst. Signal Process. 25 (2011) 485-520,
       doi:10.1016/j.ymssp.2010.07.017.
    """
    xr, lead = _as_records(x, axis)
    n = xr.shape[-1]
    band = _check_band(band_hz, fs)
    freqs = np.asarray(freqs_hz, dtype=np.float64)
    freqs = np.broadcast_to(freqs, lead + freqs.shape[-1:]).reshape(xr.shape[0], -1)
    spec = sp_fft.rfft(xr - xr.mean(axis=-1, keepdims=True), axis=-1)
    _, env = _envelope_from_rfft(spec, n, fs, band)
    out = _peak_in_tolerance(_flattop_spectrum(env), fs / n, freqs, rel_tol, min_bins)
    return out.reshape(lead + out.shape[-1:])
