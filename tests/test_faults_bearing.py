"""Bearing faults in the 19-dof model against numbers from outside the code.

- Kinematic defect frequencies FTF, BPFO = Z FTF, BPFI = Z (f_s - FTF), BSF
  (T. A. Harris & M. N. Kotzalas, Rolling Bearing Analysis, 5th ed., 2007,
  vol. 1 ch. 8; R. B. Randall & J. Antoni, MSSP 25 (2011) 485-520, eqs. (1)-(4)),
  the envelope-spectrum signatures of localized defects (Randall & Antoni,
  section 2: outer race at BPFO; inner race at BPFI with sidebands at the shaft
  speed, from the modulation by the load zone; ball at 2 x BSF with sidebands
  at FTF, the ball entering and leaving the load zone with its cage).
- Waviness: the radial force lines of H. Yhland, ASME J. Tribology 114 (1992)
  348-359 (table in N. Tandon & A. Choudhury, Tribology Int. 32 (1999) 469-480).
- Extra clearance: the radial load distribution of a bearing with clearance,
  Sjovall's integral J_r(eps) (Harris & Kotzalas, vol. 1, section 7.4).
- The energy balance of the whole model with a defect, and the fixed-step
  kernel against scipy's DOP853.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from cmsim.dynamics import _kernels as K
from cmsim.dynamics.dofs import N_DOF, dof
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.simulate import output_row, prepare, simulate
from cmsim.errors import InputError
from cmsim.faults.bearing import BallDefect, ExtraClearance, RaceDefect, Waviness, defect_depth_m, edge_impact
from cmsim.features.envelope import envelope_line_amplitudes, envelope_spectrum
from cmsim.features.spectrum import amplitude_spectrum
from cmsim.geometry import orders_of_bearing
from cmsim.signals.sensors import housing_acceleration

FS = 75000.0
SHAFT_HZ = 1000.0 / 60.0
#: the envelope band: around the 4 kHz housing resonance of cmsim.signals.sensors.TransferPath
BAND_HZ = (2000.0, 8000.0)
DEFECT = {"width_m": 1e-3, "depth_m": 20e-6}


@pytest.fixture(scope="module")
def runs(paper):
    """simulate() at 100 N m, 1000 rpm, settle 0.05 s, memoised per (faults, duration, options)."""
    cache = {}

    def run(faults=(), duration_s=1.0, **kw):
        key = (tuple(faults), duration_s, tuple(sorted(kw.items())))
        if key not in cache:
            cache[key] = simulate(
                paper,
                RunOptions(
                    torque_nm=100.0,
                    speed_rpm=1000.0,
                    duration_s=duration_s,
                    settle_s=0.05,
                    bearing_faults=tuple(faults),
                    **kw,
                ),
            )
        return cache[key]

    return run


@pytest.fixture(scope="module")
def orders(paper):
    return orders_of_bearing(paper.bearings["1b1"])


def housing(record, node="1b1"):
    return housing_acceleration(record[f"bearing_{node}_force_loa_n"].astype(float), FS)


def envelope_lines(record, freqs_hz):
    """Envelope-spectrum amplitudes of bearing 1b1's housing acceleration at freqs_hz [m/s^2]."""
    return envelope_line_amplitudes(housing(record), FS, freqs_hz, band_hz=BAND_HZ, min_bins=1.0)


def envelope_peak_hz(record, near_hz, half_window_hz):
    """Frequency of the strongest envelope line within +-half_window_hz of near_hz."""
    f, a = envelope_spectrum(housing(record), FS, band_hz=BAND_HZ)
    window = np.abs(f - near_hz) <= half_window_hz
    return f[window][np.argmax(a[window])], f[1]


# --- localized defects: envelope spectra -------------------------------------------------------------------------


@pytest.mark.slow
def test_outer_race_defect_line_at_bpfo(runs, orders):
    bpfo = orders.bpfo * SHAFT_HZ  # 60.35 Hz
    fault = RaceDefect("1b1", "outer", **DEFECT)  # in the load zone
    healthy = envelope_lines(runs(), [bpfo, 2 * bpfo])
    faulty = envelope_lines(runs([fault]), [bpfo, 2 * bpfo])
    assert np.all(faulty > 5.0 * healthy), (faulty, healthy)
    peak, df = envelope_peak_hz(runs([fault]), 100.0, 95.0)  # the strongest line of 5-195 Hz
    assert peak == pytest.approx(bpfo, abs=1.5 * df)


