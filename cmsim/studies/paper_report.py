"""The paper report folder: six PNG figures, report.md and report.json, all or nothing.

The folder is written by :func:`cmsim.io.report_folder.write_report_folder` (staged, moved into
place only when every file is complete); a file of the report's names that cmsim did not write is
never replaced: the report is refused naming it.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..io.report_folder import check_report_folder as _check_folder
from ..io.report_folder import write_report_folder

__all__ = ["REPORT_FILES", "check_report_folder", "write_paper_report"]

REPORT_FILES = ("report.md", "report.json")
_STAGING = ".cmsim-paper-"


def check_report_folder(folder, field: str = "-o") -> Path:
    """The report folder as a Path, after checking that it is (or can be made) a writable folder.

    Raises :class:`~cmsim.errors.InputError` for a path that is a file, a missing parent
    folder or a folder that cannot be written.
    """
    return _check_folder(folder, _report_names(), field, staging_prefix=_STAGING)


def _report_names() -> list[str]:
    from .paper_figures import FIGURES

    return [*FIGURES.values(), *REPORT_FILES]


def write_paper_report(study, folder, field: str = "-o") -> list[Path]:
    """Write the figures, report.md and report.json of ``study`` into ``folder``; returns the paths."""
    from .paper import study_numbers
    from .paper_figures import FIGURES, plot_paper_figures
    from .paper_markdown import report_markdown

    def fill(staging: Path) -> dict[str, str]:
        numbers = study_numbers(study)
        plot_paper_figures(study, staging)
        return {"report.json": json.dumps(numbers, indent=2) + "\n", "report.md": report_markdown(numbers, FIGURES)}

    return write_report_folder(folder, _report_names(), fill, field, staging_prefix=_STAGING)
