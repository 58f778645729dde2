"""Operating profiles from what a user writes: the compact text form and scenario tables.

Compact text form (CLI and scenario files), numbers separated by commas::

    constant:VALUE
    ramp:START,END,START_S,END_S
    step:BEFORE,AFTER,TIME_S[,RISE_S]
    sine:MEAN,AMPLITUDE,FREQUENCY_HZ[,PHASE_DEG]
    runup:START,END,START_S,END_S
    table:FILE.csv            (two columns: time_s, value; a header line is allowed)

The profiles built are the dataclasses of :mod:`cmsim.dynamics.profiles`; a table's
CSV is read by :func:`cmsim.io.profile_csv.read_profile_csv`.
"""

from __future__ import annotations

from ..dynamics.profiles import PROFILE_KINDS, OperatingProfile
from ..errors import InputError, did_you_mean
from ..io.profile_csv import read_profile_csv
from ..validation import check_keys, clip_text, describe

__all__ = ["parse_profile", "profile_from_mapping"]


_ARGS = {
    "constant": ("value",),
    "ramp": ("start", "end", "start_s", "end_s"),
    "step": ("before", "after", "time_s", "rise_s"),
    "sine": ("mean", "amplitude", "frequency_hz", "phase_deg"),
    "runup": ("start", "end", "start_s", "end_s"),
}
_REQUIRED = {"constant": 1, "ramp": 4, "step": 3, "sine": 3, "runup": 4}


def _build(path: str, kind: str, kwargs: dict) -> OperatingProfile:
    try:
        return PROFILE_KINDS[kind](**kwargs)
    except InputError as err:
        raise err.at(path) from None


def parse_profile(text: str, path: str = "profile", folder=None) -> OperatingProfile:
    """A profile from its compact text form (module doc); errors name ``path``.

    ``folder``: where a relative ``table:FILE.csv`` path is found (None: the working directory).
    """
    if not isinstance(text, str) or ":" not in text:
        raise InputError(
            path,
            f"{clip_text(text)} is not a profile; allowed: KIND:NUMBERS with KIND one of {', '.join(PROFILE_KINDS)}",
        )
    kind, _, rest = text.partition(":")
    kind = kind.strip().lower()
    if kind not in PROFILE_KINDS:
        raise InputError(
            path,
            f"{clip_text(kind)} is not a profile kind{did_you_mean(kind, PROFILE_KINDS)}; "
            f"allowed: {', '.join(PROFILE_KINDS)}",
        )
    if kind == "table":
        times, values = read_profile_csv(rest.strip(), path, folder=folder)
        return _build(path, kind, {"times_s": times, "values": values, "source": rest.strip()})
    parts = [p.strip() for p in rest.split(",")]
    names = _ARGS[kind]
    if not (_REQUIRED[kind] <= len(parts) <= len(names)):
        need = ",".join(n.upper() for n in names)
        raise InputError(path, f"{clip_text(text)} has {len(parts)} number(s); allowed: {kind}:{need}")
    kwargs = {}
    for name, part in zip(names, parts, strict=False):  # trailing arguments are optional
        try:
            kwargs[name] = float(part)
        except ValueError:
            raise InputError(f"{path}.{name}", f"{clip_text(part)} is not a number") from None
    return _build(path, kind, kwargs)


def profile_from_mapping(data, path: str = "profile", folder=None) -> OperatingProfile:
    """A profile from a scenario entry: its compact string, or a table ``{kind = ..., <fields>}``.

    A table profile takes ``file`` (a CSV of time_s, value) or ``times_s`` and ``values`` lists;
    a relative CSV path is found in ``folder`` (the scenario file's; None: the working directory).
    """
    if isinstance(data, str):
        return parse_profile(data, path, folder)
    if not isinstance(data, dict):
        raise InputError(path, f"{describe(data)}, expected a profile string or a table with 'kind'")
    if "kind" not in data:
        raise InputError(f"{path}.kind", f"is missing; allowed: {', '.join(PROFILE_KINDS)}")
    kind = data["kind"]
    if not isinstance(kind, str) or kind not in PROFILE_KINDS:
        raise InputError(
            f"{path}.kind",
            f"{clip_text(kind)} is not a profile kind{did_you_mean(str(kind), PROFILE_KINDS)}; "
            f"allowed: {', '.join(PROFILE_KINDS)}",
        )
    if kind == "table":
        check_keys(data, ("kind", "file", "times_s", "values", "source"), path)
        if "file" in data:
            times, values = read_profile_csv(data["file"], f"{path}.file", folder=folder)
            return _build(path, kind, {"times_s": times, "values": values, "source": str(data["file"])})
        for key in ("times_s", "values"):
            if not isinstance(data.get(key), list):
                raise InputError(f"{path}.{key}", "is missing; a table profile needs 'file' or 'times_s' and 'values'")
        source = data.get("source", path)
        if not isinstance(source, str):
            raise InputError(f"{path}.source", f"{describe(source)}, expected a string")
        return _build(path, kind, {"times_s": data["times_s"], "values": data["values"], "source": source})
    names = _ARGS[kind]
    check_keys(data, ("kind", *names), path)
    for name in names[: _REQUIRED[kind]]:
        if name not in data:
            raise InputError(
                f"{path}.{name}", f"is missing; a {kind} profile needs {', '.join(names[: _REQUIRED[kind]])}"
            )
    return _build(path, kind, {n: data[n] for n in names if n in data})
