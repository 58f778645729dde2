"""Modal analysis of the linearised drivetrain against closed forms, and ``cmsim modes``.

Literature tier: a two-inertia torsional system (the mesh between two gears
whose other connections are made negligible) against
f = sqrt(k (1/I1' + 1/I2')) / (2 pi) with I' = I / r_b^2; a bearing node on
its Hertzian balls against sqrt(k / m) / (2 pi) with k the derivative of
sum_j K delta_j^1.5 n_j at the static deflection under the node's load.
"""

import dataclasses
import json
import math

import numpy as np
import pytest
from scipy.optimize import fsolve

from cmsim.cli import run
from cmsim.dynamics import _kernels as K
from cmsim.dynamics.dofs import dof
from cmsim.dynamics.modes import modal_analysis
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.simulate import prepare
from cmsim.geometry import pair_geometry
from cmsim.nodes import BEARING_NODES

#: the heavy nodes of the isolated systems: their translations stand still at the frequencies tested [kg]
HEAVY_KG = 1e6


def _options(torque_nm):
    return RunOptions(torque_nm=torque_nm, speed_rpm=1000.0, duration_s=0.01, positions=32)


def two_inertia_transmission(paper):
    """The paper's transmission made into two inertias on the mesh.

    - Gears of 1e6 kg: their centres stand still at the torsional frequency
      (the lateral modes lie below 10 Hz), so only the rotations move the mesh.
    - Shaft segments of 1e9 N m/rad in torsion with bearing nodes of
      2.6e-3 kg m^2 (their element frequency just under the 100 kHz the model
      accepts): each shaft turns as one body of inertia I_gear + 2 I_node.
    - Couplings of 1e3 N m/rad (the least allowed) and an output inertia of
      1e3 kg m^2: each shaft is held to ground by about 1e3 N m/rad, against
      k r_b^2 of about 2e6 N m/rad of the mesh.
    - Gear inertias of 0.4 kg m^2, face width 25.4 mm and Young's modulus
      700 GPa (a stiffer mesh): the ground springs shift the frequency by less
      than 0.01 %.
    """
    gear = dataclasses.replace(
        paper.gear1, mass_kg=HEAVY_KG, inertia_kg_m2=0.4, face_width_m=25.4e-3, youngs_modulus_pa=700e9
    )
    bearings = {k: dataclasses.replace(b, node_inertia_kg_m2=2.6e-3) for k, b in paper.bearings.items()}
    shafts = {k: dataclasses.replace(s, torsion_stiffness_n_m_per_rad=1e9) for k, s in paper.shafts.items()}
    coupling = dataclasses.replace(paper.input_coupling, torsion_stiffness_n_m_per_rad=1e3)
    return dataclasses.replace(
        paper,
        gear1=gear,
        gear2=gear,
        bearings=bearings,
        shafts=shafts,
        input_coupling=coupling,
        output_coupling=coupling,
        output_inertia_kg_m2=1e3,
    )


@pytest.mark.parametrize("which", ["mean", "min", "max"])
def test_two_inertia_torsional_frequency(paper, which):
    """The mesh mode of two shafts on the mesh equals sqrt(k (1/I1' + 1/I2')) / (2 pi) within 0.1 %.

    Built: :func:`two_inertia_transmission` (two torsionally rigid shafts,
    each of inertia I = I_gear + I_b1 + I_b2, coupled by the mesh only) at
    1 N m, where the couplings' static twist (1e-3 rad) leaves the contacts
    as a stiff coupling would; I' = I / r_b^2, k the mesh stiffness of the
    system analysed (averaged over the cycle, or its least or greatest).
    """
    t = two_inertia_transmission(paper)
    result = modal_analysis(t, 1.0, mesh_stiffness=which, options=_options(1.0), cycle_positions=16)
    pair = pair_geometry(t)
    shaft_inertia = {
        shaft: gear.inertia_kg_m2 + sum(t.bearings[f"{shaft}b{i}"].node_inertia_kg_m2 for i in (1, 2))
        for shaft, gear in (("1", t.gear1), ("2", t.gear2))
    }
    reduced1 = shaft_inertia["1"] / pair.tooth1.base_radius_m**2
    reduced2 = shaft_inertia["2"] / pair.tooth2.base_radius_m**2
    k = result.mesh_stiffness_n_per_m
    expected = math.sqrt(k * (1.0 / reduced1 + 1.0 / reduced2)) / (2.0 * math.pi)
    assert result.mesh_mode_hz == pytest.approx(expected, rel=1e-3)
    assert result.mesh_mode.mesh_energy_share > 0.99
    assert result.rigid_body_modes == 0
    low, mean, high = result.mesh_stiffness_range_n_per_m
    assert low < mean < high and k == {"mean": mean, "min": low, "max": high}[which]


