"""Report folders (``cmsim paper -o``, ``cmsim thresholds -o``): never overwrite a file cmsim did not write.

A report is written into a folder that may hold the user's own files. cmsim
lists the names it wrote there in :data:`LISTING`; before writing, every
existing entry whose name cmsim would write must be on that list (a plain
file, not a link), or the report is refused in one line naming it.
"""

from __future__ import annotations

import fnmatch
import json
import os
from collections.abc import Iterable
from pathlib import Path

from ..errors import InputError
from .atomic import atomic_write_bytes

__all__ = ["LISTING", "check_report_targets", "record_report_files"]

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
