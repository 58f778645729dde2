"""The [[faults]] tables of a scenario: fault variants with severities, and their labels.

Each table is one fault variant; its severity key may be a list, giving one
variant per value (ranked into severity classes low / medium / high for
three values, s1 ... sN for two or more than three; a list of one value is
the scalar). ``type = "compound"`` combines the single faults listed in
``parts``. User keys carry their units (``depth_mm``, ``depth_um``,
``width_mm``); inside, everything is SI, and an error names the user's key
with the value and the allowed range in the user's unit
(``faults[2].depth_mm: 100.0 is out of range; allowed: > 0 and < 50``;
``faults[3].parts[1].depth_um`` inside a compound fault). The same physical
fault twice (in two tables, or a scalar and a list holding its value) is
refused naming both tables. The label ``fault_severity`` of a variant is the
value of its type's severity key in SI units (``depth_um = 10`` gives 1e-5;
the ISO 1328 grade for ``profile_errors``; an unbalance's m e [kg m] or ISO 1940 grade G as e omega
[m/s], a misalignment's offset [m] or angle [rad]), 1 for a missing tooth, 0 when
healthy, the first part's for a compound fault::

    [[faults]]
    type = "healthy"

    [[faults]]
    type = "root_crack"
    gear = 1
    tooth = 0
    depth_mm = [0.5, 1.0, 2.0]

    [[faults]]
    type = "outer_race"
    bearing = "1b1"
    width_mm = 1.0
    depth_um = [5.0, 10.0, 20.0]

    [[faults]]
    type = "unbalance"
    gear = 1
    mass_kg_m = [1e-4, 2e-4, 4e-4]   # or grade = 6.3 (ISO 1940, mm/s); or node = "1b2"

    [[faults]]
    type = "misalignment"
    coupling = "input"               # or "output"
    parallel_mm = [0.05, 0.1, 0.2]   # and/or angular_deg

    [[faults]]
    type = "flank_wear"              # Archard wear of every tooth's working flank, its largest depth
    gear = 2
    depth_um = [5.0, 10.0, 20.0]     # the shape: Archard's at wear_torque_nm (default 100 N m)

    [[faults]]
    type = "compound"
    parts = [{ type = "eccentricity", gear = 1, eccentricity_um = 20.0 },
             { type = "inner_race", bearing = "1b2", width_mm = 1.0, depth_um = 10.0 }]
"""

from __future__ import annotations

import re

import numpy as np

from ..errors import InputError, did_you_mean
from ..faults.bearing import BallDefect, ExtraClearance, RaceDefect, Waviness
from ..faults.gear import ChippedTip, Eccentricity, FlankWear, MissingTooth, ProfileErrors, RootCrack, ToothSpall
from ..faults.shaft import SHAFT_FAULTS, Misalignment, Unbalance
from ..units import deg_to_rad, mm_to_m, um_to_m
from ..validation import check_int, check_keys, check_real, describe, rescale_range_error

__all__ = [
    "FAULT_TYPES",
    "WEAR_TORQUE_NM",
    "build_faults",
    "build_shaft_faults",
    "fault_labels",
    "flank_wear_fault",
    "parse_faults",
    "severity_si",
    "wear_context",
]

#: the load torque [N m] whose Archard profile shapes a flank_wear fault given without wear_torque_nm or
#: wear_history (the paper's rated load; the shape changes little with the torque: the load sharing at the
#: ends of the double-contact zones moves, by about 5 % of the largest depth from 40 to 100 N m on the paper pair)
WEAR_TORQUE_NM = 100.0

