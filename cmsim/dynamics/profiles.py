"""Operating profiles: load torque and input speed as functions of time.

A profile is a small frozen dataclass of one kind; its values are in the unit
of the quantity it describes (N m for a torque profile, rpm for a speed
profile), its times in seconds from the start of the run (the start of the
settle time). Kinds:

- :class:`Constant` ``value``;
- :class:`Ramp` linear from ``start`` to ``end`` between ``start_s`` and ``end_s``, held outside;
- :class:`Step` from ``before`` to ``after`` at ``time_s`` (over ``rise_s``, linearly, if > 0);
- :class:`Sine` ``mean + amplitude sin(2 pi frequency_hz t + phase)``, a fluctuation;
- :class:`RunUp` from ``start`` to ``end`` between ``start_s`` and ``end_s`` along the
  smoothstep s(x) = 3 x^2 - 2 x^3 (x the fraction of the interval): the rate of change is
  continuous, so an imposed speed has a continuous angular acceleration;
- :class:`Table` piecewise linear through user points (time, value), held outside.

The pure functions :func:`value`, :func:`integral` and :func:`rate` evaluate
v(t), int_0^t v dt and dv/dt exactly (closed forms: the integral of the
smoothstep is d (x^3 - x^4 / 2), of the table the trapezoid sums); they run
the very functions the compiled kernel calls (:mod:`cmsim.dynamics._kernels`),
on the array :meth:`OperatingProfile.packed`. The kernel imposes the input
rotation angle as the integral of the speed profile.

Profiles are data: the compact text form of the command line and the tables
of scenario files are parsed (and a table's CSV read) by
:mod:`cmsim.engine.profiles`; a :class:`Table` receives its points as numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from ..errors import InputError
from ..validation import check_real, clip_text, describe
from . import _kernels as K

__all__ = [
    "PROFILE_KINDS",
    "Constant",
    "OperatingProfile",
    "Ramp",
    "RunUp",
    "Sine",
    "Step",
    "Table",
    "integral",
    "profile_labels",
    "rate",
    "value",
]


def _real(path, x, **bounds):
    return check_real(path, x, **bounds)


@dataclass(frozen=True)
class OperatingProfile:
    """Base of the profile kinds: packing, bounds and labels."""

    kind = ""

    def packed(self, scale: float = 1.0) -> np.ndarray:
        """The kernel's array [kind, knots, parameters...], values multiplied by ``scale``."""
        raise NotImplementedError

    def minimum(self) -> float:
        """Smallest value the profile takes at any time >= 0."""
        raise NotImplementedError

    def maximum(self) -> float:
        """Largest value the profile takes at any time >= 0."""
        raise NotImplementedError

    def max_rate(self) -> float:
        """Largest |dv/dt| at any time >= 0 [unit / s]; inf for an instant step (``rate`` is 0 there)."""
        raise NotImplementedError

    @property
    def is_constant(self) -> bool:
        return False

    def jumps(self) -> tuple[tuple[float, float, float], ...]:
        """The instants where the profile jumps: (time [s], value before, value after), in time order.

        Only a step or ramp whose change takes no time jumps (the value at the
        time is the one after); every other profile is continuous.
        """
        return ()

    def parameters(self) -> dict:
        """The profile's fields as a JSON-able dict, with its kind."""
        out = {"kind": self.kind}
        for f in fields(self):
            v = getattr(self, f.name)
            out[f.name] = list(v) if isinstance(v, tuple) else v
        return out

    def check(self, path: str, *, allow_zero: bool) -> OperatingProfile:
        """The profile itself if it never goes negative (nor reaches 0 unless ``allow_zero``)."""
        low = self.minimum()
        if low < 0.0 or (low == 0.0 and not allow_zero):
            allowed = ">= 0" if allow_zero else "> 0"
            raise InputError(path, f"the {self.kind} profile reaches {low:.6g}; allowed: values {allowed} at all times")
        return self


@dataclass(frozen=True)
class Constant(OperatingProfile):
    """v(t) = value."""

    value: float
    kind = "constant"

    def __post_init__(self):
        object.__setattr__(self, "value", _real("value", self.value))

    def packed(self, scale=1.0):
        return np.array([K.PK_CONSTANT, 0.0, self.value * scale])

    def minimum(self):
        return self.value

    def maximum(self):
        return self.value

    def max_rate(self):
        return 0.0

    @property
    def is_constant(self):
        return True


