"""Figures of one record, as printed by ``cmsim simulate --json``."""

from __future__ import annotations

import numpy as np

from ..dynamics.record import Record
from ..nodes import BEARING_NODES
from ..units import rpm_to_hz
from .spectrum import harmonic_amplitudes

__all__ = ["mesh_frequencies_hz", "record_summary", "train_record_summary"]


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


def _gmf_amplitudes(x, fs: float, gmf: float, harmonics: int, shaft_hz: float) -> list[float]:
    """The first GMF harmonics over whole revolutions of ``shaft_hz``, else over whole mesh periods."""
    try:
        amps = harmonic_amplitudes(x, fs, gmf, range(1, harmonics + 1), period_hz=shaft_hz)
    except ValueError:  # shorter than a revolution of the shaft
        amps = harmonic_amplitudes(x, fs, gmf, range(1, harmonics + 1))
    return [float(a) for a in amps]


def mesh_frequencies_hz(train, speed_rpm: float) -> dict[str, float]:
    """Gear mesh frequency [Hz] of each mesh of a train at an input speed [rpm]: z_driver |s_driver| n / 60.

    Parameters
    ----------
    train : cmsim.drivetrain.Drivetrain
        The train (its shafts' nominal speed factors s, signed, over the input's).
    speed_rpm : float
        Input speed [rpm].

    Returns
    -------
    dict
        Mesh name -> GMF [Hz].

    References
    ----------
    .. [1] R. B. Randall, *Vibration-based Condition Monitoring*, Wiley 2011,
       section 2.2.1 (gear mesh frequency: teeth x shaft speed).
    """
    factors = train.speed_factors()
    out = {}
    for m in train.meshes:
        g = train.gear(m.driver)
        out[m.name] = g.gear.teeth * abs(factors[g.shaft]) * rpm_to_hz(speed_rpm)
    return out


def train_record_summary(record: Record, train, speed_rpm: float, harmonics: int = 5) -> dict:
    """The figures of a drivetrain's record (``cmsim simulate --json`` on a train of several meshes).

    Parameters
    ----------
    record : Record
        A record of :func:`cmsim.dynamics.simulate.simulate` on ``train`` (the channel names of
        :mod:`cmsim.dynamics.trains`).
    train : cmsim.drivetrain.Drivetrain
        The train the record was run on.
    speed_rpm : float
        Input speed [rpm] (the GMFs'; under a speed profile, its maximum).
    harmonics : int
        GMF harmonics per mesh.

    Returns
    -------
    dict
        ``samples``, ``sample_rate_hz`` [Hz]; ``meshes``: per mesh name a dict of ``driver``, ``driven``
        (gear names), ``gmf_hz`` (z_driver times the driver shaft's frequency [Hz]), ``mesh_force_mean_n``
        (mean of ``<mesh>_force_n`` [N]), ``dte_mean_m`` and ``dte_pp_m`` (mean and peak-to-peak of
        ``<mesh>_dte_m`` [m]), ``bearing`` (the first bearing of the train on the driver's shaft) and
        ``gmf_harmonics_n`` (amplitudes [N] of the first ``harmonics`` GMF harmonics of that bearing's
        ``bearing_<name>_force_loa_n``, projected over whole driver-shaft revolutions when the record holds
        one, else over whole mesh periods); ``bearing_force_rms_n``: per bearing the RMS [N] of its force
        vector; ``substeps``, ``method``, ``mesh_model``, ``wall_s`` [s] from the record's meta.

    References
    ----------
    .. [1] R. B. Randall, *Vibration-based Condition Monitoring*, Wiley 2011,
       section 2.2.1 (gear mesh frequency and its harmonics).
    """
    fs = record.sample_rate_hz
    factors = train.speed_factors()
    gmfs = mesh_frequencies_hz(train, speed_rpm)
    meshes = {}
    for m in train.meshes:
        shaft = train.gear(m.driver).shaft
        bearing = next(b.name for b in train.bearings if b.shaft == shaft)
        dte = record[f"{m.name}_dte_m"]
        loa = record[f"bearing_{bearing}_force_loa_n"]
        shaft_hz = abs(factors[shaft]) * rpm_to_hz(speed_rpm)
        meshes[m.name] = {
            "driver": m.driver,
            "driven": m.driven,
            "gmf_hz": gmfs[m.name],
            "mesh_force_mean_n": float(np.mean(record[f"{m.name}_force_n"])),
            "dte_mean_m": float(np.mean(dte)),
            "dte_pp_m": float(np.ptp(dte)),
            "bearing": bearing,
            "gmf_harmonics_n": _gmf_amplitudes(loa, fs, gmfs[m.name], harmonics, shaft_hz),
        }
    rms = {}
    for b in train.bearings:
        fx, fy = record[f"bearing_{b.name}_force_x_n"], record[f"bearing_{b.name}_force_y_n"]
        rms[b.name] = float(np.sqrt(np.mean(fx.astype(float) ** 2 + fy.astype(float) ** 2)))
    return {
        "samples": record.samples,
        "sample_rate_hz": fs,
        "meshes": meshes,
        "bearing_force_rms_n": rms,
        "substeps": record.meta.get("substeps"),
        "method": record.meta.get("method"),
        "mesh_model": record.meta.get("mesh_model", "precalculated"),
        "wall_s": record.meta.get("wall_s"),
    }
