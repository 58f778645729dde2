"""Figures of a gear pair's dynamic response, for resonance curves against the mesh frequency.

Each function reduces records (n_records, n_samples) along the last axis:
the RMS of the dynamic transmission error about its mean, the dynamic factor
of the mesh force and the fraction of time the teeth are out of contact.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = ["contact_loss_fraction", "dte_fluctuation_rms", "dynamic_factor", "resonance_figures"]


def _records(field: str, x) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim not in (1, 2) or a.shape[-1] < 2:
        raise InputError(field, f"must be records (n_records, n_samples) of 2 or more samples, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(field, "must be finite")
    return a


def dte_fluctuation_rms(dte_m) -> np.ndarray:
    """RMS of the dynamic transmission error about its mean.

    Parameters
    ----------
    dte_m : array_like
        DTE records (n_records, n_samples), or one record (n_samples,) [m].

    Returns
    -------
    ndarray or float
        sqrt(mean((dte - mean(dte))^2)) per record [m]: the vibratory part of
        the mesh deflection, without its static mean (which the load alone
        sets).

    References
    ----------
    .. [1] Özgüven, H. N. & Houser, D. R. (1988). Mathematical models used in
       gear dynamics - a review. Journal of Sound and Vibration 121(3),
       383-411 (the DTE fluctuation as the response measure of a speed sweep).
    """
    a = _records("dte_m", dte_m)
    return np.std(a, axis=-1)


def dynamic_factor(mesh_force_n, gear1_torque_nm, base_radius_m: float) -> np.ndarray:
    """Largest mesh force over the static one, F_max / (T1 / r_b1).

    Parameters
    ----------
    mesh_force_n : array_like
        Total normal mesh force of the working flanks, records (n_records,
        n_samples) or one record [N].
    gear1_torque_nm : float or array_like
        Torque on gear 1 per record (n_records,) [N m]: the load torque times
        z1 / z2.
    base_radius_m : float
        Base radius of gear 1 [m].

    Returns
    -------
    ndarray or float
        The dynamic factor per record [1]: 1 for a quasi-static mesh, above 1
        when the mesh vibrates (at resonance, about 2 for the paper
        transmission at 100 N m).

    References
    ----------
    .. [1] ISO 6336-1:2019, Calculation of load capacity of spur and helical
       gears, clause 6 (the dynamic factor K_v as the ratio of the largest
       dynamic mesh load to the static one).
    """
    f = _records("mesh_force_n", mesh_force_n)
    t = np.asarray(gear1_torque_nm, dtype=np.float64)
    r = float(base_radius_m)
    if not np.all(np.isfinite(t) & (t > 0.0)):
        raise InputError("gear1_torque_nm", "must be finite and > 0 N m")
    if not (np.isfinite(r) and r > 0.0):
        raise InputError("base_radius_m", f"must be finite and > 0 m, got {base_radius_m!r}")
    return np.max(f, axis=-1) / (t / r)


def contact_loss_fraction(mesh_force_n) -> np.ndarray:
    """Fraction of the samples at which the working flanks carry no load.

    Parameters
    ----------
    mesh_force_n : array_like
        Total normal mesh force of the working flanks, records (n_records,
        n_samples) or one record [N].

    Returns
    -------
    ndarray or float
        The share of samples with mesh_force_n <= 0 per record [1], in [0, 1]:
        the teeth separate (the elastic mesh force is zero when no pair is
        in contact); 0 as long as one pair stays loaded.

    References
    ----------
    .. [1] Kahraman, A. & Singh, R. (1990). Non-linear dynamics of a spur
       gear pair. Journal of Sound and Vibration 142(1), 49-75 (contact loss
       near the mesh resonance and its subharmonics).
    """
    f = _records("mesh_force_n", mesh_force_n)
    return np.mean(f <= 0.0, axis=-1)


def resonance_figures(dte_m, mesh_force_n, gear1_torque_nm, base_radius_m: float) -> dict[str, np.ndarray]:
    """The three figures of a resonance curve, per record.

    Parameters
    ----------
    dte_m : array_like
        DTE records (n_records, n_samples) [m].
    mesh_force_n : array_like
        Mesh force records of the same shape [N].
    gear1_torque_nm : float or array_like
        Torque on gear 1 per record [N m].
    base_radius_m : float
        Base radius of gear 1 [m].

    Returns
    -------
    dict of str to ndarray
        ``dte_fluctuation_rms_m`` [m], ``dynamic_factor`` [1] and
        ``contact_loss_fraction`` [1] (see :func:`dte_fluctuation_rms`,
        :func:`dynamic_factor`, :func:`contact_loss_fraction`).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 1000, endpoint=False)
    >>> force = 1000.0 * (1.0 + np.sin(2 * np.pi * 5 * t))
    >>> fig = resonance_figures(1e-6 * np.sin(2 * np.pi * 5 * t), force, 40.0, 0.04)
    >>> round(float(fig["dynamic_factor"]), 3), round(float(fig["dte_fluctuation_rms_m"]) * 1e6, 4)
    (2.0, 0.7071)
    """
    dte = _records("dte_m", dte_m)
    force = _records("mesh_force_n", mesh_force_n)
    if dte.shape != force.shape:
        raise InputError("mesh_force_n", f"has shape {force.shape}, dte_m {dte.shape}")
    return {
        "dte_fluctuation_rms_m": dte_fluctuation_rms(dte),
        "dynamic_factor": dynamic_factor(force, gear1_torque_nm, base_radius_m),
        "contact_loss_fraction": contact_loss_fraction(force),
    }