def _slope(change: float, span_s: float) -> float:
    """|change| / span_s, inf for a change over no time, 0 for no change."""
    if change == 0.0:
        return 0.0
    return abs(change) / span_s if span_s > 0.0 else math.inf


def _check_interval(start_s, end_s, names=("start_s", "end_s")):
    a = _real(names[0], start_s, ge=0.0, le=3600.0)
    b = _real(names[1], end_s, ge=0.0, le=3600.0)
    if b < a:
        raise InputError(names[1], f"{b!r} is before {names[0]} {a!r}; allowed: {names[1]} >= {names[0]}")
    return a, b


@dataclass(frozen=True)
class Ramp(OperatingProfile):
    """Linear from ``start`` (until start_s) to ``end`` (from end_s) [unit of the profile; s]."""

    start: float
    end: float
    start_s: float
    end_s: float
    kind = "ramp"
    _code = K.PK_RAMP

    def __post_init__(self):
        object.__setattr__(self, "start", _real("start", self.start))
        object.__setattr__(self, "end", _real("end", self.end))
        a, b = _check_interval(self.start_s, self.end_s)
        object.__setattr__(self, "start_s", a)
        object.__setattr__(self, "end_s", b)

    def packed(self, scale=1.0):
        return np.array([self._code, 0.0, self.start * scale, self.end * scale, self.start_s, self.end_s])

    def minimum(self):
        return min(self.start, self.end)

    def maximum(self):
        return max(self.start, self.end)

    def max_rate(self):
        return _slope(self.end - self.start, self.end_s - self.start_s)

    def jumps(self):
        if self.end_s == self.start_s and self.end != self.start:
            return ((self.start_s, self.start, self.end),)
        return ()


@dataclass(frozen=True)
class RunUp(Ramp):
    """Smoothstep from ``start`` to ``end`` between start_s and end_s (continuous rate of change)."""

    kind = "runup"
    _code = K.PK_RUNUP

    def max_rate(self):
        return 1.5 * super().max_rate()  # s'(x) = 6 x (1 - x) peaks at 1.5 at x = 1/2


@dataclass(frozen=True)
class Step(OperatingProfile):
    """``before`` until time_s, then ``after`` (reached linearly over rise_s when rise_s > 0)."""

    before: float
    after: float
    time_s: float
    rise_s: float = 0.0
    kind = "step"

    def __post_init__(self):
        object.__setattr__(self, "before", _real("before", self.before))
        object.__setattr__(self, "after", _real("after", self.after))
        object.__setattr__(self, "time_s", _real("time_s", self.time_s, ge=0.0, le=3600.0))
        object.__setattr__(self, "rise_s", _real("rise_s", self.rise_s, ge=0.0, le=3600.0))

    def packed(self, scale=1.0):
        t0 = self.time_s
        return np.array([K.PK_RAMP, 0.0, self.before * scale, self.after * scale, t0, t0 + self.rise_s])

    def minimum(self):
        return min(self.before, self.after)

    def maximum(self):
        return max(self.before, self.after)

    def max_rate(self):
        return _slope(self.after - self.before, self.rise_s)

    def jumps(self):
        if self.rise_s == 0.0 and self.after != self.before:
            return ((self.time_s, self.before, self.after),)
        return ()


@dataclass(frozen=True)
class Sine(OperatingProfile):
    """mean + amplitude sin(2 pi frequency_hz t + phase_deg) (a fluctuation about the mean)."""

    mean: float
    amplitude: float
    frequency_hz: float
    phase_deg: float = 0.0
    kind = "sine"

    def __post_init__(self):
        object.__setattr__(self, "mean", _real("mean", self.mean))
        object.__setattr__(self, "amplitude", _real("amplitude", self.amplitude, ge=0.0))
        object.__setattr__(self, "frequency_hz", _real("frequency_hz", self.frequency_hz, gt=0.0, le=1e5))
        object.__setattr__(self, "phase_deg", _real("phase_deg", self.phase_deg))

    def packed(self, scale=1.0):
        return np.array(
            [K.PK_SINE, 0.0, self.mean * scale, self.amplitude * scale, self.frequency_hz, math.radians(self.phase_deg)]
        )

    def minimum(self):
        return self.mean - self.amplitude

    def maximum(self):
        return self.mean + self.amplitude

    def max_rate(self):
        return 2.0 * math.pi * self.frequency_hz * self.amplitude


