"""LTCA behaviour: torque balance, light-load contact ratio, tip contact, symmetry, convergence, cache, CLI."""

import json
import math

import numpy as np
import pytest
from cli_helpers import cmsim

from cmsim.contact import REVERSE, WORKING, ContactModel, candidate_contacts
from cmsim.geometry import gear2_rotation_rad, gear_outline, pair_geometry
from cmsim.io.mesh_tables import mesh_table
from cmsim.stiffness import build_mesh_table, interpolate_curves, single_pair_stiffness


@pytest.fixture(scope="module")
def model(paper):
    return ContactModel(paper)


@pytest.fixture(scope="module")
def table100(paper):
    return mesh_table(paper, 100.0)[0]


def test_torque_balance_at_every_position(paper):
    for torque in (10.0, 100.0):
        table = build_mesh_table(paper, torque)
        assert table.torque_error.max() < 1e-9
        # the tabulated forces, lever arms and slots balance the torque independently
        _, force = table.pair_values("force_n")
        _, lever = table.pair_values("lever1_m")
        _, rforce = table.pair_values("force_n", flank=REVERSE)
        _, rlever = table.pair_values("lever1_m", flank=REVERSE)
        total = (force * lever).sum(axis=1) + (rforce * rlever).sum(axis=1)
        np.testing.assert_allclose(total, torque, rtol=1e-9)


def test_unloaded_working_gaps_are_zero_and_reverse_gaps_are_the_backlash(paper, paper_pair):
    theta = paper_pair.gear1_rotation_for_contact_rad(paper_pair.pitch_point_m)
    geo = candidate_contacts(paper_pair, [theta])
    working = (geo.flank == WORKING) & (geo.segment1[0] == 0) & (geo.segment2[0] == 0)
    assert np.abs(geo.gap_m[0, working]).max() < 1e-12
    # the normal backlash of involute flanks is j_t cos(alpha_w)
    reverse = (geo.flank == REVERSE) & (geo.segment1[0] == 0) & (geo.segment2[0] == 0)
    expected = paper.backlash_m * math.cos(paper_pair.working_pressure_angle_rad)
    np.testing.assert_allclose(geo.gap_m[0, reverse], expected, rtol=1e-9)


def _polyline_gap(p_world, q_world):
    """Brute force: smallest distance between two dense point clouds [m]."""
    from scipy.spatial import cKDTree

    return cKDTree(q_world).query(p_world)[0].min()


def test_closed_form_gaps_match_brute_force_on_the_generated_points(paper):
    """Tip contacts off the line of action: closed form vs nearest points of 0.8 um-spaced profiles."""
    pair = pair_geometry(paper, spacing_m=paper.gear1.module_m / 4000)
    pitch = 2 * math.pi / 28
    start = pair.gear1_rotation_for_contact_rad(pair.start_of_contact_m)
    thetas = start + np.array([-0.3, -0.1, 0.2, 0.6]) * pitch
    geo = candidate_contacts(pair, thetas)
    t1, t2 = pair.tooth1, pair.tooth2
    left1 = t1.points_m * np.array([-1.0, 1.0])
    left2 = t2.points_m * np.array([-1.0, 1.0])

    def place(points, angle, centre):
        c, s = math.cos(angle), math.sin(angle)
        return points @ np.array([[c, s], [-s, c]]) + centre

    checked = 0
    for k, th in enumerate(thetas):
        th2 = gear2_rotation_rad(pair, th)
        for j in np.where(geo.flank == WORKING)[0]:
            g = geo.gap_m[k, j]
            if not (1e-7 < g < 2e-4):
                continue
            p = place(left1, th + 2 * math.pi * geo.tooth1[j] / 28, (0.0, 0.0))
            q = place(left2, th2 + 2 * math.pi * geo.tooth2[j] / 28, (0.0, pair.center_distance_m))
            assert _polyline_gap(p, q) == pytest.approx(g, abs=5e-9)
            checked += 1
    assert checked >= 2


def test_light_load_contact_ratio_is_geometric_and_grows_with_torque(paper, paper_pair):
    light = build_mesh_table(paper, 0.05, positions=256)
    assert light.contact_ratio_loaded == pytest.approx(paper_pair.contact_ratio, abs=2.0 / 256)
    ratios = [build_mesh_table(paper, t).contact_ratio_loaded for t in (1.0, 10.0, 100.0)]
    assert np.all(np.diff(ratios) > 0)