def test_bearing_node_on_its_hertz_tangent_stiffness(paper):
    """The two modes of bearing node 1b2 equal sqrt(eig(K_t + k_s) / m) / (2 pi) within 0.01 %, and their
    damping ratios c / (2 m omega).

    Built: the paper's transmission with gears of 1e6 kg (they stand still)
    and shaft segments of 1e6 N/m in flexion (the least allowed), at 10 N m,
    at the start of a run (one position of the mesh cycle). Node 1b2 is then
    one mass m on its balls and on the shaft segment k_s to a fixed gear.
    Closed form: the node's load is the shaft segment's pull
    k_s (u_gear - u_node); the static deflection u solves
    sum_j K delta_j^1.5 n_j = load, delta_j = u . n_j - play, n_j the ball
    directions at t = 0 (the cage phase of the run, ball spacing 2 pi / Z);
    K_t = sum_j 1.5 K delta_j^0.5 n_j n_j^T over the loaded balls.
    """
    gear = dataclasses.replace(paper.gear1, mass_kg=HEAVY_KG)
    shafts = {k: dataclasses.replace(s, flexion_stiffness_n_per_m=1e6) for k, s in paper.shafts.items()}
    t = dataclasses.replace(paper, gear1=gear, gear2=gear, shafts=shafts)
    options = _options(10.0)
    result = modal_analysis(t, 10.0, options=options, cycle_positions=1)
    q = result.cycle.equilibria[0]
    node, gear_node = "1b2", "1R1"
    brg = t.bearings[node]
    k_s = t.shafts["1R1_1b2"].flexion_stiffness_n_per_m
    ix, gx = dof(node, "x"), dof(gear_node, "x")
    load = k_s * (q[gx : gx + 2] - q[ix : ix + 2])
    packed, _, _ = prepare(t, options)
    phase = packed.params.bearings.reals[BEARING_NODES.index(node), K.BR_CAGE_PHASE]
    psi = phase + 2.0 * math.pi * np.arange(brg.balls) / brg.balls
    n = np.stack([np.cos(psi), np.sin(psi)], axis=1)
    play, k_h = brg.radial_play_m, brg.contact_stiffness_n_per_m1_5

    def balls(u):
        delta = np.clip(n @ u - play, 0.0, None)
        return (k_h * delta**1.5) @ n - load

    u = fsolve(balls, load / np.linalg.norm(load) * 2.0 * play, xtol=1e-12)
    assert u == pytest.approx(q[ix : ix + 2], rel=1e-6, abs=1e-12)
    delta = n @ u - play
    on = delta > 0
    tangent = (1.5 * k_h * np.sqrt(delta[on]))[:, None, None] * np.einsum("ji,jk->jik", n[on], n[on])
    k_total = tangent.sum(axis=0) + k_s * np.eye(2)
    expected = np.sqrt(np.linalg.eigvalsh(k_total) / brg.node_mass_kg) / (2.0 * math.pi)
    by_node = sorted(
        result.modes,
        key=lambda m: m.kinetic_energy_share[f"{node}_x"] + m.kinetic_energy_share[f"{node}_y"],
        reverse=True,
    )[:2]
    for m in by_node:
        assert m.kinetic_energy_share[f"{node}_x"] + m.kinetic_energy_share[f"{node}_y"] > 0.99
    by_node.sort(key=lambda m: m.frequency_hz)
    assert [m.frequency_hz for m in by_node] == pytest.approx(expected, rel=1e-4)
    # the node's dampers (bearing to the housing, shaft segment to the fixed gear) act alike in x and y:
    # each mode's damping ratio is c / (2 m omega)
    c = brg.damping_n_s_per_m + t.shafts["1R1_1b2"].flexion_damping_n_s_per_m
    for m, f in zip(by_node, expected, strict=True):
        assert m.damping_ratio == pytest.approx(c / (2.0 * brg.node_mass_kg * 2.0 * math.pi * f), rel=1e-3)


def test_paper_modes_and_mesh_mode_above_the_two_inertia_formula(paper):
    """The paper's transmission at 100 N m: no rigid-body mode (the couplings and bearings hold every dof),
    light damping, and a mesh mode above the two-inertia formula with the same mesh stiffness (the shafts
    and couplings hold each gear to ground)."""
    result = modal_analysis(paper, 100.0, options=_options(100.0), cycle_positions=32)
    assert result.rigid_body_modes == 0 and len(result.modes) == 19
    freqs = [m.frequency_hz for m in result.modes]
    assert freqs == sorted(freqs)
    assert all(0.0 < m.damping_ratio < 0.3 for m in result.modes)
    pair = pair_geometry(paper)
    gears = ((paper.gear1, pair.tooth1), (paper.gear2, pair.tooth2))
    reduced = [g.inertia_kg_m2 / tooth.base_radius_m**2 for g, tooth in gears]
    two_inertia = math.sqrt(result.mesh_stiffness_n_per_m * sum(1.0 / i for i in reduced)) / (2.0 * math.pi)
    assert result.mesh_mode_hz > two_inertia
    for m in result.modes:
        assert max(abs(c) for c in m.shape.values()) == pytest.approx(1.0)
        assert sum(m.kinetic_energy_share.values()) == pytest.approx(1.0)


def test_cli_modes_json_plot_and_bad_speed_range(tmp_path, capsys):
    png = tmp_path / "modes.png"
    assert run(["modes", "--torque-nm", "50", "--json", "--plot", str(png)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"modes", "mesh_mode_hz", "torque_nm", "mesh_stiffness_n_per_m"} <= set(data)
    assert data["torque_nm"] == 50.0
    for mode in data["modes"]:
        assert set(mode) == {"frequency_hz", "damping_ratio", "mesh_energy_share", "shape"}
        assert len(mode["shape"]) == 19
    best = max(data["modes"], key=lambda m: m["mesh_energy_share"])
    assert data["mesh_mode_hz"] == best["frequency_hz"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    campbell = tmp_path / "campbell.png"
    assert run(["modes", "--campbell", "--speed-rpm", "500:12000", "--plot", str(campbell)]) == 0
    assert campbell.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    capsys.readouterr()
    for bad in ("6000:500", "500:500", "-100:500", "fast", "1:2:3", "nan:5"):
        assert run(["modes", "--campbell", "--speed-rpm", bad, "--plot", str(tmp_path / "c.png")]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--speed-rpm" in err
    assert run(["modes", "--speed-rpm", "500:1000"]) == 2
    assert run(["modes", "--campbell", "--speed-rpm", "500:1000"]) == 2
    assert run(["modes", "--torque-nm", "-5"]) == 2
