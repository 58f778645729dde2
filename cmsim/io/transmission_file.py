"""Reading a transmission from a TOML file (the syntax: :mod:`cmsim.transmission_config`)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..errors import InputError
from ..transmission import Transmission
from ..transmission_config import transmission_from_mapping
from ..validation import describe
from .toml_files import read_toml

__all__ = ["load_transmission"]


def load_transmission(file: Any) -> Transmission:
    """A :class:`~cmsim.transmission.Transmission` from a TOML file.

    Parameters
    ----------
    file : str, os.PathLike or file object
        The TOML file. Its top level is either the transmission table itself
        or holds it as ``[transmission]`` (other top-level tables are then
        ignored). See :func:`~cmsim.transmission_config.transmission_from_mapping`
        for the syntax.

    Raises
    ------
    InputError
        Naming the file (as given) for a missing file, a directory, an
        unreadable file or invalid TOML (with line and column); naming the
        dotted path (``transmission.gear1.teeth``) for bad content.
    """
    data, _ = read_toml(file)
    if "transmission" in data:
        table = data["transmission"]
        if not isinstance(table, Mapping):
            raise InputError("transmission", f"{describe(table)}, expected a table")
    else:
        table = data
    return transmission_from_mapping(table, "transmission")
