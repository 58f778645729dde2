"""MATLAB-safe names for the columns and channels an export writes.

MATLAB accepts a variable or struct field name only if it starts with a
letter, holds letters, digits and underscores only, and is at most
:data:`MATLAB_NAME_MAX` (63, ``namelengthmax``) characters long. The rule
(:func:`matlab_names`), applied to the names of one table or one file:

1. a name MATLAB accepts is kept as it is (``torque_nm``, ``accel_1b1_m_s2__RMS``);
2. any other name gets ``x`` in front and an underscore for each character
   MATLAB refuses (``1b1_bpfo_hz`` -> ``x1b1_bpfo_hz``, ``a-b`` -> ``xa_b``),
   as ``matlab.lang.makeValidName`` does with its default prefix;
3. a name from step 2 that is longer than 63 characters or equal to another
   name of the same set is cut to 56 characters and ended with ``_`` and the
   first 6 hex digits of the SHA-256 of the original name.

The mapping is injective on every set of names an export writes: a collision
left after step 3 raises :class:`~cmsim.errors.InputError` instead of writing
two columns under one name. Every dataset written under a new name keeps its
original name in the attribute ``original_name``.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Iterable

from ..errors import InputError

__all__ = ["MATLAB_NAME_MAX", "is_matlab_name", "matlab_name", "matlab_names"]

#: longest name MATLAB accepts (``namelengthmax``)
MATLAB_NAME_MAX = 63
_VALID = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
_REFUSED = re.compile(r"[^A-Za-z0-9_]")
_HASHED = 6


def is_matlab_name(name: str) -> bool:
    """True if MATLAB accepts ``name`` as a variable or struct field name."""
    return len(name) <= MATLAB_NAME_MAX and _VALID.fullmatch(name) is not None


def _hashed(base: str, original: str) -> str:
    digest = hashlib.sha256(original.encode("utf-8", "surrogatepass")).hexdigest()[:_HASHED]
    return f"{base[: MATLAB_NAME_MAX - _HASHED - 1]}_{digest}"


def matlab_name(name: str) -> str:
    """Steps 1 and 2 of the rule, with step 3's cut for a name longer than 63 characters."""
    if is_matlab_name(name):
        return name
    candidate = "x" + _REFUSED.sub("_", name)
    return candidate if len(candidate) <= MATLAB_NAME_MAX else _hashed(candidate, name)


def matlab_names(names: Iterable[str], field: str = "names") -> dict[str, str]:
    """``{original: MATLAB name}`` for one set of names, injective (see the module's rule)."""
    names = list(dict.fromkeys(str(n) for n in names))
    kept = {n for n in names if is_matlab_name(n)}
    first = {n: matlab_name(n) for n in names}
    counts: dict[str, int] = {}
    for m in first.values():
        counts[m] = counts.get(m, 0) + 1
    out = {}
    for n in names:
        m = first[n]
        if n not in kept and (counts[m] > 1 or m in kept) and len(m) < MATLAB_NAME_MAX:
            m = _hashed("x" + _REFUSED.sub("_", n), n)
        out[n] = m
    seen: dict[str, str] = {}
    for n, m in out.items():
        if m in seen:
            raise InputError(field, f"'{seen[m]}' and '{n}' both become MATLAB name '{m}'; allowed: distinct names")
        seen[m] = n
    return out
