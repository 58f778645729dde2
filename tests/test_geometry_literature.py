"""Generated tooth and mesh geometry against closed-form textbook and ISO values.

Literature tier: every expected number below comes from a formula of
ISO 21771:2007 or the kinematics of rolling bearings, written out here
independently of the code under test.
"""

import dataclasses
import math

import numpy as np
import pytest

from cmsim.geometry import FILLET, INVOLUTE, TIP_LAND, TIP_ROUNDING, generate_tooth, pair_geometry

M = 3.175e-3
Z = 28
ALPHA = math.radians(20.0)


def inv(a):
    return math.tan(a) - a


def test_radii_and_base_pitch_closed_form(paper, paper_pair):
    t = paper_pair.tooth1
    r = Z * M / 2
    assert t.pitch_radius_m == pytest.approx(r, rel=1e-14)
    assert t.base_radius_m == pytest.approx(r * math.cos(ALPHA), rel=1e-14)
    assert t.tip_radius_m == pytest.approx(r + 1.0 * M, rel=1e-14)
    assert t.root_radius_m == pytest.approx(r - 1.25 * M, rel=1e-14)
    assert paper_pair.base_pitch_m == pytest.approx(math.pi * M * math.cos(ALPHA), rel=1e-14)
    # the generated curve really reaches the root and tip circles
    assert t.radius_m.min() == pytest.approx(r - 1.25 * M, rel=1e-12)
    assert t.radius_m.max() == pytest.approx(r + M, rel=1e-12)


def test_form_radius_iso21771(paper_pair):
    """d_Ff = sqrt((d sin a - 2 (h_fP - x m - rho_fP (1 - sin a)) / sin a)^2 + d_b^2)."""
    t = paper_pair.tooth1
    d, db = Z * M, Z * M * math.cos(ALPHA)
    h = 1.25 * M - 0.25 * M * (1 - math.sin(ALPHA))
    d_ff = math.sqrt((d * math.sin(ALPHA) - 2 * h / math.sin(ALPHA)) ** 2 + db**2)
    assert t.form_radius_m == pytest.approx(d_ff / 2, rel=1e-12)
    # the fillet ends, and the involute starts, exactly there
    last_fillet = np.where(t.segment == FILLET)[0][-1]
    assert t.radius_m[last_fillet] == pytest.approx(d_ff / 2, rel=1e-12)
    assert t.radius_m[t.segment == INVOLUTE].min() > d_ff / 2


def test_pitch_thickness_is_half_pitch(paper):
    t = generate_tooth(paper.gear1)  # no backlash thinning
    assert t.thickness_at(t.pitch_radius_m) == pytest.approx(math.pi * M / 2, rel=1e-9)


@pytest.mark.parametrize("shift", [-0.3, 0.0, 0.4])
def test_thickness_follows_involute_function(paper, shift):
    gear = dataclasses.replace(paper.gear1, profile_shift_coef=shift)
    t = generate_tooth(gear)
    s = M * (math.pi / 2 + 2 * shift * math.tan(ALPHA))  # ISO 21771 eq. (48)
    assert t.thickness_at(t.pitch_radius_m) == pytest.approx(s, rel=1e-9)
    r = t.pitch_radius_m
    for ry in np.linspace(t.form_radius_m, t.involute_end_radius_m, 7):
        ay = math.acos(t.base_radius_m / ry)
        expected = 2 * ry * (s / (2 * r) + inv(ALPHA) - inv(ay))
        assert t.thickness_at(ry) == pytest.approx(expected, rel=1e-7, abs=1e-10)


def test_involute_points_lie_on_the_involute(paper_pair):
    t = paper_pair.tooth1
    mask = t.segment == INVOLUTE
    r = t.radius_m[mask]
    ay = np.arccos(t.base_radius_m / r)
    psi = t.pitch_thickness_m / (2 * t.pitch_radius_m) + inv(ALPHA) - (np.tan(ay) - ay)
    np.testing.assert_allclose(t.half_angle_rad[mask], psi, atol=1e-13)
    # radius of curvature of an involute is its tangent length to the base circle
    np.testing.assert_allclose(t.curvature_radius_m[mask], np.sqrt(r**2 - t.base_radius_m**2), rtol=1e-12)


def _normal_turn(t):
    ang = np.unwrap(np.arctan2(t.normals[:, 1], t.normals[:, 0]))
    return np.diff(ang)


def test_normals_are_unit_and_perpendicular_to_the_curve(paper_pair):
    t = paper_pair.tooth1
    np.testing.assert_allclose(np.linalg.norm(t.normals, axis=1), 1.0, atol=1e-12)
    chord = np.diff(t.points_m, axis=0)
    chord /= np.linalg.norm(chord, axis=1)[:, None]
    mid_normal = t.normals[:-1] + t.normals[1:]
    mid_normal /= np.linalg.norm(mid_normal, axis=1)[:, None]
    assert np.abs((chord * mid_normal).sum(axis=1)).max() < 1e-4
    # outward: the normal points away from the tooth centre line on the right flank
    assert (t.normals[t.segment == INVOLUTE, 0] > 0).all()


