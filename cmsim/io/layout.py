"""What a dataset directory holds, by name: the files cmsim writes there and nothing else.

A dataset directory is cmsim's when it holds the marker file :data:`MARKER`
(written first, before anything else). Inside a marked directory the files
cmsim may write, and so the only files it ever replaces or removes, are:

    .cmsim-dataset                     the marker
    manifest.json                      written last: the dataset is complete
    cases.parquet, features.parquet
    records/part-NNNNN.parquet         the records shards
    .work/scenario.json                the scenario the journal belongs to
    .work/shard-NNNNN.json             the journal: one entry per finished shard
    .work/features-NNNNN.parquet       a finished shard's feature rows
    .work/exports.json                 the exports written inside the directory (a list of names)
    README.md                          the dataset card (cmsim.io.card)
    features-<split>.parquet           the card's features rows of one split (derived, cmsim.io.card)
    <name>.h5                          an export listed in .work/exports.json
    .<one of these names>.<random>.tmp a temporary of one of them (atomic writes)

Any other entry, and any symbolic link whatever its name, is foreign: cmsim
refuses to write into a directory that holds one, and ``cmsim verify``
reports it. Paths are relative, with ``/`` separators.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

__all__ = [
    "CARD",
    "CASES",
    "EXPORTS",
    "FEATURES",
    "MANIFEST",
    "MARKER",
    "RECORDS",
    "SCENARIO",
    "WORK",
    "feature_part_name",
    "foreign_entries",
    "is_export_name",
    "is_marked",
    "journal_name",
    "listed_exports",
    "owned_entries",
    "shard_name",
]

MARKER = ".cmsim-dataset"
MANIFEST = "manifest.json"
CASES = "cases.parquet"
FEATURES = "features.parquet"
RECORDS = "records"
WORK = ".work"
SCENARIO = f"{WORK}/scenario.json"
EXPORTS = f"{WORK}/exports.json"
CARD = "README.md"

_FIXED = frozenset({MARKER, MANIFEST, CASES, FEATURES, SCENARIO, EXPORTS, CARD})
#: a split file of the card (features-<split>.parquet, the split a lower-case word)
SPLIT_FILE = re.compile(r"features-[a-z][a-z0-9_]*\.parquet")
_PATTERNS = (
    SPLIT_FILE,
    re.compile(r"records/part-\d{5}\.parquet"),
    re.compile(r"\.work/shard-\d{5}\.json"),
    re.compile(r"\.work/features-\d{5}\.parquet"),
)
# tempfile.mkstemp(prefix=".<name>.", suffix=".tmp") in the target's folder (io.atomic)
_TEMPORARY = re.compile(r"\.(?P<name>.+)\.[a-z0-9_]{8}\.tmp")
_EXPORT_NAME = re.compile(r"[^/\\\x00-\x1f.][^/\\\x00-\x1f]*\.h5")


def shard_name(index: int) -> str:
    """Relative path of records shard ``index``."""
    return f"{RECORDS}/part-{index:05d}.parquet"


def journal_name(index: int) -> str:
    """Relative path of the journal entry of shard ``index``."""
    return f"{WORK}/shard-{index:05d}.json"


def feature_part_name(index: int) -> str:
    """Relative path of the feature rows of shard ``index``."""
    return f"{WORK}/features-{index:05d}.parquet"


def _as_root(root):
    """``root`` as a Path, or as it is when it is a key prefix on object storage (:mod:`cmsim.io.storage`)."""
    from .storage import ObjectPath

    return root if isinstance(root, ObjectPath) else Path(root)


def is_marked(root) -> bool:
    """True if ``root`` holds the marker as a regular file (not a link)."""
    marker = _as_root(root) / MARKER
    return marker.is_file() and not marker.is_symlink()


def is_export_name(name: str) -> bool:
    """True if ``name`` may be an export in the top folder of a dataset (a plain ``*.h5`` file name)."""
    return _EXPORT_NAME.fullmatch(name) is not None


def listed_exports(root) -> set[str]:
    """The export file names that ``.work/exports.json`` lists (plain ``*.h5`` names only)."""
    try:
        names = json.loads((_as_root(root) / EXPORTS).read_text())
    except (OSError, ValueError):
        return set()
    if not isinstance(names, list):
        return set()
    return {n for n in names if isinstance(n, str) and _EXPORT_NAME.fullmatch(n)}


def _is_layout_name(rel: str, exports: set[str]) -> bool:
    return rel in _FIXED or rel in exports or any(p.fullmatch(rel) for p in _PATTERNS)


def _is_owned(rel: str, exports: set[str]) -> bool:
    if _is_layout_name(rel, exports):
        return True
    folder, _, base = rel.rpartition("/")
    tmp = _TEMPORARY.fullmatch(base)
    return tmp is not None and _is_layout_name(f"{folder}/{tmp['name']}" if folder else tmp["name"], exports)


def _walk(root: Path):
    """(relative path, is a plain file) of every entry below ``root``, links not followed."""
    if not isinstance(root, Path):  # a prefix on object storage: keys only, no links, no folders
        yield from ((rel, True) for rel in root.walk_files())
        return
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        base = Path(dirpath)
        for name in sorted(dirnames):
            p = base / name
            if p.is_symlink():
                yield p.relative_to(root).as_posix(), False
        for name in sorted(filenames):
            p = base / name
            yield p.relative_to(root).as_posix(), p.is_file() and not p.is_symlink()


def owned_entries(root) -> list[str]:
    """The files below ``root`` that are cmsim's by the layout (empty unless ``root`` is marked)."""
    root = _as_root(root)
    if not is_marked(root):
        return []
    exports = listed_exports(root)
    return [rel for rel, plain in _walk(root) if plain and _is_owned(rel, exports)]


def foreign_entries(root) -> list[str]:
    """Entries below ``root`` that cmsim did not write: every entry of an unmarked directory;
    in a marked one, links, and files and folders outside the layout. Sorted."""
    root = _as_root(root)
    marked = is_marked(root)
    exports = listed_exports(root) if marked else set()
    out = []
    for rel, plain in _walk(root):
        if not (marked and plain and _is_owned(rel, exports)):
            out.append(rel)
    if not isinstance(root, Path):
        return sorted(out)
    for dirpath, dirnames, _ in os.walk(root, followlinks=False):
        for name in dirnames:
            rel = (Path(dirpath) / name).relative_to(root).as_posix()
            if not (marked and rel in (RECORDS, WORK)) and not (Path(dirpath) / name).is_symlink():
                if not any(e.startswith(rel + "/") for e in out):
                    out.append(rel + "/")
    return sorted(out)
