"""The packed kernel arrays against their dof layout: which dofs each element acts on, and their roles.

The expected numbers come from the seed paper's eq. (3), q = {q_1b1, q_1R1, q_1b2, q_2b1, q_2R1,
q_2b2, theta_out} with q_node = {x, y, theta}, and from the kinematics of a spur pair: the driven
shaft turns at -z1/z2 of the input speed.
"""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest

from cmsim.dynamics import _kernels as K
from cmsim.dynamics.dofs import BEARING_NODES, paper_layout
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.pack import curves_in_kernel_frame, pack_parameters, stack_padded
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


def test_the_mesh_group_has_a_leading_mesh_axis(paper, packed):
    p = packed.params
    assert p.mesh.ints.shape == (1, K.N_MESH_INT) and p.mesh.reals.shape == (1, K.N_MESH_REAL)
    assert p.mesh.curves.shape[0] == 1 and p.mesh.compliance.shape[0] == 1
    assert p.mesh.ints[0, K.I_SLOTS] == packed.slots and p.mesh.ints[0, K.I_Z1] == paper.gear1.teeth
    # the paper's mesh frame is the kernel's: line of centres along +y, the driver turning positively
    assert tuple(p.mesh.reals[0, [K.M_COS, K.M_SIN, K.M_HAND]]) == (1.0, 0.0, 1.0)
    assert packed.params.contact_work.shape == (K.contact_work_size(2 * packed.slots),)
    housing, diag = K.new_diagnostics(packed.params)
    assert housing.shape == (4, 2) and diag.shape == (1, K.N_MESH_DIAG + packed.slots)
    balls, caches = K.new_caches(packed.params, 3)
    assert caches.shape[:4] == (3, 1, 2, packed.slots)


def test_meshes_are_padded_to_the_largest_with_their_own_values_kept():
    a = np.arange(6.0).reshape(2, 3)
    b = -np.arange(4.0).reshape(4, 1)
    stacked = stack_padded([a, b])
    assert stacked.shape == (2, 4, 3)
    np.testing.assert_array_equal(stacked[0, :2], a)
    np.testing.assert_array_equal(stacked[1, :, :1], b)
    assert not stacked[0, 2:].any() and not stacked[1, :, 1:].any()