@pytest.mark.slow
def test_cage_slip_moves_the_outer_race_line(runs, paper, orders):
    slip = 0.1
    bpfo = orders.bpfo * SHAFT_HZ
    slipped = orders_of_bearing(paper.bearings["1b1"], slip).bpfo * SHAFT_HZ  # 54.31 Hz
    fault = RaceDefect("1b1", "outer", **DEFECT)
    healthy = envelope_lines(runs(cage_slip_mean=slip), [slipped])
    at_slipped, at_nominal = envelope_lines(runs([fault], cage_slip_mean=slip), [slipped, bpfo])
    assert at_slipped > 5.0 * healthy[0]
    assert at_nominal < 0.2 * at_slipped
    peak, df = envelope_peak_hz(runs([fault], cage_slip_mean=slip), 0.5 * (bpfo + slipped), 10.0)
    assert peak == pytest.approx(slipped, abs=1.5 * df)


@pytest.mark.slow
def test_inner_race_defect_bpfi_with_shaft_sidebands(runs, orders):
    bpfi = orders.bpfi * SHAFT_HZ  # 89.65 Hz
    lines = [bpfi - SHAFT_HZ, bpfi, bpfi + SHAFT_HZ]
    fault = RaceDefect("1b1", "inner", **DEFECT)
    healthy = envelope_lines(runs(), lines)
    faulty = envelope_lines(runs([fault]), lines)
    assert np.all(faulty > 5.0 * healthy), (faulty, healthy)
    # amplitude modulation through the load zone once per shaft turn: the sidebands are of the line's order
    assert min(faulty[0], faulty[2]) > 0.2 * faulty[1]
    for line in lines:
        peak, df = envelope_peak_hz(runs([fault]), line, 5.0)
        assert peak == pytest.approx(line, abs=1.5 * df)


@pytest.mark.slow
def test_ball_defect_2bsf_with_ftf_sidebands(runs, orders):
    ftf, two_bsf = orders.ftf * SHAFT_HZ, 2.0 * orders.bsf * SHAFT_HZ  # 6.71 Hz, 82.04 Hz
    lines = [two_bsf - ftf, two_bsf, two_bsf + ftf]
    fault = BallDefect("1b1", **DEFECT, ball=3)
    healthy = envelope_lines(runs(), lines)
    faulty = envelope_lines(runs([fault]), lines)
    assert np.all(faulty > 5.0 * healthy), (faulty, healthy)
    assert min(faulty[0], faulty[2]) > 0.2 * faulty[1]
    for line in lines:
        peak, df = envelope_peak_hz(runs([fault]), line, 3.0)
        assert peak == pytest.approx(line, abs=1.5 * df)
    # the strikes on both races are alike: the odd harmonic BSF stays well below 2 x BSF
    assert envelope_lines(runs([fault]), [orders.bsf * SHAFT_HZ])[0] < 0.5 * faulty[1]


# --- waviness -----------------------------------------------------------------------------------------------------


def waviness_lines(runs, fault):
    """Amplitude spectrum of what the waviness adds to bearing 1b1's force (same seed, minus the healthy run)."""
    extra = runs([fault], 0.5)["bearing_1b1_force_loa_n"].astype(float)
    healthy = runs((), 0.5)["bearing_1b1_force_loa_n"].astype(float)
    f, a = amplitude_spectrum(extra - healthy, FS, window="hann")

    def at(freq_hz, half_window_hz=2.0):
        return a[np.abs(f - freq_hz) <= half_window_hz].max()

    top = f[np.argmax(np.where(f > 3.0, a, 0.0))]
    return at, top, f[1]