def test_contact_extends_onto_the_rounded_tips_off_the_line_of_action(table100, paper_pair):
    force = table100.curve("force_n")
    loaded = force > 0
    alpha = paper_pair.working_pressure_angle_rad
    # distance of the contact point from the theoretical line of action
    t1 = paper_pair.tooth1.base_radius_m * np.array([math.sin(alpha), math.cos(alpha)])
    d = np.array([-math.cos(alpha), math.sin(alpha)])
    rel = np.stack([table100.curve("point1_x_m"), table100.curve("point1_y_m")]) - t1[:, None]
    off = np.abs(rel[0] * d[1] - rel[1] * d[0])
    assert off[loaded].max() > 1e-6
    # and the normal tilts away from the line of action there
    tilt = np.abs(table100.curve("normal_x") * d[1] - table100.curve("normal_y") * d[0])
    assert tilt[loaded].max() > 1e-3


def test_single_pair_stiffness_symmetric_about_pitch_point(model, paper_pair):
    pair = paper_pair
    c = pair.gear1_rotation_for_contact_rad(pair.pitch_point_m)
    half_zone = (pair.single_contact_end_m - pair.pitch_point_m) / pair.tooth1.base_radius_m
    offsets = np.array([0.1, 0.3, 0.5]) * half_zone
    res = model.solve(np.concatenate([c - offsets, c + offsets]), 50.0)
    k = res.stiffness_n_per_m.max(axis=1)
    assert ((res.force_n > 0).sum(axis=1) == 1).all()
    np.testing.assert_allclose(k[:3], k[3:], rtol=1e-9)
    assert np.ptp(k[:3]) > 1e-3 * k[0]  # it does vary along the path


@pytest.mark.slow
def test_convergence_in_positions_and_profile_points(paper):
    """Refinement studies.

    Positions: each position is solved exactly, so refining only samples the
    period more densely; the period means settle to within 3e-4.
    Profile points: the single-pair stiffness converges with an observed
    order near 1 in the point spacing; at the default spacing (m/400) the
    Richardson-extrapolated error is below 0.1 %.
    """
    means = {n: build_mesh_table(paper, 100.0, positions=n).mesh_stiffness_mean_n_per_m for n in (32, 64, 128, 512)}
    for n in (32, 64, 128):
        assert means[n] == pytest.approx(means[512], rel=3e-4)
    m = paper.gear1.module_m
    k = [single_pair_stiffness(ContactModel(paper, spacing_m=m / n), 100.0) for n in (100, 200, 400, 800)]
    d = np.abs(np.diff(k))
    order = np.log2(d[:-1] / d[1:])
    assert (order > 0.8).all() and (order < 1.5).all()
    p = order[-1]
    extrapolated = k[-1] + (k[-1] - k[-2]) / (2**p - 1)
    assert abs(k[2] - extrapolated) / extrapolated < 1e-3


def test_interpolation_rule_hits_the_nodes_and_is_c1(table100):
    u = table100.curve_rotation_rad
    np.testing.assert_array_equal(interpolate_curves(table100, u[5:50])[:, :], table100.curves[0, 0][:, 5:50])
    step = table100.step_rad
    x = u[100] + step * np.array([-1e-7, 1e-7])
    k = interpolate_curves(table100, x)[1]  # gap
    left = (interpolate_curves(table100, x[0])[1] - interpolate_curves(table100, x[0] - 1e-7 * step)[1]) / (1e-7 * step)
    right = (interpolate_curves(table100, x[1] + 1e-7 * step)[1] - interpolate_curves(table100, x[1])[1]) / (
        1e-7 * step
    )
    assert left == pytest.approx(right, rel=1e-3, abs=1e-9)
    assert abs(k[1] - k[0]) < 1e-12
    out = interpolate_curves(table100, [u[0] - 1.0, u[-1] + 1.0])
    assert (out[0] == 0).all()


