"""Waveform statistics of records: RMS, peak and the dimensionless shape metrics.

Every metric is computed on the record with its own mean removed,
``x_c = x - mean(x)``: for accelerations the mean is close to zero anyway, and
removing it keeps the shape metrics independent of a sensor offset. The RMS is
therefore the standard deviation (the "AC RMS").

Definitions (N samples per record, all means over the record):

========================  ==================================  =====
metric                    definition                          unit
========================  ==================================  =====
``RMS``                   sqrt(mean(x_c^2))                   of x
``Peak``                  max |x_c|                           of x
``CrestFactor``           Peak / RMS                          1
``Kurtosis``              mean(x_c^4) / RMS^4 (3 for a        1
                          Gaussian; not the excess kurtosis)
``Skewness``              mean(x_c^3) / RMS^3                 1
``ShapeFactor``           RMS / mean|x_c|                     1
``ImpulseFactor``         Peak / mean|x_c|                    1
``ClearanceFactor``       Peak / mean(sqrt|x_c|)^2            1
========================  ==================================  =====

The moment ratios are the population (biased, 1/N) estimators. The factors
follow the usual condition-monitoring definitions, as tabulated by Y. Lei,
Z. He & Y. Zi, "A new approach to intelligent fault diagnosis of rotating
machinery", Expert Syst. Appl. 35 (2008) 1593-1600 (crest, clearance, shape
and impulse factors; the "square root amplitude" mean(sqrt|x|)^2), and
R. B. Randall, "Vibration-based Condition Monitoring", Wiley (2011)
(crest factor, kurtosis). Reference values: a sine has CrestFactor sqrt(2), Kurtosis 3/2,
ShapeFactor pi / (2 sqrt(2)), ImpulseFactor pi / 2; a square wave has all four
factors equal to 1.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["STATISTICS", "waveform_statistics"]

#: Names of the metrics returned by :func:`waveform_statistics`, in order.
STATISTICS = ("RMS", "Peak", "CrestFactor", "Kurtosis", "Skewness", "ShapeFactor", "ImpulseFactor", "ClearanceFactor")


def waveform_statistics(x: ArrayLike, *, axis: int = -1) -> dict[str, np.ndarray]:
    """RMS, peak and shape metrics of each record, of the mean-removed signal.

    Parameters
    ----------
    x : array_like
        Records, time along ``axis`` (e.g. shape ``(n_records, n_samples)``),
        in any unit.
    axis : int
        The time axis.

    Returns
    -------
    dict of str to ndarray
        ``RMS`` and ``Peak`` in the unit of x; ``CrestFactor``, ``Kurtosis``,
        ``Skewness``, ``ShapeFactor``, ``ImpulseFactor`` and
        ``ClearanceFactor`` dimensionless (definitions in the module
        docstring). Each array has the shape of x without ``axis``, float64. A
        constant record gives NaN for the ratios.

    References
    ----------
    .. [1] Y. Lei, Z. He & Y. Zi, "A new approach to intelligent fault diagnosis
       of rotating machinery", Expert Syst. Appl. 35 (2008) 1593-1600.
    .. [2] R. B. Randall, *Vibration-based Condition Monitoring*, Wiley 2011
       (crest factor, kurtosis), doi:10.1002/9780470977668.

    Examples
    --------
    A sine has crest factor sqrt(2) and kurtosis 3/2:

    >>> import numpy as np
    >>> x = np.sin(2 * np.pi * np.arange(1000) / 100)
    >>> stats = waveform_statistics(x)
    >>> round(float(stats["CrestFactor"]), 6), round(float(stats["Kurtosis"]), 6)
    (1.414214, 1.5)
    """
    x = np.moveaxis(np.asarray(x, dtype=np.float64), axis, -1)
    if x.shape[-1] < 1:
        raise ValueError("the records have no samples")
    xc = x - x.mean(axis=-1, keepdims=True)
    a = np.abs(xc)
    peak = a.max(axis=-1)
    mean_abs = a.mean(axis=-1)
    mean_sqrt = np.sqrt(a).mean(axis=-1)
    a2 = a * a
    m2 = a2.mean(axis=-1)
    m3 = (a2 * xc).mean(axis=-1)
    m4 = (a2 * a2).mean(axis=-1)
    rms = np.sqrt(m2)
    with np.errstate(divide="ignore", invalid="ignore"):
        return {
            "RMS": rms,
            "Peak": peak,
            "CrestFactor": peak / rms,
            "Kurtosis": m4 / (m2 * m2),
            "Skewness": m3 / (m2 * rms),
            "ShapeFactor": rms / mean_abs,
            "ImpulseFactor": peak / mean_abs,
            "ClearanceFactor": peak / (mean_sqrt * mean_sqrt),
        }
