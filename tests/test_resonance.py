"""Resonance curves of a speed sweep: the figures of a record against closed forms, the shipped sweep's
grid against the system's mesh mode, the mesh mode against the peak of the simulated DTE response, and
``cmsim plot --kind resonance``."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import cmsim
from cmsim.cli import run
from cmsim.dynamics.modes import modal_analysis
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.simulate import simulate
from cmsim.engine.runner import generate
from cmsim.engine.scenario import load_scenario, scenario_from_mapping
from cmsim.errors import InputError
from cmsim.features.resonance import contact_loss_fraction, dte_fluctuation_rms, dynamic_factor, resonance_figures

SCENARIO = Path("scenarios") / "resonance_sweep.toml"


def _mesh_mode_hz(transmission, torque_nm: float) -> float:
    """The mode of the linearised system with the largest share of the mesh strain energy [Hz]."""
    return modal_analysis(transmission, torque_nm).mesh_mode_hz


# -- the figures of a record, against closed forms ----------------------------------------------------------


def test_figures_of_a_sine_are_its_closed_forms():
    n = 4000
    phase = 2.0 * np.pi * 7.0 * np.arange(n) / n  # seven whole periods
    amplitude, mean = 3e-6, 20e-6
    assert dte_fluctuation_rms(mean + amplitude * np.sin(phase)) == pytest.approx(amplitude / math.sqrt(2.0), rel=1e-12)
    torque, r_b, a = 40.0, 0.0417693, 0.35
    static = torque / r_b
    # the force's peak is static (1 + a): the dynamic factor is 1 + a
    assert dynamic_factor(static * (1.0 + a * np.sin(phase)), torque, r_b) == pytest.approx(1.0 + a, rel=1e-9)
    # sin < -c for a share (pi - 2 arcsin c) / (2 pi) of a period
    for c in (0.0, 0.3, 0.8):
        force = np.maximum(static * (c + np.sin(phase)), 0.0)
        expected = (math.pi - 2.0 * math.asin(c)) / (2.0 * math.pi)
        assert contact_loss_fraction(force) == pytest.approx(expected, abs=2.0 / n)
    assert contact_loss_fraction(static * (1.0 + a * np.sin(phase))) == 0.0


def test_figures_reduce_records_along_the_last_axis_and_refuse_bad_input():
    x = np.array([[1.0, 3.0, 1.0, 3.0], [2.0, 2.0, 2.0, 2.0]])
    fig = resonance_figures(x * 1e-6, x * 100.0, np.array([1.0, 2.0]), 0.5)
    np.testing.assert_allclose(fig["dte_fluctuation_rms_m"], [1e-6, 0.0])
    np.testing.assert_allclose(fig["dynamic_factor"], [300.0 / 2.0, 200.0 / 4.0])
    np.testing.assert_array_equal(fig["contact_loss_fraction"], [0.0, 0.0])
    for call in (
        lambda: dynamic_factor(x, 0.0, 0.5),
        lambda: dynamic_factor(x, 1.0, -1.0),
        lambda: dte_fluctuation_rms(np.array([np.nan, 1.0])),
        lambda: resonance_figures(x, x[:, :3], 1.0, 0.5),
    ):
        with pytest.raises(InputError):
            call()


# -- the shipped sweep against the mesh mode ----------------------------------------------------------------


def test_the_shipped_sweep_covers_the_mesh_mode_and_its_subharmonics_in_fine_steps():
    scenario = load_scenario(SCENARIO)
    raw = tomllib.loads(SCENARIO.read_text())
    t = scenario.transmission
    gmf = np.array(raw["sweep"]["speed_rpm"]) / 60.0 * t.gear1.teeth
    steps = np.diff(gmf) / gmf[:-1]
    assert np.all(steps > 0.0) and steps.max() < 0.016  # the peak is on the grid within 0.8 %
    for torque in raw["sweep"]["torque_nm"]:
        mesh = _mesh_mode_hz(t, torque)
        # 1/3 of the mesh mode (third harmonic excitation) up to the mesh mode, with a margin of 10 %
        assert gmf[0] < 0.9 * mesh / 3.0 and gmf[-1] > 1.1 * mesh, (torque, mesh, gmf[0], gmf[-1])


@pytest.mark.slow
def test_the_mesh_mode_is_the_peak_of_the_dte_response_of_the_sweep():
    """A speed sweep at the scenario's 100 N m and record settings, 2 % steps of GMF across the mesh mode, then
    0.5 % steps around the largest DTE fluctuation: the peak lies within 3 % of the linearised mesh mode."""
    raw = tomllib.loads(SCENARIO.read_text())
    t = cmsim.paper_transmission()
    torque = max(raw["sweep"]["torque_nm"])
    mesh = _mesh_mode_hz(t, torque)

    def response(gmf_hz: float) -> float:
        options = RunOptions(
            torque_nm=torque,
            speed_rpm=gmf_hz / t.gear1.teeth * 60.0,
            duration_s=raw["record"]["duration_s"],
            settle_s=raw["record"]["settle_s"],
            sample_rate_hz=raw["record"]["sample_rate_hz"],
        )
        return float(dte_fluctuation_rms(simulate(t, options)["dte_m"]))

    coarse = mesh * 1.02 ** np.arange(-6, 5)  # 0.89 to 1.08 of the mesh mode
    peak = coarse[int(np.argmax([response(g) for g in coarse]))]
    assert coarse[0] < peak < coarse[-1]  # an interior maximum: a resonance, not the edge of the range
    fine = peak * (1.0 + 0.005 * np.arange(-4, 5))
    values = [response(g) for g in fine]
    peak = fine[int(np.argmax(values))]
    assert 0 < int(np.argmax(values)) < len(fine) - 1
    assert abs(peak - mesh) / mesh < 0.03, (peak, mesh)


# -- cmsim plot --kind resonance ----------------------------------------------------------------------------


def _tiny(tmp_path, channels, profile=None) -> Path:
    data = {
        "name": "tiny_resonance",
        "seed": 3,
        "record": {"duration_s": 0.01, "settle_s": 0.005, "channels": channels},
        "sweep": {"torque_nm": [50.0, 100.0], "speed_rpm": [6000.0, 9000.0, 12000.0], "cage_slip": [0.0]},
        "split": {"method": "none"},
        "sensors": {"noise": False},
    }
    if profile:
        data["profile"] = profile
        del data["sweep"]["torque_nm"]
    out = tmp_path / ("-".join(channels) + ("-profile" if profile else ""))
    generate(scenario_from_mapping(data), out, workers=1, progress=False)
    return out


@pytest.mark.slow
def test_cli_plot_resonance_writes_a_png_and_refuses_bad_input(tmp_path, capsys):
    ds = _tiny(tmp_path, ["dte", "mesh_forces"])
    png = tmp_path / "resonance.png"
    assert run(["plot", str(ds), "--kind", "resonance", "-o", str(png)]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    capsys.readouterr()
    without = _tiny(tmp_path, ["housing_accel"])
    step = _tiny(tmp_path, ["dte", "mesh_forces"], {"torque_nm": "step:50,100,0.01"})
    for argv, words in (
        (["plot", str(without), "--kind", "resonance", "-o", str(tmp_path / "x.png")], ["dte_m", "mesh_forces"]),
        (["plot", str(step), "--kind", "resonance", "-o", str(tmp_path / "x.png")], ["constant torque"]),
        (["plot", str(ds), "--kind", "resonance", "-o", str(tmp_path / "x.jpg")], ["-o", ".png"]),
        (["plot", str(tmp_path / "nope"), "--kind", "resonance", "-o", str(tmp_path / "x.png")], ["nope"]),
    ):
        assert run(argv) == 2, argv
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and all(w in err for w in words), err
        assert not (tmp_path / "x.png").exists() and not (tmp_path / "x.jpg").exists()
