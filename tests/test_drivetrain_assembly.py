"""M, C, K of a drivetrain assembled by dof index, against the seed's fixed assembly and a hand assembly."""

import tomllib

import numpy as np

from cmsim.drivetrain import paper_drivetrain
from cmsim.dynamics.assembly import assemble, assemble_drivetrain
from cmsim.io.transmission_file import load_drivetrain
from cmsim.transmission import paper_transmission

TWO_STAGE = "scenarios/transmissions/two_stage.toml"


def test_the_paper_train_assembles_to_the_seeds_matrices():
    fixed, by_element = assemble(paper_transmission()), assemble_drivetrain(paper_drivetrain())
    np.testing.assert_array_equal(by_element.mass, fixed.mass)
    np.testing.assert_array_equal(by_element.stiffness, fixed.stiffness)
    np.testing.assert_array_equal(by_element.damping, fixed.damping)


def _chain(springs, ground=0.0):
    """Stiffness matrix of springs in series between consecutive dofs, the first dof also grounded."""
    n = len(springs) + 1
    k = np.zeros((n, n))
    for i, s in enumerate(springs):
        k[i : i + 2, i : i + 2] += np.array([[s, -s], [-s, s]])
    k[0, 0] += ground
    return k


def test_the_two_stage_train_assembles_as_written_by_hand_from_its_file():
    """Each shaft's torsion and flexion chains, the drive's coupling to ground, the load's coupling to
    its inertia and the bearings' damping, read from the TOML file by the test itself."""
    data = tomllib.loads(open(TWO_STAGE).read())
    train = load_drivetrain(TWO_STAGE)
    layout = train.dof_layout()
    system = assemble_drivetrain(train)
    k, c = system.stiffness, system.damping
    drive = data["drive"]["coupling"]["torsion_stiffness_n_m_per_rad"]
    for shaft in data["shafts"]:
        nodes = [n["name"] for n in shaft["nodes"]]
        x = [layout.index(n, "x") for n in nodes]
        flexion = [s["flexion_stiffness_n_per_m"] for s in shaft["segments"]]
        np.testing.assert_array_equal(k[np.ix_(x, x)], _chain(flexion))
        theta = [layout.index(n, "theta") for n in nodes]
        torsion = [s["torsion_stiffness_n_m_per_rad"] for s in shaft["segments"]]
        expected = _chain(torsion, ground=drive if shaft["name"] == data["drive"]["shaft"] else 0.0)
        if shaft["name"] == data["load"]["shaft"]:
            end = nodes.index(data["load"]["node"])
            expected[end, end] += data["load"]["coupling"]["torsion_stiffness_n_m_per_rad"]
        np.testing.assert_array_equal(k[np.ix_(theta, theta)], expected)
    out = layout.index("out", "theta")
    load_node = layout.index(data["load"]["node"], "theta")
    assert k[out, load_node] == -data["load"]["coupling"]["torsion_stiffness_n_m_per_rad"]
    assert system.mass[out] == data["load"]["inertia_kg_m2"]
    for b in data["bearings"]:
        i = layout.index(b["node"], "y")
        assert np.isclose(c[i].sum(), b["damping_n_s_per_m"])  # the shaft dampers' rows sum to zero
    # no stiffness between shafts: the meshes are the only link (non-linear, in the kernel)
    shafts = np.array(layout.shaft_of)
    for a in set(shafts):
        for b in set(shafts) - {a}:
            assert not k[np.ix_(shafts == a, shafts == b)].any()
