"""On-disk cache of mesh tables, keyed by a hash of everything a table depends on.

An entry is one ``.npz`` file named by the SHA-256 of the canonical JSON of
its inputs (the transmission's fields, torque, positions, method, plane model,
profile spacing and the model version). The file stores that key and a
SHA-256 of its arrays; an entry whose key or checksum does not match, or that
cannot be read, is recomputed and rewritten, never trusted. Writes go to a
temporary file renamed into place, so a killed process leaves no partial entry.

The folder is ``$CMSIM_CACHE_DIR`` if set, else ``~/.cache/cmsim``; setting
``CMSIM_CACHE_DIR`` to an empty string disables the cache.
"""

from __future__ import annotations

import hashlib
import json
import os
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import InputError
from .atomic import atomic_path

__all__ = ["cache_dir", "table_key", "cached_table"]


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
