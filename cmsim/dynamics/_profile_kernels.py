"""Compiled operating profiles (:mod:`cmsim.dynamics.profiles`): plain arrays and scalars only.

A packed profile is prof = [kind, knots, parameters...]: PK_CONSTANT [v];
PK_RAMP and PK_RUNUP [v0, v1, t0, t1] (linear, smoothstep 3 x^2 - 2 x^3 of
x = (t - t0) / (t1 - t0); t1 = t0 is a step); PK_SINE [mean, amplitude,
frequency_hz, phase_rad]; PK_TABLE with n knots [t_0..t_n-1, v_0..v_n-1, the
integrals from 0 to each t_k]. Value, integral from 0 and rate, all exact.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import _numba_cache  # noqa: F401  (numba's cache folder, before any njit)

PK_CONSTANT, PK_RAMP, PK_SINE, PK_RUNUP, PK_TABLE = 0, 1, 2, 3, 4
#: first parameter of a packed profile
PR_FIRST = 2


@njit(cache=True)
def _blend(prof, t):
    """Blend s(t) in [0, 1], its integral from 0 and its rate, of a ramp (linear) or run-up (smoothstep) profile."""
    t0 = prof[PR_FIRST + 2]
    t1 = prof[PR_FIRST + 3]
    d = t1 - t0
    if t < t0:
        return 0.0, 0.0, 0.0
    if t >= t1:
        return 1.0, (0.5 * d if d > 0.0 else 0.0) + (t - t1), 0.0
    x = (t - t0) / d
    if prof[0] == PK_RAMP:
        return x, 0.5 * d * x * x, 1.0 / d
    return x * x * (3.0 - 2.0 * x), d * x * x * x * (1.0 - 0.5 * x), 6.0 * x * (1.0 - x) / d


@njit(cache=True)
def _table_interval(prof, t):
    """Knots n of a table profile and the k with t_k <= t < t_k+1 (-1 before the first; bisection)."""
    n = int(prof[1])
    if t < prof[PR_FIRST]:
        return n, -1
    lo = 0
    hi = n
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if prof[PR_FIRST + mid] <= t:
            lo = mid
        else:
            hi = mid
    return n, lo


@njit(cache=True)
def profile_value(prof, t):
    """Value of a packed operating profile at time t [s] (units of the profile)."""
    kind = prof[0]
    if kind == PK_CONSTANT:
        return prof[PR_FIRST]
    if kind == PK_RAMP or kind == PK_RUNUP:
        s, _, _ = _blend(prof, t)
        return prof[PR_FIRST] + (prof[PR_FIRST + 1] - prof[PR_FIRST]) * s
    if kind == PK_SINE:
        w = 2.0 * math.pi * prof[PR_FIRST + 2]
        return prof[PR_FIRST] + prof[PR_FIRST + 1] * math.sin(w * t + prof[PR_FIRST + 3])
    n, k = _table_interval(prof, t)
    tv = PR_FIRST
    vv = PR_FIRST + n
    if k < 0:
        return prof[vv]
    if k >= n - 1:
        return prof[vv + n - 1]
    x = (t - prof[tv + k]) / (prof[tv + k + 1] - prof[tv + k])
    return prof[vv + k] + (prof[vv + k + 1] - prof[vv + k]) * x


@njit(cache=True)
def profile_integral(prof, t):
    """Integral of a packed profile from 0 to t [units x s], exact for every kind."""
    kind = prof[0]
    if kind == PK_CONSTANT:
        return prof[PR_FIRST] * t
    if kind == PK_RAMP or kind == PK_RUNUP:
        _, r, _ = _blend(prof, t)
        return prof[PR_FIRST] * t + (prof[PR_FIRST + 1] - prof[PR_FIRST]) * r
    if kind == PK_SINE:
        w = 2.0 * math.pi * prof[PR_FIRST + 2]
        phase = prof[PR_FIRST + 3]
        return prof[PR_FIRST] * t - prof[PR_FIRST + 1] / w * (math.cos(w * t + phase) - math.cos(phase))
    n, k = _table_interval(prof, t)
    tv = PR_FIRST
    vv = PR_FIRST + n
    cv = PR_FIRST + 2 * n
    if k < 0:
        return prof[vv] * t
    if k >= n - 1:
        return prof[cv + n - 1] + prof[vv + n - 1] * (t - prof[tv + n - 1])
    dt = t - prof[tv + k]
    slope = (prof[vv + k + 1] - prof[vv + k]) / (prof[tv + k + 1] - prof[tv + k])
    return prof[cv + k] + prof[vv + k] * dt + 0.5 * slope * dt * dt


@njit(cache=True)
def profile_rate(prof, t):
    """Time derivative of a packed profile at t [units / s] (0 at a step)."""
    kind = prof[0]
    if kind == PK_CONSTANT:
        return 0.0
    if kind == PK_RAMP or kind == PK_RUNUP:
        _, _, ds = _blend(prof, t)
        return (prof[PR_FIRST + 1] - prof[PR_FIRST]) * ds
    if kind == PK_SINE:
        w = 2.0 * math.pi * prof[PR_FIRST + 2]
        return prof[PR_FIRST + 1] * w * math.cos(w * t + prof[PR_FIRST + 3])
    n, k = _table_interval(prof, t)
    if k < 0 or k >= n - 1:
        return 0.0
    tv = PR_FIRST
    vv = PR_FIRST + n
    return (prof[vv + k + 1] - prof[vv + k]) / (prof[tv + k + 1] - prof[tv + k])


@njit(cache=True)
def profile_values(prof, times, which):
    """Value (which 0), integral (1) or rate (2) of a packed profile at each time of an array."""
    out = np.empty(times.shape[0])
    for i in range(times.shape[0]):
        if which == 0:
            out[i] = profile_value(prof, times[i])
        elif which == 1:
            out[i] = profile_integral(prof, times[i])
        else:
            out[i] = profile_rate(prof, times[i])
    return out
