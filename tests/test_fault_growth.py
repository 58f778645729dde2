"""Fault growth laws against closed forms, independent quadratures and the involute's kinematics."""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from cmsim.contact.ltca import ContactModel
from cmsim.contact.wear import flank_wear_profiles, grow_flank_wear, mesh_cycle_loads
from cmsim.errors import InputError
from cmsim.faults.gear import FlankWear
from cmsim.faults.growth import (
    ROOT_BENDING_SN,
    ArchardWear,
    DutyBlock,
    DutyCycle,
    ParisLaw,
    SNCurve,
    SpallGrowth,
    draw_growth_laws,
    lognormal_factors,
    miner_damage,
    paris_critical_depth_m,
    paris_cycles_to_failure,
    paris_depth_m,
    root_section,
    spall_cycles_to_failure,
    spall_width_after_blocks_m,
    spall_width_m,
)
from cmsim.io.mesh_tables import mesh_table

H = 6.4e-3  # tooth thickness at the critical section [m]
STRESS = 350e6  # root stress range [Pa]


def _tada(alpha):  # Tada, Paris & Irwin, single edge crack in bending, typed from the handbook
    return 1.122 - 1.40 * alpha + 7.33 * alpha**2 - 13.08 * alpha**3 + 14.0 * alpha**4


def test_paris_constant_factor_matches_the_closed_form_integral():
    law = ParisLaw(coefficient_m_per_cycle_mpa=5e-12, exponent=3.0, fracture_toughness_mpa_sqrt_m=1e4)
    y, a0 = 1.12, 0.2e-3
    m, c = law.exponent, law.coefficient_m_per_cycle_mpa
    # da/dN = c (y s sqrt(pi a))^m: a^(1 - m/2) = a0^(1 - m/2) + (1 - m/2) c (y s sqrt(pi))^m N
    q, growth = 1.0 - m / 2.0, c * (y * STRESS / 1e6 * math.sqrt(math.pi)) ** m
    to_half = ((0.5 * H) ** q - a0**q) / (q * growth)  # cycles to a = h / 2, below the failure depth
    cycles = to_half * np.array([0.0, 0.25, 0.5, 0.9, 0.99, 1.0])
    got = paris_depth_m(a0, cycles, stress_range_pa=STRESS, thickness_m=H, law=law, geometry_factor=y)
    expected = (a0**q + q * growth * cycles) ** (1.0 / q)
    assert expected[-1] == pytest.approx(0.5 * H)
    np.testing.assert_allclose(got, expected, rtol=5e-3)
    assert np.max(np.abs(got / expected - 1.0)) < 1e-6  # measured: the integrator's tolerance


def test_paris_handbook_factor_matches_quadrature_and_stops_at_the_critical_depth():
    law = ParisLaw()
    a0 = 0.1e-3

    def rate(a):
        dk = _tada(a / H) * STRESS / 1e6 * math.sqrt(math.pi * a)
        return law.coefficient_m_per_cycle_mpa * dk**law.exponent

    a_crit = paris_critical_depth_m(STRESS, H, law)
    # the first of K_max = K_IC and a = 0.6 h
    k_at = _tada(a_crit / H) * STRESS / 1e6 * math.sqrt(math.pi * a_crit)
    assert a_crit < 0.6 * H and k_at == pytest.approx(law.fracture_toughness_mpa_sqrt_m, rel=1e-9)
    depths = np.array([0.2e-3, 0.5e-3, 1e-3, 2e-3, 3e-3])
    n_quad = np.array([quad(lambda a: 1.0 / rate(a), a0, d, epsabs=0, epsrel=1e-12, limit=200)[0] for d in depths])
    got = paris_depth_m(a0, n_quad, stress_range_pa=STRESS, thickness_m=H, law=law)
    np.testing.assert_allclose(got, depths, rtol=5e-3)
    n_fail = quad(lambda a: 1.0 / rate(a), a0, a_crit, epsabs=0, epsrel=1e-12, limit=200)[0]
    got_fail = paris_cycles_to_failure(a0, stress_range_pa=STRESS, thickness_m=H, law=law)
    assert got_fail == pytest.approx(n_fail, rel=5e-3)
    after = paris_depth_m(a0, [n_fail * 1.01, 10 * n_fail], stress_range_pa=STRESS, thickness_m=H, law=law)
    np.testing.assert_allclose(after, a_crit, rtol=1e-12)
    # a tough material fails at the stated fraction of the thickness instead
    tough = ParisLaw(fracture_toughness_mpa_sqrt_m=1e4)
    assert paris_critical_depth_m(STRESS, H, tough) == pytest.approx(0.6 * H, rel=1e-12)
    with pytest.raises(InputError, match="critical depth"):
        paris_depth_m(a_crit * 1.01, [1.0], stress_range_pa=STRESS, thickness_m=H, law=law)


