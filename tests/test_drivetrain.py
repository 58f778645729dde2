"""The drivetrain topology (cmsim.drivetrain) and its TOML form (cmsim.transmission_config).

Speed factors against the tooth-count products, shaft positions against centre distances computed
here by hand (m (z1 + z2) / 2 at zero profile shift), the paper preset against today's 19 dofs and
the one-stage Transmission, round trips of the mapping, one refusal per kind of bad train (each naming
its key path), and the commands that take one stage refusing a train in one line.
"""

from __future__ import annotations

import copy
import dataclasses
import fnmatch
import json
import math
import re
import tomllib
from fractions import Fraction
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from cmsim.cli import run
from cmsim.drivetrain import (
    dof_layout,
    drivetrain_from_transmission,
    mesh_pair,
    one_stage_transmission,
    paper_drivetrain,
    shaft_positions,
    speed_factor_fractions,
    speed_factors,
)
from cmsim.dynamics.assembly import assemble
from cmsim.dynamics.dofs import DOF_NAMES
from cmsim.errors import InputError
from cmsim.io.transmission_file import load_drivetrain, load_transmission, preset_file
from cmsim.transmission import paper_transmission
from cmsim.transmission_config import drivetrain_from_mapping, drivetrain_to_mapping, transmission_from_mapping

ROOT = Path(__file__).resolve().parent.parent
TWO_STAGE = ROOT / "scenarios" / "transmissions" / "two_stage.toml"
IDLER = ROOT / "scenarios" / "transmissions" / "idler.toml"
PAPER_TOML = ROOT / "cmsim" / "presets" / "paper.toml"


def _mapping(path: Path) -> dict:
    with open(path, "rb") as f:
        return tomllib.load(f)


@pytest.fixture(scope="module")
def two_stage():
    return load_drivetrain(TWO_STAGE)


@pytest.fixture(scope="module")
def idler():
    return load_drivetrain(IDLER)


# -- speed factors and positions ------------------------------------------------------------------------------------


def test_two_stage_speed_factors_are_the_tooth_count_products(two_stage):
    fractions = speed_factor_fractions(two_stage)
    assert fractions == {"in": 1, "mid": Fraction(-23, 61), "out": Fraction(23, 61) * Fraction(19, 53)}
    floats = speed_factors(two_stage)
    assert floats["mid"] == -23 / 61
    assert floats["out"] == float(Fraction(23 * 19, 61 * 53))
    assert floats["out"] == pytest.approx((23 / 61) * (19 / 53), rel=1e-15)


def test_idler_output_turns_with_the_input_at_z_in_over_z_out(idler):
    fractions = speed_factor_fractions(idler)
    assert fractions["idler"] == Fraction(-25, 31)
    assert fractions["out"] == Fraction(25, 40)  # the idler's 31 teeth cancel, the sense is the input's


def test_two_stage_shaft_positions_from_the_centre_distances(two_stage):
    a1 = 2e-3 * (23 + 61) / 2  # 84 mm
    a2 = 3e-3 * (19 + 53) / 2  # 108 mm
    positions = shaft_positions(two_stage)
    assert positions["in"] == (0.0, 0.0)
    assert positions["mid"] == pytest.approx((0.0, a1), abs=1e-15)
    assert positions["out"] == pytest.approx((0.0, a1 + a2), abs=1e-15)
    for m, a in zip(two_stage.meshes, (a1, a2), strict=True):
        assert mesh_pair(two_stage, m.name).working_center_distance_m == pytest.approx(a, rel=1e-14)


def test_idler_shaft_positions_follow_each_line_of_centres(idler):
    a1 = 2.5e-3 * (25 + 31) / 2  # 70 mm at 90 deg
    a2 = 2.5e-3 * (31 + 40) / 2  # 88.75 mm at 30 deg
    positions = shaft_positions(idler)
    assert positions["idler"] == pytest.approx((0.0, a1), abs=1e-15)
    expected = (a2 * math.sqrt(3.0) / 2.0, a1 + a2 / 2.0)
    assert positions["out"] == pytest.approx(expected, rel=1e-14)