@pytest.mark.slow
def test_outer_race_waviness_lines(runs, paper, orders):
    """Outer-race waviness of order n = k Z +- 1 gives a radial force at k Z FTF (Yhland 1992).

    With balls loaded alike, ball j at psi_j = Omega_c t + 2 pi j / Z pushes
    the ring by A cos(n psi_j) (cos psi_j, sin psi_j); the sum over j keeps
    only n -+ 1 = k Z, at the frequency k Z Omega_c (Yhland 1992; Tandon &
    Choudhury 1999, table 1). So order Z +- 1 (8, 10) must give a line at
    BPFO, order 2 Z - 1 (17) at 2 BPFO and not at BPFO, and order 5 (not
    k Z +- 1) far less. The outer ring is fixed, so the loaded ball set
    repeats every ball pass and every line lies at a multiple of BPFO: none at
    n FTF (53.6 Hz for n = 8).
    """
    z = paper.bearings["1b1"].balls
    bpfo, ftf = orders.bpfo * SHAFT_HZ, orders.ftf * SHAFT_HZ
    amp = 0.5e-6
    strong = {}
    for n in (z - 1, z + 1):
        at, top, df = waviness_lines(runs, Waviness("1b1", "outer", n, amp))
        assert top == pytest.approx(bpfo, abs=1.5 * df), n
        strong[n] = at(bpfo)
        assert at(n * ftf, 1.0) < 0.01 * strong[n]
    at, top, df = waviness_lines(runs, Waviness("1b1", "outer", 2 * z - 1, amp))
    assert top == pytest.approx(2 * bpfo, abs=1.5 * df)
    assert at(bpfo) < 0.05 * at(2 * bpfo)
    at, _, _ = waviness_lines(runs, Waviness("1b1", "outer", 5, amp))
    assert at(bpfo) < 0.1 * min(strong.values())


@pytest.mark.slow
def test_inner_race_waviness_lines(runs, paper, orders):
    """Inner-race waviness of order n = k Z -+ 1 gives a radial force at k Z (f_s - FTF) -+ f_s (Yhland 1992).

    Ring and balls now turn: A cos(n (psi_j - Omega_s t)) (cos psi_j, sin psi_j)
    summed over j keeps (n + 1) psi_j - n Omega_s t for n = k Z - 1, i.e.
    k Z (Omega_s - Omega_c) - Omega_s, and (n - 1) psi_j - n Omega_s t for
    n = k Z + 1, k Z (Omega_s - Omega_c) + Omega_s (Tandon & Choudhury 1999, table 1):
    BPFI - f_s for n = 8 and BPFI + f_s for n = 10.
    """
    z = paper.bearings["1b1"].balls
    bpfi = orders.bpfi * SHAFT_HZ
    for n, expected in ((z - 1, bpfi - SHAFT_HZ), (z + 1, bpfi + SHAFT_HZ)):
        at, top, df = waviness_lines(runs, Waviness("1b1", "inner", n, 0.5e-6))
        assert top == pytest.approx(expected, abs=1.5 * df), n
        assert at(bpfi) < 0.5 * at(expected)


# --- wear ---------------------------------------------------------------------------------------------------------


def sjovall_deflection(force_n, play_m, balls, k_hertz):
    """Radial deflection of a bearing with radial play under a radial load (Harris & Kotzalas, section 7.4).

    F = Z K (delta_r - c)^1.5 J_r(eps), eps = (1 - c / delta_r) / 2,
    J_r = 1/(2 pi) int [1 - (1 - cos psi) / (2 eps)]^1.5 cos psi dpsi over the load zone.
    """

    def j_r(eps):
        limit = math.acos(1.0 - 2.0 * eps) if eps < 1.0 else math.pi
        return quad(lambda p: max(1.0 - (1.0 - math.cos(p)) / (2.0 * eps), 0.0) ** 1.5 * math.cos(p), -limit, limit)[
            0
        ] / (2.0 * math.pi)

    def residual(d):
        return balls * k_hertz * (d - play_m) ** 1.5 * j_r(0.5 * (1.0 - play_m / d)) - force_n

    return brentq(residual, play_m * (1.0 + 1e-9), play_m + 1e-3, xtol=1e-15)


def static_state(paper, faults, seed):
    """Static deviations and the housing force of bearing 1b1 [N]."""
    packed, y, _ = prepare(
        paper, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.01, seed=seed, bearing_faults=tuple(faults))
    )
    out = output_row(packed, y)
    return y[:N_DOF], out[packed.row.bearing : packed.row.bearing + 2]


