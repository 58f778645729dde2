"""``cmsim bench``: speed and memory figures of the pipeline, measured in one run.

Figures (keys of ``cmsim bench --json``):

- ``mesh_table_s``: one mesh table of the paper's transmission at 100 N m,
  128 positions, built from scratch (geometry, compliance, LTCA), cache cold;
  median of 5 builds.
- ``mesh_table_cached_s``: the same table read back from the disk cache;
  median of 20 reads.
- ``fe_influence_s``: the finite-element influence tensor of one gear of the
  paper's transmission (whole gear, default density, ``fe_dofs`` unknowns),
  cache cold (SuperLU factorisation and solves run on one core), and
  ``fe_mesh_table_s``: a mesh table at 100 N m with method "fe" from the
  cached tensors (the table itself not cached).
- ``seconds_per_simulated_second``: wall time of the compiled RK4 kernel per
  second of 75 kHz record of the paper's model at 100 N m and 1000 rpm
  (1 s record; kernel compiled beforehand; best of 3), and
  ``run_setup_s``: the rest of one run (mesh table from the cache, static
  equilibrium, natural frequencies).
- ``original_seconds_per_simulated_second``: the same record with the original
  mesh model (the load sharing of the candidate contacts solved at every
  evaluation, warm-started), beside it ``original_slowdown_vs_precalculated``,
  the ratio of the two, and ``original_setup_s`` (compliance table from the
  cache, static equilibrium, natural frequencies).
- ``reference_seconds_per_simulated_second``: the same right-hand side
  through scipy's DOP853 at rtol 1e-9 (a 40 ms record from the same state, kernel
  loaded beforehand, best of 3), and ``speedup_vs_reference``, their ratio. The
  three run in the same process one after the other, so that their ratios are
  the figures to compare between versions and machines.
- ``motor_seconds_per_simulated_second``: the same record driven by a 6-pole
  induction motor (its rotor one more dof, its nominal motion written per
  sample: the general right-hand side instead of the constant-speed one), and
  ``motor_slowdown_vs_imposed_speed``, its ratio to the first figure.
- ``peak_memory_10s_record_mb``: peak of the memory allocated while one 10 s
  record is simulated (tracemalloc).
- ``records_per_minute_1_worker``, ``records_per_minute_2_workers``: a
  48-record dataset of 0.5 s records (mesh tables cached), and their ratio
  ``speedup_2_workers``.
- ``feature_records_per_s``: feature extraction of 1 s records of four
  75 kHz channels (statistics, GMF harmonics and sidebands, envelope lines,
  TSA gear metrics).
- ``fault_library_cold_s_1_worker``, ``fault_library_cold_s_2_workers``: a shortened copy of
  ``scenarios/fault_library.toml`` (:func:`fault_library_short`: every fault at one severity,
  two loads, one repeat, 50 ms records) generated with a cold table cache (a fresh temporary
  folder: the per-tooth mesh tables of its gear faults built) on 1 and 2 workers, and
  ``fault_library_cold_speedup_2_workers``, their ratio (``fault_library_cold_s`` is the 2-worker time).
- ``driver_peak_memory_mb_100_cases``, ``driver_peak_memory_mb_1000_cases``:
  peak resident memory of the driver process (a fresh one each) generating
  100 and 1000 tiny records with 2 workers.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from .nodes import BEARING_NODES

__all__ = ["run_benchmarks"]


def _median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def bench_mesh_table(folder: Path) -> dict:
    from .io.mesh_tables import mesh_table
    from .transmission import paper_transmission

    transmission = paper_transmission()
    mesh_table(transmission, 100.0, cache=False)  # warm imports
    cold = _median_time(lambda: mesh_table(transmission, 100.0, cache=False), 5)
    mesh_table(transmission, 100.0, folder=folder)
    hit = _median_time(lambda: mesh_table(transmission, 100.0, folder=folder), 20)
    return {"mesh_table_s": cold, "mesh_table_cached_s": hit}


def bench_fe(folder: Path) -> dict:
    from .contact.fe_compliance import FESettings
    from .geometry.pair import pair_geometry
    from .io.fe_cache import cached_fe_influence, pair_influences
    from .stiffness import build_mesh_table
    from .transmission import paper_transmission

    transmission = paper_transmission()
    tooth, gear = pair_geometry(transmission).tooth1, transmission.gear1
    t0 = time.perf_counter()
    influence, _ = cached_fe_influence(tooth, gear, "plane_strain", FESettings(), folder=folder)
    cold = time.perf_counter() - t0

    def fe_table():  # the tensors read back from the cache, the table built
        tensors = pair_influences(transmission, "plane_strain", FESettings(), folder=folder)
        return build_mesh_table(transmission, 100.0, method="fe", influence=tensors)

    table_s = _median_time(fe_table, 3)
    return {"fe_influence_s": cold, "fe_dofs": influence.meta["dofs"], "fe_mesh_table_s": table_s}


def bench_dynamics(folder: Path) -> dict:
    import tracemalloc

    import numpy as np

    from .dynamics import _kernels as K
    from .dynamics.options import RunOptions
    from .dynamics.simulate import DIVERGENCE_LIMIT_M, DIVERGENCE_LIMIT_RAD, prepare, simulate
    from .io.mesh_tables import compliance_table, mesh_table
    from .transmission import paper_transmission

    transmission = paper_transmission()
    options = RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=1.0, settle_s=0.0)
    t0 = time.perf_counter()
    table, _ = mesh_table(transmission, 100.0, folder=folder)
    packed, y0, highest = prepare(transmission, options, table)
    setup = time.perf_counter() - t0
    sub = options.substeps_per_sample(highest)
    n = options.samples
    block = np.empty((n, packed.row.width))

    def kernel():
        y = y0.copy()
        K.integrate(
            y,
            0.0,
            1.0 / options.sample_rate_hz,
            n,
            sub,
            packed.params,
            block,
            1,
            DIVERGENCE_LIMIT_M,
            DIVERGENCE_LIMIT_RAD,
        )

    kernel()  # compile or load from the cache
    per_second = min(_median_time(kernel, 1) for _ in range(3)) / options.duration_s
    original = RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=1.0, settle_s=0.0, mesh_model="original")
    compliance_table(transmission, folder=folder)  # the table into the cache
    t0 = time.perf_counter()
    packed_o, y0_o, highest_o = prepare(
        transmission, original, get_compliance=lambda: compliance_table(transmission, folder=folder)[0]
    )
    setup_o = time.perf_counter() - t0
    sub_o = original.substeps_per_sample(highest_o)

    def kernel_original():
        y = y0_o.copy()
        K.integrate(
            y,
            0.0,
            1.0 / original.sample_rate_hz,
            n,
            sub_o,
            packed_o.params,
            block,
            1,
            DIVERGENCE_LIMIT_M,
            DIVERGENCE_LIMIT_RAD,
        )

    kernel_original()
    per_second_o = min(_median_time(kernel_original, 1) for _ in range(3)) / original.duration_s
    from .dynamics.reference import integrate_reference

    ref_samples = int(0.04 * options.sample_rate_hz) + 1

    def kernel_reference():
        integrate_reference(y0.copy(), 0.0, 1.0 / options.sample_rate_hz, ref_samples, packed.params, rtol=1e-9)

    integrate_reference(y0.copy(), 0.0, 1.0 / options.sample_rate_hz, 2, packed.params, rtol=1e-9)  # compile or load
    reference = min(_median_time(kernel_reference, 1) for _ in range(3)) / ((ref_samples - 1) / options.sample_rate_hz)
    from .dynamics.drive import InductionMotor

    motor = InductionMotor(
        poles=6, supply_frequency_hz=50.0, breakdown_torque_nm=150.0, breakdown_slip=0.15, rotor_inertia_kg_m2=0.05
    )
    driven = RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=1.0, settle_s=0.0, drive=motor)
    packed_m, y0_m, highest_m = prepare(transmission, driven, table)
    sub_m = driven.substeps_per_sample(highest_m)
    speed_table = packed_m.params.profiles.speed.copy()
    block_m = np.empty((n, packed_m.row.width))

    def kernel_motor():
        packed_m.params.profiles.speed[:] = speed_table  # the nominal motion is written as the run goes
        K.integrate(
            y0_m.copy(),
            0.0,
            1.0 / driven.sample_rate_hz,
            n,
            sub_m,
            packed_m.params,
            block_m,
            1,
            DIVERGENCE_LIMIT_M,
            DIVERGENCE_LIMIT_RAD,
        )

    kernel_motor()
    per_second_m = min(_median_time(kernel_motor, 1) for _ in range(3)) / driven.duration_s
    tracemalloc.start()
    simulate(transmission, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=10.0, settle_s=0.1), table=table)
    peak = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()
    return {
        "seconds_per_simulated_second": per_second,
        "run_setup_s": setup,
        "substeps": sub,
        "original_seconds_per_simulated_second": per_second_o,
        "original_slowdown_vs_precalculated": per_second_o / per_second,
        "original_setup_s": setup_o,
        "reference_seconds_per_simulated_second": reference,
        "speedup_vs_reference": reference / per_second,
        "motor_seconds_per_simulated_second": per_second_m,
        "motor_slowdown_vs_imposed_speed": per_second_m / per_second,
        "motor_substeps": sub_m,
        "peak_memory_10s_record_mb": peak,
    }


BENCHES = ("mesh table", "fe compliance", "dynamics", "datasets", "fault library")


def run_benchmarks(
    progress: Callable[[str], None] | None = None,
    *,
    only: tuple[str, ...] | None = None,
    stage: Callable[[int, int, str], None] | None = None,
) -> dict:
    """Run every benchmark (or those named in ``only``, of :data:`BENCHES`); report each figure through
    ``progress`` as it comes, and ``stage(index, count, name)`` before each benchmark starts."""
    figures: dict[str, float] = {}
    table = {
        "mesh table": bench_mesh_table,
        "fe compliance": bench_fe,
        "dynamics": bench_dynamics,
        "datasets": bench_datasets,
        "fault library": bench_fault_library,
    }
    chosen = [name for name in BENCHES if only is None or name in only]
    with tempfile.TemporaryDirectory(prefix="cmsim-bench-") as tmp:
        for i, name in enumerate(chosen):
            if stage is not None:
                stage(i, len(chosen), name)
            result = table[name](Path(tmp))
            figures.update(result)
            if progress is not None:
                for key, value in result.items():
                    progress(f"{name}: {key} = {value:.4g}")
        if stage is not None:
            stage(len(chosen), len(chosen), "done")
    figures["cpu_count"] = os.cpu_count()
    return figures


#: the scenario file :func:`fault_library_short` shortens
FAULT_LIBRARY = Path(__file__).resolve().parents[1] / "scenarios" / "fault_library.toml"


def fault_library_short(path: Path = FAULT_LIBRARY):
    """scenarios/fault_library.toml shortened: each fault at its middle severity, the lowest and highest
    load, one repeat, 50 ms records after 20 ms of settling, no split."""
    import copy
    import tomllib

    from .engine.scenario import scenario_from_mapping

    with open(path, "rb") as fh:
        data = tomllib.load(fh)
    data = copy.deepcopy(data)
    data["name"] = "fault_library_short"
    data["record"].update(duration_s=0.05, settle_s=0.02)
    torques = data["sweep"]["torque_nm"]
    data["sweep"].update(torque_nm=[min(torques), max(torques)], repeats=1)
    data["split"] = {"method": "none"}
    for fault in data["faults"]:
        for key, value in fault.items():
            if isinstance(value, list):
                fault[key] = value[len(value) // 2]
    return scenario_from_mapping(data, folder=path.parent)


def bench_fault_library(folder: Path) -> dict:
    """Cold generation of the shortened fault library on 1 and 2 workers (fresh table caches)."""
    from .engine.runner import generate

    scenario = fault_library_short()
    # the kernels loaded in this process first (both runs then start warm, tables cold)
    warm = bench_scenario(1, 1, MEMORY_RECORD_S, "bench_warm")
    generate(warm, folder / "fault_library_warm", workers=1, progress=False)
    seconds = {}
    for workers in (1, 2):
        cache = folder / f"fault_library_cache{workers}"
        old = os.environ.get("CMSIM_CACHE_DIR")
        os.environ["CMSIM_CACHE_DIR"] = str(cache)
        try:
            t0 = time.perf_counter()
            generate(scenario, folder / f"fault_library{workers}", workers=workers, progress=False)
            seconds[workers] = time.perf_counter() - t0
        finally:
            if old is None:
                del os.environ["CMSIM_CACHE_DIR"]
            else:
                os.environ["CMSIM_CACHE_DIR"] = old
    return {
        "fault_library_cold_s_1_worker": seconds[1],
        "fault_library_cold_s_2_workers": seconds[2],
        "fault_library_cold_s": seconds[2],
        "fault_library_cold_speedup_2_workers": seconds[1] / seconds[2],
    }


#: record length of the driver-memory cases [s]: short, and long enough for the features of 1000 rpm
#: (the lowest mesh line, GMF - 2 sidebands at 433 Hz, above the 1 / duration resolution)
MEMORY_RECORD_S = 0.004


def bench_scenario(n_torques: int, repeats: int, duration_s: float, name: str):
    """A healthy sweep of the paper's transmission at 1000 rpm, ``n_torques`` torques of 10-100 N m."""
    from .engine.scenario import scenario_from_mapping

    torques = [10.0 + 90.0 * i / max(1, n_torques - 1) for i in range(n_torques)]
    return scenario_from_mapping(
        {
            "name": name,
            "seed": 1,
            "record": {"duration_s": duration_s, "settle_s": 0.0, "channels": ["housing_accel", "tacho"]},
            "sweep": {"torque_nm": torques, "speed_rpm": [1000.0], "cage_slip": [0.01], "repeats": repeats},
        }
    )


