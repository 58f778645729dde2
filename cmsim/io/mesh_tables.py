"""Mesh tables through the disk cache: the one way the pipeline obtains a table.

With the FE compliance the influence tensors of the gears come through the same cache
(:mod:`cmsim.io.fe_cache`), only when a table is computed; ``cache=False`` bypasses both.
"""

from __future__ import annotations

import dataclasses

from ..contact.fe_compliance import FE_MODEL_VERSION, FESettings
from ..stiffness import MODEL_VERSION, MeshTable, build_mesh_table
from ..transmission_config import transmission_to_mapping
from .fe_cache import pair_influences
from .table_cache import cached_table

__all__ = ["compliance_table", "compliance_table_inputs", "mesh_table", "mesh_table_inputs", "table_getters"]


def mesh_table_inputs(
    transmission,
    torque_nm: float,
    positions: int,
    method: str,
    plane: str,
    spacing_m: float | None,
    faults: tuple = (),
    fe: FESettings | None = None,
) -> dict:
    """Everything a mesh table depends on, as a JSON-able dict (the cache key's source)."""
    extra = {}
    if method == "fe":
        extra = {"fe": dataclasses.asdict(fe or FESettings()), "fe_model_version": FE_MODEL_VERSION}
    return {
        **extra,
        "faults": [{"type": type(f).__name__, **dataclasses.asdict(f)} for f in faults],
        "transmission": transmission_to_mapping(transmission),
        "torque_nm": float(torque_nm),
        "positions": int(positions),
        "method": method,
        "plane": plane,
        "spacing_m": spacing_m,
        "model_version": MODEL_VERSION,
    }


def _influences(transmission, method: str, plane: str, spacing_m, fe, cache: bool, folder):
    """The FE influence tensors of both gears through the cache (method "fe"), else None."""
    if method != "fe":
        return None
    return pair_influences(transmission, plane, fe, spacing_m=spacing_m, cache=cache, folder=folder)


def _to_arrays(table: MeshTable):
    return table.to_arrays(), table.meta


def _from_arrays(arrays, meta):
    return MeshTable.from_arrays(arrays, meta)


def mesh_table(
    transmission,
    torque_nm: float,
    *,
    positions: int = 128,
    method: str = "analytic",
    plane: str = "plane_strain",
    spacing_m: float | None = None,
    faults: tuple = (),
    fe: FESettings | None = None,
    cache: bool = True,
    folder=None,
    influence=None,
) -> tuple[MeshTable, bool]:
    """The mesh table at ``torque_nm``, from the cache when a valid entry exists.

    Returns the table and whether it was a cache hit. See
    :func:`cmsim.stiffness.build_mesh_table` for the arguments; ``influence``: the FE tensors of
    both gears when the caller holds them (else read through the cache, method "fe").
    """

    def compute():
        return build_mesh_table(
            transmission,
            torque_nm,
            positions=positions,
            method=method,
            plane=plane,
            spacing_m=spacing_m,
            faults=tuple(faults),
            fe=fe,
            influence=influence or _influences(transmission, method, plane, spacing_m, fe, cache, folder),
        )

    if not cache:
        return compute(), False
    inputs = mesh_table_inputs(transmission, torque_nm, positions, method, plane, spacing_m, tuple(faults), fe)
    return cached_table(inputs, compute, _to_arrays, _from_arrays, folder=folder)


def compliance_table_inputs(
    transmission,
    positions: int,
    method: str,
    plane: str,
    spacing_m: float | None,
    faults: tuple = (),
    fe: FESettings | None = None,
) -> dict:
    """Everything a compliance table (original mesh model) depends on, as a JSON-able dict."""
    from ..stiffness.compliance_table import COMPLIANCE_VERSION

    inputs = mesh_table_inputs(transmission, 1.0, positions, method, plane, spacing_m, faults, fe)
    del inputs["torque_nm"]  # a compliance table holds no torque
    inputs["table"] = "compliance"
    inputs["compliance_version"] = COMPLIANCE_VERSION
    return inputs


def compliance_table(
    transmission,
    *,
    positions: int = 128,
    method: str = "analytic",
    plane: str = "plane_strain",
    spacing_m: float | None = None,
    faults: tuple = (),
    fe: FESettings | None = None,
    cache: bool = True,
    folder=None,
    influence=None,
):
    """The compliance table of the original mesh model, from the cache when a valid entry exists.

    Returns the :class:`~cmsim.stiffness.compliance_table.ComplianceTable` and whether it was a cache hit.
    """
    from ..stiffness.compliance_table import ComplianceTable, build_compliance_table

    def compute():
        return build_compliance_table(
            transmission,
            positions=positions,
            method=method,
            plane=plane,
            spacing_m=spacing_m,
            faults=tuple(faults),
            fe=fe,
            influence=influence or _influences(transmission, method, plane, spacing_m, fe, cache, folder),
        )

    if not cache:
        return compute(), False
    inputs = compliance_table_inputs(transmission, positions, method, plane, spacing_m, tuple(faults), fe)
    return cached_table(
        inputs,
        compute,
        lambda t: (t.to_arrays(), t.meta),
        lambda arrays, meta: ComplianceTable.from_arrays(arrays, meta),
        folder=folder,
    )


def table_getters(transmission, *, positions: int, plane: str = "plane_strain", faults: tuple = (), **compliance):
    """``(get_table, get_compliance)`` for :func:`cmsim.dynamics.simulate.simulate`: the cached mesh
    table at a torque and the cached compliance table of one transmission and compliance model
    (``method``, ``fe``)."""

    def get_table(torque_nm):
        return mesh_table(transmission, torque_nm, positions=positions, plane=plane, faults=faults, **compliance)[0]

    def get_compliance():
        return compliance_table(transmission, positions=positions, plane=plane, faults=faults, **compliance)[0]

    return get_table, get_compliance