def test_cache_hit_and_corrupt_or_stale_entries_are_recomputed(paper, tmp_path):
    first, hit = mesh_table(paper, 42.0, folder=tmp_path)
    assert not hit
    again, hit = mesh_table(paper, 42.0, folder=tmp_path)
    assert hit and np.array_equal(first.curves, again.curves)
    [entry] = list((tmp_path / "mesh_tables").glob("*.npz"))
    entry.write_bytes(b"not a zip file")
    third, hit = mesh_table(paper, 42.0, folder=tmp_path)
    assert not hit and np.array_equal(first.curves, third.curves)
    # stale: another table's file under this key's name
    other, _ = mesh_table(paper, 43.0, folder=tmp_path)
    files = sorted((tmp_path / "mesh_tables").glob("*.npz"), key=lambda p: p.stat().st_mtime)
    files[-1].replace(entry)
    fourth, hit = mesh_table(paper, 42.0, folder=tmp_path)
    assert not hit and fourth.torque_nm == 42.0


@pytest.mark.slow
def test_cli_mesh_json(tmp_path):
    out = cmsim("mesh", "--torque-nm", "100", "--json", "--plot", str(tmp_path / "m.png"))
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    for key in (
        "torque_nm",
        "ste_mean_m",
        "ste_pp_m",
        "mesh_stiffness_mean_n_per_m",
        "single_pair_stiffness_n_per_m",
        "contact_ratio_loaded",
        "max_pairs_loaded",
        "torque_balance_error",
    ):
        assert key in data
    assert data["torque_balance_error"] < 1e-9 and data["max_pairs_loaded"] == 2
    assert (tmp_path / "m.png").read_bytes()[:4] == b"\x89PNG"
    out = cmsim("mesh", "--torque-nm", "10", "--torque-nm", "100", "--json")
    assert [t["torque_nm"] for t in json.loads(out.stdout)["tables"]] == [10.0, 100.0]


@pytest.mark.slow
@pytest.mark.parametrize(
    "args, word",
    [
        (["--torque-nm", "0"], "--torque-nm"),
        (["--torque-nm", "-5"], "--torque-nm"),
        (["--torque-nm", "nan"], "--torque-nm"),
        (["--torque-nm", "10", "--positions", "4"], "--positions"),
    ],
)
def test_cli_mesh_bad_input(args, word):
    out = cmsim("mesh", *args)
    assert out.returncode == 2 and word in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


@pytest.mark.slow
def test_cli_mesh_gears_that_cannot_mesh(tmp_path):
    cfg = tmp_path / "far.toml"
    cfg.write_text("center_distance_m = 0.0955\n")
    out = cmsim("mesh", "--torque-nm", "10", "--transmission", str(cfg))
    assert out.returncode == 2 and "center_distance_m" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


@pytest.mark.slow
def test_outline_and_mesh_placement_do_not_overlap(paper_pair):
    """The kinematic placement touches without interpenetration (polygon test on the outlines)."""
    from matplotlib.path import Path

    th = paper_pair.gear1_rotation_for_contact_rad(paper_pair.single_contact_start_m)
    g1 = gear_outline(paper_pair.tooth1, th)
    g2 = gear_outline(paper_pair.tooth2, gear2_rotation_rad(paper_pair, th), (0.0, paper_pair.center_distance_m))
    inside = Path(g1).contains_points(g2, radius=-1e-9)
    assert inside.sum() == 0


def test_load_sharing_ratio_sums_to_one_and_single_contact_takes_all(table100):
    offsets, ratio = table100.load_sharing_ratio()
    np.testing.assert_allclose(ratio.sum(axis=1), 1.0, rtol=1e-12)
    single = table100.pairs_loaded == 1
    assert single.any()
    np.testing.assert_allclose(ratio[single].max(axis=1), 1.0, rtol=1e-12)