@pytest.mark.parametrize("angle_deg, hand", [(30.0, 1.0), (-115.0, 1.0), (0.0, -1.0), (60.0, -1.0)])
def test_a_mesh_frame_turns_and_mirrors_the_slot_vectors(packed, angle_deg, hand):
    """The mesh's frame at angle a from the kernel's, mirrored (x -> -x) for a driver turning negatively:
    each slot's normal and contact points are R(a) diag(hand, 1) times the table's, its lever arms
    hand times the table's (a moment changes sign under a mirror), at the same table angle."""
    p = copy.deepcopy(packed.params)
    cos, sin = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    p.mesh.reals[0, K.M_COS], p.mesh.reals[0, K.M_SIN], p.mesh.reals[0, K.M_HAND] = cos, sin, hand
    # the packer turns the curves once (the paper's are in the kernel's frame already)
    p.mesh.curves[0] = curves_in_kernel_frame(packed.params.mesh.curves[0], cos, sin, hand)
    # the driver's nominal rotation has the handedness' sign: the table angle hand s Phi stays Phi
    driver = p.mesh.dofs[0, K.MD_T1]
    p.roles.speed_factor[driver] *= hand
    _, plain = K.new_caches(packed.params, 1)
    _, turned = K.new_caches(p, 1)
    t = 0.0021
    K.mesh_terms(t, packed.params, plain[0])
    K.mesh_terms(t, p, turned[0])
    rot = np.array(
        [
            [math.cos(math.radians(angle_deg)), -math.sin(math.radians(angle_deg))],
            [math.sin(math.radians(angle_deg)), math.cos(math.radians(angle_deg))],
        ]
    )
    mirror = np.diag([hand, 1.0])
    valid = plain[0, 0, :, :, K.C_VALID] > 0
    assert valid.any()
    np.testing.assert_array_equal(turned[0, 0, :, :, K.C_VALID] > 0, valid)
    a, b = plain[0, 0][valid], turned[0, 0][valid]
    for cx, cy in ((K.C_NX, K.C_NY), (K.C_P1X, K.C_P1Y), (K.C_P2X, K.C_P2Y)):
        expected = (rot @ mirror @ np.stack([a[:, cx], a[:, cy]])).T
        np.testing.assert_allclose(np.stack([b[:, cx], b[:, cy]], axis=1), expected, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(b[:, K.C_R1], hand * a[:, K.C_R1])
    np.testing.assert_array_equal(b[:, K.C_R2], hand * a[:, K.C_R2])
    for col in (K.C_GAP, K.C_K, K.C_SHIFT, K.C_REFF):  # scalars of the contact: unchanged
        np.testing.assert_array_equal(b[:, col], a[:, col])


def test_the_paper_frame_leaves_the_curves_as_the_table_holds_them(packed):
    """The paper's mesh frame is the kernel's: the packed curves' vectors and levers are the table's."""
    table = np.swapaxes(packed.table.curves, 2, 3)
    curves = packed.params.mesh.curves[0, 0]
    for f in (K.F_NX, K.F_NY, K.F_P1X, K.F_P1Y, K.F_P2X, K.F_P2Y, K.F_R1, K.F_R2):
        np.testing.assert_array_equal(curves[..., f], table[..., f])


def test_a_two_stage_train_packs_its_own_elements():
    """The kernel arrays of the two-stage reducer against its file: each mesh's six gear dofs are its gears'
    nodes, each bearing row its node, the roles the exact tooth ratios (-23/61, +23 19 / (61 53)), the
    frames turned by each line of centres (90 deg: none) and mirrored where the driver turns negatively
    (stage 2's pinion on the mid shaft), the load opposing the output's positive rotation."""
    from cmsim.dynamics.trains import pack_drivetrain
    from cmsim.io.transmission_file import load_drivetrain

    train = load_drivetrain("scenarios/transmissions/two_stage.toml")
    layout = train.dof_layout()
    packed = pack_drivetrain(train, RunOptions(torque_nm=150.0, speed_rpm=1450.0, duration_s=0.01, positions=16))
    p = packed.params
    gears = {"m1": ("in_g", "mid_w"), "m2": ("mid_p", "out_w")}
    for row, (name, (a, b)) in enumerate(gears.items()):
        assert packed.meshes[row].name == name
        expected = [layout.index(node, c) for node in (a, b) for c in ("x", "y", "theta")]
        assert p.mesh.dofs[row].tolist() == expected
    assert [layout.names[i] for i in p.bearings.ints[:, K.BI_DOF]] == [f"{b.node}_x" for b in train.bearings]
    assert list(packed.bearing_nodes) == [b.name for b in train.bearings]
    mid, out = -23.0 / 61.0, 23.0 * 19.0 / (61.0 * 53.0)
    for i, name in enumerate(layout.names):
        shaft = layout.shaft_of[i]
        want = {"in": 1.0, "mid": mid, "out": out}[shaft] if name.endswith("_theta") else 0.0
        assert p.roles.speed_factor[i] == pytest.approx(want, rel=1e-15)
    assert p.mesh.reals[:, K.M_HAND].tolist() == [1.0, -1.0]
    assert p.mesh.reals[:, K.M_COS].tolist() == [1.0, 1.0] and p.mesh.reals[:, K.M_SIN].tolist() == [0.0, 0.0]
    assert p.roles.load_sign == -1.0 and p.linear.f_ext[p.roles.load_dof] == -150.0
    assert p.roles.input_dof == layout.index("in_b1", "theta") and layout.names[p.roles.load_dof] == "out_theta"
    assert packed.row.width == 2 * len(layout) + 2 * 6 + K.N_MESH_OUT * 2 + 4 + 1 + 1 + sum(
        m.slots for m in packed.meshes
    )
