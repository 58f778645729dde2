"""The original mesh model (load sharing solved at every step) against the other model and against laws.

Literature tier: the kernel's contact solve reproduces the quasi-static LTCA
(:func:`cmsim.contact.load_sharing.solve_load_sharing`) at the same
displacement; at constant torque the original model and the pre-calculated
model at the same torque agree (seed section 4), while a table computed at
10 N m and used at 100 N m does not (the seed's misleading stiffness);
under a torque step the mean mesh force follows T(t) / r_b (Newton's laws
once the transient has died out); energy is conserved through a run-up.
"""

import functools
import math

import numpy as np
import pytest

from cmsim.contact.load_sharing import solve_load_sharing
from cmsim.contact.ltca import ContactModel
from cmsim.dynamics import _kernels as K
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.profiles import Ramp, RunUp, Step
from cmsim.dynamics.simulate import simulate
from cmsim.errors import InputError
from cmsim.features.spectrum import harmonic_amplitudes
from cmsim.transmission import paper_transmission

RB = 28 * 3.175e-3 / 2 * math.cos(math.radians(20))  # base radius [m]
SHAFT_HZ = 1000.0 / 60.0
GMF = 28 * SHAFT_HZ


@functools.cache
def _contact_model(method: str) -> ContactModel:
    """One contact model of the paper's transmission per compliance method (the FE tensors computed once)."""
    return ContactModel(paper_transmission(), method=method)


@pytest.mark.parametrize("method", ["analytic", pytest.param("fe", marks=pytest.mark.slow)])
@pytest.mark.parametrize("position", [0.1, 0.45, 0.8])
def test_contact_solve_reproduces_the_quasi_static_load_sharing(paper, position, method):
    """Impose the LTCA's rigid rotation at 60 N m: the kernel's solve returns the LTCA's forces
    (with the FE compliance, whose loaded teeth also deflect each other)."""
    model = _contact_model(method)
    pair = model.pair
    start = pair.gear1_rotation_for_contact_rad(pair.start_of_contact_m)
    theta = start + position * 2 * math.pi / 28
    geo = model.geometry([theta])
    p1, f1, p2, f2 = model.body_loads(geo)
    law = model.local_law(geo, p1, f1, p2, f2)
    use = np.where(np.isfinite(geo.gap_m[0]) & (geo.gap_m[0] < 1e-3))[0]
    c = model.compliance1.matrix(geo.tooth1[use], p1[0, use], f1[0, use]) + model.compliance2.matrix(
        geo.tooth2[use], p2[0, use], f2[0, use]
    )
    gap, lever, alpha = geo.gap_m[0, use], geo.lever1_m[0, use], law.alpha[0, use]
    ltca = solve_load_sharing(gap, lever, c, alpha, law.beta, 60.0)
    force = np.zeros(len(use))
    approach = np.ascontiguousarray(lever * ltca.rotation_rad - gap)
    beta = np.full(len(use), float(law.beta))
    K.solve_contacts(approach, np.ascontiguousarray(c), np.ascontiguousarray(alpha), beta, force, len(use), 1e-16, 60)
    np.testing.assert_allclose(force, ltca.force_n, rtol=1e-6, atol=1e-6)
    assert lever @ force == pytest.approx(60.0, rel=1e-6)  # torque balance, which the kernel never imposes


def _figures(record):
    dte = record["dte_m"].astype(float)
    harmonics = harmonic_amplitudes(
        record["bearing_1b1_force_loa_n"], record.sample_rate_hz, GMF, range(1, 6), period_hz=SHAFT_HZ
    )
    return np.sqrt(np.mean((dte - dte.mean()) ** 2)), harmonics


@pytest.fixture(scope="module")
def runs_100nm(paper):
    base = dict(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.3, settle_s=0.1)
    return {
        "original": _figures(simulate(paper, RunOptions(**base, mesh_model="original"))),
        "table_10nm": _figures(simulate(paper, RunOptions(**base, mesh_torque_nm=10.0))),
    }


