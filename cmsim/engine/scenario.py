"""Scenario files: the TOML schema of a dataset, parsed and validated strictly.

A scenario names the dataset, its root seed, the transmission (a preset plus
overrides, as in a transmission file), the record (duration, sample rate,
settle time, channels), the sweep (axes as lists for a grid, or ranges for
random / Latin-hypercube samples; repeats), the split, the sensors and the
feature options::

    name = "quickstart"
    seed = 20261213

    [transmission]
    preset = "paper"

    [record]
    duration_s = 0.5
    sample_rate_hz = 75000
    settle_s = 0.1
    channels = ["bearing_forces", "housing_accel", "dte", "tacho"]

    [sweep]
    torque_nm = [10.0, 50.0, 100.0]
    speed_rpm = [1000.0]
    friction = [0.0, 0.03]
    cage_slip = [0.0, 0.01]
    repeats = 2

Operating profiles (torque or speed over time, :mod:`cmsim.dynamics.profiles`)
replace the swept value of their axis::

    [profile]
    speed_rpm = "runup:100,1000,0,0.2"       # or a table {kind = "runup", start = 100, ...}
    torque_nm = {kind = "step", before = 50.0, after = 100.0, time_s = 0.1}
    tables = 5                              # pre-calculated model: tables across a varying torque

and ``[model] mesh_model = "original"`` selects the original mesh model.

Every error is one line naming the key path (``sweep.torque_nm[2]``) and what
is allowed; unknown keys get a did-you-mean.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import unicodedata
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..io.toml_files import read_toml
from ..transmission import Transmission, transmission_from_mapping, transmission_to_mapping
from ..validation import check_int, check_keys, check_real, check_table, describe

__all__ = ["AXES", "CHANNEL_GROUPS", "Scenario", "SweepAxis", "load_scenario", "scenario_from_mapping"]

#: sweep axes: name -> (lower, upper, inclusive upper?) bounds of their values
AXES = {
    "torque_nm": (0.0, 1e6),
    "speed_rpm": (0.0, 1e5),
    "friction": (0.0, 0.5),
    "cage_slip": (0.0, 0.25),
    "cage_slip_mean": (0.0, 0.2),
    "mesh_torque_nm": (0.0, 1e6),
}
_POSITIVE = {"torque_nm", "speed_rpm", "mesh_torque_nm"}

#: channel groups of [record].channels
CHANNEL_GROUPS = (
    "bearing_forces",
    "housing_accel",
    "dte",
    "tacho",
    "mesh_forces",
    "orbits",
    "speeds",
    "power",
    "operating",
)
_BEARINGS = ("1b1", "1b2", "2b1", "2b2")
#: every channel a record can keep (mesh_force_pair<k>_n: one per pair slot)
CHANNELS = (
    "time_s",
    "torque_nm",
    "speed_rpm",
    "gear1_angle_rad",
    "gear1_speed_rad_s",
    "gear2_angle_rad",
    "gear2_speed_rad_s",
    "dte_m",
    "mesh_force_n",
    "mesh_force_reverse_n",
    "mesh_squeeze_force_n",
    "mesh_friction_torque_gear1_nm",
    "mesh_friction_torque_gear2_nm",
    "input_torque_nm",
    "power_input_w",
    "power_output_w",
    "power_dissipated_w",
    "tacho1",
    "tacho2",
    *(f"bearing_{b}_force_{c}_n" for b in _BEARINGS for c in ("x", "y", "loa", "oloa")),
    *(f"accel_{b}_m_s2" for b in _BEARINGS),
    *(f"{n}_{c}_m" for n in ("1b1", "1R1", "1b2", "2b1", "2R1", "2b2") for c in ("x", "y")),
)
_BEARING_CHANNEL_GROUPS = ("bearing_forces", "housing_accel")
_PAIR_CHANNEL = re.compile(r"mesh_force_pair(0|[1-9][0-9]*)_n")
#: the longest dataset name [characters]
NAME_MAX_CHARS = 100


def pair_slot_count() -> int:
    """Tooth-pair slots of every mesh table (the channels mesh_force_pair0_n ...): the gear-1 teeth
    around the mesh that the candidate contacts examine (:func:`cmsim.contact.candidates.pair_slots`)."""
    from ..contact.candidates import pair_slots

    return len(set(pair_slots()[0].tolist()))


def _channel(path: str, name, bearing_only: bool = False) -> str:
    """A channel or group name of [record].channels / [features].channels, checked."""
    from ..errors import did_you_mean

    value = _string(path, name)
    groups = _BEARING_CHANNEL_GROUPS if bearing_only else CHANNEL_GROUPS
    names = [c for c in CHANNELS if not bearing_only or c.startswith(("bearing_", "accel_"))]
    if value in groups or value in names:
        return value
    pair = None if bearing_only else _PAIR_CHANNEL.fullmatch(value)
    if pair is not None:
        slots = pair_slot_count()
        if int(pair.group(1)) < slots:
            return value
        raise InputError(
            path,
            f"'{_short(value)}' is not a channel: the mesh tables have {slots} tooth-pair slots; "
            f"allowed: mesh_force_pair0_n ... mesh_force_pair{slots - 1}_n",
        )
    value = _short(value)
    allowed = f"groups {', '.join(groups)} or a channel name"
    raise InputError(
        path,
        f"'{value}' is not a channel{did_you_mean(value, [*groups, *names])}; allowed: {allowed}"
        + (" measured at a bearing" if bearing_only else ""),
    )


_TOP = (
    "name",
    "seed",
    "description",
    "transmission",
    "record",
    "sweep",
    "split",
    "sensors",
    "features",
    "model",
    "faults",
    "profile",
)
_RECORD = ("duration_s", "sample_rate_hz", "settle_s", "channels")
_SWEEP = ("mode", "samples", "repeats", *AXES)
_SPLIT = ("method", "test_fraction", "axis", "values")
_SENSORS = ("resonance_hz", "damping_ratio", "effective_mass_kg", "snr_db", "noise", "direction")
_FEATURES = ("channels", "gmf_harmonics", "sidebands", "envelope_band_hz", "tsa_points_per_rev")
_MODEL = (
    "positions",
    "plane",
    "compliance",
    "fe_density",
    "friction_threshold_m_s",
    "film_thickness_min_m",
    "substeps",
    "mesh_model",
)
_PROFILE = ("torque_nm", "speed_rpm", "tables")


@dataclass(frozen=True)
class SweepAxis:
    """Values (grid, or choices) or a range (random / Latin-hypercube) of one swept parameter."""

    name: str
    values: tuple[float, ...] = ()
    low: float | None = None
    high: float | None = None

    @property
    def is_range(self) -> bool:
        return self.low is not None


@dataclass(frozen=True)
class Scenario:
    """A validated scenario; ``resolved`` is the canonical mapping it was built from."""

    name: str
    seed: int
    transmission: Transmission
    duration_s: float
    sample_rate_hz: float
    settle_s: float
    channels: tuple[str, ...]
    sweep_mode: str
    samples: int
    repeats: int
    axes: tuple[SweepAxis, ...]
    split_method: str
    test_fraction: float
    split_axis: str | None
    split_values: tuple[float, ...]
    sensors: dict = field(default_factory=dict)
    features: dict = field(default_factory=dict)
    model: dict = field(default_factory=dict)
    faults: tuple[dict, ...] = ({"type": "healthy"},)
    description: str = ""
    resolved: dict = field(default_factory=dict, compare=False)
    # [profile]: "torque_nm" / "speed_rpm" -> OperatingProfile, "tables" -> int
    profiles: dict = field(default_factory=dict, compare=False)

    @property
    def hash(self) -> str:
        """SHA-256 of the canonical JSON of the resolved scenario."""
        text = json.dumps(self.resolved, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    def axis(self, name: str) -> SweepAxis | None:
        return next((a for a in self.axes if a.name == name), None)


def _short(text: str, limit: int = 40) -> str:
    """A user's string for a message: at most ``limit`` characters, control characters escaped."""
    text = text if len(text) <= limit else text[: limit - 3] + "..."
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def check_name(value: Any) -> str:
    """The dataset name, if it is a safe file name: 1 to NAME_MAX_CHARS characters, printable, none of
    / \\ : * ? " < > |, not starting with '.' or a space, not ending with '.' or a space, no '..'."""
    name = _string("name", value)
    allowed = (
        f'allowed: 1 to {NAME_MAX_CHARS} printable characters without / \\ : * ? " < > |, '
        "not starting with '.' or a space, not ending with '.' or a space"
    )
    problem = None
    if not name.strip():
        problem = "is empty"
    elif len(name) > NAME_MAX_CHARS:
        problem = f"has {len(name)} characters"
    elif any(unicodedata.category(c).startswith(("C", "Z")) and c != " " for c in name):
        problem = "holds a control, format or separator character"
    elif any(c in '/\\:*?"<>|' for c in name):
        problem = "holds a character that is not allowed in a file name"
    elif name.startswith((".", " ")) or name.endswith((".", " ")) or ".." in name:
        problem = "starts or ends with '.' or a space, or holds '..'"
    if problem:
        raise InputError("name", f"'{_short(name)}' {problem}; {allowed}")
    return name