#: type -> (required keys, optional keys with their defaults, the severity key that may list values)
FAULT_TYPES = {
    "healthy": ((), {}, None),
    "root_crack": (("gear", "tooth", "depth_mm"), {"angle_deg": 45.0}, "depth_mm"),
    "spall": (
        ("gear", "tooth", "width_mm", "depth_um"),
        {"position": 0.5, "face_fraction": 1.0, "mesh": None},
        "width_mm",
    ),
    "chipped_tip": (("gear", "tooth", "height_mm"), {}, "height_mm"),
    "flank_wear": (("gear", "depth_um"), {"mesh": None, "wear_torque_nm": None, "wear_history": None}, "depth_um"),
    "missing_tooth": (("gear", "tooth"), {}, None),
    "eccentricity": (("gear", "eccentricity_um"), {"phase_deg": 0.0}, "eccentricity_um"),
    "profile_errors": (("gear", "quality_grade"), {}, "quality_grade"),
    "outer_race": (("bearing", "width_mm", "depth_um"), {"angle_deg": None, "profile": None}, "depth_um"),
    "inner_race": (("bearing", "width_mm", "depth_um"), {"angle_deg": 0.0, "profile": None}, "depth_um"),
    "ball": (("bearing", "width_mm", "depth_um"), {"ball": 0}, "depth_um"),
    "waviness": (("bearing", "race", "order", "amplitude_um"), {"phase_deg": 0.0}, "amplitude_um"),
    "clearance": (("bearing", "extra_um"), {}, "extra_um"),
    "unbalance": (
        (),
        {"gear": None, "node": None, "mass_kg_m": None, "grade": None, "phase_deg": 0.0},
        ("mass_kg_m", "grade"),
    ),
    "misalignment": (
        ("coupling",),
        {
            "parallel_mm": 0.0,
            "angular_deg": 0.0,
            "direction_deg": 0.0,
            "lateral_stiffness_n_per_m": 1.0e7,
            "stiffness_ripple": 0.3,
        },
        ("parallel_mm", "angular_deg"),
    ),
    "compound": (("parts",), {}, None),
}
_SCALE = {"_mm": mm_to_m(1.0), "_um": um_to_m(1.0)}
_INTS = {"gear", "tooth", "quality_grade", "ball", "order"}
_STRINGS = {"bearing", "race", "mesh", "node", "coupling", "profile"}
#: optional keys a variant holds only when given (a drivetrain's mesh; an unbalance's place and size, one
#: of each pair; a race defect's profile; flank wear's load), so that the ids of other scenarios stay
_ONLY_GIVEN = {"mesh", "gear", "node", "mass_kg_m", "grade", "profile", "wear_torque_nm", "wear_history"}
#: keys whose value is a list of tables, not a list of severities (flank wear's load history)
_HISTORIES = {"wear_history"}
#: user keys checked here, in the user's unit (the others by the fault classes, in SI)
_BOUNDS = {"position": {"ge": 0.0, "le": 1.0}}
#: the field of a fault class that a user key becomes, where it is not the key with its unit suffix
#: replaced by "_m" (spall position -> radius_m is a derived radius, not a unit change)
_SI_FIELDS = {("clearance", "extra_um"): "clearance_m", ("spall", "position"): "radius_m"}


def _severity_key(kind: str, table: dict):
    """The severity key of a ``kind`` fault table: its type's, or of a type with several (an unbalance's
    ``mass_kg_m`` or ``grade``, a misalignment's ``parallel_mm`` or ``angular_deg``) the first the table
    gives a non-zero value (else the first)."""
    key = FAULT_TYPES[kind][2]
    if not isinstance(key, tuple):
        return key
    return next((k for k in key if table.get(k) not in (None, 0, 0.0)), key[0])


def _value(path: str, key: str, value):
    if key in _HISTORIES:
        return _wear_history(path, value)
    if key == "gear" and isinstance(value, str):  # a drivetrain's gear by name (checked against the machine)
        return value
    if key in _INTS:
        return check_int(path, value, ge=0)
    if key in _STRINGS:
        if not isinstance(value, str):
            raise InputError(path, f"{describe(value)}, expected a string")
        return value
    if value is None:
        return None
    return check_real(path, value, **_BOUNDS.get(key, {}))


def _unit_scale(key: str) -> float:
    """Size of the unit of a user key in SI units: 1e-3 for ``*_mm``, 1e-6 for ``*_um``, else 1."""
    for suffix, scale in _SCALE.items():
        if key.endswith(suffix):
            return scale
    return 1.0


def _si_field(kind: str, key: str) -> str:
    """The fault class's field that the user key ``key`` of a ``kind`` fault becomes."""
    if (kind, key) in _SI_FIELDS:
        return _SI_FIELDS[(kind, key)]
    for suffix in _SCALE:
        if key.endswith(suffix):
            return key[: -len(suffix)] + "_m"
    return key


