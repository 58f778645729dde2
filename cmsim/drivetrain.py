"""A drivetrain as elements: shafts of nodes, gears on nodes, meshes, bearings, a drive and a load.

The one-stage :class:`~cmsim.transmission.Transmission` fixes its topology (two
shafts of three nodes, one mesh, four bearings). A :class:`Drivetrain` lists
its elements instead, so that multi-stage trains and idlers are data:

- :class:`Shaft`: a chain of :class:`ShaftNode` joined by
  :class:`~cmsim.transmission.ShaftSegment` (segment k between nodes k and k+1:
  flexion in x and y, torsion);
- :class:`GearOnShaft`: a :class:`~cmsim.transmission.SpurGear` on a node;
- :class:`Mesh`: two gears on different shafts, driver to driven, with the
  mesh's backlash, centre distance and the direction of its line of centres;
- :class:`BearingAt`: a :class:`~cmsim.transmission.BallBearing` at a node;
- :class:`Drive`: the imposed speed (or profile) reaching a node through a
  torsional :class:`~cmsim.transmission.Coupling`;
- :class:`Load`: the load torque (or profile) on an inertia joined to a node
  by a coupling.

Lumped masses. A node's mass and polar inertia are the sum of its own
(``ShaftNode.mass_kg``, ``ShaftNode.inertia_kg_m2``, zero by default), the
gear's on it (``SpurGear.mass_kg``, ``inertia_kg_m2``) and the bearing's at it
(``BallBearing.node_mass_kg``, ``node_inertia_kg_m2``), as in the seed's
model, where the gear node carries the gear and each bearing node its share
of shaft and inner ring (seed eq. 3, Tables 1-3). Every node has x and y dofs
and needs a mass > 0; it has a theta dof when its inertia is > 0, which a
gear or a bearing always gives; the drive, the load and a node between two
segments need one.

Derived, all pure: :func:`speed_factors` (nominal speed of each shaft over the
input's, walking the meshes from the drive's shaft:
omega_driven = -omega_driver z_driver / z_driven, external gears reversing the
sense of rotation), :func:`shaft_positions` (the drive's shaft at the origin;
each mesh puts its driven shaft at its driver's position plus
a (cos phi, sin phi), a the pair's working centre distance, phi the line of
centres), :func:`dof_layout` (the names, roles and speed factors of the
degrees of freedom) and :func:`mesh_pair` (the one-stage
:class:`~cmsim.transmission.Transmission` the loaded tooth contact analysis
reads for one mesh). :func:`paper_drivetrain` is the seed's transmission
(19 dofs) in this form; :func:`drivetrain_from_transmission` and
:func:`one_stage_transmission` convert between the two forms.

Validation, at construction, as everywhere in cmsim: one
:class:`~cmsim.errors.InputError` naming the key path of the element
(``meshes[1].driven``, ``shafts[0].nodes[2].mass_kg``) and what is allowed;
:func:`cmsim.transmission_config.drivetrain_from_mapping` prefixes it with the
path of the TOML table (``transmission.meshes[1].driven``). Each mesh is
checked as the pair it is (same module and pressure angle, the tooth and
backlash checks, centre distance against tips, roots, form circles and
contact ratio: :mod:`cmsim.transmission_checks`, through :func:`mesh_pair`).
The dynamic limits of a multi-stage train as a whole (element frequencies,
overdamping) follow its assembled matrices, which the dynamic model builds;
here only each mesh's own element is checked (see :func:`mesh_pair`).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from types import SimpleNamespace
from typing import Any

import numpy as np

from cmsim.errors import InputError, did_you_mean
from cmsim.transmission import (
    BEARING_KEYS,
    SHAFT_KEYS,
    BallBearing,
    Coupling,
    ShaftSegment,
    SpurGear,
    Transmission,
    paper_transmission,
)
from cmsim.transmission_checks import MAX_ELEMENT_FREQUENCY_HZ, zero_backlash_center_distance_m
from cmsim.units import deg_to_rad
from cmsim.validation import check_real, clip_text, describe, format_number

__all__ = [
    "COMPONENTS",
    "LOAD_NODE",
    "BearingAt",
    "DofLayout",
    "Drive",
    "Drivetrain",
    "GearOnShaft",
    "Load",
    "Mesh",
    "Shaft",
    "ShaftNode",
    "dof_layout",
    "drivetrain_from_transmission",
    "mesh_pair",
    "one_stage_transmission",
    "paper_drivetrain",
    "shaft_positions",
    "speed_factor_fractions",
    "speed_factors",
]

#: the components of a node's dofs, in their order
COMPONENTS: tuple[str, ...] = ("x", "y", "theta")
#: the name of the load inertia in the dof names (``out_theta``); no node may take it
LOAD_NODE = "out"
#: names of elements: a letter or digit, then letters, digits, '_' or '-', at most 40 characters
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_\-]{0,39}")
_NAME_RULE = "1 to 40 letters, digits, '_' or '-', starting with a letter or digit"
#: two shafts closer than this are on the same position [m]
_SAME_POSITION_M = 1e-6
#: relative tolerance of a loop's closure of positions
_LOOP_CLOSURE_REL = 1e-9


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------


def _set(obj: object, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


def _check_name(field_path: str, value: Any, *, reserved: tuple[str, ...] = ()) -> str:
    if not isinstance(value, str):
        raise InputError(field_path, f"{describe(value)}, expected a string; allowed: {_NAME_RULE}")
    if not _NAME.fullmatch(value):
        raise InputError(field_path, f"{clip_text(value)} is not a name; allowed: {_NAME_RULE}")
    if value in reserved:
        raise InputError(
            field_path, f"'{value}' is reserved (the load inertia's dof is '{LOAD_NODE}_theta'); allowed: another name"
        )
    return value


def _check_ref(field_path: str, value: Any, allowed: tuple[str, ...], what: str, where: str = "") -> str:
    """``value`` if it names one of ``allowed`` (the names of a kind of element, ``where`` they are)."""
    if not isinstance(value, str):
        raise InputError(
            field_path, f"{describe(value)}, expected the name of a {what}{where}; allowed: {', '.join(allowed)}"
        )
    if value not in allowed:
        raise InputError(
            field_path,
            f"no {what} {clip_text(value)}{where}{did_you_mean(value, allowed)}; allowed: {', '.join(allowed)}",
        )
    return value


def _tuple_of(field_path: str, value: Any, kind: type, *, at_least: int = 0) -> tuple:
    if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, "__iter__"):
        raise InputError(field_path, f"{describe(value)}, expected a sequence of {kind.__name__}")
    items = tuple(value)
    for i, item in enumerate(items):
        if not isinstance(item, kind):
            raise InputError(f"{field_path}[{i}]", f"{describe(item)}, expected a {kind.__name__}")
    if len(items) < at_least:
        raise InputError(field_path, f"{len(items)} given; allowed: at least {at_least}")
    return items


def _unique(field_path: str, names: list[str], what: str) -> None:
    """Refuse a name given twice (``field_path`` has a ``{i}`` for the index of the second)."""
    seen: dict[str, int] = {}
    for i, name in enumerate(names):
        if name in seen:
            raise InputError(
                field_path.format(i=i), f"'{name}' is also the name of {what}[{seen[name]}]; allowed: a name used once"
            )
        seen[name] = i


# --------------------------------------------------------------------------
# elements
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class ShaftNode:
    """A node of a shaft: x and y dofs, and theta if its inertia (with its gear's or bearing's) is > 0.

    Parameters
    ----------
    name : str
        Unique among all nodes of the train (the dof names are ``<node>_x``, ...); not ``"out"``.
    mass_kg : float
        Mass lumped at the node besides its gear's or bearing's [kg], 0 to 1e6. Default 0.
    inertia_kg_m2 : float
        Polar inertia lumped at the node besides its gear's or bearing's [kg m^2], 0 to 1e6. Default 0.
    """

    name: str
    mass_kg: float = 0.0
    inertia_kg_m2: float = 0.0

    def __post_init__(self) -> None:
        _check_name("name", self.name, reserved=(LOAD_NODE,))
        _set(self, "mass_kg", check_real("mass_kg", self.mass_kg, ge=0.0, le=1e6))
        _set(self, "inertia_kg_m2", check_real("inertia_kg_m2", self.inertia_kg_m2, ge=0.0, le=1e6))


@dataclass(frozen=True)
class Shaft:
    """A shaft: a chain of nodes, segment k joining nodes k and k+1.

    Parameters
    ----------
    name : str
        Unique among the shafts.
    nodes : tuple of ShaftNode
        At least two (a shaft stands on two bearings at distinct nodes).
    segments : tuple of ShaftSegment
        One fewer than the nodes: flexion (x, y) and torsion springs and dampers.
    """

    name: str
    nodes: tuple[ShaftNode, ...]
    segments: tuple[ShaftSegment, ...]

    def __post_init__(self) -> None:
        _check_name("name", self.name)
        _set(self, "nodes", _tuple_of("nodes", self.nodes, ShaftNode, at_least=2))
        _set(self, "segments", _tuple_of("segments", self.segments, ShaftSegment))
        if len(self.segments) != len(self.nodes) - 1:
            raise InputError(
                "segments",
                f"{len(self.segments)} segment(s) for {len(self.nodes)} nodes; allowed: exactly "
                f"{len(self.nodes) - 1}, segment k joining nodes k and k+1",
            )

    @property
    def node_names(self) -> tuple[str, ...]:
        """The names of the nodes, in order along the shaft."""
        return tuple(n.name for n in self.nodes)


@dataclass(frozen=True)
class _OnNode:
    """An element placed on a node of a shaft: its name, the shaft and the node."""

    name: str
    shaft: str
    node: str

    def _check_place(self, element: Any, kind: type, field_name: str) -> None:
        for name in ("name", "shaft", "node"):
            _check_name(name, getattr(self, name))
        if not isinstance(element, kind):
            raise InputError(field_name, f"{describe(element)}, expected a {kind.__name__}")


@dataclass(frozen=True)
class GearOnShaft(_OnNode):
    """A spur gear on a node of a shaft (the node carries its mass and inertia).

    Parameters
    ----------
    name : str
        Unique among the gears.
    shaft, node : str
        The shaft and its node the gear sits on.
    gear : SpurGear
        The gear.
    """

    gear: SpurGear

    def __post_init__(self) -> None:
        self._check_place(self.gear, SpurGear, "gear")


@dataclass(frozen=True)
class Mesh:
    """Two gears on different shafts in mesh, the driver turning the driven.

    Parameters
    ----------
    name : str
        Unique among the meshes.
    driver, driven : str
        Gear names; the driver's shaft is the one nearer the drive.
    backlash_m : float
        Circumferential backlash on the reference pitch circle [m], >= 0 and
        below a quarter of the circular pitch and what the tip roundings leave
        (as :class:`~cmsim.transmission.Transmission`). Default 1e-4.
    center_distance_m : float or None
        Centre distance [m]; None (default): the zero-backlash working centre
        distance from the profile shifts (as ``Transmission``).
    line_of_centres_deg : float
        Direction from the driver's shaft centre to the driven's, from +x
        [deg], -360 to 360. Default 90 (+y, the seed's convention).
    """

    name: str
    driver: str
    driven: str
    backlash_m: float = 1.0e-4
    center_distance_m: float | None = None
    line_of_centres_deg: float = 90.0

    def __post_init__(self) -> None:
        _check_name("name", self.name)
        _check_name("driver", self.driver)
        _check_name("driven", self.driven)
        if self.driven == self.driver:
            raise InputError("driven", f"'{self.driven}' is also the driver; allowed: another gear")
        _set(self, "backlash_m", check_real("backlash_m", self.backlash_m, ge=0.0))
        if self.center_distance_m is not None:
            _set(self, "center_distance_m", check_real("center_distance_m", self.center_distance_m, gt=0.0))
        _set(self, "line_of_centres_deg", check_real("line_of_centres_deg", self.line_of_centres_deg, ge=-360, le=360))


@dataclass(frozen=True)
class BearingAt(_OnNode):
    """A ball bearing at a node of a shaft (the node carries its node mass and inertia).

    Parameters
    ----------
    name : str
        Unique among the bearings.
    shaft, node : str
        The shaft and its node.
    bearing : BallBearing
        The bearing.
    """

    bearing: BallBearing

    def __post_init__(self) -> None:
        self._check_place(self.bearing, BallBearing, "bearing")


@dataclass(frozen=True)
class Drive:
    """The input: an imposed speed (or speed profile) reaching a node through a torsional coupling.

    Parameters
    ----------
    shaft, node : str
        The input shaft (speed factor 1, at the origin) and the node the coupling acts on.
    coupling : Coupling
        Motor to shaft.
    """

    shaft: str
    node: str
    coupling: Coupling

    def __post_init__(self) -> None:
        _check_name("shaft", self.shaft)
        _check_name("node", self.node)
        if not isinstance(self.coupling, Coupling):
            raise InputError("coupling", f"{describe(self.coupling)}, expected a Coupling")


@dataclass(frozen=True)
class Load:
    """The output: a load torque (or profile) on an inertia joined to a node by a coupling.

    Parameters
    ----------
    shaft, node : str
        The output shaft and the node the coupling acts on.
    coupling : Coupling
        Shaft to load.
    inertia_kg_m2 : float
        Polar inertia of the load [kg m^2], > 0 and <= 1e6 (its dof is ``out_theta``).
    """

    shaft: str
    node: str
    coupling: Coupling
    inertia_kg_m2: float

    def __post_init__(self) -> None:
        _check_name("shaft", self.shaft)
        _check_name("node", self.node)
        if not isinstance(self.coupling, Coupling):
            raise InputError("coupling", f"{describe(self.coupling)}, expected a Coupling")
        _set(self, "inertia_kg_m2", check_real("inertia_kg_m2", self.inertia_kg_m2, gt=0.0, le=1e6))


# --------------------------------------------------------------------------
# the dof layout
# --------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class DofLayout:
    """The degrees of freedom of a drivetrain: names, roles and nominal speed factors.

    Order: the shafts as given, the nodes along each shaft, components x, y,
    theta of each node (theta only where the node has one), the load inertia
    (``out_theta``) last.

    Attributes
    ----------
    names : tuple of str
        ``"<node>_<component>"``, and ``"out_theta"``.
    node_of, component_of, shaft_of : tuple of str
        The node (``"out"`` for the load), component and shaft (the load's:
        its shaft's) of each dof.
    rotation, lateral : numpy.ndarray of bool
        theta dofs; x and y dofs.
    speed_factor : numpy.ndarray of float
        Nominal speed of each dof over the input shaft's: its shaft's
        factor on rotations, 0 on x and y.
    mass : numpy.ndarray of float
        The lumped mass [kg] on x and y, polar inertia [kg m^2] on theta
        (node, gear and bearing summed; the load's inertia on ``out_theta``).
    """

    names: tuple[str, ...]
    node_of: tuple[str, ...]
    component_of: tuple[str, ...]
    shaft_of: tuple[str, ...]
    rotation: np.ndarray
    lateral: np.ndarray
    speed_factor: np.ndarray
    mass: np.ndarray
    _positions: Mapping[tuple[str, str], int] = field(repr=False, default_factory=dict)

    def __post_init__(self) -> None:
        pairs = zip(self.node_of, self.component_of, strict=True)
        _set(self, "_positions", {(n, c): i for i, (n, c) in enumerate(pairs)})
        for name in ("rotation", "lateral", "speed_factor", "mass"):
            getattr(self, name).setflags(write=False)

    def __len__(self) -> int:
        return len(self.names)

    def index(self, node: str, component: str) -> int:
        """Index of ``component`` (``"x"``, ``"y"``, ``"theta"``) of ``node`` (``"out"``: the load).

        Raises
        ------
        KeyError
            If the node has no such dof.
        """
        try:
            return self._positions[(node, component)]
        except KeyError:
            raise KeyError(f"no dof {node}_{component}") from None


# --------------------------------------------------------------------------
# the train
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class Drivetrain:
    """A gear train: shafts, gears, meshes, bearings, a drive and a load (module doc).

    Parameters
    ----------
    name : str
        A label for the train.
    shafts : tuple of Shaft
        Node names unique over the train.
    gears : tuple of GearOnShaft
        Each on a node of its shaft, at most one per node, each in at least one mesh.
    meshes : tuple of Mesh
        At least one; the two gears of a mesh on different shafts; each pair once.
    bearings : tuple of BearingAt
        At most one per node; every shaft on at least two.
    drive : Drive
        On the input shaft; every shaft must be driven from it through the
        meshes (driver to driven) with one speed factor, and stand at one
        position.
    load : Load
        On a shaft the meshes drive (not the drive's), at another node than the drive.
    oil_viscosity_pa_s : float
        Dynamic viscosity of the lubricant [Pa s], 0 to 1. Default 0.004.
    friction_coefficient : float
        Coulomb friction of the tooth contacts, 0 to 0.5. Default 0.

    Raises
    ------
    InputError
        At the key path of the offending element (module doc).
    """

    name: str
    shafts: tuple[Shaft, ...]
    gears: tuple[GearOnShaft, ...]
    meshes: tuple[Mesh, ...]
    bearings: tuple[BearingAt, ...]
    drive: Drive
    load: Load
    oil_viscosity_pa_s: float = 0.004
    friction_coefficient: float = 0.0

    def __post_init__(self) -> None:
        _check_name("name", self.name)
        _set(self, "shafts", _tuple_of("shafts", self.shafts, Shaft, at_least=1))
        _set(self, "gears", _tuple_of("gears", self.gears, GearOnShaft, at_least=2))
        _set(self, "meshes", _tuple_of("meshes", self.meshes, Mesh, at_least=1))
        _set(self, "bearings", _tuple_of("bearings", self.bearings, BearingAt))
        for name, kind in (("drive", Drive), ("load", Load)):
            if not isinstance(getattr(self, name), kind):
                raise InputError(name, f"{describe(getattr(self, name))}, expected a {kind.__name__}")
        _set(self, "oil_viscosity_pa_s", check_real("oil_viscosity_pa_s", self.oil_viscosity_pa_s, ge=0.0, le=1.0))
        _set(
            self, "friction_coefficient", check_real("friction_coefficient", self.friction_coefficient, ge=0.0, le=0.5)
        )
        self._check_names()
        self._check_places()
        self._check_meshes()
        self._walk()
        self._check_nodes()
        if _one_stage_parts(self) is None:  # a one-stage train had these checks as a Transmission
            self._check_element_frequencies()

    # -- checks ------------------------------------------------------------

    def _check_names(self) -> None:
        _unique("shafts[{i}].name", [s.name for s in self.shafts], "shafts")
        _unique("gears[{i}].name", [g.name for g in self.gears], "gears")
        _unique("meshes[{i}].name", [m.name for m in self.meshes], "meshes")
        _unique("bearings[{i}].name", [b.name for b in self.bearings], "bearings")
        seen: dict[str, str] = {}
        for i, shaft in enumerate(self.shafts):
            for j, node in enumerate(shaft.nodes):
                if node.name in seen:
                    raise InputError(
                        f"shafts[{i}].nodes[{j}].name",
                        f"'{node.name}' is also a node of {seen[node.name]}; allowed: a node name used once in the "
                        f"train (the dofs are named by node)",
                    )
                seen[node.name] = f"shaft '{shaft.name}'"

    def _place(self, where: str, shaft: Any, node: Any) -> tuple[str, str]:
        shafts = tuple(s.name for s in self.shafts)
        _check_ref(f"{where}.shaft", shaft, shafts, "shaft")
        nodes = self.shaft(shaft).node_names
        _check_ref(f"{where}.node", node, nodes, "node", f" on shaft '{shaft}'")
        return shaft, node

    def _check_places(self) -> None:
        gear_at: dict[str, int] = {}
        for i, g in enumerate(self.gears):
            _, node = self._place(f"gears[{i}]", g.shaft, g.node)
            if node in gear_at:
                raise InputError(
                    f"gears[{i}].node",
                    f"'{node}' already carries gear '{self.gears[gear_at[node]].name}' (gears[{gear_at[node]}]); "
                    f"allowed: one gear per node",
                )
            gear_at[node] = i
        bearing_at: dict[str, int] = {}
        for i, b in enumerate(self.bearings):
            _, node = self._place(f"bearings[{i}]", b.shaft, b.node)
            if node in bearing_at:
                raise InputError(
                    f"bearings[{i}].node",
                    f"'{node}' already carries bearing '{self.bearings[bearing_at[node]].name}' "
                    f"(bearings[{bearing_at[node]}]); allowed: one bearing per node",
                )
            bearing_at[node] = i
        for i, shaft in enumerate(self.shafts):
            count = sum(1 for b in self.bearings if b.shaft == shaft.name)
            if count < 2:
                raise InputError(
                    f"shafts[{i}]",
                    f"shaft '{shaft.name}' stands on {count} bearing(s); allowed: at least two bearings "
                    f"([[bearings]] with shaft = '{shaft.name}') at distinct nodes",
                )
        self._place("drive", self.drive.shaft, self.drive.node)
        self._place("load", self.load.shaft, self.load.node)
        if self.load.node == self.drive.node:
            raise InputError("load.node", f"'{self.load.node}' is the drive's node; allowed: another node")
        if self.load.shaft == self.drive.shaft:
            raise InputError(
                "load.shaft",
                f"'{self.load.shaft}' is the drive's shaft: no mesh between drive and load; allowed: a shaft "
                f"the meshes drive",
            )

    def _check_meshes(self) -> None:
        gears = tuple(g.name for g in self.gears)
        pairs: dict[frozenset, int] = {}
        for k, m in enumerate(self.meshes):
            _check_ref(f"meshes[{k}].driver", m.driver, gears, "gear")
            _check_ref(f"meshes[{k}].driven", m.driven, gears, "gear")
            a, b = self.gear(m.driver), self.gear(m.driven)
            if a.shaft == b.shaft:
                raise InputError(
                    f"meshes[{k}].driven",
                    f"gear '{b.name}' is on shaft '{b.shaft}', as the driver '{a.name}'; allowed: a gear on another "
                    f"shaft",
                )
            key = frozenset((a.name, b.name))
            if key in pairs:
                raise InputError(
                    f"meshes[{k}]",
                    f"gears '{a.name}' and '{b.name}' already mesh in meshes[{pairs[key]}]; allowed: each pair once",
                )
            pairs[key] = k
        in_mesh = {name for m in self.meshes for name in (m.driver, m.driven)}
        for i, g in enumerate(self.gears):
            if g.name not in in_mesh:
                raise InputError(
                    f"gears[{i}]",
                    f"gear '{g.name}' is in no mesh; allowed: a gear named as driver or driven of a [[meshes]] entry",
                )
        if _one_stage_parts(self) is not None:  # checked whole, as the Transmission it is
            one_stage_transmission(self)
            return
        for k in range(len(self.meshes)):
            _checked_pair(self, k)

    def _check_nodes(self) -> None:
        for i, shaft in enumerate(self.shafts):
            for j, node in enumerate(shaft.nodes):
                mass, inertia = self._node_totals(node)
                where = f"shafts[{i}].nodes[{j}]"
                if not mass > 0.0:
                    raise InputError(
                        f"{where}.mass_kg",
                        f"node '{node.name}' has no mass (no gear or bearing on it); allowed: > 0 and <= 1e6",
                    )
                if inertia > 0.0:
                    continue
                needs = []
                if 0 < j < len(shaft.nodes) - 1:
                    needs.append("it joins two segments")
                for what, element in (("drive", self.drive), ("load", self.load)):
                    if element.node == node.name:
                        needs.append(f"the {what} acts on it")
                if needs:
                    raise InputError(
                        f"{where}.inertia_kg_m2",
                        f"node '{node.name}' has no polar inertia but {' and '.join(needs)}; allowed: > 0 and <= 1e6",
                    )

    def _check_element_frequencies(self) -> None:
        """Refuse a shaft segment or coupling whose own natural frequency the integrator cannot step.

        As :func:`cmsim.transmission_checks.check_dynamic_limits` for the one-stage model: an element of
        stiffness k between masses m_a, m_b (one mass for the drive's coupling, which holds its node to
        the imposed rotation) has f = sqrt(k (1/m_a + 1/m_b)) / (2 pi), at most
        :data:`~cmsim.transmission_checks.MAX_ELEMENT_FREQUENCY_HZ`; the masses are the nodes' totals.
        """
        totals = {n.name: self._node_totals(n) for s in self.shafts for n in s.nodes}
        checks = []
        for i, shaft in enumerate(self.shafts):
            for k, segment in enumerate(shaft.segments):
                a, b = shaft.nodes[k].name, shaft.nodes[k + 1].name
                where = f"shafts[{i}].segments[{k}]"
                what = f"segment {k} of shaft '{shaft.name}' ({a} to {b})"
                pair = [totals[a][0], totals[b][0]]
                checks.append((f"{where}.flexion_stiffness_n_per_m", segment.flexion_stiffness_n_per_m, pair, what))
                inertias = [totals[a][1], totals[b][1]]
                if all(j > 0.0 for j in inertias):
                    k_t = segment.torsion_stiffness_n_m_per_rad
                    checks.append((f"{where}.torsion_stiffness_n_m_per_rad", k_t, inertias, what))
        k_in = self.drive.coupling.torsion_stiffness_n_m_per_rad
        checks.append(("drive.coupling.torsion_stiffness_n_m_per_rad", k_in, [totals[self.drive.node][1]], "the drive"))
        k_out = self.load.coupling.torsion_stiffness_n_m_per_rad
        pair = [totals[self.load.node][1], self.load.inertia_kg_m2]
        checks.append(("load.coupling.torsion_stiffness_n_m_per_rad", k_out, pair, "the load"))
        omega_max = 2.0 * math.pi * MAX_ELEMENT_FREQUENCY_HZ
        for where, k, masses, what in checks:
            compliance = sum(1.0 / m for m in masses)
            f = math.sqrt(k * compliance) / (2.0 * math.pi)
            if f > MAX_ELEMENT_FREQUENCY_HZ:
                raise InputError(
                    where,
                    f"{k!r} gives {what} a natural frequency of {format_number(f)} Hz with its masses "
                    f"({', '.join(format_number(m) for m in masses)}: node totals, kg or kg m^2), above the "
                    f"{format_number(MAX_ELEMENT_FREQUENCY_HZ)} Hz the integrator is set up to step; allowed: <= "
                    f"{format_number(omega_max**2 / compliance)} at these masses",
                )

    def _node_totals(self, node: ShaftNode) -> tuple[float, float]:
        mass, inertia = node.mass_kg, node.inertia_kg_m2
        for g in self.gears:
            if g.node == node.name:
                mass, inertia = mass + g.gear.mass_kg, inertia + g.gear.inertia_kg_m2
        for b in self.bearings:
            if b.node == node.name:
                mass, inertia = mass + b.bearing.node_mass_kg, inertia + b.bearing.node_inertia_kg_m2
        return mass, inertia

    def _walk(self) -> None:
        """Speed factors and positions of the shafts, walking the meshes from the drive (module doc)."""
        factors: dict[str, Fraction] = {self.drive.shaft: Fraction(1)}
        positions: dict[str, tuple[float, float]] = {self.drive.shaft: (0.0, 0.0)}
        placed_by: dict[str, int] = {}
        changed = True
        while changed:
            changed = False
            for k, m in enumerate(self.meshes):
                a, b = self.gear(m.driver), self.gear(m.driven)
                if a.shaft in factors and b.shaft not in factors:
                    factors[b.shaft] = -factors[a.shaft] * Fraction(a.gear.teeth, b.gear.teeth)
                    positions[b.shaft] = self._next_position(positions[a.shaft], k)
                    placed_by[b.shaft] = k
                    changed = True
        for k, m in enumerate(self.meshes):
            a, b = self.gear(m.driver), self.gear(m.driven)
            if b.shaft in factors and a.shaft not in factors:
                raise InputError(
                    f"meshes[{k}].driver",
                    f"gear '{a.name}' is on shaft '{a.shaft}', which the drive reaches only through this mesh's "
                    f"driven gear '{b.name}'; allowed: the gear nearer the drive as driver (swap driver and driven)",
                )
        shaft_index = {s.name: i for i, s in enumerate(self.shafts)}
        if self.load.shaft not in factors:
            raise InputError(
                "load.shaft",
                f"no chain of meshes (driver to driven) leads from the drive's shaft '{self.drive.shaft}' to "
                f"'{self.load.shaft}'; allowed: a shaft the meshes drive"
                + _listed(s for s in factors if s != self.drive.shaft),
            )
        for shaft in self.shafts:
            if shaft.name not in factors:
                raise InputError(
                    f"shafts[{shaft_index[shaft.name]}]",
                    f"shaft '{shaft.name}' is not driven from the drive's shaft '{self.drive.shaft}' by any chain "
                    f"of meshes; allowed: every shaft reached from the drive through [[meshes]] (driver to driven)",
                )
        for k, m in enumerate(self.meshes):
            a, b = self.gear(m.driver), self.gear(m.driven)
            if placed_by.get(b.shaft) == k:
                continue
            through = -factors[a.shaft] * Fraction(a.gear.teeth, b.gear.teeth)
            if through != factors[b.shaft]:
                raise InputError(
                    f"meshes[{k}]",
                    f"closes a loop in which shaft '{b.shaft}' would turn at {through} of the input speed, and at "
                    f"{factors[b.shaft]} through meshes[{placed_by[b.shaft]}]; allowed: meshes whose tooth ratios "
                    f"give every shaft one speed",
                )
            there = self._next_position(positions[a.shaft], k)
            here = positions[b.shaft]
            scale = _LOOP_CLOSURE_REL * max(1.0, math.hypot(*there), math.hypot(*here))
            if math.hypot(there[0] - here[0], there[1] - here[1]) > max(scale, _SAME_POSITION_M * 1e-3):
                raise InputError(
                    f"meshes[{k}].line_of_centres_deg",
                    f"{m.line_of_centres_deg!r} closes a loop at shaft '{b.shaft}' at ({_xy(there)}) m, where "
                    f"meshes[{placed_by[b.shaft]}] put it at ({_xy(here)}) m; allowed: centre distances and lines of "
                    f"centres that close the loop",
                )
        order = [s.name for s in self.shafts]
        for i, first in enumerate(order):
            for second in order[i + 1 :]:
                p, q = positions[first], positions[second]
                if math.hypot(p[0] - q[0], p[1] - q[1]) < _SAME_POSITION_M:
                    later = second if second in placed_by else first
                    other = first if later == second else second
                    k = placed_by[later]
                    raise InputError(
                        f"meshes[{k}].line_of_centres_deg",
                        f"{self.meshes[k].line_of_centres_deg!r} puts shaft '{later}' at ({_xy(positions[later])}) m, "
                        f"the position of shaft '{other}'; allowed: a line of centres that keeps the shafts apart",
                    )
        _set(self, "_speed_fractions", {s: factors[s] for s in order})
        _set(self, "_positions", {s: positions[s] for s in order})

    def _next_position(self, origin: tuple[float, float], k: int) -> tuple[float, float]:
        m = self.meshes[k]
        a = m.center_distance_m
        if a is None:
            pair = SimpleNamespace(gear1=self.gear(m.driver).gear, gear2=self.gear(m.driven).gear)
            a = zero_backlash_center_distance_m(pair)
        c, s = _direction(m.line_of_centres_deg)
        return (origin[0] + a * c, origin[1] + a * s)

    # -- look-ups ----------------------------------------------------------

    def shaft(self, name: str) -> Shaft:
        """The shaft called ``name`` (KeyError if none)."""
        for s in self.shafts:
            if s.name == name:
                return s
        raise KeyError(name)

    def gear(self, name: str) -> GearOnShaft:
        """The gear called ``name`` (KeyError if none)."""
        for g in self.gears:
            if g.name == name:
                return g
        raise KeyError(name)

    def mesh(self, name: str) -> Mesh:
        """The mesh called ``name`` (KeyError if none)."""
        for m in self.meshes:
            if m.name == name:
                return m
        raise KeyError(name)

    def bearing(self, name: str) -> BearingAt:
        """The bearing called ``name`` (KeyError if none)."""
        for b in self.bearings:
            if b.name == name:
                return b
        raise KeyError(name)

    # -- derived (the module functions call these) --------------------------

    def speed_factors(self) -> dict[str, float]:
        """:func:`speed_factors` of this train."""
        return {s: float(f) for s, f in self._speed_fractions.items()}

    def shaft_positions(self) -> dict[str, tuple[float, float]]:
        """:func:`shaft_positions` of this train."""
        return dict(self._positions)

    def dof_layout(self) -> DofLayout:
        """:func:`dof_layout` of this train."""
        return _layout(self)

    def as_transmission(self) -> Transmission | None:
        """:func:`one_stage_transmission` of this train (None unless it has the seed's one-stage layout)."""
        return one_stage_transmission(self)

    def mesh_pair(self, mesh_name: str) -> Transmission:
        """:func:`mesh_pair` of this train."""
        names = tuple(m.name for m in self.meshes)
        if mesh_name not in names:
            raise InputError(
                "mesh",
                f"no mesh {clip_text(mesh_name)}{did_you_mean(str(mesh_name), names)}; allowed: {', '.join(names)}",
            )
        one_stage = one_stage_transmission(self)
        return one_stage if one_stage is not None else _checked_pair(self, names.index(mesh_name))


def _direction(deg: float) -> tuple[float, float]:
    """(cos, sin) of an angle in degrees, exact at multiples of 90 deg."""
    quarter, rest = divmod(deg, 90.0)
    if rest == 0.0:
        return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[int(quarter) % 4]
    phi = deg_to_rad(deg)
    return math.cos(phi), math.sin(phi)


def _listed(names) -> str:
    names = list(names)
    return f" ({', '.join(names)})" if names else ""


def _xy(p: tuple[float, float]) -> str:
    return f"{format_number(p[0])}, {format_number(p[1])}"


# --------------------------------------------------------------------------
# the pair of a mesh
# --------------------------------------------------------------------------


def _placeholders() -> dict[str, Any]:
    """The parts of a pair's Transmission that the contact analysis never reads: soft, undamped, heavy
    (the paper's bearing geometry, without its damping, on a heavy node)."""
    bearing = dataclasses.replace(
        paper_transmission().bearings["1b1"], damping_n_s_per_m=0.0, node_mass_kg=1.0, node_inertia_kg_m2=1e-2
    )
    segment = ShaftSegment(
        flexion_stiffness_n_per_m=1e6,
        flexion_damping_n_s_per_m=0.0,
        torsion_stiffness_n_m_per_rad=1e3,
        torsion_damping_n_m_s_per_rad=0.0,
    )
    coupling = Coupling(torsion_stiffness_n_m_per_rad=1e3, torsion_damping_n_m_s_per_rad=0.0)
    return {
        "bearings": {key: bearing for key in BEARING_KEYS},
        "shafts": {key: segment for key in SHAFT_KEYS},
        "input_coupling": coupling,
        "output_coupling": coupling,
        "output_inertia_kg_m2": 1.0,
    }


@functools.lru_cache(maxsize=256)
def _pair(driver: SpurGear, driven: SpurGear, mesh: Mesh, oil: float, friction: float) -> Transmission:
    return Transmission(
        gear1=driver,
        gear2=driven,
        oil_viscosity_pa_s=oil,
        friction_coefficient=friction,
        backlash_m=mesh.backlash_m,
        center_distance_m=mesh.center_distance_m,
        **_placeholders(),
    )


def _checked_pair(train: Drivetrain, k: int) -> Transmission:
    """The pair of ``train.meshes[k]`` (placeholders elsewhere), its errors at the train's key paths."""
    m = train.meshes[k]
    a, b = train.gear(m.driver), train.gear(m.driven)
    index = {g.name: i for i, g in enumerate(train.gears)}
    for key, unit in (("module_m", "m"), ("pressure_angle_deg", "deg")):
        va, vb = getattr(a.gear, key), getattr(b.gear, key)
        if not math.isclose(va, vb, rel_tol=1e-12):
            raise InputError(
                f"meshes[{k}].driven",
                f"gear '{b.name}' has {key} {vb!r} {unit}, its driver '{a.name}' {va!r} {unit}; allowed: gears of "
                f"one {key.split('_')[0]} {'angle' if unit == 'deg' else ''}".rstrip()
                + " in a mesh",
            )
    try:
        return _pair(a.gear, b.gear, m, train.oil_viscosity_pa_s, train.friction_coefficient)
    except InputError as err:
        head, _, rest = err.field.partition(".")
        paths = {
            "gear1": f"gears[{index[a.name]}]",
            "gear2": f"gears[{index[b.name]}]",
            "backlash_m": f"meshes[{k}].backlash_m",
            "center_distance_m": f"meshes[{k}].center_distance_m",
            "oil_viscosity_pa_s": "oil_viscosity_pa_s",
            "friction_coefficient": "friction_coefficient",
        }
        where = paths.get(head, f"meshes[{k}]")
        if head in ("gear1", "gear2") and rest:
            where = f"{where}.{rest}"
        reason = err.reason.replace("gear1", f"gear '{a.name}'").replace("gear2", f"gear '{b.name}'")
        raise InputError(where, f"{reason} (in mesh '{m.name}')") from None


# --------------------------------------------------------------------------
# the derived functions
# --------------------------------------------------------------------------


def speed_factor_fractions(drivetrain: Drivetrain) -> dict[str, Fraction]:
    """Nominal speed of each shaft over the input shaft's, as exact fractions of tooth counts.

    Parameters
    ----------
    drivetrain : Drivetrain
        The train.

    Returns
    -------
    dict of str to fractions.Fraction
        Shaft name -> signed factor, in the order of ``drivetrain.shafts``:
        1 for the drive's shaft, and along each mesh
        omega_driven = -omega_driver z_driver / z_driven (external spur
        gears turn in opposite senses; an idler reverses twice, its own
        tooth count cancelling).

    References
    ----------
    .. [1] ISO 21771:2007, Gears - Cylindrical involute gears and gear pairs -
       Concepts and geometry, 5.1 (gear ratio u = z2 / z1 of a pair).
    """
    return dict(drivetrain._speed_fractions)


def speed_factors(drivetrain: Drivetrain) -> dict[str, float]:
    """Nominal speed of each shaft over the input shaft's (:func:`speed_factor_fractions` as floats).

    Parameters
    ----------
    drivetrain : Drivetrain
        The train.

    Returns
    -------
    dict of str to float
        Shaft name -> signed factor [-], in the order of ``drivetrain.shafts``.
    """
    return drivetrain.speed_factors()


def shaft_positions(drivetrain: Drivetrain) -> dict[str, tuple[float, float]]:
    """The centre of each shaft in the plane, (x, y) [m].

    Parameters
    ----------
    drivetrain : Drivetrain
        The train.

    Returns
    -------
    dict of str to (float, float)
        Shaft name -> position [m]: the drive's shaft at (0, 0); each mesh
        puts its driven shaft at its driver's position plus
        a (cos phi, sin phi), a the pair's working centre distance
        (``center_distance_m``, or the zero-backlash one from the profile
        shifts, ISO 21771), phi its ``line_of_centres_deg``.
    """
    return drivetrain.shaft_positions()


def dof_layout(drivetrain: Drivetrain) -> DofLayout:
    """The degrees of freedom of ``drivetrain`` (order and names: :class:`DofLayout`).

    Parameters
    ----------
    drivetrain : Drivetrain
        The train.

    Returns
    -------
    DofLayout
        For :func:`paper_drivetrain`, the 19 dofs of the seed's model in its
        order (seed eq. 3): ``1b1_x, 1b1_y, 1b1_theta, 1R1_x, ..., 2b2_theta,
        out_theta``.
    """
    return _layout(drivetrain)


@functools.lru_cache(maxsize=64)
def _layout(train: Drivetrain) -> DofLayout:
    factors = train.speed_factors()
    names, nodes, comps, shafts, mass = [], [], [], [], []
    for shaft in train.shafts:
        for node in shaft.nodes:
            m, j = train._node_totals(node)
            for comp, value in (("x", m), ("y", m), ("theta", j)):
                if comp == "theta" and not j > 0.0:
                    continue
                names.append(f"{node.name}_{comp}")
                nodes.append(node.name)
                comps.append(comp)
                shafts.append(shaft.name)
                mass.append(value)
    names.append(f"{LOAD_NODE}_theta")
    nodes.append(LOAD_NODE)
    comps.append("theta")
    shafts.append(train.load.shaft)
    mass.append(train.load.inertia_kg_m2)
    rotation = np.array([c == "theta" for c in comps])
    speed = np.array([factors[s] if c == "theta" else 0.0 for s, c in zip(shafts, comps, strict=True)])
    return DofLayout(
        names=tuple(names),
        node_of=tuple(nodes),
        component_of=tuple(comps),
        shaft_of=tuple(shafts),
        rotation=rotation,
        lateral=~rotation,
        speed_factor=speed,
        mass=np.array(mass),
    )


def mesh_pair(drivetrain: Drivetrain, mesh_name: str) -> Transmission:
    """The one-stage :class:`~cmsim.transmission.Transmission` the tooth contact analysis reads for a mesh.

    The contact code (``ContactModel``, ``pair_geometry``, the mesh tables
    and their cache) reads a pair from a ``Transmission``: ``gear1`` (here
    the mesh's driver), ``gear2`` (its driven gear), ``backlash_m``,
    ``center_distance_m``, the materials, ``friction_coefficient`` and
    ``oil_viscosity_pa_s``. When the train is itself a one-stage
    transmission (:func:`one_stage_transmission`: the paper's layout) that
    transmission is returned, so its tables and cache entries are today's.
    Otherwise the bearings, shaft segments, couplings and load inertia of the
    returned pair are fixed neutral placeholders (soft, undamped, heavy) that
    the contact analysis never reads: two trains with the same pair share its
    cached tables, and the pair's own checks reduce to the mesh (geometry,
    and the mesh element's frequency and squeeze-film damping against the
    gears' own masses).

    Parameters
    ----------
    drivetrain : Drivetrain
        The train.
    mesh_name : str
        Name of one of its meshes.

    Returns
    -------
    cmsim.transmission.Transmission

    Raises
    ------
    InputError
        At ``mesh`` for an unknown mesh name (with the names allowed).
    """
    return drivetrain.mesh_pair(mesh_name)


# --------------------------------------------------------------------------
# the one-stage transmission in this form
# --------------------------------------------------------------------------

#: the paper's element names in a train: shafts, nodes, gears, the mesh
_ONE_STAGE_SHAFTS = {"1": ("1b1", "1R1", "1b2"), "2": ("2b1", "2R1", "2b2")}


def drivetrain_from_transmission(transmission: Transmission, name: str = "one_stage") -> Drivetrain:
    """The one-stage ``transmission`` as a :class:`Drivetrain` with the seed's element names.

    Shafts ``"1"`` (nodes ``1b1``, ``1R1``, ``1b2``) and ``"2"`` (``2b1``,
    ``2R1``, ``2b2``), their segments ``1b1_1R1`` ... in order; gears
    ``"g1"`` on ``1R1`` and ``"g2"`` on ``2R1``; mesh ``"m1"`` (g1 to g2,
    the transmission's backlash and centre distance, line of centres +y);
    bearings named by their nodes; the drive on ``1b1`` through the input
    coupling and the load on ``2b2`` through the output coupling (as
    :func:`cmsim.dynamics.assembly.assemble` joins them). Every node's mass
    and inertia are its gear's or bearing's.

    Parameters
    ----------
    transmission : cmsim.transmission.Transmission
        The one-stage transmission.
    name : str
        The train's name. Default ``"one_stage"``.

    Returns
    -------
    Drivetrain
        Its :func:`dof_layout` is the 19 dofs of :data:`cmsim.dynamics.dofs.DOF_NAMES`.
    """
    if not isinstance(transmission, Transmission):
        raise TypeError(f"expected a Transmission, got {type(transmission).__name__}")
    t = transmission
    shafts = tuple(
        Shaft(
            name=shaft,
            nodes=tuple(ShaftNode(node) for node in nodes),
            segments=(t.shafts[f"{nodes[0]}_{nodes[1]}"], t.shafts[f"{nodes[1]}_{nodes[2]}"]),
        )
        for shaft, nodes in _ONE_STAGE_SHAFTS.items()
    )
    return Drivetrain(
        name=name,
        shafts=shafts,
        gears=(GearOnShaft("g1", "1", "1R1", t.gear1), GearOnShaft("g2", "2", "2R1", t.gear2)),
        meshes=(Mesh("m1", "g1", "g2", backlash_m=t.backlash_m, center_distance_m=t.center_distance_m),),
        bearings=tuple(BearingAt(node, node[0], node, t.bearings[node]) for node in BEARING_KEYS),
        drive=Drive("1", "1b1", t.input_coupling),
        load=Load("2", "2b2", t.output_coupling, t.output_inertia_kg_m2),
        oil_viscosity_pa_s=t.oil_viscosity_pa_s,
        friction_coefficient=t.friction_coefficient,
    )


def paper_drivetrain() -> Drivetrain:
    """The seed paper's transmission (Tables 1-3) as a :class:`Drivetrain` named ``"paper"``.

    Returns
    -------
    Drivetrain
        :func:`drivetrain_from_transmission` of
        :func:`cmsim.transmission.paper_transmission`; ``cmsim/presets/paper.toml``
        writes it in the TOML form.

    References
    ----------
    .. [1] *A dynamic model for the study of gear transmissions* (the seed
       paper), section 2, eq. (3) and Tables 1-3.
    """
    return drivetrain_from_transmission(paper_transmission(), name="paper")


def _one_stage_parts(train: Drivetrain) -> tuple[Shaft, Shaft] | None:
    """The input and output shafts if ``train`` has the one-stage layout, else None."""
    if len(train.shafts) != 2 or len(train.meshes) != 1 or len(train.gears) != 2 or len(train.bearings) != 4:
        return None
    mesh = train.meshes[0]
    if mesh.line_of_centres_deg != 90.0:
        return None
    driver, driven = train.gear(mesh.driver), train.gear(mesh.driven)
    if driver.shaft != train.drive.shaft or driven.shaft != train.load.shaft:
        return None
    first, second = train.shaft(driver.shaft), train.shaft(driven.shaft)
    bearing_nodes = {b.node for b in train.bearings}
    for shaft, gear in ((first, driver), (second, driven)):
        names = shaft.node_names
        if len(names) != 3 or names[1] != gear.node or {names[0], names[2]} - bearing_nodes:
            return None
        if any(n.mass_kg or n.inertia_kg_m2 for n in shaft.nodes):
            return None
    if train.drive.node != first.node_names[0] or train.load.node != second.node_names[2]:
        return None
    return first, second


def one_stage_transmission(drivetrain: Drivetrain) -> Transmission | None:
    """``drivetrain`` as the one-stage :class:`~cmsim.transmission.Transmission`, or None if it is not one.

    A train is one stage when it has two shafts of three nodes each (bearing,
    gear, bearing, no mass of their own), one mesh from the drive's shaft to
    the load's along +y, four bearings, the drive on the first node of its
    shaft and the load on the last of its shaft: the layout of
    :func:`drivetrain_from_transmission`, whatever the names.

    Parameters
    ----------
    drivetrain : Drivetrain
        The train.

    Returns
    -------
    cmsim.transmission.Transmission or None
        With every check of ``Transmission`` passed; its errors are reported
        at the train's key paths (``bearings[2].damping_n_s_per_m``).
    """
    parts = _one_stage_parts(drivetrain)
    if parts is None:
        return None
    return _as_transmission(drivetrain, *parts)


@functools.lru_cache(maxsize=64)
def _as_transmission(train: Drivetrain, first: Shaft, second: Shaft) -> Transmission:
    mesh = train.meshes[0]
    paths: dict[str, str] = {}
    gears = {}
    for key, name in (("gear1", mesh.driver), ("gear2", mesh.driven)):
        gears[key] = train.gear(name).gear
        paths[key] = f"gears[{[g.name for g in train.gears].index(name)}]"
    bearings, segments = {}, {}
    bearing_index = {b.node: i for i, b in enumerate(train.bearings)}
    for shaft, seed in ((first, "1"), (second, "2")):
        seed_nodes = _ONE_STAGE_SHAFTS[seed]
        i_shaft = train.shafts.index(shaft)
        for own, node in zip(shaft.node_names, seed_nodes, strict=True):
            if node in BEARING_KEYS:
                bearings[node] = train.bearings[bearing_index[own]].bearing
                paths[f"bearings.{node}"] = f"bearings[{bearing_index[own]}]"
        for s in range(2):
            key = f"{seed_nodes[s]}_{seed_nodes[s + 1]}"
            segments[key] = shaft.segments[s]
            paths[f"shafts.{key}"] = f"shafts[{i_shaft}].segments[{s}]"
    paths.update(
        {
            "input_coupling": "drive.coupling",
            "output_coupling": "load.coupling",
            "output_inertia_kg_m2": "load.inertia_kg_m2",
            "backlash_m": "meshes[0].backlash_m",
            "center_distance_m": "meshes[0].center_distance_m",
        }
    )
    try:
        return Transmission(
            **gears,
            bearings=bearings,
            shafts=segments,
            input_coupling=train.drive.coupling,
            output_coupling=train.load.coupling,
            output_inertia_kg_m2=train.load.inertia_kg_m2,
            oil_viscosity_pa_s=train.oil_viscosity_pa_s,
            friction_coefficient=train.friction_coefficient,
            backlash_m=mesh.backlash_m,
            center_distance_m=mesh.center_distance_m,
        )
    except InputError as err:
        raise _retarget(err, paths) from None


def _retarget(err: InputError, paths: Mapping[str, str]) -> InputError:
    """``err`` of a Transmission with its field and the paths in its message at the train's key paths."""

    def convert(path: str) -> str:
        for prefix in sorted(paths, key=len, reverse=True):
            if path == prefix or path.startswith(prefix + "."):
                return paths[prefix] + path[len(prefix) :]
        return path

    reason = err.reason
    for prefix in sorted(paths, key=len, reverse=True):
        if "." in prefix or prefix.endswith("_coupling"):
            reason = re.sub(rf"(?<![\w.]){re.escape(prefix)}(?=[.\s,)]|$)", paths[prefix], reason)
    return InputError(convert(err.field), reason)