@dataclass(frozen=True)
class Table(OperatingProfile):
    """Piecewise linear through (times_s[k], values[k]); held at the first and last value outside.

    Times strictly increasing, >= 0, at least two points, every number finite.
    """

    times_s: tuple
    values: tuple
    source: str = ""
    kind = "table"

    def __post_init__(self):
        where = f"{clip_text(str(self.source), 240)}: " if self.source else ""

        def numbers(name, column):
            if not isinstance(column, list | tuple | np.ndarray):
                return None
            for i, x in enumerate(column):
                if isinstance(x, bool) or not isinstance(x, int | float | np.integer | np.floating):
                    raise InputError(name, f"{where}point {i + 1}: {describe(x)}, expected a number")
            return tuple(float(x) for x in column)

        t, v = numbers("times_s", self.times_s), numbers("values", self.values)
        if t is None or v is None or len(t) != len(v):
            raise InputError("", f"{where}expected two columns of equal length: time_s and value")
        if len(t) < 2:
            raise InputError("", f"{where}{len(t)} point(s); allowed: at least 2 (time_s, value) points")
        for i, (a, b) in enumerate(zip(t, v, strict=True)):
            if not (math.isfinite(a) and math.isfinite(b)):
                raise InputError("", f"{where}point {i + 1} ({a!r}, {b!r}) is not finite; allowed: finite numbers")
            if a < 0.0:
                raise InputError("", f"{where}point {i + 1}: time {a!r} s is negative; allowed: times >= 0")
            if i and a <= t[i - 1]:
                what = "repeated" if a == t[i - 1] else "not sorted"
                raise InputError(
                    "", f"{where}point {i + 1}: time {a!r} s is {what}; allowed: strictly increasing times"
                )
        object.__setattr__(self, "times_s", t)
        object.__setattr__(self, "values", v)

    def packed(self, scale=1.0):
        t = np.asarray(self.times_s)
        v = np.asarray(self.values) * scale
        cum = np.concatenate([[v[0] * t[0]], v[0] * t[0] + np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
        return np.concatenate([[K.PK_TABLE, float(len(t))], t, v, cum])

    def minimum(self):
        return min(self.values)

    def maximum(self):
        return max(self.values)

    def max_rate(self):
        t, v = self.times_s, self.values
        return max(_slope(v[k + 1] - v[k], t[k + 1] - t[k]) for k in range(len(t) - 1))

    def parameters(self):
        return {"kind": self.kind, "times_s": list(self.times_s), "values": list(self.values), "source": self.source}


PROFILE_KINDS = {"constant": Constant, "ramp": Ramp, "step": Step, "sine": Sine, "runup": RunUp, "table": Table}


def value(profile: OperatingProfile, t_s) -> np.ndarray:
    """v(t) at times t [s] (array), in the profile's unit."""
    t = np.ascontiguousarray(np.atleast_1d(np.asarray(t_s, dtype=float)))
    return K.profile_values(profile.packed(), t, 0)


def integral(profile: OperatingProfile, t_s) -> np.ndarray:
    """int_0^t v dt at times t [s] (array) [unit x s]; for a speed profile in rpm, divide by 60 for turns."""
    t = np.ascontiguousarray(np.atleast_1d(np.asarray(t_s, dtype=float)))
    return K.profile_values(profile.packed(), t, 1)


def rate(profile: OperatingProfile, t_s) -> np.ndarray:
    """dv/dt at times t [s] (array) [unit / s]; 0 at the instant of a step."""
    t = np.ascontiguousarray(np.atleast_1d(np.asarray(t_s, dtype=float)))
    return K.profile_values(profile.packed(), t, 2)


def profile_labels(profile: OperatingProfile | None, prefix: str) -> dict:
    """Dataset labels of a profile: ``<prefix>_profile`` (its kind) and ``<prefix>_profile_parameters`` (JSON)."""
    import json

    if profile is None:
        return {f"{prefix}_profile": "constant", f"{prefix}_profile_parameters": ""}
    params = profile.parameters()
    return {f"{prefix}_profile": profile.kind, f"{prefix}_profile_parameters": json.dumps(params, sort_keys=True)}
