"""Report folders (``cmsim paper -o``, ``cmsim thresholds -o``): never overwrite a file cmsim did not write.

A report is written into a folder that may hold the user's own files. cmsim
lists the names it wrote there in :data:`LISTING`; before writing, every
existing entry whose name cmsim would write must be on that list (a plain
file, not a link), or the report is refused in one line naming it.

:func:`write_report_folder` writes a whole report, all or nothing: everything
goes into a hidden staging folder first (beside the target when it does not
exist yet, inside it when it does) and is moved into place only when every
file is complete, so a failure leaves no partial report behind.
"""

from __future__ import annotations

import fnmatch
import json
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path

from ..errors import InputError
from .atomic import DIRECTORY_MODE, FILE_MODE, atomic_write_bytes

__all__ = ["LISTING", "check_report_folder", "check_report_targets", "record_report_files", "write_report_folder"]

#: the names of the files cmsim wrote in a report folder (JSON list)
LISTING = ".cmsim-report"


def _listed(folder: Path) -> set[str]:
    path = folder / LISTING
    if path.is_symlink():
        return set()
    try:
        names = json.loads(path.read_text())
    except (OSError, ValueError):
        return set()
    return {n for n in names if isinstance(n, str)} if isinstance(names, list) else set()


def check_report_targets(folder, patterns: Iterable[str], field: str = "-o") -> None:
    """Refuse (:class:`InputError`) if ``folder`` holds an entry matching one of ``patterns`` (file names or
    ``fnmatch`` patterns of what the report writes) that cmsim did not write there."""
    folder = Path(folder)
    if not folder.is_dir():
        return
    patterns = list(patterns)
    listed = _listed(folder)
    for entry in sorted(os.listdir(folder)):
        if not any(fnmatch.fnmatchcase(entry, p) for p in patterns):
            continue
        path = folder / entry
        if entry not in listed or path.is_symlink() or not path.is_file():
            raise InputError(
                field,
                f"'{path}' exists and was not written by cmsim; allowed: a new folder, or one that holds no file "
                "of the report's names (cmsim never overwrites a file it did not write)",
            )


def record_report_files(folder, paths: Iterable) -> None:
    """Add the names of ``paths`` (files cmsim just wrote in ``folder``) to the folder's listing."""
    folder = Path(folder)
    names = _listed(folder) | {Path(p).name for p in paths}
    atomic_write_bytes(folder / LISTING, json.dumps(sorted(names)).encode())


def check_report_folder(folder, names: Iterable[str], field: str = "-o", *, staging_prefix: str) -> Path:
    """The report folder as a Path, after checking that it is (or can be made) a writable folder.

    Raises :class:`InputError` for a path that is a file, a missing parent
    folder, a folder that cannot be written, or a file of ``names`` there that
    cmsim did not write (:func:`check_report_targets`).
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InputError(field, f"'{folder}' exists and is not a folder")
    place = folder if folder.is_dir() else folder.parent
    if str(place) == "":
        place = Path(".")
    if place.exists() and not place.is_dir():
        raise InputError(field, f"'{place}' is not a folder")
    if not place.is_dir():
        raise InputError(field, f"folder '{place}' does not exist")
    try:
        probe = tempfile.mkdtemp(prefix=staging_prefix, dir=place)
    except OSError as exc:
        raise InputError(field, f"cannot write to '{place}': {exc.strerror or exc}") from None
    os.rmdir(probe)
    check_report_targets(folder, names, field)
    return folder


def write_report_folder(
    folder,
    names: Iterable[str],
    fill: Callable[[Path], Mapping[str, str]],
    field: str = "-o",
    *,
    staging_prefix: str,
) -> list[Path]:
    """Write the report files ``names`` into ``folder``, all or nothing; returns their paths.

    ``fill(staging)`` draws the files it makes itself into the staging folder and returns the texts of
    the others (name -> text), which are written here; together they must be ``names``.
    """
    names = list(names)
    folder = check_report_folder(folder, names, field, staging_prefix=staging_prefix)
    exists = folder.is_dir()
    place = folder if exists else (folder.parent if str(folder.parent) else Path("."))
    for old in place.glob(f"{staging_prefix}*"):  # left by a killed run (an hour old: not a run in progress)
        if time.time() - old.stat().st_mtime > 3600.0:
            shutil.rmtree(old, ignore_errors=True)
    try:
        staging = Path(tempfile.mkdtemp(prefix=staging_prefix, dir=place))
    except OSError as exc:
        raise InputError(field, f"cannot write to '{place}': {exc.strerror or exc}") from None
    try:
        for name, text in fill(staging).items():
            (staging / name).write_text(text)
        for name in names:  # temporary files are private; the report is not
            os.chmod(staging / name, FILE_MODE)
        if exists:
            for name in names:
                os.replace(staging / name, folder / name)
            staging.rmdir()
        else:
            record_report_files(staging, names)
            os.chmod(staging, DIRECTORY_MODE)
            os.rename(staging, folder)
    except OSError as exc:
        raise InputError(field, f"cannot write to '{folder}': {exc.strerror or exc}") from None
    finally:
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)
    if exists:
        record_report_files(folder, names)
    return [folder / name for name in names]
