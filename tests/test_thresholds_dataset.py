"""Alarm-threshold study on a generated dataset, through the command line."""

import numpy as np
import pandas as pd
import pytest
from cli_helpers import cmsim

from cmsim.engine.runner import generate
from cmsim.engine.scenario import scenario_from_mapping
from cmsim.thresholds import alarm_levels

pytestmark = pytest.mark.slow  # a generated dataset and the command line in fresh processes

BASE = {
    "name": "thr",
    "seed": 5,
    "record": {"duration_s": 0.12, "settle_s": 0.02, "channels": ["housing_accel", "tacho"]},
    "sweep": {"torque_nm": [40.0, 100.0], "speed_rpm": [1000.0], "cage_slip": [0.02], "repeats": 6},
    "split": {"method": "none"},
}


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    out = tmp_path_factory.mktemp("thr") / "ds"
    s = scenario_from_mapping(
        {
            **BASE,
            "faults": [
                {"type": "healthy"},
                {"type": "outer_race", "bearing": "1b1", "width_mm": 1.0, "depth_um": 20.0},
            ],
        }
    )
    generate(s, out, workers=1, progress=False)
    return out


def test_levels_finite_per_bin_and_report_written(dataset, tmp_path):
    out = cmsim(
        "thresholds",
        str(dataset),
        "--feature",
        "accel_1b1_m_s2__ENV_BPFO",
        "--feature",
        "accel_1b1_m_s2__GMF1",
        "-o",
        str(tmp_path / "report"),
    )
    assert out.returncode == 0, out.stderr
    levels = pd.read_parquet(tmp_path / "report" / "levels.parquet")
    per_bin = levels[levels["bin"] != "all"]
    assert len(per_bin) == 4 and (per_bin["status"] == "ok").all() and np.isfinite(per_bin["level"]).all()
    rates = pd.read_parquet(tmp_path / "report" / "rates.parquet")
    env = rates[(rates["feature"] == "accel_1b1_m_s2__ENV_BPFO") & (rates["fault_type"] == "outer_race_defect")]
    assert (env["detection_rate"] > 0.8).any()  # a 20 um outer-race defect is caught by its envelope line
    assert list((tmp_path / "report").glob("*.png"))


def test_bin_with_too_few_healthy_records_is_reported(dataset):
    from cmsim.engine.reader import load_dataset

    table = load_dataset(dataset).features
    healthy = table[table["fault_type"] == "healthy"]
    drop = healthy[healthy["torque_nm"] == 40.0].index[2:]
    levels = alarm_levels(table.drop(index=drop), ["accel_1b1_m_s2__RMS"], min_records=5)
    row = levels[levels["bin"].astype(str).str.startswith("40")]
    assert row["status"].iloc[0] == "too few healthy records" and np.isnan(row["level"].iloc[0])


@pytest.mark.parametrize(
    "args, word",
    [
        (["--feature", "accel_1b1_m_s2__RSM"], "accel_1b1_m_s2__RSM"),
        (["--by", "torq"], "torq"),
        (["--k", "-1"], "k"),
    ],
)
def test_bad_threshold_input_exit_2(dataset, args, word):
    out = cmsim("thresholds", str(dataset), *args)
    assert out.returncode == 2 and word in out.stderr and len(out.stderr.strip().splitlines()) == 1


def test_dataset_without_healthy_records_is_refused(tmp_path):
    s = scenario_from_mapping(
        {
            **BASE,
            "sweep": {**BASE["sweep"], "repeats": 1},
            "faults": [{"type": "outer_race", "bearing": "1b1", "width_mm": 1.0, "depth_um": 20.0}],
        }
    )
    generate(s, tmp_path / "faulty", workers=1, progress=False)
    out = cmsim("thresholds", str(tmp_path / "faulty"))
    assert out.returncode == 2 and "healthy" in out.stderr and len(out.stderr.strip().splitlines()) == 1


def test_a_bin_with_one_healthy_record_is_an_error(dataset):
    from cmsim.engine.reader import load_dataset
    from cmsim.errors import InputError
    from cmsim.thresholds import threshold_study

    table = load_dataset(dataset).features
    healthy = table[(table["fault_type"] == "healthy") & (table["torque_nm"] == 40.0)]
    with pytest.raises(InputError, match="one healthy record"):
        threshold_study(table.drop(index=healthy.index[1:]), ["accel_1b1_m_s2__RMS"])
