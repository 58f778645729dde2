"""A scenario that loads runs and gives a dataset verify accepts; everything else is refused at load.

Each test names the defect it covers; the numbers asserted come from the
formulas behind them (Nyquist, revolutions, record sizes), not from the code's
earlier output.
"""

from __future__ import annotations

import json
import math
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from cmsim.cli import run
from cmsim.engine.scenario import load_scenario, scenario_from_mapping
from cmsim.engine.verify import verify_dataset
from cmsim.errors import InputError

TINY = {
    "name": "tiny",
    "seed": 5,
    "record": {"duration_s": 0.02, "settle_s": 0.005},
    "sweep": {"torque_nm": [50.0], "speed_rpm": [1000.0]},
}
GMF_ORDER = 28  # teeth of the paper's gears: GMF = 28 x shaft frequency


def tiny(**tables) -> dict:
    data = json.loads(json.dumps(TINY))
    for table, values in tables.items():
        if isinstance(values, dict) and isinstance(data.get(table), dict):
            data[table].update(values)
        else:
            data[table] = values
    return data


def _toml(value) -> str:
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + "}"
    return json.dumps(value)


def write(tmp_path: Path, data: dict, name: str = "s.toml") -> Path:
    lines = [f"{k} = {_toml(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for table, values in data.items():
        if isinstance(values, dict):
            lines.append(f"[{table}]")
            lines.extend(f"{k} = {_toml(v)}" for k, v in values.items())
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


def generate(path: Path, out: Path, capsys, *extra: str) -> tuple[int, str, str]:
    capsys.readouterr()
    code = run(["generate", str(path), "-o", str(out), "--workers", "1", *extra])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def refused(tmp_path, capsys, data, *extra) -> str:
    """The one stderr line of a refused generate; asserts exit 2 and no directory."""
    out = tmp_path / "new" / "ds"
    code, _, err = generate(write(tmp_path, data), out, capsys, *extra)
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("cmsim: error:"), err
    assert not (tmp_path / "new").exists()
    return err


# ---- item 6: values that crashed, hung or wrote NaN ----------------------------------------------------------------


def test_a_nanosecond_record_is_refused_at_load_with_the_shortest_allowed(tmp_path, capsys):
    err = refused(tmp_path, capsys, tiny(record={"duration_s": 1e-9}))
    assert "record.duration_s" in err and "1e-09" in err
    # 16 samples (the 9 bins of a flat-top line) at 75 kHz, or one bin of 6 kHz in the 2-8 kHz band
    assert f"{max(16 / 75000.0, 1 / 6000.0):.6g}" in err


def test_an_hour_long_record_is_refused_at_once_with_the_estimate(tmp_path, capsys, monkeypatch):
    from cmsim.engine import cost as cost_module

    monkeypatch.setattr(cost_module, "available_memory_bytes", lambda: 16 * 2**30)
    started = time.perf_counter()
    err = refused(tmp_path, capsys, tiny(record={"duration_s": 3600.0}))
    assert time.perf_counter() - started < 30.0  # the run it replaces took minutes before a MemoryError
    assert "record.duration_s" in err and f"{3600 * 75000:.3g} samples" in err and "16 GiB available" in err


def test_a_lhs_of_1e11_records_is_refused_without_expanding_it(tmp_path, capsys, monkeypatch):
    from cmsim.engine import cost as cost_module
    from cmsim.engine import runner

    def no_expansion(scenario):
        raise AssertionError("the cases were expanded")

    monkeypatch.setattr(runner, "expand_cases", no_expansion)
    sweep = {"mode": "lhs", "samples": 10**6, "repeats": 10**5, "torque_nm": {"min": 10.0, "max": 90.0}}
    data = tiny(sweep=sweep)
    data["sweep"]["speed_rpm"] = [1000.0]
    started = time.perf_counter()
    scenario = scenario_from_mapping(data)
    with pytest.raises(InputError) as err:
        cost_module.check_cost(scenario, tmp_path / "ds")
    assert time.perf_counter() - started < 5.0
    records, samples, channels = 10**11, 1500, 24  # 16 bearing forces + 4 accelerations + dte, te_angular + 2 tachos
    assert f"{records:.3g} records" in str(err.value) and f"{samples} samples x {channels} channels" in str(err.value)
    assert f"--max-records >= {records}" in str(err.value)
    text = refused(tmp_path, capsys, data)
    assert "--max-records" in text and "--max-bytes" in text


@pytest.mark.slow
def test_max_records_and_max_bytes_raise_the_documented_defaults(tmp_path, capsys):
    data = tiny(sweep={"repeats": 3})
    assert "3 records" in refused(tmp_path, capsys, data, "--max-records", "2")
    assert "--max-bytes" in refused(tmp_path, capsys, data, "--max-bytes", str(3 * 1500 * 23 * 4))  # < 3 records
    assert "--max-bytes" in refused(tmp_path, capsys, data, "--max-bytes", "lots")
    code, _, err = generate(write(tmp_path, data), tmp_path / "ok", capsys, "--max-bytes", "1M")
    assert code == 0, err
    from cmsim.engine import cost as cost_module

    assert cost_module.DEFAULT_MAX_RECORDS == 10**6 and cost_module.DEFAULT_MAX_BYTES == 100 * 2**30


def test_a_dataset_larger_than_the_free_disk_is_refused_naming_the_output(tmp_path, capsys, monkeypatch):
    import shutil
    from collections import namedtuple

    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda path: usage(10**6, 10**6 - 1000, 1000))
    err = refused(tmp_path, capsys, tiny())
    assert "-o:" in err and "free" in err


