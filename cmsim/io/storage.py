"""Where a dataset lives: a local folder, or a prefix on object storage given as an fsspec URL.

A dataset location is a local path (as ever) or a URL of any fsspec file
system: ``s3://bucket/prefix``, ``gs://``, ``abfs://``, ``memory://``. A
``file://`` URL is the local path it names and keeps the local code path
(:mod:`cmsim.io.atomic`, :mod:`cmsim.io.ownership`). Credentials and
endpoints come from the usual environment of each file system (for S3:
``AWS_ACCESS_KEY_ID``, ``AWS_SECRET_ACCESS_KEY``, ``AWS_ENDPOINT_URL``,
``~/.aws``); ``storage_options`` (``--storage-options JSON``, or the
environment variable :data:`OPTIONS_VARIABLE`) are handed to the file system.
A ``memory://`` dataset lives in one process: it is generated in that process
(no pool), and on a Dask cluster only with ``collect``.

On object storage a file is committed by a single PUT of its finished bytes
(:meth:`ObjectPath.write_bytes`): an object store shows an object only once
its upload completed, so a reader never sees a partial file and a killed
run leaves no temporary key. The order of the local layout is kept: the
marker first, each shard's journal entry after its shard and feature rows,
the manifest last. ``--force`` removes only the keys a listing of cmsim's
names (:func:`listed_keys`: the fixed files, and the shards, feature rows and
exports the journal lists), never a key by its name's pattern alone: a key an
earlier run wrote and did not list (a shard written by a run killed before
its journal entry) is left where it is and reported, and the new run
overwrites it if it writes that key. Undoing a refused run in a prefix that
was empty before it removes the keys the layout names, all of them this run's.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

from ..errors import EnvironmentFailure, InputError

__all__ = [
    "OPTIONS_VARIABLE",
    "ObjectPath",
    "as_location",
    "claim_store",
    "is_remote",
    "is_url",
    "listed_keys",
    "parse_storage_options",
    "release_store_claim",
]

#: environment variable read for the storage options when none are given (a JSON object)
OPTIONS_VARIABLE = "CMSIM_STORAGE_OPTIONS"

_URL = re.compile(r"(?P<protocol>[A-Za-z][A-Za-z0-9+.-]*)://(?P<rest>.*)", re.DOTALL)


def is_url(location) -> bool:
    """True if ``location`` is a string of the form ``protocol://...``."""
    return isinstance(location, str) and _URL.fullmatch(location) is not None


def is_remote(location) -> bool:
    """True if ``location`` is on an fsspec file system other than the local disk."""
    return isinstance(location, ObjectPath)


def parse_storage_options(text: str | None, field: str = "--storage-options") -> dict:
    """The storage options of a JSON object text; None or empty: those of :data:`OPTIONS_VARIABLE`, else {}."""
    if text is None or not text.strip():
        text, field = os.environ.get(OPTIONS_VARIABLE, ""), OPTIONS_VARIABLE
        if not text.strip():
            return {}
    try:
        value = json.loads(text)
    except ValueError as exc:
        raise InputError(field, f"is not JSON ({' '.join(str(exc).split())}); allowed: a JSON object") from None
    if not isinstance(value, dict):
        raise InputError(field, f"is a JSON {type(value).__name__}; allowed: a JSON object")
    return value