def test_curvature_matches_turning_of_the_normal(paper_pair):
    """Differential geometry: d(normal angle)/ds = 1/R on every segment."""
    t = paper_pair.tooth1
    turn = _normal_turn(t)
    ds = np.diff(t.arc_length_m)
    for code in (FILLET, INVOLUTE, TIP_ROUNDING, TIP_LAND):
        idx = np.where((t.segment[:-1] == code) & (t.segment[1:] == code))[0]
        kappa_mid = 0.5 * (1 / t.curvature_radius_m[idx] + 1 / t.curvature_radius_m[idx + 1])
        np.testing.assert_allclose(turn[idx] / ds[idx], kappa_mid, rtol=2e-3)


def test_fillet_joins_involute_without_kink_or_undercut(paper_pair):
    t = paper_pair.tooth1
    seg = t.segment
    j = np.where((seg[:-1] == FILLET) & (seg[1:] == INVOLUTE))[0][0]
    turn = _normal_turn(t)
    ds = np.diff(t.arc_length_m)
    # across the joint the normal turns only as much as the curvature on either side allows
    bound = ds[j] * max(abs(1 / t.curvature_radius_m[j]), abs(1 / t.curvature_radius_m[j + 1])) * 1.01
    assert abs(turn[j]) <= bound
    # the joint is at the form radius, and the fillet climbs monotonically to it (no undercut)
    assert t.radius_m[j] == pytest.approx(t.form_radius_m, rel=1e-9)
    r = t.radius_m[(seg == FILLET) | (seg == INVOLUTE)]
    assert (np.diff(r) > 0).all()
    assert (t.curvature_radius_m[seg == FILLET] < 0).all()  # fillet is concave


def test_tip_rounding_is_tangent_to_involute_and_tip_land(paper_pair):
    t = paper_pair.tooth1
    seg = t.segment
    rho_a = 0.05 * M
    tr = np.where(seg == TIP_ROUNDING)[0]
    pts = t.points_m[tr]
    centre = pts - rho_a * t.normals[tr]
    np.testing.assert_allclose(centre, np.broadcast_to(centre[0], centre.shape), atol=1e-12)
    # tangent to the tip circle: centre at ra - rho_a, the last point radial at ra
    assert np.hypot(*centre[0]) == pytest.approx(t.tip_radius_m - rho_a, rel=1e-12)
    last = tr[-1]
    np.testing.assert_allclose(t.normals[last], t.points_m[last] / t.radius_m[last], atol=1e-12)
    # tangent to the involute: the joint point is on the involute with the involute's normal
    j = tr[0] - 1
    assert seg[j] == INVOLUTE
    ay = math.acos(t.base_radius_m / t.radius_m[j])
    psi = t.half_angle_rad[j]
    np.testing.assert_allclose(t.normals[j], [math.cos(psi - ay), -math.sin(psi - ay)], atol=1e-12)
    first_round = t.points_m[tr[0]]
    assert np.linalg.norm(first_round - t.points_m[j]) < 2e-5


def test_contact_ratio_sharp_tips_iso21771(paper_pair):
    rb, ra, a = Z * M / 2 * math.cos(ALPHA), Z * M / 2 + M, Z * M
    eps = (2 * math.sqrt(ra**2 - rb**2) - a * math.sin(ALPHA)) / (math.pi * M * math.cos(ALPHA))
    assert paper_pair.contact_ratio_sharp_tips == pytest.approx(eps, rel=1e-12)


def test_generated_contact_ratio_shortened_by_tip_rounding(paper):
    ratios = []
    for coef in (0.05, 0.02, 0.005, 1e-4):
        gears = {g: dataclasses.replace(getattr(paper, g), tip_rounding_coef=coef) for g in ("gear1", "gear2")}
        pair = pair_geometry(dataclasses.replace(paper, **gears))
        ratios.append(pair.contact_ratio)
        sharp = pair.contact_ratio_sharp_tips
    assert all(r < sharp for r in ratios)
    assert np.all(np.diff(ratios) > 0)
    assert ratios[-1] == pytest.approx(sharp, abs=2e-4)


def test_single_contact_points(paper_pair):
    p = paper_pair
    # B and D lie one base pitch from E and A, inside the path of contact
    assert p.start_of_contact_m < p.single_contact_start_m < p.pitch_point_m < p.single_contact_end_m
    assert p.single_contact_end_m < p.end_of_contact_m
    assert p.single_contact_end_m - p.single_contact_start_m == pytest.approx(
        (2 - p.contact_ratio) * p.base_pitch_m, rel=1e-12
    )