def _single(path: str, table: dict, allow_list: bool) -> list[dict]:
    """One fault table -> its variants, each {'type':..., key: value (user units)}."""
    if not isinstance(table, dict):
        raise InputError(path, f"{describe(table)}, expected a table")
    kind = table.get("type", "healthy")
    if not isinstance(kind, str):
        raise InputError(f"{path}.type", f"{describe(kind)}, expected a fault type; allowed: {', '.join(FAULT_TYPES)}")
    if kind not in FAULT_TYPES:
        raise InputError(
            f"{path}.type",
            f"'{kind}' is not a fault type{did_you_mean(kind, FAULT_TYPES)}; allowed: {', '.join(FAULT_TYPES)}",
        )
    required, optional, _ = FAULT_TYPES[kind]
    severity = _severity_key(kind, table)
    check_keys(table, ("type", *required, *optional), path)
    for key in required:
        if key not in table:
            raise InputError(f"{path}.{key}", f"is missing; a '{kind}' fault needs {', '.join(required)}")
    base = {"type": kind}
    lists = None
    for key in (*required, *optional):
        if key == "parts" or (key in _ONLY_GIVEN and key not in table):
            continue
        value = table.get(key, optional.get(key))
        if isinstance(value, list) and key not in _HISTORIES:
            if key != severity or not allow_list:
                raise InputError(
                    f"{path}.{key}",
                    "only the severity key may list values"
                    + (f" ('{severity}' for a '{kind}' fault)" if severity else ""),
                )
            if not value:
                raise InputError(f"{path}.{key}", "is empty; list at least one severity")
            lists = [_value(f"{path}.{key}[{i}]", key, v) for i, v in enumerate(value)]
            if len(set(lists)) != len(lists):
                raise InputError(f"{path}.{key}", "has repeated values")
        else:
            base[key] = _value(f"{path}.{key}", key, value)
    if kind == "compound":
        parts = table["parts"]
        if not isinstance(parts, list) or len(parts) < 2:
            raise InputError(f"{path}.parts", f"{describe(parts)}, expected a list of at least two fault tables")
        base["parts"] = []
        for i, part in enumerate(parts):
            if isinstance(part, dict) and part.get("type") in ("compound", "healthy"):
                raise InputError(f"{path}.parts[{i}].type", "a compound fault combines single faults")
            [variant] = _single(f"{path}.parts[{i}]", part, allow_list=False)
            base["parts"].append(variant)
        return [base]
    if lists is None:
        return [base]
    if len(lists) == 1:  # a list of one value is the scalar: the same variant, the same label
        return [{**base, severity: lists[0]}]
    ranked = sorted(lists)
    names = ("low", "medium", "high") if len(ranked) == 3 else tuple(f"s{i + 1}" for i in range(len(ranked)))
    return [{**base, severity: v, "_class": names[ranked.index(v)]} for v in lists]


def parse_faults(tables, transmission=None) -> list[dict]:
    """Validate the [[faults]] list (against ``transmission`` when given); returns the variants
    (user units, JSON-able).

    Raises
    ------
    InputError
        At the user's key (``faults[2].depth_mm``, ``faults[3].parts[1].width_mm``)
        with the value and the allowed range in the key's unit; at
        ``faults[j]`` for a variant that repeats one of ``faults[i]``.
    """
    if not isinstance(tables, list) or not tables:
        raise InputError("faults", f"{describe(tables)}, expected a list of [[faults]] tables")
    variants = []
    seen: dict = {}
    for i, table in enumerate(tables):
        found = _single(f"faults[{i}]", table, allow_list=True)
        severity = _severity_key(found[0]["type"], table) if isinstance(table, dict) else None
        listed = len(found) > 1 and severity is not None
        for k, variant in enumerate(found):
            if transmission is not None:
                # a listed severity is named with its index: faults[1].depth_mm[2]
                _validate(variant, transmission, f"faults[{i}]", {severity: f"{severity}[{k}]"} if listed else {})
            identity = _identity(variant)
            if identity in seen:
                first = seen[identity]
                raise InputError(
                    f"faults[{i}]",
                    f"repeats the {variant['type']} fault of faults[{first}] ({_describe_variant(variant)}); "
                    f"allowed: each fault once (list its severities in one table)",
                )
            seen[identity] = i
        variants.extend(found)
    return variants


def _identity(variant: dict):
    """A variant as a hashable value in SI units, without its severity class: equal for the same fault."""
    kind = variant["type"]
    if kind == "compound":
        return kind, tuple(sorted((_identity(part) for part in variant["parts"]), key=repr))
    items = []
    for key, value in variant.items():
        if key in ("type", "_class"):
            continue
        if isinstance(value, float) and not isinstance(value, bool):
            value = value * _unit_scale(key)
        if key in _HISTORIES:
            value = tuple(tuple(sorted(entry.items())) for entry in value)
        items.append((key, value))
    return kind, tuple(sorted(items))


