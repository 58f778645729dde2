"""Physics of multi-mesh drivetrains in the kernel: the two-stage reducer and the idler train.

Every expected number is written here from the transmission files (tooth
counts, modules, the pressure angle, lines of centres, inertias, shaft and
coupling stiffnesses) and a law from outside the code:

- the torque on each stage from the tooth ratios (power through a train,
  Shigley, Mechanical Engineering Design, 7th ed., section 13-13) and the
  normal force of an involute mesh F = T / r_b, r_b = m z cos(alpha) / 2
  (Shigley, section 13-5);
- the gear-mesh frequency z x shaft speed;
- the static balance of forces and moments of each shaft (Newton-Euler);
- the energy balance of the run (Goldstein, Classical Mechanics, section 2.7);
- the natural frequencies of a torsional chain from its own eigenproblem
  (Geradin & Rixen, Mechanical Vibrations, 3rd ed., section 2.3).

The sign conventions are those of the global frame (x, y as the files give
the lines of centres, rotations counter-clockwise positive): the line of action
of a mesh, from the driver into the driven gear, is
n = sigma cos(alpha) (z x c) + sin(alpha) c, c the unit line of centres and
sigma the sense of the driver's rotation (the driver's flank at the pitch point
moves along sigma (z x c) and pushes the driven gear that way and apart).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from train_helpers import (
    ALPHA,
    IDLER,
    POSITIONS,
    ROOT,
    SPEED_RPM,
    TORQUE_NM,
    TWO_STAGE,
    base_radius_m,
    gears_of,
    tangent_mesh_stiffness,
    torsional_chain,
    train_data,
)

from cmsim.dynamics.energy import energy_balance
from cmsim.dynamics.equilibrium import linearized_stiffness, static_equilibrium
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.simulate import output_row, prepare, simulate
from cmsim.io.transmission_file import load_drivetrain
from cmsim.transmission import paper_transmission

PAPER_TOML = ROOT / "cmsim" / "presets" / "paper.toml"


def _options(**kw) -> RunOptions:
    base = {"torque_nm": TORQUE_NM, "speed_rpm": SPEED_RPM, "duration_s": 0.4, "positions": POSITIONS}
    return RunOptions(**{**base, **kw})


def _mean(record, name: str) -> float:
    return float(np.mean(record[name].astype(float)))


@pytest.fixture(scope="module")
def two_stage():
    return load_drivetrain(TWO_STAGE)


@pytest.fixture(scope="module")
def frictionless(two_stage):
    options = _options(friction=0.0)
    return simulate(two_stage, options), options


@pytest.fixture(scope="module")
def with_friction(two_stage):
    options = _options(friction=0.05, duration_s=0.2)
    return simulate(two_stage, options), options


# ---------------------------------------------------------------------------
# 1. mean mesh forces: the stage torques over the base radii
# ---------------------------------------------------------------------------


def test_frictionless_mean_mesh_force_of_each_stage_is_its_torque_over_its_base_radius(frictionless):
    """T_p2 = T_load z_p2 / z_w2, T_p1 = T_p2 z_p1 / z_w1 (no losses); F_k = T_driver / r_b,driver
    within 0.5 %; the reverse flanks carry nothing and the squeeze film averages out."""
    record, _ = frictionless
    g = gears_of(train_data(TWO_STAGE))
    t_p2 = TORQUE_NM * g["p2"]["teeth"] / g["w2"]["teeth"]
    t_p1 = t_p2 * g["p1"]["teeth"] / g["w1"]["teeth"]
    assert _mean(record, "m1_force_n") == pytest.approx(t_p1 / base_radius_m(g["p1"]), rel=5e-3)
    assert _mean(record, "m2_force_n") == pytest.approx(t_p2 / base_radius_m(g["p2"]), rel=5e-3)
    # the same through the wheels: F_k r_b,driven is the torque the driven shaft passes on
    assert _mean(record, "m2_force_n") * base_radius_m(g["w2"]) == pytest.approx(TORQUE_NM, rel=5e-3)
    assert _mean(record, "input_torque_nm") == pytest.approx(t_p1, rel=5e-3)
    for mesh in ("m1", "m2"):
        assert np.all(record[f"{mesh}_force_reverse_n"] == 0.0)
        assert abs(_mean(record, f"{mesh}_squeeze_force_n")) < 1e-3 * _mean(record, f"{mesh}_force_n")


def test_with_friction_each_shaft_passes_on_its_torque_less_the_friction_moments(with_friction):
    """With mesh friction 0.05, going from the load back to the drive, each mean moment balance
    (the moment of a mesh on a gear is -h F r_b plus the friction channel, h = +1 where the driver
    turns positively; the mid shaft turns negatively, so h = +1 on m1 and -1 on m2):
    output shaft T_load = F_2 r_b,w2 + tau_driven,2; mid shaft F_1 r_b,w1 - tau_driven,1 =
    F_2 r_b,p2 + tau_driver,2; input shaft T_in = F_1 r_b,p1 - tau_driver,1; each within 0.5 %.
    The friction takes a real part of the torque (more than the tolerance on the input)."""
    record, _ = with_friction
    g = gears_of(train_data(TWO_STAGE))
    f1, f2 = _mean(record, "m1_force_n"), _mean(record, "m2_force_n")
    tau_r1, tau_d1 = _mean(record, "m1_friction_torque_driver_nm"), _mean(record, "m1_friction_torque_driven_nm")
    tau_r2, tau_d2 = _mean(record, "m2_friction_torque_driver_nm"), _mean(record, "m2_friction_torque_driven_nm")
    # output shaft: the load on it
    assert f2 * base_radius_m(g["w2"]) + tau_d2 == pytest.approx(TORQUE_NM, rel=5e-3)
    # mid shaft: what m1 gives the wheel is what the pinion gives m2
    t_mid = f2 * base_radius_m(g["p2"]) + tau_r2
    assert f1 * base_radius_m(g["w1"]) - tau_d1 == pytest.approx(t_mid, rel=5e-3)
    # input shaft: the coupling's torque
    t_in = f1 * base_radius_m(g["p1"]) - tau_r1
    assert _mean(record, "input_torque_nm") == pytest.approx(t_in, rel=5e-3)
    # losses: the input torque exceeds the lossless T_load z_p1 z_p2 / (z_w1 z_w2) by more than 0.5 %
    lossless = TORQUE_NM * g["p1"]["teeth"] * g["p2"]["teeth"] / (g["w1"]["teeth"] * g["w2"]["teeth"])
    assert _mean(record, "input_torque_nm") > 1.005 * lossless


# ---------------------------------------------------------------------------
# 2. the gear-mesh frequencies in the bearing forces of the shafts each mesh joins
# ---------------------------------------------------------------------------


def _spectrum(record, bearing: str) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies [Hz] and the amplitude of the bearing's force vector, sqrt(|X|^2 + |Y|^2) (Hann window)."""
    fs = record.sample_rate_hz
    amp = 0.0
    for axis in ("x", "y"):
        v = record[f"bearing_{bearing}_force_{axis}_n"].astype(float)
        v = (v - v.mean()) * np.hanning(v.size)
        amp = amp + np.abs(np.fft.rfft(v)) ** 2
    return np.fft.rfftfreq(v.size, 1.0 / fs), np.sqrt(amp)