@pytest.mark.parametrize("method", ["analytic", pytest.param("fe", marks=pytest.mark.slow)])
def test_tangent_pair_stiffness_is_the_derivative_of_the_load_sharing(paper, method):
    """The table's tangent k_j against the LTCA itself: at a fixed position a torque step dT turns
    gear 1 by d phi and changes each loaded pair's force by dF_j = k_j r_j d phi (central
    differences of the non-linear load sharing, whose active set does not change)."""
    model = ContactModel(paper, method=method) if method == "analytic" else _fe_model(paper)
    pair = model.pair
    start = pair.gear1_rotation_for_contact_rad(pair.start_of_contact_m)
    theta = start + np.array([0.1, 0.3, 0.8]) * 2 * math.pi / 28  # double, double, single contact
    torque, step = 80.0, 0.01
    res = model.solve(theta, torque)
    up, down = model.solve(theta, torque + step), model.solve(theta, torque - step)
    d_phi = (up.rotation_rad - down.rotation_rad)[:, None]
    d_force = up.force_n - down.force_n
    loaded = res.force_n > 0
    assert loaded.sum(axis=1).tolist() == [2, 2, 1]
    predicted = res.tangent_stiffness_n_per_m * res.geometry.lever1_m * d_phi
    np.testing.assert_allclose(predicted[loaded], d_force[loaded], rtol=1e-5)
    # the Hertzian tangent is stiffer than the secant: d delta_H / dF = delta_H / F - beta
    assert np.all(res.tangent_stiffness_n_per_m[loaded] > res.stiffness_n_per_m[loaded])


def _fe_model(paper):
    from cmsim.io.fe_cache import pair_influences

    return ContactModel(paper, method="fe", influence=pair_influences(paper, "plane_strain", None))


def test_table_forces_are_the_static_forces_under_the_tangent_law(table100):
    """k (approach - g_e) returns the LTCA's static force on every loaded pair; g_e = g where unloaded."""
    offsets, k = table100.pair_values("stiffness_n_per_m")
    _, force = table100.pair_values("force_n")
    _, gap = table100.pair_values("gap_m")
    _, elastic = table100.pair_values("elastic_gap_m")
    lever = table100.pair_values("lever1_m")[1]
    approach = lever * table100.rotation_rad[:, None]
    loaded = force > 0
    np.testing.assert_allclose((k * (approach - elastic))[loaded], force[loaded], rtol=1e-9)
    # the analytic teeth do not couple: an unloaded working pair comes into contact at its gap
    near = ~loaded & (gap < 1e-3)
    np.testing.assert_allclose(elastic[near], gap[near], rtol=0, atol=1e-15)
    # g_e - g = F (1/k_secant - 1/k_tangent) > 0: the Hertzian tangent is stiffer than the secant
    assert np.all(elastic[loaded] > gap[loaded])


@pytest.mark.parametrize("method", ["analytic", pytest.param("fe", marks=pytest.mark.slow)])
def test_elastic_gap_of_an_unloaded_pair_is_where_the_load_sharing_brings_it_into_contact(paper, method):
    """An entering pair unloaded at T carries load from T* on: the LTCA's approach at T* against
    the linearised law's g_e at T < T*. With the FE compliance its loaded neighbour pushes its
    tooth away (onset beyond the unloaded gap) and the prediction's error falls as (T* - T)^2;
    the analytic teeth do not couple, so there g_e is the unloaded gap."""
    model = ContactModel(paper) if method == "analytic" else _fe_model(paper)
    pair = model.pair
    theta = [pair.gear1_rotation_for_contact_rad(pair.start_of_contact_m) + 0.9 * 2 * math.pi / 28]
    res = model.solve(theta, 50.0)
    gap = res.geometry.gap_m[0]
    j = int(np.where(np.isfinite(gap) & (gap < 1e-3))[0][0])  # the next pair, 20 um short of contact
    assert res.force_n[0, j] == 0.0 and 10e-6 < gap[j] < 40e-6
    low, high = 50.0, 1000.0
    for _ in range(60):  # T*, by bisection on the LTCA
        mid = 0.5 * (low + high)
        low, high = (low, mid) if model.solve(theta, mid).force_n[0, j] > 0 else (mid, high)
    onset = model.solve(theta, low).approach_m[0, j]
    errors = [abs(model.solve(theta, f * low).elastic_gap_m[0, j] / onset - 1.0) for f in (0.8, 0.9)]
    if method == "analytic":
        assert onset == pytest.approx(gap[j], rel=1e-9)
        assert max(errors) < 1e-12
    else:
        assert onset > gap[j] + 2e-6
        assert errors[1] < 1e-3
        assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.25)  # second order in T* - T
