"""Dataset generation: cases in shards, run in-process, in a process pool, or on a Dask cluster; resumable.

Shards are fixed by the sorted case list (``shard_size`` records each), so
their content does not depend on the worker count or on the order they finish
in. Each task runs its shard's cases, writes the records shard and its feature
rows itself and returns only a journal entry (ids, rows, hash). A finished
shard whose files check out is skipped on the next run (resume); the final
cases, features and manifest are written once all shards are done.

Everything that can be refused (the cases, the scheduler address) is checked
before the output directory is touched; the directory is then claimed
(:mod:`cmsim.io.ownership`: cmsim writes and removes only its own files). A run
refused later (a failing case without ``keep_going``) removes what it wrote in a
directory it found empty; an interrupted or killed run keeps its finished
shards for the resume. Pool workers die with their driver
(:mod:`cmsim.engine.worker_pool`). With several workers the mesh tables the
cases lack are built first, each once, over the workers (:func:`build_tables`).
"""

from __future__ import annotations

import functools
import json
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from ..dynamics.options import RunOptions
from ..errors import EnvironmentFailure, InputError
from ..io import layout
from ..io.atomic import atomic_write_bytes
from ..io.dataset import finalize_dataset, read_journal, shard_payload, write_journal, write_shard
from ..io.mesh_tables import TABLE_VERSIONS, table_workers
from ..io.ownership import claim_directory, release_claim
from ..io.plainfile import sha256_bytes
from ..io.storage import ObjectPath, as_location, claim_store, release_store_claim
from ..validation import field_default
from .case_run import (
    feature_channels,
    feature_meshes,
    feature_options,
    recorded_speed_rpm,
    reference_frequencies,
    run_case,
    tsa_enabled,
)
from .cases import Case, expand_cases
from .cost import SHARD_TARGET_BYTES, check_cost
from .faults import fault_labels
from .scenario import Scenario
from .worker_pool import run_tasks

__all__ = ["GenerateResult", "generate", "plan_shards", "cases_frame"]

#: how long to wait for a Dask scheduler to answer [s]
SCHEDULER_TIMEOUT_S = 10.0


@dataclass(frozen=True)
class GenerateResult:
    path: Path
    records: int
    shards: int
    skipped_shards: int
    failures: list


