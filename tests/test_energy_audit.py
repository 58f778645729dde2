"""The energy audit through an instantaneous torque step: a conservation law.

P_in + P_parametric - P_out - P_dissipated integrated over the record, plus the
discrete work of the step at fixed q, equals the change of the mechanical
energy (Goldstein, Classical Mechanics, section 2.7: the energy function of a
system with explicitly time-dependent constraints).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.integrate import simpson

from cmsim.dynamics import _kernels as K
from cmsim.dynamics.energy import energy_balance
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.profiles import Ramp, Step
from cmsim.dynamics.simulate import prepare, simulate

FS = 75000.0


def audit_options(torque_profile, mesh_model="precalculated", duration_s=0.2):
    return RunOptions(
        torque_nm=100.0,
        speed_rpm=1000.0,
        duration_s=duration_s,
        settle_s=0.0,
        friction=0.03,
        cage_slip=0.01,
        energy_audit=True,
        mesh_model=mesh_model,
        torque_profile=torque_profile,
    )


# a step on a sample and one between two samples (an RK4 step is split at it)
@pytest.mark.slow
@pytest.mark.parametrize("step_s", [0.1, 0.1 + 0.37 / FS])
@pytest.mark.parametrize("mesh_model", ["precalculated", "original"])
def test_energy_balance_closes_through_a_torque_step_without_rise_time(paper, mesh_model, step_s):
    """Step 50 -> 100 N m with no rise time: the balance closes to 1e-3 of the dissipated energy."""
    options = audit_options(Step(50.0, 100.0, step_s), mesh_model)
    r = simulate(paper, options)
    balance = energy_balance(r, options)
    assert balance.dissipated_j > 1.0
    assert abs(balance.residual_j) < 1e-3 * balance.dissipated_j
    # the switch itself: the parametric power has no spike there (it stays within that of the steady mesh)
    p_p = r["power_parametric_w"].astype(float)
    t = r["time_s"]
    assert np.abs(p_p).max() < 2.0 * np.abs(p_p[t > step_s + 0.02]).max()
    jumps = r["work_parametric_jump_j"].astype(float)
    if mesh_model == "original":  # its elastic energy does not depend on the table torque
        assert balance.jumps_j == 0.0
    else:  # the 100 N m table at the same q (its stiffness and elastic gap): the energy jumps, once, at the switch
        assert balance.jumps_j != 0.0
        (at,) = np.nonzero(jumps)
        assert t[at[0] - 1] < step_s <= t[at[0]] + 1e-12


def _explicit_derivative(paper, profile):
    """U(q, t) and the parametric power less the rigid-rotation term, dU/dt at fixed q, at the
    static equilibrium of a run under ``profile``; and the jump's work at fixed q."""
    options = audit_options(profile, duration_s=0.01)
    packed, y, _ = prepare(paper, options)
    p = packed.params
    balls, mesh = K.new_caches(p, 1)
    work_balls, work_mesh = K.new_caches(p, 1)
    q = y[: len(p.linear.minv)]

    def energy(t):
        K.time_terms(t, p, balls[0], mesh[0])
        return K.potential_energy(q, p, balls[0], mesh[0])

    def power(t):
        K.time_terms(t, p, balls[0], mesh[0])
        full = K.parametric_power(t, y, p, balls[0], mesh[0], work_balls[0], work_mesh[0])
        return full - K.rigid_normal_power(q, y[q.shape[0] :], p, mesh[0])

    def jump(t, before, after):
        return K.torque_jump_work(t, y, p, work_mesh[0], before, after)

    return energy, power, jump


def _integral(power, a, b, n=8001):
    t = np.linspace(a, b, n)
    return float(simpson([power(x) for x in t], x=t))


def test_the_parametric_power_and_the_jump_are_the_explicit_change_of_the_elastic_energy(paper):
    """At fixed q, int dU/dt dt over an interval holding a step without rise time, plus the step's
    discrete work, is U(q, t_b) - U(q, t_a) (the fundamental theorem of calculus), to 1e-6 of U;
    the step's work is a real part of it (the tables' stiffness and elastic gap differ)."""
    t_a, t_s, t_b = 0.0102, 0.0110, 0.0125
    energy, power, jump = _explicit_derivative(paper, Step(50.0, 100.0, t_s))
    change = energy(t_b) - energy(t_a)
    delta = jump(t_s, 50.0, 100.0)
    integral = _integral(power, t_a, t_s) + _integral(power, t_s, t_b)
    assert abs(delta) > 0.01 * abs(change)
    assert integral + delta == pytest.approx(change, abs=1e-6 * energy(t_a))


def test_the_torque_part_of_the_parametric_power_integrates_to_the_tables_change(paper):
    """At fixed q under a fast ramp 50 -> 100 N m over 0.5 ms: int dU/dt dt = U(q, t_b) - U(q, t_a)
    to 1e-6 of U (the torque part dU/dw dw/dT dT/dt across the five tables' weights)."""
    t_a, t_0, t_1, t_b = 0.0102, 0.0106, 0.0111, 0.0125
    energy, power, _ = _explicit_derivative(paper, Ramp(50.0, 100.0, t_0, t_1))
    change = energy(t_b) - energy(t_a)
    # piecewise: the rate jumps at the ramp's ends and the weight's slope at each table torque
    knots = [t_a, *np.linspace(t_0, t_1, 5), t_b]
    integral = sum(_integral(power, a, b, 4001) for a, b in itertools.pairwise(knots))
    assert integral == pytest.approx(change, abs=1e-6 * energy(t_a))


def test_energy_balance_needs_the_audit_channels():
    """A record without the energy audit is refused in one line naming what to do."""
    from cmsim.dynamics.record import Record
    from cmsim.errors import InputError

    record = Record(sample_rate_hz=FS, channels={"time_s": np.zeros(3)}, units={"time_s": "s"})
    with pytest.raises(InputError, match="energy_audit=True"):
        energy_balance(record, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.01))