@pytest.mark.parametrize(
    ("mesh", "pinion", "bearings"),
    [
        ("m1", "p1", ("in_b1", "in_b2", "mid_b1", "mid_b2")),
        ("m2", "p2", ("mid_b1", "mid_b2", "out_b1", "out_b2")),
    ],
)
def test_each_gear_mesh_frequency_stands_out_in_the_bearings_of_its_two_shafts(frictionless, mesh, pinion, bearings):
    """GMF_1 = z_p1 f_in, GMF_2 = z_p2 f_mid with f_mid = f_in z_p1 / z_w1 (the file's teeth and the
    speed): in the force spectrum of each bearing of the two shafts a mesh joins, the highest line
    within +-10 % of GMF_k lies within one bin of it and stands 20 times over the median of that
    neighbourhood (its own +-3 bins left out)."""
    record, _ = frictionless
    g = gears_of(train_data(TWO_STAGE))
    f_in = SPEED_RPM / 60.0
    shaft_hz = {"p1": f_in, "p2": f_in * g["p1"]["teeth"] / g["w1"]["teeth"]}
    gmf = g[pinion]["teeth"] * shaft_hz[pinion]
    for bearing in bearings:
        freq, amp = _spectrum(record, bearing)
        df = freq[1]
        near = np.flatnonzero(np.abs(freq - gmf) <= 0.1 * gmf)
        peak = near[np.argmax(amp[near])]
        assert abs(freq[peak] - gmf) <= df, (bearing, freq[peak], gmf)
        floor = np.median(amp[near[np.abs(near - peak) > 3]])
        assert amp[peak] > 20.0 * floor, (bearing, amp[peak] / floor)


