"""The 19-dof model against laws and analytic values: static balance, energy, modes, spectra, accuracy.

Literature tier: Newton's laws at static equilibrium (mean mesh force T / r_b,
reactions, torques), the energy balance of the whole model, the natural
frequencies of the linearised system, the kinematic GMF and BPFO, and the
accuracy of the fixed-step kernel against scipy's DOP853 at rtol 1e-9.
"""

import math

import numpy as np
import pytest
from scipy.signal import find_peaks

from cmsim.dynamics import _kernels as K
from cmsim.dynamics.dofs import N_DOF
from cmsim.dynamics.equilibrium import natural_frequencies_hz
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.simulate import DIVERGENCE_LIMIT_M, DIVERGENCE_LIMIT_RAD, output_row, prepare, simulate
from cmsim.features.spectrum import amplitude_spectrum, harmonic_amplitudes
from cmsim.geometry import orders_of_bearing

RB = 28 * 3.175e-3 / 2 * math.cos(math.radians(20))
GMF = 28 * 1000 / 60


def equilibrium_row(paper, **kw):
    options = RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.01, **kw)
    packed, y, _ = prepare(paper, options)
    out = output_row(packed, y)
    return packed, y, out


def test_static_equilibrium_balances_forces_and_torques(paper):
    packed, y, out = equilibrium_row(paper)
    mesh_force = out[packed.row.mesh]
    assert mesh_force == pytest.approx(100.0 / RB, rel=5e-3)
    housing = out[packed.row.bearing : packed.row.bearing + 8].reshape(4, 2)  # 1b1, 1b2, 2b1, 2b2
    shaft1, shaft2 = housing[0] + housing[1], housing[2] + housing[3]
    np.testing.assert_allclose(shaft1, -shaft2, rtol=1e-8, atol=1e-6)
    assert np.hypot(*shaft1) == pytest.approx(mesh_force, rel=1e-8)
    # output torque equals input torque (z1 = z2, no friction)
    assert out[packed.row.power] / packed.params.drive.reals[K.OP_OMEGA] == pytest.approx(100.0, rel=1e-9)


def test_record_mean_mesh_force(paper):
    r = simulate(paper, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.2, settle_s=0.05))
    assert r["mesh_force_n"].mean() == pytest.approx(100.0 / RB, rel=5e-3)
    assert r["input_torque_nm"].mean() == pytest.approx(100.0, rel=5e-3)


def test_friction_moments_explain_the_torque_difference(paper):
    r = simulate(paper, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.2, settle_s=0.05, friction=0.05))
    t_in = float(np.mean(r["input_torque_nm"]))
    predicted = float(np.mean(-r["mesh_friction_torque_gear1_nm"] + r["mesh_friction_torque_gear2_nm"]))
    assert t_in > 100.0  # friction costs input torque
    assert t_in - 100.0 == pytest.approx(predicted, rel=0.05)


def test_energy_balance(paper):
    """P_in + P_parametric = P_out + P_dissipated + dE/dt, integrated over the record."""
    r = simulate(
        paper,
        RunOptions(
            torque_nm=100.0,
            speed_rpm=1000.0,
            duration_s=0.3,
            settle_s=0.05,
            friction=0.03,
            cage_slip=0.01,
            energy_audit=True,
        ),
    )
    t = r["time_s"]
    p_in, p_out = r["power_input_w"].astype(float), r["power_output_w"].astype(float)
    p_d, p_p = r["power_dissipated_w"].astype(float), r["power_parametric_w"].astype(float)
    work = np.trapezoid(p_in + p_p - p_out - p_d, t)
    change = float(r["mechanical_energy_j"][-1]) - float(r["mechanical_energy_j"][0])
    dissipated = np.trapezoid(p_d, t)
    assert abs(work - change) < 0.01 * dissipated
    # and in the plain form over the steady interval
    assert p_in.mean() == pytest.approx(p_out.mean() + p_d.mean(), rel=0.01)


def test_natural_frequencies_appear_in_the_free_response(paper):
    """Kick every dof from static equilibrium (rotation nearly frozen) and read the ringing."""
    options = RunOptions(torque_nm=100.0, speed_rpm=0.01, duration_s=0.05, settle_s=0.0)
    packed, y, _ = prepare(paper, options)
    q0 = y[:N_DOF].copy()
    freqs = natural_frequencies_hz(packed, q0)
    rng = np.random.default_rng(1)
    y = y.copy()
    y[N_DOF:] = rng.standard_normal(N_DOF) * np.where(packed.params.roles.rotation, 1e-2, 1e-3)
    n = options.samples
    out = np.empty((n, packed.row.width))
    status, _ = K.integrate(y, 0.0, 1 / 75000, n, 4, packed.params, out, 1, DIVERGENCE_LIMIT_M, DIVERGENCE_LIMIT_RAD)
    assert status == -1
    motion = out[:, :N_DOF] - q0
    f, a = amplitude_spectrum(motion / np.std(motion, axis=0), 75000, window="boxcar", axis=0)
    spectrum = np.where(f > 200.0, a.sum(axis=1), 0.0)
    peaks, _ = find_peaks(spectrum, prominence=0.02 * spectrum.max())
    strongest = f[peaks][np.argsort(spectrum[peaks])[::-1][:5]]
    assert len(strongest) >= 4
    for peak in strongest:  # each within the 20 Hz resolution (+ damping shift) of an eigenfrequency
        assert np.min(np.abs(freqs - peak)) < max(30.0, 0.01 * peak), (peak, freqs)


