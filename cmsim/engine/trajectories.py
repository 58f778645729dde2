"""Run-to-failure trajectories: each unit's fault grown over its duty cycle, and its inspections.

The loads the growth laws read, per duty block (torque T on the output, speed n of the input):

- a root crack (Paris, :func:`cmsim.faults.growth.paris_depth_m`): the root bending stress range of a
  zero-to-maximum cycle per revolution of the cracked gear, the single-pair load F_n = T_gear / r_b
  (:func:`~cmsim.faults.growth.single_pair_force_n`, the largest tooth load over the mesh cycle without
  dynamic factor) at the outer point of single-pair contact of that gear (ISO 6336-3 method B), and the
  tooth's critical-section thickness; the law grows the crack's depth across the tooth, a = q sin(nu) for
  the fault's length q at its angle nu to the centre line (the fault's size is q);
- a flank spall (exponential growth, :func:`~cmsim.faults.growth.spall_width_m`): the Hertz pressure of
  that load at the spall's radius, the line contact of the two involutes there (radii of curvature
  sqrt(r^2 - r_b^2) and the rest of the line of action, :func:`cmsim.contact.hertz.hertz_half_width`),
  one cycle per revolution of the gear;
- a race spall: the most loaded ball's force Q_max = 5 F_r / Z (Stribeck's estimate for a radial ball
  bearing of nominal clearance; T. A. Harris & M. N. Kotzalas, *Essential Concepts of Bearing
  Technology*, 5th ed., CRC 2007, ch. 7) from the bearing's static radial load F_r in the nominal
  machine's static equilibrium at the block's torque, its Hertz pressure on the race
  (:func:`cmsim.contact.hertz.point_contact_pressure_pa`, bearing steel E = 210 GPa, nu = 0.3), one
  cycle per ball pass (BPFO or BPFI orders of the shaft);
- flank wear (Archard, :func:`cmsim.faults.growth.archard_pass_depth_m`): each duty block's own LTCA
  loads at its torque (pressure and sliding over the mesh cycle of the unworn flanks,
  :func:`cmsim.contact.wear.flank_pass_depths`) give the depth per pass at each radius of the worn gear's
  working flank, one pass per revolution of that gear. The worn profile after the blocks so far is the
  sum of each block's per-pass profile times its passes (Archard's law at fixed geometry, linear in the
  passes); its largest depth is the fault's size and fails at ``failure_depth_um``. The geometry is not
  updated with the wear (as :func:`cmsim.contact.wear.grow_flank_wear` does): the growth is then exact
  and piecewise linear, so the failure life that the life and size schedules place their inspections
  by is found in closed form, and every inspection's profile is the wear history that a fault table
  carries exactly (``wear_history``); updating would relieve the most worn band (the driver's start of
  active profile) and lengthen the life somewhat.

The blocks repeat until the fault reaches its failure size (the crack's critical depth, the spall's
failure width). Each unit draws its laws' coefficients (:func:`cmsim.faults.growth.draw_growth_laws`)
from ``default_rng([seed, unit, 0xDE6])``: the trajectory depends on the scenario and the unit only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import InputError
from ..faults import growth
from ..population.units import machine_parts
from ..units import deg_to_rad, rpm_to_hz
from .degradation_section import DegradationSection

__all__ = ["Inspection", "Trajectory", "trajectory", "MAX_BLOCKS"]

#: duty blocks run at most before a fault that has not failed is refused
MAX_BLOCKS = 5000
#: seconds of an hour
SECONDS_PER_HOUR = 3600.0
#: bearing steel's Young's modulus [Pa] and Poisson's ratio
STEEL_E_PA, STEEL_NU = 210e9, 0.3


@dataclass(frozen=True)
class Inspection:
    """One inspection of a unit: its life so far, the fault's size [m], the condition it is measured at."""

    index: int
    life_hours: float
    life_cycles: float
    size_m: float
    torque_nm: float
    speed_rpm: float
    failed: bool
    wear_history: tuple = ()  # flank wear: ((torque_nm, passes), ...) that wore the profile