# ---------------------------------------------------------------------------
# 3. the static equilibrium balances every shaft
# ---------------------------------------------------------------------------


def line_of_action(centre_deg: float, driver_sense: float) -> np.ndarray:
    """Unit line of action from the driver into the driven gear (module doc), global frame."""
    c = np.array([math.cos(math.radians(centre_deg)), math.sin(math.radians(centre_deg))])
    tangent = np.array([-c[1], c[0]])  # z x c
    return driver_sense * math.cos(ALPHA) * tangent + math.sin(ALPHA) * c


def _equilibrium_parts(train, options):
    """At the static equilibrium of a run: q, and from the kernel's output row each bearing's housing
    force (x, y) [N] and each mesh's working-flank force [N] and friction moments on driver and
    driven gear [N m]."""
    from cmsim.dynamics import _kernels as K

    packed, y0, _ = prepare(train, options)
    n = len(packed.params.linear.minv)
    assert np.allclose(y0[n:], 0.0)
    row = output_row(packed, y0)
    housing = {
        name: row[packed.row.bearing + 2 * b : packed.row.bearing + 2 * b + 2]
        for b, name in enumerate(packed.bearing_nodes)
    }
    meshes = {}
    for k, m in enumerate(packed.meshes):
        base = packed.row.mesh + K.N_MESH_OUT * k
        meshes[m.name] = (row[base], row[base + 3], row[base + 4])
        assert row[base + 1] == 0.0  # no reverse-flank contact
    return packed, y0[:n], housing, meshes


def _senses(data: dict) -> dict[str, float]:
    """The sense of rotation of each shaft from the tooth counts: each external mesh reverses it."""
    gears = gears_of(data)
    sense = {data["drive"]["shaft"]: 1.0}
    while len(sense) < len(data["shafts"]):
        for m in data["meshes"]:
            a, b = gears[m["driver"]]["shaft"], gears[m["driven"]]["shaft"]
            if a in sense:
                sense[b] = -sense[a]
    return sense


def _mesh_forces_on_shafts(data: dict, meshes: dict) -> dict[str, np.ndarray]:
    """The sum of the mesh forces on each shaft's gears: +F n on the driven gear, -F n on the driver."""
    gears, sense = gears_of(data), _senses(data)
    total = {s["name"]: np.zeros(2) for s in data["shafts"]}
    for m in data["meshes"]:
        driver = gears[m["driver"]]
        n = line_of_action(m["line_of_centres_deg"], sense[driver["shaft"]])
        force = meshes[m["name"]][0]
        total[driver["shaft"]] -= force * n
        total[gears[m["driven"]]["shaft"]] += force * n
    return total


