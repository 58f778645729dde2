"""Exports of one file per record into a folder: MATLAB v7.3 ``.mat`` files and WAV audio.

The folder is written whole or not at all: the files go into a hidden
temporary folder beside it (``.<name>.XXXXXXXX.tmp``) that is renamed onto the
target when every file is written. The target may be a new folder, an empty
one, or an earlier export of cmsim (it holds :data:`MARKER`, which lists its
files, and nothing else); an earlier export is replaced by two renames, so a
reader sees the old folder or the new one, then its listed files are removed.
Any other existing folder is refused. Each folder holds ``index.csv``: one row
per record with its file, its labels and, for WAV, the scale. A temporary
folder that a killed export left beside the target is removed by the next
export to that target once older than :data:`STALE_S`, if it holds only the
files an export writes.

``.mat`` (:func:`export_mat`): one file per record named ``<record_id>.mat``,
an HDF5 file with MATLAB's 512-byte header (``MATLAB 7.3 MAT-file``, version
0x0200, ``IM``) and the ``MATLAB_class`` attributes MATLAB's ``load`` and
``matfile`` read. Its variables: every channel as a single-precision column
(samples x 1), ``sample_rate_hz`` (double), every column of cases.parquet and
the record's row of features.parquet as a scalar (double, int64, logical) or a
char row; names are MATLAB-safe (:mod:`cmsim.engine.matnames`) with the
original in the attribute ``original_name`` and the unit in ``unit``. These
are the data and condition variables of a ``fileEnsembleDatastore`` of the
Predictive Maintenance Toolbox.

``.wav`` (:func:`export_wav`): one channel of every record as a mono 32-bit
float WAV ``<record_id>.wav`` at the dataset's sample rate. Samples are the
channel's values divided by one scale per export, the channel's largest
absolute value over all records (so every file lies in [-1, 1] and loudness
compares between records): value [channel unit] = sample x scale.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from ..io.atomic import DIRECTORY_MODE, FILE_MODE
from .export import column_units
from .matnames import matlab_names
from .reader import load_dataset

__all__ = ["MARKER", "MAT_HEADER_BYTES", "STALE_S", "export_mat", "export_wav", "mat_header"]

#: the file naming an export folder cmsim wrote, and listing its files
MARKER = ".cmsim-export"
#: size of the MATLAB header (the HDF5 userblock) of a v7.3 .mat file [bytes]
MAT_HEADER_BYTES = 512
#: age [s] after which a temporary folder of a killed export may be removed (an export under way is younger)
STALE_S = 3600.0
_WRITTEN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,199}\.(mat|wav)|index\.csv|\.cmsim-export")
_PLAIN_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,199}")
_FIELDS_WITH_INDEX = ("record_id", "fault_type", "fault_location", "fault_severity", "torque_nm", "speed_rpm", "split")


def mat_header(created: float | None = None) -> bytes:
    """The first 128 bytes of a MATLAB v7.3 MAT-file: 116 bytes of text, 8 of subsystem offset, the
    version 0x0200 and the endian indicator ``IM`` (MathWorks, MAT-File Format, 2013, p. 1-6/1-7)."""
    stamp = time.strftime("%a %b %d %H:%M:%S %Y", time.gmtime(created))
    text = f"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: {stamp} HDF5 schema 1.00 ."
    return text.encode("ascii").ljust(116, b" ") + b" " * 8 + b"\x00\x02" + b"IM"


# -- the folder -------------------------------------------------------------------------------------------------


def _listed(folder: Path) -> list[str] | None:
    """The files an earlier export listed in its marker, or None if ``folder`` is no export of cmsim."""
    marker = folder / MARKER
    if not marker.is_file() or marker.is_symlink():
        return None
    try:
        files = json.loads(marker.read_text())["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if not isinstance(files, list) or not all(isinstance(f, str) and _PLAIN_ID.fullmatch(f) for f in files):
        return None
    present = {p.name for p in folder.iterdir()}
    return files if present <= {*files, MARKER} else None


def _only_written(folder: Path) -> bool:
    """True if ``folder`` holds nothing but regular files of the names an export writes."""
    try:
        return all(e.is_file(follow_symlinks=False) and _WRITTEN.fullmatch(e.name) for e in os.scandir(folder))
    except OSError:
        return False


def _remove_stale(out: Path, now: float | None = None) -> None:
    """Remove the temporary folders (``.<name>.XXXXXXXX.tmp``, ``.old``) a killed export to ``out`` left."""
    now = time.time() if now is None else now
    pattern = re.compile(re.escape(f".{out.name}.") + r"[A-Za-z0-9_]{8}\.(tmp|old)")
    for entry in os.scandir(out.parent):
        if not pattern.fullmatch(entry.name) or not entry.is_dir(follow_symlinks=False):
            continue
        if now - entry.stat(follow_symlinks=False).st_mtime <= STALE_S:
            continue
        folder = Path(entry.path)
        if entry.name.endswith(".old"):  # an earlier export moved aside, not yet removed
            if os.listdir(folder) != ["export"] or not _only_written(folder / "export"):
                continue
            parts = [folder / "export", folder]
        elif _only_written(folder):
            parts = [folder]
        else:
            continue
        for part in parts:
            for name in os.listdir(part):
                if (part / name).is_file():
                    (part / name).unlink()
            part.rmdir()


def _check_target(out: Path, dataset: Path, field: str) -> None:
    target, root = Path(os.path.realpath(out)), Path(os.path.realpath(dataset))
    if target == root or root in target.parents or target in root.parents:
        raise InputError(field, f"'{out}' is inside the dataset directory or holds it; allowed: a folder outside it")
    if not out.parent.is_dir():
        raise InputError(field, f"folder '{out.parent}' does not exist")
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        raise InputError(field, f"'{out}' exists and is no folder; allowed: a new folder, an empty one or an export")
    if out.is_dir() and any(out.iterdir()) and _listed(out) is None:
        raise InputError(
            field,
            f"folder '{out}' holds files cmsim did not write; allowed: a new folder, an empty one, or an earlier "
            "export of cmsim",
        )


def _commit(tmp: Path, out: Path) -> None:
    """Put the finished folder ``tmp`` at ``out``: a rename, or two when an earlier export is replaced."""
    os.chmod(tmp, DIRECTORY_MODE)
    if out.is_dir() and any(out.iterdir()):
        listed = _listed(out)
        if listed is None:  # changed since it was checked
            raise InputError("-o", f"folder '{out}' holds files cmsim did not write")
        old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
        os.rename(out, old / "export")
        try:
            os.rename(tmp, out)
        except OSError:
            os.rename(old / "export", out)
            old.rmdir()
            raise
        for name in [*listed, MARKER]:
            (old / "export" / name).unlink(missing_ok=True)
        (old / "export").rmdir()
        old.rmdir()
    else:
        os.replace(tmp, out)  # onto a missing or an empty folder


def _export_folder(ds, out, field: str, write) -> Path:
    """Run ``write(folder) -> (files, index rows, extra marker fields)`` into a temporary folder, then commit."""
    out = Path(out)
    _check_target(out, ds.path, field)
    _remove_stale(out)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent))
    try:
        files, rows, extra = write(tmp)
        index = pd.DataFrame(rows)
        index.to_csv(tmp / "index.csv", index=False)
        files = [*files, "index.csv"]
        marker = {
            "files": files,
            "dataset": str(ds.manifest["name"]),
            "scenario_hash": ds.manifest["scenario_hash"],
            **extra,
        }
        (tmp / MARKER).write_text(json.dumps(marker, indent=1, sort_keys=True))
        for name in [*files, MARKER]:
            os.chmod(tmp / name, FILE_MODE)
        _commit(tmp, out)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    return out


def _record_files(cases: pd.DataFrame, ext: str) -> list[str]:
    ids = [str(r) for r in cases["record_id"]]
    if all(_PLAIN_ID.fullmatch(r) for r in ids) and len(set(ids)) == len(ids):
        return [f"{r}{ext}" for r in ids]
    return [f"record-{i:06d}{ext}" for i in range(len(ids))]


def _index_rows(cases: pd.DataFrame, files: list[str]) -> list[dict]:
    cols = [c for c in _FIELDS_WITH_INDEX if c in cases.columns]
    return [{"file": f, **{c: row[c] for c in cols}} for f, (_, row) in zip(files, cases.iterrows(), strict=True)]


# -- MATLAB ------------------------------------------------------------------------------------------------------


def _mat_class(d, name: str) -> None:
    d.attrs.create("MATLAB_class", np.bytes_(name))


def _mat_scalar(h5, name: str, value, unit, original: str) -> None:
    if isinstance(value, bool | np.bool_):
        d = h5.create_dataset(name, data=np.array([[np.uint8(value)]]))
        _mat_class(d, "logical")
        d.attrs.create("MATLAB_int_decode", np.int32(1))
    elif isinstance(value, int | np.integer):
        d = h5.create_dataset(name, data=np.array([[value]], dtype=np.int64))
        _mat_class(d, "int64")
    elif isinstance(value, float | np.floating):
        d = h5.create_dataset(name, data=np.array([[value]], dtype=np.float64))
        _mat_class(d, "double")
    else:
        text = "" if value is None or (isinstance(value, float) and np.isnan(value)) else str(value)
        codes = np.frombuffer(text.encode("utf-16-le", "surrogatepass"), dtype="<u2")
        if codes.size == 0:  # MATLAB's empty char: the dimensions, flagged empty
            d = h5.create_dataset(name, data=np.array([0, 0], dtype=np.uint64))
            d.attrs.create("MATLAB_empty", np.uint8(1))
        else:  # a 1 x n char row is stored n x 1 (MATLAB is column-major)
            d = h5.create_dataset(name, data=codes.reshape(-1, 1))
        _mat_class(d, "char")
        d.attrs.create("MATLAB_int_decode", np.int32(2))
    d.attrs["original_name"] = original
    if unit is not None:
        d.attrs["unit"] = unit


def _write_mat(h5py, path: Path, variables: dict, channels: dict, units: dict, chan_units: dict) -> None:
    with h5py.File(path, "w", userblock_size=MAT_HEADER_BYTES, libver="earliest") as h5:
        for original, (name, values) in channels.items():
            column = np.ascontiguousarray(values, dtype=np.float32).reshape(1, -1)  # samples x 1 in MATLAB
            d = h5.create_dataset(name, data=column, chunks=(1, min(column.shape[1], 65536)), compression="gzip")
            _mat_class(d, "single")
            d.attrs["original_name"] = original
            d.attrs["unit"] = chan_units[original]
        for original, (name, value) in variables.items():
            _mat_scalar(h5, name, value, units.get(original, (None, None))[0], original)
    with open(path, "r+b") as fh:
        fh.write(mat_header())


def _python_value(v):
    return v.item() if isinstance(v, np.generic) else v


def export_mat(path, out, channels: list[str] | None = None) -> Path:
    """One MATLAB v7.3 ``.mat`` file per record into the folder ``out`` (module docstring).

    ``path`` is a dataset directory or an open :class:`~cmsim.engine.reader.Dataset`; ``channels``
    defaults to all of the dataset's.
    """
    import h5py

    ds = load_dataset(path)
    chans = list(channels) if channels else ds.channels
    cases = ds.cases.sort_values("record_id").reset_index(drop=True)
    features = ds.features.set_index("record_id")
    extra_cols = [c for c in features.columns if c not in cases.columns]
    units = column_units(ds)
    names = matlab_names(["sample_rate_hz", *chans, *cases.columns, *extra_cols], "variables")
    files = _record_files(cases, ".mat")
    by_id = dict(zip(cases["record_id"], zip(files, range(len(files)), strict=True), strict=True))

    def write(folder: Path):
        for ids, arrays in ds.iter_records(chans):
            for j, rid in enumerate(ids):
                name, i = by_id[rid]
                row = cases.iloc[i]
                variables = {"sample_rate_hz": (names["sample_rate_hz"], ds.sample_rate_hz)}
                variables.update({c: (names[c], _python_value(row[c])) for c in cases.columns})
                variables.update({c: (names[c], _python_value(features.at[rid, c])) for c in extra_cols})
                data = {c: (names[c], arrays[c][j]) for c in chans}
                _write_mat(h5py, folder / name, variables, data, units, ds.units)
        extra = {"format": "mat", "variables": {m: o for o, m in names.items()}}
        return files, _index_rows(cases, files), extra

    return _export_folder(ds, out, "-o", write)


# -- audio -------------------------------------------------------------------------------------------------------


def export_wav(path, out, channel: str | None = None) -> tuple[Path, float]:
    """One mono 32-bit float WAV per record of ``channel`` into the folder ``out`` (module docstring).

    Returns (folder, scale): value [channel unit] = sample x scale. ``channel`` defaults to the
    dataset's first channel.
    """
    from scipy.io import wavfile

    ds = load_dataset(path)
    channel = channel or ds.channels[0]
    rate = ds.sample_rate_hz
    if rate != round(rate) or not 1 <= rate < 2**32:
        raise InputError("--to", f"sample rate {rate:g} Hz is no whole number of hertz; WAV needs one")
    peak = 0.0
    for _, arrays in ds.iter_records([channel]):  # a first pass for the scale, one shard in memory at a time
        if arrays[channel].size:
            peak = max(peak, float(np.max(np.abs(arrays[channel]))))
    if not np.isfinite(peak):
        raise InputError("--channel", f"'{channel}' holds values that are not finite; WAV needs finite ones")
    scale = peak if peak > 0 else 1.0
    cases = ds.cases.sort_values("record_id").reset_index(drop=True)
    files = _record_files(cases, ".wav")
    by_id = dict(zip(cases["record_id"], files, strict=True))

    def write(folder: Path):
        for ids, arrays in ds.iter_records([channel]):
            for rid, v in zip(ids, arrays[channel], strict=True):
                wavfile.write(folder / by_id[rid], int(round(rate)), (v / scale).astype(np.float32))
        rows = _index_rows(cases, files)
        for r in rows:
            r["scale"] = scale
            r["unit"] = ds.units[channel]
        extra = {"format": "wav", "channel": channel, "unit": ds.units[channel], "scale": scale}
        return files, rows, extra

    return _export_folder(ds, out, "-o", write), scale