def test_two_stage_pairs_mesh_with_contact_ratios_of_standard_spur_gears(two_stage):
    """ISO 21771 transverse contact ratio of zero-shift pairs at the standard centre distance, computed here."""
    from cmsim.transmission_checks import contact_ratios

    for name, m, z1, z2 in (("m1", 2e-3, 23, 61), ("m2", 3e-3, 19, 53)):
        alpha = math.radians(20.0)
        r1, r2 = m * z1 / 2, m * z2 / 2
        rb1, rb2 = r1 * math.cos(alpha), r2 * math.cos(alpha)
        ra1, ra2 = r1 + m, r2 + m
        eps = (math.sqrt(ra1**2 - rb1**2) + math.sqrt(ra2**2 - rb2**2) - (r1 + r2) * math.sin(alpha)) / (
            math.pi * m * math.cos(alpha)
        )
        assert contact_ratios(mesh_pair(two_stage, name))[0] == pytest.approx(eps, rel=1e-12)
        assert 1.5 < eps < 1.8


# -- the dof layout ------------------------------------------------------------------------------------------------


def test_paper_layout_is_todays_19_dofs():
    layout = dof_layout(paper_drivetrain())
    assert layout.names == DOF_NAMES
    assert len(layout) == 19
    system = assemble(paper_transmission())
    np.testing.assert_array_equal(layout.mass, system.mass)
    assert [layout.index(n, c) for n, c in (("1b1", "x"), ("2R1", "theta"), ("out", "theta"))] == [0, 14, 18]
    assert list(np.flatnonzero(layout.rotation)) == list(range(2, 19, 3)) + [18]
    assert list(np.flatnonzero(layout.lateral)) == [i for i in range(18) if i % 3 != 2]
    # shaft 2 turns against shaft 1 at z1 / z2 = 1; the load with it
    assert layout.speed_factor[layout.rotation].tolist() == [1, 1, 1, -1, -1, -1, -1]
    assert layout.shaft_of == ("1",) * 9 + ("2",) * 10


def test_two_stage_layout_names_roles_and_speed_factors(two_stage):
    layout = dof_layout(two_stage)
    nodes = [n.name for s in two_stage.shafts for n in s.nodes]
    assert len(layout) == 3 * len(nodes) + 1  # every node here carries a gear or a bearing: x, y, theta
    assert layout.names[:3] == ("in_b1_x", "in_b1_y", "in_b1_theta")
    assert layout.names[-1] == "out_theta"
    i = layout.index("mid_p", "theta")
    assert layout.speed_factor[i] == -23 / 61 and layout.shaft_of[i] == "mid"
    assert layout.speed_factor[layout.index("out", "theta")] == float(Fraction(23 * 19, 61 * 53))
    assert layout.speed_factor[layout.index("mid_p", "x")] == 0.0
    # node masses: the hub on in_b1 plus the 6205's node mass
    assert layout.mass[layout.index("in_b1", "x")] == pytest.approx(0.40 + 0.35, rel=1e-15)
    assert layout.mass[layout.index("in_b1", "theta")] == pytest.approx(3.0e-4 + 2.7e-5, rel=1e-15)
    with pytest.raises(KeyError):
        layout.index("in_b1", "z")


# -- the paper preset and the one-stage form --------------------------------------------------------------------------


def test_paper_toml_is_the_paper_drivetrain_and_transmission():
    train = load_drivetrain(PAPER_TOML)
    assert train == paper_drivetrain()
    assert drivetrain_from_transmission(paper_transmission(), name="paper") == train
    assert one_stage_transmission(train) == paper_transmission()
    assert mesh_pair(train, "m1") == paper_transmission()
    assert load_transmission(PAPER_TOML) == paper_transmission()


