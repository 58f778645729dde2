"""The transmission's friction_coefficient is the default mesh friction of every run and scenario
(issue: it was validated and documented but the dynamics read only the run's friction)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pyarrow.parquet as pq
import pytest

from cmsim.cli import run
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.simulate import simulate
from cmsim.engine.cases import expand_cases
from cmsim.engine.scenario import scenario_from_mapping
from cmsim.io.transmission_file import load_transmission

SHORT = {"torque_nm": 100.0, "speed_rpm": 1000.0, "duration_s": 0.02, "settle_s": 0.02}


@pytest.fixture(scope="module")
def file_with_friction(tmp_path_factory):
    path = tmp_path_factory.mktemp("t") / "friction.toml"
    path.write_text('preset = "paper"\nfriction_coefficient = 0.03\n')
    return path


def test_the_file_friction_gives_the_record_of_the_run_friction(paper, file_with_friction):
    with_file = load_transmission(file_with_friction)
    assert with_file.friction_coefficient == 0.03
    from_file = simulate(with_file, RunOptions(**SHORT))
    from_run = simulate(paper, RunOptions(**SHORT, friction=0.03))
    assert from_file.meta["friction"] == from_run.meta["friction"] == 0.03
    for name in from_run.channels:
        np.testing.assert_array_equal(from_file[name], from_run[name], err_msg=name)
    # a run's own friction overrides the transmission's: 0 gives a frictionless record
    frictionless = simulate(with_file, RunOptions(**SHORT, friction=0.0))
    assert frictionless.meta["friction"] == 0.0
    assert not np.array_equal(frictionless["input_torque_nm"], from_file["input_torque_nm"])
    # and it acts: friction costs input torque (the moment balance itself: tests/test_dynamics_physics.py)
    assert float(np.mean(from_file["input_torque_nm"])) > float(np.mean(frictionless["input_torque_nm"]))


def test_cli_simulate_reads_the_file_friction_and_friction_overrides_it(file_with_friction, tmp_path):
    def record(*extra):
        out = tmp_path / f"r{len(list(tmp_path.iterdir()))}.parquet"
        argv = ["simulate", "--torque-nm", "100", "--speed-rpm", "1000", "--duration-s", "0.01", "--settle-s", "0.01"]
        assert run([*argv, *extra, "-o", str(out)]) == 0
        return np.asarray(pq.read_table(out).column("input_torque_nm").to_pylist(), dtype=float)

    from_file = record("--transmission", str(file_with_friction))
    from_option = record("--friction", "0.03")
    overridden = record("--transmission", str(file_with_friction), "--friction", "0")
    np.testing.assert_array_equal(from_file, from_option)
    assert not np.array_equal(from_file, overridden)


def _scenario(sweep: dict, friction_coefficient: float | None):
    transmission = {"preset": "paper"}
    if friction_coefficient is not None:
        transmission["friction_coefficient"] = friction_coefficient
    return scenario_from_mapping(
        {
            "name": "f",
            "transmission": transmission,
            "record": {"duration_s": 0.05, "settle_s": 0.02, "channels": ["dte"]},
            "sweep": {"torque_nm": [50.0], "speed_rpm": [1000.0], **sweep},
            "faults": [{"type": "healthy"}],
        }
    )


@pytest.mark.parametrize(
    ("sweep", "coefficient", "expected"),
    [
        ({}, 0.03, [0.03]),  # no friction axis: the transmission's
        ({}, None, [0.0]),  # the transmission's default, 0
        ({"friction": [0.0, 0.05]}, 0.03, [0.0, 0.05]),  # the axis overrides the transmission
    ],
)
def test_a_scenario_without_a_friction_axis_runs_at_the_transmission_friction(sweep, coefficient, expected):
    scenario = _scenario(sweep, coefficient)
    assert sorted({c.params["friction"] for c in expand_cases(scenario)}) == expected


def test_the_friction_used_is_in_the_cases_table(tmp_path):
    import pandas as pd

    scenario_file = tmp_path / "s.toml"
    scenario_file.write_text(
        'name = "f"\n[transmission]\npreset = "paper"\nfriction_coefficient = 0.03\n'
        '[record]\nduration_s = 0.02\nsettle_s = 0.01\nchannels = ["dte"]\n'
        '[sweep]\ntorque_nm = [50.0]\nspeed_rpm = [1000.0]\n[[faults]]\ntype = "healthy"\n'
    )
    out = tmp_path / "ds"
    assert run(["generate", str(scenario_file), "-o", str(out), "--workers", "1"]) == 0
    assert pd.read_parquet(out / "cases.parquet")["friction"].tolist() == [0.03]


def test_run_friction_is_still_checked():
    from cmsim.errors import InputError

    with pytest.raises(InputError, match="friction"):
        RunOptions(**SHORT, friction=0.6)
    assert RunOptions(**SHORT).friction_of(dataclasses.replace(_paper(), friction_coefficient=0.2)) == 0.2


def _paper():
    from cmsim.transmission import paper_transmission

    return paper_transmission()
