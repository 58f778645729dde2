"""Run-to-failure trajectories ([degradation]) against the growth laws' integrals, statics and Hertz, and
their datasets."""

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import quad

from cmsim.cli import run
from cmsim.contact.hertz import effective_modulus, point_contact_pressure_pa
from cmsim.engine.cases import expand_cases
from cmsim.engine.cost import estimate_cost
from cmsim.engine.faults import build_faults
from cmsim.engine.runner import generate
from cmsim.engine.scenario import load_scenario, scenario_from_mapping
from cmsim.engine.trajectories import trajectory
from cmsim.engine.verify import verify_dataset
from cmsim.errors import InputError
from cmsim.faults import growth
from cmsim.geometry.pair import pair_geometry
from cmsim.transmission import paper_transmission

NO_SCATTER = {"paris_coefficient_cov": 0.0, "toughness_cov": 0.0, "wear_coefficient_cov": 0.0, "spall_rate_cov": 0.0}
CRACK = {"type": "root_crack", "gear": 1, "tooth": 0, "depth_mm": 0.3}
WEAR = {"type": "flank_wear", "gear": 1, "depth_um": 0.0}


def scenario(degradation: dict, **sections):
    data = {
        "name": "degr",
        "seed": 5,
        "record": {"duration_s": 0.04, "settle_s": 0.01, "channels": ["housing_accel", "tacho"]},
        "sweep": {"repeats": 1},
        "model": {"positions": 16},
        "degradation": {"inspections": 6, "units": 3, **degradation},
        **sections,
    }
    return scenario_from_mapping(data)


def tooth_terms():
    """Root stress per N m on gear 1 (single-pair load at its outer point of single contact) and h."""
    t = paper_transmission()
    geo = pair_geometry(t)
    outer = geo.radius_on_gear1_m(geo.single_contact_end_m)
    section = growth.root_section(geo.tooth1, outer)
    force = growth.single_pair_force_n(1.0, geo.tooth1.base_radius_m)
    per_nm = float(growth.root_bending_stress_pa(geo.tooth1, t.gear1.face_width_m, force, outer))
    return per_nm, section.thickness_m


def paris_cycles(a0, a1, stress_pa, h, law=None):
    """Cycles from a0 to a1 [m]: the quadrature of dN = da / (C (F(a/h) dsigma sqrt(pi a))^m), F the
    handbook polynomial written here."""
    law = law or growth.ParisLaw()

    def rate(a):
        alpha = a / h
        f = 1.122 - 1.40 * alpha + 7.33 * alpha**2 - 13.08 * alpha**3 + 14.0 * alpha**4
        dk = f * stress_pa / 1e6 * math.sqrt(math.pi * a)
        return law.coefficient_m_per_cycle_mpa * dk**law.exponent

    return quad(lambda a: 1.0 / rate(a), a0, a1, epsabs=0.0, epsrel=1e-10, limit=200)[0]


def test_a_crack_grows_by_the_paris_integral_over_a_two_level_duty():
    duty = [
        {"hours": 0.05, "torque_nm": 40.0, "speed_rpm": 1500.0},
        {"hours": 0.02, "torque_nm": 60.0, "speed_rpm": 1500.0},
    ]
    s = scenario({"fault": CRACK, "duty": duty, "scatter": NO_SCATTER})
    traj = trajectory(s.machine, s.degradation, 0)
    per_nm, h = tooth_terms()
    per_hour = 60.0 * 1500.0  # one cycle per revolution of gear 1
    # replay the blocks with the quadrature: each block's cycles take the crack from a to the next a, its
    # depth across the tooth (the crack's length 0.3 mm at 45 deg to the centre line, times sin 45 deg)
    across = math.sin(math.pi / 4)
    a, hours, cycles_at = 0.3e-3 * across, 0.0, []
    blocks = [(d["hours"], d["torque_nm"] * 28 / 28 * per_nm) for d in duty]
    k = 0
    while True:
        block_h, stress = blocks[k % 2]
        crit = growth.paris_critical_depth_m(stress, h)
        left = paris_cycles(a, crit, stress, h)
        if left <= block_h * per_hour:
            failure_h = hours + left / per_hour
            break
        n = block_h * per_hour
        # the depth after the block: solve quad(a, x) = n for x by bisection
        lo, hi = a, crit
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if paris_cycles(a, mid, stress, h) < n else (lo, mid)
        a, hours, k = 0.5 * (lo + hi), hours + block_h, k + 1
        cycles_at.append(hours)
    assert traj.failure_hours == pytest.approx(failure_h, rel=5e-3)
    assert traj.failure_cycles == pytest.approx(failure_h * per_hour, rel=5e-3)
    critical = growth.paris_critical_depth_m(blocks[k % 2][1], h)
    assert traj.inspections[-1].size_m == pytest.approx(critical / across, rel=1e-9)