def test_paper_toml_loads_from_the_installed_package_data():
    traversable = resources.files("cmsim").joinpath("presets", "paper.toml")
    assert traversable.is_file()
    with traversable.open("rb") as stream:
        assert load_drivetrain(stream) == paper_drivetrain()
    assert load_drivetrain(preset_file("paper")) == paper_drivetrain()
    with open(ROOT / "pyproject.toml", "rb") as f:
        package_data = tomllib.load(f)["tool"]["setuptools"]["package-data"]["cmsim"]
    assert any(fnmatch.fnmatch("presets/paper.toml", pattern) for pattern in package_data)
    with pytest.raises(InputError, match="did you mean 'paper'"):
        preset_file("papr")


def test_old_form_keeps_its_transmission_and_loads_as_a_train(tmp_path):
    text = 'preset = "paper"\nfriction_coefficient = 0.03\n[gears]\nface_width_m = 8e-3\n'
    path = tmp_path / "t.toml"
    path.write_text(text)
    expected = transmission_from_mapping(
        {"preset": "paper", "friction_coefficient": 0.03, "gears": {"face_width_m": 8e-3}}
    )
    assert load_transmission(path) == expected
    assert expected.friction_coefficient == 0.03 and expected.gear1.face_width_m == 8e-3
    train = load_drivetrain(path)
    assert train == drivetrain_from_transmission(expected)
    assert one_stage_transmission(train) == expected
    assert dof_layout(train).names == DOF_NAMES


def test_a_train_that_is_not_one_stage_has_no_transmission(two_stage, idler):
    assert one_stage_transmission(two_stage) is None
    assert one_stage_transmission(idler) is None
    with pytest.raises(InputError) as err:
        load_transmission(TWO_STAGE)
    assert err.value.field == "transmission" and "2 meshes on 3 shafts" in str(err.value)


@pytest.mark.parametrize("path", [PAPER_TOML, TWO_STAGE, IDLER], ids=lambda p: p.stem)
def test_mapping_round_trip(path):
    train = load_drivetrain(path)
    mapping = drivetrain_to_mapping(train)
    assert drivetrain_from_mapping(mapping) == train
    assert drivetrain_to_mapping(drivetrain_from_mapping(copy.deepcopy(mapping))) == mapping


def test_gear_mass_is_derived_from_the_geometry_when_not_given(two_stage):
    from cmsim.geometry.mass import gear_mass_properties

    pinion = two_stage.gear("p1").gear
    assert (pinion.mass_kg, pinion.inertia_kg_m2) == gear_mass_properties(pinion)
    # a solid disc of the pitch radius less the bore, as an outside bound: the toothed body is close to it
    disc = 7850.0 * math.pi * (23e-3**2 - 12.5e-3**2) * 20e-3
    assert pinion.mass_kg == pytest.approx(disc, rel=0.05)


# -- refusals ------------------------------------------------------------------------------------------------------


def _insert_node(data: dict, shaft: int, position: int, node: dict) -> None:
    s = data["shafts"][shaft]
    s["nodes"].insert(position, node)
    s["segments"].insert(position - 1, dict(s["segments"][position - 1]))


def _unmesh_stage_two(d: dict) -> None:
    del d["meshes"][1]
    del d["gears"][2:]


def _spare_shaft(d: dict) -> None:
    d["shafts"].append(
        {"name": "spare", "nodes": [{"name": "s1"}, {"name": "s2"}], "segments": [dict(d["shafts"][0]["segments"][0])]}
    )
    for node in ("s1", "s2"):
        d["bearings"].append({**d["bearings"][0], "name": node, "shaft": "spare", "node": node})


def _loop(d: dict) -> None:
    _insert_node(d, 0, 2, {"name": "in_x"})
    _insert_node(d, 2, 2, {"name": "out_x"})
    d["gears"].append({**d["gears"][0], "name": "p3", "node": "in_x"})
    d["gears"].append({**d["gears"][1], "name": "w3", "shaft": "out", "node": "out_x"})
    d["meshes"].append({"name": "m3", "driver": "p3", "driven": "w3"})


def _bare_node(d: dict) -> None:
    _insert_node(d, 0, 2, {"name": "in_x"})