@pytest.mark.parametrize("torque", [20.0, 50.0, 100.0])
@pytest.mark.parametrize("method", ["analytic", "fe"])
@pytest.mark.slow
def test_original_and_precalculated_models_agree_at_constant_torque(paper, method, torque):
    """The table at the run's torque reproduces the original model in dynamics: DTE RMS within 1 %
    and each of the first five GMF harmonics of bearing 1b1's force (line of action) within 3 %,
    for both compliance models (with the FE one the loaded teeth deflect each other, which the
    table's tangent pair stiffness carries; :func:`cmsim.contact.ltca.tangent_pair_stiffness`)."""
    from cmsim.io.mesh_tables import table_getters

    base = dict(torque_nm=torque, speed_rpm=1000.0, duration_s=0.3, settle_s=0.1)
    get_table, get_compliance = table_getters(paper, positions=128, method=method)
    dte_o, harm_o = _figures(
        simulate(paper, RunOptions(**base, mesh_model="original"), get_table=get_table, get_compliance=get_compliance)
    )
    dte_p, harm_p = _figures(simulate(paper, RunOptions(**base), get_table=get_table, get_compliance=get_compliance))
    assert dte_p == pytest.approx(dte_o, rel=0.01)
    np.testing.assert_allclose(harm_p, harm_o, rtol=0.03)


def test_every_contact_solve_of_a_run_converges(paper):
    record = simulate(paper, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.05, mesh_model="original"))
    assert record.meta["contact_solve_failures"] == 0


@pytest.mark.slow
def test_a_table_at_10_nm_used_at_100_nm_disagrees_with_the_original_model(runs_100nm):
    """The seed's section-4 finding: the stiffness of the wrong torque changes the response."""
    dte_o, harm_o = runs_100nm["original"]
    dte_w, harm_w = runs_100nm["table_10nm"]
    assert abs(dte_w / dte_o - 1.0) > 0.05
    assert np.max(np.abs(harm_w / harm_o - 1.0)) > 0.10


@pytest.mark.slow
@pytest.mark.parametrize("mesh_model", ["original", "precalculated"])
def test_mean_mesh_force_follows_a_torque_step(paper, mesh_model):
    """After the transient the mean mesh force is T(t) / r_b (z1 = z2, no friction: input = load torque)."""
    options = RunOptions(
        torque_nm=100.0,
        speed_rpm=1000.0,
        duration_s=0.36,
        settle_s=0.0,
        mesh_model=mesh_model,
        torque_profile=Step(50.0, 100.0, 0.12),
    )
    r = simulate(paper, options)
    t, force = r["time_s"], r["mesh_force_n"].astype(float)
    rev = 1.0 / SHAFT_HZ  # whole revolutions: the shaft and mesh ripple average out
    for start, torque in ((0.12 - 1.5 * rev, 50.0), (0.36 - 1.5 * rev, 100.0)):
        window = (t >= start) & (t < start + rev)
        assert force[window].mean() == pytest.approx(torque / RB, rel=2e-3)
        assert np.all(r["torque_nm"][window] == torque)
    # and the transient is real: just after the step the force rings about its new mean
    just_after, late = (t >= 0.12) & (t < 0.14), t >= 0.3
    assert force[just_after].std() > 2.0 * force[late].std()


