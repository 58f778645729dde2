"""The nodes of the seed paper's transmission model, named once for every layer.

Each shaft carries a bearing at either end and its gear between them (seed eq. 3): shaft 1 the
nodes ``1b1``, ``1R1``, ``1b2``, shaft 2 ``2b1``, ``2R1``, ``2b2``. A bearing's name is its node's.
"""

from __future__ import annotations

__all__ = ["BEARING_NODES", "GEAR_NODES", "NODES", "SHAFT_NODES", "SHAFT_SEGMENTS"]

#: every node, in the order of the degrees of freedom
NODES: tuple[str, ...] = ("1b1", "1R1", "1b2", "2b1", "2R1", "2b2")
#: the four ball bearings (and their nodes)
BEARING_NODES: tuple[str, ...] = ("1b1", "1b2", "2b1", "2b2")
#: the two gears
GEAR_NODES: tuple[str, ...] = ("1R1", "2R1")
#: the nodes of each shaft, bearing - gear - bearing
SHAFT_NODES: dict[str, tuple[str, ...]] = {"1": ("1b1", "1R1", "1b2"), "2": ("2b1", "2R1", "2b2")}
#: the shaft segments (flexion and torsion elements), each between a bearing node and its shaft's gear node
SHAFT_SEGMENTS: dict[str, tuple[str, str]] = {
    "1b1_1R1": ("1b1", "1R1"),
    "1R1_1b2": ("1R1", "1b2"),
    "2b1_2R1": ("2b1", "2R1"),
    "2R1_2b2": ("2R1", "2b2"),
}