@dataclass(frozen=True)
class Trajectory:
    unit: int
    inspections: tuple
    failure_hours: float
    failure_cycles: float

    def rul(self, inspection: Inspection) -> tuple[float, float]:
        """(hours, cycles) of useful life left at an inspection."""
        return self.failure_hours - inspection.life_hours, self.failure_cycles - inspection.life_cycles


@dataclass(frozen=True)
class _Load:
    """What a growth law reads in one duty block: the load measure [Pa] and the cycles per hour."""

    stress_pa: float
    cycles_per_hour: float


def _gear_context(machine, gear):
    """(pair, which: 1 or 2, torque factor T_gear / T_load, speed factor n_gear / n_input) of a gear."""
    if hasattr(machine, "gear1"):
        z1, z2 = machine.gear1.teeth, machine.gear2.teeth
        return machine, gear, (z1 / z2 if gear == 1 else 1.0), (1.0 if gear == 1 else z1 / z2)
    from ..dynamics.trains import mesh_torque_factors

    mesh = next(m for m in machine.meshes if gear in (m.driver, m.driven))
    pair = machine.mesh_pair(mesh.name)
    driver = mesh_torque_factors(machine)[mesh.name]
    which = 1 if gear == mesh.driver else 2
    factor = driver if which == 1 else driver * pair.gear2.teeth / pair.gear1.teeth
    speed = abs(machine.speed_factors()[machine.gear(gear).shaft])
    return pair, which, factor, speed


def _tooth_loads(machine, fault: dict, duty) -> tuple[list, float, float]:
    """Per block (stress, cycles per hour) of a gear fault, the tooth's critical-section thickness h and
    the spall's radius (0 for a crack)."""
    from ..contact.hertz import hertz_half_width
    from ..geometry.pair import pair_geometry

    pair, which, torque_factor, speed_factor = _gear_context(machine, fault["gear"])
    geo = pair_geometry(pair)
    tooth = geo.tooth1 if which == 1 else geo.tooth2
    gear = pair.gear1 if which == 1 else pair.gear2
    other = pair.gear2 if which == 1 else pair.gear1
    outer = (
        geo.radius_on_gear1_m(geo.single_contact_end_m)
        if which == 1
        else geo.radius_on_gear2_m(geo.single_contact_start_m)
    )
    section = growth.root_section(tooth, outer)
    loads = []
    radius = 0.0
    if fault["type"] == "spall":
        from .faults import build_faults

        (spall,), _ = build_faults(fault, machine)
        radius = spall.radius_m
    for block in duty.blocks:
        force = growth.single_pair_force_n(block.torque_nm * torque_factor, tooth.base_radius_m)
        per_hour = SECONDS_PER_HOUR * rpm_to_hz(block.speed_rpm) * speed_factor
        if fault["type"] == "root_crack":
            stress = float(growth.root_bending_stress_pa(tooth, gear.face_width_m, force, outer))
        else:
            rho = math.sqrt(max(radius**2 - tooth.base_radius_m**2, 0.0))
            rho_other = geo.line_of_action_length_m - rho
            a = float(
                hertz_half_width(
                    force,
                    gear.face_width_m,
                    rho,
                    rho_other,
                    gear.youngs_modulus_pa,
                    gear.poisson_ratio,
                    other.youngs_modulus_pa,
                    other.poisson_ratio,
                )
            )
            stress = 2.0 * force / (math.pi * gear.face_width_m * a)
        loads.append(_Load(stress, per_hour))
    return loads, section.thickness_m, radius


