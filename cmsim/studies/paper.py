"""The seed paper's sections 4 and 5 on its own transmission: the runs and the numbers behind figures 3-8.

One :class:`PaperOptions` names the study: the torque sweep (10-100 N m at
1000 rpm, seed section 5), the friction coefficients of figure 5, and the
section-4 experiment (a run at 100 N m with the mesh table of 100 N m, with the
table of 10 N m, and with the original model when the dynamic model offers it).
:func:`paper_study` plans the runs, integrates them (in a process pool when
``workers`` > 1; every run is deterministic, so the result does not depend on
the number of workers) and reduces each record to the curves and figures of
the report (:class:`PaperStudy`). Nothing here touches disk but the mesh-table
cache; :func:`cmsim.studies.paper_report.write_paper_report` writes the report.

Record length: the settle time (0.1 s, 47 mesh periods, from the static
equilibrium) is discarded, then 0.48 s are recorded: 8 whole revolutions of
shaft 1 (224 mesh periods), so the shaft harmonics and sidebands of GMF fall
on the frequency grid of the spectrum (2.08 Hz bins), and the ball-pass line
of the outer race (BPFO, 60 Hz) lies 29 bins from DC. The GMF harmonics of
the first and second halves of each record are compared
(:attr:`RunSummary.harmonics_drift`, in the report): on the paper's
transmission they agree to 0.2 %, so the start transient is gone and longer
records would not change the figures.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..dynamics.options import REAL_BOUNDS, RunOptions
from ..errors import InputError
from ..validation import check_int, check_real, check_real_fields, field_default

__all__ = [
    "PaperOptions",
    "PaperStudy",
    "RunSpec",
    "RunSummary",
    "original_model_available",
    "paper_study",
    "plan_runs",
    "study_numbers",
]

#: bearing whose force the seed's figures 7 and 8 analyse
FORCE_BEARING = "1b1"
#: mesh cycles of the DTE figure (seed figure 3) and of the pair-force figure (seed figure 6)
DTE_CYCLES = 6
PAIR_CYCLES = 4
#: a pair carries load when its force exceeds this fraction of T / r_b
PAIR_ACTIVE_FRACTION = 0.02
#: phase bins of one mesh period for the phase averages of the pair forces
PHASE_BINS = 64


def original_model_available() -> bool:
    """Whether :class:`~cmsim.dynamics.options.RunOptions` offers ``mesh_model`` (the original model)."""
    return "mesh_model" in {f.name for f in dataclasses.fields(RunOptions)}


#: the study's torques [N m] and run lengths [s]: at most these
_TORQUE = {"gt": 0.0, "le": 1e4}
_DURATION = {"gt": 0.0, "le": 60.0}
#: allowed ranges of the real fields of PaperOptions, checked in this order (speeds and sample rate: a run's)
_REAL_BOUNDS = {
    "speed_rpm": REAL_BOUNDS["speed_rpm"],
    "duration_s": _DURATION,
    "settle_s": {"ge": 0.0, "le": 60.0},
    "sample_rate_hz": REAL_BOUNDS["sample_rate_hz"],
    "friction_torque_nm": _TORQUE,
    "dte_torque_nm": _TORQUE,
    "wrong_table_torque_nm": _TORQUE,
    "quasi_static_rpm": REAL_BOUNDS["speed_rpm"],
    "quasi_static_duration_s": _DURATION,
}


@dataclass(frozen=True)
class PaperOptions:
    """The study of the seed's sections 4 and 5.

    Attributes
    ----------
    torques_nm : tuple of float
        Load torques of the sweep [N m] (figures 4, 7, 8), each > 0.
    speed_rpm : float
        Imposed input speed [rpm].
    duration_s : float
        Recorded duration of every run [s], after ``settle_s``.
    settle_s : float
        Integrated and discarded before recording [s].
    sample_rate_hz : float
        Sample rate of the records [Hz] (75 kHz in the seed).
    frictions : tuple of float
        Mesh friction coefficients of figure 5, at ``friction_torque_nm``.
    friction_torque_nm : float
        Torque of figure 5 [N m].
    dte_torque_nm : float
        Torque of the section-4 experiment (figure 3) [N m].
    wrong_table_torque_nm : float
        Torque of the mismatched mesh table of figure 3 [N m].
    mesh_force_torques_nm : tuple of float
        Torques of figure 6 [N m].
    quasi_static_rpm : float
        Speed of the quasi-static reference runs of figure 6 [rpm]: slow
        enough that the mesh responds statically, where a pair alone in
        contact carries exactly T / r_b.
    quasi_static_duration_s : float
        Recorded duration of the quasi-static runs [s].
    workers : int
        Worker processes (1: in this process).
    """

    torques_nm: tuple = (10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0)
    speed_rpm: float = 1000.0
    duration_s: float = 0.48
    settle_s: float = field_default(RunOptions, "settle_s")
    sample_rate_hz: float = field_default(RunOptions, "sample_rate_hz")
    frictions: tuple = (0.0, 0.03, 0.05)
    friction_torque_nm: float = 100.0
    dte_torque_nm: float = 100.0
    wrong_table_torque_nm: float = 10.0
    mesh_force_torques_nm: tuple = (10.0, 100.0)
    quasi_static_rpm: float = 50.0
    quasi_static_duration_s: float = 0.3
    workers: int = 1

    def __post_init__(self):
        def reals(name, values, **bounds):
            try:
                values = tuple(values)
            except TypeError:
                raise InputError(name, f"{values!r} is not allowed; allowed: a list of numbers") from None
            if not values:
                raise InputError(name, "is empty; allowed: at least one value")
            out = tuple(check_real(f"{name}[{i}]", v, **bounds) for i, v in enumerate(values))
            if len(set(out)) != len(out):
                raise InputError(name, f"{list(out)} repeats a value; allowed: distinct values")
            return out

        object.__setattr__(self, "torques_nm", tuple(sorted(reals("torques_nm", self.torques_nm, **_TORQUE))))
        object.__setattr__(self, "frictions", reals("frictions", self.frictions, **REAL_BOUNDS["friction"]))
        object.__setattr__(
            self, "mesh_force_torques_nm", reals("mesh_force_torques_nm", self.mesh_force_torques_nm, **_TORQUE)
        )
        check_real_fields(self, _REAL_BOUNDS)
        object.__setattr__(self, "workers", check_int("workers", self.workers, ge=1, le=1024))
        revolution = 60.0 / self.speed_rpm
        if self.duration_s < revolution:
            raise InputError(
                "duration_s",
                f"{self.duration_s:g} s is shorter than one revolution of shaft 1; allowed: >= {revolution:.6g} s",
            )

    def settings(self) -> dict:
        """The options that determine the results (all but ``workers``), JSON-able."""
        out = dataclasses.asdict(self)
        out.pop("workers")
        return {k: list(v) if isinstance(v, tuple) else v for k, v in out.items()}


@dataclass(frozen=True)
class RunSpec:
    """One run of the study: an operating point, a mesh table and a mesh model."""

    torque_nm: float
    speed_rpm: float
    duration_s: float
    friction: float = 0.0
    mesh_torque_nm: float | None = None
    original: bool = False

    @property
    def label(self) -> str:
        text = f"{self.torque_nm:g} N m, {self.speed_rpm:g} rpm"
        if self.friction:
            text += f", f = {self.friction:g}"
        if self.original:
            text += ", original model"
        elif self.mesh_torque_nm is not None:
            text += f", table at {self.mesh_torque_nm:g} N m"
        return text


@dataclass
class RunSummary:
    """What the report needs from one record (SI units; arrays as numpy).

    ``orbit_xy_m`` holds (x, y) of each bearing node over the record;
    ``pair_forces`` the normalised force of each tooth pair (pair force over
    T / r_b) over the first :data:`PAIR_CYCLES` + 1 mesh periods against
    ``pair_position`` (rotation of gear 1 in mesh periods);
    ``spectrum_orders`` / ``spectrum_n`` the amplitude spectrum of bearing
    1b1's force along the line of action up to 10 GMF orders.
    """

    spec: RunSpec
    gmf_hz: float
    dte_time_s: np.ndarray
    dte_m: np.ndarray
    dte_rms_m: float
    dte_ac_rms_m: float
    dte_mean_m: float
    orbit_xy_m: dict
    static_xy_m: dict
    bearing_force_mean_n: dict
    line_of_action: np.ndarray
    pair_normaliser_n: float
    pair_position: np.ndarray
    pair_forces: np.ndarray
    single_contact_fraction: float
    single_contact_mean: float
    mesh_force_mean_normalised: float
    spectrum_orders: np.ndarray
    spectrum_n: np.ndarray
    harmonics_n: np.ndarray
    harmonics_drift: float
    wall_s: float = field(default=0.0, compare=False)


def plan_runs(options: PaperOptions) -> dict[str, RunSpec]:
    """The distinct runs of the study, by role (one run may serve several figures)."""
    o = options
    runs: dict[str, RunSpec] = {}
    for t in o.torques_nm:
        runs[f"sweep:{t:g}"] = RunSpec(t, o.speed_rpm, o.duration_s)
    for f in o.frictions:
        runs[f"friction:{f:g}"] = RunSpec(o.friction_torque_nm, o.speed_rpm, o.duration_s, friction=f)
    runs["dte:table"] = RunSpec(o.dte_torque_nm, o.speed_rpm, o.duration_s)
    runs["dte:wrong_table"] = RunSpec(
        o.dte_torque_nm, o.speed_rpm, o.duration_s, mesh_torque_nm=o.wrong_table_torque_nm
    )
    if original_model_available():
        runs["dte:original"] = RunSpec(o.dte_torque_nm, o.speed_rpm, o.duration_s, original=True)
    for t in o.mesh_force_torques_nm:
        runs[f"mesh:{t:g}"] = RunSpec(t, o.speed_rpm, o.duration_s)
        runs[f"quasi_static:{t:g}"] = RunSpec(t, o.quasi_static_rpm, o.quasi_static_duration_s)
    return runs


def _run_options(spec: RunSpec, options: PaperOptions):
    extra = {"mesh_model": "original"} if spec.original else {}
    return RunOptions(
        torque_nm=spec.torque_nm,
        speed_rpm=spec.speed_rpm,
        duration_s=spec.duration_s,
        friction=spec.friction,
        mesh_torque_nm=spec.mesh_torque_nm,
        sample_rate_hz=options.sample_rate_hz,
        settle_s=options.settle_s,
        **extra,
    )


def run_one(transmission, spec: RunSpec, options: PaperOptions) -> RunSummary:
    """Integrate one run and reduce its record to a :class:`RunSummary`."""
    import time

    from ..dynamics.dofs import BEARING_NODES
    from ..dynamics.simulate import gear1_torque_nm, prepare, simulate_prepared
    from ..features.spectrum import amplitude_spectrum, harmonic_amplitudes
    from ..geometry.pair import pair_geometry
    from ..io.mesh_tables import mesh_table

    wall = time.perf_counter()
    run = _run_options(spec, options)
    table = None
    if not spec.original:
        table, _ = mesh_table(transmission, gear1_torque_nm(transmission, run), positions=run.positions)
    started = time.perf_counter()  # the record's wall time: preparation and integration, as simulate counts it
    prepared = prepare(transmission, run, table)
    record = simulate_prepared(transmission, run, prepared, case=spec.label, started=started)
    packed, y0, _ = prepared
    q0 = y0[: len(packed.params.linear.minv)]
    fs = record.sample_rate_hz
    z1 = transmission.gear1.teeth
    shaft_hz = spec.speed_rpm / 60.0
    gmf = z1 * shaft_hz
    rb1 = pair_geometry(transmission).tooth1.base_radius_m
    norm = spec.torque_nm * transmission.gear1.teeth / transmission.gear2.teeth / rb1

    t = record["time_s"]
    dte = record["dte_m"].astype(float)
    n_dte = min(len(t), int(round(DTE_CYCLES * fs / gmf)) + 1)

    position = record["gear1_angle_rad"] * z1 / (2.0 * math.pi)
    names = sorted((n for n in record.names if n.startswith("mesh_force_pair")), key=lambda s: int(s[15:-2]))
    pairs = np.array([record[n].astype(float) for n in names]).reshape(len(names), len(t)) / norm
    active = (pairs > PAIR_ACTIVE_FRACTION).sum(axis=0)
    phase = np.minimum((np.mod(position, 1.0) * PHASE_BINS).astype(int), PHASE_BINS - 1)
    total = pairs.sum(axis=0)
    counts = np.bincount(phase, minlength=PHASE_BINS)
    seen = counts > 0
    mean_active = np.bincount(phase, weights=active, minlength=PHASE_BINS)[seen] / counts[seen]
    mean_total = np.bincount(phase, weights=total, minlength=PHASE_BINS)[seen] / counts[seen]
    single = np.abs(mean_active - 1.0) < 0.05
    n_pair = min(len(t), int(round((PAIR_CYCLES + 1) * fs / (spec.speed_rpm / 60.0 * z1))) + 1)

    loa = record[f"bearing_{FORCE_BEARING}_force_loa_n"].astype(float)
    f, a = amplitude_spectrum(loa, fs)
    keep = f <= 10.0 * gmf
    orders = range(1, 6)

    def harmonics(x):
        try:
            return harmonic_amplitudes(x, fs, gmf, orders, period_hz=shaft_hz)
        except ValueError:  # shorter than a shaft revolution: whole mesh periods
            return harmonic_amplitudes(x, fs, gmf, orders)

    h = harmonics(loa)
    half = len(loa) // 2
    drift = float(np.max(np.abs(harmonics(loa[:half]) - harmonics(loa[half:]))) / max(h.max(), 1e-300))
    return RunSummary(
        spec=spec,
        gmf_hz=gmf,
        dte_time_s=np.asarray(t[:n_dte], dtype=float),
        dte_m=dte[:n_dte],
        dte_rms_m=float(np.sqrt(np.mean(dte**2))),
        dte_ac_rms_m=float(np.std(dte)),
        dte_mean_m=float(np.mean(dte)),
        orbit_xy_m={b: np.array([record[f"{b}_x_m"], record[f"{b}_y_m"]], dtype=np.float32) for b in BEARING_NODES},
        static_xy_m={
            b: (float(q0[packed.layout.index(b, "x")]), float(q0[packed.layout.index(b, "y")])) for b in BEARING_NODES
        },
        bearing_force_mean_n={
            b: (
                float(np.mean(record[f"bearing_{b}_force_x_n"], dtype=float)),
                float(np.mean(record[f"bearing_{b}_force_y_n"], dtype=float)),
            )
            for b in BEARING_NODES
        },
        line_of_action=np.asarray(packed.line_of_action, dtype=float),
        pair_normaliser_n=float(norm),
        pair_position=np.asarray(position[:n_pair], dtype=float),
        pair_forces=pairs[:, :n_pair],
        single_contact_fraction=float(single.mean()),
        single_contact_mean=float(mean_total[single].mean()) if single.any() else float("nan"),
        mesh_force_mean_normalised=float(np.mean(record["mesh_force_n"], dtype=float) / norm),
        spectrum_orders=f[keep] / gmf,
        spectrum_n=a[keep],
        harmonics_n=np.asarray(h, dtype=float),
        harmonics_drift=drift,
        wall_s=time.perf_counter() - wall,
    )


@dataclass
class PaperStudy:
    """The runs of a study by role, and its options."""

    options: PaperOptions
    runs: dict[str, RunSummary]
    original_model: bool
    radial_play_m: dict

    def __getitem__(self, role: str) -> RunSummary:
        return self.runs[role]


def _warm_up(transmission, options: PaperOptions) -> None:
    """Load the compiled kernel in this process, so forked workers start warm."""
    from ..dynamics import _kernels
    from ..dynamics.simulate import simulate

    if _kernels.integrate.signatures:
        return
    spec = RunSpec(options.torques_nm[0], options.speed_rpm, 0.002)
    simulate(transmission, dataclasses.replace(_run_options(spec, options), settle_s=0.0))


def paper_study(
    options: PaperOptions | None = None,
    transmission=None,
    *,
    progress: Callable[[int, int, str], None] | None = None,
) -> PaperStudy:
    """Run the study on ``transmission`` (default: the paper's).

    ``progress(done, total, label)`` is called after each run. Raises
    :class:`InputError` if a run diverges.
    """
    from ..transmission import paper_transmission

    options = options or PaperOptions()
    transmission = transmission or paper_transmission()
    plan = plan_runs(options)
    distinct: dict[RunSpec, list[str]] = {}
    for role, spec in plan.items():
        distinct.setdefault(spec, []).append(role)
    specs = list(distinct)
    done: dict[RunSpec, RunSummary] = {}

    def finished(summary: RunSummary) -> None:
        done[summary.spec] = summary
        if progress is not None:
            progress(len(done), len(specs), summary.spec.label)

    from ..engine.worker_pool import run_tasks  # workers that die with this process

    run_tasks(
        min(options.workers, os.cpu_count() or 1),
        run_one,
        ((i, (transmission, spec, options)) for i, spec in enumerate(specs)),
        finished,
        describe=lambda i: f"run {specs[i].label}",
        warm_up=lambda: _warm_up(transmission, options),
    )
    runs = {role: done[spec] for spec, roles in distinct.items() for role in roles}
    play = {node: b.radial_play_m for node, b in transmission.bearings.items()}
    return PaperStudy(options, {r: runs[r] for r in plan}, original_model_available(), play)


def _rel(a: float, b: float) -> float:
    return (a - b) / b


def study_numbers(study: PaperStudy) -> dict:
    """The numbers behind the figures, JSON-able (SI units; independent of the number of workers)."""
    o = study.options
    numbers: dict = {"settings": o.settings(), "original_model_available": study.original_model}
    numbers["gmf_hz"] = study[f"sweep:{o.torques_nm[0]:g}"].gmf_hz
    numbers["radial_play_m"] = dict(study.radial_play_m)

    # figure 3: the section-4 experiment
    curves = []
    roles = [("dte:original", "original model")] if study.original_model else []
    roles += [
        ("dte:table", f"pre-calculated table at {o.dte_torque_nm:g} N m"),
        ("dte:wrong_table", f"pre-calculated table at {o.wrong_table_torque_nm:g} N m"),
    ]
    for role, label in roles:
        r = study[role]
        curves.append(
            {
                "role": role.split(":")[1],
                "label": label,
                "dte_rms_m": r.dte_rms_m,
                "dte_ac_rms_m": r.dte_ac_rms_m,
                "dte_mean_m": r.dte_mean_m,
            }
        )
    ref = curves[0]
    differences = []
    for c in curves[1:]:
        differences.append(
            {
                "curve": c["role"],
                "against": ref["role"],
                "dte_rms": _rel(c["dte_rms_m"], ref["dte_rms_m"]),
                "dte_ac_rms": _rel(c["dte_ac_rms_m"], ref["dte_ac_rms_m"]),
            }
        )
    if study.original_model:
        t, w = curves[1], curves[2]
        differences.append(
            {
                "curve": w["role"],
                "against": t["role"],
                "dte_rms": _rel(w["dte_rms_m"], t["dte_rms_m"]),
                "dte_ac_rms": _rel(w["dte_ac_rms_m"], t["dte_ac_rms_m"]),
            }
        )
    numbers["figure3"] = {"torque_nm": o.dte_torque_nm, "curves": curves, "relative_differences": differences}

    # figures 4 and 5: orbits
    def orbit_numbers(r: RunSummary) -> dict:
        d = r.line_of_action
        perp = np.array([d[1], -d[0]])
        out = {}
        for node, xy in r.orbit_xy_m.items():
            xy = xy.astype(float)
            mean = xy.mean(axis=1)
            along, off = d @ xy, perp @ xy
            fx, fy = r.bearing_force_mean_n[node]
            out[node] = {
                "mean_x_m": float(mean[0]),
                "mean_y_m": float(mean[1]),
                "mean_radius_m": float(np.hypot(*mean)),
                "static_x_m": r.static_xy_m[node][0],
                "static_y_m": r.static_xy_m[node][1],
                "loa_pp_m": float(np.ptp(along)),
                "oloa_pp_m": float(np.ptp(off)),
                "oloa_std_m": float(np.std(off)),
                "force_mean_n": float(np.hypot(fx, fy)),
            }
        return out

    numbers["figure4"] = {
        "torques": [{"torque_nm": t, "bearings": orbit_numbers(study[f"sweep:{t:g}"])} for t in o.torques_nm]
    }
    numbers["figure5"] = {
        "torque_nm": o.friction_torque_nm,
        "frictions": [{"friction": f, "bearings": orbit_numbers(study[f"friction:{f:g}"])} for f in o.frictions],
    }

    # figure 6: normalised pair forces
    rows = []
    for t in o.mesh_force_torques_nm:
        r, q = study[f"mesh:{t:g}"], study[f"quasi_static:{t:g}"]
        rows.append(
            {
                "torque_nm": t,
                "normaliser_n": r.pair_normaliser_n,
                "single_contact_fraction": r.single_contact_fraction,
                "single_contact_mean": r.single_contact_mean,
                "pair_force_max": float(r.pair_forces.max()),
                "mesh_force_mean": r.mesh_force_mean_normalised,
                "quasi_static_single_contact_fraction": q.single_contact_fraction,
                "quasi_static_single_contact_mean": q.single_contact_mean,
                "quasi_static_pair_force_max": float(q.pair_forces.max()),
            }
        )
    numbers["figure6"] = {"quasi_static_rpm": o.quasi_static_rpm, "torques": rows}

    # figures 7 and 8: spectra and GMF harmonics of bearing 1b1's force along the line of action
    spectra, bars = [], []
    for t in o.torques_nm:
        r = study[f"sweep:{t:g}"]
        above = r.spectrum_orders > 0.25
        k = int(np.argmax(np.where(above, r.spectrum_n, -1.0)))
        spectra.append(
            {
                "torque_nm": t,
                "largest_line_order": float(r.spectrum_orders[k]),
                "largest_line_n": float(r.spectrum_n[k]),
                "order_resolution": float(r.spectrum_orders[1] - r.spectrum_orders[0]),
            }
        )
        h = r.harmonics_n
        bars.append(
            {
                "torque_nm": t,
                "harmonics_n": [float(v) for v in h],
                "leading_harmonic": int(np.argmax(h)) + 1,
                "half_record_drift": r.harmonics_drift,
            }
        )
    numbers["figure7"] = {"bearing": FORCE_BEARING, "torques": spectra}
    numbers["figure8"] = {"bearing": FORCE_BEARING, "torques": bars}
    return numbers
