"""Writing the paper report folder: six PNG figures, report.md and report.json, all or nothing.

Everything is written into a hidden staging folder first (beside the target
when it does not exist yet, inside it when it does) and moved into place only
when every file is complete, so a failure leaves no partial report behind. A
file of the report's names that cmsim did not write is never replaced: the
report is refused naming it (:mod:`cmsim.io.report_folder`).
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from pathlib import Path

from ..errors import InputError
from ..io.atomic import DIRECTORY_MODE, FILE_MODE
from ..io.report_folder import check_report_targets, record_report_files

__all__ = ["REPORT_FILES", "check_report_folder", "write_paper_report"]

REPORT_FILES = ("report.md", "report.json")
_STAGING = ".cmsim-paper-"


def check_report_folder(folder, field: str = "-o") -> Path:
    """The report folder as a Path, after checking that it is (or can be made) a writable folder.

    Raises :class:`InputError` for a path that is a file, a missing parent
    folder or a folder that cannot be written.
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
        probe = tempfile.mkdtemp(prefix=_STAGING, dir=place)
    except OSError as exc:
        raise InputError(field, f"cannot write to '{place}': {exc.strerror or exc}") from None
    os.rmdir(probe)
    check_report_targets(folder, _report_names(), field)
    return folder


def _report_names() -> list[str]:
    from .paper_figures import FIGURES

    return [*FIGURES.values(), *REPORT_FILES]


def write_paper_report(study, folder, field: str = "-o") -> list[Path]:
    """Write the figures, report.md and report.json of ``study`` into ``folder``; returns the paths."""
    from .paper import study_numbers
    from .paper_figures import FIGURES, plot_paper_figures
    from .paper_markdown import report_markdown

    folder = check_report_folder(folder, field)
    exists = folder.is_dir()
    place = folder if exists else (folder.parent if str(folder.parent) else Path("."))
    for old in place.glob(f"{_STAGING}*"):  # left by a killed run (an hour old: not a run in progress)
        if time.time() - old.stat().st_mtime > 3600.0:
            shutil.rmtree(old, ignore_errors=True)
    try:
        staging = Path(tempfile.mkdtemp(prefix=_STAGING, dir=place))
    except OSError as exc:
        raise InputError(field, f"cannot write to '{place}': {exc.strerror or exc}") from None
    try:
        numbers = study_numbers(study)
        plot_paper_figures(study, staging)
        (staging / "report.json").write_text(json.dumps(numbers, indent=2) + "\n")
        (staging / "report.md").write_text(report_markdown(numbers, FIGURES))
        names = _report_names()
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
