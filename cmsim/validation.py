"""Checks of user input that any parser of cmsim can reuse.

Each ``check_*`` function takes the dotted path of the field it checks
(``"gear1.teeth"``, ``"transmission.bearings.all"``, ``"sweep.torque_nm[2]"``)
and either returns the value in its canonical type or raises
:class:`~cmsim.errors.InputError` with a one-line message naming the value, its
kind and what is allowed. :func:`describe` and :func:`describe_bounds` build
the parts of such messages; :class:`FrozenMap` is the read-only mapping that
validated components are stored in (:func:`check_frozen_map`).
:func:`field_default` reads the default of a dataclass field, so that a
parser or an option that offers the same default reads it from there.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Collection, Iterator, Mapping, Sequence
from typing import Any

from cmsim.errors import InputError, did_you_mean

__all__ = [
    "FrozenMap",
    "check_frozen_map",
    "check_int",
    "check_keys",
    "check_real",
    "check_real_fields",
    "check_table",
    "clip_text",
    "describe",
    "describe_bounds",
    "field_default",
    "format_number",
    "join_path",
    "range_error",
    "rescale_range_error",
]


def format_number(x: float) -> str:
    """A number for a message, short: 6 significant digits.

    Parameters
    ----------
    x : float
        A derived number (a limit, a radius), not a value the user typed;
        those are shown with ``repr`` so they read back exactly.

    Returns
    -------
    str
        ``x`` formatted with ``"{:.6g}"``.
    """
    return f"{x:.6g}"


def clip_text(text: Any, limit: int = 40) -> str:
    """A user's text for a message: its repr cut to ``limit`` characters."""
    shown = repr(text)
    return shown if len(shown) <= limit else shown[: limit - 4] + "...'"


def field_default(cls: type, name: str) -> Any:
    """The default of field ``name`` of the dataclass ``cls``: the one place a default is defined.

    Raises ``LookupError`` if ``cls`` has no such field or the field has no default.
    """
    for f in dataclasses.fields(cls):
        if f.name == name:
            if f.default is not dataclasses.MISSING:
                return f.default
            if f.default_factory is not dataclasses.MISSING:
                return f.default_factory()
            raise LookupError(f"{cls.__name__}.{name} has no default")
    raise LookupError(f"{cls.__name__} has no field {name!r}")


def describe(value: Any) -> str:
    """The value and its kind, for type errors: ``"'abc' is a string"``.

    Parameters
    ----------
    value : Any
        The offending value.

    Returns
    -------
    str
        ``"<repr> is a <kind>"``, the kind in TOML words (boolean, string,
        table, array, integer, float) or the Python type name; the repr is
        cut to 40 characters.
    """
    if isinstance(value, bool):
        kind = "boolean"
    elif isinstance(value, str):
        kind = "string"
    elif isinstance(value, Mapping):
        kind = "table"
    elif isinstance(value, (list, tuple)):
        kind = "array"
    elif isinstance(value, numbers.Integral):
        kind = "integer"
    elif isinstance(value, numbers.Real):
        kind = "float"
    else:
        kind = type(value).__name__
    text = repr(value)
    if len(text) > 40:
        text = text[:37] + "..."
    article = "an" if kind[0] in "aeiou" else "a"
    return f"{text} is {article} {kind}"


def describe_bounds(
    *,
    ge: float | None = None,
    gt: float | None = None,
    le: float | None = None,
    lt: float | None = None,
) -> str:
    """The allowed range, for messages: ``">= 0 and < 0.5"``.

    Parameters
    ----------
    ge, gt, le, lt : float or None
        Bounds: greater or equal, greater than, less or equal, less than.
        None for no bound.

    Returns
    -------
    str
        The bounds joined by ``" and "``, or ``"any finite value"`` if there
        are none.
    """
    parts = []
    if ge is not None:
        parts.append(f">= {format_number(ge)}")
    if gt is not None:
        parts.append(f"> {format_number(gt)}")
    if le is not None:
        parts.append(f"<= {format_number(le)}")
    if lt is not None:
        parts.append(f"< {format_number(lt)}")
    return " and ".join(parts) if parts else "any finite value"