def _set(*path):
    *keys, value = path

    def change(d: dict) -> None:
        target = d
        for key in keys[:-1]:
            target = target[key]
        target[keys[-1]] = value

    return change


def _delete(*keys):
    def change(d: dict) -> None:
        target = d
        for key in keys[:-1]:
            target = target[key]
        del target[keys[-1]]

    return change


REFUSALS = [
    # (id, change of two_stage.toml, field, words of the message)
    ("gear on no shaft", _set("gears", 0, "shaft", "inn"), "gears[0].shaft", "did you mean 'in'"),
    ("gear on another shaft's node", _set("gears", 0, "node", "mid_w"), "gears[0].node", "'mid_w' on shaft 'in'"),
    ("gear node used twice", _set("gears", 2, "node", "mid_w"), "gears[2].node", "one gear per node"),
    ("one mesh on one shaft", _set("meshes", 1, "driven", "w1"), "meshes[1].driven", "on shaft 'mid', as the driver"),
    ("gear in no mesh", _delete("meshes", 1), "gears[2]", "in no mesh"),
    (
        "centre distance: contact ratio",
        _set("meshes", 0, "center_distance_m", 0.087),
        "meshes[0].center_distance_m",
        "contact ratio",
    ),
    (
        "centre distance: tips on roots",
        _set("meshes", 0, "center_distance_m", 0.080),
        "meshes[0].center_distance_m",
        "allowed",
    ),
    ("modules differ", _set("gears", 1, "module_m", 2.5e-3), "meshes[0].driven", "module_m"),
    ("backlash too large", _set("meshes", 0, "backlash_m", 1.6e-3), "meshes[0].backlash_m", "< 0.00157"),
    (
        "no path from drive to load",
        lambda d: (_unmesh_stage_two(d), d["load"].update(shaft="out")),
        "load.shaft",
        "no chain of meshes",
    ),
    ("shaft not reached", _spare_shaft, "shafts[3]", "not driven from the drive"),
    (
        "mesh against the flow",
        lambda d: d["meshes"][1].update(driver="w2", driven="p2"),
        "meshes[1].driver",
        "swap driver and driven",
    ),
    ("speed factors of a loop", _loop, "meshes[2]", "closes a loop"),
    ("one bearing on a shaft", _delete("bearings", 1), "shafts[0]", "at least two bearings"),
    ("duplicate shaft name", _set("shafts", 1, "name", "in"), "shafts[1].name", "shafts[0]"),
    ("duplicate gear name", _set("gears", 1, "name", "p1"), "gears[1].name", "gears[0]"),
    ("duplicate mesh name", _set("meshes", 1, "name", "m1"), "meshes[1].name", "meshes[0]"),
    ("duplicate bearing name", _set("bearings", 1, "name", "in_b1"), "bearings[1].name", "bearings[0]"),
    ("duplicate node name", _set("shafts", 1, "nodes", 0, "name", "in_b1"), "shafts[1].nodes[0].name", "shaft 'in'"),
    ("bearing node used twice", _set("bearings", 1, "node", "in_b1"), "bearings[1].node", "one bearing per node"),
    ("load on the drive's shaft", lambda d: d["load"].update(shaft="in", node="in_b2"), "load.shaft", "drive's shaft"),
    ("load on the drive's node", lambda d: d["load"].update(shaft="in", node="in_b1"), "load.node", "drive's node"),
    ("node without mass", _bare_node, "shafts[0].nodes[2].mass_kg", "no mass"),
    ("segments do not fit", _delete("shafts", 0, "segments", 1), "shafts[0].segments", "exactly 2"),
    (
        "segment out of range",
        _set("shafts", 0, "segments", 0, "flexion_stiffness_n_per_m", 1e3),
        "shafts[0].segments[0].flexion_stiffness_n_per_m",
        ">= 1e+06",
    ),
    (
        "segment above 100 kHz",
        _set("shafts", 0, "segments", 0, "flexion_stiffness_n_per_m", 1e11),
        "shafts[0].segments[0].flexion_stiffness_n_per_m",
        "above the 100000 Hz",
    ),
    (
        "coupling above 100 kHz",
        _set("drive", "coupling", "torsion_stiffness_n_m_per_rad", 1e9),
        "drive.coupling.torsion_stiffness_n_m_per_rad",
        "natural frequency",
    ),
    ("unknown mesh key", _set("meshes", 0, "backlash", 1e-4), "meshes[0].backlash", "did you mean 'backlash_m'"),
    ("unknown top key", _set("mesh", {}), "mesh", "did you mean 'meshes'"),
    ("missing drive", _delete("drive"), "drive", "is missing"),
    ("missing gear key", _delete("gears", 0, "teeth"), "gears[0]", "missing key(s) teeth"),
    ("bad gear value", _set("gears", 0, "teeth", 5), "gears[0].teeth", ">= 12"),
    (
        "bad coupling",
        _set("load", "coupling", "torsion_stiffness_n_m_per_rad", 1.0),
        "load.coupling.torsion_stiffness_n_m_per_rad",
        ">= 1000",
    ),
    ("bad name", _set("meshes", 0, "name", "m 1"), "meshes[0].name", "is not a name"),
    ("reserved node name", _set("shafts", 2, "nodes", 0, "name", "out"), "shafts[2].nodes[0].name", "reserved"),
]


