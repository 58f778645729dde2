"""Claiming a dataset directory for a run, and giving it back: cmsim touches only what it wrote.

A run claims its output directory before writing anything else in it: a new
or empty directory gets the marker :data:`~cmsim.io.layout.MARKER` first; a
marked directory (a dataset of cmsim) is resumed or, with ``force``,
emptied of cmsim's own files (:func:`~cmsim.io.layout.owned_entries`) and
nothing else. A directory that holds anything cmsim did not write (any entry
of an unmarked directory; a stray file, folder or symbolic link in a marked
one) is refused, ``force`` or not, naming one such entry. Files are removed
without following a symbolic link on the way, so nothing outside the
directory is ever touched.
"""

from __future__ import annotations

import errno
import json
import os
import stat
from dataclasses import dataclass
from pathlib import Path

from ..errors import EnvironmentFailure, InputError
from . import layout
from .atomic import DIRECTORY_MODE, FILE_MODE, atomic_write_bytes

__all__ = ["Claim", "claim_directory", "release_claim", "remove_owned"]

_MARKER_TEXT = (
    b"cmsim dataset directory: cmsim writes, replaces and removes here only the files its layout names "
    b"(manifest.json, cases.parquet, features.parquet, records/part-NNNNN.parquet, .work/...).\n"
)


@dataclass(frozen=True)
class Claim:
    """A directory claimed by a run.

    ``created`` holds the folders this run made (innermost first), ``was_empty``
    whether the directory held nothing before the run (new, or empty).
    """

    root: Path
    created: tuple[Path, ...]
    was_empty: bool


def _cannot_write(root: Path, exc: OSError) -> EnvironmentFailure:
    return EnvironmentFailure("-o", f"cannot write to '{root}': {exc.strerror or exc}")


def _recorded_scenario_hash(root: Path) -> str | None:
    for name in (layout.SCENARIO, layout.MANIFEST):
        path = root / name
        if path.is_symlink():
            continue
        try:
            value = json.loads(path.read_text()).get("scenario_hash")
        except (OSError, ValueError, AttributeError):
            continue
        if isinstance(value, str):
            return value
    return None


def _one_of(entries: list[str]) -> str:
    more = f" and {len(entries) - 1} other entries" if len(entries) > 1 else ""
    return f"'{entries[0]}'{more}"


def _unlink_inside(root: Path, rel: str) -> bool:
    """Remove the plain file ``root/rel``, opening each folder on the way without following a link.

    Returns False (and removes nothing) when a folder on the way is a link or the entry is not a plain file.
    """
    *folders, name = rel.split("/")
    fd = os.open(root, os.O_RDONLY | os.O_DIRECTORY)
    try:
        for folder in folders:
            try:
                inner = os.open(folder, os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW, dir_fd=fd)
            except FileNotFoundError:
                return False
            except OSError as exc:
                if exc.errno in (errno.ELOOP, errno.ENOTDIR):  # a link, or not a folder
                    return False
                raise
            os.close(fd)
            fd = inner
        try:
            st = os.stat(name, dir_fd=fd, follow_symlinks=False)
        except FileNotFoundError:
            return False
        if not stat.S_ISREG(st.st_mode):
            return False
        os.unlink(name, dir_fd=fd)
        return True
    finally:
        os.close(fd)


def remove_owned(root, keep: tuple[str, ...] = (), temporaries_only: bool = False) -> int:
    """Remove the files of ``root`` that are cmsim's by the layout (never any other, never through a link),
    except those named in ``keep`` (or, with ``temporaries_only``, all but the temporaries of atomic writes);
    returns how many were removed."""
    root = Path(root)
    count = 0
    for rel in layout.owned_entries(root):
        if rel not in keep and (not temporaries_only or rel.rpartition("/")[2].endswith(".tmp")):
            try:
                count += _unlink_inside(root, rel)
            except OSError as exc:
                raise EnvironmentFailure("--force", f"cannot remove '{root / rel}': {exc.strerror or exc}") from None
    return count


def _make_folders(root: Path) -> tuple[Path, ...]:
    """Create ``root`` and its missing parents (mode from the umask); the folders made, innermost first."""
    missing = []
    place = root
    while not place.exists() and not place.is_symlink():
        missing.append(place)
        if place.parent == place:
            break
        place = place.parent
    if not place.is_dir():
        raise InputError("-o", f"cannot write to '{root}': '{place}' is not a directory")
    made = []
    try:
        for folder in reversed(missing):
            folder.mkdir(mode=DIRECTORY_MODE)
            made.append(folder)
    except OSError as exc:
        for folder in reversed(made):
            folder.rmdir()
        raise _cannot_write(root, exc) from None
    return tuple(reversed(made))


