"""Build a mesh table from the LTCA at one torque (seed section 4)."""

from __future__ import annotations

import dataclasses
import math
import multiprocessing
import os
import sys
import time
from collections.abc import Callable

import numpy as np

from ..contact.candidates import WORKING
from ..contact.compliance import PLANE_STRAIN
from ..contact.fe_compliance import FESettings
from ..contact.ltca import ContactModel, LoadedContacts
from ..errors import InputError
from ..faults.gear import FlankWear
from .table import FAR_GAP_M, FIELDS, MeshTable

__all__ = ["MODEL_VERSION", "build_mesh_table", "single_pair_stiffness", "table_fields"]

#: bump when a change alters the numbers of a table (invalidates the cache)
MODEL_VERSION = "ltca-4"

#: with ``workers=None``, a pool is started when the contact analyses left are estimated longer than this [s]
POOL_MIN_S = 2.0

#: an unloaded pair gets the secant stiffness at this fraction of the full single-pair load
ONSET_LOAD_FRACTION = 0.01


def table_fields(res: LoadedContacts, speed_ratio: float, center_distance_m: float) -> np.ndarray:
    """The FIELDS of every candidate at every position: array (positions, pairs, len(FIELDS)).

    The stiffness column is the LTCA's tangent pair stiffness where it was computed, else its
    secant one (0 at no load); the elastic gap keeps the static force under the stiffness column.
    """
    geo = res.geometry
    n, p1, p2 = geo.normal, geo.point1_m, geo.point2_m
    t = np.stack([-n[..., 1], n[..., 0]], axis=-1)
    v1 = np.stack([-p1[..., 1], p1[..., 0]], axis=-1)
    rel2 = p2 - np.array([0.0, center_distance_m])
    v2 = -speed_ratio * np.stack([-rel2[..., 1], rel2[..., 0]], axis=-1)
    sliding = ((v1 - v2) * t).sum(-1)
    rolling = 0.5 * ((v1 + v2) * t).sum(-1)
    elastic_gap = geo.gap_m if res.elastic_gap_m is None else res.elastic_gap_m
    tangent = res.tangent_stiffness_n_per_m
    cols = [
        res.stiffness_n_per_m if tangent is None else tangent,
        geo.gap_m,
        n[..., 0],
        n[..., 1],
        geo.lever1_m,
        geo.lever2_m,
        p1[..., 0],
        p1[..., 1],
        p2[..., 0],
        p2[..., 1],
        geo.curvature1_m,
        geo.curvature2_m,
        elastic_gap,
        sliding,
        rolling,
        res.force_n,
    ]
    return np.stack(cols, axis=-1)


def _fill_out_of_mesh(curve: np.ndarray) -> np.ndarray:
    """Out-of-mesh samples: k 0, gap FAR_GAP_M, the other fields held at the nearest valid sample."""
    curve = curve.copy()
    gap = curve[FIELDS.index("gap_m")]
    bad = ~np.isfinite(gap) | (gap > FAR_GAP_M)
    good = np.where(~bad)[0]
    if len(good) == 0:  # a pair that never touches (a missing tooth)
        out = np.zeros_like(curve)
        out[FIELDS.index("gap_m")] = out[FIELDS.index("elastic_gap_m")] = FAR_GAP_M
        out[FIELDS.index("normal_x")] = 1.0
        out[FIELDS.index("curvature1_m")] = out[FIELDS.index("curvature2_m")] = 1.0
        return out
    index = np.arange(len(gap))
    for i, name in enumerate(FIELDS):
        if name in ("stiffness_n_per_m", "force_n"):
            curve[i, bad] = 0.0
        elif name in ("gap_m", "elastic_gap_m"):
            curve[i, bad] = FAR_GAP_M
        else:
            curve[i, bad] = np.interp(index[bad], good, curve[i, good])
    return curve