def _race_loads(machine, fault: dict, duty) -> list:
    """Per block (Hertz pressure of the most loaded ball on the race, ball passes per hour)."""
    from ..contact.hertz import point_contact_pressure_pa
    from ..geometry.bearing import orders_of_bearing
    from .machine import machine_view

    name = fault["bearing"]
    bearing = {key: b for key, _, b in machine_parts(machine)[1]}[name]
    view = machine_view(machine)
    shaft_factor = abs(view.shaft(view.bearing(name).shaft).speed_factor)
    orders = orders_of_bearing(bearing)
    inner = fault["type"] == "inner_race"
    ball_r = bearing.ball_diameter_m / 2.0
    if inner:
        rx = 1.0 / (1.0 / ball_r + 2.0 / bearing.inner_race_diameter_m)
        ry = 1.0 / (1.0 / ball_r - 1.0 / bearing.inner_groove_radius_m)
    else:
        rx = 1.0 / (1.0 / ball_r - 2.0 / bearing.outer_race_diameter_m)
        ry = 1.0 / (1.0 / ball_r - 1.0 / bearing.outer_groove_radius_m)
    loads = []
    for block in duty.blocks:
        radial = _static_bearing_load_n(machine, name, block.torque_nm, block.speed_rpm)
        q_max = 5.0 * radial / bearing.balls
        stress = point_contact_pressure_pa(q_max, rx, ry, STEEL_E_PA, STEEL_NU, STEEL_E_PA, STEEL_NU)
        per_hour = (
            SECONDS_PER_HOUR * rpm_to_hz(block.speed_rpm) * shaft_factor * (orders.bpfi if inner else orders.bpfo)
        )
        loads.append(_Load(stress, per_hour))
    return loads


@lru_cache(maxsize=64)
def _static_bearing_load_n(machine, bearing: str, torque_nm: float, speed_rpm: float) -> float:
    """The static radial load of a bearing [N]: its force in the static equilibrium of the nominal machine."""
    from ..dynamics.options import RunOptions
    from ..dynamics.simulate import output_row, prepare
    from ..io.mesh_tables import table_getters, train_table_getters

    options = RunOptions(torque_nm=torque_nm, speed_rpm=speed_rpm, duration_s=0.01, positions=32)
    if hasattr(machine, "gear1"):
        getters = table_getters(machine, positions=32)
    else:
        getters = train_table_getters(positions=32)
    packed, y0, _ = prepare(machine, options, get_table=getters[0], get_compliance=getters[1])
    out = output_row(packed, y0)
    b = list(packed.bearing_nodes).index(bearing)
    fx, fy = out[packed.row.bearing + 2 * b], out[packed.row.bearing + 2 * b + 1]
    return float(math.hypot(fx, fy))


def _crack_projection(section: DegradationSection) -> float:
    """sin(nu): a root crack of length q at nu to the tooth's centre line is q sin(nu) deep across the
    tooth, the depth the Paris law's edge-crack factor reads and the cracked section of the tooth's
    compliance loses (:class:`cmsim.contact.compliance.AnalyticCompliance`)."""
    return math.sin(deg_to_rad(float(section.fault["angle_deg"])))


def _law_functions(section: DegradationSection, laws, thickness_m: float):
    """(advance(size, cycles, stress), cycles_to_failure(size, stress)) of the section's fault."""
    if section.fault["type"] == "root_crack":
        across = _crack_projection(section)

        def advance(size, cycles, stress):
            depth = growth.paris_depth_m(
                size * across, cycles, stress_range_pa=stress, thickness_m=thickness_m, law=laws.paris
            )
            return float(depth) / across

        def to_failure(size, stress):
            return growth.paris_cycles_to_failure(
                size * across, stress_range_pa=stress, thickness_m=thickness_m, law=laws.paris
            )

    else:

        def advance(size, cycles, stress):
            return float(growth.spall_width_m(size, cycles, stress, laws.spall))

        def to_failure(size, stress):
            return growth.spall_cycles_to_failure(size, stress, laws.spall)

    return advance, to_failure


