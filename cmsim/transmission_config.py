"""A transmission as a mapping: a preset plus overrides, the syntax of transmission TOML files.

:func:`transmission_from_mapping` builds a :class:`~cmsim.transmission.Transmission`
from a preset of :data:`~cmsim.transmission.PRESETS` and tables of overrides;
:func:`transmission_to_mapping` is its inverse;
:func:`cmsim.io.transmission_file.load_transmission` reads the mapping from a
TOML file::

    preset = "paper"
    friction_coefficient = 0.03

    [gears]             # applied to both gears
    face_width_m = 8e-3

    [gear1]             # applied after [gears]
    profile_shift_coef = 0.2

    [bearings.all]      # applied to all four bearings, then [bearings.1b1] ...
    damping_n_s_per_m = 300.0

Errors name the full dotted path of the offending key
(``transmission.gear1.teeth``); an override from a shared table (``[gears]``,
``[bearings.all]``) that fails for one part also names that part.

Gear mass and inertia follow the geometry: when a gear's tables
(``[gears]``, ``[gearN]``) override any of its geometry keys
(:data:`GEAR_GEOMETRY_KEYS`: teeth, module, face width, bore, pressure angle,
rack coefficients, tip rounding, profile shift, density) but not
``mass_kg`` or ``inertia_kg_m2``, the missing ones are derived from the
generated tooth outline, bore removed, face width and density
(:func:`cmsim.geometry.mass.gear_mass_properties`). A gear whose geometry is
the preset's keeps the preset's mass and inertia (the paper's 0.7999 kg and
4.0e-4 kg m^2, which include more than the toothed disc).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from cmsim.errors import InputError, did_you_mean
from cmsim.geometry.mass import gear_mass_properties
from cmsim.transmission import (
    BEARING_KEYS,
    PRESETS,
    SHAFT_KEYS,
    BallBearing,
    Coupling,
    ShaftSegment,
    SpurGear,
    Transmission,
)
from cmsim.validation import check_keys, check_table, describe, join_path

__all__ = ["GEAR_GEOMETRY_KEYS", "transmission_from_mapping", "transmission_to_mapping"]

#: The gear keys that change its body: overriding one derives the mass and inertia not given.
GEAR_GEOMETRY_KEYS = (
    "teeth",
    "module_m",
    "face_width_m",
    "bore_radius_m",
    "pressure_angle_deg",
    "rack_addendum_coef",
    "rack_dedendum_coef",
    "rack_tip_radius_coef",
    "tip_rounding_coef",
    "profile_shift_coef",
    "density_kg_m3",
)
#: Stand-ins while the derived values are computed: within range for any geometry.
_PLACEHOLDERS = {"mass_kg": 1e6, "inertia_kg_m2": 1e-30}

_GEAR_KEYS = tuple(f.name for f in dataclasses.fields(SpurGear))
_BEARING_FIELDS = tuple(f.name for f in dataclasses.fields(BallBearing))
_SHAFT_FIELDS = tuple(f.name for f in dataclasses.fields(ShaftSegment))
_COUPLING_FIELDS = tuple(f.name for f in dataclasses.fields(Coupling))
_SCALAR_KEYS = (
    "output_inertia_kg_m2",
    "oil_viscosity_pa_s",
    "friction_coefficient",
    "backlash_m",
    "center_distance_m",
)
_TOP_KEYS = (
    "preset",
    "gears",
    "gear1",
    "gear2",
    "bearings",
    "shafts",
    "input_coupling",
    "output_coupling",
    *_SCALAR_KEYS,
)


def _apply(obj: Any, own_path: str, layers: list[tuple[str, Mapping]]) -> Any:
    """``obj`` with the overrides of ``layers`` (later layers win).

    A validation error is reported at the layer that set the offending key
    (naming ``own_path`` if that layer is a shared one), or at ``own_path``
    if no layer did.
    """
    merged: dict[str, Any] = {}
    origin: dict[str, str] = {}
    for layer_path, table in layers:
        for key, value in table.items():
            merged[key] = value
            origin[key] = layer_path
    if not merged:
        return obj
    try:
        return dataclasses.replace(obj, **merged)
    except InputError as err:
        where = origin.get(err.field.split(".", 1)[0], own_path)
        if where != own_path:
            # A shared table ([gears], [bearings.all]): say which part failed.
            err = InputError(err.field, f"{err.reason} (applied to {own_path})")
        raise err.at(where) from None


def _gear(base: SpurGear, own_path: str, layers: list[tuple[str, Mapping]]) -> SpurGear:
    """``base`` with the overrides of ``layers``; mass and inertia derived as the module doc says."""
    keys = {key for _, table in layers for key in table}
    derive = [name for name in _PLACEHOLDERS if name not in keys] if keys & set(GEAR_GEOMETRY_KEYS) else []
    if not derive:
        return _apply(base, own_path, layers)
    gear = _apply(base, own_path, [*layers, (own_path, {name: _PLACEHOLDERS[name] for name in derive})])
    mass, inertia = gear_mass_properties(gear)
    derived = {"mass_kg": mass, "inertia_kg_m2": inertia}
    try:
        return dataclasses.replace(gear, **{name: derived[name] for name in derive})
    except InputError as err:
        raise InputError(err.field, f"{err.reason} (derived from the tooth geometry)").at(own_path) from None


def transmission_from_mapping(data: Mapping, path: str = "transmission") -> Transmission:
    """A :class:`~cmsim.transmission.Transmission` from a preset plus overrides (the TOML syntax).

    Parameters
    ----------
    data : Mapping
        ``preset`` (default ``"paper"``, a key of
        :data:`~cmsim.transmission.PRESETS`); scalar fields of
        :class:`~cmsim.transmission.Transmission`; tables ``gears`` (both gears),
        ``gear1``, ``gear2`` (applied after ``gears``), ``bearings`` with
        sub-tables ``all`` and ``1b1`` ... (applied after ``all``), ``shafts``
        with ``all`` and ``1b1_1R1`` ..., ``input_coupling``,
        ``output_coupling``. ``center_distance_m`` may be None (the default).
        A gear's mass and inertia are derived where the module doc says.
    path : str
        Dotted path of ``data`` used in error messages.

    Returns
    -------
    cmsim.transmission.Transmission

    Raises
    ------
    InputError
        For an unknown key (with a did-you-mean hint), a value of the wrong
        type or out of range; the field is the full dotted path
        (``transmission.gear1.teeth``).
    """
    if not isinstance(data, Mapping):
        raise InputError(path, f"{describe(data)}, expected a table")
    check_keys(data, _TOP_KEYS, path)
    preset = data.get("preset", "paper")
    if not isinstance(preset, str):
        raise InputError(
            join_path(path, "preset"),
            f"{describe(preset)}, expected a string; allowed: {', '.join(PRESETS)}",
        )
    if preset not in PRESETS:
        raise InputError(
            join_path(path, "preset"),
            f"unknown preset {preset!r}{did_you_mean(preset, PRESETS)}; allowed: {', '.join(PRESETS)}",
        )
    base = PRESETS[preset]()

    gears_path = join_path(path, "gears")
    gears = check_table(data, "gears", path, _GEAR_KEYS)
    changes: dict[str, Any] = {}
    for name in ("gear1", "gear2"):
        own = join_path(path, name)
        table = check_table(data, name, path, _GEAR_KEYS)
        changes[name] = _gear(getattr(base, name), own, [(gears_path, gears), (own, table)])

    for group, keys, fields in (
        ("bearings", BEARING_KEYS, _BEARING_FIELDS),
        ("shafts", SHAFT_KEYS, _SHAFT_FIELDS),
    ):
        group_path = join_path(path, group)
        group_table = check_table(data, group, path, ("all", *keys))
        everyone = check_table(group_table, "all", group_path, fields)
        components = {}
        for key in keys:
            own = join_path(group_path, key)
            table = check_table(group_table, key, group_path, fields)
            components[key] = _apply(
                getattr(base, group)[key],
                own,
                [(join_path(group_path, "all"), everyone), (own, table)],
            )
        changes[group] = components

    for name in ("input_coupling", "output_coupling"):
        own = join_path(path, name)
        table = check_table(data, name, path, _COUPLING_FIELDS)
        changes[name] = _apply(getattr(base, name), own, [(own, table)])

    for name in _SCALAR_KEYS:
        if name in data:
            changes[name] = data[name]
    try:
        return dataclasses.replace(base, **changes)
    except InputError as err:
        raise err.at(path) from None


#: Fields left out of :func:`transmission_to_mapping` at their default: added after the mapping's
#: first form, they change nothing of a transmission that does not use them (the density only
#: matters while a mass is derived, and the mapping holds the mass), and leaving them out keeps the
#: mapping, and so the scenario hash and case ids, of such a transmission what it was.
_OMITTED_AT_DEFAULT = {"density_kg_m3": 7850.0}


def _plain(obj: Any) -> dict[str, Any]:
    return {
        f.name: getattr(obj, f.name)
        for f in dataclasses.fields(obj)
        if not (f.name in _OMITTED_AT_DEFAULT and getattr(obj, f.name) == _OMITTED_AT_DEFAULT[f.name])
    }


def transmission_to_mapping(t: Transmission) -> dict[str, Any]:
    """All fields of ``t`` as plain nested dicts (the inverse of :func:`transmission_from_mapping`).

    ``transmission_from_mapping({"preset": "paper", **transmission_to_mapping(t)})``
    equals ``t``. ``center_distance_m`` is included, possibly as None; a gear's
    ``density_kg_m3`` only if it is not the default 7850 (the mapping holds the
    mass and inertia it served for).
    """
    if not isinstance(t, Transmission):
        raise TypeError(f"expected a Transmission, got {type(t).__name__}")
    out: dict[str, Any] = {}
    for f in dataclasses.fields(t):
        value = getattr(t, f.name)
        if dataclasses.is_dataclass(value):
            out[f.name] = _plain(value)
        elif isinstance(value, Mapping):
            out[f.name] = {key: _plain(item) for key, item in value.items()}
        else:
            out[f.name] = value
    return out
