"""The machine a scenario runs, as the engine sees it: its shafts, meshes and bearings, and their names.

A scenario's machine is the seed's one-stage :class:`~cmsim.transmission.Transmission`
(every dataset name as before: ``shaft1_hz``, ``gmf_hz``, ``tacho1``, features
``GMF2``) or a multi-mesh :class:`~cmsim.drivetrain.Drivetrain`, whose names
come from its elements: cases columns ``shaft_<shaft>_hz`` and
``gmf_<mesh>_hz``, tacho channels ``tacho_<shaft>``, mesh features prefixed by
the mesh (``m1_GMF2``). :func:`machine_view` gives both in one form, so that the
frequencies, features and limits are written once.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

from ..drivetrain import Drivetrain, drivetrain_from_transmission
from ..geometry.bearing import orders_of_bearing
from ..nodes import BEARING_NODES
from ..units import rpm_to_hz

__all__ = ["BearingInfo", "MachineView", "MeshInfo", "ShaftInfo", "machine_view", "reference_frequencies"]


@dataclass(frozen=True)
class ShaftInfo:
    """A shaft: its name, nominal speed over the input's (signed), its cases column and its tacho channel."""

    name: str
    speed_factor: float
    column: str
    tacho: str


@dataclass(frozen=True)
class MeshInfo:
    """A mesh: its name, gears, their teeth and shafts, its cases column and its features' prefix."""

    name: str
    driver: str
    driven: str
    driver_teeth: int
    driven_teeth: int
    driver_shaft: str
    driven_shaft: str
    column: str
    prefix: str

    def teeth_on(self, shaft: str) -> int:
        """Teeth of the mesh's gear on ``shaft``."""
        return self.driver_teeth if shaft == self.driver_shaft else self.driven_teeth


@dataclass(frozen=True)
class BearingInfo:
    """A bearing: its name (the channels' and the faults'), its shaft and the bearing."""

    name: str
    shaft: str
    bearing: object


@dataclass(frozen=True, eq=False)
class MachineView:
    """Shafts, meshes and bearings of a machine; ``train`` the machine as a drivetrain, ``transmission``
    the one-stage transmission (None for a train of several meshes); ``is_train``: the train's names."""

    shafts: tuple[ShaftInfo, ...]
    meshes: tuple[MeshInfo, ...]
    bearings: tuple[BearingInfo, ...]
    train: Drivetrain
    transmission: object = None

    @property
    def is_train(self) -> bool:
        return self.transmission is None

    def shaft(self, name: str) -> ShaftInfo:
        return next(s for s in self.shafts if s.name == name)

    def bearing(self, name: str) -> BearingInfo:
        return next(b for b in self.bearings if b.name == name)

    def meshes_on(self, shaft: str) -> tuple[MeshInfo, ...]:
        """The meshes with a gear on ``shaft``."""
        return tuple(m for m in self.meshes if shaft in (m.driver_shaft, m.driven_shaft))

    def shaft_hz(self, shaft: str, speed_rpm: float) -> float:
        """Rotation frequency [Hz] of ``shaft`` at an input speed [rpm]."""
        return abs(self.shaft(shaft).speed_factor) * rpm_to_hz(speed_rpm)

    @property
    def friction_coefficient(self) -> float:
        return self.train.friction_coefficient


@functools.lru_cache(maxsize=32)
def machine_view(machine) -> MachineView:
    """The :class:`MachineView` of a one-stage transmission or a drivetrain.

    Parameters
    ----------
    machine : Transmission or Drivetrain
        A drivetrain with the seed's one-stage layout is viewed as its transmission.

    Returns
    -------
    MachineView
    """
    if isinstance(machine, Drivetrain):
        one_stage = machine.as_transmission()
        if one_stage is not None:
            machine = one_stage
    if not isinstance(machine, Drivetrain):
        t = machine
        ratio = t.gear1.teeth / t.gear2.teeth
        shafts = (ShaftInfo("1", 1.0, "shaft1_hz", "tacho1"), ShaftInfo("2", -ratio, "shaft2_hz", "tacho2"))
        meshes = (MeshInfo("m1", "g1", "g2", t.gear1.teeth, t.gear2.teeth, "1", "2", "gmf_hz", ""),)
        bearings = tuple(BearingInfo(n, n[0], t.bearings[n]) for n in BEARING_NODES)
        return MachineView(shafts, meshes, bearings, drivetrain_from_transmission(t), t)
    train = machine
    factors = train.speed_factors()
    shafts = tuple(ShaftInfo(s.name, factors[s.name], f"shaft_{s.name}_hz", f"tacho_{s.name}") for s in train.shafts)
    meshes = []
    for m in train.meshes:
        a, b = train.gear(m.driver), train.gear(m.driven)
        meshes.append(
            MeshInfo(m.name, a.name, b.name, a.gear.teeth, b.gear.teeth, a.shaft, b.shaft, f"gmf_{m.name}_hz", m.name)
        )
    bearings = tuple(BearingInfo(b.name, b.shaft, b.bearing) for b in train.bearings)
    return MachineView(shafts, tuple(meshes), bearings, train, None)


def reference_frequencies(machine, params: dict) -> dict[str, float]:
    """Shaft, mesh and bearing frequencies [Hz] of an operating point, nominal and slipped.

    ``params``: ``speed_rpm`` (the input's) and ``cage_slip_mean``. Keys: each shaft's column
    (``shaft1_hz``, or ``shaft_<shaft>_hz`` on a train), each mesh's (``gmf_hz``, or ``gmf_<mesh>_hz``:
    z_driver times its shaft's frequency), and per bearing ``<bearing>_<ftf|bpfo|bpfi|bsf>_hz`` and the
    same with ``_slipped_hz`` (:func:`cmsim.geometry.bearing.orders_of_bearing` at its shaft's frequency).
    """
    view = machine if isinstance(machine, MachineView) else machine_view(machine)
    rpm = params["speed_rpm"]
    out = {s.column: view.shaft_hz(s.name, rpm) for s in view.shafts}
    for m in view.meshes:
        out[m.column] = m.driver_teeth * view.shaft_hz(m.driver_shaft, rpm)
    for b in view.bearings:
        shaft = view.shaft_hz(b.shaft, rpm)
        nominal = orders_of_bearing(b.bearing).hz(shaft)
        slipped = orders_of_bearing(b.bearing, params.get("cage_slip_mean") or 0.0).hz(shaft)
        for key, value in nominal.items():
            out[f"{b.name}_{key}"] = value
            out[f"{b.name}_{key.replace('_hz', '_slipped_hz')}"] = slipped[key]
    return out
