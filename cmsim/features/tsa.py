"""Time-synchronous average (TSA) from a once-per-revolution tacho, and gear metrics of the TSA.

TSA (after S. Braun, "The extraction of periodic waveforms by time domain
averaging", Acustica 32 (1975) 69-77, and P. D. McFadden, "A revised model for
the extraction of periodic waveforms by time domain averaging", MSSP 1 (1987)
83-95):

1. Revolution starts are the rising edges of the tacho pulse train (one
   rectangular pulse per revolution): the crossings of the mid level
   (min + max) / 2, placed between the two samples around the crossing by
   linear interpolation (for a 0/1 train: half-way between them, so the start
   is known to +-0.5 sample; where this error varies from one revolution to the
   next, it attenuates a component of frequency f in the average by about
   (2 pi f / fs)^2 / 24, e.g. 4 % at 0.16 fs).
2. Every complete revolution (from one edge to the next) is resampled to P
   points at equal angles; the speed is assumed constant within a revolution,
   so the points are equally spaced in time between the two edges.
3. Interpolation is by cubic B-splines (M. Unser, "Splines: a perfect fit for
   signal and image processing", IEEE Signal Process. Mag. 16 (1999) 22-38):
   the spline prefilter 3 / (2 + cos(2 pi k / n)) is applied in the frequency
   domain together with an anti-alias low-pass that keeps only the frequencies
   below P / 2 orders of the slowest revolution (only when that is below
   fs / 2), on one FFT of the record (circular, so the first and last samples
   are neighbours; the resulting error is confined to a few samples at the
   record ends). The gain of this interpolation is > 0.997 up to 0.17 fs and
   > 0.985 up to 0.25 fs.
4. The P-point revolutions are averaged: the shaft-synchronous part is kept,
   the rest is reduced by about 1 / sqrt(number of revolutions).

Gear metrics of the TSA (P points per revolution, gear of ``teeth`` teeth; the
orders are the bins of the P-point DFT of the TSA, 0..P/2; the meshing
harmonics are the orders m teeth, m >= 1, up to P/2). The order components are
removed exactly on the DFT of the TSA, which is one revolution of a periodic
signal:

* regular signal y: the GMF harmonics only, orders {m teeth}.
* difference signal d: the TSA without the regular meshing components, i.e.
  without the mean (order 0), the shaft orders 1..``shaft_orders`` (default 1
  and 2), the GMF harmonics {m teeth} and their first-order sidebands
  {m teeth - 1, m teeth + 1} (P. D. Samuel & D. J. Pines, "A review of
  vibration-based techniques for helicopter transmission diagnostics",
  J. Sound Vib. 282 (2005) 475-508; M. Lebold, K. McClintic, R. Campbell,
  C. Byington & K. Maynard, "Review of vibration analysis methods for gearbox
  diagnostics and prognostics", Proc. 54th MFPT Meeting (2000) 623-634).
* residual signal r: the TSA without the mean, the shaft orders
  1..``shaft_orders`` and the GMF harmonics {m teeth}; the sidebands stay in
  (Lebold et al. 2000 remove the mesh frequency, its harmonics, the shaft
  frequency and its second harmonic; Zakrajsek et al. 1993 likewise remove
  the shaft and mesh harmonics before NA4).

With N = P, x the TSA and A_m the amplitude of GMF harmonic m:

* FM0 = (max x - min x) / sum_m A_m (R. M. Stewart, ISVR report MHM/R/10/77,
  1977);
* FM4 = N sum (d - mean d)^4 / (sum (d - mean d)^2)^2 (Stewart 1977);
* M6A = N^2 sum (d - mean d)^6 / (sum (d - mean d)^2)^3 and
  M8A = N^3 sum (d - mean d)^8 / (sum (d - mean d)^2)^4 (H. R. Martin, Proc.
  7th IMAC, 1989); Gaussian values 3, 15 and 105;
* NA4 = N sum (r - mean r)^4 / (sum (r - mean r)^2)^2 (J. J. Zakrajsek,
  D. P. Townsend & H. J. Decker, NASA TM-105950, 1993). NA4 as defined there
  divides by the square of the variance averaged over all records of the run so
  far, so that it grows with the damage; here each record stands alone and its
  own variance is used, so NA4 is the kurtosis of r;
* ER = RMS(d) / RMS(y) (energy ratio, after N. S. Swansson, 1980, as surveyed by
  Samuel & Pines 2005).
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.typing import ArrayLike
from scipy import fft as sp_fft

from .spectrum import _as_records

__all__ = ["GEAR_METRICS", "gear_metrics", "rising_edges", "time_synchronous_average", "tsa_components"]

#: Names of the metrics returned by :func:`gear_metrics`, in order.
GEAR_METRICS = ("FM0", "FM4", "M6A", "M8A", "NA4", "ER")


def _edges(tacho, threshold=None):
    """Rising edges of the rows of tacho (R, n): (record index, position in samples), sorted."""
    t = np.asarray(tacho, dtype=np.float64)
    if threshold is None:
        thr = 0.5 * (t.min(axis=-1) + t.max(axis=-1))
    else:
        thr = np.broadcast_to(np.asarray(threshold, dtype=np.float64), t.shape[:-1])
    thr = thr[:, None]
    above = t >= thr
    rise = ~above[:, :-1] & above[:, 1:]
    rise &= (t.max(axis=-1) > t.min(axis=-1))[:, None]
    rec, i = np.nonzero(rise)
    x0 = t[rec, i]
    x1 = t[rec, i + 1]
    pos = i + (thr[rec, 0] - x0) / (x1 - x0)
    return rec, pos


def rising_edges(tacho: ArrayLike, *, threshold: ArrayLike | None = None, axis: int = -1) -> list[np.ndarray]:
    """Rising-edge times of a pulse train, per record, by linear interpolation between samples.

    Parameters
    ----------
    tacho : array_like
        Pulse trains, time along ``axis``.
    threshold : float or array_like, optional
        Crossing level; default the mid level (min + max) / 2 of each record.

    Returns
    -------
    list of ndarray
        For each record (in C order of the record shape), the edge times in
        samples (fractional; divide by fs for seconds). A constant record has
        no edges.
    """
    tr, _ = _as_records(tacho, axis)
    rec, pos = _edges(tr, threshold)
    return np.split(pos, np.searchsorted(rec, np.arange(1, tr.shape[0])))


def _bspline_weights(f):
    """Cubic B-spline weights of the samples i - 1, i, i + 1, i + 2 at i + f, 0 <= f < 1."""
    f2 = f * f
    w3 = f2 * f
    w3 *= 1.0 / 6.0  # f^3 / 6
    w0 = 1.0 - f
    g2 = w0 * w0
    w0 *= g2
    w0 *= 1.0 / 6.0  # (1 - f)^3 / 6
    w1 = 3.0 * w3
    w1 -= f2
    w1 += 2.0 / 3.0  # (4 - 6 f^2 + 3 f^3) / 6
    w2 = 1.0 - w0
    w2 -= w1
    w2 -= w3  # (1 + 3 f + 3 f^2 - 3 f^3) / 6: the weights sum to 1
    return w0, w1, w2, w3


@functools.lru_cache(maxsize=8)
def _spline_prefilter(n: int) -> np.ndarray:
    """Frequency response 3 / (2 + cos(2 pi k / n)), k = 0..n/2, of the cubic B-spline prefilter (cached)."""
    h = 3.0 / (2.0 + np.cos(2.0 * np.pi * np.arange(n // 2 + 1) / n))
    h.flags.writeable = False
    return h


def _tsa_from_rfft(spec, n: int, rec, pos, points: int):
    """TSA (R, P) and revolution counts (R,) from the rfft (R, n//2+1) of the records and their edges."""
    nrec = spec.shape[0]
    same = rec[1:] == rec[:-1]
    start = pos[:-1][same]
    length = pos[1:][same] - start
    rrec = rec[:-1][same]
    revs = np.bincount(rrec, minlength=nrec)
    tsa = np.full((nrec, points), np.nan)
    if rrec.size == 0:
        return tsa, revs
    longest = np.zeros(nrec)
    np.maximum.at(longest, rrec, length)
    k = np.arange(n // 2 + 1)
    filt = _spline_prefilter(n)
    with np.errstate(divide="ignore"):
        k_cut = np.where(longest > 0, 0.5 * points * n / longest, np.inf)
    filt = np.where(k[None, :] < k_cut[:, None], filt[None, :], 0.0)
    coef = sp_fft.irfft(spec * filt, n, axis=-1)
    padded = np.empty((nrec, n + 3))  # one sample before, two after: the end samples repeated
    padded[:, 1 : n + 1] = coef
    padded[:, :1] = coef[:, :1]
    padded[:, n + 1 :] = coef[:, -1:]
    flat = padded.ravel()
    u = start[:, None] + length[:, None] * (np.arange(points) / points)[None, :]
    i = np.floor(u)
    w = _bspline_weights(u - i)
    idx = i.astype(np.int64)
    idx += (rrec * (n + 3))[:, None]  # flat index of sample i - 1 of the record
    vals = w[0] * flat[idx]
    for o in (1, 2, 3):
        vals += w[o] * flat[o:][idx]
    has = revs > 0
    first = np.concatenate(([0], np.cumsum(revs)[:-1]))[has]
    tsa[has] = np.add.reduceat(vals, first, axis=0) / revs[has, None]
    return tsa, revs


def time_synchronous_average(
    x: ArrayLike, fs: float, tacho: ArrayLike, *, points_per_rev: int = 1024, axis: int = -1
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time-synchronous average of each record over its complete tacho revolutions.

    Method in the module docstring (Braun 1975; McFadden 1987; cubic B-spline
    resampling in angle with anti-alias low-pass, Unser 1999).

    Parameters
    ----------
    x : array_like
        Records, time along ``axis``, in any unit.
    fs : float
        Sample rate [Hz] (of x and tacho).
    tacho : array_like
        Pulse trains of the shaft, one rising edge per revolution, same shape
        as x.
    points_per_rev : int
        Points P of the averaged revolution.

    Returns
    -------
    tsa : ndarray
        Record shape + (P,): the averaged revolution, point p at angle
        2 pi p / P after the tacho edge, in the unit of x; NaN for a record
        without a complete revolution.
    revolutions : ndarray of int
        Number of revolutions averaged, record shape.
    shaft_hz : ndarray
        Mean rotation frequency over the averaged revolutions [Hz], record
        shape (NaN without a complete revolution).

    References
    ----------
    .. [1] S. Braun, "The extraction of periodic waveforms by time domain
       averaging", Acustica 32 (1975) 69-77.
    .. [2] P. D. McFadden, "A revised model for the extraction of periodic
       waveforms by time domain averaging", Mech. Syst. Signal Process. 1 (1987)
       83-95, doi:10.1016/0888-3270(87)90085-9.
    .. [3] M. Unser, "Splines: a perfect fit for signal and image processing",
       IEEE Signal Process. Mag. 16 (1999) 22-38, doi:10.1109/79.799930.
    """
    xr, lead = _as_records(x, axis)
    tr, tlead = _as_records(tacho, axis)
    if tr.shape != xr.shape:
        raise ValueError(f"tacho shape {tlead + tr.shape[-1:]} differs from signal shape {lead + xr.shape[-1:]}")
    if int(points_per_rev) != points_per_rev or points_per_rev < 4:
        raise ValueError(f"points_per_rev must be an integer >= 4, got {points_per_rev}")
    n = xr.shape[-1]
    rec, pos = _edges(tr)
    tsa, revs = _tsa_from_rfft(sp_fft.rfft(xr, axis=-1), n, rec, pos, int(points_per_rev))
    span = np.zeros(xr.shape[0])
    first = np.full(xr.shape[0], np.nan)
    last = np.full(xr.shape[0], np.nan)
    if rec.size:
        np.fmin.at(first, rec, pos)
        np.fmax.at(last, rec, pos)
        span = last - first
    with np.errstate(divide="ignore", invalid="ignore"):
        shaft = np.where(revs > 0, revs * fs / span, np.nan)
    return tsa.reshape(lead + (tsa.shape[-1],)), revs.reshape(lead), shaft.reshape(lead)


def _order_masks(points: int, teeth: int, shaft_orders: int):
    """Boolean masks over orders 0..P/2: GMF harmonics, removed for d, removed for r."""
    if int(teeth) != teeth or teeth < 1:
        raise ValueError(f"teeth must be a positive integer, got {teeth}")
    if int(shaft_orders) != shaft_orders or shaft_orders < 0:
        raise ValueError(f"shaft_orders must be an integer >= 0, got {shaft_orders}")
    nyq = points // 2
    if teeth > nyq:
        raise ValueError(f"the TSA of {points} points resolves orders up to {nyq}, below the GMF order {teeth}")
    orders = np.arange(nyq + 1)
    gmf = (orders % teeth == 0) & (orders > 0)
    shaft = orders <= shaft_orders  # order 0 (the mean) and the shaft orders 1..shaft_orders
    sb = np.zeros_like(gmf)
    sb[:-1] |= gmf[1:]
    sb[1:] |= gmf[:-1]
    return gmf, shaft | gmf | sb, shaft | gmf


def tsa_components(tsa: ArrayLike, teeth: int, *, shaft_orders: int = 2, axis: int = -1) -> dict[str, np.ndarray]:
    """Regular, difference and residual signals of a TSA (orders removed on its DFT).

    Definitions in the module docstring (Samuel & Pines 2005; Lebold et al.
    2000): ``regular`` y = GMF harmonics (orders m teeth); ``difference``
    d = TSA without orders 0..``shaft_orders``, m teeth and m teeth +- 1;
    ``residual`` r = TSA without orders 0..``shaft_orders`` and m teeth.

    Parameters
    ----------
    tsa : array_like
        Averaged revolutions, P points along ``axis``.
    teeth : int
        Teeth of the gear on the averaged shaft (GMF order).
    shaft_orders : int
        Highest shaft order removed from d and r (default 2: the shaft
        frequency and its second harmonic).

    Returns
    -------
    dict of str to ndarray
        ``regular``, ``difference``, ``residual``: same shape as tsa (P along
        the last axis), in the unit of tsa.

    References
    ----------
    .. [1] P. D. Samuel & D. J. Pines, "A review of vibration-based techniques for
       helicopter transmission diagnostics", J. Sound Vib. 282 (2005) 475-508.
    .. [2] M. Lebold, K. McClintic, R. Campbell, C. Byington & K. Maynard, "Review
       of vibration analysis methods for gearbox diagnostics and prognostics",
       Proc. 54th MFPT Meeting (2000) 623-634.
    """
    t, lead = _as_records(tsa, axis)
    p = t.shape[-1]
    gmf, rm_d, rm_r = _order_masks(p, teeth, shaft_orders)
    c = sp_fft.rfft(t, axis=-1)
    out = {
        "regular": sp_fft.irfft(np.where(gmf, c, 0.0), p, axis=-1),
        "difference": sp_fft.irfft(np.where(rm_d, 0.0, c), p, axis=-1),
        "residual": sp_fft.irfft(np.where(rm_r, 0.0, c), p, axis=-1),
    }
    return {k: v.reshape(lead + (p,)) for k, v in out.items()}


def _normalised_moment(v, order: int):
    """N^(order/2 - 1) sum (v - mean)^order / (sum (v - mean)^2)^(order/2), over the last axis."""
    vc = v - v.mean(axis=-1, keepdims=True)
    v2 = vc * vc
    s2 = v2.sum(axis=-1)
    vk = v2 ** (order // 2)
    n = v.shape[-1]
    return n ** (order // 2 - 1) * vk.sum(axis=-1) / s2 ** (order // 2)


def gear_metrics(tsa: ArrayLike, teeth: int, *, shaft_orders: int = 2, axis: int = -1) -> dict[str, np.ndarray]:
    """FM0, FM4, M6A, M8A, NA4 and ER of each TSA.

    Definitions (module docstring): FM0 = peak-to-peak(TSA) / sum of the GMF
    harmonic amplitudes (Stewart 1977); FM4, M6A, M8A = normalised 4th, 6th
    and 8th moments of the difference signal d (Stewart 1977; Martin 1989);
    NA4 = kurtosis of the residual signal r, normalised by the record's own
    variance (not by the run average of Zakrajsek et al. 1993); ER =
    RMS(d) / RMS(regular signal) (Swansson 1980). Surveyed in Samuel & Pines,
    J. Sound Vib. 282 (2005) 475-508, and Lebold et al. (2000).

    Parameters
    ----------
    tsa : array_like
        Averaged revolutions, P points along ``axis``.
    teeth : int
        Teeth of the gear on the averaged shaft.
    shaft_orders : int
        Highest shaft order removed from d and r (default 2).

    Returns
    -------
    dict of str to ndarray
        The six metrics (dimensionless), each of the record shape (tsa's shape
        without ``axis``); NaN where the TSA is NaN.

    References
    ----------
    .. [1] P. D. Samuel & D. J. Pines, "A review of vibration-based techniques for
       helicopter transmission diagnostics", J. Sound Vib. 282 (2005) 475-508.
    .. [2] M. Lebold, K. McClintic, R. Campbell, C. Byington & K. Maynard, "Review
       of vibration analysis methods for gearbox diagnostics and prognostics",
       Proc. 54th MFPT Meeting (2000) 623-634.
    .. [3] R. M. Stewart, ISVR report MHM/R/10/77, 1977 (FM0, FM4).
    .. [4] H. R. Martin, Proc. 7th IMAC, 1989 (M6A, M8A).
    .. [5] J. J. Zakrajsek, D. P. Townsend & H. J. Decker, NASA TM-105950, 1993 (NA4).
    """
    t, lead = _as_records(tsa, axis)
    p = t.shape[-1]
    gmf, rm_d, rm_r = _order_masks(p, teeth, shaft_orders)
    c = sp_fft.rfft(t, axis=-1)
    scale = np.full(p // 2 + 1, 2.0 / p)
    scale[0] = 1.0 / p
    if p % 2 == 0:
        scale[-1] = 1.0 / p
    amps = np.abs(c[:, gmf]) * scale[gmf]
    reg = sp_fft.irfft(np.where(gmf, c, 0.0), p, axis=-1)
    d = sp_fft.irfft(np.where(rm_d, 0.0, c), p, axis=-1)
    r = sp_fft.irfft(np.where(rm_r, 0.0, c), p, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = {
            "FM0": np.ptp(t, axis=-1) / amps.sum(axis=-1),
            "FM4": _normalised_moment(d, 4),
            "M6A": _normalised_moment(d, 6),
            "M8A": _normalised_moment(d, 8),
            "NA4": _normalised_moment(r, 4),
            "ER": np.sqrt(np.mean(d * d, axis=-1) / np.mean(reg * reg, axis=-1)),
        }
    return {k: v.reshape(lead) for k, v in out.items()}
