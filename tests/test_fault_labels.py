"""Fault tables of a scenario: labels in SI from the severity key, errors in the user's key and unit.

The expected numbers come from the table itself: the value of the type's severity key and the unit
its suffix names (``_mm`` is 1e-3 m, ``_um`` is 1e-6 m).
"""

from __future__ import annotations

import pickle

import pytest

from cmsim.engine.faults import FAULT_TYPES, fault_labels, parse_faults
from cmsim.engine.scenario import scenario_from_mapping
from cmsim.errors import InputError
from cmsim.transmission import paper_transmission

PAPER = paper_transmission()
UNITS = {"_mm": 1e-3, "_um": 1e-6}

#: a valid table of every single fault type, in user units
TABLES = {
    "healthy": {"type": "healthy"},
    "root_crack": {"type": "root_crack", "gear": 1, "tooth": 0, "depth_mm": 2.0},
    "spall": {"type": "spall", "gear": 1, "tooth": 3, "width_mm": 0.8, "depth_um": 20.0},
    "chipped_tip": {"type": "chipped_tip", "gear": 2, "tooth": 1, "height_mm": 0.6},
    "missing_tooth": {"type": "missing_tooth", "gear": 1, "tooth": 5},
    "eccentricity": {"type": "eccentricity", "gear": 2, "eccentricity_um": 20.0},
    "profile_errors": {"type": "profile_errors", "gear": 1, "quality_grade": 7},
    "flank_wear": {"type": "flank_wear", "gear": 2, "depth_um": 8.0},
    "outer_race": {"type": "outer_race", "bearing": "1b1", "width_mm": 1.0, "depth_um": 10.0},
    "inner_race": {"type": "inner_race", "bearing": "2b2", "width_mm": 1.0, "depth_um": 15.0},
    "ball": {"type": "ball", "bearing": "1b2", "width_mm": 0.5, "depth_um": 5.0},
    "waviness": {"type": "waviness", "bearing": "2b1", "race": "outer", "order": 9, "amplitude_um": 1.0},
    "clearance": {"type": "clearance", "bearing": "1b1", "extra_um": 20.0},
    "unbalance": {"type": "unbalance", "gear": 1, "mass_kg_m": 2e-4},
    "misalignment": {"type": "misalignment", "coupling": "input", "parallel_mm": 0.1},
    "compound": {
        "type": "compound",
        "parts": [
            {"type": "inner_race", "bearing": "1b2", "width_mm": 1.0, "depth_um": 12.0},
            {"type": "eccentricity", "gear": 1, "eccentricity_um": 20.0},
        ],
    },
}


def _expected_severity(table: dict) -> float:
    """The severity key's value in SI, from the key's own unit suffix."""
    if table["type"] == "compound":
        return _expected_severity(table["parts"][0])
    key = FAULT_TYPES[table["type"]][2]
    if isinstance(key, tuple):  # the first of the type's severity keys the table gives
        key = next(k for k in key if k in table)
    if key is None:
        return {"healthy": 0.0, "missing_tooth": 1.0}[table["type"]]
    scale = next((s for suffix, s in UNITS.items() if key.endswith(suffix)), 1.0)
    return table[key] * scale


def _labels(table: dict) -> dict:
    [variant] = parse_faults([table], PAPER)
    return fault_labels(variant, PAPER)


def test_every_fault_type_has_a_table() -> None:
    assert set(TABLES) == set(FAULT_TYPES)


@pytest.mark.parametrize("kind", list(FAULT_TYPES))
def test_fault_severity_is_the_severity_key_in_si(kind: str) -> None:
    # outer_race, inner_race and ball used to give the defect width (1 mm) whatever the depth
    labels = _labels(TABLES[kind])
    assert labels["fault_severity"] == pytest.approx(_expected_severity(TABLES[kind]), rel=1e-12)


def test_bearing_defect_severity_follows_the_listed_depths() -> None:
    table = {**TABLES["outer_race"], "depth_um": [5.0, 10.0, 20.0]}
    variants = parse_faults([table], PAPER)
    got = {v["_class"]: fault_labels(v, PAPER)["fault_severity"] for v in variants}
    assert got == pytest.approx({"low": 5e-6, "medium": 10e-6, "high": 20e-6}, rel=1e-12)


def test_severity_class_as_documented() -> None:
    assert _labels(TABLES["healthy"])["severity_class"] == "none"
    assert _labels(TABLES["root_crack"])["severity_class"] == "single"
    assert _labels(TABLES["compound"])["severity_class"] == "compound"
    pair = parse_faults([{**TABLES["root_crack"], "depth_mm": [2.0, 1.0]}], PAPER)
    assert [v["_class"] for v in pair] == ["s2", "s1"]


# --------------------------------------------------------------------------
# one value listed, the same fault twice
# --------------------------------------------------------------------------