@pytest.mark.parametrize(("change", "field", "words"), [r[1:] for r in REFUSALS], ids=[r[0] for r in REFUSALS])
def test_a_bad_train_is_refused_at_its_key_path(change, field, words):
    data = _mapping(TWO_STAGE)
    change(data)
    with pytest.raises(InputError) as err:
        drivetrain_from_mapping(data, "transmission")
    assert err.value.field == f"transmission.{field}", str(err.value)
    assert words in err.value.reason
    assert "\n" not in str(err.value)


def test_two_shafts_on_one_position_are_refused():
    data = _mapping(IDLER)
    data["gears"][2]["teeth"] = 25  # both meshes 70 mm long: back down to the input shaft
    data["meshes"][1]["line_of_centres_deg"] = -90.0
    with pytest.raises(InputError) as err:
        drivetrain_from_mapping(data)
    assert err.value.field == "transmission.meshes[1].line_of_centres_deg"
    assert "the position of shaft 'in'" in err.value.reason


def test_one_segment_for_all_is_named_as_given():
    data = _mapping(PAPER_TOML)
    data["shafts"][0]["segment"]["torsion_stiffness_n_m_per_rad"] = 10.0
    with pytest.raises(InputError) as err:
        drivetrain_from_mapping(data)
    assert err.value.field == "transmission.shafts[0].segment.torsion_stiffness_n_m_per_rad"
    data = _mapping(PAPER_TOML)
    data["shafts"][0]["segments"] = [data["shafts"][0]["segment"]] * 2
    with pytest.raises(InputError, match="either segment"):
        drivetrain_from_mapping(data)


def test_a_one_stage_train_gets_todays_checks_at_its_own_key_paths():
    """A one-stage train is checked as the Transmission it is: an overdamped bearing is named by its index."""
    data = _mapping(PAPER_TOML)
    for b in data["bearings"]:
        b["damping_n_s_per_m"] = 1e6
    with pytest.raises(InputError) as err:
        drivetrain_from_mapping(data)
    assert err.value.field.startswith("transmission.bearings[")
    assert err.value.field.endswith("].damping_n_s_per_m")
    assert "bearings.1b" not in err.value.reason and "bearings.2b" not in err.value.reason
    # the same as today's refusal of the one-stage form, at the path of the same bearing
    with pytest.raises(InputError) as old:
        transmission_from_mapping({"preset": "paper", "bearings": {"all": {"damping_n_s_per_m": 1e6}}})
    node = old.value.field.split(".")[2]
    assert err.value.field == f"transmission.bearings[{['1b1', '1b2', '2b1', '2b2'].index(node)}].damping_n_s_per_m"


def test_an_unknown_mesh_name_is_refused(two_stage):
    with pytest.raises(InputError) as err:
        mesh_pair(two_stage, "m3")
    assert err.value.field == "mesh" and "m1, m2" in err.value.reason