def test_root_section_method_b_against_method_c_with_the_contact_ratio_factor(paper_pair):
    # ISO 6336-3: method C's Y_Fa Y_Sa Y_eps (load at the tip, Y_eps = 0.25 + 0.75 / eps_alpha) stands for
    # method B's Y_F Y_S (load at the outer point of single-pair contact)
    pair = paper_pair
    tooth = pair.tooth1
    tip = root_section(tooth, tooth.involute_end_radius_m)
    hpstc = root_section(tooth, pair.radius_on_gear1_m(pair.single_contact_end_m))
    y_eps = 0.25 + 0.75 / pair.contact_ratio
    assert hpstc.form_factor * hpstc.stress_correction == pytest.approx(
        tip.form_factor * tip.stress_correction * y_eps, rel=0.05
    )
    # a 20-degree full-depth tooth of 28 teeth: Y_Fa and Y_Sa of the standard's charts' range
    assert 2.3 < tip.form_factor < 2.9 and 1.5 < tip.stress_correction < 1.9
    assert tip.thickness_m == pytest.approx(H, rel=0.05)


@pytest.fixture(scope="module")
def cycle_loads(paper):
    return mesh_cycle_loads(ContactModel(paper), 100.0, wear=ArchardWear(1e-17), positions=81)


def test_archard_wear_follows_the_involute_sliding_and_hertz_pressure(paper, paper_pair, cycle_loads):
    loads, pair = cycle_loads, paper_pair
    g = paper.gear1
    k, b = 1e-17, g.face_width_m
    rb1, rb2 = pair.tooth1.base_radius_m, pair.tooth2.base_radius_m
    z1, z2 = g.teeth, paper.gear2.teeth
    use = loads.involute & (loads.force_n > 0)
    r1 = loads.radius1_m[use]
    ell = np.sqrt(r1**2 - rb1**2)  # distance from T1 along the line of action
    rho2 = pair.line_of_action_length_m - ell
    sliding = (1.0 + z1 / z2) * np.abs(ell - pair.pitch_point_m)  # per unit omega1
    e_star = g.youngs_modulus_pa / (2.0 * (1.0 - g.poisson_ratio**2))
    # the middle of the zone B-D of single-pair contact (under load the neighbours' contacts reach into it)
    middle = 0.5 * (pair.single_contact_start_m + pair.single_contact_end_m)
    single = np.abs(ell - middle) < 0.07 * pair.base_pitch_m
    assert single.sum() >= 5
    force = np.where(single, 100.0 / rb1, loads.force_n[use])  # single-pair load: T / r_b
    np.testing.assert_allclose(loads.force_n[use][single], 100.0 / rb1, rtol=1e-6)
    r_eff = 1.0 / (1.0 / ell + 1.0 / rho2)
    a = np.sqrt(4.0 * force * r_eff / (math.pi * b * e_star))
    p = force / (2.0 * a * b)
    expected1 = k * p * 2.0 * a * sliding / ell
    expected2 = k * p * 2.0 * a * sliding / (rho2 * z1 / z2)
    np.testing.assert_allclose(loads.depth1_m[use], expected1, rtol=0.03, atol=1e-3 * expected1.max())
    np.testing.assert_allclose(loads.depth2_m[use], expected2, rtol=0.03, atol=1e-3 * expected2.max())
    # zero at the pitch point (pure rolling), largest at the driver's start of active profile
    near = np.argmin(np.abs(ell - pair.pitch_point_m))
    assert loads.depth1_m[use][near] < 0.05 * loads.depth1_m.max()
    top = r1[np.argmax(loads.depth1_m[use])]
    active = pair.radius_on_gear1_m(pair.end_of_contact_m) - pair.sap_radius_1_m
    assert top < pair.sap_radius_1_m + 0.1 * active
    assert rb2 > 0 and loads.pressure_max_pa == pytest.approx(4.0 / math.pi * p[single].max(), rel=0.03)