def _has_root_crack(variant: dict) -> bool:
    return variant.get("type") == "root_crack" or any(_has_root_crack(p) for p in variant.get("parts", ()))


def _string(path: str, value: Any, allowed: tuple[str, ...] | None = None) -> str:
    if not isinstance(value, str):
        raise InputError(path, f"{describe(value)}, expected a string")
    if allowed is not None and value not in allowed:
        from ..errors import did_you_mean

        raise InputError(
            path, f"'{_short(value)}' is not allowed{did_you_mean(value, allowed)}; allowed: {', '.join(allowed)}"
        )
    return value


def _axis(name: str, value: Any, mode: str) -> SweepAxis:
    path = f"sweep.{name}"
    lo, hi = AXES[name]
    strict = name in _POSITIVE
    bounds = {"gt": lo} if strict else {"ge": lo}
    bounds["le" if name not in ("cage_slip_mean",) else "lt"] = hi
    if isinstance(value, dict):
        if mode == "grid":
            raise InputError(path, "a range {min, max} needs sweep.mode = 'random' or 'lhs'; a grid takes a list")
        check_keys(value, ("min", "max"), path)
        if "min" not in value or "max" not in value:
            raise InputError(path, "a range needs both 'min' and 'max'")
        low = check_real(f"{path}.min", value["min"], **bounds)
        high = check_real(f"{path}.max", value["max"], **bounds)
        if high < low:
            raise InputError(f"{path}.max", f"{high!r} is below min {low!r}; allowed: max >= min")
        return SweepAxis(name, low=low, high=high)
    if isinstance(value, int | float) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list):
        raise InputError(path, f"{describe(value)}, expected a list of numbers or a table {{min, max}}")
    if not value:
        raise InputError(path, "is empty; a swept axis needs at least one value")
    values = tuple(check_real(f"{path}[{i}]", v, **bounds) for i, v in enumerate(value))
    if len(set(values)) != len(values):
        raise InputError(path, "has repeated values; list each value once (use sweep.repeats for repetitions)")
    return SweepAxis(name, values=values)


