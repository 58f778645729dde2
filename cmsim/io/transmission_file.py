"""Reading a transmission or a drivetrain from a TOML file (the syntax: :mod:`cmsim.transmission_config`).

A file is in one of two forms: the one-stage form (``preset = "paper"`` plus
override tables), or the train form (``[[shafts]]``, ``[[gears]]``,
``[[meshes]]``, ``[[bearings]]``, ``[drive]``, ``[load]``).
:func:`load_transmission` returns the one-stage
:class:`~cmsim.transmission.Transmission` of either (refusing a train that is
not one stage, in one line), :func:`load_drivetrain` the
:class:`~cmsim.drivetrain.Drivetrain` of either. The presets shipped with
cmsim in the train form (``cmsim/presets/<name>.toml``) are found by
:func:`preset_file`.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from importlib import resources
from typing import Any

from ..drivetrain import Drivetrain
from ..errors import InputError, did_you_mean
from ..transmission import Transmission
from ..transmission_config import drivetrain_from_mapping, transmission_from_mapping
from ..validation import describe
from .toml_files import read_toml

__all__ = ["PRESET_FILES", "load_drivetrain", "load_transmission", "preset_file"]

#: The train-form presets shipped as package data (``cmsim/presets/<name>.toml``).
PRESET_FILES: tuple[str, ...] = ("paper",)


def _table(file: Any) -> Mapping:
    data, _ = read_toml(file)
    if "transmission" in data:
        table = data["transmission"]
        if not isinstance(table, Mapping):
            raise InputError("transmission", f"{describe(table)}, expected a table")
        return table
    return data


def load_transmission(file: Any) -> Transmission:
    """A :class:`~cmsim.transmission.Transmission` from a TOML file.

    Parameters
    ----------
    file : str, os.PathLike or file object
        The TOML file. Its top level is either the transmission table itself
        or holds it as ``[transmission]`` (other top-level tables are then
        ignored). See :func:`~cmsim.transmission_config.transmission_from_mapping`
        for the syntax; a file in the train form must describe a one-stage
        train (:func:`~cmsim.drivetrain.one_stage_transmission`).

    Raises
    ------
    InputError
        Naming the file (as given) for a missing file, a directory, an
        unreadable file or invalid TOML (with line and column); naming the
        dotted path (``transmission.gear1.teeth``) for bad content, and
        ``transmission`` for a train of more than one stage.
    """
    return transmission_from_mapping(_table(file), "transmission")


def load_drivetrain(file: Any) -> Drivetrain:
    """A :class:`~cmsim.drivetrain.Drivetrain` from a TOML file of either form.

    Parameters
    ----------
    file : str, os.PathLike, file object or importlib.resources.abc.Traversable
        The TOML file (top level or ``[transmission]``, as
        :func:`load_transmission`). A file in the one-stage form gives
        :func:`~cmsim.drivetrain.drivetrain_from_transmission` of its
        transmission.

    Returns
    -------
    cmsim.drivetrain.Drivetrain

    Raises
    ------
    InputError
        As :func:`load_transmission`, with the key paths of the train form
        (``transmission.meshes[1].driven``).
    """
    if not isinstance(file, (str, bytes, os.PathLike)) and hasattr(file, "open") and not hasattr(file, "read"):
        with file.open("rb") as stream:  # a Traversable of package data that is not a path (a zip)
            return drivetrain_from_mapping(_table(stream), "transmission")
    return drivetrain_from_mapping(_table(file), "transmission")


def preset_file(name: str):
    """The shipped train-form TOML of preset ``name`` (an :class:`importlib.resources.abc.Traversable`).

    Parameters
    ----------
    name : str
        One of :data:`PRESET_FILES`.

    Raises
    ------
    InputError
        At ``preset`` for an unknown name.
    """
    if name not in PRESET_FILES:
        hint = did_you_mean(str(name), PRESET_FILES)
        raise InputError("preset", f"unknown preset {name!r}{hint}; allowed: {', '.join(PRESET_FILES)}")
    return resources.files("cmsim").joinpath("presets", f"{name}.toml")
