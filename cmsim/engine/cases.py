"""Cases: the points of a sweep times their repeats, each with a stable id, seed and split.

A point's id is the SHA-256 of the canonical JSON of its parameters (and of the
transmission and the record settings), so it does not depend on the order of
the sweep, on the number of workers, on a resume, or on other points being
added. Each record (point x repeat) draws its randomness from
``numpy.random.default_rng([case_uid, repeat, root_seed, stream])``.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from ..dynamics.options import RunOptions
from ..errors import InputError
from ..validation import field_default
from .scenario import AXES, Scenario

__all__ = ["Case", "expand_cases", "point_id", "DEFAULTS"]

#: value of an axis that the sweep does not list: the run's default (friction: None, the transmission's
#: friction_coefficient, resolved by :func:`expand_cases` so that the cases table holds the value used)
DEFAULTS = {
    name: field_default(RunOptions, name) for name in ("friction", "cage_slip", "cage_slip_mean", "mesh_torque_nm")
}


@dataclass(frozen=True)
class Case:
    """One record to generate."""

    record_id: str
    case_id: str  # the point (all repeats share it); also the leakage-safe group id
    case_uid: int
    repeat: int
    params: dict  # torque_nm, speed_rpm, friction, cage_slip, cage_slip_mean, mesh_torque_nm, fault (, unit)
    split: str
    by_unit: bool = False  # group by the unit: a population of several units

    @property
    def unit(self) -> int | None:
        """The unit (machine) of a population the record belongs to; None without [population]."""
        return self.params.get("unit")

    @property
    def group_id(self) -> str:
        """The leakage-safe group: the unit where a population has several (every record of one machine
        together), else the point (all its repeats together)."""
        return f"unit{self.unit:05d}" if self.by_unit else self.case_id

    def seed(self, root_seed: int, stream: int) -> list[int]:
        """Entropy of one random stream of this record (0: dynamics, 1: sensors, 2: the speed fluctuation)."""
        return [self.case_uid, self.repeat, root_seed, stream]


def point_id(params: dict, scenario: Scenario) -> str:
    """Hex id of a sweep point: hash of its parameters, the transmission, record and model settings."""
    identity = {
        "params": params,
        "transmission": scenario.resolved["transmission"],
        "record": scenario.resolved["record"],
        "model": scenario.resolved["model"],
        "sensors": scenario.resolved["sensors"],
    }
    for key in ("profile", "input", "load", "population"):
        if key in scenario.resolved:
            identity[key] = scenario.resolved[key]
    text = json.dumps(identity, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _points(scenario: Scenario) -> list[dict]:
    if scenario.degradation.fault is not None:
        return _inspection_points(scenario)
    names = [a.name for a in scenario.axes]
    if scenario.sweep_mode == "grid":
        combos = itertools.product(*(a.values for a in scenario.axes))
        rows = [dict(zip(names, c, strict=True)) for c in combos]
    else:
        rng = np.random.default_rng([scenario.seed, 0x5EED])
        n, d = scenario.samples, len(scenario.axes)
        if scenario.sweep_mode == "lhs":
            u = qmc.LatinHypercube(d=d, seed=rng).random(n)
        else:
            u = rng.random((n, d))
        rows = []
        for k in range(n):
            row = {}
            for j, a in enumerate(scenario.axes):
                if a.is_range:
                    row[a.name] = float(a.low + u[k, j] * (a.high - a.low))
                else:  # a list in random mode: a choice among its values
                    row[a.name] = float(a.values[min(int(u[k, j] * len(a.values)), len(a.values) - 1)])
            rows.append(row)
    points = []
    for row in rows:
        for fault in scenario.faults:
            params = {name: row.get(name, DEFAULTS.get(name)) for name in AXES}
            if params["friction"] is None:
                params["friction"] = scenario.machine.friction_coefficient
            for name in ("torque_nm", "speed_rpm"):
                if name in scenario.profiles:  # the nominal value of a profile: its largest
                    params[name] = float(scenario.profiles[name].maximum())
            if scenario.drive.motor is not None:  # the motor's speed at the case's load
                params["speed_rpm"] = motor_speed_rpm(scenario, params["torque_nm"])
            params["fault"] = dict(fault)
            points.extend(_units_of(scenario, params))
    return points


def _inspection_points(scenario: Scenario) -> list[dict]:
    """The points of a [degradation]: every inspection of every unit (its fault at its grown size, measured at
    its condition; :mod:`cmsim.engine.trajectories`) times the other axes' grid."""
    from .trajectories import inspection_labels, trajectory

    section = scenario.degradation
    others = [a for a in scenario.axes if a.name not in ("torque_nm", "speed_rpm")]
    points = []
    for unit in range(section.units):
        traj = trajectory(scenario.machine, section, unit)
        for inspection in traj.inspections:
            for combo in itertools.product(*(a.values for a in others)):
                row = dict(zip([a.name for a in others], combo, strict=True))
                params = {name: row.get(name, DEFAULTS.get(name)) for name in AXES}
                if params["friction"] is None:
                    params["friction"] = scenario.machine.friction_coefficient
                params["torque_nm"], params["speed_rpm"] = inspection.torque_nm, inspection.speed_rpm
                params["fault"] = section.grown_fault(inspection.size_m, inspection.wear_history)
                params["unit"] = unit
                params["life"] = inspection_labels(traj, inspection)
                points.append(params)
    return points