@pytest.mark.slow
def test_the_disk_estimate_bounds_the_bytes_written(tmp_path, capsys):
    from cmsim.engine import cost as cost_module

    data = tiny(sweep={"repeats": 4}, record={"duration_s": 0.1})
    out = tmp_path / "ds"
    assert generate(write(tmp_path, data), out, capsys)[0] == 0
    written = sum(p.stat().st_size for p in (out / "records").iterdir())
    estimate = cost_module.estimate_cost(scenario_from_mapping(data)).bytes_on_disk
    assert written <= estimate <= 2 * written


def test_the_memory_estimate_bounds_the_measured_peak_of_a_record():
    from cmsim.engine import cost as cost_module
    from cmsim.engine.case_run import run_case
    from cmsim.engine.cases import expand_cases

    warm = scenario_from_mapping(tiny())
    run_case(warm, expand_cases(warm)[0])
    scenario = scenario_from_mapping(tiny(record={"duration_s": 0.5}))
    tracemalloc.start()
    run_case(scenario, expand_cases(scenario)[0])
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    est = cost_module.estimate_cost(scenario)
    record_part = est.memory_per_worker_bytes - cost_module.PROCESS_BYTES - 2 * cost_module.SHARD_TARGET_BYTES
    assert peak <= record_part <= 2.5 * peak


def test_speed_above_the_nyquist_reach_of_the_features_is_refused_with_the_allowed_speed(tmp_path, capsys):
    # 5 GMF harmonics and 2 sidebands reach (5 x 28 + 2) x shaft frequency; Nyquist 37.5 kHz at 75 kHz
    fastest = 37500.0 / (5 * GMF_ORDER + 2) * 60.0
    err = refused(tmp_path, capsys, tiny(sweep={"speed_rpm": [100000.0]}))
    assert "sweep.speed_rpm[0]" in err and f"speed_rpm < {fastest:.6g}" in err
    err = refused(tmp_path, capsys, tiny(sweep={"speed_rpm": [20000.0]}))
    fit = math.floor((37500.0 / (20000.0 / 60.0) - 2) / GMF_ORDER)  # 3 harmonics fit at 20000 rpm
    assert "features.gmf_harmonics" in err and f"<= {fit} at this speed" in err
    assert scenario_from_mapping(tiny(sweep={"speed_rpm": [20000.0]}, features={"gmf_harmonics": fit}))