def scenario_from_mapping(data: dict, *, source: str = "scenario", folder=None) -> Scenario:
    """Validate a parsed scenario (see the module doc).

    ``folder``: where a relative profile CSV path (``table:FILE.csv``, ``file = ...``) is found; the
    scenario file's folder (:func:`load_scenario`), or None for the working directory.
    """
    if not isinstance(data, dict):
        raise InputError(source, "expected a TOML table at the top level")
    check_keys(data, _TOP, "")
    if "name" not in data:
        raise InputError("name", "is missing; every scenario has a name")
    name = check_name(data["name"])
    seed = check_int("seed", data.get("seed", 0), ge=0, le=2**63 - 1)
    description = _string("description", data.get("description", ""))
    trans_table = data.get("transmission", {"preset": "paper"})
    if not isinstance(trans_table, dict):
        raise InputError("transmission", f"{describe(trans_table)}, expected a table")
    transmission = transmission_from_mapping(trans_table, path="transmission")

    record = check_table(data, "record", "", _RECORD)
    duration = check_real("record.duration_s", record.get("duration_s", 1.0), gt=0.0, le=3600.0)
    fs = check_real("record.sample_rate_hz", record.get("sample_rate_hz", 75000.0), ge=1000.0, le=1e7)
    settle = check_real("record.settle_s", record.get("settle_s", 0.1), ge=0.0, le=3600.0)
    channels = record.get("channels", ["bearing_forces", "housing_accel", "dte", "tacho"])
    if not isinstance(channels, list) or not channels:
        raise InputError("record.channels", f"{describe(channels)}, expected a non-empty list of channel names")
    channels = tuple(_channel(f"record.channels[{i}]", c) for i, c in enumerate(channels))

    sweep = check_table(data, "sweep", "", _SWEEP)
    if "sweep" not in data:
        raise InputError("sweep", "is missing; a scenario sweeps at least torque_nm and speed_rpm")
    mode = _string("sweep.mode", sweep.get("mode", "grid"), ("grid", "random", "lhs"))
    samples = check_int("sweep.samples", sweep.get("samples", 1), ge=1, le=10**6)
    if mode == "grid" and "samples" in sweep:
        raise InputError("sweep.samples", "is only for sweep.mode 'random' or 'lhs'")
    repeats = check_int("sweep.repeats", sweep.get("repeats", 1), ge=1, le=10**5)
    profile_t = check_table(data, "profile", "", _PROFILE)
    profiles = _profiles(profile_t, folder)
    for required in ("torque_nm", "speed_rpm"):
        if required in profiles and required in sweep:
            raise InputError(f"profile.{required}", f"and sweep.{required} are both given; allowed: one of them")
        if required not in sweep and required not in profiles:
            raise InputError(
                f"sweep.{required}",
                "is missing; allowed: a list of values or a range {min, max}, or profile." + required,
            )
    axes = tuple(_axis(n, sweep[n], mode) for n in AXES if n in sweep)

    split = check_table(data, "split", "", _SPLIT)
    method = _string("split.method", split.get("method", "random"), ("random", "holdout", "none"))
    test_fraction = check_real("split.test_fraction", split.get("test_fraction", 0.2), ge=0.0, le=1.0)
    split_axis, split_values = None, ()
    if method == "holdout":
        if "axis" not in split or "values" not in split:
            raise InputError("split", "a holdout split needs 'axis' and 'values'")
        split_axis = _string("split.axis", split["axis"], tuple(a.name for a in axes))
        vals = split["values"]
        if not isinstance(vals, list) or not vals:
            raise InputError("split.values", f"{describe(vals)}, expected a non-empty list of values of the axis")
        split_values = tuple(check_real(f"split.values[{i}]", v) for i, v in enumerate(vals))
        grid_values = next(a for a in axes if a.name == split_axis).values
        grid_set = set(grid_values)
        for i, v in enumerate(split_values):
            if grid_values and v not in grid_set:
                raise InputError(
                    f"split.values[{i}]",
                    f"{v!r} is not a value of sweep.{split_axis}; allowed: {', '.join(map(repr, grid_values))}",
                )
    elif "axis" in split or "values" in split:
        raise InputError("split.axis" if "axis" in split else "split.values", "is only for split.method 'holdout'")

    sensors_t = check_table(data, "sensors", "", _SENSORS)
    sensors = {
        "resonance_hz": check_real("sensors.resonance_hz", sensors_t.get("resonance_hz", 4000.0), gt=0.0, lt=fs / 2),
        "damping_ratio": check_real("sensors.damping_ratio", sensors_t.get("damping_ratio", 0.05), gt=0.0, lt=1.0),
        "effective_mass_kg": check_real("sensors.effective_mass_kg", sensors_t.get("effective_mass_kg", 2.0), gt=0.0),
        "snr_db": check_real("sensors.snr_db", sensors_t.get("snr_db", 30.0), ge=-20.0, le=200.0),
        "noise": sensors_t.get("noise", True),
        "direction": _string("sensors.direction", sensors_t.get("direction", "loa"), ("loa", "oloa", "x", "y")),
    }
    if not isinstance(sensors["noise"], bool):
        raise InputError("sensors.noise", f"{describe(sensors['noise'])}, expected true or false")

    feat_t = check_table(data, "features", "", _FEATURES)
    band = feat_t.get("envelope_band_hz", [2000.0, 8000.0])
    if not isinstance(band, list) or len(band) != 2:
        raise InputError("features.envelope_band_hz", f"{describe(band)}, expected [low, high] in Hz")
    band = [check_real(f"features.envelope_band_hz[{i}]", b, gt=0.0, lt=fs / 2) for i, b in enumerate(band)]
    if band[1] <= band[0]:
        raise InputError("features.envelope_band_hz[1]", f"{band[1]!r} is not above the low edge {band[0]!r}")
    features = {
        "channels": _feature_channels(feat_t, channels),
        "gmf_harmonics": check_int("features.gmf_harmonics", feat_t.get("gmf_harmonics", 5), ge=1, le=50),
        "sidebands": check_int("features.sidebands", feat_t.get("sidebands", 2), ge=0, le=20),
        "envelope_band_hz": band,
        "tsa_points_per_rev": check_int(
            "features.tsa_points_per_rev", feat_t.get("tsa_points_per_rev", 1024), ge=64, le=65536
        ),
    }

    model_t = check_table(data, "model", "", _MODEL)
    model = {
        "positions": check_int("model.positions", model_t.get("positions", 128), ge=8, le=4096),
        "plane": _string("model.plane", model_t.get("plane", "plane_strain"), ("plane_strain", "plane_stress")),
        "friction_threshold_m_s": check_real(
            "model.friction_threshold_m_s", model_t.get("friction_threshold_m_s", 0.01), gt=0.0, le=10.0
        ),
        "film_thickness_min_m": check_real(
            "model.film_thickness_min_m", model_t.get("film_thickness_min_m", 1e-6), gt=0.0, le=1e-3
        ),
    }
    if "substeps" in model_t:
        model["substeps"] = check_int("model.substeps", model_t["substeps"], ge=1, le=10000)
    # compliance and mesh_model are kept out of the resolved scenario at their defaults (stable ids and hashes)
    compliance = _string("model.compliance", model_t.get("compliance", "analytic"), ("analytic", "fe"))
    if compliance == "fe":
        model["compliance"] = "fe"
        model["fe_density"] = check_int("model.fe_density", model_t.get("fe_density", 2), ge=1, le=16)
        from ..fe.gear_mesh import check_fe_density
        from ..geometry.pair import pair_geometry

        pair = pair_geometry(transmission)
        for tooth, gear in ((pair.tooth1, transmission.gear1), (pair.tooth2, transmission.gear2)):
            check_fe_density(tooth, gear.bore_radius_m, model["fe_density"], "model.fe_density")
    elif "fe_density" in model_t:
        raise InputError("model.fe_density", "is only for model.compliance 'fe'")
    if "mesh_model" in model_t:
        mesh_model = _string("model.mesh_model", model_t["mesh_model"], ("precalculated", "original"))
        if mesh_model != "precalculated":
            model["mesh_model"] = mesh_model
    if model.get("mesh_model") == "original" and "mesh_torque_nm" in sweep:
        raise InputError("sweep.mesh_torque_nm", "is only for model.mesh_model 'precalculated'")
    if "torque_nm" in profiles and "mesh_torque_nm" in sweep:
        raise InputError("sweep.mesh_torque_nm", "cannot be combined with profile.torque_nm")

    faults_t = data.get("faults", [{"type": "healthy"}])
    from .faults import parse_faults

    faults = parse_faults(faults_t, transmission)
    if model.get("compliance") == "fe" and any(_has_root_crack(v) for v in faults):
        raise InputError(
            "model.compliance", "'fe' does not model a root crack; allowed with root_crack faults: 'analytic'"
        )

    resolved = {
        "name": name,
        "seed": seed,
        "description": description,
        "transmission": {"preset": "paper", **transmission_to_mapping(transmission)},
        "record": {"duration_s": duration, "sample_rate_hz": fs, "settle_s": settle, "channels": list(channels)},
        "sweep": {
            "mode": mode,
            **({"samples": samples} if mode != "grid" else {}),
            "repeats": repeats,
            **{a.name: ({"min": a.low, "max": a.high} if a.is_range else list(a.values)) for a in axes},
        },
        "split": {
            "method": method,
            "test_fraction": test_fraction,
            **({"axis": split_axis, "values": list(split_values)} if method == "holdout" else {}),
        },
        "sensors": sensors,
        "features": features,
        "model": model,
        "faults": faults_t,
    }
    if profiles:
        resolved["profile"] = {k: v.parameters() for k, v in profiles.items() if k != "tables"}
        if "torque_nm" in profiles:  # the tables across a varying torque
            resolved["profile"]["tables"] = profiles.get("tables", 5)
    scenario = Scenario(
        name=name,
        seed=seed,
        transmission=transmission,
        duration_s=duration,
        sample_rate_hz=fs,
        settle_s=settle,
        channels=channels,
        sweep_mode=mode,
        samples=samples,
        repeats=repeats,
        axes=axes,
        split_method=method,
        test_fraction=test_fraction,
        split_axis=split_axis,
        split_values=split_values,
        sensors=sensors,
        features=features,
        model=model,
        faults=tuple(faults),
        description=description,
        resolved=_json_safe(resolved),
        profiles=profiles,
    )
    from .limits import check_limits

    check_limits(scenario)
    return scenario