def test_the_python_model_refuses_like_the_mapping(two_stage):
    gear = two_stage.gears[0]
    with pytest.raises(InputError) as err:
        dataclasses.replace(two_stage, gears=(*two_stage.gears, dataclasses.replace(gear, name="spare")))
    assert err.value.field == "gears[4].node"


# -- the command line ----------------------------------------------------------------------------------------------


def test_geometry_of_a_train_per_mesh_shaft_and_bearing(tmp_path, capsys):
    """GMF orders from the tooth counts; the 6205's defect orders against the published ones of the
    Case Western Reserve University bearing data (outer ring 3.5848, inner ring 5.4152, cage 0.39828 x
    shaft speed, for its 0.3126 in balls on 1.537 in: the file's 7.9375 mm balls shift them by < 1e-4)."""
    import json

    png = tmp_path / "g.png"
    assert run(["geometry", "--json", "--transmission", str(TWO_STAGE), "--plot", str(png)]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["meshes"]["m1"]["gmf_order"] == 23.0
    assert summary["meshes"]["m2"]["gmf_order"] == pytest.approx(19 * 23 / 61, rel=1e-15)
    assert summary["meshes"]["m2"]["gmf_order"] == pytest.approx(53 * 23 * 19 / (61 * 53), rel=1e-15)
    assert summary["meshes"]["m2"]["center_distance_m"] == pytest.approx(0.108, rel=1e-14)
    assert summary["meshes"]["m1"]["gear1"]["teeth"] == 23 and summary["meshes"]["m1"]["gear2"]["teeth"] == 61
    assert summary["shafts"]["out"]["position_m"] == pytest.approx([0.0, 0.192], abs=1e-15)
    b = summary["bearings"]["in_b1"]
    assert (b["shaft"], b["shaft_speed_factor"]) == ("in", 1.0)
    assert b["bpfo_order"] == pytest.approx(3.5848, rel=2e-4)
    assert b["bpfi_order"] == pytest.approx(5.4152, rel=2e-4)
    assert b["ftf_order"] == pytest.approx(0.39828, rel=2e-4)
    assert summary["bearings"]["out_b2"]["shaft_speed_factor"] == float(Fraction(23 * 19, 61 * 53))
    assert (tmp_path / "g_m1.png").stat().st_size > 0 and (tmp_path / "g_m2.png").stat().st_size > 0
    assert run(["geometry", "--transmission", str(IDLER)]) == 0
    text = capsys.readouterr().out
    assert "mesh m2 (g_idler -> g_out): 31:40 teeth" in text and "speed factor +0.625" in text


def test_geometry_of_the_paper_toml_is_the_default(capsys):
    assert run(["geometry", "--json"]) == 0
    default = capsys.readouterr().out
    assert run(["geometry", "--json", "--transmission", str(PAPER_TOML)]) == 0
    assert capsys.readouterr().out == default


def test_generate_runs_a_scenario_with_an_inline_train(tmp_path, capsys):
    """A train written inline in [transmission] generates a dataset named by its elements: GMF columns
    z_driver x the driver shaft's frequency (23 x 1000 rpm / 60; 19 x 23/61 of it), a tacho per shaft."""
    import pandas as pd

    from cmsim.engine.verify import verify_dataset

    text = TWO_STAGE.read_text()
    for header in ("[[shafts]]", "[[gears]]", "[[meshes]]", "[[bearings]]"):
        text = text.replace(header, f"[[transmission.{header[2:-2]}]]")
    for header in ("[drive]", "[load]"):
        text = text.replace(header, f"[transmission.{header[1:-1]}]")
    scenario = (
        'name = "train"\n[sweep]\ntorque_nm = [10.0]\nspeed_rpm = [1000.0]\n'
        "[record]\nduration_s = 0.05\nsample_rate_hz = 20000\n[transmission]\n" + text
    )
    path = tmp_path / "train.toml"
    path.write_text(scenario)
    out = tmp_path / "out"
    assert run(["generate", str(path), "-o", str(out)]) == 0
    capsys.readouterr()
    assert verify_dataset(out) == []
    cases = pd.read_parquet(out / "cases.parquet")
    assert cases["gmf_m1_hz"].iloc[0] == pytest.approx(23 * 1000 / 60, rel=1e-12)
    assert cases["gmf_m2_hz"].iloc[0] == pytest.approx(19 * 1000 / 60 * 23 / 61, rel=1e-12)
    assert cases["shaft_out_hz"].iloc[0] == pytest.approx(1000 / 60 * 23 / 61 * 19 / 53, rel=1e-12)
    names = {c["name"] for c in json.loads((out / "manifest.json").read_text())["channels"]}
    assert {"accel_out_b1_m_s2", "tacho_mid", "m2_dte_m", "bearing_mid_b2_force_x_n"} <= names
    # the dataset spectrum of the first bearing's force along the line of action, in orders of the first mesh
    assert run(["plot", str(out), "--kind", "spectrum", "-o", str(tmp_path / "spectrum.png")]) == 0
    assert "plot written" in capsys.readouterr().out and (tmp_path / "spectrum.png").stat().st_size > 0


def test_segment_frequency_limit_at_the_hand_computed_stiffness(two_stage):
    """f = sqrt(k (1/m_a + 1/m_b)) / (2 pi) <= 100 kHz, m_a the hub and the 6205's node mass, m_b the pinion's."""
    m_a = 0.40 + 0.35
    m_b = two_stage.gear("p1").gear.mass_kg
    k_max = (2.0 * math.pi * 100e3) ** 2 / (1.0 / m_a + 1.0 / m_b)
    for k, refused in ((k_max * 0.999, False), (k_max * 1.001, True)):
        data = _mapping(TWO_STAGE)
        data["shafts"][0]["segments"][0]["flexion_stiffness_n_per_m"] = k
        if refused:
            with pytest.raises(InputError, match=re.escape(f"allowed: <= {k_max:.6g}")):
                drivetrain_from_mapping(data)
        else:
            drivetrain_from_mapping(data)


# -- the example trains' values against the sources their comments state ---------------------------------------------


def _hertz_ball_bearing_stiffness(ball_m, pitch_m, inner_groove_m, outer_groove_m, e_pa=210e9, nu=0.3):
    """K [N/m^1.5] of Q = K delta^1.5, inner and outer contact in series: Hertz point contact with the
    Brewe-Hamrock approximations of the ellipticity and elliptic integrals (Harris and Kotzalas, ch. 6)."""
    e_eff = e_pa / (1.0 - nu**2)
    stiffnesses = []
    for inner, groove in ((True, inner_groove_m), (False, outer_groove_m)):
        r_race = (pitch_m - ball_m) / 2.0 if inner else (pitch_m + ball_m) / 2.0
        inv_rx = 2.0 / ball_m + (1.0 / r_race if inner else -1.0 / r_race)
        inv_ry = 2.0 / ball_m - 1.0 / groove
        ratio = inv_rx / inv_ry  # R_y / R_x
        r = 1.0 / (inv_rx + inv_ry)
        k = 1.0339 * ratio**0.636
        e_k = 1.0003 + 0.5968 / ratio
        f_k = 1.5277 + 0.6023 * math.log(ratio)
        stiffnesses.append(math.pi * k * e_eff * math.sqrt(2.0 * e_k * r / (9.0 * f_k**3)))
    return sum(s ** (-2.0 / 3.0) for s in stiffnesses) ** -1.5


def test_the_hertz_formula_gives_the_seeds_209_stiffness():
    b = paper_transmission().bearings["1b1"]
    k = _hertz_ball_bearing_stiffness(
        b.ball_diameter_m, b.pitch_diameter_m, b.inner_groove_radius_m, b.outer_groove_radius_m
    )
    assert k == pytest.approx(1.2e10, rel=0.01)  # the seed's Table 3


@pytest.mark.parametrize("path", [TWO_STAGE, IDLER], ids=lambda p: p.stem)
def test_example_bearings_have_their_hertz_stiffness(path):
    for b in load_drivetrain(path).bearings:
        g = b.bearing
        k = _hertz_ball_bearing_stiffness(
            g.ball_diameter_m, g.pitch_diameter_m, g.inner_groove_radius_m, g.outer_groove_radius_m
        )
        assert g.contact_stiffness_n_per_m1_5 == pytest.approx(k, rel=0.01), b.name
        assert g.inner_groove_radius_m == pytest.approx(0.52 * g.ball_diameter_m, rel=1e-3)


def test_two_stage_segments_follow_beam_theory():
    """Flexion 3 E I / L^3, torsion G J / L of solid steel shafts, lengths and diameters as the file states."""
    e, g = 210e9, 210e9 / (2.0 * 1.3)
    lengths = {"in": (0.025, (0.04, 0.12)), "mid": (0.035, (0.04, 0.06, 0.06)), "out": (0.045, (0.10, 0.06))}
    train = load_drivetrain(TWO_STAGE)
    for name, (d, spans) in lengths.items():
        segments = train.shaft(name).segments
        assert len(segments) == len(spans)
        for s, length in zip(segments, spans, strict=True):
            i, j = math.pi * d**4 / 64.0, math.pi * d**4 / 32.0
            assert s.flexion_stiffness_n_per_m == pytest.approx(3.0 * e * i / length**3, rel=1e-3)
            assert s.torsion_stiffness_n_m_per_rad == pytest.approx(g * j / length, rel=1e-3)
            assert s.flexion_damping_n_s_per_m == pytest.approx(31.6 / 6.24e8 * s.flexion_stiffness_n_per_m, rel=0.01)


def test_a_bare_shaft_end_without_inertia_has_no_theta_dof():
    data = _mapping(TWO_STAGE)
    shaft = data["shafts"][0]
    shaft["nodes"].append({"name": "in_end", "mass_kg": 0.1})
    shaft["segments"].append(dict(shaft["segments"][-1]))
    layout = dof_layout(drivetrain_from_mapping(data))
    assert layout.names[9:11] == ("in_end_x", "in_end_y")
    assert layout.names[11] == "mid_b1_x"
    assert layout.mass[layout.index("in_end", "y")] == 0.1
    with pytest.raises(KeyError):
        layout.index("in_end", "theta")


def test_a_chain_of_three_stages_multiplies_its_ratios():
    """Four shafts in a chain: the factor of shaft k is (-1)^k times the product of z_driver / z_driven."""
    data = _mapping(TWO_STAGE)
    shaft = copy.deepcopy(data["shafts"][2])
    shaft["name"] = "last"
    for node in shaft["nodes"]:
        node["name"] = node["name"].replace("out", "last")
    data["shafts"][2]["nodes"].insert(2, {"name": "out_p"})
    data["shafts"][2]["segments"].insert(1, dict(data["shafts"][2]["segments"][1]))
    data["shafts"].append(shaft)
    data["gears"].append({**data["gears"][2], "name": "p3", "shaft": "out", "node": "out_p", "teeth": 21})
    data["gears"].append({**data["gears"][3], "name": "w3", "shaft": "last", "node": "last_w", "teeth": 47})
    data["meshes"].append({"name": "m3", "driver": "p3", "driven": "w3", "line_of_centres_deg": 0.0})
    for b in data["bearings"][4:]:
        data["bearings"].append(
            {**b, "name": b["name"].replace("out", "last"), "shaft": "last", "node": b["node"].replace("out", "last")}
        )
    data["load"].update(shaft="last", node="last_b2")
    train = drivetrain_from_mapping(data)
    assert speed_factor_fractions(train)["last"] == -Fraction(23 * 19 * 21, 61 * 53 * 47)
    assert shaft_positions(train)["last"] == pytest.approx((3e-3 * (21 + 47) / 2, 0.192), rel=1e-14)
    assert dof_layout(train).shaft_of[-1] == "last"