def test_frictionless_equilibrium_balances_the_forces_of_every_shaft_and_the_stage_torques(two_stage):
    """Without friction, at the static equilibrium: per shaft the housing forces of its bearings sum
    to the mesh forces on its gears (each F_k along the line of action the file's geometry gives),
    within 1e-6 of the largest; F_k r_b = the stage torques of the tooth ratios within 1e-6; the
    drive's coupling twists by T_p1 / k_in and the load's by T_load / k_load (the file's stiffnesses).
    The tolerance, 1e-6, is the solver's (a residual of 1e-6 of the load torque on every dof)."""
    data = train_data(TWO_STAGE)
    g = gears_of(data)
    packed, q, housing, meshes = _equilibrium_parts(two_stage, _options(friction=0.0, duration_s=0.01))
    on_gears = _mesh_forces_on_shafts(data, meshes)
    scale = max(f[0] for f in meshes.values())
    for shaft in data["shafts"]:
        carried = sum(housing[b["name"]] for b in data["bearings"] if b["shaft"] == shaft["name"])
        np.testing.assert_allclose(carried, on_gears[shaft["name"]], atol=1e-6 * scale, err_msg=shaft["name"])
    t_p2 = TORQUE_NM * g["p2"]["teeth"] / g["w2"]["teeth"]
    t_p1 = t_p2 * g["p1"]["teeth"] / g["w1"]["teeth"]
    assert meshes["m1"][0] * base_radius_m(g["p1"]) == pytest.approx(t_p1, rel=1e-6)
    assert meshes["m2"][0] * base_radius_m(g["p2"]) == pytest.approx(t_p2, rel=1e-6)
    layout = packed.layout
    k_in = data["drive"]["coupling"]["torsion_stiffness_n_m_per_rad"]
    k_load = data["load"]["coupling"]["torsion_stiffness_n_m_per_rad"]
    # the imposed input angle leads the drive node by the coupling's twist; the load lags its shaft's end
    assert -k_in * q[layout.index(data["drive"]["node"], "theta")] == pytest.approx(t_p1, rel=1e-6)
    twist = q[layout.index(data["load"]["node"], "theta")] - q[layout.index("out", "theta")]
    assert k_load * twist == pytest.approx(TORQUE_NM, rel=1e-6)


def test_equilibrium_with_friction_balances_the_moments_of_every_shaft(two_stage):
    """With friction 0.05 (at the nominal sliding speeds), the moments on each shaft at the static
    equilibrium, written from the parts (a mesh's moment on a gear is -h F r_b plus its friction
    channel, as in the friction test of the run above; the drive's coupling -k_in q_in;
    the load -T): input, mid and output shafts each sum to zero within 1e-6 of the torques on them
    (the solver's tolerance)."""
    data = train_data(TWO_STAGE)
    g = gears_of(data)
    packed, q, _, meshes = _equilibrium_parts(two_stage, _options(friction=0.05, duration_s=0.01))
    (f1, tau_r1, tau_d1), (f2, tau_r2, tau_d2) = meshes["m1"], meshes["m2"]
    assert abs(tau_r1) + abs(tau_d1) + abs(tau_r2) + abs(tau_d2) > 0.0
    h1, h2 = 1.0, -1.0
    k_in = data["drive"]["coupling"]["torsion_stiffness_n_m_per_rad"]
    coupling = -k_in * q[packed.layout.index(data["drive"]["node"], "theta")]
    input_shaft = -h1 * f1 * base_radius_m(g["p1"]) + tau_r1 + coupling
    mid_shaft = (-h1 * f1 * base_radius_m(g["w1"]) + tau_d1) + (-h2 * f2 * base_radius_m(g["p2"]) + tau_r2)
    output_shaft = -h2 * f2 * base_radius_m(g["w2"]) + tau_d2 - TORQUE_NM
    assert abs(input_shaft) < 1e-6 * coupling
    assert abs(mid_shaft) < 1e-6 * f2 * base_radius_m(g["p2"])
    assert abs(output_shaft) < 1e-6 * TORQUE_NM