def test_trajectories_grow_to_failure_with_their_useful_life_falling_to_zero():
    duty = [{"hours": 0.05, "torque_nm": 40.0, "speed_rpm": 1500.0}]
    s = scenario({"fault": CRACK, "duty": duty})
    trajectories = [trajectory(s.machine, s.degradation, u) for u in range(3)]
    for traj in trajectories:
        sizes = [i.size_m for i in traj.inspections]
        lives = [i.life_hours for i in traj.inspections]
        ruls = [traj.rul(i)[0] for i in traj.inspections]
        assert np.all(np.diff(sizes) > 0) and np.all(np.diff(lives) > 0)
        assert np.all(np.diff(ruls) < 0) and ruls[-1] == pytest.approx(0.0, abs=1e-12)
        assert [i.failed for i in traj.inspections] == [False] * 5 + [True]
    lives = [t.failure_hours for t in trajectories]
    assert len(set(lives)) == 3  # each unit its own Paris coefficient and toughness
    again = trajectory(s.machine, s.degradation, 1)
    assert again == trajectories[1]
    # equal depth steps with schedule = "size"
    steps = scenario({"fault": CRACK, "duty": duty, "schedule": "size"})
    sizes = [i.size_m for i in trajectory(steps.machine, steps.degradation, 0).inspections]
    np.testing.assert_allclose(np.diff(sizes), (sizes[-1] - sizes[0]) / 5, rtol=1e-6)


def test_hertz_point_contact_is_johnsons_sphere_on_a_plane():
    # a ball of radius R on a flat: R_x = R_y = R, p0 = (6 F E*^2 / (pi^3 R^2))^(1/3) (Johnson 1985, eq. 4.23)
    force, radius, e = 1000.0, 6.35e-3, 210e9
    estar = effective_modulus(e, 0.3, e, 0.3)
    p0 = (6.0 * force * estar**2 / (math.pi**3 * radius**2)) ** (1.0 / 3.0)
    assert point_contact_pressure_pa(force, radius, radius, e, 0.3, e, 0.3) == pytest.approx(p0, rel=1e-12)