@pytest.mark.parametrize("seed", [0, 1])
def test_extra_clearance_adds_to_the_static_deflection(paper, seed):
    """Both bearings of shaft 1 worn by dc: the node moves along its load by dc and a bit more.

    The extra play moves the node by dc, and the load zone narrows (fewer balls
    share the load), which adds Hertz deflection: at 100 N m the node moves by
    about 1.14 dc, as Sjovall's load distribution predicts for the bearing's
    own load (Harris & Kotzalas, section 7.4); within the few per cent by
    which 9 discrete balls differ from the integral. (With only one bearing of
    the shaft worn, the statically indeterminate shaft hands part of its load
    to the other.)
    """
    brg = paper.bearings["1b1"]
    q0, f0 = static_state(paper, (), seed)
    ix = dof("1b1", "x")
    along = q0[ix : ix + 2] / np.linalg.norm(q0[ix : ix + 2])
    for extra in (5e-6, 20e-6):
        q1, f1 = static_state(paper, (ExtraClearance("1b1", extra), ExtraClearance("1b2", extra)), seed)
        moved = (q1 - q0)[ix : ix + 2] @ along
        predicted = sjovall_deflection(
            np.linalg.norm(f1), brg.radial_play_m + extra, brg.balls, brg.contact_stiffness_n_per_m1_5
        ) - sjovall_deflection(np.linalg.norm(f0), brg.radial_play_m, brg.balls, brg.contact_stiffness_n_per_m1_5)
        assert moved > extra
        assert moved == pytest.approx(predicted, rel=0.03)
        assert moved == pytest.approx(extra, rel=0.2)


# --- the kernel ---------------------------------------------------------------------------------------------------


def test_fault_terms_follow_the_profiles(paper):
    """e_j from the kernel's cached ball angles equals the module's profiles evaluated from psi_j."""
    brg = paper.bearings["1b1"]
    d_ball, r_out, r_in = brg.ball_diameter_m, brg.outer_race_diameter_m / 2, brg.inner_race_diameter_m / 2
    faults = (
        RaceDefect("1b1", "outer", 1.5e-3, 30e-6, angle_deg=-30.0),
        RaceDefect("1b1", "inner", 0.8e-3, 5e-6, angle_deg=45.0),
        BallDefect("1b1", 2e-3, 10e-6, ball=2),
        Waviness("1b1", "outer", 3, 1e-6, phase_deg=10.0),
        Waviness("1b1", "inner", 7, 0.3e-6, phase_deg=-20.0),
    )
    options = RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.01, cage_slip=0.05, bearing_faults=faults)
    packed, _, _ = prepare(paper, options)
    omega = options.speed_rad_s
    spin = orders_of_bearing(brg).bsf * omega
    balls, mesh = K.new_caches(packed.params, 1)
    hits = np.zeros(3, int)

    def wrap(a):
        return (a + np.pi) % (2 * np.pi) - np.pi

    def half_sine(u, width_rad, depth):
        return np.where(np.abs(u) < width_rad / 2, depth * np.cos(np.pi * u / width_rad), 0.0)

    for t in np.random.default_rng(0).uniform(0.0, 0.3, 3000):
        K.time_terms(t, packed.params, balls[0], mesh[0])
        psi = np.arctan2(balls[0, 0, :9, 1], balls[0, 0, :9, 0])
        e_out = half_sine(wrap(psi + math.radians(30.0)), 1.5e-3 / r_out, defect_depth_m(1.5e-3, 30e-6, d_ball))
        e_in = half_sine(wrap(psi - math.radians(45.0) - omega * t), 0.8e-3 / r_in, 5e-6)
        phi = spin * t
        e_ball = np.zeros(9)
        e_ball[2] = half_sine(phi - np.pi * np.round(phi / np.pi), 2e-3 / (d_ball / 2), 10e-6)
        wav = -1e-6 * np.cos(3 * (psi - math.radians(10.0))) - 0.3e-6 * np.cos(
            7 * (psi - math.radians(-20.0) - omega * t)
        )
        np.testing.assert_allclose(balls[0, 0, :9, K.B_E], e_out + e_in + e_ball + wav, rtol=0, atol=1e-13)
        hits += [np.any(e_out > 0), np.any(e_in > 0), e_ball[2] > 0]
        assert np.all(balls[0, 1:, :, K.B_E] == 0.0)  # healthy bearings
    assert np.all(hits > 10), hits