# ---------------------------------------------------------------------------
# 4. the energy audit
# ---------------------------------------------------------------------------


def test_two_stage_energy_audit_closes_to_1e_3_of_the_dissipated_energy(two_stage):
    """E(t_end) - E(t_0) = int (P_in + P_parametric - P_out - P_dissipated) dt over 0.2 s with friction,
    squeeze film and cage slip, within 1e-3 of the dissipated energy (a conservation law)."""
    options = _options(friction=0.05, cage_slip=0.01, duration_s=0.2, settle_s=0.0, energy_audit=True)
    record = simulate(two_stage, options)
    balance = energy_balance(record, options)
    assert balance.dissipated_j > 0.01 * balance.input_j
    assert abs(balance.residual_j) < 1e-3 * balance.dissipated_j


# ---------------------------------------------------------------------------
# 5. the idler
# ---------------------------------------------------------------------------


def test_idler_meshes_carry_equal_forces_and_its_bearings_their_vector_sum():
    """Frictionless idler train at 32 N m on the output: the two meshes' mean forces are equal, and
    T_load / r_b,out, within 0.5 %; the idler's bearings carry (sum of id_b1 and id_b2) the vector sum
    +F_1 n_1 - F_2 n_2 of the forces on the idler (driven gear of m1, driver of m2), n_k along the lines
    of action of the lines of centres 90 and 30 deg (the input turning positively, the idler negatively),
    within 0.5 % of its magnitude; and by hand, 2 F cos(10 deg) at 150 deg from +x."""
    data = train_data(IDLER)
    g = gears_of(data)
    torque = 32.0
    options = RunOptions(torque_nm=torque, speed_rpm=SPEED_RPM, duration_s=0.2, friction=0.0, positions=POSITIONS)
    record = simulate(load_drivetrain(IDLER), options)
    f1, f2 = _mean(record, "m1_force_n"), _mean(record, "m2_force_n")
    assert f1 == pytest.approx(f2, rel=5e-3)
    assert f2 == pytest.approx(torque / base_radius_m(g["g_out"]), rel=5e-3)
    (m1,) = (m for m in data["meshes"] if m["name"] == "m1")
    (m2,) = (m for m in data["meshes"] if m["name"] == "m2")
    expected = f1 * line_of_action(m1["line_of_centres_deg"], 1.0) - f2 * line_of_action(
        m2["line_of_centres_deg"], -1.0
    )
    carried = np.array(
        [sum(_mean(record, f"bearing_{b}_force_{axis}_n") for b in ("id_b1", "id_b2")) for axis in ("x", "y")]
    )
    assert np.linalg.norm(carried - expected) < 5e-3 * np.linalg.norm(expected)
    # by hand: n_1 points at 180 - 20 = 160 deg, -n_2 at (30 + 90) + 20 = 140 deg (the idler's flank
    # pushes the output gear along -120 deg turned 20 deg towards it, its reaction the opposite), so the
    # idler's bearings carry 2 F cos(10 deg) at 150 deg
    assert math.degrees(math.atan2(carried[1], carried[0])) == pytest.approx(150.0, abs=0.3)
    assert np.linalg.norm(carried) == pytest.approx(2.0 * f1 * math.cos(math.radians(10.0)), rel=5e-3)


# ---------------------------------------------------------------------------
# 6. torsional-only limit against the torsional chain written from the file
# ---------------------------------------------------------------------------


