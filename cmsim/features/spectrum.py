"""Amplitude-correct spectra and harmonic amplitudes, in the scipy.signal manner.

Functions take ``x`` (any shape, time along ``axis``) and the sample rate
``fs`` [Hz] and return arrays; nothing here reads or writes files.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy import fft as sp_fft
from scipy import signal

__all__ = [
    "FLATTOP_COEFFICIENTS",
    "amplitude_spectrum",
    "gear_mesh_amplitudes",
    "harmonic_amplitudes",
    "line_amplitudes",
]


def amplitude_spectrum(
    x: ArrayLike, fs: float, *, window: str = "hann", axis: int = -1
) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum: a sine of amplitude A reads A at its bin.

    The window's coherent gain (its mean) is divided out, so the peak of a
    sine lying on a bin equals its amplitude (the mean is removed first).

    Parameters
    ----------
    x : array_like
        Records, time along ``axis``, in any unit.
    fs : float
        Sample rate [Hz].
    window : str
        A window name of :func:`scipy.signal.get_window` (periodic form).
    axis : int
        The time axis of ``x``.

    Returns
    -------
    freqs : ndarray
        Frequencies [Hz].
    amplitude : ndarray
        Amplitudes, in the unit of x.

    References
    ----------
    .. [1] R. B. Randall, *Vibration-based Condition Monitoring*, Wiley 2011,
       ch. 3 (windows, coherent gain), doi:10.1002/9780470977668.
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[axis]
    w = signal.get_window(window, n, fftbins=True)
    shape = [1] * x.ndim
    shape[axis] = n
    xw = (x - x.mean(axis=axis, keepdims=True)) * w.reshape(shape)
    spec = np.abs(np.fft.rfft(xw, axis=axis)) / (n * w.mean())
    spec *= 2.0
    idx = [slice(None)] * x.ndim
    idx[axis] = 0
    spec[tuple(idx)] /= 2.0
    if n % 2 == 0:
        idx[axis] = -1
        spec[tuple(idx)] /= 2.0
    return np.fft.rfftfreq(n, 1.0 / fs), spec


def harmonic_amplitudes(
    x: ArrayLike,
    fs: float,
    fundamental_hz: float,
    orders: ArrayLike,
    *,
    period_hz: float | None = None,
    axis: int = -1,
) -> np.ndarray:
    """Amplitudes of the harmonics k * fundamental of x, by projection over whole periods.

    The signal is cut to the longest span holding a whole number of periods of
    ``period_hz`` (default: the fundamental; for GMF harmonics pass the shaft
    frequency, so the shaft sidebands fall on the grid too), and each harmonic's
    amplitude is 2 |mean(x exp(-2 pi i k f t))|, exact for a periodic signal.

    Parameters
    ----------
    x : array_like
        Records, time along ``axis``, in any unit.
    fs : float
        Sample rate [Hz].
    fundamental_hz : float
        Fundamental frequency f [Hz].
    orders : int or array_like
        Harmonic orders k [-].
    period_hz : float, optional
        Frequency [Hz] whose whole periods the projection spans; default the
        fundamental.
    axis : int
        The time axis of ``x``.

    Returns
    -------
    numpy.ndarray
        Amplitudes in the unit of x, shape record shape + (len(orders),).

    Raises
    ------
    ValueError
        If the record is shorter than one period.

    References
    ----------
    .. [1] R. B. Randall, *Vibration-based Condition Monitoring*, Wiley 2011,
       ch. 3 (Fourier series of periodic signals), doi:10.1002/9780470977668.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(1000) / 1000.0
    >>> x = 3.0 * np.sin(2 * np.pi * 10.0 * t) + 0.5 * np.cos(2 * np.pi * 20.0 * t)
    >>> np.round(harmonic_amplitudes(x, 1000.0, 10.0, [1, 2, 3]), 12)
    array([3. , 0.5, 0. ])
    """
    x = np.moveaxis(np.asarray(x, dtype=float), axis, -1)
    period = 1.0 / (period_hz or fundamental_hz)
    n = x.shape[-1]
    whole = int(np.floor(n / fs / period))
    if whole < 1:
        raise ValueError("the record is shorter than one period")
    length = int(round(whole * period * fs))
    t = np.arange(length) / fs
    xs = x[..., :length]
    out = []
    for k in np.atleast_1d(orders):
        out.append(2.0 * np.abs(np.mean(xs * np.exp(-2j * np.pi * k * fundamental_hz * t), axis=-1)))
    return np.moveaxis(np.array(out), 0, -1)


#: Cosine-sum coefficients a_j of the periodic flat-top window
#: w[m] = sum_j (-1)^j a_j cos(2 pi j m / n), as in ``scipy.signal.windows.flattop``
#: (G. D'Antona & A. Ferrero, "Digital Signal Processing for Measurement
#: Systems", Springer (2006), p. 70). Coherent gain a_0; amplitude error of a
#: sine anywhere between two bins below 0.12 %; leakage below -90 dB from
#: 6 bins off the line on.
FLATTOP_COEFFICIENTS = (0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368)


def _rfft_at(spec, q, n: int):
    """Full-length DFT values X[q] (q any integers) from the one-sided ``spec`` = rfft(x)."""
    q = np.mod(q, n)
    mirror = q > n // 2
    vals = np.take_along_axis(spec, np.where(mirror, n - q, q), axis=-1)
    return np.where(mirror, np.conj(vals), vals)


def _windowed_bins(spec, n: int, bins, coeffs=FLATTOP_COEFFICIENTS):
    """Amplitudes at integer ``bins`` of the cosine-sum-windowed spectrum, from the unwindowed rfft.

    With w[m] = sum_j (-1)^j a_j cos(2 pi j m / n), the DFT of x w at bin k is
    sum_j (-1)^j a_j / 2 (X[k - j] + X[k + j]) (a_0 X[k] for j = 0), so a
    windowed line amplitude costs 2 J + 1 look-ups instead of a second FFT.
    The result is scaled by the coherent gain: 2 |Y[k]| / (n a_0) (without the
    2 at DC and at the Nyquist bin), so a sine of amplitude A reads A.
    """
    y = coeffs[0] * _rfft_at(spec, bins, n)
    for j, a in enumerate(coeffs[1:], start=1):
        y = y + ((-1) ** j * 0.5 * a) * (_rfft_at(spec, bins - j, n) + _rfft_at(spec, bins + j, n))
    amp = np.abs(y) * (2.0 / (n * coeffs[0]))
    edge = (bins == 0) | ((n % 2 == 0) & (bins == n // 2))
    return np.where(edge, 0.5 * amp, amp)


def _lines_from_rfft(spec, n: int, fs: float, freqs_hz, search_bins: int = 1):
    """Flat-top amplitudes at ``freqs_hz`` (shape (R, m)), max over +-search_bins; NaN out of (0, fs/2)."""
    freqs_hz = np.asarray(freqs_hz, dtype=np.float64)
    df = fs / n
    with np.errstate(invalid="ignore"):
        k0 = np.rint(freqs_hz / df)
    valid = np.isfinite(k0) & (freqs_hz > 0.0) & (freqs_hz < 0.5 * fs)
    k0 = np.where(valid, k0, 1).astype(np.int64)
    offsets = np.arange(-search_bins, search_bins + 1)
    bins = np.clip(k0[..., None] + offsets, 0, n // 2)
    shape = bins.shape
    amp = _windowed_bins(spec, n, bins.reshape(shape[0], -1)).reshape(shape).max(axis=-1)
    return np.where(valid, amp, np.nan)


def _as_records(x, axis: int):
    x = np.moveaxis(np.asarray(x, dtype=np.float64), axis, -1)
    lead = x.shape[:-1]
    return x.reshape(-1, x.shape[-1]), lead


def line_amplitudes(
    x: ArrayLike, fs: float, freqs_hz: ArrayLike, *, search_bins: int = 1, axis: int = -1
) -> np.ndarray:
    """Amplitudes of spectral lines at given frequencies, per record, from a flat-top spectrum.

    The one-sided amplitude spectrum of the mean-removed record with the
    flat-top window of :data:`FLATTOP_COEFFICIENTS` (amplitude-correct to
    0.12 % wherever the line lies between bins) is read at the bin nearest each
    frequency and its ``search_bins`` neighbours on either side, and the largest
    value is returned. Flat-top window for amplitudes of discrete lines: R. B. Randall,
    "Vibration-based Condition Monitoring", Wiley (2011), ch. 3.

    Parameters
    ----------
    x : array_like
        Records, time along ``axis``, in any unit.
    fs : float
        Sample rate [Hz].
    freqs_hz : array_like
        Line frequencies [Hz], shape ``(..., m)`` where ``...`` broadcasts
        against the record shape of x (x's shape without ``axis``), e.g.
        ``(n_records, m)`` for one set of m lines per record, or ``(m,)``.
    search_bins : int
        Half-width of the peak search [bins of fs / n_samples].

    Returns
    -------
    ndarray
        Amplitudes, in the unit of x, shape ``record_shape + (m,)``; NaN for a
        frequency outside (0, fs / 2). Two lines closer than about 6 bins
        (6 / record length in Hz) are not resolved by the flat-top window.

    References
    ----------
    .. [1] R. B. Randall, *Vibration-based Condition Monitoring*, Wiley 2011,
       ch. 3 (flat-top window for amplitudes of discrete lines), doi:10.1002/9780470977668.
    .. [2] G. D'Antona & A. Ferrero, *Digital Signal Processing for Measurement
       Systems*, Springer 2006, p. 70 (flat-top coefficients).
    """
    xr, lead = _as_records(x, axis)
    n = xr.shape[-1]
    freqs = np.asarray(freqs_hz, dtype=np.float64)
    freqs = np.broadcast_to(freqs, lead + freqs.shape[-1:]).reshape(xr.shape[0], -1)
    spec = sp_fft.rfft(xr - xr.mean(axis=-1, keepdims=True), axis=-1)
    out = _lines_from_rfft(spec, n, fs, freqs, search_bins)
    return out.reshape(lead + out.shape[-1:])


def _mesh_frequencies(gmf_hz, shaft_hz, harmonics: int, sidebands: int):
    """(R, N, 2 K + 1) frequencies n GMF + k shaft, k = -K..K (k = 0 in the middle)."""
    n = np.arange(1, harmonics + 1, dtype=np.float64)
    k = np.arange(-sidebands, sidebands + 1, dtype=np.float64)
    return gmf_hz[:, None, None] * n[None, :, None] + shaft_hz[:, None, None] * k[None, None, :]


def _split_mesh(amps, sidebands: int):
    """Split (R, N, 2K+1) amplitudes into harmonics (R, N), lower and upper sidebands (R, N, K), k = 1..K."""
    harm = amps[..., sidebands]
    lower = amps[..., :sidebands][..., ::-1]
    upper = amps[..., sidebands + 1 :]
    return harm, lower, upper


def gear_mesh_amplitudes(
    x: ArrayLike,
    fs: float,
    gmf_hz: ArrayLike,
    shaft_hz: ArrayLike,
    *,
    harmonics: int = 5,
    sidebands: int = 2,
    search_bins: int = 1,
    axis: int = -1,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Amplitudes of the GMF harmonics and of their shaft sidebands, per record.

    For each record, the lines at n GMF (n = 1..``harmonics``) and at
    n GMF -+ k f_shaft (k = 1..``sidebands``) are read from the amplitude-correct
    flat-top spectrum with a peak search over +-``search_bins`` bins (see
    :func:`line_amplitudes`). This suits records of many shaft periods whose
    speed is known to within a bin; sidebands need at least ~6 bins between
    lines, i.e. a record of at least 6 shaft revolutions, to be free of the
    leakage of the GMF line. (Projection over whole shaft periods, as in
    :func:`harmonic_amplitudes`, is exact for strictly periodic signals but
    costs a pass over the record per line.) Gear-mesh harmonics and
    their modulation sidebands: Randall, "Vibration-based Condition Monitoring"
    (2011), ch. 2.

    Parameters
    ----------
    x : array_like
        Records, time along ``axis``.
    fs : float
        Sample rate [Hz].
    gmf_hz, shaft_hz : array_like
        Gear-mesh and shaft rotation frequency of each record [Hz], shape of
        the records (x's shape without ``axis``) or broadcastable to it.
    harmonics, sidebands : int
        Number N of GMF harmonics and K of sidebands on each side.

    Returns
    -------
    harmonic : ndarray
        Shape ``record_shape + (N,)``: amplitude at n GMF, in the unit of x.
    lower, upper : ndarray
        Shape ``record_shape + (N, K)``: amplitudes at n GMF - k f_shaft and
        n GMF + k f_shaft (index [..., n - 1, k - 1]). NaN where the line lies
        outside (0, fs / 2).

    References
    ----------
    .. [1] R. B. Randall, *Vibration-based Condition Monitoring*, Wiley 2011,
       ch. 2 (gear-mesh harmonics and their modulation sidebands), doi:10.1002/9780470977668.
    """
    xr, lead = _as_records(x, axis)
    gmf = np.broadcast_to(np.asarray(gmf_hz, dtype=np.float64), lead).reshape(-1)
    shaft = np.broadcast_to(np.asarray(shaft_hz, dtype=np.float64), lead).reshape(-1)
    freqs = _mesh_frequencies(gmf, shaft, harmonics, sidebands)
    spec = sp_fft.rfft(xr - xr.mean(axis=-1, keepdims=True), axis=-1)
    amps = _lines_from_rfft(spec, xr.shape[-1], fs, freqs.reshape(xr.shape[0], -1), search_bins)
    harm, lower, upper = _split_mesh(amps.reshape(freqs.shape), sidebands)
    return (
        harm.reshape(lead + harm.shape[1:]),
        lower.reshape(lead + lower.shape[1:]),
        upper.reshape(lead + upper.shape[1:]),
    )
