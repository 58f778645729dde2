"""Mesh phases of a gear in two meshes: the idler's teeth are one body.

A missing tooth on the idler shows in each of its meshes as a spike of the
mesh deflection (the pair it would form carries nothing, the mesh loses
contact in single contact). The same physical tooth reaches the second
mesh after the idler has turned from its first line of centres to its
second, less the tooth's angular thickness: in the first mesh the idler is
driven (its trailing flank is loaded), in the second it drives (its leading
flank is), so the flank reaches the pitch point half a tooth earlier in
the first and half a tooth later in the second. The angles come from the
train file: the idler at 90 deg from the input gear, the output at 30 deg
from the idler, 31 teeth of module 2.5 mm thinned by half the 0.1 mm
backlash, turning clockwise (speed factor -25/31).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.simulate import simulate
from cmsim.dynamics.trains import mesh_gear_faults, tooth_signs, validate_train_faults
from cmsim.errors import InputError
from cmsim.faults.gear import MissingTooth, ProfileErrors, RootCrack, ToothSpall
from cmsim.io.transmission_file import load_drivetrain

IDLER = Path("scenarios/transmissions/idler.toml")
TWO_STAGE = Path("scenarios/transmissions/two_stage.toml")


def test_a_missing_idler_tooth_reaches_the_second_mesh_after_the_turn_between_the_lines_of_centres():
    train = load_drivetrain(IDLER)
    speed_rpm = 1450.0
    options = RunOptions(
        torque_nm=30.0,
        speed_rpm=speed_rpm,
        duration_s=0.06,  # 1.17 turns of the idler
        settle_s=0.02,
        friction=0.0,
        positions=64,
        sample_rate_hz=50000.0,
        gear_faults=(MissingTooth("g_idler", 0),),
    )
    record = simulate(train, options)
    t = record["time_s"]
    idler_hz = speed_rpm / 60.0 * 25.0 / 31.0
    spikes = {m: t[int(np.argmax(record[f"{m}_dte_m"]))] for m in ("m1", "m2")}
    for m in ("m1", "m2"):  # a loss of contact: tens of times the mesh's usual deflection
        assert record[f"{m}_dte_m"].max() > 10.0 * np.median(record[f"{m}_dte_m"])
    turned_deg = ((spikes["m2"] - spikes["m1"]) * idler_hz) % 1.0 * 360.0
    # from the input gear's side (270 deg seen from the idler) clockwise to the output's (30 deg)
    between_lines_deg = 270.0 - 30.0
    module, teeth, backlash = 2.5e-3, 31, 1.0e-4
    half_thickness_deg = math.degrees((math.pi * module / 2.0 - backlash / 2.0) / (module * teeth))
    expected = between_lines_deg - 2.0 * half_thickness_deg
    pitch_deg = 360.0 / teeth
    assert turned_deg == pytest.approx(expected, abs=0.1 * pitch_deg)


def test_tooth_numbers_run_the_other_way_in_the_idlers_mirrored_table():
    """The idler is driven in m1 (its driver g_in turns positively: the table as built) and drives in m2
    (it turns negatively: the table mirrored), so its tooth j of m1 is tooth -j mod 31 of m2; a gear in one
    mesh keeps its numbers."""
    idler, two_stage = load_drivetrain(IDLER), load_drivetrain(TWO_STAGE)
    signs = tooth_signs(idler)
    assert signs[("g_idler", "m1")] == 1 and signs[("g_idler", "m2")] == -1
    assert set(tooth_signs(two_stage).values()) == {1}
    crack = RootCrack("g_idler", 3, 1e-3)
    (in_m1,) = mesh_gear_faults(idler, (crack,), "m1")
    (in_m2,) = mesh_gear_faults(idler, (crack,), "m2")
    assert (in_m1.gear, in_m1.tooth) == (2, 3) and (in_m2.gear, in_m2.tooth) == (1, 31 - 3)
    spall = ToothSpall("g_idler", 3, 38e-3, 0.5e-3, 20e-6)
    assert len(mesh_gear_faults(idler, (spall,), "m1")) == 1 and mesh_gear_faults(idler, (spall,), "m2") == ()
    on_m2 = ToothSpall("g_idler", 3, 38e-3, 0.5e-3, 20e-6, mesh="m2")
    (in_m2,) = mesh_gear_faults(idler, (on_m2,), "m2")
    assert mesh_gear_faults(idler, (on_m2,), "m1") == () and (in_m2.gear, in_m2.tooth, in_m2.mesh) == (1, 28, None)


@pytest.mark.parametrize(
    "fault, field, words",
    [
        (ToothSpall("g_in", 0, 30e-3, 0.5e-3, 20e-6, mesh="m2"), "faults[0].mesh", "allowed: m1"),
        (ToothSpall("g_idler", 0, 38e-3, 0.5e-3, 20e-6, mesh="m3"), "faults[0].mesh", "allowed: m1, m2"),
        (ProfileErrors("g_idler", 6, 1), "faults[0].gear", "allowed: a gear of one mesh"),
        (RootCrack(1, 0, 1e-3), "faults[0].gear", "allowed: g_in, g_idler, g_out"),
    ],
)
def test_faults_that_do_not_fit_the_train_are_refused_in_one_line(fault, field, words):
    with pytest.raises(InputError) as err:
        validate_train_faults(load_drivetrain(IDLER), (fault,))
    assert err.value.field == field and words in str(err.value) and "\n" not in str(err.value)
