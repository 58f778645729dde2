"""generate builds the missing mesh tables first, each once, over the workers."""

import json
from pathlib import Path

import pytest

from cmsim.bench import fault_library_short
from cmsim.engine.cases import expand_cases
from cmsim.engine.runner import build_tables, table_requests
from cmsim.engine.scenario import scenario_from_mapping
from cmsim.io.mesh_tables import mesh_table
from cmsim.io.table_cache import cache_dir

#: the repository's fault library (the tests run from the repository, the package may be installed elsewhere)
SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "fault_library.toml"
GEAR_FAULTS = {"root_crack", "spall", "chipped_tip", "missing_tooth", "eccentricity", "flank_wear", "profile_errors"}


def test_the_requests_are_one_table_per_load_and_gear_fault():
    pytest.importorskip("tomllib")
    scenario = fault_library_short(SCENARIO)
    cases = expand_cases(scenario)
    requests = table_requests(scenario, cases)
    # the faults of the file: those of a gear make a table each; all others run on the healthy table
    loads = {c.params["torque_nm"] for c in cases}
    gear = {json.dumps(c.params["fault"], sort_keys=True) for c in cases if c.params["fault"]["type"] in GEAR_FAULTS}
    assert len(gear) == 5  # root crack, spall, chipped tip, missing tooth, eccentricity at one severity each
    assert len(loads) == 2
    assert len(requests) == len(loads) * (len(gear) + 1)
    assert len({r[0] for r in requests}) == len(requests)  # each once
    assert {r[1] for r in requests} == {"mesh"}


def test_build_tables_fills_the_cache_once(tmp_path, monkeypatch):
    monkeypatch.setenv("CMSIM_CACHE_DIR", str(tmp_path / "cache"))
    scenario = scenario_from_mapping(
        {
            "name": "prebuild",
            "seed": 2,
            "model": {"positions": 16},
            "record": {"duration_s": 0.01, "settle_s": 0.0, "channels": ["housing_accel", "tacho"]},
            "sweep": {"torque_nm": [40.0, 80.0], "speed_rpm": [1000.0], "cage_slip": [0.01], "repeats": 2},
            "faults": [
                {"type": "healthy"},
                {"type": "root_crack", "gear": 1, "tooth": 0, "depth_mm": 1.0},
                {"type": "eccentricity", "gear": 1, "eccentricity_um": 10.0},
            ],
        }
    )
    cases = expand_cases(scenario)
    requests = table_requests(scenario, cases)
    assert len(requests) == 2 * 3
    assert build_tables(scenario, cases, 2, progress=False) == 6
    files = sorted((cache_dir() / "mesh_tables").glob("*.npz"))
    assert sorted(p.stem for p in files) == sorted(r[0] for r in requests)
    # the tables are those a case reads: each request is a cache hit now
    for _key, _kind, machine, torque, faults, settings in requests:
        assert mesh_table(machine, torque, faults=faults, **settings)[1]
    assert build_tables(scenario, cases, 2, progress=False) == 0  # nothing left to build