def check_real(
    field: str,
    value: Any,
    *,
    ge: float | None = None,
    gt: float | None = None,
    le: float | None = None,
    lt: float | None = None,
) -> float:
    """``value`` as a float, if it is a finite real number within the bounds.

    Parameters
    ----------
    field : str
        Dotted path of the field, for the error.
    value : Any
        The value to check. Integers are accepted, booleans are not.
    ge, gt, le, lt : float or None
        Bounds: greater or equal, greater than, less or equal, less than.
        None for no bound.

    Returns
    -------
    float

    Raises
    ------
    InputError
        At ``field``, if ``value`` is not a real number, is NaN or infinite,
        or is out of the bounds; the message states the allowed range.
    """
    allowed = describe_bounds(ge=ge, gt=gt, le=le, lt=lt)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(field, f"{describe(value)}, expected a finite real number; allowed: {allowed}")
    number = float(value)
    if not math.isfinite(number):
        raise InputError(field, f"{number!r} is not a finite number; allowed: {allowed}")
    if (
        (ge is not None and not number >= ge)
        or (gt is not None and not number > gt)
        or (le is not None and not number <= le)
        or (lt is not None and not number < lt)
    ):
        raise range_error(field, number, ge=ge, gt=gt, le=le, lt=lt)
    return number


def check_real_fields(obj: Any, bounds: Mapping[str, Mapping[str, float]]) -> None:
    """Check the real fields of the frozen dataclass ``obj`` named in ``bounds`` (each with the keywords
    of :func:`check_real`), in that order, and store each as a float."""
    for name, limits in bounds.items():
        object.__setattr__(obj, name, check_real(name, getattr(obj, name), **limits))


def range_error(
    field: str,
    value: float,
    why: str = "is out of range",
    *,
    ge: float | None = None,
    gt: float | None = None,
    le: float | None = None,
    lt: float | None = None,
) -> InputError:
    """The :class:`~cmsim.errors.InputError` of a number out of its range, with the numbers attached.

    Parameters
    ----------
    field : str
        Dotted path of the field.
    value : float
        The offending value, in the unit of the field.
    why : str
        What is wrong, without numbers in any unit (``"is out of range"``,
        ``"goes through the tooth"``), so that a caller can say the same in
        another unit.
    ge, gt, le, lt : float or None
        The allowed range, in the unit of the field.

    Returns
    -------
    InputError
        Message ``"<value> <why>; allowed: <bounds>"``. Its attributes
        ``value``, ``bounds`` (the bounds given, by name) and ``why`` let a
        caller that knows the user's unit re-express it
        (:func:`rescale_range_error`). They are not pickled: an unpickled
        error keeps its field and message only.
    """
    bounds = {name: bound for name, bound in (("ge", ge), ("gt", gt), ("le", le), ("lt", lt)) if bound is not None}
    err = InputError(field, f"{value!r} {why}; allowed: {describe_bounds(**bounds)}")
    err.value = value
    err.bounds = bounds
    err.why = why
    return err


def rescale_range_error(err: InputError, field: str, value: Any, scale: float) -> InputError:
    """``err`` (from :func:`range_error`) at ``field``, in a unit ``scale`` times the SI one.

    Parameters
    ----------
    err : InputError
        An error with ``value``, ``bounds`` and ``why`` attached, in SI units.
    field : str
        The user's path of the field (``"faults[2].depth_mm"``).
    value : Any
        The value as the user gave it (shown with ``repr``).
    scale : float
        Size of the user's unit in SI units (1e-3 for mm).

    Returns
    -------
    InputError
        ``"<value> <why>; allowed: <bounds / scale>"`` at ``field``; or ``err``
        moved to ``field`` unchanged if it carries no range.
    """
    bounds = getattr(err, "bounds", None)
    if bounds is None:
        return InputError(field, err.reason)
    user_bounds = {name: bound / scale for name, bound in bounds.items()}
    out = InputError(field, f"{value!r} {err.why}; allowed: {describe_bounds(**user_bounds)}")
    out.value, out.bounds, out.why = value, user_bounds, err.why
    return out


def check_int(field: str, value: Any, *, ge: int | None = None, le: int | None = None) -> int:
    """``value`` as an int, if it is an integer within the bounds.

    Parameters
    ----------
    field : str
        Dotted path of the field, for the error.
    value : Any
        The value to check. Booleans and floats (even ``28.0``) are rejected.
    ge, le : int or None
        Bounds: greater or equal, less or equal. None for no bound.

    Returns
    -------
    int

    Raises
    ------
    InputError
        At ``field``, if ``value`` is not an integer or is out of the bounds;
        the message states the allowed range.
    """
    allowed = describe_bounds(ge=ge, le=le)
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputError(field, f"{describe(value)}, expected an integer; allowed: {allowed}")
    number = int(value)
    if (ge is not None and number < ge) or (le is not None and number > le):
        raise range_error(field, number, ge=ge, le=le)
    return number