def test_outer_race_defect_is_placed_in_the_load_zone(paper):
    options = RunOptions(
        torque_nm=100.0,
        speed_rpm=1000.0,
        duration_s=0.01,
        bearing_faults=(RaceDefect("2b2", "outer", **DEFECT), RaceDefect("1b1", "outer", **DEFECT, angle_deg=100.0)),
    )
    packed, _, _ = prepare(paper, options)
    _, y, _ = prepare(paper, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.01))
    b_int, b_real = packed.params.bearings.ints, packed.params.bearings.reals
    ix = dof("2b2", "x")
    assert b_int[3, K.BI_FAULTS] == 1 and b_int[0, K.BI_FAULTS] == 1
    assert b_real[3, K.BR_FIRST] == pytest.approx(math.atan2(y[ix + 1], y[ix]), abs=1e-6)
    assert b_real[0, K.BR_FIRST] == pytest.approx(math.radians(100.0))
    assert np.all(b_int[[1, 2], K.BI_FAULTS] == 0)


def assert_energy_balance(r):
    """P_in + P_parametric = P_out + P_dissipated + dE/dt, integrated over the record, within 1 % of the
    dissipated energy."""
    t = r["time_s"]
    p_in, p_out = r["power_input_w"].astype(float), r["power_output_w"].astype(float)
    p_d, p_p = r["power_dissipated_w"].astype(float), r["power_parametric_w"].astype(float)
    work = np.trapezoid(p_in + p_p - p_out - p_d, t)
    change = float(r["mechanical_energy_j"][-1]) - float(r["mechanical_energy_j"][0])
    assert abs(work - change) < 0.01 * np.trapezoid(p_d, t)


@pytest.mark.slow
def test_energy_balance_with_an_outer_race_defect(runs):
    """The balance closes with the defect's e_j in E and P_parametric."""
    r = runs([RaceDefect("1b1", "outer", **DEFECT)], 0.3, friction=0.03, cage_slip=0.01, energy_audit=True)
    assert_energy_balance(r)
    # the defect's strikes do show in the parametric power (the ball dropping into the defect and climbing out)
    healthy = runs((), 0.3, friction=0.03, cage_slip=0.01, energy_audit=True)
    p_p = r["power_parametric_w"].astype(float)
    assert np.abs(p_p).max() > 1.5 * np.abs(healthy["power_parametric_w"]).max()


@pytest.mark.slow
def test_an_edged_spall_strikes_harder_as_it_widens(runs, orders):
    """The ball's strike on an edged spall's trailing edge grows with the width (A. Moazen Ahmadi,
    D. Petersen & C. Howard, MSSP 52-53 (2015) 309-326): the BPFO line of the housing's envelope above
    its mode (10-30 kHz) rises from 1 to 2 to 3 mm (the depth in proportion, 80 um per mm)."""
    bpfo = orders.bpfo * SHAFT_HZ

    def line(width_mm):
        spall = RaceDefect("1b1", "outer", width_mm * 1e-3, 80e-6 * width_mm, profile="edged")
        x = housing(runs([spall], 0.3))
        return float(envelope_line_amplitudes(x, FS, [bpfo], band_hz=(10000.0, 30000.0))[0])

    edged = [line(w) for w in (1.0, 2.0, 3.0)]
    assert edged[0] < 0.8 * edged[1] and edged[1] < 0.8 * edged[2], edged


@pytest.mark.slow
def test_energy_balance_with_an_edged_spall(runs):
    """The balance closes with an edged spall too: its impacts' power on the shaft is in P_parametric."""
    spall = RaceDefect("1b1", "outer", 2e-3, 160e-6, profile="edged")
    assert_energy_balance(runs([spall], 0.3, friction=0.03, cage_slip=0.01, energy_audit=True))


