"""Modal analysis of trains of several meshes (the two-stage reducer, the idler train) and ``cmsim modes`` on them.

The expected numbers are written here from the transmission files and laws
from outside the code:

- the common period of the meshes from the tooth counts (gear mesh frequency
  z x shaft speed; shaft speeds from the tooth ratios, Shigley, Mechanical
  Engineering Design, 7th ed., section 13-13);
- the natural frequencies and per-mesh strain energies of the torsional chain
  of the rotations, its eigenproblem written from the file (Geradin & Rixen,
  Mechanical Vibrations, 3rd ed., section 2.3);
- each mesh's stiffness along its line of action from its own table's tangent
  samples, averaged over its period;
- the additivity of the mesh forces: the meshes' strain energies add up to
  that of the gear dofs' block.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import scipy.linalg
from train_helpers import (
    IDLER,
    POSITIONS,
    SPEED_RPM,
    TORQUE_NM,
    TWO_STAGE,
    gears_of,
    tangent_mesh_stiffness,
    torsional_chain,
    train_data,
)

from cmsim.cli import run
from cmsim.dynamics.modes import cycle_span, linear_modes, modal_analysis
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.simulate import prepare
from cmsim.errors import InputError
from cmsim.faults.gear import RootCrack
from cmsim.io.transmission_file import load_drivetrain


def _options(**kw) -> RunOptions:
    base = {"torque_nm": TORQUE_NM, "speed_rpm": SPEED_RPM, "duration_s": 0.01, "positions": POSITIONS}
    return RunOptions(**{**base, "friction": 0.0, **kw})


@pytest.fixture(scope="module")
def two_stage():
    return load_drivetrain(TWO_STAGE)


@pytest.fixture(scope="module")
def two_stage_modes(two_stage):
    return modal_analysis(two_stage, TORQUE_NM, options=_options(), cycle_positions=POSITIONS)


def test_the_common_period_is_a_turn_of_the_mid_shaft_and_one_mesh_period_of_the_idler_train():
    """Two-stage: the meshes' frequencies 23 f_in and 23 x 19 / 61 f_in have their common period in one
    turn of the mid shaft, 61 / (23 f_in), holding 61 and 19 mesh periods. Idler: both meshes run at
    the input gear's z f_in, so one mesh period, 1 / (z f_in). Beyond ``max_cycles`` periods of a mesh: one turn
    of the slowest shaft carrying a gear."""
    f_in = SPEED_RPM / 60.0
    g = gears_of(train_data(TWO_STAGE))
    packed, _, _ = prepare(load_drivetrain(TWO_STAGE), _options())
    span, cycles = cycle_span(packed)
    assert span == pytest.approx(g["w1"]["teeth"] / (g["p1"]["teeth"] * f_in), rel=1e-12)
    assert cycles.tolist() == [g["w1"]["teeth"], g["p2"]["teeth"]]
    # a common period of more than 60 periods of a mesh falls back to one turn of the slowest shaft (the
    # output's, s = (23 / 61)(19 / 53)): z_w2 = 53 periods of stage 2, 53 x 61 / 19 of stage 1
    s_out = g["p1"]["teeth"] / g["w1"]["teeth"] * g["p2"]["teeth"] / g["w2"]["teeth"]
    span, cycles = cycle_span(packed, max_cycles=60)
    assert span == pytest.approx(1.0 / (s_out * f_in), rel=1e-12)
    np.testing.assert_allclose(
        cycles, [g["w2"]["teeth"] * g["w1"]["teeth"] / g["p2"]["teeth"], g["w2"]["teeth"]], rtol=1e-12
    )
    idler = train_data(IDLER)
    first = gears_of(idler)[idler["meshes"][0]["driver"]]
    packed, _, _ = prepare(load_drivetrain(IDLER), _options())
    span, cycles = cycle_span(packed)
    assert span == pytest.approx(1.0 / (first["teeth"] * f_in), rel=1e-12)
    assert cycles.tolist() == [1.0, 1.0]


def test_torsional_limit_of_the_two_stage_modes_matches_the_chain_from_the_file(two_stage, two_stage_modes):
    """The analysis' system with the lateral dofs removed (its mass and mean stiffness on the rotations
    only) has the natural frequencies of the torsional chain written from the file within 0.5 %; each
    mesh's own tangent restricted to the rotations gives each mode's share of that mesh's strain energy
    as the chain's k_m (v_m . phi)^2 / phi^T K phi within 0.01, and each mesh's mesh mode at the chain's.

    The chain's mesh stiffnesses are each table's tangent samples averaged over its period
    (:func:`tangent_mesh_stiffness`); the 32 positions over one turn of the mid shaft see each mesh at
    each of its 32 table samples once (61 and 19 prime to 32).
    """
    data = train_data(TWO_STAGE)
    result = two_stage_modes
    rot = np.array([i for i, name in enumerate(result.dof_names) if name.endswith("_theta")])
    mass = result.mass[rot]
    block = result.stiffness[np.ix_(rot, rot)]
    own = result.cycle.mesh_tangents_by_mesh.mean(axis=0)[:, rot][:, :, rot]
    restricted, _ = linear_modes(
        mass,
        result.damping[np.ix_(rot, rot)],
        block,
        own.sum(axis=0),
        tuple(result.dof_names[i] for i in rot),
        mesh_matrices=dict(zip(result.cycle.mesh_names, own, strict=True)),
    )
    packed, _, _ = prepare(two_stage, _options())
    k_mesh = {m.name: tangent_mesh_stiffness(m.table) for m in packed.meshes}
    names, inertia, k, per_mesh = torsional_chain(data, two_stage, k_mesh)
    # each mesh's own tangent on the rotations is k v v^T, v = r_b on its two gears from the file (rank one,
    # nothing on the other rotations) to 1e-3 of its largest term (the lever arms of the contacts are the base
    # radii to about 4e-4), with k the table's tangent within 2 %
    # (measured: m1 0.1 %, m2 1.4 % below: the kernel's mesh 2 at its equilibrium, as the frequencies
    # of the chain test in test_train_dynamics see it)
    fitted = {}
    for j, name in enumerate(result.cycle.mesh_names):
        shape = per_mesh[name] / k_mesh[name]
        fit = float(np.sum(own[j] * shape) / np.sum(shape * shape))
        np.testing.assert_allclose(own[j], fit * shape, rtol=0, atol=1e-3 * np.abs(own[j]).max())
        assert fit == pytest.approx(k_mesh[name], rel=2e-2)
        fitted[name] = fit
    assert [result.dof_names[i] for i in rot] == [f"{n}_theta" for n in names[:-1]] + ["out_theta"]
    np.testing.assert_allclose(mass, inertia, rtol=1e-12)
    w2, phi = scipy.linalg.eigh(k, np.diag(inertia))
    chain_hz = np.sqrt(w2) / (2.0 * math.pi)
    np.testing.assert_allclose([m.frequency_hz for m in restricted], chain_hz, rtol=5e-3)
    # the shares against the chain of the kernel's own mesh stiffnesses (the two upper mesh modes lie 10 %
    # apart, so their shares follow a 1.4 % change of k_m2 by about 0.01)
    _, _, k, per_mesh = torsional_chain(data, two_stage, fitted)
    w2, phi = scipy.linalg.eigh(k, np.diag(inertia))
    chain_hz = np.sqrt(w2) / (2.0 * math.pi)
    for name, km in per_mesh.items():
        chain_share = np.einsum("ij,ik,kj->j", phi, km, phi) / np.einsum("ij,ik,kj->j", phi, k, phi)
        shares = np.array([m.mesh_energy_shares[name] for m in restricted])
        np.testing.assert_allclose(shares, chain_share, atol=1e-3)
        best = max(restricted, key=lambda m, n=name: m.mesh_energy_shares[n])
        assert best.frequency_hz == pytest.approx(chain_hz[int(np.argmax(chain_share))], rel=1e-3)


def test_each_mesh_mode_carries_its_mesh_and_moves_itsgears_of(two_stage_modes):
    """In the full two-stage system, each mesh's mesh mode holds more than half of that mesh's strain
    energy and more than any other mode, most of its kinetic energy (> 60 %) is in the dofs of that
    mesh's two gear nodes, and the meshes' shares of every mode add up to the share of the gear dofs'
    block (the mesh forces add) within 1e-6."""
    data = train_data(TWO_STAGE)
    g = gears_of(data)
    result = two_stage_modes
    assert result.rigid_body_modes == 0 and len(result.modes) == len(result.dof_names)
    for m in data["meshes"]:
        mode = result.mesh_mode_of(m["name"])
        assert result.mesh_modes_hz[m["name"]] == mode.frequency_hz
        share = mode.mesh_energy_shares[m["name"]]
        assert share > 0.5
        assert all(other.mesh_energy_shares[m["name"]] < share for other in result.modes if other is not mode)
        nodes = (g[m["driver"]]["node"], g[m["driven"]]["node"])
        on_gears = sum(e for dof, e in mode.kinetic_energy_share.items() if dof.rsplit("_", 1)[0] in nodes)
        assert on_gears > 0.6
    for mode in result.modes:
        assert sum(mode.mesh_energy_shares.values()) == pytest.approx(mode.mesh_energy_share, abs=1e-6)
    assert result.mesh_modes_hz["m1"] != result.mesh_modes_hz["m2"]


def test_a_train_with_a_gear_fault_is_refused(two_stage):
    """The modes are those of the healthy train: a crack on a gear is refused, naming the options."""
    options = _options(gear_faults=(RootCrack(gear="p1", tooth=0, depth_m=1e-3),))
    with pytest.raises(InputError) as err:
        modal_analysis(two_stage, TORQUE_NM, options=options)
    assert err.value.field == "options" and "faults" in str(err.value)


def test_cli_modes_of_a_train_text_json_plot_and_campbell(tmp_path, capsys):
    """``cmsim modes --transmission two_stage.toml``: a share column per mesh and each mesh's mesh mode;
    --json with the per-mesh keys; --plot and --campbell write PNGs; a bad speed range exits 2."""
    args = ["modes", "--transmission", str(TWO_STAGE), "--torque-nm", str(TORQUE_NM)]
    assert run(args) == 0
    text = capsys.readouterr().out
    header = next(line for line in text.splitlines() if line.strip().startswith("mode"))
    assert header.split()[4:6] == ["m1", "m2"]
    assert "mesh mode of m1:" in text and "mesh mode of m2:" in text
    png = tmp_path / "modes.png"
    assert run([*args, "--json", "--plot", str(png)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["meshes"]) == {"m1", "m2"}
    for name, mesh in data["meshes"].items():
        assert set(mesh) == {
            "mesh_mode_hz",
            "mesh_stiffness_n_per_m",
            "mesh_stiffness_cycle_n_per_m",
            "gmf_order",
            "cycles",
        }
        shares = data["mesh_energy_shares"][name]
        assert len(shares) == len(data["modes"])
        best = data["modes"][int(np.argmax(shares))]
        assert mesh["mesh_mode_hz"] == best["frequency_hz"]
    g = gears_of(train_data(TWO_STAGE))
    assert data["meshes"]["m1"]["gmf_order"] == pytest.approx(g["p1"]["teeth"], rel=1e-12)
    assert data["meshes"]["m2"]["gmf_order"] == pytest.approx(
        g["p2"]["teeth"] * g["p1"]["teeth"] / g["w1"]["teeth"], rel=1e-12
    )
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    campbell = tmp_path / "campbell.png"
    assert run([*args, "--campbell", "--speed-rpm", "500:8000", "--plot", str(campbell)]) == 0
    assert campbell.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    capsys.readouterr()
    assert run([*args, "--campbell", "--speed-rpm", "8000:500", "--plot", str(campbell)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--speed-rpm" in err
    # a load beyond the contact law of the train's meshes is refused before any table is built
    assert run(["modes", "--transmission", str(TWO_STAGE), "--torque-nm", "1e5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("cmsim: error: --torque-nm: ") and "mesh 'm1'" in err


def test_campbell_lines_of_a_train_are_each_mesh_gmf_harmonics_and_the_shaft_speeds(two_stage):
    """Per rpm of the input: mesh m1's h-th harmonic h z_p1 / 60, m2's h z_p2 (z_p1 / z_w1) / 60, the shafts
    1 / 60, (z_p1 / z_w1) / 60 and (z_p1 / z_w1)(z_p2 / z_w2) / 60 [Hz/rpm]."""
    from cmsim.dynamics.modes import campbell_excitations

    g = gears_of(train_data(TWO_STAGE))
    mid = g["p1"]["teeth"] / g["w1"]["teeth"]
    out = mid * g["p2"]["teeth"] / g["w2"]["teeth"]
    lines = campbell_excitations(two_stage, harmonics=3)
    expected = {f"m1 {h}x GMF": h * g["p1"]["teeth"] / 60.0 for h in (1, 2, 3)}
    expected |= {f"m2 {h}x GMF": h * g["p2"]["teeth"] * mid / 60.0 for h in (1, 2, 3)}
    expected |= {"shaft in (1x)": 1 / 60.0, "shaft mid (1x)": mid / 60.0, "shaft out (1x)": out / 60.0}
    assert set(lines) == set(expected)
    for label, value in expected.items():
        assert lines[label] == pytest.approx(value, rel=1e-12), label
