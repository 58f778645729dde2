"""The reference path: the kernel's right-hand side integrated by scipy's DOP853.

It exists to prove the accuracy of the fixed-step kernel and for users who want
an adaptive high-order solution. The state, force laws and output rows are the
kernel's own (:func:`cmsim.dynamics._kernels.rhs`,
:func:`~cmsim.dynamics._kernels.diagnostics`); only the time stepping differs.
Dense output of the 8th-order Dormand-Prince method gives the samples.

Reference: E. Hairer, S. P. Norsett & G. Wanner, *Solving Ordinary
Differential Equations I*, 2nd ed., Springer 1993, section II.10 (DOP853).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from . import _kernels as K

__all__ = ["integrate_reference"]


def _atol(rtol: float, rotation: np.ndarray) -> np.ndarray:
    """Absolute tolerances scaled to the state: ~10 um, ~100 urad (``rotation``: the rotations' mask), their rates."""
    scale = np.where(rotation, 1e-4, 1e-5)
    return rtol * np.concatenate([scale, scale * 1e4])


def _compiled(kernel, *args):
    """The compiled function of a kernel for the types of ``args``, called without numba's dispatch.

    scipy calls the right-hand side once per stage from Python (12 stages a DOP853 step), and the
    dispatcher types every argument at every call: for the nested parameter groups that took 10 us
    of the 17 us of a call (measured), more than the evaluation. The compiled function of those types
    takes the same arguments and computes the same numbers. The kernel runs once here (compiling it
    if it must); a kernel that is plain Python (numba disabled, or replaced in a test) is returned
    as it is.
    """
    if not hasattr(kernel, "get_overload"):
        return kernel
    kernel(*args)
    try:
        return kernel.get_overload(tuple(kernel.typeof_pyval(a) for a in args))
    except KeyError:  # a signature numba matched by conversion: its dispatch is the safe way
        return kernel


def integrate_reference(
    y: np.ndarray, t0: float, sample_dt: float, n_samples: int, p, *, rtol: float, record: bool = True
) -> tuple[np.ndarray | None, np.ndarray, bool, float]:
    """Integrate the kernel's right-hand side from t0 with scipy's DOP853 and sample its output rows.

    Parameters
    ----------
    y : numpy.ndarray
        State at t0: the n deviations [m, rad] then their rates [m/s, rad/s].
    t0 : float
        Start time [s].
    sample_dt : float
        Sample interval [s].
    n_samples : int
        Samples, the first at t0.
    p : Params
        The kernel's parameter groups (:func:`cmsim.dynamics.pack.pack_parameters`).
    rtol : float
        Relative tolerance [-]; absolute tolerances scale with it (about
        10 um, 100 urad and their rates).
    record : bool
        Compute the output rows; False: only the final state.

    Returns
    -------
    rows : numpy.ndarray or None
        Output rows (n_samples, columns) in SI units, or None.
    final : numpy.ndarray
        State at the last sample (the start state if the integration failed).
    ok : bool
        Whether the integration finished with finite values.
    reached : float
        Time reached [s].

    References
    ----------
    .. [1] E. Hairer, S. P. Norsett & G. Wanner, *Solving Ordinary
       Differential Equations I*, 2nd ed., Springer 1993, section II.10
       (DOP853), doi:10.1007/978-3-540-78862-1.
    """
    dydt = np.empty(y.shape[0])
    rhs = _compiled(K.rhs, float(t0), np.ascontiguousarray(y, dtype=np.float64), dydt, p)

    def fun(t, state):
        rhs(t, np.ascontiguousarray(state, dtype=np.float64), dydt, p)
        return dydt.copy()

    t_end = t0 + (n_samples - 1) * sample_dt
    times = t0 + np.arange(n_samples) * sample_dt
    if n_samples == 1:
        sol_y, ok, reached = y[:, None], True, t0
    else:
        sol = solve_ivp(
            fun,
            (t0, t_end),
            y,
            method="DOP853",
            rtol=rtol,
            atol=_atol(rtol, p.roles.rotation),
            t_eval=times if record else [t_end],
        )
        ok = sol.status == 0 and np.all(np.isfinite(sol.y))
        sol_y, reached = sol.y, float(sol.t[-1]) if len(sol.t) else t0
    if not ok:
        return None, y, False, reached
    final = sol_y[:, -1].copy()
    if not record:
        return None, final, True, t_end
    out = np.empty((n_samples, p.rows[K.R_WIDTH]))
    balls_cs, mesh_cache = K.new_caches(p, 1)
    work = np.empty(y.shape[0])
    housing, mdiag = K.new_diagnostics(p)
    # compiled on copies: the slot cache's forces are the next solve's warm start (original model)
    b0, m0, row = balls_cs[0].copy(), mesh_cache[0].copy(), np.ascontiguousarray(sol_y[:, 0])
    time_terms = _compiled(K.time_terms, float(t0), p, b0, m0)
    diagnostics = _compiled(K.diagnostics, row, p, b0, m0, out[0].copy(), work.copy(), housing.copy(), mdiag.copy())
    for k, t in enumerate(times):
        time_terms(float(t), p, balls_cs[0], mesh_cache[0])
        diagnostics(np.ascontiguousarray(sol_y[:, k]), p, balls_cs[0], mesh_cache[0], out[k], work, housing, mdiag)
    return out, final, True, t_end