def build_mesh_table(
    transmission,
    torque_nm: float,
    *,
    positions: int = 128,
    method: str = "analytic",
    plane: str = PLANE_STRAIN,
    spacing_m: float | None = None,
    faults: tuple = (),
    fe: FESettings | None = None,
    influence=None,
    model: ContactModel | None = None,
    workers: int | None = 1,
    progress: Callable[[int, int, float], None] | None = None,
) -> MeshTable:
    """LTCA at ``torque_nm`` on gear 1, as a :class:`MeshTable`.

    Healthy teeth: one mesh period and one pair curve. With gear faults
    (:mod:`cmsim.faults.gear`): every pair of teeth over the period in which the
    same teeth meet again (lcm(z1, z2) pitches), one pair curve each.

    Parameters
    ----------
    transmission : Transmission
    torque_nm : float
        Torque on gear 1 [N m], > 0.
    positions : int
        Positions per mesh period, >= 8.
    method, plane, spacing_m
        Compliance model, plane model and profile point spacing (see
        :class:`~cmsim.contact.ltca.ContactModel`).
    faults : tuple
        Gear faults.
    fe : FESettings, optional
        Mesh settings of the finite-element compliance (method "fe").
    influence : (FEInfluence, FEInfluence), optional
        The FE influence tensors of both gears (method "fe"; see
        :class:`~cmsim.contact.ltca.ContactModel`).
    model : ContactModel, optional
        A contact model to reuse (its method, plane and faults then apply).
    workers : int or None
        Processes for the contact analyses of the pitch offsets of a per-tooth
        table (Linux, where the pool's workers are forked with the model): 1 in
        this process; None: the CPUs, when the analyses left after the first
        are estimated to take more than :data:`POOL_MIN_S`. In a pool's worker
        process (which cannot start another pool) always 1. The table is the
        same bit for bit whatever the count.
    progress : callable, optional
        ``progress(done, total, estimate_s)``: called after the first contact
        analysis with the estimated wall time of the whole build [s], then after
        each analysis (``total`` of them: one per distinct placement of the
        faulty teeth, see :func:`_placement`).

    Returns
    -------
    MeshTable
        Per-pair stiffness [N/m], gap [m], normals, lever arms [m], contact
        points [m], radii of curvature [m] and static force [N] over the mesh
        period, with the static transmission error [m].

    Raises
    ------
    InputError
        If ``positions`` is not an integer >= 8 or ``torque_nm`` not a finite
        torque > 0, or the contact analysis refuses the teeth.

    References
    ----------
    .. [1] *A dynamic model for the study of gear transmissions* (the seed
       paper), section 4: the pre-calculated meshing stiffness.
    .. [2] P. Sainsot, P. Velex & O. Duverger, "Contribution of gear body to
       tooth deflections - a new bidimensional analytical formula", J. Mech.
       Des. 126 (2004) 748-752, doi:10.1115/1.1758252.
    .. [3] C. Weber & K. Banaschek, *Formänderung und Profilrücknahme bei
       gerad- und schrägverzahnten Rädern*, Schriftenreihe Antriebstechnik 11,
       Vieweg 1953.
    """
    if isinstance(positions, bool) or not isinstance(positions, int | np.integer) or positions < 8:
        raise InputError("positions", f"{positions!r} is not allowed; allowed: an integer >= 8")
    if not isinstance(torque_nm, int | float | np.floating) or not math.isfinite(torque_nm) or torque_nm <= 0:
        raise InputError("torque_nm", f"{torque_nm!r} is not allowed; allowed: a finite torque > 0")
    model = model or ContactModel(
        transmission, method=method, plane=plane, spacing_m=spacing_m, faults=faults, fe=fe, influence=influence
    )
    pair = model.pair
    z1, z2 = pair.tooth1.teeth, pair.tooth2.teeth
    pitch = 2.0 * math.pi / z1
    start = pair.gear1_rotation_for_contact_rad(pair.start_of_contact_m)
    theta = start + np.arange(positions) * pitch / positions
    periods = math.lcm(z1, z2) if model.faults is not None else 1
    results = _solve_offsets(model, theta, float(torque_nm), periods, workers, progress)
    curves = None
    ste, rotation, loaded, torque_error = [], [], [], []
    for m in range(periods):
        res, values = results[m]
        geo = res.geometry
        offsets = np.unique(geo.tooth1)
        first = int(offsets.min()) * positions
        samples = (int(offsets.max()) - int(offsets.min()) + 1) * positions
        if curves is None:
            curves = np.full((2, periods, len(FIELDS), samples), np.nan)
        # slot i at position k is the tooth rotation u = theta_k + i * pitch, of pair (i - m) mod periods
        for j, (i, flank) in enumerate(zip(geo.tooth1, geo.flank, strict=True)):
            k = np.arange(positions) + int(i) * positions - first
            curves[0 if flank == WORKING else 1, (int(i) - m) % periods][:, k] = values[:, j, :].T
        ste.append(res.rotation_rad * pair.tooth1.base_radius_m)
        rotation.append(res.rotation_rad)
        loaded.append((res.force_n > 0).sum(axis=1))
        torque_error.append(res.torque_error)
    for f in (0, 1):
        for c in range(periods):
            curves[f, c] = _fill_out_of_mesh(curves[f, c])
    return MeshTable(
        torque_nm=float(torque_nm),
        teeth1=z1,
        teeth2=z2,
        positions_per_pitch=positions,
        start_rad=float(start),
        curves=curves,
        first_sample=first,
        transmission_error_m=np.concatenate(ste),
        rotation_rad=np.concatenate(rotation),
        pairs_loaded=np.concatenate(loaded),
        torque_error=np.concatenate(torque_error),
        base_radius1_m=pair.tooth1.base_radius_m,
        meta={
            "method": model.method,
            "plane": model.plane,
            "model_version": MODEL_VERSION,
            "faults": [repr(f) for f in faults],
            **({"fe": dataclasses.asdict(model.fe_settings)} if model.fe_settings is not None else {}),
        },
    )