def test_a_race_spall_widens_exponentially_under_the_statics_load():
    fault = {"type": "outer_race", "bearing": "1b1", "width_mm": 0.5, "depth_um": 10.0}
    duty = [{"hours": 5.0, "torque_nm": 100.0, "speed_rpm": 1500.0}]
    s = scenario({"fault": fault, "duty": duty, "scatter": NO_SCATTER, "schedule": "size"})
    traj = trajectory(s.machine, s.degradation, 0)
    # statics: the gear sits midway between its bearings, so 1b1 carries half the mesh force T / r_b
    from cmsim.engine.trajectories import _static_bearing_load_n

    t = paper_transmission()
    mesh_force = 100.0 / pair_geometry(t).tooth1.base_radius_m
    radial = _static_bearing_load_n(s.machine, "1b1", 100.0, 1500.0)
    assert radial == pytest.approx(mesh_force / 2, rel=0.02)
    # ln(w / w0) grows linearly with the ball passes (one stress): k (sigma / sigma_ref)^n N
    w = np.array([i.size_m for i in traj.inspections])
    n = np.array([i.life_cycles for i in traj.inspections])
    slope = np.log(w / w[0])[1:] / n[1:]
    np.testing.assert_allclose(slope, slope[0], rtol=1e-9)
    b = t.bearings["1b1"]
    q_max = 5.0 * radial / b.balls
    rx = 1.0 / (2.0 / b.ball_diameter_m - 2.0 / b.outer_race_diameter_m)
    ry = 1.0 / (2.0 / b.ball_diameter_m - 1.0 / b.outer_groove_radius_m)
    stress = point_contact_pressure_pa(q_max, rx, ry, 210e9, 0.3, 210e9, 0.3)
    law = growth.SpallGrowth()
    assert slope[0] == pytest.approx(law.rate_per_cycle * (stress / law.stress_ref_pa) ** law.exponent, rel=0.02)
    # the spall grows self-similarly: its depth in proportion to its width
    grown = s.degradation.grown_fault(2e-3)
    assert grown["width_mm"] == pytest.approx(2.0) and grown["depth_um"] == pytest.approx(40.0)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"sweep": {"repeats": 1, "torque_nm": [10.0]}}, "sweep.torque_nm"),
        ({"faults": [{"type": "healthy"}]}, "faults"),
        (
            {"degradation": {"fault": {"type": "chipped_tip", "gear": 1, "tooth": 0, "height_mm": 0.3}}},
            "degradation.fault.type",
        ),
        ({"degradation": {"duty": []}}, "degradation.duty"),
        ({"degradation": {"duty": [{"hours": 1.0, "torque_nm": 40.0}]}}, "degradation.duty[0].speed_rpm"),
        ({"degradation": {"inspections": 1}}, "degradation.inspections"),
        ({"degradation": {"schedule": "often"}}, "degradation.schedule"),
        ({"degradation": {"inspect_at": {"torque_nm": 40.0}}}, "degradation.inspect_at.speed_rpm"),
        ({"degradation": {"failure_width_mm": 2.0}}, "degradation.failure_width_mm"),
        ({"degradation": {"scatter": {"paris_cov": 0.1}}}, "degradation.scatter.paris_cov"),
        ({"degradation": {"fault": {**CRACK, "depth_mm": [0.3, 0.4]}}}, "degradation.fault.depth_mm"),
        ({"degradation": {"failure_depth_um": 10.0}}, "degradation.failure_depth_um"),
        ({"degradation": {"fault": WEAR, "failure_depth_um": 200.0}}, "degradation.failure_depth_um"),
        ({"degradation": {"fault": WEAR, "failure_depth_um": -1.0}}, "degradation.failure_depth_um"),
        ({"degradation": {"fault": {**WEAR, "depth_um": 25.0}}}, "degradation.fault.depth_um"),
        ({"degradation": {"fault": WEAR, "failure_width_mm": 2.0}}, "degradation.failure_width_mm"),
        ({"degradation": {"fault": {**WEAR, "depth_um": [1.0, 2.0]}}}, "degradation.fault.depth_um"),
        (
            {"degradation": {"fault": {**WEAR, "wear_history": [{"torque_nm": 40.0, "passes": -1.0}]}}},
            "degradation.fault.wear_history[0].passes",
        ),
        ({"degradation": {"fault": {**WEAR, "wear_torque_nm": 0.0}}}, "degradation.fault.wear_torque_nm"),
        ({"degradation": {"fault": {**WEAR, "gear": 3}}}, "degradation.fault.gear"),
    ],
)
def test_bad_degradation_input_is_one_line_naming_the_key(change, field):
    data = {
        "name": "bad",
        "record": {"duration_s": 0.02},
        "sweep": {"repeats": 1},
        "degradation": {"fault": CRACK, "duty": [{"hours": 1.0, "torque_nm": 40.0, "speed_rpm": 1500.0}]},
    }
    for key, value in change.items():
        data[key] = {**data[key], **value} if key == "degradation" else value
    with pytest.raises(InputError) as err:
        scenario_from_mapping(data)
    assert err.value.field == field and "\n" not in str(err.value)


def test_a_fault_that_cannot_fail_is_refused():
    s = scenario({"fault": CRACK, "duty": [{"hours": 1e-4, "torque_nm": 1.0, "speed_rpm": 1500.0}]})
    with pytest.raises(InputError, match="degradation.duty"):
        trajectory(s.machine, s.degradation, 0)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["crack_growth", "bearing_spall_growth"])
