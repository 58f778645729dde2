"""The checked reader: the one way every reading command (and library user) opens a dataset.

:func:`load_dataset` runs :func:`~cmsim.engine.integrity.inspect_dataset` first:
the manifest's schema and scenario, cases.parquet and features.parquet
(hashed, then parsed from the hashed bytes), the SHA-256, footer, metadata and
record ids of every records shard, and that the directory holds nothing
foreign. A dataset with any problem is refused with
:class:`~cmsim.errors.DamagedDataset` (the first problem; ``cmsim verify``
lists them all). When records are then read, each shard is hashed again
before its bytes are used, and every record must hold the manifest's number
of finite samples.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import DamagedDataset, InputError
from ..io.plainfile import FileProblem, read_plain_file, sha256_bytes
from .integrity import channel_values, inspect_dataset

__all__ = ["Dataset", "load_dataset"]


@dataclass(frozen=True, eq=False)
class Dataset:
    """A dataset directory opened for reading, checked against its manifest (see :func:`load_dataset`)."""

    path: Path
    manifest: dict
    checked_cases: pd.DataFrame = field(repr=False)
    checked_features: pd.DataFrame = field(repr=False)
    #: shard path -> its record ids, as checked at open
    shard_ids: dict = field(repr=False, default_factory=dict)

    @property
    def cases(self) -> pd.DataFrame:
        """cases.parquet (a copy of the frame read and checked at open)."""
        return self.checked_cases.copy()

    @property
    def features(self) -> pd.DataFrame:
        """features.parquet (a copy of the frame read and checked at open)."""
        return self.checked_features.copy()

    @property
    def channels(self) -> list[str]:
        return [c["name"] for c in self.manifest["channels"]]

    @property
    def units(self) -> dict[str, str]:
        return {c["name"]: c["unit"] for c in self.manifest["channels"]}

    @property
    def sample_rate_hz(self) -> float:
        return float(self.manifest["sample_rate_hz"])

    @property
    def samples_per_record(self) -> int:
        return int(self.manifest["samples_per_record"])

    def shard_paths(self) -> list[Path]:
        return [self.path / s["path"] for s in self.manifest["shards"]]

    def _damaged(self, problem: str) -> DamagedDataset:
        return DamagedDataset(str(self.path), problem)

    def iter_records(self, channels: list[str] | None = None) -> Iterator[tuple[list[str], dict[str, np.ndarray]]]:
        """(record_ids, {channel: array (rows, samples) float32}) for each shard in turn.

        Each shard's bytes are hashed against the manifest before they are parsed.
        """
        cols = list(channels) if channels else self.channels
        for c in cols:
            if c not in self.channels:
                from ..errors import did_you_mean

                raise InputError("channel", f"'{c}' is not in the dataset{did_you_mean(c, self.channels)}")
        for entry in self.manifest["shards"]:
            rel = entry["path"]
            try:
                data = read_plain_file(self.path / rel)
            except FileProblem as exc:
                raise self._damaged(f"{rel}: {exc}") from None
            if sha256_bytes(data) != entry["sha256"]:
                raise self._damaged(f"{rel}: SHA-256 differs from the manifest (changed since the dataset was opened)")
            try:
                table = pq.read_table(pa.BufferReader(data), columns=["record_id", *cols])
                ids = table.column("record_id").to_pylist()
            except Exception as exc:  # noqa: BLE001 - the bytes hashed right; any parse failure is still damage
                raise self._damaged(f"{rel}: unreadable as Parquet ({' '.join(str(exc).split())[:160]})") from None
            if ids != self.shard_ids.get(rel):
                raise self._damaged(f"{rel}: record ids differ from those checked at open")
            arrays = {}
            for c in cols:
                try:
                    arrays[c] = channel_values(table.column(c), len(ids), self.samples_per_record)
                except ValueError as exc:
                    raise self._damaged(f"{rel}: channel '{c}' {exc}") from None
            yield ids, arrays

    def channel(self, name: str) -> tuple[list[str], np.ndarray]:
        """All records of one channel: (record ids, array (records, samples) float32)."""
        ids, parts = [], []
        for rid, arrays in self.iter_records([name]):
            ids.extend(rid)
            parts.append(arrays[name])
        return ids, np.concatenate(parts) if parts else np.empty((0, self.samples_per_record), np.float32)


def load_dataset(path: str | os.PathLike[str] | Dataset, storage_options: dict | None = None) -> Dataset:
    """Open a dataset directory for reading, after checking every file against its manifest.

    The checks are those of the module doc (:func:`~cmsim.engine.integrity.inspect_dataset`);
    each records shard is hashed again when its records are read.

    Parameters
    ----------
    path : str, path-like or Dataset
        The dataset directory written by :func:`cmsim.generate`, local or an
        fsspec URL (``s3://bucket/prefix``, read through fsspec); a
        :class:`Dataset` is returned as it is.
    storage_options : dict, optional
        Options of the URL's file system (endpoint, credentials); None: those
        of the environment variable ``CMSIM_STORAGE_OPTIONS`` (JSON), else the
        file system's own environment (``AWS_*`` for S3).

    Returns
    -------
    Dataset
        The checked dataset: ``manifest``, ``cases`` and ``features``
        (pandas DataFrames; operating-point columns in SI units named with
        their unit, e.g. ``torque_nm`` [N m], ``speed_rpm`` [rpm]),
        ``channels`` and their ``units``, ``sample_rate_hz`` [Hz],
        ``samples_per_record``, and the readers :meth:`Dataset.channel` and
        :meth:`Dataset.iter_records` (float32 samples in the channel's unit).

    Raises
    ------
    InputError
        If ``path`` is no dataset (not a directory, no manifest.json).
    DamagedDataset
        If any file does not match the manifest (the first problem;
        ``cmsim verify`` lists them all).

    References
    ----------
    .. [1] FIPS PUB 180-4, *Secure Hash Standard*, NIST 2015 (SHA-256),
       doi:10.6028/NIST.FIPS.180-4.

    Examples
    --------
    >>> import cmsim
    >>> dataset = cmsim.load_dataset("datasets/quickstart")  # doctest: +SKIP
    >>> dataset.sample_rate_hz, dataset.units["accel_1b1_m_s2"]  # doctest: +SKIP
    (75000.0, 'm/s^2')
    >>> cmsim.load_dataset("no/such/dataset")
    Traceback (most recent call last):
    ...
    cmsim.errors.InputError: dataset: 'no/such/dataset' is not a directory; allowed: a dataset directory
    """
    if isinstance(path, Dataset):
        return path
    found = inspect_dataset(path, decode_records=False, storage_options=storage_options)
    if found.problems:
        raise DamagedDataset(str(path), found.problems[0])
    return Dataset(found.root, found.manifest, found.cases, found.features, found.shard_ids)