def test_one_item_severity_list_is_the_scalar() -> None:
    scalar = parse_faults([TABLES["root_crack"]], PAPER)
    listed = parse_faults([{**TABLES["root_crack"], "depth_mm": [2.0]}], PAPER)
    assert listed == scalar
    assert fault_labels(listed[0], PAPER) == fault_labels(scalar[0], PAPER)


@pytest.mark.parametrize(
    "second",
    [
        TABLES["root_crack"],  # the same table twice
        {**TABLES["root_crack"], "depth_mm": [2.0]},  # a one-item list of the same value
        {**TABLES["root_crack"], "depth_mm": 2, "angle_deg": 45.0},  # the default written out, an integer
        {**TABLES["root_crack"], "depth_mm": [1.0, 2.0, 3.0]},  # the value in a list, another class
    ],
)
def test_the_same_fault_twice_is_refused_naming_both(second: dict) -> None:
    with pytest.raises(InputError) as err:
        parse_faults([TABLES["healthy"], TABLES["root_crack"], second], PAPER)
    assert err.value.field == "faults[2]"
    assert "faults[1]" in err.value.reason and "\n" not in str(err.value)


def test_compound_with_parts_in_another_order_is_the_same_fault() -> None:
    swapped = {"type": "compound", "parts": TABLES["compound"]["parts"][::-1]}
    with pytest.raises(InputError, match=r"faults\[0\]"):
        parse_faults([TABLES["compound"], swapped], PAPER)


def test_different_faults_are_kept() -> None:
    other_tooth = {**TABLES["root_crack"], "tooth": 1}
    assert len(parse_faults([TABLES["root_crack"], other_tooth], PAPER)) == 2


# --------------------------------------------------------------------------
# errors in the user's key and unit
# --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("tables", "field", "text"),
    [
        # the class checks 0 < depth < 0.05 m: said in mm
        (
            [{**TABLES["root_crack"], "depth_mm": 100}],
            "faults[0].depth_mm",
            "100.0 is out of range; allowed: > 0 and < 50",
        ),
        # a crack through the tooth: the bound in mm
        ([{**TABLES["root_crack"], "depth_mm": [1.0, 30.0]}], "faults[0].depth_mm[1]", "30.0 at 45.0 deg goes through"),
        # deeper than the 6.35 mm ball radius: in um
        ([{**TABLES["outer_race"], "depth_um": 7000.0}], "faults[0].depth_um", "allowed: > 0 and < 6350"),
        # the spacing of 9 balls on the outer race, pi x 77.706 mm / 9 = 27.124 mm
        ([{**TABLES["outer_race"], "width_mm": 30.0}], "faults[0].width_mm", "allowed: > 0 and < 27.1245"),
        ([{**TABLES["eccentricity"], "eccentricity_um": 2000.0}], "faults[0].eccentricity_um", "< 1000"),
        ([{**TABLES["clearance"], "extra_um": 5000.0}], "faults[0].extra_um", "allowed: >= 0 and < 1000"),
        ([{**TABLES["ball"], "ball": 9}], "faults[0].ball", "allowed: >= 0 and <= 8"),
        ([{**TABLES["spall"], "position": 1.5}], "faults[0].position", "allowed: >= 0 and <= 1"),
    ],
)
def test_errors_name_the_user_key_in_its_unit(tables, field, text) -> None:
    with pytest.raises(InputError) as err:
        parse_faults(tables, PAPER)
    assert err.value.field == field
    assert text in err.value.reason, err.value.reason
    assert "_m:" not in str(err.value) and "\n" not in str(err.value)


def test_errors_inside_a_compound_fault_name_the_part() -> None:
    bad_part = {**TABLES["inner_race"], "bearing": "1b2", "width_mm": 100.0}
    table = {"type": "compound", "parts": [TABLES["eccentricity"], bad_part]}
    with pytest.raises(InputError) as err:
        parse_faults([TABLES["healthy"], table], PAPER)
    assert err.value.field == "faults[1].parts[1].width_mm"
    # the inner race's ball spacing: pi x 52.291 mm / 9
    assert "allowed: > 0 and < 18.253" in err.value.reason
    crack = {"type": "compound", "parts": [TABLES["outer_race"], {**TABLES["root_crack"], "depth_mm": 60.0}]}
    with pytest.raises(InputError) as err:
        parse_faults([crack], PAPER)
    assert err.value.field == "faults[0].parts[1].depth_mm"
    assert "60.0 is out of range; allowed: > 0 and < 50" in err.value.reason


def test_scenario_loading_reports_in_user_units() -> None:
    data = {
        "name": "x",
        "sweep": {"torque_nm": [10.0], "speed_rpm": [1000.0]},
        "faults": [TABLES["healthy"], {**TABLES["root_crack"], "depth_mm": 100.0}],
    }
    with pytest.raises(InputError) as err:
        scenario_from_mapping(data)
    assert str(err.value) == "faults[1].depth_mm: 100.0 is out of range; allowed: > 0 and < 50"
    again = pickle.loads(pickle.dumps(err.value))
    assert (again.field, again.reason) == (err.value.field, err.value.reason)
