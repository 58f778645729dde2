"""Operating profiles: values, exact integrals and rates against quadrature and differences; bad input refused.

Literature tier: the closed-form integrals against scipy's adaptive
quadrature of the values, the rates against central differences. Then the
one-line errors of bad profiles in the API, the CLI (exit code 2, no
traceback) and scenario files.
"""

import math

import numpy as np
import pytest
from cli_helpers import cmsim
from scipy.integrate import quad

from cmsim.dynamics import profiles as P
from cmsim.engine.profiles import parse_profile, profile_from_mapping
from cmsim.engine.scenario import scenario_from_mapping
from cmsim.errors import InputError

PROFILES = [
    P.Constant(42.0),
    P.Ramp(10.0, 100.0, 0.05, 0.25),
    P.Step(50.0, 100.0, 0.1),
    P.Step(50.0, 100.0, 0.1, rise_s=0.02),
    P.Sine(100.0, 20.0, 7.0, phase_deg=30.0),
    P.RunUp(0.0, 1000.0, 0.02, 0.3),
    P.Table((0.0, 0.05, 0.2, 0.3), (10.0, 60.0, 30.0, 30.0)),
]
BREAKS = [0.02, 0.05, 0.1, 0.12, 0.2, 0.25, 0.3]
TIMES = np.array([0.0, 0.01, 0.04, 0.07, 0.11, 0.15, 0.22, 0.28, 0.35, 0.5])


