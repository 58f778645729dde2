"""A classifier trained on the features of a small fault dataset beats chance on held-out repeats and load."""

import subprocess
import sys

import pytest

from cmsim.engine.runner import generate
from cmsim.engine.scenario import scenario_from_mapping

pytestmark = pytest.mark.slow  # a generated fault dataset

FAULTS = [
    {"type": "healthy"},
    {"type": "outer_race", "bearing": "1b1", "width_mm": 1.0, "depth_um": 20.0},
    {"type": "inner_race", "bearing": "1b1", "width_mm": 1.0, "depth_um": 20.0},
    {"type": "missing_tooth", "gear": 1, "tooth": 0},
    {"type": "eccentricity", "gear": 1, "eccentricity_um": 40.0},
]


def test_classifier_well_above_chance(tmp_path):
    pytest.importorskip("sklearn")  # here, not at collection: importing it costs seconds
    s = scenario_from_mapping(
        {
            "name": "clf",
            "seed": 2,
            "record": {"duration_s": 0.15, "settle_s": 0.03, "channels": ["housing_accel", "tacho"]},
            "sweep": {"torque_nm": [40.0, 70.0, 100.0], "speed_rpm": [1000.0], "cage_slip": [0.01], "repeats": 3},
            "split": {"method": "none"},
            "faults": FAULTS,
        }
    )
    generate(s, tmp_path / "ds", workers=2, progress=False)
    out = subprocess.run(
        [sys.executable, "-m", "cmsim", "classify", str(tmp_path / "ds"), "--json"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stderr
    import json

    result = json.loads(out.stdout)
    assert result["chance"] == pytest.approx(0.2)
    assert result["heldout_repeat_accuracy"] >= 0.7
    assert result["heldout_torque_accuracy"] >= 0.5