def _solve_offset(model: ContactModel, theta: np.ndarray, torque_nm: float, m: int):
    """The LTCA at pitch offset ``m`` and its table fields (onset stiffness where a pair carries no load)."""
    pair = model.pair
    res = model.solve(theta, torque_nm, pitch_offset=m)
    values = table_fields(res, pair.tooth1.teeth / pair.tooth2.teeth, pair.center_distance_m)
    onset = _onset_stiffness(model, res, m)
    k_index = FIELDS.index("stiffness_n_per_m")
    values[..., k_index] = np.where(res.force_n <= 0, onset, values[..., k_index])
    return res, values


def _solve_plan(model: ContactModel, slots, periods: int) -> dict[int, int]:
    """Pitch offset -> the offset whose analysis it reuses (itself where it is solved).

    Offset 0 is solved first (its candidates give the placements); every later offset reuses the
    first later offset of the same placement of the faulty teeth (:func:`_placement`), or is solved
    where placements do not apply.
    """
    plan = {0: 0}
    first: dict = {}
    for m in range(1, periods):
        key = _placement(model, slots, m)
        if key is None:
            plan[m] = m
        else:
            plan[m] = first.setdefault(key, m)
    return plan


#: the model of the build the pool's forked workers run (set in the driver just before the fork)
_POOL_BUILD: tuple | None = None


def _pool_solve(m: int):
    model, theta, torque_nm = _POOL_BUILD
    return m, _solve_offset(model, theta, torque_nm, m)


def _init_worker() -> None:
    """Initializer of a pool worker (Linux): SIGKILL when the building process dies; one BLAS thread
    (the workers share the cores: BLAS threads of their own would only contend; with threadpoolctl)."""
    import ctypes
    import signal

    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return
    threadpool_limits(1)


def _in_pool_worker() -> bool:
    return multiprocessing.current_process().daemon


def _solve_offsets(model, theta, torque_nm: float, periods: int, workers, progress) -> list:
    """(LoadedContacts, fields) of every pitch offset: analyses shared between offsets of one placement,
    run in this process or over a pool of forked workers (the same numbers either way)."""
    global _POOL_BUILD
    t0 = time.perf_counter()
    results = {0: _solve_offset(model, theta, torque_nm, 0)}
    first_s = time.perf_counter() - t0
    plan = _solve_plan(model, results[0][0].geometry, periods)
    todo = sorted({m for m in plan.values() if m != 0})
    total = 1 + len(todo)
    auto = workers is None
    n_workers = (os.cpu_count() or 1) if auto else int(workers)
    if _in_pool_worker() or not sys.platform.startswith("linux"):
        n_workers = 1
    n_workers = max(1, min(n_workers, len(todo)))
    if auto and first_s * len(todo) < POOL_MIN_S:
        n_workers = 1
    if progress is not None:
        progress(1, total, first_s * (1 + math.ceil(len(todo) / n_workers)))
    if n_workers == 1:
        for done, m in enumerate(todo, start=2):
            results[m] = _solve_offset(model, theta, torque_nm, m)
            if progress is not None:
                progress(done, total, math.nan)
    else:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        _POOL_BUILD = (model, theta, torque_nm)
        try:
            ctx = multiprocessing.get_context("fork")  # the workers inherit the model, nothing is pickled
            with ProcessPoolExecutor(n_workers, mp_context=ctx, initializer=_init_worker) as pool:
                futures = [pool.submit(_pool_solve, m) for m in todo]
                try:
                    for done, fut in enumerate(as_completed(futures), start=2):
                        m, result = fut.result()
                        results[m] = result
                        if progress is not None:
                            progress(done, total, math.nan)
                except BaseException:
                    for fut in futures:
                        fut.cancel()
                    raise
        finally:
            _POOL_BUILD = None
    return [results[plan[m]] for m in range(periods)]