@dataclass(frozen=True, eq=False)
class ObjectPath:
    """A key (or a prefix) on an fsspec file system, with the few ``pathlib.Path`` methods cmsim uses.

    ``protocol``: the URL's scheme (``s3``); ``key``: the path below it without the scheme
    (``bucket/prefix/manifest.json``); ``options``: the storage options of the file system.
    """

    protocol: str
    key: str
    options: tuple = ()

    # -- naming -------------------------------------------------------------------------------------------

    def __str__(self) -> str:
        return f"{self.protocol}://{self.key}"

    def __repr__(self) -> str:
        return f"ObjectPath({str(self)!r})"

    def __eq__(self, other) -> bool:
        return isinstance(other, ObjectPath) and (self.protocol, self.key) == (other.protocol, other.key)

    def __lt__(self, other: ObjectPath) -> bool:
        return (self.protocol, self.key) < (other.protocol, other.key)

    def __hash__(self) -> int:
        return hash((self.protocol, self.key))

    def __truediv__(self, rel) -> ObjectPath:
        rel = str(rel).strip("/")
        return ObjectPath(self.protocol, f"{self.key.rstrip('/')}/{rel}" if rel else self.key, self.options)

    @property
    def name(self) -> str:
        return self.key.rstrip("/").rpartition("/")[2]

    @property
    def parent(self) -> ObjectPath:
        return ObjectPath(self.protocol, self.key.rstrip("/").rpartition("/")[0], self.options)

    @property
    def fs(self):
        """The fsspec file system (one instance per protocol and options, cached by fsspec)."""
        import fsspec

        try:
            return fsspec.filesystem(self.protocol, **dict(self.options))
        except (ImportError, ValueError) as exc:
            extra = {"s3": "s3fs", "gs": "gcsfs", "gcs": "gcsfs", "abfs": "adlfs", "az": "adlfs"}.get(self.protocol)
            hint = "; pip install 'cmsim[cloud]'" if extra in ("s3fs", "gcsfs") else ""
            raise InputError("dataset", f"cannot open '{self}': {' '.join(str(exc).split())[:160]}{hint}") from None

    # -- reading --------------------------------------------------------------------------------------------

    def _refresh(self) -> None:
        # listings are cached by fsspec; another process (a worker, a reader) may have written since
        self.fs.invalidate_cache()

    def exists(self) -> bool:
        self._refresh()
        return self.fs.exists(self.key)

    def is_dir(self) -> bool:
        self._refresh()
        return self.fs.isdir(self.key)

    def is_file(self) -> bool:
        self._refresh()
        return self.fs.isfile(self.key)

    def is_symlink(self) -> bool:
        return False  # object stores have no links

    def iterdir(self):
        self._refresh()
        for entry in sorted(self.fs.ls(self.key, detail=False)):
            yield ObjectPath(self.protocol, entry.rstrip("/"), self.options)

    def walk_files(self) -> list[str]:
        """Every key below this prefix, relative to it, with ``/`` separators; sorted."""
        self._refresh()
        fs = self.fs
        base = fs._strip_protocol(self.key).rstrip("/") + "/"
        found = (fs._strip_protocol(k) for k in fs.find(self.key))
        return sorted(k[len(base) :] for k in found if k.startswith(base))

    def read_bytes(self) -> bytes:
        return self.fs.cat_file(self.key)

    def read_text(self, encoding: str = "utf-8") -> str:
        return self.read_bytes().decode(encoding)

    def stat(self):
        return SimpleNamespace(st_size=int(self.fs.size(self.key)))

    # -- writing: one PUT of the finished bytes is the commit -----------------------------------------------

    def write_bytes(self, data: bytes) -> None:
        try:
            self.fs.pipe_file(self.key, bytes(data))
        except (OSError, PermissionError) as exc:
            raise EnvironmentFailure("output", f"cannot write '{self}': {' '.join(str(exc).split())[:160]}") from None

    def unlink(self) -> None:
        self.fs.rm_file(self.key)

    def mkdir(self, *args, **kwargs) -> None:
        """Object stores have no folders: a key's prefix exists once a key below it does."""

    def __reduce__(self):
        return (ObjectPath, (self.protocol, self.key, self.options))


def _frozen_options(options: dict) -> tuple:
    return tuple(sorted((k, _freeze(v)) for k, v in options.items()))


def _freeze(value):
    if isinstance(value, dict):
        return {k: _freeze(v) for k, v in value.items()}
    return value


def as_location(location, storage_options: dict | None = None) -> Path | ObjectPath:
    """The dataset location ``location`` names: a :class:`pathlib.Path` (local paths and ``file://`` URLs)
    or an :class:`ObjectPath` (any other fsspec URL); an ObjectPath or Path is returned as it is.

    ``storage_options``: None reads :data:`OPTIONS_VARIABLE` (a JSON object) or none.
    """
    if isinstance(location, ObjectPath | Path):
        return location
    if not is_url(location):
        return Path(location)
    m = _URL.fullmatch(location)
    protocol, rest = m["protocol"].lower(), m["rest"]
    if protocol in ("file", "local"):
        return Path(rest)
    key = rest.rstrip("/")
    if not key:
        raise InputError("dataset", f"'{location}' names no bucket or prefix; allowed: e.g. s3://bucket/prefix")
    options = parse_storage_options(None) if storage_options is None else dict(storage_options)
    return ObjectPath(protocol, key, _frozen_options(options))


# -- claiming a prefix ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class StoreClaim:
    """A prefix claimed by a run; ``was_empty``: it held no key before the run."""

    root: ObjectPath
    was_empty: bool
    #: keys ``force`` left alone: named like cmsim's but listed by no journal entry (sorted, relative)
    unlisted: tuple[str, ...] = ()


