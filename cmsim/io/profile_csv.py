"""Reading a user profile table: a CSV of (time_s, value) rows, every failure as one InputError."""

from __future__ import annotations

import csv
import math
from pathlib import Path

from ..errors import InputError

__all__ = ["read_profile_csv"]


def read_profile_csv(file, path: str = "profile") -> tuple[list[float], list[float]]:
    """Times [s] and values of a two-column CSV; an optional first line of column names is skipped.

    The checks of the numbers themselves (finite, times sorted and not
    repeated) are the profile's (:class:`cmsim.dynamics.profiles.Table`); here
    a row with a missing or non-numeric cell is refused, naming file and row.
    """
    name = str(file)
    p = Path(name)
    if not name or not p.is_file():
        raise InputError(path, f"'{name}' is not a file; allowed: a CSV of time_s, value rows")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(path, f"cannot read '{name}': {err}") from None
    times, values = [], []
    for i, row in enumerate(csv.reader(text.splitlines())):
        cells = [c.strip() for c in row]
        if not cells or all(not c for c in cells) or cells[0].startswith("#"):
            continue
        if len(cells) < 2 or not cells[0] or not cells[1]:
            raise InputError(path, f"'{name}' line {i + 1}: a time or a value is missing; allowed: time_s, value")
        try:
            t, v = float(cells[0]), float(cells[1])
        except ValueError:
            if not times and i == 0:
                continue  # a header line
            raise InputError(path, f"'{name}' line {i + 1}: {cells[:2]} is not two numbers") from None
        if not (math.isfinite(t) and math.isfinite(v)):
            raise InputError(path, f"'{name}' line {i + 1}: ({cells[0]}, {cells[1]}) is not finite")
        times.append(t)
        values.append(v)
    if len(times) < 2:
        raise InputError(path, f"'{name}' has {len(times)} data line(s); allowed: at least 2 (time_s, value) rows")
    return times, values