def _placement(model: ContactModel, slots, pitch_offset: int):
    """Where the faulty teeth stand among the candidate contacts at a pitch offset, or None.

    With faults of single teeth only (a root crack, a spall, a chipped tip, a
    missing tooth: :class:`~cmsim.contact.tooth_faults.ToothFaults` changes
    nothing else), the contact analysis at pitch offset m depends on m only
    through which candidate holds which faulty tooth: every healthy tooth is
    the same. The placement, for each candidate the physical tooth of each
    gear where it is a faulty one (-1 where healthy), is then the key under
    which a solve is reused; over the lcm(z1, z2) pitches of a hunting-tooth
    pair the faulty teeth take few placements (one tooth: about the candidate
    count of them, and one where it is out of the window). None (no reuse)
    with faults of a whole gear (eccentricity, profile errors) or before the
    first solve gave the candidates (``slots``). Flank wear, the same on every tooth of a gear, changes
    no placement.
    """
    if slots is None or model.faults is None:
        return None
    single = [f for f in model.faults.faults if not isinstance(f, FlankWear)]
    if not all(hasattr(f, "tooth") for f in single):
        return None
    faulty = {1: set(), 2: set()}
    for f in single:
        faulty[f.gear].add(f.tooth)
    teeth1, teeth2 = model.physical_teeth(slots, pitch_offset)
    return tuple(int(t) if int(t) in faulty[1] else -1 for t in teeth1) + tuple(
        int(t) if int(t) in faulty[2] else -1 for t in teeth2
    )


def _onset_stiffness(model: ContactModel, res: LoadedContacts, pitch_offset: int = 0) -> np.ndarray:
    """Secant stiffness of each candidate alone at ONSET_LOAD_FRACTION of the full load [N/m]."""
    lever = np.abs(res.geometry.lever1_m)
    force = ONSET_LOAD_FRACTION * res.torque_nm / np.where(lever > 0, lever, np.nan)
    return _alone_secant(model, res.geometry, force, pitch_offset)


def _alone_secant(model: ContactModel, geo, force_n: np.ndarray, pitch_offset: int = 0) -> np.ndarray:
    """Secant stiffness [N/m] of each candidate carrying ``force_n`` [N] alone: 1 / (C_jj + alpha - beta ln F)."""
    p1, f1, p2, f2 = model.body_loads(geo)
    law = model.local_law(geo, p1, f1, p2, f2)
    factor = model.faults.local_factor(geo, pitch_offset) if model.faults is not None else 1.0
    teeth1, teeth2 = model.physical_teeth(geo, pitch_offset)
    own = np.zeros_like(geo.gap_m)
    for k in range(geo.gap_m.shape[0]):
        ok = np.isfinite(geo.gap_m[k])
        own[k, ok] = np.diag(model.compliance1.matrix(teeth1[ok], p1[k, ok], f1[k, ok])) + np.diag(
            model.compliance2.matrix(teeth2[ok], p2[k, ok], f2[k, ok])
        )
    with np.errstate(invalid="ignore"):
        secant = 1.0 / (own + factor * (law.alpha - law.beta * np.log(force_n)))
    return np.where(np.isfinite(geo.gap_m), secant, 0.0)


def single_pair_stiffness(model: ContactModel, torque_nm: float) -> float:
    """Stiffness of the pair in contact at the pitch point carrying the load alone, F / (approach - g).

    Where that pair is alone in contact, the LTCA's secant stiffness; where the
    load is shared there (a contact ratio near 2, or a load that stretches
    double contact over the pitch point), the same pair alone under
    F = T / r: 1 / (C_jj + alpha - beta ln F), its own compliance and local
    approach (the "single stiffness" of ISO 6336-1, a pair alone).

    Parameters
    ----------
    model : ContactModel
        The contact model of the pair.
    torque_nm : float
        Torque on gear 1 [N m].

    Returns
    -------
    float
        Secant single-pair stiffness [N/m].

    Raises
    ------
    InputError
        If no pair is in contact at the pitch point.

    References
    ----------
    .. [1] ISO 6336-1:2006, *Calculation of load capacity of spur and helical
       gears - Part 1*, method B (single stiffness c', the reference value it
       is compared with).
    """
    pair = model.pair
    theta = pair.gear1_rotation_for_contact_rad(pair.pitch_point_m)
    res = model.solve([theta], torque_nm)
    loaded = np.where(res.force_n[0] > 0)[0]
    if len(loaded) == 1:
        return float(res.stiffness_n_per_m[0, loaded[0]])
    geo = res.geometry
    pitch_radius = pair.radius_on_gear1_m(pair.pitch_point_m)
    distance = np.abs(np.linalg.norm(geo.point1_m[0], axis=-1) - pitch_radius)
    distance = np.where(np.isfinite(distance) & (res.force_n[0] > 0), distance, np.inf)
    j = int(np.argmin(distance))
    if not distance[j] < 1e-3 * pitch_radius:
        raise InputError("torque_nm", "no pair is in contact at the pitch point")
    force = np.full(geo.gap_m.shape, torque_nm / abs(float(geo.lever1_m[0, j])))
    return float(_alone_secant(model, geo, force)[0, j])