def _describe_variant(variant: dict) -> str:
    if variant["type"] == "compound":
        return " + ".join(part["type"] for part in variant["parts"])
    return ", ".join(f"{k} = {v!r}" for k, v in variant.items() if k not in ("type", "_class"))


def _si(variant: dict, key: str):
    scale = _unit_scale(key)
    return variant[key] * scale if scale != 1.0 else variant[key]


def _objects(variant: dict, transmission, seed: int):
    kind = variant["type"]
    v = {
        k: (_si(variant, k) if not isinstance(variant[k], str) and variant[k] is not None else variant[k])
        for k in variant
        if k not in ("type", "_class", "parts")
    }
    if kind == "root_crack":
        return [RootCrack(v["gear"], v["tooth"], v["depth_mm"], v["angle_deg"])]
    if kind == "spall":
        from ..geometry.pair import pair_geometry

        one_stage, index = _pair_of_gear(transmission, v["gear"], v.get("mesh"))
        pair = pair_geometry(one_stage)
        tooth = pair.tooth1 if index == 1 else pair.tooth2
        sap = pair.sap_radius_1_m if index == 1 else pair.sap_radius_2_m
        radius = sap + v["position"] * (tooth.involute_end_radius_m - sap)
        return [
            ToothSpall(v["gear"], v["tooth"], radius, v["width_mm"], v["depth_um"], v["face_fraction"], v.get("mesh"))
        ]
    if kind == "chipped_tip":
        return [ChippedTip(v["gear"], v["tooth"], v["height_mm"])]
    if kind == "flank_wear":
        return [flank_wear_fault(variant, transmission)]
    if kind == "missing_tooth":
        return [MissingTooth(v["gear"], v["tooth"])]
    if kind == "eccentricity":
        return [Eccentricity(v["gear"], v["eccentricity_um"], v["phase_deg"])]
    if kind == "profile_errors":
        return [ProfileErrors(v["gear"], v["quality_grade"], seed)]
    if kind in ("outer_race", "inner_race"):
        race = kind.split("_")[0]
        profile = v.get("profile") or "half_sine"
        return [RaceDefect(v["bearing"], race, v["width_mm"], v["depth_um"], v["angle_deg"], profile)]
    if kind == "ball":
        return [BallDefect(v["bearing"], v["width_mm"], v["depth_um"], v["ball"])]
    if kind == "waviness":
        return [Waviness(v["bearing"], v["race"], v["order"], v["amplitude_um"], v["phase_deg"])]
    if kind == "clearance":
        return [ExtraClearance(v["bearing"], v["extra_um"])]
    if kind == "unbalance":
        return [Unbalance(v.get("gear"), v.get("node"), v.get("mass_kg_m"), v.get("grade"), v["phase_deg"])]
    if kind == "misalignment":
        return [
            Misalignment(
                v["coupling"],
                v["parallel_mm"],
                v["angular_deg"],
                v["direction_deg"],
                v["lateral_stiffness_n_per_m"],
                v["stiffness_ripple"],
            )
        ]
    if kind == "compound":
        return [obj for part in variant["parts"] for obj in _objects(part, transmission, seed)]
    return []


def _pair_of_gear(machine, gear, mesh_name: str | None = None) -> tuple:
    """(the one-stage pair, 1 or 2) a gear is read in: on a drivetrain the mesh ``mesh_name`` if it holds
    the gear, else the first mesh (in its order) with that gear, gear 1 as its driver; on a transmission
    the transmission and the gear number."""
    if not hasattr(machine, "meshes"):
        return machine, gear
    names = [g.name for g in machine.gears]
    if gear not in names:
        raise InputError(
            "gear", f"{gear!r} is not a gear of the train{did_you_mean(str(gear), names)}; allowed: {', '.join(names)}"
        )
    holding = [m for m in machine.meshes if gear in (m.driver, m.driven)]
    mesh = next((m for m in holding if m.name == mesh_name), holding[0])
    return machine.mesh_pair(mesh.name), 1 if gear == mesh.driver else 2