def test_a_speed_profile_beyond_the_axis_range_is_refused_at_load(tmp_path, capsys):
    data = tiny(profile={"speed_rpm": "constant:1e9"})
    del data["sweep"]["speed_rpm"]
    err = refused(tmp_path, capsys, data)
    assert "profile.speed_rpm" in err and "100000" in err


@pytest.mark.parametrize("torque_nm", [1e6, 1e5, 12000.0])
def test_a_torque_the_model_cannot_carry_is_refused_at_load_with_the_limit(tmp_path, capsys, torque_nm):
    err = refused(tmp_path, capsys, tiny(sweep={"torque_nm": [torque_nm]}))
    assert "sweep.torque_nm[0]" in err and repr(torque_nm) in err and "N m" in err


def test_simulate_refuses_a_torque_beyond_the_contact_law_before_integrating(capsys):
    from cmsim.dynamics.limits import contact_torque_limit_nm
    from cmsim.transmission import paper_transmission

    limit = contact_torque_limit_nm(paper_transmission())  # 28:28, so the load torque is gear 1's
    code = run(["simulate", "--torque-nm", repr(1.01 * limit), "--speed-rpm", "1000", "--duration-s", "0.01"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--torque-nm" in err and f"{limit:.6g}" in err


def test_a_non_string_fault_type_and_a_very_long_unknown_key_are_one_short_line(tmp_path, capsys):
    for bad in ([], {"a": 1.0}, 3):
        with pytest.raises(InputError, match=r"faults\[0\]\.type: .* expected a fault type"):
            scenario_from_mapping(tiny(faults=[{"type": bad}]))
    err = refused(tmp_path, capsys, tiny(record={"duration_s": 0.02, "x" * 5000: 1.0}))
    assert "unknown key" in err and len(err) < 400


def test_a_torque_within_the_limits_runs():
    assert scenario_from_mapping(tiny(sweep={"torque_nm": [9000.0]}))


def test_the_contact_law_limit_is_where_the_weber_banaschek_approach_stops_growing(paper):
    """F* = exp(alpha / beta - 1) maximises delta(F) = F (alpha - beta ln F): d delta / dF = 0 there."""
    from cmsim.contact.hertz import LocalContactLaw
    from cmsim.dynamics.limits import contact_torque_limit_nm

    law = LocalContactLaw(6.35e-3, 7.6e-3, 7.6e-3, 2.5e-3, 2.5e-3, 210e9, 0.3, 210e9, 0.3)
    f_star = math.exp(law.alpha / law.beta - 1.0)
    delta = [f * (law.alpha - law.beta * math.log(f)) for f in (0.9 * f_star, f_star, 1.1 * f_star)]
    assert delta[1] > delta[0] and delta[1] > delta[2]
    limit = contact_torque_limit_nm(paper)
    rb = 0.04445 * math.cos(math.radians(20.0))  # base radius of the paper's gear [m]
    assert 0.0 < limit < f_star * rb  # the tip contacts (small depth, small radius) reach their F* first


def test_the_step_keeps_16_steps_per_mesh_period_and_the_mesh_harmonic_converges(paper):
    from cmsim.dynamics.options import RunOptions
    from cmsim.dynamics.simulate import simulate
    from cmsim.features.spectrum import harmonic_amplitudes

    gmf = GMF_ORDER * 20000.0 / 60.0
    options = RunOptions(torque_nm=50.0, speed_rpm=20000.0, duration_s=0.03, settle_s=0.02)
    substeps = options.substeps_per_sample(16000.0, gmf)
    assert substeps * 75000.0 / gmf >= 16
    chosen = simulate(paper, options)
    fine = simulate(paper, RunOptions(torque_nm=50.0, speed_rpm=20000.0, duration_s=0.03, settle_s=0.02, substeps=8))
    amps = [
        harmonic_amplitudes(r.channels["bearing_1b1_force_loa_n"].astype(float), 75000.0, gmf, [1], period_hz=gmf)[0]
        for r in (chosen, fine)
    ]
    assert amps[0] == pytest.approx(amps[1], rel=0.01)


def test_5000_deep_nesting_is_one_line(tmp_path, capsys):
    path = tmp_path / "deep.toml"
    path.write_text("name = 'x'\nv = " + "[" * 5000 + "]" * 5000 + "\n")
    code, _, err = generate(path, tmp_path / "ds", capsys)
    assert code == 2 and err.count("\n") == 1 and "nested" in err and "deep.toml" in err
    assert not (tmp_path / "ds").exists()


@pytest.mark.parametrize("index", [6, 99])
def test_a_pair_channel_beyond_the_pair_slots_is_refused_at_load(index):
    with pytest.raises(InputError) as err:
        scenario_from_mapping(tiny(record={"channels": [f"mesh_force_pair{index}_n"]}))
    # candidate pairs: gear-1 teeth -2 .. 3 around the mesh (6 slots)
    assert err.value.field == "record.channels[0]" and "mesh_force_pair5_n" in str(err.value)
    assert scenario_from_mapping(tiny(record={"channels": ["mesh_force_pair5_n"]}))


@pytest.mark.parametrize("channels", [["dte_m"], ["accel_1b1_m_s2"], ["mesh_force_pair0_n", "tacho"]])
def test_a_single_channel_record_runs_and_verifies(tmp_path, capsys, channels):
    out = tmp_path / "ds"
    code, _, err = generate(write(tmp_path, tiny(record={"channels": channels})), out, capsys)
    assert code == 0, err
    assert verify_dataset(out) == []
    manifest = json.loads((out / "manifest.json").read_text())
    features = [k for k in manifest["feature_definitions"] if not k.startswith("omitted:")]
    kept = {c["name"] for c in manifest["channels"]}
    assert all(f.split("__")[0] in kept for f in features)  # features only of kept channels


def test_feature_channels_the_record_does_not_keep_are_refused_naming_features_channels():
    with pytest.raises(InputError) as err:
        scenario_from_mapping(tiny(record={"channels": ["accel_1b1_m_s2"]}, features={"channels": ["housing_accel"]}))
    assert err.value.field == "features.channels[0]" and "accel_1b2_m_s2" in str(err.value)


# ---- item 9: profile CSVs ------------------------------------------------------------------------------------------


def test_a_relative_profile_csv_is_found_beside_the_scenario(tmp_path, monkeypatch):
    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "load.csv").write_text("time_s,torque_nm\n0,40\n0.01,60\n")
    data = tiny(profile={"torque_nm": "table:load.csv"})
    del data["sweep"]["torque_nm"]
    path = write(folder, data)
    monkeypatch.chdir(tmp_path)  # not the scenario's folder
    scenario = load_scenario(path)
    assert scenario.profiles["torque_nm"].values == (40.0, 60.0)


def test_a_bad_profile_csv_names_file_and_line_without_its_content(tmp_path):
    secret = "confidential-" * 40
    (tmp_path / "load.csv").write_text(f"0,40\n0.01,50\n{secret},60\n")
    data = tiny(profile={"torque_nm": {"kind": "table", "file": "load.csv"}})
    del data["sweep"]["torque_nm"]
    with pytest.raises(InputError) as err:
        load_scenario(write(tmp_path, data))
    message = str(err.value)
    assert "load.csv" in message and "line 3" in message
    assert "confidential-confidential" not in message and len(message) < 200


# ---- item 10: features that cannot be computed at an operating point -----------------------------------------------


def test_tsa_metrics_left_out_are_recorded_in_the_manifest_and_the_last_line(tmp_path, capsys):
    out = tmp_path / "ds"
    code, stdout, err = generate(write(tmp_path, tiny()), out, capsys)
    assert code == 0, err
    revolutions = 0.02 * 1000.0 / 60.0  # duration x shaft speed: 0.333 of a turn
    last = stdout.strip().splitlines()[-1]
    assert "left out: TSA gear metrics" in last and f"{revolutions:.3g} revolutions" in last
    manifest = json.loads((out / "manifest.json").read_text())
    assert f"{revolutions:.3g} revolutions" in manifest["feature_definitions"]["omitted:tsa"]
    import pandas as pd

    assert not [c for c in pd.read_parquet(out / "features.parquet").columns if c.endswith("__FM4")]
    assert verify_dataset(out) == []


def test_tsa_metrics_present_when_the_record_holds_two_revolutions(tmp_path, capsys):
    out = tmp_path / "ds"
    data = tiny(record={"duration_s": 2.0 * 60.0 / 1000.0 + 0.001}, features={"channels": ["accel_1b1_m_s2"]})
    code, stdout, err = generate(write(tmp_path, data), out, capsys)
    assert code == 0, err
    assert "left out" not in stdout
    import pandas as pd

    features = pd.read_parquet(out / "features.parquet")
    assert np.isfinite(features["accel_1b1_m_s2__FM4"]).all()


# ---- the name: a safe file name ------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["nul\x00x", "tab\tx", "..", "../x", ".hidden", "x" * 101, "a\\b", "end.", "\u2028"])
def test_a_name_that_is_not_a_safe_file_name_is_refused(name):
    with pytest.raises(InputError) as err:
        scenario_from_mapping(tiny(name=name))
    assert err.value.field == "name" and "\x00" not in str(err.value)


def test_non_ascii_names_are_kept():
    assert scenario_from_mapping(tiny(name="Überprüfung ✓ 日本")).name == "Überprüfung ✓ 日本"


def test_a_transmission_whose_highest_mode_needs_too_many_steps_is_refused_at_load():
    # shafts 1e15 N/m on 0.245 kg bearing nodes: sqrt(k / m) / 2 pi ~ 10 MHz, far beyond 1e7 steps per second;
    # the transmission's own range of shaft stiffness refuses it first
    with pytest.raises(InputError) as err:
        scenario_from_mapping(tiny(transmission={"shafts": {"all": {"flexion_stiffness_n_per_m": 1e15}}}))
    assert err.value.field == "transmission.shafts.all.flexion_stiffness_n_per_m" and "1e+11" in str(err.value)
    with pytest.raises(InputError) as err:
        scenario_from_mapping(tiny(model={"substeps": 10000}))
    assert err.value.field == "model.substeps"


def test_explicit_substeps_beyond_rk4_stability_are_refused_at_load():
    # shafts 5e10 N/m: a mode near 87 kHz, omega h = 2 pi 87e3 / 75000 = 7.3 > 2 sqrt 2 with one step per sample
    data = tiny(transmission={"shafts": {"all": {"flexion_stiffness_n_per_m": 5e10}}}, model={"substeps": 1})
    with pytest.raises(InputError) as err:
        scenario_from_mapping(data)
    assert err.value.field == "model.substeps" and "stability" in str(err.value)


def test_a_run_of_no_sample_is_refused_by_its_options(capsys):
    code = run(["simulate", "--torque-nm", "50", "--speed-rpm", "1000", "--duration-s", "1e-9"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "duration_s" in err and f"{1 / 75000:.6g}" in err


def test_a_speed_whose_mesh_lines_fall_below_the_first_bin_is_refused(tmp_path, capsys):
    # a 0.02 s record resolves 50 Hz; the lowest mesh line (28 - 2) x shaft frequency needs >= 50 Hz
    slowest = 50.0 / (GMF_ORDER - 2) * 60.0
    err = refused(tmp_path, capsys, tiny(sweep={"speed_rpm": [1e-6]}))
    assert "sweep.speed_rpm[0]" in err and f"speed_rpm >= {slowest:.6g}" in err
    assert scenario_from_mapping(tiny(sweep={"speed_rpm": [slowest * 1.01]}))
