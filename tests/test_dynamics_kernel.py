"""The compiled kernel and the Python around it: same numbers without numba, one interpolation
rule, determinism, records on disk, the CLI, and refusals."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from cli_helpers import cmsim

from cmsim.dynamics import _kernels as K
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.simulate import prepare, simulate
from cmsim.errors import InputError
from cmsim.geometry.pair import pair_geometry
from cmsim.io.records import read_records
from cmsim.stiffness import FIELDS, interpolate_curves

STATES = """
import json, sys
import numpy as np
from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.simulate import prepare
from cmsim.dynamics import _kernels as K
from cmsim.transmission import paper_transmission
packed, y, _ = prepare(paper_transmission(), RunOptions(torque_nm=60.0, speed_rpm=1200.0, duration_s=0.01,
                                                        friction=0.04, cage_slip=0.02, seed=5))
rng = np.random.default_rng(0)
rows = []
for k in range(6):
    state = y + rng.standard_normal(y.size) * np.abs(y).max() * 0.05
    state[19:] = rng.standard_normal(19) * 1e-3
    d = np.empty(38)
    K.rhs(0.003 * k, state, d, packed.params)
    rows.append(d.tolist())
print(json.dumps(rows))
"""


def _rhs_rows(disable_jit: bool):
    env = dict(os.environ, NUMBA_DISABLE_JIT="1" if disable_jit else "0")
    out = subprocess.run([sys.executable, "-c", STATES], capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    return np.array(json.loads(out.stdout))


@pytest.mark.slow
def test_compiled_rhs_equals_plain_python():
    compiled, plain = _rhs_rows(False), _rhs_rows(True)
    np.testing.assert_allclose(compiled, plain, rtol=1e-10, atol=1e-12 * np.abs(plain).max())


def test_kernel_repeats_the_tables_interpolation_rule(paper):
    packed, _, _ = prepare(paper, RunOptions(torque_nm=100.0, speed_rpm=1000.0, duration_s=0.01))
    table = packed.table
    balls, mesh = K.new_caches(packed.params, 1)
    omega = packed.params.drive.reals[K.OP_OMEGA]
    jmin = packed.params.mesh.ints[0, K.I_JMIN]
    centre = pair_geometry(paper).center_distance_m
    fields = {"stiffness_n_per_m": K.C_K, "normal_x": K.C_NX, "lever1_m": K.C_R1}
    for t in np.linspace(0.0, 0.004, 7):
        K.mesh_terms(t, packed.params, mesh[0])
        m = np.floor(omega * t / table.pitch_rad)
        for j in range(packed.slots):
            slot = mesh[0, 0, 0, j]  # the first mesh, working flank
            if slot[K.C_VALID] == 0:
                continue
            u = table.start_rad + omega * t + (j + jmin - m) * table.pitch_rad
            ref = interpolate_curves(table, [u])[:, 0]
            assert slot[K.C_GAP] == pytest.approx(ref[FIELDS.index("gap_m")], abs=1e-15)
            for name, col in fields.items():
                assert slot[col] == pytest.approx(ref[FIELDS.index(name)], rel=1e-12, abs=1e-15)
            # the cache keeps point 2 from gear 2's centre, on the line of centres at (0, centre distance)
            assert slot[K.C_P2Y] == pytest.approx(ref[FIELDS.index("point2_y_m")] - centre, rel=1e-12, abs=1e-15)


def test_same_seed_same_numbers_other_seed_other_slip(paper):
    opts = dict(torque_nm=50.0, speed_rpm=1000.0, duration_s=0.02, settle_s=0.01, cage_slip=0.02)
    a = simulate(paper, RunOptions(**opts, seed=7))
    b = simulate(paper, RunOptions(**opts, seed=7))
    c = simulate(paper, RunOptions(**opts, seed=8))
    for name in ("bearing_1b1_force_x_n", "dte_m", "1R1_y_m"):
        assert a[name].tobytes() == b[name].tobytes()
    assert not np.array_equal(a["bearing_1b1_force_x_n"], c["bearing_1b1_force_x_n"])


def test_options_refuse_nonsense_before_integration():
    for bad in (
        {"torque_nm": -1.0},
        {"speed_rpm": 0.0},
        {"duration_s": 0.0},
        {"cage_slip": 2.0},
        {"friction": -0.1},
        {"sample_rate_hz": float("nan")},
        {"method": "euler"},
    ):
        kw = {"torque_nm": 10.0, "speed_rpm": 1000.0, "duration_s": 0.1, **bad}
        with pytest.raises(InputError) as err:
            RunOptions(**kw)
        assert next(iter(bad)) in str(err.value)


def test_divergence_is_reported_with_case_and_time(paper):
    # one RK4 step per millisecond is far beyond the stability limit of the 16 kHz modes
    opts = RunOptions(
        torque_nm=100.0, speed_rpm=1000.0, duration_s=0.05, settle_s=0.0, sample_rate_hz=1000.0, substeps=1
    )
    with pytest.raises(InputError) as err:
        simulate(paper, opts, case="c42")
    assert "c42" in str(err.value) and "diverged at t =" in str(err.value)


@pytest.mark.slow
def test_cli_simulate_json_record_and_plots(tmp_path):
    rec = tmp_path / "r.parquet"
    out = cmsim(
        "simulate",
        "--torque-nm",
        "100",
        "--speed-rpm",
        "1000",
        "--duration-s",
        "0.1",
        "--settle-s",
        "0.02",
        "--json",
        "-o",
        str(rec),
        "--plot",
        str(tmp_path),
    )
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    for key in ("mesh_force_mean_n", "dte_mean_m", "dte_pp_m", "bearing_force_rms_n", "gmf_harmonics_n", "wall_s"):
        assert key in data
    assert set(data["bearing_force_rms_n"]) == {"1b1", "1b2", "2b1", "2b2"}
    assert len(data["gmf_harmonics_n"]) == 5
    [r] = read_records(rec)
    assert r.sample_rate_hz == 75000.0 and r.units["bearing_1b1_force_loa_n"] == "N"
    assert r.samples == 7500 and r.meta["torque_nm"] == 100.0
    for name in ("dte.png", "orbits.png", "pair_forces.png", "spectrum.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow
@pytest.mark.parametrize(
    "args, word",
    [
        (["--torque-nm", "-5", "--speed-rpm", "1000", "--duration-s", "0.1"], "torque_nm"),
        (["--torque-nm", "5", "--speed-rpm", "0", "--duration-s", "0.1"], "speed_rpm"),
        (["--torque-nm", "5", "--speed-rpm", "1000", "--duration-s", "0.1", "--cage-slip", "3"], "cage_slip"),
        (["--torque-nm", "5", "--speed-rpm", "1000", "--duration-s", "0.1", "-o", "x.csv"], "-o"),
    ],
)
def test_cli_simulate_bad_input(tmp_path, args, word):
    out = cmsim("simulate", *args, cwd=tmp_path)
    assert out.returncode == 2 and word in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_cli_diverging_run_writes_nothing(tmp_path):
    rec = tmp_path / "r.parquet"
    out = cmsim(
        "simulate",
        "--torque-nm",
        "100",
        "--speed-rpm",
        "1000",
        "--duration-s",
        "0.05",
        "--settle-s",
        "0",
        "--sample-rate-hz",
        "1000",
        "--substeps",
        "1",
        "-o",
        str(rec),
    )
    assert out.returncode == 2 and "diverged" in out.stderr
    assert not rec.exists() and list(tmp_path.iterdir()) == []
