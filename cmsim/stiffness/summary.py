"""Figures of merit of mesh tables, as printed by ``cmsim mesh --json``."""

from __future__ import annotations

import numpy as np

from .table import MeshTable

__all__ = ["table_summary", "compare_summaries"]


def table_summary(table: MeshTable, single_pair_n_per_m: float) -> dict:
    """One JSON-ready dict of a table's figures (SI units)."""
    ste = table.transmission_error_m
    return {
        "torque_nm": table.torque_nm,
        "positions": table.positions_per_pitch,
        "method": table.meta.get("method"),
        "plane": table.meta.get("plane"),
        "ste_mean_m": float(np.mean(ste)),
        "ste_pp_m": float(np.ptp(ste)),
        "mesh_stiffness_mean_n_per_m": table.mesh_stiffness_mean_n_per_m,
        "single_pair_stiffness_n_per_m": single_pair_n_per_m,
        "contact_ratio_loaded": table.contact_ratio_loaded,
        "max_pairs_loaded": int(np.max(table.pairs_loaded)),
        "torque_balance_error": float(np.max(table.torque_error)),
    }


def compare_summaries(summaries: dict[str, list[dict]]) -> dict:
    """Summaries of several compliance methods at the same torques, with relative differences
    of each method against the first one named: (other - first) / first."""
    methods = list(summaries)
    first = summaries[methods[0]]
    rows = []
    for m in methods[1:]:
        for ref, s in zip(first, summaries[m], strict=True):
            rows.append(
                {
                    "method": m,
                    "torque_nm": s["torque_nm"],
                    "mesh_stiffness_rel": s["mesh_stiffness_mean_n_per_m"] / ref["mesh_stiffness_mean_n_per_m"] - 1.0,
                    "single_pair_stiffness_rel": s["single_pair_stiffness_n_per_m"]
                    / ref["single_pair_stiffness_n_per_m"]
                    - 1.0,
                    "ste_pp_rel": s["ste_pp_m"] / ref["ste_pp_m"] - 1.0,
                    "ste_mean_rel": s["ste_mean_m"] / ref["ste_mean_m"] - 1.0,
                }
            )
    return {"methods": summaries, "differences": rows}
