"""HDF5 export of a checked dataset, and where an export may be written.

The file holds ``/channels/<name>`` (records x samples), ``/cases/<column>``
and ``/features/<column>`` (one dataset per column, rows in record-id order),
each under its MATLAB-safe name (:mod:`cmsim.engine.matnames`) with the
attributes ``original_name``, and ``unit`` and ``description`` where known.

The default file is ``DATASET/<name>.h5`` where ``<name>`` is the manifest's
name only if it is a plain file name (:func:`plain_export_name`); otherwise
:data:`FALLBACK_NAME`. An export written inside the dataset directory must be
such a plain ``*.h5`` name in its top folder; it is listed in
``.work/exports.json`` (:data:`cmsim.io.layout.EXPORTS`) before it is written,
so ``cmsim verify`` does not take it for a foreign file and ``--force`` may
remove it. An export written elsewhere is not listed.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from ..io import layout
from ..io.atomic import atomic_path, atomic_write_bytes
from ..io.plainfile import FileProblem, read_plain_file
from .matnames import matlab_names
from .reader import load_dataset

__all__ = ["FALLBACK_NAME", "column_units", "default_export_path", "export_hdf5", "plain_export_name"]

#: the default export's name when the dataset's name is no plain file name
FALLBACK_NAME = "dataset.h5"
#: longest export name [bytes], leaving room for the temporary name beside it under the usual 255
MAX_NAME_BYTES = 200


def plain_export_name(name) -> str | None:
    """``<name>.h5`` if ``name`` is a plain file name (no separator, no control character, not
    starting with '.', not too long), else None."""
    if not isinstance(name, str) or not name or not name.isprintable() or name.startswith("."):
        return None
    if "/" in name or "\\" in name or len(name.encode("utf-8", "surrogatepass")) + 3 > MAX_NAME_BYTES:
        return None
    candidate = f"{name}.h5"
    return candidate if layout.is_export_name(candidate) else None


def default_export_path(root, name) -> Path:
    """``root/<name>.h5``, or ``root/dataset.h5`` when the manifest's name is no plain file name."""
    return Path(root) / (plain_export_name(name) or FALLBACK_NAME)


def _inside(root: Path, out: Path) -> str | None:
    """The path of ``out`` relative to the dataset directory ``root``, or None if it lies outside."""
    if not isinstance(root, Path):
        return None  # a dataset on object storage: a local file is never inside it
    try:
        rel = Path(os.path.realpath(out.parent)).relative_to(os.path.realpath(root))
    except ValueError:
        return None
    return (rel / out.name).as_posix()


def _read_exports(root: Path) -> tuple[bytes | None, list[str]]:
    try:
        raw = read_plain_file(root / layout.EXPORTS, 2**20)
    except FileProblem:
        return None, []
    try:
        names = json.loads(raw)
    except ValueError:
        return raw, []
    return raw, [n for n in names if isinstance(n, str)] if isinstance(names, list) else []


def _restore_exports(root: Path, raw: bytes | None) -> None:
    if raw is None:
        (root / layout.EXPORTS).unlink(missing_ok=True)
    else:
        atomic_write_bytes(root / layout.EXPORTS, raw)


def _h5_text(value) -> str:
    """A string HDF5 can hold: NUL characters written as the four characters ``\\x00``."""
    return str(value).replace("\x00", "\\x00")


#: units of the label columns, by the end of their names
_SUFFIX_UNITS = (("_hz", "Hz"), ("_nm", "N m"), ("_rpm", "1/min"), ("_s", "s"))
_DEFINED_UNIT = re.compile(r"\[([^\[\]]*)\]\s*$")


def column_units(ds) -> dict[str, tuple[str | None, str | None]]:
    """``{column: (unit, description)}`` of the cases and features tables; None where not known.

    A feature's unit is the bracketed end of its definition in the manifest
    (``"... [m/s^2]"``); a label column's unit is read from its name's ending
    (``_hz``, ``_nm``, ``_rpm``, ``_s``).
    """
    definitions = ds.manifest.get("feature_definitions") or {}
    out = {}
    for col in [*ds.checked_cases.columns, *ds.checked_features.columns]:
        text = definitions.get(col)
        if isinstance(text, str):
            found = _DEFINED_UNIT.search(text)
            out[col] = (found.group(1) if found else None, text)
        else:
            unit = next((u for end, u in _SUFFIX_UNITS if col.endswith(end)), None)
            out[col] = (unit, None)
    return out