@pytest.mark.slow
@pytest.mark.parametrize("mesh_model", ["original", "precalculated"])
def test_energy_balance_through_a_run_up(paper, mesh_model):
    """P_in + P_parametric = P_out + P_dissipated + dE/dt integrated over a run-up, within 1 % of the dissipation."""
    options = RunOptions(
        torque_nm=100.0,
        speed_rpm=1000.0,
        duration_s=0.3,
        settle_s=0.0,
        friction=0.03,
        cage_slip=0.01,
        energy_audit=True,
        mesh_model=mesh_model,
        speed_profile=RunUp(200.0, 1000.0, 0.02, 0.25),
        torque_profile=Ramp(60.0, 100.0, 0.05, 0.2),
    )
    r = simulate(paper, options)
    t = r["time_s"]
    p_in, p_out = r["power_input_w"].astype(float), r["power_output_w"].astype(float)
    p_d, p_p = r["power_dissipated_w"].astype(float), r["power_parametric_w"].astype(float)
    work = np.trapezoid(p_in + p_p - p_out - p_d, t)
    change = float(r["mechanical_energy_j"][-1]) - float(r["mechanical_energy_j"][0])
    # the run-up stores kinetic energy: J_total (omega_1^2 - omega_0^2) / 2 is most of the change
    assert change > 1.0
    assert abs(work - change) < 0.01 * np.trapezoid(p_d, t)


def test_the_imposed_angle_is_the_integral_of_the_speed(paper):
    """Gear 1 turns by int omega dt: for the smoothstep run-up, (v0 + v1) / 2 over its interval (closed form)."""
    v0, v1, t0, t1 = 300.0, 900.0, 0.01, 0.11
    options = RunOptions(
        torque_nm=50.0,
        speed_rpm=900.0,
        duration_s=0.13,
        settle_s=0.0,
        mesh_model="original",
        speed_profile=RunUp(v0, v1, t0, t1),
    )
    r = simulate(paper, options)
    t = r["time_s"]
    i0, i1 = np.searchsorted(t, t0), np.searchsorted(t, t1)
    turned = float(r["gear1_angle_rad"][i1]) - float(r["gear1_angle_rad"][i0])
    expected = 0.5 * (v0 + v1) * 2 * math.pi / 60 * (t[i1] - t[i0])
    assert turned == pytest.approx(expected, abs=1e-3)  # the deviation q_theta is far below a milliradian
    assert r["speed_rpm"][-1] == pytest.approx(v1)
    assert float(np.mean(r["gear1_speed_rad_s"][-1000:])) == pytest.approx(v1 * 2 * math.pi / 60, rel=1e-3)


@pytest.mark.slow
def test_original_model_runs_with_a_gear_fault(paper):
    """A root crack softens the tooth in the compliance table: a once-per-revolution DTE modulation appears."""
    from cmsim.faults.gear import RootCrack

    base = dict(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.12, settle_s=0.06, mesh_model="original")
    healthy = simulate(paper, RunOptions(**base))
    cracked = simulate(paper, RunOptions(**base, gear_faults=(RootCrack(gear=1, tooth=0, depth_m=2e-3),)))
    amp = [harmonic_amplitudes(r["dte_m"], r.sample_rate_hz, SHAFT_HZ, [1])[0] for r in (healthy, cracked)]
    assert amp[1] > 5 * amp[0]


def test_bad_combinations_are_refused(paper):
    with pytest.raises(InputError, match="mesh_torque_nm"):
        RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.1, mesh_model="original", mesh_torque_nm=10.0)
    with pytest.raises(InputError, match="did you mean 'original'"):
        RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.1, mesh_model="orignal")
    with pytest.raises(InputError, match="torque_profile: the ramp profile reaches -5"):
        RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.1, torque_profile=Ramp(10.0, -5.0, 0.0, 1.0))


