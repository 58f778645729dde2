"""The packed kernel arrays against their dof layout: which dofs each element acts on, and their roles.

The expected numbers come from the seed paper's eq. (3), q = {q_1b1, q_1R1, q_1b2, q_2b1, q_2R1,
q_2b2, theta_out} with q_node = {x, y, theta}, and from the kinematics of a spur pair: the driven
shaft turns at -z1/z2 of the input speed.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cmsim.dynamics import _kernels as K
from cmsim.dynamics.dofs import BEARING_NODES, paper_layout
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.pack import pack_parameters
from cmsim.dynamics.simulate import output_row, prepare
from cmsim.geometry.pair import pair_geometry
from cmsim.stiffness.build import build_mesh_table

#: the seed's order: six nodes of (x, y, theta), then theta_out
PAPER_NODES = ("1b1", "1R1", "1b2", "2b1", "2R1", "2b2")


@pytest.fixture(scope="module")
def packed(paper):
    return prepare(paper, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.01))[0]


def test_sizes_follow_the_layout(paper, packed):
    layout = packed.layout
    n = len(layout.names)
    assert n == 19 == 3 * len(PAPER_NODES) + 1
    p = packed.params
    for array in (p.linear.minv, p.linear.f_ext, p.roles.speed_factor, p.roles.rotation):
        assert array.shape == (n,)
    assert p.linear.kc_pointer.shape == (n + 1,) and p.linear.c_pointer.shape == (n + 1,)
    assert p.linear.kc_index.max() < 2 * n and p.linear.c_index.max() < n
    assert p.bearings.ints.shape[0] == len(BEARING_NODES) == p.bearings.reals.shape[0] == p.bearings.slip.shape[0]
    assert p.mesh.dofs.shape == (1, 6)
    # output row: q and dq/dt, (fx, fy) per bearing, 5 mesh totals, 4 powers, energy, jump work, a force per slot
    assert packed.row.bearing == 2 * n
    assert packed.row.width == 2 * n + 2 * 4 + 5 + 4 + 1 + 1 + packed.slots == p.rows[K.R_WIDTH]
    assert len(output_row(packed, np.zeros(2 * n))) == packed.row.width


def test_each_element_acts_on_the_dofs_of_its_nodes(packed):
    layout = packed.layout
    seed_index = {
        f"{node}_{c}": 3 * k + i for k, node in enumerate(PAPER_NODES) for i, c in enumerate("x y theta".split())
    }
    seed_index["out_theta"] = 18
    assert {name: layout.names.index(name) for name in layout.names} == seed_index
    # the mesh: gear 1 on node 1R1 (dofs 3, 4, 5) drives gear 2 on node 2R1 (12, 13, 14)
    np.testing.assert_array_equal(packed.params.mesh.dofs[0], [3, 4, 5, 12, 13, 14])
    # each bearing's x dof (its y dof follows), in the order of the bearing rows
    np.testing.assert_array_equal(packed.params.bearings.ints[:, K.BI_DOF], [0, 6, 9, 15])
    assert packed.bearing_nodes == ("1b1", "1b2", "2b1", "2b2")
    assert [layout.index(node, "x") for node in packed.bearing_nodes] == [0, 6, 9, 15]
    # the input coupling on the first bearing node's rotation, the load torque on theta_out
    assert packed.params.roles.input_dof == 2 and packed.params.roles.load_dof == 18
    assert packed.params.linear.f_ext[18] == 100.0 and np.count_nonzero(packed.params.linear.f_ext) == 1


def test_roles_speed_factors_and_rotation_mask(paper, packed):
    roles = packed.params.roles
    rotation = np.zeros(19, bool)
    rotation[[2, 5, 8, 11, 14, 17, 18]] = True
    np.testing.assert_array_equal(roles.rotation, rotation)
    np.testing.assert_array_equal(packed.layout.lateral, ~rotation)
    ratio = paper.gear1.teeth / paper.gear2.teeth
    expected = np.zeros(19)
    expected[[2, 5, 8]] = 1.0  # the input shaft
    expected[[11, 14, 17, 18]] = -ratio  # the driven shaft and the load inertia turn the other way
    np.testing.assert_array_equal(roles.speed_factor, expected)
    assert packed.layout.shaft_of == ("1",) * 9 + ("2",) * 10


def test_the_packer_takes_its_roles_from_the_layout_it_is_given(paper):
    """A layout whose driven shaft turns at -0.8 of the input: the packed speed factors and the cage
    speeds of the driven shaft's bearings follow it (cage speed = FTF x shaft speed)."""
    options = RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.01, positions=32)
    table = build_mesh_table(paper, 100.0, positions=32)
    pair = pair_geometry(paper)
    plain = pack_parameters(paper, table, options, 0, pair)
    base = paper_layout(paper)
    factor = np.where(base.speed_factor < 0.0, -0.8, base.speed_factor)
    layout = dataclasses.replace(base, speed_factor=factor)
    other = pack_parameters(paper, table, options, 0, pair, layout=layout)
    np.testing.assert_array_equal(other.params.roles.speed_factor, factor)
    cage_plain = plain.params.bearings.reals[:, K.BR_CAGE_SPEED]
    cage_other = other.params.bearings.reals[:, K.BR_CAGE_SPEED]
    np.testing.assert_array_equal(cage_other[:2], cage_plain[:2])  # shaft 1: as before
    np.testing.assert_allclose(cage_other[2:], 0.8 * cage_plain[2:], rtol=1e-14)  # shaft 2 turned at -1 before