def _wear_history(path: str, value) -> list[dict]:
    """A flank wear's ``wear_history``: a list of ``{torque_nm, passes}`` (torque > 0, passes >= 0)."""
    if not isinstance(value, list) or not value:
        raise InputError(path, f"{describe(value)}, expected a list of {{torque_nm, passes}} tables")
    out = []
    for i, entry in enumerate(value):
        where = f"{path}[{i}]"
        if not isinstance(entry, dict):
            raise InputError(where, f"{describe(entry)}, expected a table {{torque_nm, passes}}")
        check_keys(entry, ("torque_nm", "passes"), where)
        for key in ("torque_nm", "passes"):
            if key not in entry:
                raise InputError(f"{where}.{key}", "is missing; an entry needs torque_nm and passes")
        out.append(
            {
                "torque_nm": check_real(f"{where}.torque_nm", entry["torque_nm"], gt=0.0),
                "passes": check_real(f"{where}.passes", entry["passes"], ge=0.0),
            }
        )
    return out


def wear_context(machine, gear, mesh_name: str | None = None) -> tuple:
    """(pair, 1 or 2, torque on the pair's gear 1 per unit load torque, revolutions of the gear per input
    revolution) of a gear's working flank in the mesh ``mesh_name`` (default: the gear's first mesh;
    :func:`_pair_of_gear`); on a one-stage transmission the load torque is gear 2's (T_1 = T z1 / z2)."""
    pair, which = _pair_of_gear(machine, gear, mesh_name)
    z1, z2 = pair.gear1.teeth, pair.gear2.teeth
    if not hasattr(machine, "meshes"):
        return pair, which, z1 / z2, (1.0 if which == 1 else z1 / z2)
    from ..dynamics.trains import mesh_torque_factors

    holding = [m for m in machine.meshes if gear in (m.driver, m.driven)]
    mesh = next((m for m in holding if m.name == mesh_name), holding[0])  # as _pair_of_gear chooses
    speed = abs(machine.speed_factors()[machine.gear(gear).shaft])
    return pair, which, mesh_torque_factors(machine)[mesh.name], speed


def flank_wear_fault(variant: dict, machine) -> FlankWear:
    """The :class:`~cmsim.faults.gear.FlankWear` of a ``flank_wear`` variant: Archard's profile of its load
    history scaled to its largest depth.

    The profile is sum_j N_j h(T_j) over the history's entries (``wear_history``: N_j passes of the flank
    at load torque T_j; ``wear_torque_nm`` T: one entry; neither: :data:`WEAR_TORQUE_NM`), h the depth per
    pass of the unworn flank at that load (:func:`cmsim.contact.wear.flank_pass_depths`, the load's torque
    on the pair from :func:`wear_context`), times ``depth_um`` / its largest value: the wear of that
    history at fixed geometry for any Archard coefficient (Archard's law is linear in k and in the passes).
    ``depth_um`` 0 is the unworn flank.

    Raises
    ------
    InputError
        At ``depth_um`` outside 0 to 1000 um, ``wear_history`` given with ``wear_torque_nm`` or wearing
        nothing (all passes 0) under a depth above 0.
    """
    from ..contact.wear import flank_pass_depths

    depth = check_real("depth_um", variant["depth_um"], ge=0.0, lt=1000.0)
    history = variant.get("wear_history")
    if history is not None and variant.get("wear_torque_nm") is not None:
        raise InputError("wear_history", "is given with 'wear_torque_nm'; allowed: one of them")
    if history is None:
        torque = check_real("wear_torque_nm", variant.get("wear_torque_nm", WEAR_TORQUE_NM), gt=0.0)
        history = [{"torque_nm": torque, "passes": 1.0}]
    pair, which, torque_factor, _ = wear_context(machine, variant["gear"], variant.get("mesh"))
    radius, total = None, 0.0
    for entry in history:
        radius, per_pass = flank_pass_depths(pair, which, entry["torque_nm"] * torque_factor)
        total = total + entry["passes"] * np.asarray(per_pass)
    total = np.zeros(len(radius)) + total
    largest = float(total.max())
    if depth > 0.0 and not largest > 0.0:
        raise InputError("wear_history", "wears nothing (every entry's passes 0); allowed: passes > 0 somewhere")
    shape = total / largest if largest > 0.0 else total
    return FlankWear(variant["gear"], radius, tuple(um_to_m(depth) * shape), variant.get("mesh"))