def plan_shards(
    scenario: Scenario, cases: list[Case], channels: int, records_per_shard: int | None = None
) -> list[list[Case]]:
    """Consecutive groups of the sorted cases: at most about SHARD_TARGET_BYTES each, and at least eight
    shards when there are enough cases (so that workers share small datasets too). The layout
    depends on the scenario only, never on the number of workers."""
    samples = int(round(scenario.duration_s * scenario.sample_rate_hz))
    per_record = max(1, channels * samples * 4)
    size = records_per_shard or max(1, min(256, SHARD_TARGET_BYTES // per_record, -(-len(cases) // 8)))
    return [cases[i : i + size] for i in range(0, len(cases), size)]


def cases_frame(scenario: Scenario, cases: list[Case]) -> pd.DataFrame:
    """cases.parquet: ids, split, labels, operating point, reference frequencies, seeds."""
    from ..dynamics.profiles import profile_labels

    mesh_model = scenario.model.get("mesh_model", field_default(RunOptions, "mesh_model"))
    if scenario.train is None:
        t = scenario.transmission

        def first_mesh_torque(p):
            return p["torque_nm"] * t.gear1.teeth / t.gear2.teeth

    else:
        from ..dynamics.trains import mesh_torque_factors

        factor = mesh_torque_factors(scenario.train)[scenario.train.meshes[0].name]

        def first_mesh_torque(p):
            return p["torque_nm"] * factor

    rows = []
    unit_columns = _unit_columns(scenario)
    for c in cases:
        p = c.params
        row = {
            "record_id": c.record_id,
            "case_id": c.case_id,
            "group_id": c.group_id,
            "repeat": c.repeat,
            "split": c.split,
            **fault_labels(p["fault"], scenario.machine),
            "torque_nm": p["torque_nm"],
            "speed_rpm": p["speed_rpm"],
            "friction": p["friction"],
            "cage_slip": p["cage_slip"],
            "cage_slip_mean": p["cage_slip_mean"],
            # the torque of the mesh table: the option's, or the load's on gear 1 (0: no single
            # table: the original model, or tables across a torque profile); a train's first mesh
            "mesh_torque_nm": p["mesh_torque_nm"]
            if p["mesh_torque_nm"] is not None
            else (0.0 if mesh_model == "original" or "torque_nm" in scenario.profiles else first_mesh_torque(p)),
            "mesh_model": mesh_model,
            **profile_labels(scenario.profiles.get("torque_nm"), "torque"),
            **profile_labels(scenario.profiles.get("speed_rpm"), "speed"),
            **drive_labels(scenario),
            **reference_frequencies(scenario.view, {**p, "speed_rpm": recorded_speed_rpm(scenario, p)}),
            **({"unit_id": c.unit} if c.unit is not None else {}),
            **unit_columns(c.unit),
            **p.get("life", {}),
            "root_seed": scenario.seed,
            "case_uid": str(c.case_uid),
        }
        rows.append(row)
    return pd.DataFrame(rows)


def _unit_columns(scenario: Scenario):
    """unit -> its columns (``unit_id`` and what was drawn: :func:`cmsim.population.units.unit_labels`),
    each unit drawn once; nothing without [population]."""

    from ..population.units import draw_unit, unit_labels

    spec = scenario.population.spec
    if spec is None:
        return lambda unit: {}

    @functools.cache
    def columns(unit: int) -> dict:
        return unit_labels(scenario.machine, draw_unit(scenario.machine, spec, unit))

    return columns


def population_manifest(scenario: Scenario) -> dict | None:
    """The distributions a population's units came from (the manifest's ``population``), or None."""
    from ..population.units import distributions

    spec = scenario.population.spec
    return None if spec is None else distributions(spec)


def drive_labels(scenario: Scenario) -> dict:
    """The drive's and the load law's kinds (``drive``: induction_motor, dc_motor; ``load_law``: constant,
    fan, viscous) where the scenario gives [input] or [load]; nothing otherwise."""
    labels = {}
    if scenario.drive.motor is not None:
        labels["drive"] = scenario.drive.motor.kind
    if scenario.drive.load_law is not None:
        labels["load_law"] = scenario.drive.load_law.kind
    return labels


def run_shard(scenario: Scenario, root, index: int, cases: list[Case], keep_going: bool) -> dict:
    """Run the cases of one shard, write it and its journal; return the journal entry (runs in workers).

    ``root``: the dataset folder (a path string) or prefix (:class:`cmsim.io.storage.ObjectPath`).
    A case that fails on its input is reported in the entry (InputError); a failing machine (a file that
    cannot be written, no memory) raises :class:`EnvironmentFailure` naming the case or the shard and the file.
    """
    out = as_location(root)
    ran = _run_cases(scenario, index, cases, keep_going)
    if "failed" in ran:
        return ran
    try:
        entry = write_shard(out, index, ran["records"], ran["ids"], ran["feature_rows"])
        entry.update(_entry_facts(ran))
        write_journal(out, index, entry)
    except (EnvironmentFailure, OSError, MemoryError) as exc:
        raise EnvironmentFailure(_shard_label(index, cases), _machine_failure(exc)) from None
    return entry


def collect_shard(scenario: Scenario, index: int, cases: list[Case], keep_going: bool) -> dict:
    """Run the cases of one shard and return its journal entry with the bytes of its files, written by
    the caller (:func:`commit_collected`); runs on a worker that cannot see the output folder.

    The entry's ``"bytes"`` maps the files' relative paths to the bytes :func:`run_shard` would write there.
    """
    ran = _run_cases(scenario, index, cases, keep_going)
    if "failed" in ran:
        return ran
    try:
        files = shard_payload(index, ran["records"], ran["ids"], ran["feature_rows"])
    except (EnvironmentFailure, OSError, MemoryError) as exc:
        raise EnvironmentFailure(_shard_label(index, cases), _machine_failure(exc)) from None
    shard = files.get(layout.shard_name(index))
    entry = {
        "shard": index,
        "path": layout.shard_name(index),
        "record_ids": ran["ids"],
        "rows": len(ran["records"]),
        "sha256": None if shard is None else sha256_bytes(shard),
        **_entry_facts(ran),
    }
    return {**entry, "bytes": files}


def commit_collected(root, entry: dict) -> dict:
    """Write a collected shard's files (:func:`collect_shard`) under ``root``, then its journal entry; return
    the entry without its bytes. The shard's bytes must hash to the entry's SHA-256."""
    files = entry.pop("bytes")
    shard = files.get(entry["path"])
    if (shard is None) != (entry["sha256"] is None) or (shard is not None and sha256_bytes(shard) != entry["sha256"]):
        raise EnvironmentFailure(f"shard {entry['shard']}", "the bytes received from the worker do not hash as sent")
    for rel in sorted(files):
        atomic_write_bytes(root / rel, files[rel])
    write_journal(root, entry["shard"], entry)
    return entry


def _entry_facts(ran: dict) -> dict:
    records = ran["records"]
    return {
        "failures": ran["failures"],
        "channels": ran["channels"],
        "units": ran["units"],
        "samples": records[0].samples if records else None,
        "table_versions": TABLE_VERSIONS,
    }


def _run_cases(scenario: Scenario, index: int, cases: list[Case], keep_going: bool) -> dict:
    """The records, ids, feature rows, failures, channels and units of a shard's cases; or
    ``{"shard", "failed"}`` for a case failing on its input without ``keep_going``."""
    records, ids, feature_rows, failures = [], [], [], []
    channels, units = None, None
    for case in cases:
        try:
            record, features = run_case(scenario, case)
        except InputError as exc:
            failure = {"record_id": case.record_id, "params": _plain(case.params), "error": str(exc)}
            if not keep_going:
                return {"shard": index, "failed": failure}
            failures.append(failure)
            continue
        except (EnvironmentFailure, OSError, MemoryError) as exc:
            raise EnvironmentFailure(f"case {case.record_id}", _machine_failure(exc)) from None
        records.append(record)
        ids.append(case.record_id)
        feature_rows.append({"record_id": case.record_id, **features})
        channels, units = record.names, record.units
    return {
        "records": records,
        "ids": ids,
        "feature_rows": feature_rows,
        "failures": failures,
        "channels": channels,
        "units": units,
    }


def _shard_label(index: int, cases: list[Case]) -> str:
    """``shard 3 (cases a, b)`` or, for more than three cases, ``shard 3 (cases a ... z, 12 records)``."""
    ids = [c.record_id for c in cases]
    listed = ", ".join(ids) if len(ids) <= 3 else f"{ids[0]} ... {ids[-1]}, {len(ids)} records"
    return f"shard {index} (cases {listed})"


def _machine_failure(exc: BaseException) -> str:
    """One line for a failure of the machine: the file and the reason."""
    if isinstance(exc, EnvironmentFailure):
        return exc.reason
    if isinstance(exc, MemoryError):
        return "out of memory"
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"cannot use '{exc.filename}': {exc.strerror or exc}"
    return " ".join(str(exc).split()) or type(exc).__name__


def _plain(params: dict) -> dict:
    return json.loads(json.dumps(params))


def _progress(total: int, label: str):
    """A click progress bar on a terminal; nothing in a pipe."""
    import click

    if not sys.stderr.isatty():
        return None
    bar = click.progressbar(length=total, label=label, file=sys.stderr, show_eta=True, show_pos=True)
    bar.__enter__()
    return bar


def generate(
    scenario: Scenario,
    out: str | os.PathLike[str],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    force: bool = False,
    keep_going: bool = False,
    progress: bool = True,
    records_per_shard: int | None = None,
    on_shard: Callable[[dict], None] | None = None,
    max_records: int | None = None,
    max_bytes: int | None = None,
    storage_options: dict | None = None,
    collect: bool = False,
) -> GenerateResult:
    """Generate (or resume) the labelled dataset of ``scenario`` in the directory ``out``.

    Every case of the scenario's sweep (operating point, fault, repeat) is
    simulated (:func:`cmsim.dynamics.simulate.simulate`), turned into housing
    signals and features, and written to records shards, ``cases.parquet``,
    ``features.parquet`` and ``manifest.json``. A directory holding part of the
    same scenario's dataset is resumed: finished shards are kept.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario (:func:`cmsim.load_scenario`).
    out : str or path-like
        The dataset directory; created if missing, else it must be empty, hold
        this scenario's dataset (a resume) or ``force`` must be given. An
        fsspec URL (``s3://bucket/prefix``, ``gs://``, ``abfs://``) writes the
        dataset to object storage (:mod:`cmsim.io.storage`).
    workers : int, optional
        Worker processes; None: the number of CPUs, 1: in-process.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``) to run the shards on
        instead of local processes; needs the ``dask`` extra.
    force : bool
        Replace a dataset of another scenario in ``out`` (cmsim's own files only).
    keep_going : bool
        Record a failing case in the manifest and go on, instead of stopping.
    progress : bool
        Show a progress bar on a terminal.
    records_per_shard : int, optional
        Records per shard; None: about 128 MiB per shard. Part of the
        dataset's layout: a resume must use the same value.
    on_shard : callable, optional
        Called with each finished shard's journal entry (a dict).
    max_records, max_bytes : int, optional
        Raise the limits of the cost check [records], [bytes on disk]
        (:mod:`cmsim.engine.cost`).
    storage_options : dict, optional
        Options of the URL's file system (endpoint, credentials); None: those
        of ``CMSIM_STORAGE_OPTIONS`` (JSON), else the file system's environment.
    collect : bool
        With ``scheduler``: the workers return each shard's bytes and this
        process writes them (a local ``out`` that the workers cannot see).

    Returns
    -------
    GenerateResult
        The dataset's path, the numbers of records written, of shards and of
        shards skipped by a resume, and the failed cases (with ``keep_going``).

    Raises
    ------
    InputError
        Bad input, refused before the directory is touched where it can be: a
        sweep with no case, a dataset beyond the cost limits or the free disk
        space, an unusable ``out`` or scheduler, a failing case (without
        ``keep_going``; what the run wrote in a directory it found empty is
        removed).
    EnvironmentFailure
        The machine failed: a file that cannot be written, no memory, a
        killed worker; finished shards are kept for a resume.

    References
    ----------
    .. [1] *A dynamic model for the study of gear transmissions* (the seed
       paper): the model each case runs.

    Examples
    --------
    >>> import cmsim
    >>> scenario = cmsim.load_scenario("scenarios/quickstart.toml")  # doctest: +SKIP
    >>> result = cmsim.generate(scenario, "datasets/quickstart", workers=2)  # doctest: +SKIP
    >>> result.records  # doctest: +SKIP
    12
    """
    root = as_location(out, storage_options)
    check_cost(
        scenario,
        root,
        workers=workers,
        scheduler=scheduler,
        records_per_shard=records_per_shard,
        max_records=max_records,
        max_bytes=max_bytes,
    )
    cases = expand_cases(scenario)
    if not cases:
        raise InputError("sweep", "expands to no case")
    shards = plan_shards(
        scenario, cases, channels=max(4, len(scenario.channels) * 4), records_per_shard=records_per_shard
    )
    # everything that can be refused is refused before the directory is touched
    if collect and not scheduler:
        raise InputError("--collect", "needs --scheduler; allowed: --collect with a Dask scheduler address")
    client = _connect_scheduler(scheduler) if scheduler else None
    try:
        if client is not None:
            _check_workers_see(client, root, collect)
        remote = isinstance(root, ObjectPath)
        if remote:
            claim = claim_store(root, scenario.hash, scenario.name, force)
            if claim.unlisted:
                _report_unlisted(root, claim.unlisted)
        else:
            claim = claim_directory(root, scenario.hash, scenario.name, force)
        try:
            with table_workers(workers or os.cpu_count() or 1, report=progress):
                return _run_and_finalize(
                    root, scenario, cases, shards, client, workers, keep_going, progress, on_shard, collect
                )
        except InputError:
            # a refused run leaves a directory it made as it found it
            (release_store_claim if remote else release_claim)(claim)
            raise
    finally:
        if client is not None:
            client.close()


def _report_unlisted(root: ObjectPath, unlisted: tuple[str, ...]) -> None:
    """One line on stderr: the keys ``--force`` left below ``root`` because no journal entry lists them."""
    import click

    shown = ", ".join(unlisted[:3]) + (f" and {len(unlisted) - 3} more" if len(unlisted) > 3 else "")
    click.echo(
        f"--force left {len(unlisted)} key(s) in '{root}' that no journal entry lists: {shown} "
        "(cmsim removes no key it did not list; verify reports them until they are removed by hand)",
        err=True,
    )


def _run_and_finalize(
    root: Path | ObjectPath,
    scenario: Scenario,
    cases,
    shards,
    client,
    workers,
    keep_going,
    progress,
    on_shard,
    collect: bool = False,
) -> GenerateResult:
    """Run the shards the journal does not hold yet, then write cases, features and manifest."""
    from ..features.extract import feature_definitions

    entries: dict[int, dict] = {}
    todo = []
    for k, shard in enumerate(shards):
        entry = read_journal(root, k)
        expected = sorted(c.record_id for c in shard)
        # a shard of other tables (an earlier cmsim's physics) is recomputed: no dataset mixes them
        if (
            entry is not None
            and entry.get("table_versions") == TABLE_VERSIONS
            and sorted(entry["record_ids"] + [f["record_id"] for f in entry.get("failures", [])]) == expected
        ):
            entries[k] = entry
        else:
            todo.append(k)
    skipped = len(entries)
    n_workers = workers or os.cpu_count() or 1
    if client is None and n_workers > 1 and todo:  # the tables first, each once, over the workers
        build_tables(scenario, [c for k in todo for c in shards[k]], n_workers, progress=progress)
    bar = _progress(len(cases), f"{scenario.name}") if progress else None
    if bar is not None:
        bar.update(sum(len(shards[k]) for k in entries))

    def finished(entry: dict) -> None:
        if "failed" in entry:
            f = entry["failed"]
            raise InputError("case", f"{f['record_id']} {json.dumps(f['params'], sort_keys=True)} failed: {f['error']}")
        entries[entry["shard"]] = entry
        if bar is not None:
            bar.update(len(shards[entry["shard"]]))
        if on_shard is not None:
            on_shard(entry)

    try:
        if client is not None:
            _run_dask(client, scenario, root, shards, todo, keep_going, finished, collect)
        else:
            where = root if isinstance(root, ObjectPath) else str(root)
            in_memory = isinstance(root, ObjectPath) and root.protocol == "memory"  # not shared with a child
            run_tasks(
                1 if in_memory else n_workers,
                run_shard,
                ((k, (scenario, where, k, shards[k], keep_going)) for k in todo),
                finished,
                describe=lambda k: _shard_label(k, shards[k]),
                warm_up=lambda: _warm_up(scenario, shards[todo[0]][0]),
                noun="shard",
                note="Finished shards are kept: the same command resumes.",
            )
    finally:
        if bar is not None:
            bar.__exit__(None, None, None)
    ordered = [entries[k] for k in range(len(shards))]
    done = [e for e in ordered if e["rows"] > 0]
    if not done:
        raise InputError("case", "every case failed; nothing to write")
    failures = [f for e in ordered for f in e.get("failures", [])]
    channels, units, samples = done[0]["channels"], done[0]["units"], done[0]["samples"]
    definitions = feature_definitions(
        feature_channels(scenario, channels),
        feature_options(scenario),
        tsa=tsa_enabled(scenario),
        units=units,
        meshes=feature_meshes(scenario, channels),
    )
    finalize_dataset(
        root,
        scenario,
        cases_frame(scenario, cases),
        ordered,
        channels,
        units,
        samples,
        definitions,
        failures,
        population=population_manifest(scenario),
    )
    return GenerateResult(root, sum(e["rows"] for e in ordered), len(shards), skipped, failures)


def table_requests(scenario: Scenario, cases: list[Case]) -> list[tuple]:
    """The mesh and compliance tables the cases read, each once, in the order first needed.

    Each request is ``(kind, machine, torque_nm, gear_faults, settings)`` (kind ``"mesh"`` or
    ``"compliance"``, torque None for the latter; settings: positions, plane, method, fe) and
    ``cmsim.io.mesh_tables.mesh_table`` / ``compliance_table`` read or build it. Empty for a
    drivetrain (its tables are obtained per mesh while it is packed).
    """
    from ..dynamics.simulate import mesh_tables_of
    from ..io.mesh_tables import compliance_table_inputs, mesh_table_inputs
    from ..io.table_cache import table_key
    from .case_run import case_machine, case_unit, compliance_options, run_options

    if scenario.train is not None:
        return []
    settings = {"positions": scenario.model["positions"], "plane": scenario.model["plane"]}
    settings.update(compliance_options(scenario))
    requests: dict[str, tuple] = {}
    for case in cases:
        unit = case_unit(scenario, case)
        machine = case_machine(scenario, unit)
        options = run_options(scenario, case, unit)
        faults = tuple(options.gear_faults)
        inputs = {"method": settings["method"], "plane": settings["plane"], "spacing_m": None}
        inputs["fe"] = settings.get("fe")

        def get_table(torque_nm, machine=machine, faults=faults, inputs=inputs):
            key = table_key(mesh_table_inputs(machine, torque_nm, settings["positions"], faults=faults, **inputs))
            requests.setdefault(key, ("mesh", machine, float(torque_nm), faults, settings))

        def get_compliance(machine=machine, faults=faults, inputs=inputs):
            key = table_key(compliance_table_inputs(machine, settings["positions"], faults=faults, **inputs))
            requests.setdefault(key, ("compliance", machine, None, faults, settings))

        mesh_tables_of(machine, options, get_table=get_table, get_compliance=get_compliance)
    return [(key, *request) for key, request in requests.items()]


def _build_table(kind: str, machine, torque_nm, faults: tuple, settings: dict, workers: int = 1) -> str:
    """Read or build one table through the disk cache (runs in a pool's worker or in the driver)."""
    from ..io.mesh_tables import compliance_table, mesh_table

    if multiprocessing_worker():  # the workers share the cores: one BLAS thread each (the same numbers)
        try:
            from threadpoolctl import threadpool_limits

            threadpool_limits(1)
        except ImportError:
            pass
    if kind == "mesh":
        mesh_table(machine, torque_nm, faults=faults, workers=workers, **settings)
    else:
        compliance_table(machine, faults=faults, **settings)
    return kind


def _table_cost(request: tuple) -> tuple:
    """Sort key, most expensive first: per-tooth tables of whole-gear faults (every pitch offset
    solved), then of single teeth, then the rest."""
    kind, machine, faults = request[1], request[2], request[4]
    if not faults or kind != "mesh":
        return (0, 0)
    import math

    whole = any(not hasattr(f, "tooth") for f in faults)
    return (-2 if whole else -1, -math.lcm(machine.gear1.teeth, machine.gear2.teeth))


def build_tables(scenario: Scenario, cases: list[Case], workers: int, *, progress: bool = True) -> int:
    """Build the tables the cases read that the disk cache lacks, over ``workers`` processes, before the
    shards run; return how many were built.

    Without it each shard builds the tables of its own cases: the cases are in shards by record id (a
    hash), so every table is needed by several shards, the shards running at once build the same
    tables side by side, and a long per-tooth table holds one worker while the other waits for the
    shards behind it. Here each missing table is built once: the most expensive first, one table per
    worker; with fewer tables than workers, each table in turn with its pitch offsets over the workers
    (:func:`cmsim.stiffness.build_mesh_table`). Nothing is built without a cache folder.
    """
    import time

    import click

    from ..io.mesh_tables import LONG_BUILD_S
    from ..io.table_cache import cache_dir

    folder = cache_dir()
    if folder is None:
        return 0
    missing = [r for r in table_requests(scenario, cases) if not (folder / "mesh_tables" / f"{r[0]}.npz").exists()]
    if not missing:
        return 0
    missing.sort(key=_table_cost)
    per_tooth = sum(1 for r in missing if r[1] == "mesh" and r[4])
    say = progress and not multiprocessing_worker()
    if say:
        click.echo(
            f"{len(missing)} mesh tables to build first ({per_tooth} per tooth, gear faults) on {workers} workers",
            err=True,
        )
    if len(missing) < workers:
        for r in missing:
            _build_table(*r[1:], workers=workers)
        return len(missing)
    bar = _progress(len(missing), "mesh tables") if say else None
    t0 = time.perf_counter()
    count = [0]

    def finished(_kind) -> None:
        count[0] += 1
        if bar is not None:
            bar.update(1)
        elif say and count[0] == min(workers, len(missing)):
            left = (time.perf_counter() - t0) / count[0] * (len(missing) - count[0]) / workers
            if left > LONG_BUILD_S:
                click.echo(f"mesh tables: {count[0]} of {len(missing)} built, about {left:.0f} s left", err=True)

    try:
        run_tasks(
            workers,
            _build_table,
            ((i, r[1:]) for i, r in enumerate(missing)),
            finished,
            describe=lambda i: f"the {missing[i][1]} table at {missing[i][3]} N m ({len(missing[i][4])} gear faults)",
            noun="mesh table",
        )
    finally:
        if bar is not None:
            bar.__exit__(None, None, None)
    return len(missing)


def multiprocessing_worker() -> bool:
    """Whether this process is a pool's worker."""
    import multiprocessing

    return multiprocessing.current_process().daemon


def _warm_up(scenario: Scenario, case: Case) -> None:
    """Load the compiled kernels in this process once, so forked workers start warm."""
    import dataclasses

    from ..dynamics import _kernels

    if _kernels.integrate.signatures:  # already loaded in this process
        return
    short = dataclasses.replace(scenario, duration_s=min(scenario.duration_s, 0.002), settle_s=0.0)
    try:
        run_case(short, case)
    except InputError:
        pass  # the real run reports it


def _connect_scheduler(address: str):
    """A Dask client connected to ``address``; a malformed or unreachable address is an InputError."""
    try:
        from distributed import Client
    except ImportError:
        raise InputError("--scheduler", "needs dask[distributed]: pip install 'cmsim[dask]'") from None
    try:
        return Client(address, timeout=SCHEDULER_TIMEOUT_S)
    except (ValueError, TypeError) as exc:
        reason = " ".join(str(exc).split())
        raise InputError(
            "--scheduler", f"'{address}' is not a scheduler address ({reason}); allowed: e.g. tcp://host:8786"
        ) from None
    except (OSError, TimeoutError) as exc:
        reason = " ".join(str(exc).split())
        raise InputError("--scheduler", f"cannot reach the Dask scheduler at '{address}': {reason}") from None


def _host_is_local(address: str) -> bool:
    """True for an address of this machine's loopback (``tcp://127.0.0.1:8786``, ``inproc://``, localhost)."""
    import ipaddress
    from urllib.parse import urlsplit

    if address.startswith("inproc://"):
        return True
    host = urlsplit(address if "://" in address else f"tcp://{address}").hostname or ""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def worker_addresses(client) -> list[str]:
    """The scheduler's address and those of its workers."""
    info = client.scheduler_info()
    return [client.scheduler.address, *sorted(info.get("workers", {}))]


def _check_workers_see(client, root, collect: bool) -> None:
    """Refuse a local output folder when the scheduler or a worker is on another machine (the shards would
    land on the workers' disks), unless ``collect`` streams the shards back to this process."""
    if collect:
        return
    if isinstance(root, ObjectPath):
        if root.protocol == "memory":
            raise InputError(
                "-o", f"'{root}' lives in this process's memory, which Dask workers cannot see; allowed: --collect"
            )
        return
    far = [a for a in worker_addresses(client) if not _host_is_local(a)]
    if far:
        raise InputError(
            "-o",
            f"'{root}' is a local path and the Dask cluster runs on other machines ({far[0]}): the shards would "
            "land on the workers' disks; allowed: an object-storage URL (s3://bucket/prefix) or --collect",
        )


def _run_dask(client, scenario, root, shards, todo, keep_going, finished, collect: bool = False) -> None:
    from distributed import KilledWorker, as_completed

    if collect:
        futures = {client.submit(collect_shard, scenario, k, shards[k], keep_going, pure=False): k for k in todo}
    else:
        where = root if isinstance(root, ObjectPath) else os.path.abspath(root)
        futures = {client.submit(run_shard, scenario, where, k, shards[k], keep_going, pure=False): k for k in todo}
    try:
        for fut in as_completed(list(futures)):
            try:
                entry = fut.result()
            except KilledWorker:
                k = futures[fut]
                raise EnvironmentFailure(
                    "", f"the Dask workers died while running {_shard_label(k, shards[k])}: killed or out of memory"
                ) from None
            if collect and "bytes" in entry:
                entry = commit_collected(root, entry)
            finished(entry)
    except BaseException:
        client.cancel(list(futures))
        raise