def bench_datasets(folder: Path) -> dict:
    """Records per minute with 1 and 2 workers, feature extraction rate, driver memory vs case count."""
    import numpy as np

    from .engine.runner import generate
    from .features.extract import FeatureOptions, extract_features
    from .units import rpm_to_hz

    throughput = bench_scenario(8, 6, 0.5, "bench_throughput")
    rates = {}
    for workers in (1, 2):
        # warm: tables in the cache, kernels loaded
        generate(throughput, folder / f"warm{workers}", workers=1, progress=False, records_per_shard=4)
        t0 = time.perf_counter()
        result = generate(throughput, folder / f"w{workers}", workers=workers, progress=False, records_per_shard=4)
        rates[workers] = result.records / (time.perf_counter() - t0) * 60.0
    # features: 4 channels of 1 s at 75 kHz per record
    rng = np.random.default_rng(0)
    n, fs = 16, 75000.0
    t = np.arange(int(fs)) / fs
    signals = {
        f"accel_{b}_m_s2": rng.standard_normal((n, t.size)) + np.sin(2 * np.pi * 466.67 * t) for b in BEARING_NODES
    }
    tacho = (np.mod(rpm_to_hz(t * 1000), 1.0) < 0.02).astype(float)[None, :].repeat(n, axis=0)
    bearing = {
        c: {k: np.full(n, v) for k, v in (("ftf", 6.7), ("bpfo", 60.3), ("bpfi", 89.7), ("bsf", 41.0))} for c in signals
    }
    for c in bearing:
        bearing[c].update({f"{k}_slipped": v for k, v in list(bearing[c].items())})
    args = dict(
        shaft_hz=np.full(n, rpm_to_hz(1000.0)), teeth=28, bearing_hz=bearing, tacho=tacho, options=FeatureOptions()
    )
    extract_features(signals, fs, **args)
    per_batch = min(_median_time(lambda: extract_features(signals, fs, **args), 1) for _ in range(3))
    memory = {}
    for cases in (100, 1000):
        scenario_m = bench_scenario(cases // 2, 2, MEMORY_RECORD_S, f"bench_memory_{cases}")
        memory[cases] = _driver_peak_mb(scenario_m, folder / f"m{cases}")
    return {
        "records_per_minute_1_worker": rates[1],
        "records_per_minute_2_workers": rates[2],
        "speedup_2_workers": rates[2] / rates[1],
        "feature_records_per_s": n / per_batch,
        "driver_peak_memory_mb_100_cases": memory[100],
        "driver_peak_memory_mb_1000_cases": memory[1000],
    }


def _driver_peak_mb(scenario, out: Path) -> float:
    """Peak resident memory [MiB] of a fresh driver process generating ``scenario`` with 2 workers."""
    import json
    import subprocess
    import sys

    code = (
        "import json, resource, sys\n"
        "from cmsim.engine.scenario import scenario_from_mapping\n"
        "from cmsim.engine.runner import generate\n"
        "s = scenario_from_mapping(json.loads(sys.argv[1]))\n"
        "generate(s, sys.argv[2], workers=2, progress=False)\n"
        # VmHWM: this process's own high-water mark (ru_maxrss would also count the parent's
        # image at the fork that started it)
        "hwm = [l for l in open('/proc/self/status') if l.startswith('VmHWM')] if sys.platform == 'linux' else []\n"
        "print(int(hwm[0].split()[1]) / 1024 if hwm else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, json.dumps(scenario.resolved), str(out)],
        capture_output=True,
        text=True,
        check=True,
    )
    return float(done.stdout.strip().splitlines()[-1])