def _check_failure_size(machine, section: DegradationSection, laws, thickness_m: float) -> None:
    """Refuse a fault whose failure size the fault model cannot hold (a crack through the tooth, a spall
    wider than the flank or the race allows), and an initial size at or beyond it."""
    from .faults import parse_faults

    fault, key = section.fault, section.size_key
    if fault["type"] == "root_crack":
        largest = laws.paris.critical_fraction * thickness_m / _crack_projection(section)
    else:
        largest = laws.spall.failure_width_m
    if not float(fault[key]) * 1e-3 < largest:
        raise InputError(
            f"degradation.fault.{key}",
            f"{fault[key]!r} is not below the failure size {largest * 1e3:.4g} mm; allowed: a smaller initial size",
        )
    try:
        parse_faults([{**fault, key: largest * 1e3}], machine)
    except InputError as exc:
        what = "critical_fraction" if fault["type"] == "root_crack" else "failure_width_mm"
        raise InputError(f"degradation.{what}", f"the fault at failure: {exc.reason}") from None


def _times_of_sizes(starts, loads, advance, to_failure, failure_cycles: float, count: int) -> list[float]:
    """Hours at which the size reaches each of ``count`` sizes equally spaced from the initial to the failure
    size, the last (failure) left out: within a block at one stress, the cycles from a to b are
    N_f(a) - N_f(b) (both laws' cycles to failure at that stress)."""
    h_last, n_last, a_last, b_last = starts[-1]
    a_fail = advance(a_last, failure_cycles - n_last, loads[b_last].stress_pa)
    sizes = [s[2] for s in starts]
    times = []
    for target in np.linspace(starts[0][2], a_fail, count)[:-1]:
        j = max(0, int(np.searchsorted(sizes, target, side="right")) - 1)
        h0, _, a0, b = starts[j]
        load = loads[b]
        n = max(to_failure(a0, load.stress_pa) - to_failure(float(target), load.stress_pa), 0.0)
        times.append(h0 + n / load.cycles_per_hour)
    return times


def trajectory(machine, section: DegradationSection, unit: int) -> Trajectory:
    """Grow unit ``unit``'s fault over the repeated duty cycle to failure; its inspections (module doc).

    Raises
    ------
    InputError
        At ``degradation.duty`` if the fault does not fail within :data:`MAX_BLOCKS` blocks.
    """
    fault, duty = section.fault, section.duty
    rng = np.random.default_rng([section.seed, unit, 0xDE6])
    laws = growth.draw_growth_laws(rng, paris=section.paris, spall=section.spall, scatter=section.scatter)
    if fault["type"] == "flank_wear":
        return _wear_trajectory(machine, section, unit, laws.wear.coefficient_m2_per_n)
    thickness = 0.0
    if fault["type"] in ("root_crack", "spall"):
        loads, thickness, _ = _tooth_loads(machine, fault, duty)
    else:
        loads = _race_loads(machine, fault, duty)
    advance, to_failure = _law_functions(section, laws, thickness)
    size = float(fault[section.size_key]) * 1e-3
    _check_failure_size(machine, section, laws, thickness)
    hours = cycles = 0.0
    starts = []  # (hours, cycles, size, block) at each block's start
    nb = len(duty.blocks)
    # the fault fails within as many repeats of the cycle as its fastest block alone would need (every
    # block only adds growth): refuse a history that long before running it
    repeats = min(
        to_failure(size, ld.stress_pa) / (b.hours * ld.cycles_per_hour)
        for b, ld in zip(duty.blocks, loads, strict=True)
    )
    if not repeats * nb <= MAX_BLOCKS:
        raise InputError(
            "degradation.duty",
            f"unit {unit}: the fault would need more than {MAX_BLOCKS} duty blocks to fail (its fastest block alone "
            f"{repeats:.3g} repeats of the cycle); allowed: longer blocks, a heavier duty or a larger initial size",
        )
    for k in range(MAX_BLOCKS + nb):
        block, load = duty.blocks[k % nb], loads[k % nb]
        n_block = block.hours * load.cycles_per_hour
        starts.append((hours, cycles, size, k % nb))
        left = to_failure(size, load.stress_pa)
        if left <= n_block:
            failure_hours, failure_cycles = hours + left / load.cycles_per_hour, cycles + left
            break
        size = advance(size, n_block, load.stress_pa)
        hours, cycles = hours + block.hours, cycles + n_block
    else:  # pragma: no cover - bounded above
        raise InputError("degradation.duty", f"unit {unit}: the fault has not failed after {MAX_BLOCKS} duty blocks")
    times = _inspection_times(section, unit, failure_hours)
    if times is None:  # at sizes equally spaced to the failure size
        times = _times_of_sizes(starts, loads, advance, to_failure, failure_cycles, section.inspections)
        times.append(failure_hours)
    starts_h = [s[0] for s in starts]
    inspections = []
    for i, t in enumerate(times):
        j = max(0, int(np.searchsorted(starts_h, t, side="right")) - 1)
        h0, n0, a0, b = starts[j]
        load = loads[b]
        last = i == len(times) - 1
        n = (failure_cycles - n0) if last else (t - h0) * load.cycles_per_hour
        size_i = advance(a0, n, load.stress_pa) if n > 0 else a0
        block = duty.blocks[b]
        at = section.inspect_at or {"torque_nm": block.torque_nm, "speed_rpm": block.speed_rpm}
        inspections.append(Inspection(i, float(t), float(n0 + n), size_i, at["torque_nm"], at["speed_rpm"], last))
    return Trajectory(unit, tuple(inspections), float(failure_hours), float(failure_cycles))


