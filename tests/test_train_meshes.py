"""Each mesh of a train through the contact analysis: ISO 6336-1 stiffness and `cmsim mesh --mesh`."""

import json

import pytest
from cli_helpers import cmsim
from test_contact_literature import iso6336_stiffness

from cmsim.contact import ContactModel
from cmsim.geometry import pair_geometry
from cmsim.io.mesh_tables import mesh_table
from cmsim.io.transmission_file import load_drivetrain
from cmsim.stiffness import single_pair_stiffness

TWO_STAGE = "scenarios/transmissions/two_stage.toml"


@pytest.mark.parametrize("mesh", ["m1", "m2"])
def test_each_stage_of_the_two_stage_train_lies_in_the_iso6336_band(mesh):
    """The stage's single and mesh stiffness against ISO 6336-1 method B (as the paper's pair is), at a
    torque whose load per face width exceeds 100 N/mm (where c' applies without its low-load factor);
    stage 1 carries double contact over the pitch point there (single pair: the pitch pair alone)."""
    pair = load_drivetrain(TWO_STAGE).mesh_pair(mesh)
    g1, g2 = pair.gear1, pair.gear2
    torque = 150.0
    assert torque / g1.pitch_radius_m / (g1.face_width_m * 1e3) > 100.0
    table, _ = mesh_table(pair, torque)
    sharp = pair_geometry(pair).contact_ratio_sharp_tips
    c_single, c_mesh = iso6336_stiffness(g1.teeth, g2.teeth, 0, 0, 1.25, 20, sharp, g1.face_width_m * 1e3)
    assert table.mesh_stiffness_mean_n_per_m == pytest.approx(c_mesh, rel=0.25)
    assert single_pair_stiffness(ContactModel(pair), torque) == pytest.approx(c_single, rel=0.25)


@pytest.mark.slow
def test_cli_mesh_of_a_named_mesh_and_refusals():
    out = cmsim("mesh", "--transmission", TWO_STAGE, "--mesh", "m2", "--torque-nm", "150", "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["torque_nm"] == 150.0
    for args, word in (
        (("--transmission", TWO_STAGE), "'m1', 'm2'"),
        (("--transmission", TWO_STAGE, "--mesh", "m3"), "not a mesh"),
        (("--mesh", "stage2"), "allowed: 'm1'"),
    ):
        bad = cmsim("mesh", *args, "--torque-nm", "100")
        assert bad.returncode == 2 and word in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