def claim_store(root: ObjectPath, scenario_hash: str, name: str, force: bool = False) -> StoreClaim:
    """Make the prefix ``root`` this run's dataset, or refuse it in one line (as
    :func:`cmsim.io.ownership.claim_directory` does a folder).

    An empty prefix gets the marker first; a marked one is resumed, or with ``force`` emptied of the keys
    cmsim listed (:func:`listed_keys`, and only those: the others are returned in ``unlisted``); a prefix
    holding any key cmsim did not write is refused.
    """
    from . import layout
    from .ownership import MARKER_TEXT, check_marked_directory, one_of

    try:
        keys = root.walk_files()
    except InputError:
        raise
    except Exception as exc:  # noqa: BLE001 - a missing bucket, refused credentials: one line naming the prefix
        raise EnvironmentFailure("-o", f"cannot list '{root}': {' '.join(str(exc).split())[:200]}") from None
    was_empty = not keys
    unlisted: tuple[str, ...] = ()
    if not was_empty:
        if not layout.is_marked(root):
            raise InputError(
                "-o",
                f"'{root}' is not empty and is not a cmsim dataset: it holds {one_of(keys)}; "
                "allowed: an empty or new prefix (--force never removes keys cmsim did not write)",
            )
        check_marked_directory(root, scenario_hash, force)
        if force:
            listed = listed_keys(root)
            remove_listed_keys(root, listed, keep=(layout.MARKER,))
            unlisted = tuple(sorted(set(layout.owned_entries(root)) - listed))
    if not layout.is_marked(root):
        (root / layout.MARKER).write_bytes(MARKER_TEXT)
    (root / layout.SCENARIO).write_bytes(json.dumps({"scenario_hash": scenario_hash, "name": name}).encode())
    return StoreClaim(root, was_empty, unlisted)


def listed_keys(root: ObjectPath) -> set[str]:
    """The keys below ``root`` that cmsim listed as its own: the only ones ``--force`` removes.

    They are the fixed files (marker, manifest, cases, features, card, ``.work/scenario.json`` and
    ``.work/exports.json``), the exports ``.work/exports.json`` lists, the card's split files of the
    ``split`` values in ``features.parquet``, and for each journal entry ``.work/shard-NNNNN.json`` that
    reads as one: the entry, the records shard it names (``path``) and its ``.work/features-NNNNN.parquet``.
    Relative keys, of keys that exist.
    """
    from . import layout

    present = set(root.walk_files())
    listed = set(layout._FIXED) | layout.listed_exports(root)
    if layout.FEATURES in present:
        try:
            import io

            import pandas as pd

            from .card import split_file_name

            splits = pd.read_parquet(io.BytesIO((root / layout.FEATURES).read_bytes()), columns=["split"])
            listed |= {split_file_name(str(v)) for v in set(splits["split"])}
        except Exception:  # noqa: BLE001 - unreadable or without a split column: no split file is listed
            pass
    journal = re.compile(r"\.work/shard-(\d{5})\.json")
    for rel in present:
        m = journal.fullmatch(rel)
        if m is None:
            continue
        try:
            entry = json.loads((root / rel).read_text())
        except (OSError, ValueError, UnicodeDecodeError):
            continue
        if not isinstance(entry, dict) or entry.get("shard") != int(m[1]):
            continue
        listed |= {rel, layout.feature_part_name(int(m[1]))}
        path = entry.get("path")
        if isinstance(path, str) and path == layout.shard_name(int(m[1])):
            listed.add(path)
    return listed & present


def remove_listed_keys(root: ObjectPath, listed: set[str], keep: tuple[str, ...] = ()) -> int:
    """Remove the keys ``listed`` (relative to ``root``, from :func:`listed_keys`) except ``keep``; how many."""
    count = 0
    for rel in sorted(listed):
        if rel not in keep:
            try:
                (root / rel).unlink()
            except FileNotFoundError:
                continue
            except OSError as exc:
                raise EnvironmentFailure("--force", f"cannot remove '{root / rel}': {exc}") from None
            count += 1
    return count


def remove_owned_keys(root: ObjectPath, keep: tuple[str, ...] = ()) -> int:
    """Remove the keys below ``root`` that the layout names, except ``keep``; returns how many."""
    from . import layout

    return remove_listed_keys(root, set(layout.owned_entries(root)), keep)


def release_store_claim(claim: StoreClaim) -> None:
    """Undo a refused run in a prefix that was empty before it: remove the keys it wrote there."""
    if claim.was_empty:
        try:
            remove_owned_keys(claim.root)
        except Exception:  # noqa: BLE001 - the refusal is what the user must see; a key left behind is harmless
            pass