def kept_channels(names) -> list[str]:
    """The channel names that [record].channels ``names`` (groups and names, checked) expand to."""
    from .case_run import expand_channels

    pairs = [f"mesh_force_pair{j}_n" for j in range(pair_slot_count())]
    return expand_channels(names, [*CHANNELS, *pairs])


def _feature_channels(table: dict, record_channels) -> list[str]:
    """[features].channels: bearing channels (or their groups) that the record keeps.

    Features are computed from the kept channels (so that ``cmsim features`` recomputes them from the
    records). Not given: the housing accelerations the record keeps (``["housing_accel"]`` when it
    keeps all four), none if it keeps none. An empty list computes no features.
    """
    kept = kept_channels(record_channels)
    if "channels" not in table:
        accel = [c for c in kept if c.startswith("accel_")]
        return ["housing_accel"] if len(accel) == len(kept_channels(["housing_accel"])) else accel
    names = table["channels"]
    if not isinstance(names, list):
        raise InputError("features.channels", f"{describe(names)}, expected a list of bearing channels")
    out = []
    for i, c in enumerate(names):
        path = f"features.channels[{i}]"
        name = _channel(path, c, bearing_only=True)
        lacking = [k for k in kept_channels([name]) if k not in kept]
        if lacking:
            offer = [k for k in kept if k.startswith(("accel_", "bearing_"))]
            raise InputError(
                path,
                f"'{name}' needs {', '.join(lacking)}, which record.channels does not keep; allowed: "
                + (", ".join(offer) if offer else "none until record.channels keeps housing_accel or bearing_forces")
                + " (features are computed from the kept channels)",
            )
        if name not in out:
            out.append(name)
    return out