def _units_of(scenario: Scenario, params: dict) -> list[dict]:
    """The point once per unit of the scenario's population (its ``unit``), or once without one."""
    spec = scenario.population.spec
    if spec is None:
        return [params]
    return [{**params, "unit": u} for u in range(spec.units)]


def motor_speed_rpm(scenario: Scenario, torque_nm: float) -> float:
    """The input speed [rpm] of a motor-driven case at a load torque [N m]: the motor's steady speed
    without losses, or its no-load speed at the highest supply for a start from rest or a supply
    profile (:func:`cmsim.dynamics.drive_pack.resolve_drive`).

    Raises
    ------
    InputError
        If the motor cannot carry the load (``input.*``).
    """
    from ..dynamics.options import RunOptions
    from ..dynamics.simulate import resolved_options

    profile = scenario.profiles.get("torque_nm")
    options = RunOptions(
        torque_nm=torque_nm,
        speed_rpm=1000.0,  # replaced by the motor's
        duration_s=scenario.duration_s,
        sample_rate_hz=scenario.sample_rate_hz,
        settle_s=scenario.settle_s,
        torque_profile=profile,
        **scenario.drive.options,
    )
    try:
        return float(resolved_options(scenario.machine, options).speed_rpm)
    except InputError as error:  # the motor's field, named as in [input]
        field = error.field.split(".", 1)[1] if "." in error.field else ""
        raise InputError(f"input.{field}" if field else "input", error.reason) from None


def _split(scenario: Scenario, case_id: str, params: dict) -> str:
    if scenario.split_method == "none":
        return "train"
    if scenario.split_method == "holdout":
        return "test" if params[scenario.split_axis] in scenario.split_values else "train"
    if scenario.split_method == "units":
        return "test" if params["unit"] in scenario.split_values else "train"
    # random, per point (all repeats together): a uniform number from the point's own id
    u = int(hashlib.sha256(f"{scenario.seed}:{case_id}".encode()).hexdigest()[:13], 16) / 16**13
    return "test" if u < scenario.test_fraction else "train"


def expand_cases(scenario: Scenario) -> list[Case]:
    """All records of the scenario, sorted by record id (a stable, order-free order)."""
    cases = []
    seen = set()
    by_unit = scenario.unit_count > 1
    for params in _points(scenario):
        cid = point_id(params, scenario)
        if cid in seen:  # the same point twice (random draws of a small choice list)
            continue
        seen.add(cid)
        split = _split(scenario, cid, params)
        for r in range(scenario.repeats):
            cases.append(
                Case(
                    record_id=f"{cid}-{r:04d}",
                    case_id=cid,
                    case_uid=int(cid, 16),
                    repeat=r,
                    params=params,
                    split=split,
                    by_unit=by_unit,
                )
            )
    cases.sort(key=lambda c: c.record_id)
    return cases
