"""Reading a dataset's own files: regular files only, symbolic links never followed.

A dataset directory may have been damaged or tampered with: a file may be a
link out of the directory, a FIFO that blocks a reader, a device or a folder.
:func:`read_plain_file` reads the bytes of a regular file and refuses the
rest with a :class:`FileProblem` whose text says what the entry is, so each
check reports it in one line and the caller hashes exactly the bytes it then
parses.
"""

from __future__ import annotations

import errno
import hashlib
import os
import stat
from pathlib import Path

__all__ = ["FileProblem", "read_plain_file", "sha256_bytes"]

_FLAGS = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)


class FileProblem(ValueError):
    """A dataset file that cannot be read as a regular file; the text says why ("missing", ...)."""


def read_plain_file(path, limit_bytes: int | None = None) -> bytes:
    """The bytes of the regular file ``path``, its last component not followed if it is a link.

    Raises :class:`FileProblem` ("missing", "a symbolic link", "not a regular file",
    "larger than N bytes", "unreadable (reason)").
    A key on object storage (:class:`cmsim.io.storage.ObjectPath`) is read as one object ("missing" if absent).
    """
    from .storage import ObjectPath

    if isinstance(path, ObjectPath):
        return _read_object(path, limit_bytes)
    path = Path(path)
    try:
        if path.is_symlink():
            raise FileProblem("a symbolic link; a dataset holds no links")
        fd = os.open(path, _FLAGS)
    except FileNotFoundError:
        raise FileProblem("missing") from None
    except NotADirectoryError:
        raise FileProblem("missing (a parent is not a folder)") from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise FileProblem("a symbolic link; a dataset holds no links") from None
        raise FileProblem(f"unreadable ({exc.strerror or exc})") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise FileProblem("not a regular file")
        if limit_bytes is not None and info.st_size > limit_bytes:
            raise FileProblem(f"larger than {limit_bytes} bytes")
        chunks = []
        while True:
            chunk = os.read(fd, 1 << 24)
            if not chunk:
                break
            chunks.append(chunk)
        return b"".join(chunks)
    except OSError as exc:
        raise FileProblem(f"unreadable ({exc.strerror or exc})") from None
    finally:
        os.close(fd)


def _read_object(path, limit_bytes: int | None) -> bytes:
    try:
        if limit_bytes is not None and path.stat().st_size > limit_bytes:
            raise FileProblem(f"larger than {limit_bytes} bytes")
        return path.read_bytes()
    except FileNotFoundError:
        raise FileProblem("missing") from None
    except IsADirectoryError:
        raise FileProblem("not a regular file") from None
    except OSError as exc:
        raise FileProblem(f"unreadable ({' '.join(str(exc).split())[:160]})") from None


def sha256_bytes(data: bytes) -> str:
    """Hex SHA-256 of ``data``."""
    return hashlib.sha256(data).hexdigest()