def _write_marker(root: Path) -> None:
    """The marker, created exclusively (never through a link) so that two runs cannot both claim a folder."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
    fd = os.open(root / layout.MARKER, flags, FILE_MODE)
    try:
        os.write(fd, _MARKER_TEXT)
    finally:
        os.close(fd)


def _check_marked_directory(root: Path, scenario_hash: str, force: bool) -> None:
    foreign = layout.foreign_entries(root)
    if foreign:
        raise InputError(
            "-o",
            f"'{root}' is a cmsim dataset but holds {_one_of(foreign)} that cmsim did not write; "
            "allowed: a dataset directory holding only cmsim's files (move the others away; --force does not "
            "remove them)",
        )
    if force:
        return
    known = _recorded_scenario_hash(root)
    if known is not None and known != scenario_hash:
        raise InputError("-o", f"'{root}' holds a dataset of another scenario; use --force to replace it")
    if known is None and set(layout.owned_entries(root)) - {layout.MARKER}:
        raise InputError(
            "-o",
            f"'{root}' holds a cmsim dataset of an unknown scenario (no scenario record); use --force to replace it",
        )


def claim_directory(root, scenario_hash: str, name: str, force: bool = False) -> Claim:
    """Make ``root`` this run's dataset directory, or refuse it in one line (:class:`InputError`, ``-o``).

    A new or empty directory gets the marker first; a marked one is resumed, or with ``force`` emptied of
    cmsim's files (and only those); anything cmsim did not write is refused, ``force`` or not.
    Then ``records/`` and ``.work/`` exist, no temporary of a killed run is left, and
    ``.work/scenario.json`` names the scenario.
    """
    root = Path(root)
    created: tuple[Path, ...] = ()
    if root.is_symlink() and not root.exists():
        raise InputError("-o", f"'{root}' is a link to nothing; allowed: a directory")
    if root.exists() and not root.is_dir():
        raise InputError("-o", f"'{root}' exists and is not a directory")
    if not root.exists():
        created = _make_folders(root)
        was_empty = True
    else:
        try:
            was_empty = next(os.scandir(root), None) is None
        except OSError as exc:
            raise EnvironmentFailure("-o", f"cannot read '{root}': {exc.strerror or exc}") from None
    if not was_empty:
        if not layout.is_marked(root):
            raise InputError(
                "-o",
                f"'{root}' is not empty and is not a cmsim dataset: it holds {_one_of(layout.foreign_entries(root))}; "
                "allowed: an empty or new directory (--force never removes files cmsim did not write)",
            )
        _check_marked_directory(root, scenario_hash, force)
        if force:
            remove_owned(root, keep=(layout.MARKER,))
    try:
        if not layout.is_marked(root):
            _write_marker(root)
        for folder in (layout.RECORDS, layout.WORK):
            (root / folder).mkdir(mode=DIRECTORY_MODE, exist_ok=True)
    except FileExistsError:
        raise InputError("-o", f"'{root}' is being claimed by another run or holds a foreign entry") from None
    except OSError as exc:
        raise _cannot_write(root, exc) from None
    from .dataset import clean_temporaries

    clean_temporaries(root)
    atomic_write_bytes(root / layout.SCENARIO, json.dumps({"scenario_hash": scenario_hash, "name": name}).encode())
    return Claim(root, created, was_empty)


#: the checks of a marked directory, shared with the claim of a prefix on object storage (:mod:`cmsim.io.storage`)
check_marked_directory = _check_marked_directory
MARKER_TEXT = _MARKER_TEXT
one_of = _one_of


def release_claim(claim: Claim) -> None:
    """Undo a refused run in a directory that was empty before it: remove cmsim's files there, then the
    folders it made if they are empty. A directory that held a dataset before keeps everything."""
    if not claim.was_empty:
        return
    root = claim.root
    try:
        remove_owned(root)
        for folder in (layout.WORK, layout.RECORDS):
            path = root / folder
            if path.is_dir() and not path.is_symlink() and next(os.scandir(path), None) is None:
                path.rmdir()
        for folder in claim.created:
            if next(os.scandir(folder), None) is not None:
                break
            folder.rmdir()
    except OSError:
        pass  # the refusal is what the user must see; a folder left behind is harmless