def test_steady_twins_give_the_general_functions_numbers(paper):
    """The hot-loop twins of a constant run (kernel speed) equal the general mesh terms and rhs bit for bit."""
    from cmsim.dynamics.simulate import prepare

    options = RunOptions(torque_nm=60.0, speed_rpm=1200.0, duration_s=0.01, friction=0.04, cage_slip=0.02, seed=5)
    packed, y, _ = prepare(paper, options)
    p = packed.params
    balls, mesh = K.new_caches(p, 2)
    rng = np.random.default_rng(1)
    for t in rng.uniform(0.0, 0.05, 8):
        K.time_terms(t, p, balls[0], mesh[0])
        K.time_terms(t, p, balls[1], mesh[1])
        K.mesh_terms_steady(t, p, mesh[1])
        np.testing.assert_array_equal(mesh[0], mesh[1])
        state = y + rng.standard_normal(y.size) * np.abs(y).max() * 0.05
        state[19:] = rng.standard_normal(19) * 1e-3
        a, b = np.empty(38), np.empty(38)
        diag = np.zeros((2, 1, K.N_MESH_DIAG + packed.slots))
        K.rhs_cached(state, a, p, balls[0], mesh[0], np.zeros((4, 2)), diag[0], True)
        K.rhs_cached_steady(state, b, p, balls[0], mesh[0], np.zeros((4, 2)), diag[1], True)
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(diag[0], diag[1])


ORIGINAL_STATES = """
import json
import numpy as np
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.profiles import Sine, RunUp
from cmsim.dynamics.simulate import prepare
from cmsim.dynamics import _kernels as K
from cmsim.transmission import paper_transmission
options = RunOptions(torque_nm=60.0, speed_rpm=1200.0, duration_s=0.01, friction=0.04, cage_slip=0.02, seed=5,
                     mesh_model="original", torque_profile=Sine(60.0, 10.0, 30.0),
                     speed_profile=RunUp(600.0, 1200.0, 0.0, 0.02))
packed, y, _ = prepare(paper_transmission(), options)
rng = np.random.default_rng(0)
rows = []
for k in range(6):
    state = y + rng.standard_normal(y.size) * np.abs(y).max() * 0.05
    state[19:] = rng.standard_normal(19) * 1e-3
    d = np.empty(38)
    K.rhs(0.003 * k, state, d, packed.params)
    rows.append(d.tolist())
print(json.dumps(rows))
"""


@pytest.mark.slow
def test_original_model_rhs_compiled_equals_plain_python():
    import json
    import os
    import subprocess
    import sys

    rows = []
    for disable in ("0", "1"):
        env = dict(os.environ, NUMBA_DISABLE_JIT=disable)
        done = subprocess.run(
            [sys.executable, "-c", ORIGINAL_STATES], capture_output=True, text=True, env=env, timeout=600, check=False
        )
        assert done.returncode == 0, done.stderr
        rows.append(np.array(json.loads(done.stdout)))
    np.testing.assert_allclose(rows[0], rows[1], rtol=1e-9, atol=1e-10 * np.abs(rows[1]).max())


@pytest.mark.slow
def test_original_model_rk4_against_the_dop853_reference(paper):
    """The fixed-step kernel with the contact solve against scipy's DOP853 at rtol 1e-9 (same right-hand side)."""
    base = dict(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.01, settle_s=0.01, mesh_model="original")
    reference = simulate(paper, RunOptions(**base, method="dop853"))
    fixed = simulate(paper, RunOptions(**base))
    for name in ("bearing_1b1_force_loa_n", "mesh_force_n"):
        scale = np.abs(reference[name]).max()
        assert np.max(np.abs(fixed[name] - reference[name])) < 2e-3 * scale


@pytest.mark.slow
def test_interpolated_tables_approximate_the_original_model_under_a_fluctuating_torque(paper):
    """Pre-calculated model with tables across 50-100 N m against the exact original model, sine torque."""
    from cmsim.dynamics.profiles import Sine

    base = dict(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.3, settle_s=0.1, torque_profile=Sine(75.0, 25.0, 10.0))
    figures = []
    for model in ("original", "precalculated"):
        r = simulate(paper, RunOptions(**base, mesh_model=model))
        dte, force = r["dte_m"].astype(float), r["mesh_force_n"].astype(float)
        figures.append((dte.mean(), dte.std(), force.std()))
        # the mean mesh force over the record follows the mean torque: 75 N m / r_b (whole periods of 10 Hz)
        assert force.mean() == pytest.approx(75.0 / RB, rel=5e-3)
    np.testing.assert_allclose(figures[1], figures[0], rtol=0.03)