def _profiles(table: dict, folder=None) -> dict:
    """The [profile] table: torque [N m] (> 0) and speed [rpm] (>= 0) profiles, and the table count."""
    from ..dynamics.profiles import Table, profile_from_mapping

    out: dict = {}
    for key, allow_zero in (("torque_nm", False), ("speed_rpm", True)):
        if key in table:
            path = f"profile.{key}"
            prof = profile_from_mapping(table[key], path, folder=folder).check(path, allow_zero=allow_zero)
            high = AXES[key][1]
            if not prof.maximum() <= high:
                raise InputError(
                    path,
                    f"the {prof.kind} profile reaches {prof.maximum():.6g}; allowed: values <= {high:g} at all times",
                )
            if isinstance(prof, Table):  # a file is read once: the resolved scenario keeps its numbers
                prof = Table(prof.times_s, prof.values, source=prof.source)
            if key == "speed_rpm" and not prof.maximum() > 0.0:
                raise InputError(f"profile.{key}", "never exceeds 0 rpm; allowed: a speed > 0 at some time")
            out[key] = prof
    if "tables" in table:
        if not out.get("torque_nm"):
            raise InputError("profile.tables", "is only for a varying profile.torque_nm")
        out["tables"] = check_int("profile.tables", table["tables"], ge=2, le=64)
    return out


