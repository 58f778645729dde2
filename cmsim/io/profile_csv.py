"""Reading a user profile table: a CSV of (time_s, value) rows, every failure as one InputError.

A relative path is taken from a given folder (a scenario's own folder, so that
a scenario and its CSV move together) or else from the working directory (the
command line's ``--torque-profile table:FILE.csv``). Messages name the file as
written and the line, and show at most a short cell of its content.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from ..errors import InputError

__all__ = ["MAX_PROFILE_BYTES", "read_profile_csv"]

#: largest profile CSV read [bytes] (a million rows of two numbers fit)
MAX_PROFILE_BYTES = 64 * 2**20


def _cell(text: str, limit: int = 16) -> str:
    """A cell for a message: its repr, cut to ``limit`` characters."""
    shown = repr(text)
    return shown if len(shown) <= limit else shown[: limit - 4] + "...'"


def _shown(name: str, limit: int = 80) -> str:
    return name if len(name) <= limit and name.isprintable() else repr(name[:limit])


def read_profile_csv(file, path: str = "profile", *, folder=None) -> tuple[list[float], list[float]]:
    """Times [s] and values of a two-column CSV; an optional first line of column names is skipped.

    ``folder``: where a relative ``file`` is found (None: the working directory). The checks of the
    numbers themselves (finite, times sorted and not repeated) are the profile's
    (:class:`cmsim.dynamics.profiles.Table`); here a row with a missing or non-numeric cell is
    refused, naming file and line.
    """
    name = str(file)
    shown = _shown(name)
    if not name or "\0" in name:
        raise InputError(path, f"{shown!r} is not a file name; allowed: a CSV of time_s, value rows")
    p = Path(name)
    if folder is not None and not p.is_absolute():
        p = Path(folder) / p
    where = f"'{shown}'" + (
        f" (in {_shown(str(folder))})" if folder is not None and not Path(name).is_absolute() else ""
    )
    try:
        if not p.is_file():
            raise InputError(path, f"{where} is not a file; allowed: a CSV of time_s, value rows")
        if p.stat().st_size > MAX_PROFILE_BYTES:
            raise InputError(path, f"{where} is larger than {MAX_PROFILE_BYTES // 2**20} MiB; allowed: a smaller table")
        data = p.read_bytes()
    except OSError as err:
        raise InputError(path, f"cannot read {where}: {err.strerror or type(err).__name__}") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise InputError(path, f"{where} is not UTF-8 text (byte {err.start})") from None
    times, values = [], []
    try:
        rows = list(csv.reader(text.splitlines()))
    except csv.Error as err:
        raise InputError(path, f"{where}: not a CSV ({err})") from None
    for i, row in enumerate(rows):
        cells = [c.strip() for c in row]
        if not cells or all(not c for c in cells) or cells[0].startswith("#"):
            continue
        if len(cells) < 2 or not cells[0] or not cells[1]:
            raise InputError(path, f"{where} line {i + 1}: a time or a value is missing; allowed: time_s, value")
        try:
            t, v = float(cells[0]), float(cells[1])
        except ValueError:
            if not times and i == 0:
                continue  # a header line
            bad = cells[0] if not _is_number(cells[0]) else cells[1]
            raise InputError(path, f"{where} line {i + 1}: {_cell(bad)} is not a number") from None
        if not (math.isfinite(t) and math.isfinite(v)):
            raise InputError(path, f"{where} line {i + 1}: ({t!r}, {v!r}) is not finite")
        times.append(t)
        values.append(v)
    if len(times) < 2:
        raise InputError(path, f"{where} has {len(times)} data line(s); allowed: at least 2 (time_s, value) rows")
    return times, values


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
