"""On-disk cache of mesh tables, keyed by a hash of everything a table depends on.

An entry is one ``.npz`` file named by the SHA-256 of the canonical JSON of
its inputs (the transmission's fields, torque, positions, method, plane model,
profile spacing and the model version). The file stores that key and a
SHA-256 of its arrays; an entry whose key or checksum does not match, or that
cannot be read, is recomputed and rewritten, never trusted. Writes go to a
temporary file renamed into place, so a killed process leaves no partial entry.

The folder is ``$CMSIM_CACHE_DIR`` if set, else ``~/.cache/cmsim``; setting
``CMSIM_CACHE_DIR`` to an empty string disables the cache.

:func:`cache_entries` lists what the cache holds (the mesh and compliance
tables under ``mesh_tables/``, the FE influence tensors under ``influence/``);
:func:`clear_cache` removes entries. Only files this module writes are ever
removed: regular files named ``<64 hex digits>.npz`` in those two sub-folders,
and its own temporaries (``.<entry>.XXXXXXXX.tmp``) once older than
:data:`TEMPORARY_GRACE_S`, so that a write under way is left alone. A reader
that loses an entry to a clear recomputes it (a missing or unreadable entry is
a miss), and one that has the file open keeps reading it (POSIX unlink).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import time
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from .atomic import atomic_path

__all__ = [
    "CACHE_KINDS",
    "TEMPORARY_GRACE_S",
    "CacheEntry",
    "cache_dir",
    "cache_entries",
    "cached_table",
    "clear_cache",
    "table_key",
]

#: the sub-folders the cache writes: mesh and compliance tables, FE influence tensors
CACHE_KINDS = ("mesh_tables", "influence")
#: age [s] after which a temporary of an interrupted write may be removed (a write takes seconds)
TEMPORARY_GRACE_S = 3600.0
_ENTRY = re.compile(r"[0-9a-f]{64}\.npz")
_TEMPORARY = re.compile(r"\.[0-9a-f]{64}\.npz\.[A-Za-z0-9_]{8}\.tmp")


def cache_dir() -> Path | None:
    """The cache folder, or None when caching is disabled."""
    env = os.environ.get("CMSIM_CACHE_DIR")
    if env is not None:
        return Path(env) if env.strip() else None
    return Path.home() / ".cache" / "cmsim"


def _canonical(obj):
    if isinstance(obj, dict):
        return {str(k): _canonical(v) for k, v in sorted(obj.items())}
    if isinstance(obj, list | tuple):
        return [_canonical(v) for v in obj]
    if isinstance(obj, float):
        return float.hex(obj)  # exact
    if isinstance(obj, np.integer | np.floating):
        return _canonical(obj.item())
    return obj


def table_key(inputs: dict) -> str:
    """SHA-256 hex digest of the canonical JSON of ``inputs``."""
    text = json.dumps(_canonical(inputs), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _checksum(arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(name.encode())
        h.update(str(a.dtype).encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _read(path: Path, key: str) -> tuple[dict, dict] | None:
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError, KeyError):
        return None
    header = arrays.pop("__header__", None)
    if header is None:
        return None
    try:
        info = json.loads(bytes(header).decode())
    except (ValueError, UnicodeDecodeError):
        return None
    if info.get("key") != key or info.get("checksum") != _checksum(arrays):
        return None
    return arrays, info.get("meta", {})


def _write(path: Path, key: str, arrays: dict[str, np.ndarray], meta: dict) -> None:
    header = json.dumps({"key": key, "checksum": _checksum(arrays), "meta": meta}).encode()
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, __header__=np.frombuffer(header, dtype=np.uint8), **arrays)


def cached_table(
    inputs: dict,
    compute: Callable[[], object],
    to_arrays,
    from_arrays,
    *,
    folder: Path | None = None,
    kind: str = "mesh_tables",
):
    """Return the table for ``inputs`` from the cache, or compute, store and return it.

    Parameters
    ----------
    inputs : dict
        Everything the table depends on (JSON-able).
    compute : callable
        Builds the table when the cache has no valid entry.
    to_arrays, from_arrays : callable
        ``obj -> (arrays, meta)`` and ``(arrays, meta) -> obj``.
    folder : Path, optional
        Cache folder (default :func:`cache_dir`).
    kind : str
        Sub-folder of the cache for this kind of table.

    Returns
    -------
    (table, hit) : the table and whether it came from the cache.
    """
    folder = cache_dir() if folder is None else folder
    if folder is None:
        return compute(), False
    key = table_key(inputs)
    path = Path(folder) / kind / f"{key}.npz"
    if path.exists():
        found = _read(path, key)
        if found is not None:
            return from_arrays(*found), True
    table = compute()
    arrays, meta = to_arrays(table)
    try:
        _write(path, key, arrays, meta)
    except (OSError, InputError):
        pass  # an unwritable cache only costs time
    return table, False


@dataclass(frozen=True)
class CacheEntry:
    """One file the cache wrote: its kind (sub-folder), path, size [bytes], last write (epoch [s]) and
    whether it is a temporary of an unfinished write."""

    kind: str
    path: Path
    size_bytes: int
    mtime_s: float
    temporary: bool = False


def cache_entries(folder: Path | None = None) -> list[CacheEntry]:
    """Every file of the cache's own making under ``folder`` (default :func:`cache_dir`), sorted by path.

    Links, folders and files of other names are not listed (nor ever removed).
    """
    folder = cache_dir() if folder is None else Path(folder)
    out = []
    if folder is None:
        return out
    for kind in CACHE_KINDS:
        sub = folder / kind
        if sub.is_symlink() or not sub.is_dir():
            continue
        try:
            names = os.listdir(sub)
        except OSError:
            continue
        for name in names:
            entry, temporary = _ENTRY.fullmatch(name), _TEMPORARY.fullmatch(name)
            if not (entry or temporary):
                continue
            try:
                st = os.lstat(sub / name)
            except OSError:  # removed meanwhile
                continue
            if (st.st_mode & 0o170000) != 0o100000:  # regular files only
                continue
            out.append(CacheEntry(kind, sub / name, st.st_size, st.st_mtime, bool(temporary)))
    return sorted(out, key=lambda e: str(e.path))


def clear_cache(
    folder: Path | None = None, *, older_than_s: float | None = None, now: float | None = None
) -> list[CacheEntry]:
    """Remove the cache's entries last written more than ``older_than_s`` seconds ago (all when None),
    and its temporaries older than :data:`TEMPORARY_GRACE_S` as well; returns what was removed."""
    if older_than_s is not None and not older_than_s >= 0:
        raise InputError("--older-than", f"{older_than_s} is no age; allowed: a number of days >= 0")
    now = time.time() if now is None else now
    removed = []
    for e in cache_entries(folder):
        limit = max(older_than_s or 0.0, TEMPORARY_GRACE_S) if e.temporary else older_than_s
        if limit is not None and now - e.mtime_s <= limit:
            continue
        try:
            os.unlink(e.path)
        except FileNotFoundError:
            continue
        except OSError as exc:
            from ..errors import EnvironmentFailure

            raise EnvironmentFailure("cache", f"cannot remove '{e.path}': {exc.strerror or exc}") from None
        removed.append(e)
    return removed
