"""The two transmission errors of a record: ``dte_m`` (the mesh deflection along the line of action)
and ``te_angular_m`` (what an encoder pair measures, r_b1 theta_1 + r_b2 theta_2 about the nominal motion)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cmsim.dynamics import _kernels as K
from cmsim.dynamics.equilibrium import natural_frequencies_hz, static_equilibrium
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.simulate import prepare, simulate_prepared

pytestmark = pytest.mark.slow  # dynamic runs

OPTIONS = RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.06, settle_s=0.04)


def centre_separation_m(packed, q):
    """How far the gear centres move apart along the line of action, -(x1 - x2) . d [m]."""
    d = packed.line_of_action
    g1x, g1y, _, g2x, g2y, _ = packed.params.mesh.dofs[0]
    return -((q[g1x] - q[g2x]) * d[0] + (q[g1y] - q[g2y]) * d[1])


def test_in_the_rigid_support_limit_the_encoder_error_is_the_mesh_deflection(paper):
    """Gear centres held (stiff shafts, bearings without play and 1e5 times the Hertz constant):
    te_angular_m = dte_m = r_b (theta_1 + theta_2) about the nominal motion, within 0.3 %; run
    quasi-statically, its mean is the static transmission error within 1 %."""
    shafts = {k: dataclasses.replace(s, flexion_stiffness_n_per_m=1e11) for k, s in paper.shafts.items()}
    bearings = {
        # no play; nodes heavy enough for the stiff shafts' frequency limit (100 kHz)
        k: dataclasses.replace(
            b, outer_race_diameter_m=b.inner_race_diameter_m + 2.0 * b.ball_diameter_m, node_mass_kg=0.4
        )
        for k, b in paper.bearings.items()
    }
    stiff = dataclasses.replace(paper, shafts=shafts, bearings=bearings)
    packed, _, _ = prepare(stiff, OPTIONS)
    # beyond a ball bearing's range (Hertz constant <= 1e11): the kernel's bearing arrays directly
    packed.params.bearings.reals[:, K.BR_HERTZ] *= 1e5
    assert np.all(packed.params.bearings.reals[:, K.BR_PLAY] == 0.0)  # no radial play
    q0 = static_equilibrium(packed)
    highest = float(natural_frequencies_hz(packed, q0).max())
    r = simulate_prepared(stiff, OPTIONS, (packed, np.concatenate([q0, np.zeros(len(q0))]), highest))
    dte, te = r["dte_m"].astype(float), r["te_angular_m"].astype(float)
    assert centre_separation_m(packed, q0) < 2e-3 * dte.mean()
    assert np.max(np.abs(te - dte)) < 3e-3 * dte.mean()
    # with the centres held and the mesh far below its modes (three mesh periods at 100 rpm), the
    # encoder pair reads the static transmission error of the LTCA on average
    slow = dataclasses.replace(OPTIONS, speed_rpm=100.0, duration_s=3 * 60.0 / (100.0 * 28))
    slow_packed, _, _ = prepare(stiff, slow)
    slow_packed.params.bearings.reals[:, K.BR_HERTZ] *= 1e5
    q_slow = static_equilibrium(slow_packed)
    quasi = simulate_prepared(stiff, slow, (slow_packed, np.concatenate([q_slow, np.zeros(len(q_slow))]), highest))
    ste = float(np.mean(slow_packed.table.transmission_error_m))
    assert float(np.mean(quasi["te_angular_m"])) == pytest.approx(ste, rel=0.01)
    # and both are r_b1 theta_1 + r_b2 theta_2 of the gears' rotations about the nominal motion
    m_real = packed.params.mesh.reals[0]
    phi = OPTIONS.speed_rad_s * (r["time_s"] + OPTIONS.settle_s)
    # (the angle channels are float32: about 1e-5 rad of resolution at 100 rad)
    from_angles = m_real[K.M_RB1] * (r["gear1_angle_rad"] - phi) + m_real[K.M_RB2] * (
        r["gear2_angle_rad"] + packed.ratio * phi
    )
    assert np.mean(from_angles) == pytest.approx(te.mean(), rel=0.05)


def test_the_encoder_error_is_the_static_error_plus_the_supports_give(paper):
    """Paper's transmission at constant torque: the mean of dte_m is the table's static transmission
    error (the rigid rotation of gear 1 with gear 2 held, times r_b1), and te_angular_m adds how far
    the bearings and shafts let the gear centres part along the line of action, within 1 %."""
    packed, y0, highest = prepare(paper, OPTIONS)
    r = simulate_prepared(paper, OPTIONS, (packed, y0, highest))
    ste = float(np.mean(packed.table.transmission_error_m))
    parting = centre_separation_m(packed, y0[: len(packed.layout.names)])  # at the static equilibrium
    dte, te = r["dte_m"].astype(float), r["te_angular_m"].astype(float)
    assert dte.mean() == pytest.approx(ste, rel=0.01)
    assert te.mean() == pytest.approx(ste + parting, rel=0.01)
    # the supports' share is no correction: the bearings' play and Hertz deflection are of the STE's size
    assert parting > 0.5 * ste
