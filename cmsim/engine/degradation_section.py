"""[degradation]: a fault that grows with the load cycles of a duty cycle, inspected along each unit's life.

Keys:

- ``fault``: one fault table whose size grows: ``root_crack`` (its ``depth_mm`` the initial depth;
  Paris law), ``spall`` (``width_mm``; on the flank), ``outer_race`` or ``inner_race`` (``width_mm``;
  the race's spall), ``flank_wear`` (``depth_um``, the largest worn depth, may be 0; Archard's law over the
  duty's loads; ``wear_torque_nm`` or ``wear_history`` shape a worn depth at the start), with the other keys
  of that fault type (:mod:`cmsim.engine.faults`);
- ``duty``: the duty cycle, a list of ``{hours, torque_nm, speed_rpm}`` blocks repeated until failure;
- ``inspections`` (default 20: equally spaced in each unit's life from 0 to its failure, the last at
  failure; or, with ``schedule = "size"``, at sizes equally spaced from the initial to the failure size)
  or ``every_hours`` (an inspection every so many hours until failure, the last at failure);
- ``inspect_at``: ``{torque_nm, speed_rpm}``, the condition each record is measured at (default: the
  duty block running at the inspection);
- ``units``: the units that degrade (default: the [population]'s, else 1), each with its own draw of the
  laws' coefficients; ``seed`` (default the scenario's);
- ``scatter``: coefficients of variation of the laws (:class:`cmsim.faults.growth.GrowthScatter`);
- ``critical_fraction`` (a root crack's failure depth over the tooth's critical-section thickness,
  default 0.6), ``failure_width_mm`` (a spall's width at failure, default 3) or ``failure_depth_um`` (flank
  wear's largest depth at failure, default :data:`FAILURE_DEPTH_UM`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..errors import InputError
from ..faults.growth import DutyBlock, DutyCycle, GrowthScatter, ParisLaw, SpallGrowth
from ..validation import check_int, check_keys, check_real, describe, field_default

__all__ = ["DegradationSection", "FAILURE_DEPTH_UM", "GROWING", "MAX_INSPECTIONS", "MAX_WEAR_MODULES"]

#: the fault types that grow and their size key
GROWING = {
    "root_crack": "depth_mm",
    "spall": "width_mm",
    "outer_race": "width_mm",
    "inner_race": "width_mm",
    "flank_wear": "depth_um",
}
#: flank wear's default failure depth [um]: the profile form tolerance f_falpha of ISO 1328-1:1995 at grade 8
#: for modules of 2 to 6 mm and diameters of 50 to 200 mm is 12 to 22 um (5.4 to 9.5 um at grade 5, times
#: 2^1.5): a flank worn 20 um deep has left the accuracy class a general-purpose industrial gear is made to,
#: and its transmission error has grown by as much (the wear opens the gap one for one); wear studies
#: report worn depths of this order at the end of their tests (P. Bajpai, A. Kahraman & N. E. Anderson,
#: J. Tribol. 126 (2004) 597-605)
FAILURE_DEPTH_UM = 20.0
#: the deepest flank wear the model holds, in modules of the worn gear: the LTCA keeps the unworn tooth's
#: compliance, and a tooth thinned by 0.05 m on the flank (about 3 % of a full-depth tooth's thickness at
#: the pitch circle, 1.57 m) is within about 10 % of its bending stiffness (which goes as thickness cubed)
MAX_WEAR_MODULES = 0.05
#: the most inspections of one unit
MAX_INSPECTIONS = 500

_KEYS = (
    "fault",
    "duty",
    "inspections",
    "schedule",
    "every_hours",
    "inspect_at",
    "units",
    "seed",
    "scatter",
    "critical_fraction",
    "failure_width_mm",
    "failure_depth_um",
)
_SCATTER = tuple(f.name for f in dataclasses.fields(GrowthScatter))


@dataclass(frozen=True)
class DegradationSection:
    """The parsed [degradation] (``fault`` None: no degradation)."""

    fault: dict | None = None
    duty: DutyCycle | None = None
    inspections: int = 20
    schedule: str = "life"
    every_hours: float | None = None
    inspect_at: dict | None = None
    units: int = 1
    seed: int = 0
    scatter: GrowthScatter = GrowthScatter()
    paris: ParisLaw = ParisLaw()
    spall: SpallGrowth = SpallGrowth()
    failure_depth_m: float = FAILURE_DEPTH_UM * 1e-6

    @property
    def size_key(self) -> str:
        return GROWING[self.fault["type"]]

    def grown_fault(self, size_m: float, wear_history: tuple = ()) -> dict:
        """The fault table at a grown size [m]: a crack's depth; a spall's width, and its depth in proportion
        (a spall grows self-similarly: its depth keeps its ratio to the width, as the ball or the mating
        flank breaks out the material at the spall's trailing edge); flank wear's largest depth and the
        ``wear_history`` ((torque_nm, passes), ...) that wore it (none: the initial fault's shape)."""
        if self.fault["type"] == "flank_wear":
            out = {**self.fault, "depth_um": size_m * 1e6}
            if wear_history:
                out.pop("wear_torque_nm", None)
                out["wear_history"] = [{"torque_nm": float(t), "passes": float(n)} for t, n in wear_history]
            return out
        out = {**self.fault, self.size_key: size_m * 1e3}
        if self.fault["type"] != "root_crack":
            out["depth_um"] = self.fault["depth_um"] * size_m * 1e3 / self.fault[self.size_key]
        return out

    @classmethod
    def from_mapping(cls, data: dict, machine, root_seed: int, population_units: int) -> DegradationSection:
        if "degradation" not in data:
            return cls()
        table = data["degradation"]
        if not isinstance(table, dict):
            raise InputError("degradation", f"{describe(table)}, expected a table")
        check_keys(table, _KEYS, "degradation")
        fault = _fault(table, machine)
        duty = _duty(table)
        if "inspections" in table and "every_hours" in table:
            raise InputError("degradation.every_hours", "is given with 'inspections'; allowed: one of them")
        inspections = check_int(
            "degradation.inspections",
            table.get("inspections", field_default(cls, "inspections")),
            ge=2,
            le=MAX_INSPECTIONS,
        )
        schedule = table.get("schedule", "life")
        if schedule not in ("life", "size"):
            raise InputError("degradation.schedule", f"{describe(schedule)} is not allowed; allowed: life, size")
        if "schedule" in table and "every_hours" in table:
            raise InputError("degradation.schedule", "is for 'inspections', not 'every_hours'")
        every = None
        if "every_hours" in table:
            every = check_real("degradation.every_hours", table["every_hours"], gt=0.0)
        inspect_at = None
        if "inspect_at" in table:
            at = table["inspect_at"]
            if not isinstance(at, dict):
                raise InputError("degradation.inspect_at", f"{describe(at)}, expected a table {{torque_nm, speed_rpm}}")
            check_keys(at, ("torque_nm", "speed_rpm"), "degradation.inspect_at")
            for key in ("torque_nm", "speed_rpm"):
                if key not in at:
                    raise InputError(f"degradation.inspect_at.{key}", "is missing")
            inspect_at = {
                "torque_nm": check_real("degradation.inspect_at.torque_nm", at["torque_nm"], gt=0.0),
                "speed_rpm": check_real("degradation.inspect_at.speed_rpm", at["speed_rpm"], gt=0.0),
            }
        units = check_int("degradation.units", table.get("units", max(population_units, 1)), ge=1, le=10_000)
        if population_units and units != population_units:
            raise InputError(
                "degradation.units",
                f"{units} differs from [population] units = {population_units}; allowed: the population's (or none)",
            )
        seed = check_int("degradation.seed", table.get("seed", root_seed), ge=0, le=2**63 - 1)
        scatter_t = table.get("scatter", {})
        if not isinstance(scatter_t, dict):
            raise InputError("degradation.scatter", f"{describe(scatter_t)}, expected a table")
        check_keys(scatter_t, _SCATTER, "degradation.scatter")
        try:
            scatter = GrowthScatter(**scatter_t)
        except InputError as exc:
            raise exc.at("degradation.scatter") from None
        paris, spall = ParisLaw(), SpallGrowth()
        if "critical_fraction" in table:
            if fault["type"] != "root_crack":
                raise InputError("degradation.critical_fraction", "is only for a root_crack")
            fraction = check_real("degradation.critical_fraction", table["critical_fraction"], gt=0.0, le=0.6)
            paris = dataclasses.replace(paris, critical_fraction=fraction)
        failure_depth = field_default(cls, "failure_depth_m")
        if "failure_depth_um" in table:
            if fault["type"] != "flank_wear":
                raise InputError("degradation.failure_depth_um", "is only for flank_wear")
            failure_depth = check_real("degradation.failure_depth_um", table["failure_depth_um"], gt=0.0) * 1e-6
        if fault["type"] == "flank_wear":
            _check_wear_depths(fault, machine, failure_depth, given="failure_depth_um" in table)
        if fault["type"] != "root_crack" and "depth_um" not in fault:
            raise InputError("degradation.fault.depth_um", "is missing")
        if "failure_width_mm" in table:
            if fault["type"] in ("root_crack", "flank_wear"):
                raise InputError("degradation.failure_width_mm", "is only for a spall or a race defect")
            width = check_real("degradation.failure_width_mm", table["failure_width_mm"], gt=0.0, le=50.0)
            spall = dataclasses.replace(spall, failure_width_m=width * 1e-3)
        return cls(
            fault, duty, inspections, schedule, every, inspect_at, units, seed, scatter, paris, spall, failure_depth
        )

    def torques_nm(self) -> list[float]:
        """The load torques the records are measured at [N m]."""
        if self.inspect_at is not None:
            return [self.inspect_at["torque_nm"]]
        return sorted({b.torque_nm for b in self.duty.blocks})

    def speeds_rpm(self) -> list[float]:
        """The input speeds the records are measured at [rpm]."""
        if self.inspect_at is not None:
            return [self.inspect_at["speed_rpm"]]
        return sorted({b.speed_rpm for b in self.duty.blocks})

    def resolved(self) -> dict | None:
        if self.fault is None:
            return None
        out = {
            "fault": dict(self.fault),
            "duty": [dataclasses.asdict(b) for b in self.duty.blocks],
            "units": self.units,
            "seed": self.seed,
            "scatter": dataclasses.asdict(self.scatter),
        }
        if self.every_hours is not None:
            out["every_hours"] = self.every_hours
        else:
            out["inspections"] = self.inspections
            out["schedule"] = self.schedule
        if self.inspect_at is not None:
            out["inspect_at"] = dict(self.inspect_at)
        if self.fault["type"] == "root_crack":
            out["critical_fraction"] = self.paris.critical_fraction
        elif self.fault["type"] == "flank_wear":
            out["failure_depth_um"] = self.failure_depth_m * 1e6
        else:
            out["failure_width_mm"] = self.spall.failure_width_m * 1e3
        return out


def _fault(table: dict, machine) -> dict:
    from .faults import parse_faults

    fault = table.get("fault")
    if not isinstance(fault, dict):
        raise InputError("degradation.fault", f"{describe(fault)}, expected a fault table {{type = ..., ...}}")
    kind = fault.get("type")
    if kind not in GROWING:
        raise InputError(
            "degradation.fault.type",
            f"{kind!r} does not grow; allowed: {', '.join(GROWING)}",
        )
    key = GROWING[kind]
    if isinstance(fault.get(key), list):
        raise InputError(f"degradation.fault.{key}", "is the initial size: one value, not a list")
    try:
        (variant,) = parse_faults([fault], machine)
    except InputError as exc:
        field = exc.field.replace("faults[0]", "degradation.fault", 1)
        raise InputError(field, exc.reason) from None
    return variant


def _check_wear_depths(fault: dict, machine, failure_depth_m: float, given: bool) -> None:
    """Refuse a flank wear failure depth the model cannot hold (:data:`MAX_WEAR_MODULES` of the worn gear's
    module) and an initial depth not below the failure depth."""
    from .faults import wear_context

    pair, which, _, _ = wear_context(machine, fault["gear"], fault.get("mesh"))
    module = (pair.gear1 if which == 1 else pair.gear2).module_m
    largest = min(MAX_WEAR_MODULES * module, 1e-3)
    if not failure_depth_m < largest:
        where = "degradation.failure_depth_um" if given else "degradation.fault.gear"
        raise InputError(
            where,
            f"flank wear fails at {failure_depth_m * 1e6:.4g} um, not below the deepest the model holds on this "
            f"gear ({largest * 1e6:.4g} um, {MAX_WEAR_MODULES} x its module); allowed: a smaller failure_depth_um",
        )
    if not fault["depth_um"] * 1e-6 < failure_depth_m:
        raise InputError(
            "degradation.fault.depth_um",
            f"{fault['depth_um']!r} is not below the failure depth {failure_depth_m * 1e6:.4g} um; "
            "allowed: a smaller initial depth",
        )


def _duty(table: dict) -> DutyCycle:
    duty = table.get("duty")
    if not isinstance(duty, list) or not duty:
        raise InputError("degradation.duty", f"{describe(duty)}, expected a list of {{hours, torque_nm, speed_rpm}}")
    blocks = []
    for i, block in enumerate(duty):
        where = f"degradation.duty[{i}]"
        if not isinstance(block, dict):
            raise InputError(where, f"{describe(block)}, expected a table {{hours, torque_nm, speed_rpm}}")
        check_keys(block, ("hours", "torque_nm", "speed_rpm"), where)
        for key in ("hours", "torque_nm", "speed_rpm"):
            if key not in block:
                raise InputError(f"{where}.{key}", "is missing")
        blocks.append(
            DutyBlock(
                check_real(f"{where}.hours", block["hours"], gt=0.0),
                check_real(f"{where}.torque_nm", block["torque_nm"], gt=0.0),
                check_real(f"{where}.speed_rpm", block["speed_rpm"], gt=0.0),
            )
        )
    return DutyCycle(tuple(blocks))