def test_torsional_limit_of_the_two_stage_train_matches_the_chain_written_from_the_file(two_stage):
    """Natural frequencies of the rotations with the lateral dofs held (bearings and shafts rigid
    laterally) equal those of :func:`torsional_chain` within 0.5 %.

    What is compared: the kernel's tangent at its static equilibrium restricted to the rotations, and
    averaged over the mesh cycles, against the chain with each mesh's tangent stiffness averaged over
    its period from its table (:func:`_tangent_mesh_stiffness`: the table's force law is linear about
    the static solution with the tangent stiffness, so that, not the secant
    ``mesh_stiffness_mean_n_per_m``, is what the linearised kernel holds). The average is exact, not a
    sampling of the cycle: the 32 equilibria at t_j = j / (32 f_mid), j = 0..31, over one turn of the
    mid shaft put stage 1 (61 mesh periods per turn) and stage 2 (19 periods) each on every one of its
    table's 32 samples per period once (61 and 19 are prime to 32), and the kernel's Catmull-Rom
    interpolation returns the samples there. The gears' inertias are the train's (from their tooth
    geometry), checked against the solid disc of the pitch circle rho b pi (r_p^4 - r_bore^4) / 2
    within 1 % (the teeth above the pitch circle fill about what is missing below it); everything
    else is read from the file. Held to the mean table stiffness instead of the tangent, or to the
    kernel at t = 0 alone, the frequencies of the mesh modes miss by 1 to 3 %.
    """
    data = train_data(TWO_STAGE)
    g = gears_of(data)
    options = _options(friction=0.0, duration_s=0.01)
    packed, y0, _ = prepare(two_stage, options)
    layout = packed.layout
    rot = np.flatnonzero(layout.rotation)
    f_mid = SPEED_RPM / 60.0 * g["p1"]["teeth"] / g["w1"]["teeth"]
    count = 32
    assert all(m.table.positions_per_pitch == count for m in packed.meshes)
    block = np.zeros((rot.size, rot.size))
    n = len(packed.params.linear.minv)
    q = y0[:n]
    for j in range(count):
        t = j / (count * f_mid)
        q = y0[:n] if j == 0 else static_equilibrium(packed, t=t)
        block += linearized_stiffness(packed, q, t)[np.ix_(rot, rot)] / count
    mass = packed.linear.mass[rot]
    kernel_hz = np.sqrt(scipy.linalg.eigvalsh(0.5 * (block + block.T), np.diag(mass))) / (2.0 * math.pi)

    k_mesh = {m.name: tangent_mesh_stiffness(m.table) for m in packed.meshes}
    names, inertia, k, _ = torsional_chain(data, two_stage, k_mesh)
    for gear in data["gears"]:
        pitch_radius = gear["module_m"] * gear["teeth"] / 2.0
        disc = 7850.0 * gear["face_width_m"] * math.pi * (pitch_radius**4 - gear["bore_radius_m"] ** 4) / 2.0
        assert two_stage.gear(gear["name"]).gear.inertia_kg_m2 == pytest.approx(disc, rel=1e-2)
    # the same dofs in the same order: the layout's rotations are the nodes along the shafts, then the load
    assert [layout.node_of[i] for i in rot] == [*names[:-1], "out"]
    np.testing.assert_allclose(mass, inertia, rtol=1e-12)
    chain_hz = np.sqrt(scipy.linalg.eigvalsh(k, np.diag(inertia))) / (2.0 * math.pi)
    np.testing.assert_allclose(kernel_hz, chain_hz, rtol=5e-3)


# ---------------------------------------------------------------------------
# the paper's one-stage train from its TOML runs as the transmission
# ---------------------------------------------------------------------------


def test_the_paper_train_from_its_file_gives_the_transmissions_record():
    """cmsim/presets/paper.toml loaded as a drivetrain is routed through its one-stage transmission:
    the same channels, every one equal to the run of paper_transmission()."""
    options = RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.005, settle_s=0.002, positions=POSITIONS)
    from_file = simulate(load_drivetrain(PAPER_TOML), options)
    direct = simulate(paper_transmission(), options)
    assert set(from_file.channels) == set(direct.channels)
    for name in direct.channels:
        np.testing.assert_array_equal(from_file[name], direct[name], err_msg=name)