def export_hdf5(path, out) -> Path:
    """One HDF5 file: a dataset per channel (records x samples, chunked, gzip), labels and features alongside.

    h5py and MATLAB (h5read) read it; string labels are stored as UTF-8
    variable-length strings, numbers as float64 / int64 columns under /cases
    and /features, booleans as int8; names are MATLAB-safe (module docstring).
    ``path`` is a dataset directory (checked by :func:`~cmsim.engine.reader.load_dataset`)
    or an open :class:`~cmsim.engine.reader.Dataset`.
    """
    import h5py

    ds = load_dataset(path)
    out = Path(out)
    rel = _inside(ds.path, out)
    registered, before = False, None
    if rel is not None:
        if "/" in rel or not layout.is_export_name(rel):
            raise InputError(
                "-o",
                f"'{out}' is inside the dataset directory; allowed: a plain <name>.h5 in its top folder, "
                "or a file outside it",
            )
        before, names = _read_exports(ds.path)
        if rel not in names:
            (ds.path / layout.WORK).mkdir(exist_ok=True)
            atomic_write_bytes(ds.path / layout.EXPORTS, json.dumps(sorted({*names, rel})).encode())
            registered = True
    try:
        _write_hdf5(h5py, ds, out)
    except BaseException:
        if registered and not out.exists():
            _restore_exports(ds.path, before)
        raise
    return out


def _write_table(h5py, grp, frame: pd.DataFrame, units: dict, field: str) -> None:
    names = matlab_names(frame.columns, field)
    for col in frame.columns:
        values = frame[col]
        if values.dtype == object or pd.api.types.is_string_dtype(values):
            d = grp.create_dataset(
                names[col],
                data=np.array([_h5_text(v) for v in values], dtype=object),
                dtype=h5py.string_dtype("utf-8"),
            )
        elif values.dtype == bool:
            d = grp.create_dataset(names[col], data=values.to_numpy(dtype=np.int8))
        else:
            d = grp.create_dataset(
                names[col], data=values.to_numpy(dtype=float if values.dtype.kind == "f" else np.int64)
            )
        d.attrs["original_name"] = _h5_text(col)
        unit, description = units.get(col, (None, None))
        if unit is not None:
            d.attrs["unit"] = _h5_text(unit)
        if description is not None:
            d.attrs["description"] = _h5_text(description)


def _write_hdf5(h5py, ds, out: Path) -> None:
    cases = ds.cases.sort_values("record_id").reset_index(drop=True)
    features = ds.features.sort_values("record_id").reset_index(drop=True)
    units = column_units(ds)
    n = len(cases)
    samples = ds.samples_per_record
    channel_names = matlab_names(ds.channels, "channels")
    with atomic_path(out, field="-o") as tmp, h5py.File(tmp, "w") as h5:
        h5.attrs["sample_rate_hz"] = ds.sample_rate_hz
        h5.attrs["scenario_hash"] = ds.manifest["scenario_hash"]
        h5.attrs["name"] = _h5_text(ds.manifest["name"])
        index = {rid: i for i, rid in enumerate(cases["record_id"])}
        chans = {}
        for c in ds.manifest["channels"]:
            d = h5.create_dataset(
                f"channels/{channel_names[c['name']]}",
                shape=(n, samples),
                dtype="f4",
                chunks=(1, min(samples, 65536)),
                compression="gzip",
                compression_opts=4,
            )
            d.attrs["unit"] = _h5_text(c["unit"])
            d.attrs["original_name"] = _h5_text(c["name"])
            chans[c["name"]] = d
        for ids, arrays in ds.iter_records():
            rows = [index[r] for r in ids]
            for name, values in arrays.items():
                for row, v in zip(rows, values, strict=True):
                    chans[name][row] = v
        _write_table(h5py, h5.create_group("cases"), cases, units, "cases")
        _write_table(h5py, h5.create_group("features"), features, units, "features")