@pytest.mark.slow
def test_kernel_matches_dop853_with_faults(paper):
    """The rotated ball angles with fault terms at the stage times (RK4) against exact time terms (DOP853)."""
    faults = (
        RaceDefect("1b1", "outer", **DEFECT),
        RaceDefect("1b2", "inner", **DEFECT),
        BallDefect("2b1", **DEFECT),
        Waviness("2b2", "outer", 8, 0.5e-6),
    )
    common = {
        "torque_nm": 100.0,
        "speed_rpm": 1000.0,
        "duration_s": 0.04,
        "settle_s": 0.01,
        "friction": 0.03,
        "cage_slip": 0.02,
        "bearing_faults": faults,
    }
    fast = simulate(paper, RunOptions(**common))
    ref = simulate(paper, RunOptions(**common, method="dop853", rtol=1e-9))
    for node in ("1b1", "1b2", "2b1", "2b2"):
        x, xr = fast[f"bearing_{node}_force_loa_n"], ref[f"bearing_{node}_force_loa_n"]
        assert np.abs(x - xr).max() < 2e-3 * np.ptp(xr), node


# --- input --------------------------------------------------------------------------------------------------------


def test_defect_depth_is_bounded_by_the_sagitta():
    # D = 12.7 mm over a 1 mm defect: 6.35 mm - sqrt(6.35^2 - 0.5^2) mm = 19.716 um
    assert defect_depth_m(1e-3, 50e-6, 12.7e-3) == pytest.approx(19.716e-6, abs=1e-9)
    assert defect_depth_m(1e-3, 10e-6, 12.7e-3) == 10e-6
    assert defect_depth_m(20e-3, 1e-3, 12.7e-3) == 1e-3  # wider than the ball: the bottom is reached


@pytest.mark.parametrize("width_m, depth_m", [(2e-3, 200e-6), (3e-3, 60e-6)])
def test_edge_impact_is_the_momentum_of_the_ball_at_the_kink_over_hertz_time(width_m, depth_m):
    """A ball over an edged spall: its centre's path R - sqrt(R^2 - s^2) kinks where it passes from edge
    to edge (a spall deeper than the sagitta) or lands on and leaves the bottom; the race gives the
    ball's mass m = rho pi D^3 / 6 the jump of its radial velocity V = r omega x (slope jump), over
    Hertz's contact time 2.87 (m^2 / (R E*^2 V))^(1/5) (Johnson 1985, eq. 11.24)."""
    ball_d, race_d, omega = 12.7e-3, 77.706e-3, 62.0
    e, nu, rho = 208e9, 0.3, 7810.0
    big_r, r = ball_d / 2, race_d / 2
    hit = edge_impact(width_m, depth_m, ball_d, race_d, omega)
    c = width_m / 2
    sagitta = big_r - math.sqrt(big_r**2 - c**2)
    if depth_m >= sagitta:  # 2 mm, 200 um: sagitta 79.2 um; the slope at the centre c / sqrt(R^2 - c^2) each side
        assert hit.offset_rad == 0.0
        jump = 2 * c / math.sqrt(big_r**2 - c**2)
    else:  # 3 mm, 60 um: lands at s_b = sqrt(2 R h - h^2) = 0.8709 mm from each edge
        s_b = math.sqrt(2 * big_r * depth_m - depth_m**2)
        assert s_b == pytest.approx(0.8709e-3, rel=1e-4)
        assert hit.offset_rad == pytest.approx((c - s_b) / r, rel=1e-12)
        jump = s_b / (big_r - depth_m)
    mass = rho * math.pi * ball_d**3 / 6  # 8.38 g
    v = jump * r * omega
    assert hit.impulse_n_s == pytest.approx(mass * v, rel=1e-12)
    e_star = e / (2 * (1 - nu**2))
    assert hit.duration_s == pytest.approx(2.87 * (mass**2 / (big_r * e_star**2 * v)) ** 0.2, rel=1e-12)
    assert 20e-6 < hit.duration_s < 100e-6  # tens of microseconds: resolved by the 75 kHz record's substeps
    # a spall twice as large: a deep one's strike (the trailing edge's) grows as its width, a shallow one's
    # as the square root of its depth
    ratio = edge_impact(2 * width_m, 2 * depth_m, ball_d, race_d, omega).impulse_n_s / hit.impulse_n_s
    assert ratio > 2.0 if depth_m >= sagitta else ratio == pytest.approx(math.sqrt(2), rel=0.02)
    # no motion about the spall, no impact
    assert edge_impact(width_m, depth_m, ball_d, race_d, 0.0).impulse_n_s == 0.0