@pytest.mark.slow
def test_bearing_force_lines_at_gmf_harmonics(paper):
    r = simulate(paper, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=1.0, settle_s=0.1))
    f, a = amplitude_spectrum(r["bearing_1b1_force_loa_n"], 75000)
    df = f[1]
    for k in range(1, 6):
        window = (f > k * GMF - 5 * df) & (f < k * GMF + 5 * df)
        peak = f[window][np.argmax(a[window])]
        assert abs(peak - k * GMF) <= df
    top = np.argsort(a * (f > 200))[::-1][:3]
    assert all(np.min(np.abs(f[i] - GMF * np.arange(1, 13))) <= df for i in top)


@pytest.mark.slow
def test_bpfo_line_and_its_smearing_by_cage_slip(paper):
    """The varying compliance of bearing 1b1 moves its node at BPFO; ball slip smears that line.

    With bounded random slip of standard deviation sigma (radians) the coherent
    part of the Z-th harmonic of the ball set falls by exp(-(Z sigma)^2 / 2)
    and a broadband pedestal appears.
    """
    bpfo = orders_of_bearing(paper.bearings["1b1"]).bpfo * 1000 / 60
    spectra, forces = {}, {}
    for slip in (0.0, 0.15):
        r = simulate(
            paper, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=2.0, settle_s=0.1, cage_slip=slip, seed=3)
        )
        f, a = amplitude_spectrum(r["1b1_y_m"], 75000)
        spectra[slip] = (f, a)
        forces[slip] = amplitude_spectrum(r["bearing_1b1_force_loa_n"], 75000)[1]
    f, a0 = spectra[0.0]
    _, a1 = spectra[0.15]
    df = f[1]
    near = np.abs(f - bpfo) <= df
    assert f[np.argmax(np.where(np.abs(f - bpfo) < 5, a0, 0))] == pytest.approx(bpfo, abs=df)
    assert a0[near].max() > 5 * np.median(a0[(f > 20) & (f < 200)])  # a clear line
    # slip lowers and widens it
    assert a1[near].max() < 0.8 * a0[near].max()
    assert np.median(a1[(f > 20) & (f < 200)]) > 100 * np.median(a0[(f > 20) & (f < 200)])
    # the bearing force shows the line too, and the slip spreads its energy into a pedestal
    low = (f > 20) & (f < 200)
    assert forces[0.0][near].max() > 100 * np.median(forces[0.0][low])
    assert np.median(forces[0.15][low]) > 100 * np.median(forces[0.0][low])
    band = np.abs(f - bpfo) <= 8.0

    def concentration(a):
        return (a[near] ** 2).sum() / (a[band] ** 2).sum()

    assert concentration(a1) < concentration(a0)


@pytest.mark.slow
def test_kernel_matches_dop853_reference(paper):
    common = dict(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.06, settle_s=0.01, friction=0.03)
    fast = simulate(paper, RunOptions(**common))
    ref = simulate(paper, RunOptions(**common, method="dop853", rtol=1e-9))
    for node in ("1b1", "2b2"):
        x, xr = fast[f"bearing_{node}_force_loa_n"], ref[f"bearing_{node}_force_loa_n"]
        assert np.sqrt(np.mean(x.astype(float) ** 2)) == pytest.approx(
            np.sqrt(np.mean(xr.astype(float) ** 2)), rel=0.01
        )
        assert np.std(x) == pytest.approx(np.std(xr), rel=0.01)
    h = harmonic_amplitudes(fast["bearing_1b1_force_loa_n"], 75000, GMF, range(1, 6), period_hz=GMF)
    hr = harmonic_amplitudes(ref["bearing_1b1_force_loa_n"], 75000, GMF, range(1, 6), period_hz=GMF)
    big = hr > 0.05 * hr.max()
    np.testing.assert_allclose(h[big], hr[big], rtol=0.01)
    np.testing.assert_allclose(h, hr, atol=0.01 * hr.max())


def test_wrong_mesh_torque_overestimates_dte(paper):
    """The seed's section 4: a table at 10 N m used at 100 N m gives a different, larger DTE."""
    right = simulate(paper, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.05, settle_s=0.05))
    wrong = simulate(
        paper, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.05, settle_s=0.05, mesh_torque_nm=10.0)
    )
    assert wrong.meta["mesh_torque_nm"] == 10.0
    assert wrong["dte_m"].mean() > 1.03 * right["dte_m"].mean()