def test_worn_profile_grows_with_cycles_and_feeds_back(paper, cycle_loads):
    w1, w2 = flank_wear_profiles(cycle_loads, 1e7, gear_ratio=1.0)
    assert max(w1.depth_m) == pytest.approx(1e7 * cycle_loads.depth1_m.max(), rel=1e-9)
    assert isinstance(w2, FlankWear) and w2.gear == 2
    grown = grow_flank_wear(paper, 100.0, 1e7, steps=1, wear=ArchardWear(1e-17))
    updated = grow_flank_wear(paper, 100.0, 1e7, steps=4, wear=ArchardWear(1e-17))
    # one step is the linear extrapolation; updating the geometry relieves the most worn band (the root)
    assert max(grown[0].depth_m) == pytest.approx(max(w1.depth_m), rel=0.05)
    assert max(updated[0].depth_m) < max(grown[0].depth_m)


def test_uniform_flank_wear_shifts_the_transmission_error(paper, paper_pair):
    n, d = 32, 5e-6
    tooth = paper_pair.tooth1
    healthy, _ = mesh_table(paper, 100.0, positions=n, cache=False)
    worn, _ = mesh_table(
        paper, 100.0, positions=n, cache=False, faults=(FlankWear(1, (tooth.root_radius_m, 0.05), (d, d)),)
    )
    shift = worn.transmission_error_m.reshape(-1, n) - healthy.transmission_error_m[None, :]
    # every gap opens by d along the line of action: the TE by d, r_b1 / lever at a tip-rounding contact
    np.testing.assert_allclose(shift, d, rtol=0.03)
    single = healthy.pairs_loaded == 1
    np.testing.assert_allclose(shift[:, single], d, rtol=1e-6)
    assert np.ptp(worn.transmission_error_m) == pytest.approx(np.ptp(healthy.transmission_error_m), abs=0.03 * d)


def test_partial_flank_wear_changes_the_te_where_the_geometry_says(paper, paper_pair):
    n, d = 64, 1e-6
    pair = paper_pair
    a, pb = pair.start_of_contact_m, pair.base_pitch_m
    band = (pair.radius_on_gear1_m(a + 0.76 * pb), pair.radius_on_gear1_m(a + 0.84 * pb))
    healthy, _ = mesh_table(paper, 100.0, positions=n, cache=False)
    worn, _ = mesh_table(paper, 100.0, positions=n, cache=False, faults=(FlankWear(1, band, (d, d)),))
    # the period's positions: gear-1 tooth contacts at L = A + u p_b (+ p_b), u from the rotation
    rb1 = pair.tooth1.base_radius_m
    ell = rb1 * (healthy.period_rotation_rad + pair.working_pressure_angle_rad + pair.tooth1.base_half_angle_rad)
    u = np.mod(ell - a, pb) / pb
    inside, outside = (u > 0.77) & (u < 0.83), (u < 0.75) | (u > 0.85)
    assert healthy.pairs_loaded[inside].max() == 1  # the band lies in single-pair contact
    change = worn.transmission_error_m[:n] - healthy.transmission_error_m
    np.testing.assert_allclose(change[inside], d, rtol=1e-6)  # the one pair's gap opens by d
    np.testing.assert_allclose(change[outside], 0.0, atol=1e-6 * d)  # the band is out of contact
    predicted = healthy.transmission_error_m + d * ((u >= 0.76) & (u <= 0.84))
    assert np.ptp(worn.transmission_error_m) == pytest.approx(np.ptp(predicted), abs=1e-3 * d)
    assert np.ptp(worn.transmission_error_m) > np.ptp(healthy.transmission_error_m) + 0.5 * d


