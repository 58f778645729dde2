"""Figures of one record, as printed by ``cmsim simulate --json``."""

from __future__ import annotations

import numpy as np

from ..dynamics.record import Record
from ..nodes import BEARING_NODES
from .spectrum import harmonic_amplitudes

__all__ = ["record_summary"]


def record_summary(record: Record, teeth1: int, speed_rpm: float, harmonics: int = 5) -> dict:
    """Mean mesh force, DTE mean and peak-to-peak, bearing force RMS (of the force vector on
    each housing) and the first GMF harmonics of bearing 1b1's force along the line of action."""
    fs = record.sample_rate_hz
    shaft_hz = speed_rpm / 60.0
    gmf = teeth1 * shaft_hz
    rms = {}
    for node in BEARING_NODES:
        fx, fy = record[f"bearing_{node}_force_x_n"], record[f"bearing_{node}_force_y_n"]
        rms[node] = float(np.sqrt(np.mean(fx.astype(float) ** 2 + fy.astype(float) ** 2)))
    loa = record["bearing_1b1_force_loa_n"]
    try:
        amps = harmonic_amplitudes(loa, fs, gmf, range(1, harmonics + 1), period_hz=shaft_hz)
    except ValueError:  # shorter than a shaft revolution: whole mesh periods instead
        amps = harmonic_amplitudes(loa, fs, gmf, range(1, harmonics + 1))
    dte = record["dte_m"]
    return {
        "samples": record.samples,
        "sample_rate_hz": fs,
        "gmf_hz": gmf,
        "mesh_force_mean_n": float(np.mean(record["mesh_force_n"])),
        "dte_mean_m": float(np.mean(dte)),
        "dte_pp_m": float(np.ptp(dte)),
        "bearing_force_rms_n": rms,
        "gmf_harmonics_n": [float(a) for a in amps],
        "substeps": record.meta.get("substeps"),
        "method": record.meta.get("method"),
        "mesh_model": record.meta.get("mesh_model", "precalculated"),
        "wall_s": record.meta.get("wall_s"),
    }