def build_faults(variant: dict, transmission, seed: int = 0) -> tuple[tuple, tuple]:
    """(gear faults, bearing faults) of a variant; ``seed`` draws random profile errors
    (its shaft faults: :func:`build_shaft_faults`)."""
    objects = [o for o in _objects(variant, transmission, seed) if not isinstance(o, SHAFT_FAULTS)]
    gear = tuple(o for o in objects if hasattr(o, "gear"))
    bearing = tuple(o for o in objects if hasattr(o, "bearing"))
    return gear, bearing


def build_shaft_faults(variant: dict, transmission) -> tuple:
    """The shaft faults of a variant (:mod:`cmsim.faults.shaft`: unbalance, misalignment)."""
    return tuple(o for o in _objects(variant, transmission, 0) if isinstance(o, SHAFT_FAULTS))


def severity_si(variant: dict) -> float:
    """``fault_severity`` of a single-fault variant: its severity key's value in SI units (module doc)."""
    key = _severity_key(variant["type"], variant)
    if key is None:
        return 0.0 if variant["type"] == "healthy" else 1.0
    if key == "grade":  # an ISO 1940 grade G [mm/s]: e omega in m/s
        return float(variant[key]) * 1e-3
    if key == "angular_deg":  # a misalignment angle: in rad
        return deg_to_rad(float(variant[key]))
    return float(variant[key]) * _unit_scale(key)


def fault_labels(variant: dict, transmission) -> dict:
    """fault_type, fault_location, fault_severity (SI), severity_class, is_compound of a variant.

    ``fault_severity`` is :func:`severity_si` (of the first part for a compound fault).
    """
    kind = variant["type"]
    if kind == "healthy":
        return {
            "fault_type": "healthy",
            "fault_location": "none",
            "fault_severity": 0.0,
            "severity_class": "none",
            "is_compound": False,
        }
    objects = _objects(variant, transmission, 0)
    labels = [o.label() for o in objects]
    if kind == "compound":
        return {
            "fault_type": "+".join(label[0] for label in labels),
            "fault_location": "+".join(label[1] for label in labels),
            "fault_severity": severity_si(variant["parts"][0]),
            "severity_class": "compound",
            "is_compound": True,
        }
    fault_type, location, _, _ = labels[0]
    return {
        "fault_type": fault_type,
        "fault_location": location,
        "fault_severity": severity_si(variant),
        "severity_class": variant.get("_class", "single"),
        "is_compound": False,
    }


def _validate(variant: dict, transmission, path: str, key_paths: dict | None = None) -> None:
    """Build a variant's faults (each part of a compound one on its own) and check them against the
    transmission; an error names the user's key (as ``key_paths`` says, if there), in the user's unit."""
    from ..dynamics.shaft_pack import shaft_fault_site
    from ..faults.bearing import validate_bearing_faults
    from ..faults.gear import validate_gear_faults

    compound = variant["type"] == "compound"
    parts = variant["parts"] if compound else [variant]
    for j, part in enumerate(parts):
        where = f"{path}.parts[{j}]" if compound else path
        try:
            gear, bearing = build_faults(part, transmission)
            for fault in build_shaft_faults(part, transmission):
                shaft_fault_site(fault, transmission)
            if hasattr(transmission, "meshes"):
                from ..dynamics.trains import validate_train_faults

                validate_train_faults(transmission, gear, bearing)
            else:
                validate_gear_faults(gear, transmission)
                validate_bearing_faults(bearing, transmission)
        except InputError as exc:
            raise _in_user_terms(exc, part, where, key_paths or {}) from None


def _in_user_terms(exc: InputError, part: dict, where: str, key_paths: dict) -> InputError:
    """``exc`` of a fault class (SI field and numbers) at the user's key of ``part``, in its unit."""
    field = re.sub(r"^(bearing_faults|gear_faults|faults)\[\d+\]\.?", "", exc.field)
    kind = part["type"]
    keys = [key for key in part if key not in ("type", "_class") and _si_field(kind, key) == field]
    if not keys:
        return InputError(f"{where}.{field}" if field else where, exc.reason)
    key = keys[0]
    path = f"{where}.{key_paths.get(key, key)}"
    if key in _BOUNDS:  # a derived field (the spall's radius from its position): no unit to convert
        return InputError(path, exc.reason)
    return rescale_range_error(exc, path, part[key], _unit_scale(key))
