"""FE influence tensors through the disk cache (:mod:`cmsim.io.table_cache`), keyed by all they depend on.

The contact model takes the tensors as data (:class:`cmsim.contact.ltca.ContactModel`, ``influence``);
the layers that build a contact model for the pipeline get them here, so that ``--no-cache`` reaches
them as it reaches the mesh tables.
"""

from __future__ import annotations

import dataclasses
import hashlib

import numpy as np

from ..contact.fe_compliance import FE_MODEL_VERSION, FEInfluence, FESettings, gear_fe_influence, same_gear_body
from ..geometry.pair import pair_geometry
from ..geometry.tooth import ToothProfile
from .table_cache import cached_table

__all__ = ["cached_fe_influence", "influence_inputs", "pair_influences"]


def influence_inputs(tooth: ToothProfile, gear, plane: str, settings: FESettings) -> dict:
    """Everything an influence tensor depends on, JSON-able (the cache key's source)."""
    from importlib.metadata import version

    from ..fe.gear_mesh import ELEMENTS_PER_DENSITY, FILLET_SPLIT_DEG, MAX_FILLET_TURN_DEG, RIM_GROWTH

    shape = hashlib.sha256(np.ascontiguousarray(tooth.points_m).tobytes()).hexdigest()
    return {
        "mesh": {
            "fillet_split_deg": FILLET_SPLIT_DEG,
            "rim_growth": RIM_GROWTH,
            "max_fillet_turn_deg": MAX_FILLET_TURN_DEG,
            "counts_per_density": list(ELEMENTS_PER_DENSITY),
        },
        "scikit_fem": version("scikit-fem"),
        "gear": dataclasses.asdict(gear),
        "tooth_points_sha256": shape,
        "plane": plane,
        "settings": dataclasses.asdict(settings),
        "model_version": FE_MODEL_VERSION,
    }


def cached_fe_influence(
    tooth: ToothProfile, gear, plane: str, settings: FESettings, *, cache: bool = True, folder=None
) -> tuple[FEInfluence, bool]:
    """:func:`~cmsim.contact.fe_compliance.gear_fe_influence` of a gear, through the disk cache.

    Returns (influence, hit); ``cache=False`` computes it and touches no disk.
    """

    def compute():
        return gear_fe_influence(tooth, gear, plane, settings)

    if not cache:
        return compute(), False
    return cached_table(
        influence_inputs(tooth, gear, plane, settings),
        compute,
        FEInfluence.to_arrays,
        FEInfluence.from_arrays,
        folder=folder,
        kind="influence",
    )


def pair_influences(
    transmission,
    plane: str,
    settings: FESettings | None = None,
    *,
    spacing_m: float | None = None,
    cache: bool = True,
    folder=None,
) -> tuple[FEInfluence, FEInfluence]:
    """The influence tensors of gear 1 and gear 2 of ``transmission``, for ``ContactModel(influence=...)``.

    The teeth are those the contact model generates (:func:`cmsim.geometry.pair.pair_geometry` at
    ``spacing_m``).
    """
    settings = settings or FESettings()
    pair = pair_geometry(transmission, spacing_m=spacing_m)
    first, _ = cached_fe_influence(pair.tooth1, transmission.gear1, plane, settings, cache=cache, folder=folder)
    if same_gear_body(pair.tooth1, transmission.gear1, pair.tooth2, transmission.gear2):
        return first, first
    second, _ = cached_fe_influence(pair.tooth2, transmission.gear2, plane, settings, cache=cache, folder=folder)
    return first, second
