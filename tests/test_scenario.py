"""Scenario files: strict validation with one-line errors, stable cases, seeds and splits."""

import subprocess
import sys

import pytest

from cmsim.engine.cases import expand_cases
from cmsim.engine.scenario import load_scenario, scenario_from_mapping
from cmsim.errors import InputError

BASE = {"name": "t", "seed": 3, "sweep": {"torque_nm": [10.0, 50.0], "speed_rpm": [1000.0], "repeats": 2}}


def with_(**changes):
    data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in BASE.items()}
    for path, value in changes.items():
        table, _, key = path.rpartition("__")
        target = data
        if table:
            target = data.setdefault(table, {})
        target[key] = value
    return data


@pytest.mark.parametrize(
    "changes, field, words",
    [
        ({"sweep__torq_nm": [1.0]}, "sweep.torq_nm", ["did you mean 'torque_nm'"]),
        ({"recrd": {}}, "recrd", ["did you mean 'record'"]),
        ({"sweep__torque_nm": [10.0, 20.0, -5.0]}, "sweep.torque_nm[2]", ["-5.0"]),
        ({"sweep__torque_nm": []}, "sweep.torque_nm", ["empty"]),
        ({"sweep__torque_nm": "ten"}, "sweep.torque_nm", ["string"]),
        ({"sweep__friction": [0.9]}, "sweep.friction[0]", ["0.9"]),
        ({"sweep__repeats": 0}, "sweep.repeats", ["0"]),
        ({"record__duration_s": "1"}, "record.duration_s", ["string"]),
        ({"sweep__mode": "sobol"}, "sweep.mode", ["grid", "lhs"]),
        ({"split": {"method": "holdout", "axis": "torque_nm", "values": [30.0]}}, "split.values[0]", ["30.0"]),
        ({"features__envelope_band_hz": [9000.0, 2000.0]}, "features.envelope_band_hz[1]", []),
        ({"seed": -1}, "seed", []),
        ({"record__channels": ["bearing_forcez"]}, "record.channels[0]", ["did you mean 'bearing_forces'"]),
        ({"features__channels": ["dte_m"]}, "features.channels[0]", ["bearing"]),
    ],
)
def test_bad_scenarios_name_the_key(changes, field, words):
    with pytest.raises(InputError) as err:
        scenario_from_mapping(with_(**changes))
    assert err.value.field == field
    message = str(err.value)
    assert "\n" not in message
    for w in words:
        assert w in message


def test_missing_sweep_and_name():
    with pytest.raises(InputError, match="sweep"):
        scenario_from_mapping({"name": "x"})
    with pytest.raises(InputError, match="name"):
        scenario_from_mapping({"sweep": BASE["sweep"]})


def test_cases_are_stable_under_reordering_and_added_points():
    a = expand_cases(scenario_from_mapping(BASE))
    b = expand_cases(scenario_from_mapping(with_(sweep__torque_nm=[50.0, 10.0])))
    c = expand_cases(scenario_from_mapping(with_(sweep__torque_nm=[10.0, 50.0, 90.0])))
    assert [x.record_id for x in a] == [x.record_id for x in b]
    assert {x.record_id for x in a} < {x.record_id for x in c}
    assert len(a) == 4 and len({x.case_id for x in a}) == 2
    seeds = {tuple(x.seed(3, 0)) for x in a}
    assert len(seeds) == 4  # every record its own stream


def test_splits_keep_repeats_together_and_hold_out_a_torque():
    cases = expand_cases(
        scenario_from_mapping(with_(split={"method": "holdout", "axis": "torque_nm", "values": [50.0]}))
    )
    assert {c.split for c in cases if c.params["torque_nm"] == 50.0} == {"test"}
    assert {c.split for c in cases if c.params["torque_nm"] == 10.0} == {"train"}
    many = scenario_from_mapping(
        with_(sweep__torque_nm=[float(t) for t in range(1, 401)], split={"method": "random", "test_fraction": 0.25})
    )
    cases = expand_cases(many)
    by_group = {}
    for c in cases:
        by_group.setdefault(c.group_id, set()).add(c.split)
    assert all(len(s) == 1 for s in by_group.values())
    frac = sum(s == {"test"} for s in by_group.values()) / len(by_group)
    assert 0.15 < frac < 0.35  # binomial(400, 0.25): standard deviation 0.022


def test_random_and_lhs_sampling_cover_the_ranges():
    for mode in ("random", "lhs"):
        s = scenario_from_mapping(
            with_(sweep__mode=mode, sweep__samples=20, sweep__torque_nm={"min": 10.0, "max": 100.0}, sweep__repeats=1)
        )
        torques = sorted(c.params["torque_nm"] for c in expand_cases(s))
        assert len(torques) == 20 and 10.0 <= torques[0] and torques[-1] <= 100.0
        if mode == "lhs":  # one sample in each of the 20 strata
            strata = sorted(int((t - 10.0) / 4.5) for t in torques)
            assert strata == list(range(20))


def test_shipped_scenarios_parse():
    for name in (
        "quickstart",
        "paper_torque_sweep",
        "healthy_load_sweep",
        "fault_library",
        "threshold_study",
        "resonance_sweep",
        "two_stage",
        "idler",
    ):
        s = load_scenario(f"scenarios/{name}.toml")
        assert s.name == name and expand_cases(s)


@pytest.mark.slow
@pytest.mark.parametrize(
    "content, word",
    [
        ("name = 'x'\n[sweep]\ntorque_nm = [1.0]\nspeed_rpm = [1000.0]\nfoo = 1\n", "sweep.foo"),
        ("name = 'x'\n[sweep\n", "line"),
    ],
)
def test_cli_bad_scenario_exit_2_no_output(tmp_path, content, word):
    f = tmp_path / "s.toml"
    f.write_text(content)
    out = subprocess.run(
        [sys.executable, "-m", "cmsim", "generate", str(f), "-o", str(tmp_path / "ds")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 2 and word in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert "Traceback" not in out.stderr and not (tmp_path / "ds").exists()


@pytest.mark.slow
def test_cli_missing_and_directory_scenario(tmp_path):
    for target in (tmp_path / "nope.toml", tmp_path):
        out = subprocess.run(
            [sys.executable, "-m", "cmsim", "generate", str(target), "-o", str(tmp_path / "ds")],
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1
        assert not (tmp_path / "ds").exists()
