"""The cost of a scenario before anything runs: records, samples, channels, bytes on disk, memory.

:func:`estimate_cost` computes it from the scenario alone, without expanding
the cases (a Latin hypercube of 10^11 records is counted, not drawn);
:func:`check_cost` refuses, before the output directory is touched, a
scenario over what the machine can hold or over the documented defaults that
``cmsim generate --max-records`` / ``--max-bytes`` raise:

- records (points x fault variants x units x repeats) above :data:`DEFAULT_MAX_RECORDS`
  (10^6) or ``--max-records``;
- bytes on disk above :data:`DEFAULT_MAX_BYTES` (100 GiB) or ``--max-bytes``,
  or above the free space of the output folder (its nearest existing parent);
- samples per record above :data:`MAX_SAMPLES_PER_RECORD` (the int32 offsets of
  an Arrow list column);
- memory of the worker processes above the memory available
  (``MemAvailable`` of /proc/meminfo, a cgroup's ``memory.max``, or
  ``os.sysconf``).

Bytes on disk: records x samples x kept channels x
:data:`STORED_BYTES_PER_VALUE`, the cases and features tables being small
beside them: a float32 value took 5.06 bytes in the quickstart's records
shards (26 185 773 bytes for 12 x 18 750 x 23 values: Parquet's dictionary
encoding, tried on the float columns, costs more than zstd gains on noisy
data). Memory of one worker: the process (:data:`PROCESS_BYTES`), the kernel's
block (:data:`RECORD_FIXED_BYTES`), every internal channel and every feature
channel at every sample (:data:`BYTES_PER_CHANNEL_SAMPLE` each, plus the
float64 time), and twice the records shard it holds until it writes it.

Calibration (tracemalloc peak of :func:`~cmsim.engine.case_run.run_case` on the
paper's transmission, 57 internal channels, after a warm-up): 322 bytes per
sample with 4 feature channels and 407 with 20 (records of 1 to 10 s, the
slope between them), that is 5.3 bytes per channel-sample; the model's 5.5
over-estimates both by 6 %. The resident size of a worker after its first
record was 222 MiB.
"""

from __future__ import annotations

import math
import os
import re
import shutil
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from .channels import kept_channels
from .scenario import Scenario

__all__ = [
    "BYTES_PER_CHANNEL_SAMPLE",
    "DEFAULT_MAX_BYTES",
    "DEFAULT_MAX_RECORDS",
    "MAX_SAMPLES_PER_RECORD",
    "STORED_BYTES_PER_VALUE",
    "CostEstimate",
    "available_memory_bytes",
    "check_cost",
    "estimate_cost",
    "parse_bytes",
]

#: records a dataset may have unless --max-records raises it
DEFAULT_MAX_RECORDS = 10**6
#: bytes on disk a dataset may take unless --max-bytes raises it (100 GiB)
DEFAULT_MAX_BYTES = 100 * 2**30
#: samples per record: one channel of a records shard is an Arrow list column with int32 offsets
MAX_SAMPLES_PER_RECORD = 2**31 - 1
#: bytes a kept float32 value takes in a records shard (measured 5.06 on the quickstart, see the module doc)
STORED_BYTES_PER_VALUE = 5.25
#: memory per channel and sample while a record is simulated and its features computed [bytes] (calibrated)
BYTES_PER_CHANNEL_SAMPLE = 5.5
#: memory of a record independent of its length: the kernel's block of 16384 samples and its channels [bytes]
RECORD_FIXED_BYTES = 16 * 2**20
#: resident memory of a worker process with numpy, scipy, pyarrow and the compiled kernels [bytes]
PROCESS_BYTES = 256 * 2**20
#: target size of one records shard, held in memory before it is written (:func:`cmsim.engine.runner.plan_shards`)
#: [bytes]
SHARD_TARGET_BYTES = 128 * 2**20