@pytest.mark.parametrize("profile", PROFILES, ids=lambda p: p.kind)
def test_integral_is_the_quadrature_of_the_value(profile):
    exact = P.integral(profile, TIMES)
    numeric = [
        quad(lambda s: P.value(profile, s)[0], 0.0, t, points=[b for b in BREAKS if b < t], limit=200)[0] for t in TIMES
    ]
    np.testing.assert_allclose(exact, numeric, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("profile", PROFILES, ids=lambda p: p.kind)
def test_rate_is_the_derivative_of_the_value(profile):
    t = TIMES + 0.003  # away from the corners
    h = 1e-6
    numeric = (P.value(profile, t + h) - P.value(profile, t - h)) / (2 * h)
    np.testing.assert_allclose(P.rate(profile, t), numeric, rtol=1e-5, atol=1e-4)


def test_analytic_values():
    assert P.value(P.RunUp(0.0, 1000.0, 0.0, 1.0), 0.5)[0] == pytest.approx(500.0)  # smoothstep midpoint
    assert P.integral(P.RunUp(0.0, 1000.0, 0.0, 1.0), 1.0)[0] == pytest.approx(500.0)  # mean of the ends
    assert P.value(P.Step(1.0, 2.0, 0.3), [0.2999, 0.3])[1] == 2.0
    sine = P.Sine(5.0, 2.0, 4.0)
    assert P.integral(sine, 1.0)[0] == pytest.approx(5.0)  # whole periods average to the mean


def test_compact_syntax_round_trip(tmp_path):
    assert parse_profile("step:50,100,0.2") == P.Step(50.0, 100.0, 0.2)
    assert parse_profile("runup:0,1000,0,0.5") == P.RunUp(0.0, 1000.0, 0.0, 0.5)
    csv = tmp_path / "t.csv"
    csv.write_text("time_s,torque_nm\n0,10\n0.1,20\n")
    table = parse_profile(f"table:{csv}")
    assert table.times_s == (0.0, 0.1) and table.values == (10.0, 20.0)
    assert profile_from_mapping({"kind": "sine", "mean": 10, "amplitude": 1, "frequency_hz": 5}) == P.Sine(
        10.0, 1.0, 5.0
    )


def _csv(tmp_path, name, rows):
    path = tmp_path / name
    path.write_text("time_s,value\n" + "\n".join(rows) + "\n")
    return path


@pytest.mark.slow
@pytest.mark.parametrize(
    "rows, message",
    [
        (["0,50", "0.2,80", "0.1,90"], "point 3: time 0.1 s is not sorted"),
        (["0,50", "0.1,80", "0.1,90"], "point 3: time 0.1 s is repeated"),
        (["0,50", "0.1,", "0.2,90"], "line 3: a time or a value is missing"),
        (["0,50", "0.1,inf", "0.2,90"], "line 3: (0.1, inf) is not finite"),
        (["0,50"], "1 data line(s); allowed: at least 2"),
    ],
)
def test_bad_csv_refused_in_one_line_by_the_cli(tmp_path, rows, message):
    path = _csv(tmp_path, "bad.csv", rows)
    done = cmsim("simulate", "--torque-profile", f"table:{path}", "--speed-rpm", "1000", "--duration-s", "0.01")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert "--torque-profile" in done.stderr and str(path) in done.stderr and message in done.stderr


@pytest.mark.slow
@pytest.mark.parametrize(
    "option, text, message",
    [
        ("--torque-profile", "sine:10,20,5", "the sine profile reaches -10; allowed: values > 0"),
        ("--speed-profile", "ramp:100,-5,0,1", "the ramp profile reaches -5; allowed: values >= 0"),
        ("--torque-profile", "stp:1,2,3", "did you mean 'step'"),
        ("--torque-profile", "ramp:1,2", "allowed: ramp:START,END,START_S,END_S"),
    ],
)
def test_bad_profiles_refused_by_the_cli(option, text, message):
    args = ["simulate", option, text, "--duration-s", "0.01"]
    args += ["--speed-rpm", "1000"] if option == "--torque-profile" else ["--torque-nm", "50"]
    done = cmsim(*args)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.strip().count("\n") == 0 and option in done.stderr and message in done.stderr


def test_non_finite_profile_value_refused():
    with pytest.raises(InputError, match="after"):
        P.Step(50.0, math.nan, 0.1)
    with pytest.raises(InputError, match="point 2"):
        P.Table((0.0, 1.0), (1.0, math.inf))


def _scenario(**extra):
    data = {
        "name": "p",
        "record": {"duration_s": 0.02, "settle_s": 0.0},
        "sweep": {"speed_rpm": [1000.0]},
        "profile": {"torque_nm": "step:50,100,0.01"},
    }
    for key, value in extra.items():
        data.setdefault(key, {}).update(value)
    return data


def test_scenario_profile_keys_are_strict():
    s = scenario_from_mapping(_scenario())
    assert s.profiles["torque_nm"] == P.Step(50.0, 100.0, 0.01)
    with pytest.raises(InputError, match=r"profile\.torque_nmm: unknown key \(did you mean 'torque_nm'\?\)"):
        scenario_from_mapping(_scenario(profile={"torque_nmm": 1.0}))
    with pytest.raises(InputError, match=r"model\.mesh_model: 'orignal' is not allowed \(did you mean 'original'\?\)"):
        scenario_from_mapping(_scenario(model={"mesh_model": "orignal"}))
    with pytest.raises(InputError, match=r"profile\.torque_nm: and sweep\.torque_nm are both given"):
        scenario_from_mapping(_scenario(sweep={"torque_nm": [10.0]}))
    with pytest.raises(InputError, match=r"profile\.torque_nm\.time_s: is missing"):
        scenario_from_mapping(_scenario(profile={"torque_nm": {"kind": "step", "before": 1.0, "after": 2.0}}))
    with pytest.raises(InputError, match=r"profile\.speed_rpm: the runup profile reaches -1"):
        data = _scenario(profile={"speed_rpm": "runup:-1,10,0,1"})
        del data["sweep"]["speed_rpm"]
        scenario_from_mapping(data)


def test_compliance_table_cache_key_holds_its_inputs(paper):
    from cmsim.faults.gear import RootCrack
    from cmsim.io.mesh_tables import compliance_table_inputs, mesh_table_inputs
    from cmsim.io.table_cache import table_key

    base = compliance_table_inputs(paper, 128, "analytic", "plane_strain", None)
    keys = {
        table_key(base),
        table_key(compliance_table_inputs(paper, 64, "analytic", "plane_strain", None)),
        table_key(compliance_table_inputs(paper, 128, "analytic", "plane_stress", None)),
        table_key(compliance_table_inputs(paper, 128, "analytic", "plane_strain", 1e-5)),
        table_key(compliance_table_inputs(paper, 128, "analytic", "plane_strain", None, (RootCrack(1, 0, 1e-3),))),
        table_key(mesh_table_inputs(paper, 1.0, 128, "analytic", "plane_strain", None)),
    }
    assert len(keys) == 6
    assert "compliance_version" in base and "transmission" in base


@pytest.mark.slow
def test_cli_runs_the_original_model_with_profiles(tmp_path):
    import json

    from cmsim.io.records import read_records

    csv = _csv(tmp_path, "torque.csv", ["0,40", "0.01,80", "0.03,80"])
    out = tmp_path / "r.parquet"
    done = cmsim(
        "simulate",
        "--mesh-model",
        "original",
        "--torque-profile",
        f"table:{csv}",
        "--speed-profile",
        "ramp:500,1000,0,0.02",
        "--duration-s",
        "0.03",
        "--settle-s",
        "0",
        "-o",
        str(out),
        "--json",
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["mesh_model"] == "original"
    record = read_records(out)[0]
    np.testing.assert_allclose(record["torque_nm"][[0, 750, -1]], [40.0, 80.0, 80.0], rtol=1e-6)
    np.testing.assert_allclose(record["speed_rpm"][[0, -1]], [500.0, 1000.0], rtol=1e-6)


def test_reference_frequencies_under_a_speed_profile_use_the_recorded_mean_speed():
    from pathlib import Path

    from cmsim.dynamics.profiles import value
    from cmsim.engine.case_run import recorded_speed_rpm, tsa_enabled
    from cmsim.engine.cases import expand_cases
    from cmsim.engine.scenario import load_scenario

    scenario = load_scenario(Path("scenarios") / "run_up.toml")
    profile = scenario.profiles["speed_rpm"]
    t = np.linspace(scenario.settle_s, scenario.settle_s + scenario.duration_s, 200001)
    mean_rpm = np.trapezoid(value(profile, t), t) / scenario.duration_s  # quadrature, not the profile's integral
    case = expand_cases(scenario)[0]
    assert recorded_speed_rpm(scenario, case.params) == pytest.approx(mean_rpm, rel=1e-6)
    assert recorded_speed_rpm(scenario, case.params) < case.params["speed_rpm"]  # the label: the largest value
    assert not tsa_enabled(scenario)  # no synchronous average while the speed changes