def test_a_shipped_trajectory_dataset_and_its_prognostics(tmp_path, name, capsys):
    s = load_scenario(Path(f"scenarios/{name}.toml"))
    data = json.loads(json.dumps(s.resolved))
    data["record"].update(duration_s=0.06, settle_s=0.01)
    data["model"]["positions"] = 16
    data["degradation"]["inspections"] = 5
    data["sweep"]["repeats"] = 1
    if "population" in data:
        data["population"]["units"] = 3
    data["degradation"]["units"] = 3
    data["split"].pop("values", None)
    small = scenario_from_mapping(data)
    root = tmp_path / name
    result = generate(small, root, workers=2, progress=False)
    assert result.records == 15 == estimate_cost(small).records == len(expand_cases(small))
    assert verify_dataset(root) == []
    f = pd.read_parquet(root / "features.parquet")
    for column in (
        "unit_id",
        "inspection",
        "life_hours",
        "life_cycles",
        "fault_size",
        "rul_hours",
        "rul_cycles",
        "failed",
    ):
        assert column in f.columns
    for _, g in f.groupby("unit_id"):
        g = g.sort_values("inspection")
        assert (np.diff(g["fault_size"]) > 0).all() and (np.diff(g["rul_hours"]) < 0).all()
        assert g["rul_hours"].iloc[-1] == 0.0 and g["failed"].iloc[-1] and not g["failed"].iloc[:-1].any()
    assert run(["prognostics", str(root), "--smooth", "2"]) == 0
    assert "monotonicity" in capsys.readouterr().out


WEAR_DUTY = [
    {"hours": 50.0, "torque_nm": 40.0, "speed_rpm": 1500.0},
    {"hours": 10.0, "torque_nm": 100.0, "speed_rpm": 1500.0},
]


def single_zone_pass_depth(pair, which: int, torque1_nm: float, radius_m, k: float):
    """Archard's depth per pass [m] at radii of the worn gear's flank inside single-pair contact: the load
    T_1 / r_b1, Hertz's line contact of the two involutes (radii of curvature from the line of action) and
    the flanks' rolling speeds omega_i rho_i (Flodin & Andersson 1997)."""
    geo = pair_geometry(pair)
    tooth = geo.tooth1 if which == 1 else geo.tooth2
    rho = np.sqrt(np.asarray(radius_m) ** 2 - tooth.base_radius_m**2)
    ell = rho if which == 1 else geo.line_of_action_length_m - rho  # from T1 along the line of action
    rho1, rho2 = ell, geo.line_of_action_length_m - ell
    ratio = pair.gear1.teeth / pair.gear2.teeth
    g1, g2 = pair.gear1, pair.gear2
    e_star = 1.0 / ((1 - g1.poisson_ratio**2) / g1.youngs_modulus_pa + (1 - g2.poisson_ratio**2) / g2.youngs_modulus_pa)
    force, b = torque1_nm / geo.tooth1.base_radius_m, g1.face_width_m
    a = np.sqrt(4.0 * force * (rho1 * rho2 / (rho1 + rho2)) / (math.pi * b * e_star))
    sliding = np.abs(rho1 - ratio * rho2)  # v_1 - v_2 per unit omega_1
    speed = rho1 if which == 1 else ratio * rho2
    single = (ell > geo.single_contact_start_m + 0.1 * geo.base_pitch_m) & (
        ell < geo.single_contact_end_m - 0.1 * geo.base_pitch_m
    )
    return k * force / (2 * a * b) * 2.0 * a * sliding / speed, single


def replay_passes(duty, hours: float, per_input_rev: float) -> dict:
    """Passes of the worn flank at each torque in the first ``hours`` of the repeated duty."""
    passes, t, i = {}, 0.0, 0
    while t < hours:
        block = duty[i % len(duty)]
        h = min(block["hours"], hours - t)
        passes[block["torque_nm"]] = passes.get(block["torque_nm"], 0.0) + h * 60.0 * block["speed_rpm"] * per_input_rev
        t, i = t + h, i + 1
    return passes


def test_flank_wear_is_the_sum_of_archard_passes_over_the_duty_blocks():
    s = scenario({"fault": WEAR, "duty": WEAR_DUTY, "scatter": NO_SCATTER, "inspections": 8})
    traj = trajectory(s.machine, s.degradation, 0)
    t = paper_transmission()
    k = growth.ArchardWear().coefficient_m2_per_n
    checked = 0
    for inspection in traj.inspections[1:]:
        (wear,), _ = build_faults(s.degradation.grown_fault(inspection.size_m, inspection.wear_history), s.machine)
        radius = np.array(wear.radius_m)
        passes = replay_passes(WEAR_DUTY, inspection.life_hours, 1.0)  # one pass per revolution of gear 1
        expected = 0.0
        for torque, n in passes.items():
            depth, single = single_zone_pass_depth(t, 1, torque * 28 / 28, radius, k)
            expected = expected + n * depth
        assert single.sum() >= 8
        np.testing.assert_allclose(
            wear.depth_at(radius[single]), expected[single], rtol=1e-3, atol=1e-6 * expected.max()
        )
        assert inspection.size_m == pytest.approx(max(wear.depth_m), rel=1e-12)
        assert inspection.life_cycles == pytest.approx(sum(passes.values()), rel=1e-12)
        checked += 1
    assert checked == 7
    sizes = [i.size_m for i in traj.inspections]
    ruls = [traj.rul(i)[0] for i in traj.inspections]
    assert sizes[0] == 0.0 and np.all(np.diff(sizes) > 0) and np.all(np.diff(ruls) < 0)
    assert sizes[-1] == pytest.approx(20e-6, rel=1e-9) and ruls[-1] == pytest.approx(0.0, abs=1e-9)
    assert [i.failed for i in traj.inspections] == [False] * 7 + [True]


