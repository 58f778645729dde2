"""The manifest's schema: every key :func:`~cmsim.io.dataset.finalize_dataset` writes, with its type.

A manifest is read from disk and so trusted only after :func:`manifest_problems`
has found every key it needs, of the right type. Keys beyond the schema are
allowed (later versions and notes add some) and not reported. Each problem is
one line that names the key and what is allowed.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections.abc import Callable
from typing import Any

from ..validation import describe
from .layout import CASES, FEATURES, MANIFEST

__all__ = [
    "FORMAT_VERSION",
    "REQUIRED_FILES",
    "canonical_hash",
    "manifest_problems",
    "parse_manifest",
]

FORMAT_VERSION = 1
#: files every manifest lists under "files", with their rows and SHA-256
REQUIRED_FILES = (CASES, FEATURES)

_HEX64 = re.compile(r"[0-9a-f]{64}")
_SHARD_PATH = re.compile(r"records/part-\d{5}\.parquet")


def canonical_hash(mapping: Any) -> str:
    """SHA-256 of the canonical JSON of ``mapping`` (sorted keys, no spaces), as ``Scenario.hash`` computes it."""
    text = json.dumps(mapping, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _integer(ge: int | None = None) -> Callable[[Any], str | None]:
    def check(v):
        if not _is_int(v):
            return f"{describe(v)}, expected an integer" + (f" >= {ge}" if ge is not None else "")
        if ge is not None and v < ge:
            return f"{v} is not allowed; allowed: an integer >= {ge}"
        return None

    return check


def _positive_real(v) -> str | None:
    if not isinstance(v, int | float) or isinstance(v, bool):
        return f"{describe(v)}, expected a number > 0"
    if not (math.isfinite(v) and v > 0):
        return f"{v!r} is not allowed; allowed: a finite number > 0"
    return None


def _kind(kind: type, word: str) -> Callable[[Any], str | None]:
    return lambda v: None if isinstance(v, kind) else f"{describe(v)}, expected {word}"


def _sha256(v) -> str | None:
    if not isinstance(v, str) or not _HEX64.fullmatch(v):
        return f"{describe(v)}, expected a SHA-256 (64 lowercase hex digits)"
    return None


def _channels(v) -> str | None:
    if not isinstance(v, list) or not v:
        return f"{describe(v)}, expected a non-empty list of {{name, unit}} tables"
    names = []
    for i, c in enumerate(v):
        if not isinstance(c, dict) or not isinstance(c.get("name"), str) or not c["name"]:
            return f"[{i}] is not a table with a non-empty string 'name'"
        if not isinstance(c.get("unit"), str):
            return f"[{i}] ('{c['name']}') has no string 'unit'"
        names.append(c["name"])
    if len(set(names)) != len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        return f"names channel '{twice[0]}' more than once; allowed: each channel once"
    return None


def _entry(v, what: str) -> str | None:
    if not isinstance(v, dict):
        return f"{describe(v)}, expected a table of {what}"
    for key, check in (("rows", _integer(ge=1 if what == "shard" else 0)), ("sha256", _sha256)):
        if key not in v:
            return f"has no '{key}'"
        problem = check(v[key])
        if problem:
            return f"'{key}': {problem}"
    return None


def _shards(v) -> str | None:
    if not isinstance(v, list):
        return f"{describe(v)}, expected a list of {{path, rows, sha256}} tables"
    seen = set()
    for i, s in enumerate(v):
        if not isinstance(s, dict) or not isinstance(s.get("path"), str) or not _SHARD_PATH.fullmatch(s["path"]):
            return f"[{i}] has no 'path' of the form 'records/part-NNNNN.parquet'"
        problem = _entry(s, "shard")
        if problem:
            return f"[{i}] {problem}"
        if s["path"] in seen:
            return f"[{i}] lists '{s['path']}' a second time; allowed: each shard once"
        seen.add(s["path"])
    return None


def _files(v) -> str | None:
    if not isinstance(v, dict):
        return f"{describe(v)}, expected a table of files"
    for name in REQUIRED_FILES:
        if name not in v:
            return f"has no entry for '{name}'"
    for name, entry in v.items():
        problem = _entry(entry, "file")
        if problem:
            return f"'{name}' {problem}"
    return None


#: key -> check of its value (None: fine; else what is wrong and what is allowed)
SCHEMA: dict[str, Callable[[Any], str | None]] = {
    "format_version": _integer(),
    "cmsim_version": _kind(str, "a string"),
    "name": _kind(str, "a string"),
    "scenario": _kind(dict, "a table (the resolved scenario)"),
    "scenario_hash": _sha256,
    "root_seed": _integer(),
    "sample_rate_hz": _positive_real,
    "samples_per_record": _integer(ge=1),
    "channels": _channels,
    "feature_definitions": _kind(dict, "a table"),
    "records": _integer(ge=0),
    "shards": _shards,
    "files": _files,
    "failures": _kind(list, "a list"),
}


def manifest_problems(data: Any) -> tuple[list[str], set[str]]:
    """(problems, keys that are missing or wrong) of a parsed manifest; no problem: ([], set())."""
    if not isinstance(data, dict):
        return [f"{MANIFEST}: {describe(data)}, expected a JSON object"], set(SCHEMA)
    problems, bad = [], set()
    for key, check in SCHEMA.items():
        if key not in data:
            problems.append(f"{MANIFEST}: key '{key}' is missing")
            bad.add(key)
            continue
        problem = check(data[key])
        if problem:
            problems.append(f"{MANIFEST}: '{key}': {problem}")
            bad.add(key)
    if "format_version" not in bad and data["format_version"] != FORMAT_VERSION:
        problems.append(
            f"{MANIFEST}: format version {data['format_version']} is not supported; allowed: {FORMAT_VERSION}"
        )
        bad.add("format_version")
    return problems, bad


def parse_manifest(raw: bytes) -> tuple[dict | None, list[str], set[str]]:
    """(manifest or None, problems, bad keys) of the bytes of ``manifest.json``."""
    try:
        data = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        return None, [f"{MANIFEST}: not JSON ({' '.join(str(exc).split())[:120]})"], set(SCHEMA)
    problems, bad = manifest_problems(data)
    return (data if isinstance(data, dict) else None), problems, bad