def _inspection_times(section: DegradationSection, unit: int, failure_hours: float) -> list[float] | None:
    """The inspection hours of the life schedule or of ``every_hours`` (None for the size schedule)."""
    if section.every_hours is not None:
        times = list(np.arange(0.0, failure_hours, section.every_hours))
        if len(times) >= 500:
            raise InputError(
                "degradation.every_hours",
                f"gives {len(times)} inspections before unit {unit} fails at {failure_hours:.4g} h; "
                "allowed: at most 500",
            )
        return [*times, failure_hours]
    if section.schedule == "size":
        return None
    return list(np.linspace(0.0, failure_hours, section.inspections))


def _wear_trajectory(machine, section: DegradationSection, unit: int, coefficient_m2_per_n: float) -> Trajectory:
    """A unit's flank wear over the repeated duty to its failure depth, and its inspections (module doc).

    The state is the passes N_T of the worn flank at each load torque T so far (an initial depth counts as
    passes of its own shape); the profile is k sum_T N_T h(T) at the radii of
    :func:`~cmsim.contact.wear.flank_pass_depths`, its size the largest depth. Within a block the profile
    grows linearly, so the time it first reaches a depth is the least over the radii of (depth - P_i) / rate_i.
    """
    from ..contact.wear import flank_pass_depths
    from .faults import WEAR_TORQUE_NM, wear_context

    fault, duty, k = section.fault, section.duty, coefficient_m2_per_n
    pair, which, torque_factor, speed_factor = wear_context(machine, fault["gear"], fault.get("mesh"))
    shape = fault.get("wear_history") or [{"torque_nm": fault.get("wear_torque_nm", WEAR_TORQUE_NM), "passes": 1.0}]
    torques = sorted({b.torque_nm for b in duty.blocks} | {e["torque_nm"] for e in shape})
    per_pass = {t: k * np.asarray(flank_pass_depths(pair, which, t * torque_factor)[1]) for t in torques}
    passes = dict.fromkeys(torques, 0.0)
    depth0 = fault["depth_um"] * 1e-6
    if depth0 > 0.0:  # the initial wear as passes of its shape's loads: scaled to its largest depth
        initial = sum(e["passes"] * per_pass[e["torque_nm"]] for e in shape)
        for e in shape:
            passes[e["torque_nm"]] += e["passes"] * depth0 / float(np.max(initial))

    def profile(state: dict) -> np.ndarray:
        return sum(state[t] * per_pass[t] for t in torques)

    def first_reach(start: np.ndarray, rate: np.ndarray, depth: float) -> float:
        """Hours after ``start`` at which the profile growing at ``rate`` [m/h] first reaches ``depth``."""
        grows = rate > 0.0
        return float(np.min(np.maximum(depth - start[grows], 0.0) / rate[grows])) if grows.any() else math.inf

    blocks = duty.blocks
    per_hour = [SECONDS_PER_HOUR * rpm_to_hz(b.speed_rpm) * speed_factor for b in blocks]
    rates = [per_pass[b.torque_nm] * n for b, n in zip(blocks, per_hour, strict=True)]  # [m/h]
    failure = section.failure_depth_m
    start = profile(passes)
    repeats = min(first_reach(start, r, failure) / b.hours for b, r in zip(blocks, rates, strict=True))
    nb = len(blocks)
    if not repeats * nb <= MAX_BLOCKS:
        raise InputError(
            "degradation.duty",
            f"unit {unit}: the wear would need more than {MAX_BLOCKS} duty blocks to fail (its fastest block alone "
            f"{repeats:.3g} repeats of the cycle); allowed: longer blocks, a heavier duty, a larger wear "
            "coefficient or a smaller failure_depth_um",
        )
    hours = cycles = 0.0
    starts = []  # (hours, cycles, passes, profile, block) at each block's start
    for j in range(MAX_BLOCKS + nb):
        b = j % nb
        p = profile(passes)
        starts.append((hours, cycles, dict(passes), p, b))
        left = first_reach(p, rates[b], failure)
        if left <= blocks[b].hours:
            failure_hours = hours + left
            break
        passes[blocks[b].torque_nm] += blocks[b].hours * per_hour[b]
        hours, cycles = hours + blocks[b].hours, cycles + blocks[b].hours * per_hour[b]
    else:  # pragma: no cover - bounded above
        raise InputError("degradation.duty", f"unit {unit}: the wear has not failed after {MAX_BLOCKS} duty blocks")
    times = _inspection_times(section, unit, failure_hours)
    if times is None:  # at depths equally spaced from the initial to the failure depth
        ends = [float(np.max(s[3] + rates[s[4]] * blocks[s[4]].hours)) for s in starts]
        times = []
        for target in np.linspace(float(np.max(starts[0][3])), failure, section.inspections)[:-1]:
            j = next(i for i, end in enumerate(ends) if end >= target or i == len(ends) - 1)
            h0, _, _, p, b = starts[j]
            times.append(h0 + min(first_reach(p, rates[b], float(target)), blocks[b].hours))
        times.append(failure_hours)
    starts_h = [s[0] for s in starts]
    inspections = []
    for i, t in enumerate(times):
        last = i == len(times) - 1
        j = len(starts) - 1 if last else max(0, int(np.searchsorted(starts_h, t, side="right")) - 1)
        h0, n0, state, _, b = starts[j]
        dt = (failure_hours if last else t) - h0
        state = {**state, blocks[b].torque_nm: state[blocks[b].torque_nm] + dt * per_hour[b]}
        size = float(np.max(profile(state)))
        at = section.inspect_at or {"torque_nm": blocks[b].torque_nm, "speed_rpm": blocks[b].speed_rpm}
        history = tuple((t_, n) for t_, n in state.items() if n > 0.0)
        inspections.append(
            Inspection(i, float(t), float(n0 + dt * per_hour[b]), size, at["torque_nm"], at["speed_rpm"], last, history)
        )
    failure_cycles = starts[-1][1] + (failure_hours - starts[-1][0]) * per_hour[starts[-1][4]]
    return Trajectory(unit, tuple(inspections), float(failure_hours), float(failure_cycles))


def inspection_labels(traj: Trajectory, inspection: Inspection) -> dict:
    """The run-to-failure columns of a record (``inspection``, ``life_hours``, ``life_cycles``,
    ``fault_size``, ``fault_size_unit``, ``rul_hours``, ``rul_cycles``, ``failed``)."""
    rul_h, rul_n = traj.rul(inspection)
    return {
        "inspection": inspection.index,
        "life_hours": inspection.life_hours,
        "life_cycles": inspection.life_cycles,
        "fault_size": inspection.size_m,
        "fault_size_unit": "m",
        "rul_hours": max(rul_h, 0.0),
        "rul_cycles": max(rul_n, 0.0),
        "failed": inspection.failed,
    }
