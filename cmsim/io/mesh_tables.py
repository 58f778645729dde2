"""Mesh tables through the disk cache: the one way the pipeline obtains a table.

With the FE compliance the influence tensors of the gears come through the same cache
(:mod:`cmsim.io.fe_cache`), only when a table is computed; ``cache=False`` bypasses both.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
from typing import TYPE_CHECKING

from ..contact.fe_compliance import FE_MODEL_VERSION, FEInfluence, FESettings
from ..stiffness import MODEL_VERSION, MeshTable, build_mesh_table
from ..stiffness.compliance_table import COMPLIANCE_VERSION
from ..transmission_config import transmission_to_mapping
from .fe_cache import pair_influences
from .table_cache import cached_table

#: the versions of the tables a record is computed from; a dataset's shards all carry the same
TABLE_VERSIONS = {
    "mesh_table": MODEL_VERSION,
    "compliance_table": COMPLIANCE_VERSION,
    "fe_influence": FE_MODEL_VERSION,
}

if TYPE_CHECKING:
    from ..transmission import Transmission

__all__ = [
    "LONG_BUILD_S",
    "TABLE_VERSIONS",
    "BuildReport",
    "compliance_table",
    "compliance_table_inputs",
    "mesh_table",
    "mesh_table_inputs",
    "table_getters",
    "table_workers",
    "train_table_getters",
]


#: a table build estimated longer than this [s] says so on stderr before it starts
LONG_BUILD_S = 20.0

#: (processes, report) of a build given no ``workers`` / ``progress`` (None: the CPUs; True: BuildReport)
_defaults: list[tuple[int | None, bool]] = [(None, True)]


@contextlib.contextmanager
def table_workers(workers: int | None, report: bool = True):
    """Within the block, a mesh table given no ``workers`` is built on at most ``workers`` processes (the
    dataset runner's ``--workers 1`` holds for its tables too), and reports its build only with ``report``."""
    _defaults.append((workers, report))
    try:
        yield
    finally:
        _defaults.pop()


def _duration(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min"


class BuildReport:
    """What a long mesh-table build tells the user: its estimate on stderr and a progress bar on a terminal.

    A callable ``(done, total, estimate_s)`` for :func:`cmsim.stiffness.build_mesh_table`'s ``progress``.
    After the first contact analysis, a build estimated longer than :data:`LONG_BUILD_S` prints one
    line (``label``, the analyses, the estimate); on a terminal a bar follows the analyses. Silent in
    a worker process of a pool (the dataset runner reports there). :meth:`close` ends the bar.
    """

    def __init__(self, label: str, stream=None):
        import multiprocessing
        import sys

        self.label = label
        self.stream = stream or sys.stderr
        self.quiet = multiprocessing.current_process().daemon
        self.bar = None

    def __call__(self, done: int, total: int, estimate_s: float) -> None:
        import click

        if self.quiet:
            return
        if done == 1 and estimate_s > LONG_BUILD_S:
            click.echo(
                f"{self.label}: {total} contact analyses (pitch offsets of distinct faulty-tooth placements), "
                f"about {_duration(estimate_s)}",
                file=self.stream,
            )
            if self.stream.isatty() and total > 1:
                self.bar = click.progressbar(length=total, label=self.label, file=self.stream, show_eta=True)
                self.bar.__enter__()
                self.bar.update(1)
            return
        if self.bar is not None:
            self.bar.update(done - self.bar.pos)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.__exit__(None, None, None)
            self.bar = None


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
    transmission: Transmission,
    torque_nm: float,
    *,
    positions: int = 128,
    method: str = "analytic",
    plane: str = "plane_strain",
    spacing_m: float | None = None,
    faults: tuple = (),
    fe: FESettings | None = None,
    cache: bool = True,
    folder: str | os.PathLike[str] | None = None,
    influence: tuple[FEInfluence, FEInfluence] | None = None,
    workers: int | None = None,
    progress=None,
) -> tuple[MeshTable, bool]:
    """The mesh table of the loaded tooth contact analysis at one torque, from the disk cache when it holds it.

    The table (per-pair mesh stiffness, gap, normal and lever arms over one
    mesh period) is computed by :func:`cmsim.stiffness.build_mesh_table` and
    stored under a hash of everything it depends on; a valid cached entry is
    read instead of computed.

    Parameters
    ----------
    transmission : Transmission
        The gear pair and its shafts, SI units.
    torque_nm : float
        Torque on gear 1 [N m], > 0.
    positions : int
        Positions per mesh period, >= 8.
    method : {"analytic", "fe"}
        Tooth compliance model: analytic (Weber, Cornell, Sainsot et al.) or
        finite elements.
    plane : {"plane_strain", "plane_stress"}
        Plane model of the tooth.
    spacing_m : float, optional
        Spacing of the profile points [m]; None: the default of
        :func:`cmsim.geometry.generate_tooth`.
    faults : tuple
        Gear faults (:mod:`cmsim.faults.gear`).
    fe : FESettings, optional
        Mesh settings of the finite-element compliance (method "fe").
    cache : bool
        Read and write the disk cache; False: always compute.
    folder : str or path-like, optional
        Cache folder; None: ``$CMSIM_CACHE_DIR`` if set (empty: no cache), else
        ``~/.cache/cmsim``.
    influence : optional
        The FE influence tensors of both gears when the caller holds them;
        None: read through the FE cache (method "fe").
    workers : int, optional
        Processes for a per-tooth table's contact analyses (see
        :func:`cmsim.stiffness.build_mesh_table`); None: the CPUs when the build
        is long enough to gain from them.
    progress : callable or False, optional
        ``progress(done, total, estimate_s)`` of the build; None: :class:`BuildReport`
        (an estimate on stderr before a build longer than :data:`LONG_BUILD_S`, a
        progress bar on a terminal; silent in a pool's worker); False: silent.

    Returns
    -------
    table : MeshTable
        Stiffness [N/m], gaps [m], lever arms [m] and static forces [N] of each
        tooth pair over the mesh period, the transmission error [m] and the
        rotation [rad] at ``torque_nm``.
    hit : bool
        Whether the table was read from the cache.

    Raises
    ------
    InputError
        If ``torque_nm`` is not a finite torque > 0, ``positions`` is not an
        integer >= 8 or a setting is not allowed (named in the message).

    References
    ----------
    .. [1] *A dynamic model for the study of gear transmissions* (the seed
       paper), section 4: the pre-calculated meshing stiffness.
    .. [2] P. Sainsot, P. Velex & O. Duverger, "Contribution of gear body to
       tooth deflections - a new bidimensional analytical formula", J. Mech.
       Des. 126 (2004) 748-752, doi:10.1115/1.1758252.

    Examples
    --------
    >>> import cmsim
    >>> table, hit = cmsim.mesh_table(cmsim.paper_transmission(), 50.0, positions=16, cache=False)
    >>> table.torque_nm, table.positions_per_pitch, hit
    (50.0, 16, False)
    """

    def compute():
        default_workers, default_report = _defaults[-1]
        if progress is None:
            report = BuildReport(f"mesh table at {float(torque_nm):g} N m") if default_report else None
        else:
            report = progress or None
        try:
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
                workers=workers if workers is not None else default_workers,
                progress=report,
            )
        finally:
            if isinstance(report, BuildReport):
                report.close()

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
    influence: tuple[FEInfluence, FEInfluence] | None = None,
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


