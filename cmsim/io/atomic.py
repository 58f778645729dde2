"""Atomic file writes: a temporary file in the target's folder, renamed into place on success.

A reader never sees a partial file, and a process killed mid-write leaves only
a hidden ``.<name>.*.tmp`` file that the next run removes. The file gets the
mode a plain ``open()`` would give it (``0o666`` less the umask: 0644 with the
usual umask 022), not the private 0600 of the temporary.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from ..errors import EnvironmentFailure

__all__ = ["DIRECTORY_MODE", "FILE_MODE", "atomic_path", "atomic_write_bytes", "process_umask"]


def process_umask() -> int:
    """The umask of this process, read without changing it where the system allows (Linux /proc).

    Elsewhere it is set and put back at once (``os.umask``); this module calls it once, at import,
    before any thread of cmsim writes a file.
    """
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = process_umask()
#: mode of the files cmsim writes: what the umask allows of rw-rw-rw-
FILE_MODE = 0o666 & ~_UMASK
#: mode of the folders cmsim creates: what the umask allows of rwxrwxrwx
DIRECTORY_MODE = 0o777 & ~_UMASK


def _failure(field: str, path: Path, exc: OSError) -> EnvironmentFailure:
    return EnvironmentFailure(field, f"cannot write '{path}': {exc.strerror or exc}")


@contextmanager
def atomic_path(path, suffix: str = ".tmp", field: str = "output") -> Iterator[str]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` (mode :data:`FILE_MODE`) if the
    block succeeds.

    An OSError (an unwritable folder, a full disk) becomes an
    :class:`~cmsim.errors.EnvironmentFailure` naming the file; the temporary
    file is removed in every case.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=folder)
    except OSError as exc:
        raise _failure(field, path, exc) from None
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except OSError as exc:
        raise _failure(field, path, exc) from None
    finally:
        if os.path.lexists(tmp):
            os.unlink(tmp)


def atomic_write_bytes(path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (flushed to disk before the rename); a key on object storage
    (:class:`cmsim.io.storage.ObjectPath`) is committed by one PUT of the bytes."""
    from .storage import ObjectPath

    if isinstance(path, ObjectPath):
        path.write_bytes(data)
        return
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