def test_flank_wear_refuses_bad_profiles():
    with pytest.raises(InputError, match="increasing"):
        FlankWear(1, (0.045, 0.044), (1e-6, 1e-6))
    with pytest.raises(InputError, match="depth_m"):
        FlankWear(1, (0.044, 0.045), (1e-6,))
    with pytest.raises(InputError, match=r"depth_m\[1\]"):
        FlankWear(1, (0.044, 0.045), (1e-6, -1e-6))


def test_miner_two_level_duty_is_the_sum_of_its_parts():
    duty = DutyCycle((DutyBlock(10.0, 100.0, 1500.0), DutyBlock(2.0, 160.0, 1000.0)), repeats=3)
    cycles = duty.cycles(speed_factor=28 / 35)
    np.testing.assert_allclose(cycles, [3 * 10 * 60 * 1500 * 0.8, 3 * 2 * 60 * 1000 * 0.8], rtol=1e-12)
    assert duty.hours == pytest.approx(36.0)
    stresses = (600e6, 900e6)
    both = miner_damage(list(zip(cycles, stresses, strict=True)), ROOT_BENDING_SN)
    parts = [miner_damage([(c, s)], ROOT_BENDING_SN) for c, s in zip(cycles, stresses, strict=True)]
    assert both == pytest.approx(sum(parts), rel=1e-12)
    k = math.log(3e3) / math.log(2.5)
    expected = sum(c / (3e6 * (1e9 / s) ** k) for c, s in zip(cycles, stresses, strict=True))
    assert both == pytest.approx(expected, rel=1e-12)
    # the Basquin curve: failure (D = 1) at N(S) cycles
    curve = SNCurve(1e6, 5000.0, 3.0)
    assert miner_damage([(1e6 * (5000.0 / 2500.0) ** 3, 2500.0)], curve) == pytest.approx(1.0, rel=1e-12)
    with pytest.raises(InputError, match="blocks"):
        DutyCycle(())


def test_spall_width_follows_the_exponential_law():
    law = SpallGrowth(rate_per_cycle=2e-7, stress_ref_pa=2e9, exponent=3.0, failure_width_m=3e-3)
    w0, stress = 0.3e-3, 1.6e9
    rate = 2e-7 * (1.6 / 2.0) ** 3
    sol = solve_ivp(lambda _n, w: rate * w, (0, 1e7), [w0], rtol=1e-11, atol=1e-15, dense_output=True)
    cycles = np.array([0.0, 1e6, 4e6, 8e6])
    np.testing.assert_allclose(spall_width_m(w0, cycles, stress, law), sol.sol(cycles)[0], rtol=1e-6)
    n_fail = spall_cycles_to_failure(w0, stress, law)
    assert n_fail == pytest.approx(math.log(10.0) / rate, rel=1e-12)
    assert spall_width_m(w0, 2 * n_fail, stress, law) == pytest.approx(3e-3)
    blocks = [(1e6, 1.6e9), (2e6, 2.0e9)]
    expected = [w0 * math.exp(rate * 1e6), w0 * math.exp(rate * 1e6 + 2e-7 * 2e6)]
    np.testing.assert_allclose(spall_width_after_blocks_m(w0, blocks, law), expected, rtol=1e-12)