def train_table_getters(*, positions: int, plane: str = "plane_strain", **compliance):
    """``(get_table, get_compliance)`` of a drivetrain's run, each mesh's pair cached on disk as a transmission.

    The getters have the signatures :func:`cmsim.dynamics.trains.pack_drivetrain` calls:
    ``get_table(mesh_name, pair, torque_nm, faults)`` (the mesh table of the pair at its driver's torque [N m]
    through :func:`mesh_table`) and ``get_compliance(mesh_name, pair, faults)`` (:func:`compliance_table`). The
    cache key is the pair and its faults, not the mesh's name: two meshes of equal pairs share their tables.

    Parameters
    ----------
    positions : int
        Positions per mesh period, >= 8.
    plane : {"plane_strain", "plane_stress"}
        Plane model of the tooth.
    **compliance
        ``method`` ("analytic" or "fe"), ``fe``, ``spacing_m``, ``cache``, ``folder``: as for :func:`mesh_table`.

    Returns
    -------
    tuple
        ``(get_table, get_compliance)``.
    """

    def get_table(mesh_name, pair, torque_nm, faults):
        return mesh_table(pair, torque_nm, positions=positions, plane=plane, faults=tuple(faults), **compliance)[0]

    def get_compliance(mesh_name, pair, faults):
        return compliance_table(pair, positions=positions, plane=plane, faults=tuple(faults), **compliance)[0]

    return get_table, get_compliance