def test_flank_wear_trajectories_scatter_by_unit_and_reproduce():
    s = scenario({"fault": {**WEAR, "depth_um": 2.0}, "duty": WEAR_DUTY, "schedule": "size"})
    trajectories = [trajectory(s.machine, s.degradation, u) for u in range(3)]
    assert len({t.failure_hours for t in trajectories}) == 3  # each unit its own Archard coefficient
    assert trajectory(s.machine, s.degradation, 2) == trajectories[2]
    for traj in trajectories:  # equal depth steps from the initial 2 um to the failure depth
        sizes = [i.size_m for i in traj.inspections]
        np.testing.assert_allclose(sizes, np.linspace(2e-6, 20e-6, 6), rtol=1e-9)
    first, again = (
        expand_cases(s),
        expand_cases(scenario({"fault": {**WEAR, "depth_um": 2.0}, "duty": WEAR_DUTY, "schedule": "size"})),
    )
    assert [c.case_id for c in first] == [c.case_id for c in again] and len(first) == 18
    # the initial fault keeps the shape of its own keys (Archard's at 100 N m) and its depth
    start = next(c for c in first if c.params["life"]["inspection"] == 0)
    (initial,), _ = build_faults(start.params["fault"], s.machine)
    (given,), _ = build_faults({**WEAR, "depth_um": 2.0}, s.machine)
    np.testing.assert_allclose(initial.depth_m, given.depth_m, rtol=1e-9, atol=1e-18)
    assert json.loads(json.dumps(first[3].params["fault"])) == first[3].params["fault"]


def test_flank_wear_on_a_train_wears_the_idler_by_its_own_mesh():
    from cmsim.drivetrain import mesh_pair

    base = load_scenario(Path("scenarios/idler.toml")).resolved
    fault = {"type": "flank_wear", "gear": "g_idler", "mesh": "m2", "depth_um": 0.0}
    duty = [{"hours": 20.0, "torque_nm": 30.0, "speed_rpm": 1450.0}]
    data = {
        "name": "idler_wear",
        "seed": 3,
        "transmission": base["transmission"],
        "record": {"duration_s": 0.04, "settle_s": 0.01, "channels": ["housing_accel"]},
        "sweep": {"repeats": 1},
        "model": {"positions": 16},
        "degradation": {"fault": fault, "duty": duty, "scatter": NO_SCATTER, "inspections": 4, "units": 1},
    }
    s = scenario_from_mapping(data)
    traj = trajectory(s.machine, s.degradation, 0)
    inspection = traj.inspections[2]
    # the idler (31 teeth) turns at 25/31 of the input; in m2 it drives the 40-tooth output: T = 30 x 31/40
    per_rev = 25.0 / 31.0
    assert inspection.life_cycles == pytest.approx(inspection.life_hours * 60.0 * 1450.0 * per_rev, rel=1e-12)
    (wear,), _ = build_faults(s.degradation.grown_fault(inspection.size_m, inspection.wear_history), s.machine)
    assert wear.gear == "g_idler" and wear.mesh == "m2"
    radius = np.array(wear.radius_m)
    pair = mesh_pair(s.machine, "m2")
    k = growth.ArchardWear().coefficient_m2_per_n
    depth, single = single_zone_pass_depth(pair, 1, 30.0 * 31.0 / 40.0, radius, k)
    np.testing.assert_allclose(
        wear.depth_at(radius[single]), inspection.life_cycles * depth[single], rtol=1e-3, atol=1e-6 * depth.max()
    )
    assert traj.inspections[-1].size_m == pytest.approx(20e-6, rel=1e-9)