def test_labels():
    # a localized defect is graded by its depth, the severity key of a scenario's bearing faults
    depth = DEFECT["depth_m"]
    assert RaceDefect("1b1", "outer", **DEFECT).label() == ("outer_race_defect", "1b1:outer", depth, "m")
    assert RaceDefect("2b2", "inner", **DEFECT).label() == ("inner_race_defect", "2b2:inner", depth, "m")
    assert BallDefect("1b2", 0.5e-3, 1e-5, ball=4).label() == ("ball_defect", "1b2:ball4", 1e-5, "m")
    assert Waviness("2b1", "outer", 8, 1e-6).label() == ("outer_race_waviness", "2b1:outer", 1e-6, "m")
    assert ExtraClearance("1b1", 2e-5).label() == ("extra_clearance", "1b1", 2e-5, "m")


@pytest.mark.parametrize(
    "make, field, words",
    [
        (lambda: RaceDefect("1b1", "outer", 30e-3, 20e-6), "bearing_faults[0].width_m", "a defect wider than"),
        (lambda: RaceDefect("1b1", "inner", 1e-3, 7e-3), "bearing_faults[0].depth_m", "deeper than the ball radius"),
        (lambda: BallDefect("1b1", 1e-3, 1e-5, ball=9), "bearing_faults[0].ball", "allowed: >= 0 and <= 8"),
        (lambda: BallDefect("1b1", 25e-3, 1e-5), "bearing_faults[0].width_m", "a defect wider than"),
        (lambda: RaceDefect("1B1", "outer", 1e-3, 1e-5), "bearing_faults[0].bearing", "did you mean '1b1'"),
        (lambda: ExtraClearance("3b1", 1e-6), "bearing_faults[0].bearing", "allowed: 1b1, 1b2, 2b1, 2b2"),
        (lambda: Waviness("1b1", "outer", 8, 7e-3), "bearing_faults[0].amplitude_m", "half the ball diameter"),
    ],
)
def test_faults_beyond_the_geometry_are_refused(paper, make, field, words):
    with pytest.raises(InputError) as err:
        simulate(paper, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.01, bearing_faults=(make(),)))
    assert err.value.field == field
    assert words in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize(
    "make, field, words",
    [
        (lambda: RaceDefect("1 b1", "outer", 1e-3, 1e-5), "bearing", "expected the name of a bearing"),
        (lambda: ExtraClearance(3, 1e-6), "bearing", "allowed: 1b1, 1b2, 2b1, 2b2 on the seed's transmission"),
        (lambda: RaceDefect("1b1", "outter", 1e-3, 1e-5), "race", "did you mean 'outer'"),
        (lambda: RaceDefect("1b1", "outer", 0.0, 1e-5), "width_m", "allowed: > 0"),
        (lambda: RaceDefect("1b1", "outer", 1e-3, 1e-5, profile="edge"), "profile", "did you mean 'edged'"),
        (lambda: RaceDefect("1b1", "outer", 1e-3, 1e-5, profile=2), "profile", "allowed: 'half_sine', 'edged'"),
        (lambda: BallDefect("1b1", 1e-3, -1e-5), "depth_m", "allowed: > 0"),
        (lambda: BallDefect("1b1", 1e-3, 1e-5, ball=-1), "ball", "allowed: >= 0"),
        (lambda: Waviness("2b2", "inner", 0, 1e-6), "order", "allowed: >= 1"),
        (lambda: Waviness("2b2", "inner", 2.0, 1e-6), "order", "expected an integer"),
        (lambda: ExtraClearance("1b1", -1e-6), "clearance_m", "allowed: >= 0 and < 0.001"),
        (lambda: ExtraClearance("1b1", 2e-3), "clearance_m", "allowed: >= 0 and < 0.001"),
        (
            lambda: RunOptions(torque_nm=1.0, speed_rpm=1.0, duration_s=1.0, bearing_faults=("spall",)),
            "bearing_faults[0]",
            "expected a RaceDefect",
        ),
    ],
)
def test_bad_fault_parameters_are_refused(make, field, words):
    with pytest.raises(InputError) as err:
        make()
    assert err.value.field == field
    assert words in str(err.value) and "\n" not in str(err.value)
