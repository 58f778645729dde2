"""Records on disk: the Parquet layout shared by ``cmsim simulate -o`` and the dataset shards.

One row per record: a ``record_id`` string column and one ``list<float32>``
column per channel, zstd-compressed. The file's schema metadata holds
``cmsim.sample_rate_hz``, ``cmsim.units`` (channel -> unit, JSON) and
``cmsim.meta`` (record id -> what produced it, JSON). Files are written to a
temporary name in the same folder and renamed into place, so a reader never
sees a partial file.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from ..dynamics.record import Record
from ..errors import InputError
from .atomic import atomic_path

__all__ = ["write_records", "read_records", "records_bytes", "records_table"]


def records_table(records: list[Record], record_ids: list[str]) -> pa.Table:
    """An Arrow table of records with the same channels and sample rate."""
    if not records:
        raise ValueError("no records to write")
    names = records[0].names
    fs = records[0].sample_rate_hz
    for r in records:
        if r.names != names or r.sample_rate_hz != fs:
            raise ValueError("records of one file must share channels and sample rate")
    columns = {"record_id": pa.array(record_ids, pa.string())}
    for name in names:
        values = [np.asarray(r.channels[name], dtype=np.float32) for r in records]
        flat = pa.array(np.concatenate(values), pa.float32())
        offsets = np.concatenate([[0], np.cumsum([len(v) for v in values])]).astype(np.int32)
        columns[name] = pa.ListArray.from_arrays(pa.array(offsets), flat)
    meta = {
        b"cmsim.sample_rate_hz": str(fs).encode(),
        b"cmsim.units": json.dumps(records[0].units).encode(),
        # what produced each record, without its wall time: the same inputs give the same bytes
        b"cmsim.meta": json.dumps(
            dict(zip(record_ids, ({k: v for k, v in r.meta.items() if k != "wall_s"} for r in records), strict=True)),
            sort_keys=True,
        ).encode(),
    }
    table = pa.table(columns)
    return table.replace_schema_metadata(meta)


def write_records(
    path, records: list[Record], record_ids: list[str] | None = None, row_group_bytes: int = 64 * 2**20
) -> Path:
    """Write records to a Parquet file at ``path`` atomically (a key on object storage: one PUT of the
    finished bytes, :class:`cmsim.io.storage.ObjectPath`); returns the path."""
    from .storage import ObjectPath

    if isinstance(path, ObjectPath):
        path.write_bytes(records_bytes(records, record_ids, row_group_bytes))
        return path
    path = Path(path)
    record_ids = record_ids or [str(i) for i in range(len(records))]
    table = records_table(records, record_ids)
    rows = _row_group_rows(table, row_group_bytes)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise InputError("output", f"folder '{folder}' does not exist")
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, compression="zstd", row_group_size=rows)
    return path


def _row_group_rows(table: pa.Table, row_group_bytes: int) -> int:
    per_row = max(1, table.nbytes // max(1, table.num_rows))
    return max(1, row_group_bytes // per_row)


def records_bytes(
    records: list[Record], record_ids: list[str] | None = None, row_group_bytes: int = 64 * 2**20
) -> bytes:
    """The bytes :func:`write_records` writes to a file for these records (built in memory)."""
    record_ids = record_ids or [str(i) for i in range(len(records))]
    table = records_table(records, record_ids)
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink, compression="zstd", row_group_size=_row_group_rows(table, row_group_bytes))
    return sink.getvalue().to_pybytes()


def read_records(path: str | os.PathLike[str], columns: list[str] | None = None) -> list[Record]:
    """Read every record of a records file (optionally only some channels).

    Parameters
    ----------
    path : str or path-like
        A records Parquet file (``cmsim simulate -o``, or a dataset's shard).
    columns : list of str, optional
        Channels to read; None: all.

    Returns
    -------
    list of Record
        One per row, samples in the unit of ``record.units`` at ``record.sample_rate_hz`` [Hz].

    Raises
    ------
    InputError
        If the file cannot be read, or a channel is not in it.
    """
    try:
        table = pq.read_table(path, columns=None if columns is None else ["record_id", *columns])
    except (OSError, pa.ArrowInvalid) as exc:
        raise InputError("records", f"cannot read '{path}': {exc}") from None
    meta = table.schema.metadata or {}
    fs = float(meta[b"cmsim.sample_rate_hz"])
    units = json.loads(meta[b"cmsim.units"])
    info = json.loads(meta.get(b"cmsim.meta", b"{}"))
    ids = table.column("record_id").to_pylist()
    names = [n for n in table.column_names if n != "record_id"]
    out = []
    for i, rid in enumerate(ids):
        channels = {n: np.asarray(table.column(n)[i].values, dtype=np.float32) for n in names}
        out.append(
            Record(sample_rate_hz=fs, channels=channels, units={n: units[n] for n in names}, meta=info.get(rid, {}))
        )
    return out