@dataclass(frozen=True)
class CostEstimate:
    """What a scenario costs (integers are exact, however large)."""

    points: int
    variants: int
    repeats: int
    samples: int  # per record
    channels: int  # kept per record
    internal_channels: int  # simulated per record (every channel the run produces)
    feature_channels: int
    memory_per_worker_bytes: int
    units: int = 1  # of a [population]: every point and variant once per unit

    @property
    def records(self) -> int:
        return self.points * self.variants * self.units * self.repeats

    @property
    def record_bytes(self) -> int:
        """Bytes on disk of one record's kept channels."""
        return math.ceil(self.samples * self.channels * STORED_BYTES_PER_VALUE)

    @property
    def bytes_on_disk(self) -> int:
        return self.records * self.record_bytes

    def describe(self) -> str:
        return (
            f"{_n(self.records)} records ({_n(self.points)} points x {self.variants} fault variants x "
            + (f"{self.units} units x " if self.units > 1 else "")
            + f"{self.repeats} repeats) x"
            f" {_n(self.samples)} samples x {self.channels} channels x "
            f"{STORED_BYTES_PER_VALUE:g} bytes = "
            f"{_n(self.bytes_on_disk)} bytes"
        )


def _n(value: float) -> str:
    return f"{value:.3g}" if value >= 1e6 else f"{value:g}"


def _points(scenario: Scenario) -> int:
    if scenario.degradation.fault is not None:  # every unit's inspections times the other axes
        from .trajectories import trajectory

        section = scenario.degradation
        if section.every_hours is None:  # a fixed count per unit
            inspections = section.units * section.inspections
        else:  # as many as each unit's life holds
            inspections = sum(len(trajectory(scenario.machine, section, u).inspections) for u in range(section.units))
        others = [a for a in scenario.axes if a.name not in ("torque_nm", "speed_rpm")]
        return inspections * math.prod(len(a.values) for a in others)
    if scenario.sweep_mode != "grid":
        return scenario.samples
    return math.prod(len(a.values) for a in scenario.axes)


def estimate_cost(scenario: Scenario, *, records_per_shard: int | None = None) -> CostEstimate:
    """The cost of ``scenario`` (module doc), from its settings alone."""
    samples = round(scenario.duration_s * scenario.sample_rate_hz)
    catalogue = scenario.catalogue
    kept = len(kept_channels(scenario.channels, catalogue))
    features = len(kept_channels(scenario.features["channels"], catalogue))
    internal = len(catalogue.channels) + len(catalogue.pair_channels())
    record_bytes = samples * kept * 4  # float32 in memory
    shard = records_per_shard * record_bytes if records_per_shard else max(SHARD_TARGET_BYTES, record_bytes)
    memory = (
        PROCESS_BYTES
        + RECORD_FIXED_BYTES
        + math.ceil(samples * (BYTES_PER_CHANNEL_SAMPLE * (internal + features) + 8))
        + 2 * shard
    )
    return CostEstimate(
        points=_points(scenario),
        variants=len(scenario.faults) if scenario.degradation.fault is None else 1,
        repeats=scenario.repeats,
        samples=samples,
        channels=kept,
        internal_channels=internal,
        feature_channels=features,
        memory_per_worker_bytes=memory,
        units=max(1, scenario.population.units) if scenario.degradation.fault is None else 1,
    )


def available_memory_bytes() -> int | None:
    """Memory a new process can use [bytes]: MemAvailable (Linux), capped by a cgroup v2 limit; None if unknown."""
    found = None
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                found = int(line.split()[1]) * 1024
                break
    except (OSError, ValueError, IndexError):
        pass
    if found is None:
        try:
            found = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (AttributeError, OSError, ValueError):
            found = None
    try:
        cgroup = Path("/sys/fs/cgroup")
        limit = (cgroup / "memory.max").read_text().strip()
        if limit != "max":
            free = int(limit) - int((cgroup / "memory.current").read_text().strip())
            found = free if found is None else min(found, free)
    except (OSError, ValueError):
        pass
    return found


