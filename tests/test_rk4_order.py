"""Order of convergence of the production RK4 stepper: the global error falls as h^4.

The classical Runge-Kutta method has order 4 (E. Hairer, S. P. Norsett & G. Wanner, *Solving Ordinary
Differential Equations I*, 2nd ed., Springer 1993, section II.1): halving the step divides the error at a
fixed time by 2^4 = 16 once the step resolves the fastest mode. The order shows only on a smooth right-hand
side, so the 19-dof model of the seed's transmission is held at its 100 N m static equilibrium with the
rotation frozen (speed, cage speed and slip zero: the mesh table and the ball angles stay those of t = 0)
and set vibrating by random initial velocities. The test checks that along the whole window no ball leaves
or enters contact and no tooth slot crosses a kink of its force law (contact, squeeze-film threshold,
cut-off), so the right-hand side is smooth there. The reference is scipy's DOP853 (order 8) at rtol 1e-13
on the kernel's own right-hand side; its own error is shown to be far below the smallest RK4 error.
"""

import copy
import math

import numpy as np
from scipy.integrate import solve_ivp

from cmsim.dynamics import _kernels as K
from cmsim.dynamics.dofs import N_DOF, dof
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.simulate import DIVERGENCE_LIMIT_M, DIVERGENCE_LIMIT_RAD, prepare

#: the six dofs of the paper's mesh (x, y, theta of gear 1 on node 1R1, then of gear 2 on 2R1)
MESH_DOFS = [dof(n, c) for n in ("1R1", "2R1") for c in ("x", "y", "theta")]
#: window [s] and RK4 steps h, h/2, h/4 [s] (omega_max h = 0.1 .. 0.025 for the 16 kHz mode)
WINDOW_S = 2e-3
STEPS = (WINDOW_S / 2000, WINDOW_S / 4000, WINDOW_S / 8000)


def frozen_model(paper):
    """Kernel parameters of the 100 N m run with the rotation frozen, and a vibrating initial state."""
    packed, y0, highest_hz = prepare(paper, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.01))
    p = copy.deepcopy(packed.params)
    p.drive.reals[K.OP_OMEGA] = 0.0  # the imposed rotation of gear 1 stands: the mesh table stays at its t = 0 position
    p.bearings.reals[:, K.BR_CAGE_SPEED] = 0.0
    p.bearings.slip[:] = 0.0
    d_int = p.drive.ints
    assert d_int[K.OP_SPEED_VARIES] == 0 and d_int[K.OP_TORQUE_VARIES] == 0 and d_int[K.OP_TABLES] == 1
    rng = np.random.default_rng(1)
    y = y0.copy()
    y[N_DOF:] = rng.standard_normal(N_DOF) * np.where(p.roles.rotation, 1e-2, 1e-3)  # rad/s, m/s
    return p, y, highest_hz


def reference(p, y, rtol):
    dydt = np.empty(2 * N_DOF)

    def fun(t, state):
        K.rhs(t, state, dydt, p)
        return dydt.copy()

    sol = solve_ivp(fun, (0.0, WINDOW_S), y, method="DOP853", rtol=rtol, atol=1e-20, dense_output=True)
    assert sol.status == 0
    return sol


def assert_smooth_along(sol, p):
    """No force law of the model switches along the solution: each ball's deflection and each slot's
    penetration keep their side of every kink (0, and for a separated slot the film threshold and cut-off)."""
    balls, mesh = K.new_caches(p, 1)
    K.time_terms(0.0, p, balls[0], mesh[0])
    y = sol.sol(np.linspace(0.0, WINDOW_S, 4001))
    b_int, b_real, m_real = p.bearings.ints, p.bearings.reals, p.mesh.reals[0]
    g1x, g1y, g1t, g2x, g2y, g2t = MESH_DOFS
    for b in range(b_int.shape[0]):
        ix = b_int[b, K.BI_DOF]
        for j in range(b_int[b, K.BI_BALLS]):
            deflection = y[ix] * balls[0, b, j, 0] + y[ix + 1] * balls[0, b, j, 1] - b_real[b, K.BR_PLAY]
            assert np.all(deflection > 0) or np.all(deflection < 0), (b, j)
    loaded = 0
    for flank in range(2):
        for j in range(p.mesh.ints[0, K.I_SLOTS]):
            c = mesh[0, 0, flank, j]
            if c[K.C_VALID] == 0.0:
                continue
            pen = (
                (y[g1x] - y[g2x]) * c[K.C_NX]
                + (y[g1y] - y[g2y]) * c[K.C_NY]
                + c[K.C_R1] * y[g1t]
                - c[K.C_R2] * y[g2t]
                - c[K.C_GAP]
            )
            for kink in (0.0, -m_real[K.M_HMIN], -m_real[K.M_HCUT]):
                assert np.all(pen > kink) or np.all(pen < kink), (flank, j, kink)
            loaded += bool(np.all(pen > 0.0))
    assert loaded >= 1  # the mesh carries the load: its stiffness is part of the system


def rk4_error(p, y, h, exact):
    state = y.copy()
    out = np.empty((2, p.rows[K.R_WIDTH]))
    substeps = round(WINDOW_S / h)
    failed, _ = K.integrate(state, 0.0, WINDOW_S, 2, substeps, p, out, 0, DIVERGENCE_LIMIT_M, DIVERGENCE_LIMIT_RAD)
    assert failed == -1
    return np.abs(state[:N_DOF] - exact[:N_DOF]).max()


def test_rk4_kernel_converges_at_fourth_order_against_dop853(paper):
    p, y, highest_hz = frozen_model(paper)
    assert 2 * math.pi * highest_hz * STEPS[0] < 0.15  # the steps resolve the fastest mode
    sol = reference(p, y, 1e-13)
    assert_smooth_along(sol, p)
    exact = sol.y[:, -1]
    errors = np.array([rk4_error(p, y, h, exact) for h in STEPS])
    slopes = np.diff(np.log(errors)) / np.diff(np.log(STEPS))
    fit = np.polyfit(np.log(STEPS), np.log(errors), 1)[0]
    assert np.all(np.abs(slopes - 4.0) < 0.3), (errors, slopes)
    assert abs(fit - 4.0) < 0.3, fit
    # the reference is good enough: a ten times looser DOP853 moves less than 1 % of the smallest RK4 error
    looser = reference(p, y, 1e-12).y[:N_DOF, -1]
    assert np.abs(looser - exact[:N_DOF]).max() < 0.01 * errors[-1]