def _json_safe(obj):
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return str(obj)
    return obj


def load_scenario(file: Any) -> Scenario:
    """Read and validate a scenario TOML file.

    Parameters
    ----------
    file : str, os.PathLike or file object
        The scenario's TOML file (README, "Scenario reference"), or an open
        text or binary stream of one. Quantities carry their unit in their
        key (``torque_nm`` [N m], ``speed_rpm`` [rpm], ``duration_s`` [s],
        ``sample_rate_hz`` [Hz]); a relative profile CSV path is taken from
        the file's folder (from the working directory for a stream).

    Returns
    -------
    Scenario
        The validated scenario: its transmission, record settings, sweep
        axes, faults, sensors, features, split and ``hash`` (SHA-256 of the
        resolved scenario).

    Raises
    ------
    InputError
        If the file cannot be read or parsed, or a key is unknown, missing or
        out of range; the one-line message names the key and what is allowed.

    References
    ----------
    .. [1] *A dynamic model for the study of gear transmissions* (the seed
       paper): the ``paper`` transmission preset is its Tables 1-3.

    Examples
    --------
    >>> import io
    >>> import cmsim
    >>> text = '''
    ... name = "two_loads"
    ... seed = 1
    ... [sweep]
    ... torque_nm = [10.0, 50.0]
    ... speed_rpm = [1000.0]
    ... '''
    >>> scenario = cmsim.load_scenario(io.StringIO(text))
    >>> scenario.name, scenario.sample_rate_hz, [axis.values for axis in scenario.axes]
    ('two_loads', 75000.0, [(10.0, 50.0), (1000.0,)])
    >>> cmsim.load_scenario(io.StringIO(text.replace("10.0", "-10.0")))
    Traceback (most recent call last):
    ...
    cmsim.errors.InputError: sweep.torque_nm[0]: -10.0 is out of range; allowed: > 0 and <= 1e+06
    """
    data, name = read_toml(file)
    folder = None if hasattr(file, "read") else Path(name).parent
    return scenario_from_mapping(data, source=name, folder=folder)