def _existing_parent(path: Path) -> Path:
    path = Path(os.path.abspath(path))
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def _bytes_already_written(out: Path) -> int:
    """Bytes of the records shards of an earlier run in ``out`` (a resume needs only the rest)."""
    total = 0
    try:
        with os.scandir(out / "records") as entries:
            for entry in entries:
                if entry.is_file(follow_symlinks=False) and entry.name.endswith(".parquet"):
                    total += entry.stat(follow_symlinks=False).st_size
    except OSError:
        return 0
    return total


def _gib(value: int) -> str:
    return f"{value / 2**30:.3g} GiB"


def check_cost(
    scenario: Scenario,
    out,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    records_per_shard: int | None = None,
    max_records: int | None = None,
    max_bytes: int | None = None,
) -> CostEstimate:
    """Refuse (InputError with the estimate) a scenario over the limits of the module doc; return its cost.

    Touches nothing: it reads /proc, the cgroup and the free space of the output folder's nearest
    existing parent.
    """
    cost = estimate_cost(scenario, records_per_shard=records_per_shard)
    max_records = DEFAULT_MAX_RECORDS if max_records is None else max_records
    max_bytes = DEFAULT_MAX_BYTES if max_bytes is None else max_bytes
    if cost.samples > MAX_SAMPLES_PER_RECORD:
        raise InputError(
            "record.duration_s",
            f"{_n(cost.samples)} samples per record; allowed: <= {MAX_SAMPLES_PER_RECORD} "
            "(an Arrow list column of float32)",
        )
    if cost.records > max_records or cost.bytes_on_disk > max_bytes:
        raise InputError(
            "sweep",
            f"{cost.describe()}; allowed: {_n(max_records)} records (--max-records) and {_n(max_bytes)} bytes "
            f"(--max-bytes); raise them to --max-records >= {cost.records} --max-bytes >= {cost.bytes_on_disk}",
        )
    memory = available_memory_bytes()
    if memory is not None:
        parallel = 1 if scheduler else max(1, min(workers or os.cpu_count() or 1, cost.records))
        need = parallel * cost.memory_per_worker_bytes
        if need > memory:
            per = cost.memory_per_worker_bytes
            hint = (
                f"; allowed: --workers {memory // per}"
                if memory >= per
                else "; allowed: a shorter record.duration_s or fewer channels"
            )
            raise InputError(
                "record.duration_s" if memory < per else "--workers",
                f"{parallel} worker(s) x {_gib(per)} (a record of {_n(cost.samples)} samples x "
                f"{cost.internal_channels + cost.feature_channels} internal and feature channels, and its shard) = "
                f"{_gib(need)}; the machine has {_gib(memory)} available{hint}",
            )
    from ..io.storage import ObjectPath

    if isinstance(out, ObjectPath):
        return cost  # object storage: no free space to read
    root = Path(out)
    parent = _existing_parent(root)
    try:
        free = shutil.disk_usage(parent).free
    except OSError:
        free = None
    if free is not None:
        need = cost.bytes_on_disk - _bytes_already_written(root)
        if need > free:
            raise InputError("-o", f"{cost.describe()}; {_gib(free)} free at '{parent}'; allowed: a smaller dataset")
    return cost


_SIZE = re.compile(r"\s*([0-9]+(?:\.[0-9]*)?(?:[eE][+-]?[0-9]+)?)\s*([kKmMgGtTpP]?)(i?[bB])?\s*")
_UNITS = {"": 1, "k": 2**10, "m": 2**20, "g": 2**30, "t": 2**40, "p": 2**50}


def parse_bytes(text: str, field: str = "--max-bytes") -> int:
    """A size in bytes from '500000', '1e12', '200G', '1.5TiB' (K, M, G, T, P: powers of 1024)."""
    match = _SIZE.fullmatch(str(text))
    if match is None:
        raise InputError(field, f"'{str(text)[:40]}' is not a size; allowed: bytes, or a number with K, M, G, T or P")
    value = float(match.group(1)) * _UNITS[match.group(2).lower()]
    if not math.isfinite(value) or value < 1:
        raise InputError(field, f"'{str(text)[:40]}' is not allowed; allowed: a size of at least 1 byte")
    return int(value)