def join_path(path: str, key: Any) -> str:
    """The dotted path of ``key`` inside the table at ``path``.

    Parameters
    ----------
    path : str
        Dotted path of the table; ``""`` for the top level.
    key : Any
        The key, converted with ``str``.

    Returns
    -------
    str
        ``"<path>.<key>"``, or ``"<key>"`` if ``path`` is empty.
    """
    return f"{path}.{key}" if path else str(key)


def check_keys(table: Mapping, allowed: Collection[str], path: str) -> None:
    """Check that every key of ``table`` is one of ``allowed``.

    Parameters
    ----------
    table : Mapping
        The table whose keys are checked.
    allowed : Collection[str]
        The allowed keys, in the order they are listed in the message.
    path : str
        Dotted path of ``table``; ``""`` for the top level.

    Raises
    ------
    InputError
        At the path of the first unknown key (cut to 40 characters), with a
        did-you-mean hint for a misspelt string key and the list of allowed keys.
    """
    for key in table:
        if key not in allowed:
            hint = did_you_mean(key, allowed) if isinstance(key, str) else ""
            shown = repr(key)[1:-1] if isinstance(key, str) else str(key)
            shown = shown if len(shown) <= 40 else shown[:37] + "..."
            raise InputError(join_path(path, shown), f"unknown key{hint}; allowed: {', '.join(allowed)}")


def check_table(parent: Mapping, key: str, path: str, allowed: Collection[str]) -> Mapping:
    """The sub-table ``parent[key]``, with its keys checked; empty if absent.

    Parameters
    ----------
    parent : Mapping
        The enclosing table.
    key : str
        Key of the sub-table in ``parent``.
    path : str
        Dotted path of ``parent``; ``""`` for the top level.
    allowed : Collection[str]
        The keys allowed in the sub-table (see :func:`check_keys`).

    Returns
    -------
    Mapping
        ``parent[key]`` itself, or an empty dict if ``key`` is absent.

    Raises
    ------
    InputError
        At ``<path>.<key>`` if the value is not a table; at the unknown key
        if it has one.
    """
    if key not in parent:
        return {}
    value = parent[key]
    where = join_path(path, key)
    if not isinstance(value, Mapping):
        raise InputError(where, f"{describe(value)}, expected a table")
    check_keys(value, allowed, where)
    return value


class FrozenMap(Mapping):
    """An immutable, hashable, picklable mapping backed by a tuple of items.

    Frozen dataclasses store their mapping fields as a ``FrozenMap`` so that
    they are really immutable and can be hashed. It keeps the order of its
    items and compares equal to any mapping with the same items.

    Parameters
    ----------
    items : Mapping or iterable of (key, value) pairs
        The items; keys and values must be hashable for :func:`hash`.
    """

    __slots__ = ("_items",)

    def __init__(self, items: Mapping | Any = ()):
        object.__setattr__(self, "_items", tuple(dict(items).items()))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __getitem__(self, key: Any) -> Any:
        for k, v in self._items:
            if k == key:
                return v
        raise KeyError(key)

    def __iter__(self) -> Iterator:
        return (k for k, _ in self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Mapping):
            return dict(self._items) == dict(other.items())
        return NotImplemented

    def __hash__(self) -> int:
        return hash(frozenset(self._items))

    def __repr__(self) -> str:
        return f"{type(self).__name__}({dict(self._items)!r})"

    def __reduce__(self) -> tuple:
        return (type(self), (self._items,))


def check_frozen_map(field: str, value: Any, keys: Sequence[str], kind: type) -> FrozenMap:
    """``value`` as a :class:`FrozenMap` with exactly ``keys``, each value a ``kind``.

    Parameters
    ----------
    field : str
        Dotted path of the mapping, for the error.
    value : Any
        The mapping to check.
    keys : Sequence[str]
        The required keys; the result holds them in this order.
    kind : type
        The type every value must be an instance of.

    Returns
    -------
    FrozenMap

    Raises
    ------
    InputError
        At ``field`` if ``value`` is not a mapping or lacks keys; at
        ``<field>.<key>`` for an unknown key (see :func:`check_keys`) or a
        value that is not a ``kind``.
    """
    if not isinstance(value, Mapping):
        raise InputError(
            field,
            f"{describe(value)}, expected a mapping with keys {', '.join(keys)}",
        )
    check_keys(value, keys, field)
    missing = [key for key in keys if key not in value]
    if missing:
        raise InputError(field, f"missing key(s) {', '.join(missing)}; required: {', '.join(keys)}")
    for key in keys:
        if not isinstance(value[key], kind):
            raise InputError(join_path(field, key), f"{describe(value[key])}, expected a {kind.__name__}")
    return FrozenMap((key, value[key]) for key in keys)