def test_scatter_draws_have_the_stated_moments():
    rng = np.random.default_rng(7)
    f = lognormal_factors(rng, 0.4, 40000)
    assert f.mean() == pytest.approx(1.0, abs=0.01) and f.std() / f.mean() == pytest.approx(0.4, abs=0.015)
    laws = [draw_growth_laws(np.random.default_rng(i)) for i in range(400)]
    c = np.array([law.paris.coefficient_m_per_cycle_mpa for law in laws]) / ParisLaw().coefficient_m_per_cycle_mpa
    assert c.mean() == pytest.approx(1.0, abs=0.08) and np.all(c > 0)
    k_ic = np.array([law.paris.fracture_toughness_mpa_sqrt_m for law in laws])
    assert k_ic.std() / 60.0 == pytest.approx(0.1, abs=0.015)
    assert draw_growth_laws(np.random.default_rng(3)) == draw_growth_laws(np.random.default_rng(3))


def test_flank_wear_fault_type_moves_the_te_as_its_gaps_open(paper, paper_pair):
    from cmsim.engine.faults import build_faults, parse_faults

    n, pair = 64, paper_pair
    healthy, _ = mesh_table(paper, 100.0, positions=n, cache=False)
    te = healthy.transmission_error_m
    rb1, a, pb = pair.tooth1.base_radius_m, pair.start_of_contact_m, pair.base_pitch_m
    ell = rb1 * (healthy.period_rotation_rad + pair.working_pressure_angle_rad + pair.tooth1.base_half_angle_rad)
    u = np.mod(ell - a, pb) / pb
    # the pairs on the path of contact: at L = A + u p_b, and at L + p_b while that is before its end E
    double = a + (u + 1.0) * pb <= pair.end_of_contact_m
    radius = [np.sqrt(rb1**2 + (a + (u + j) * pb) ** 2) for j in (0, 1)]
    for depth_um, decreases in ((2.0, True), (5.0, None)):
        (variant,) = parse_faults([{"type": "flank_wear", "gear": 1, "depth_um": depth_um}], paper)
        (wear,), _ = build_faults(variant, paper)
        assert max(wear.depth_m) == pytest.approx(depth_um * 1e-6, rel=1e-12)
        worn, _ = mesh_table(paper, 100.0, positions=n, cache=False, faults=(wear,))
        change = worn.transmission_error_m[:n] - te
        loaded = worn.pairs_loaded[:n]
        clean = (healthy.pairs_loaded == np.where(double, 2, 1)) & (loaded == healthy.pairs_loaded)
        assert clean.sum() >= 40
        single = clean & ~double
        # one loaded pair: its gap opens by the worn depth at its radius on gear 1, the TE by as much
        opening = wear.depth_at(radius[0])
        np.testing.assert_allclose(change[single], opening[single], rtol=1e-6, atol=1e-12 * depth_um)
        # two: the load is shared, so the TE moves by no less than the smaller opening, no more than the larger
        second = np.where(double, wear.depth_at(radius[1]), opening)
        lo, hi = np.minimum(opening, second), np.maximum(opening, second)
        tol = 1e-9 * depth_um * 1e-6
        assert np.all(change[clean] >= lo[clean] - tol) and np.all(change[clean] <= hi[clean] + tol)
        # the peak-to-peak within the envelope the openings give
        got = np.ptp(worn.transmission_error_m[:n][clean])
        least = np.max((te + lo)[clean]) - np.min((te + hi)[clean])
        most = np.max((te + hi)[clean]) - np.min((te + lo)[clean])
        assert least - tol <= got <= most + tol
        if decreases:  # Archard's wear is deepest at the driver's root, in the double-pair zone, as a relief
            assert most < np.ptp(te[clean]) and got < np.ptp(te[clean])
