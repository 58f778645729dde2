"""``cmsim simulate`` on a drivetrain of several meshes: the summary against the train's statics and tooth
counts (from the TOML files, not the code), the record file, the figures, the torque refusal."""

import contextlib
import io
import json
import math
import tomllib
from pathlib import Path

import pytest

from cmsim.cli import run

ROOT = Path(__file__).resolve().parents[1]
IDLER = ROOT / "scenarios" / "transmissions" / "idler.toml"
TWO_STAGE = ROOT / "scenarios" / "transmissions" / "two_stage.toml"
SPEED_RPM = 1450.0
RUN = ["--speed-rpm", "1450", "--friction", "0", "--duration-s", "0.05", "--settle-s", "0.05"]


def _gears(path: Path) -> dict:
    """Gear name -> (teeth, module [m]) as the TOML file states them."""
    data = tomllib.loads(path.read_text())
    return {g["name"]: (g["teeth"], g["module_m"]) for g in data["gears"]}


def _base_radius_m(teeth: int, module_m: float) -> float:
    """r_b = m z cos(20 deg) / 2: the standard 20 deg pressure angle (ISO 53), no profile shift."""
    return module_m * teeth * math.cos(math.radians(20.0)) / 2.0


def _cli(*args: str) -> tuple[int, str, str]:
    """``cmsim ARGS`` in this process: exit code, stdout, stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = run(list(args))
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def idler_run(tmp_path_factory):
    """One idler run at 40 N m, as text, with its record file and figures."""
    folder = tmp_path_factory.mktemp("idler")
    record = folder / "run.parquet"
    code, out, err = _cli(
        "simulate", "--transmission", str(IDLER), "--torque-nm", "40", *RUN, "-o", str(record), "--plot", str(folder)
    )
    assert code == 0, err
    return out, record, folder


@pytest.fixture(scope="module")
def two_stage_summary():
    """The --json summary of a two-stage run at 150 N m."""
    code, out, err = _cli("simulate", "--transmission", str(TWO_STAGE), "--torque-nm", "150", *RUN, "--json")
    assert code == 0, err
    return json.loads(out)


def test_two_stage_mean_mesh_force_is_stage_torque_over_base_radius(two_stage_summary):
    # stage torques from the tooth ratios at friction 0: T_m2 = T_load z_p2 / z_w2, T_m1 = T_m2 z_p1 / z_w1
    g = _gears(TWO_STAGE)
    t_m2 = 150.0 * g["p2"][0] / g["w2"][0]
    t_m1 = t_m2 * g["p1"][0] / g["w1"][0]
    meshes = two_stage_summary["meshes"]
    assert meshes["m1"]["mesh_force_mean_n"] == pytest.approx(t_m1 / _base_radius_m(*g["p1"]), rel=0.01)
    assert meshes["m2"]["mesh_force_mean_n"] == pytest.approx(t_m2 / _base_radius_m(*g["p2"]), rel=0.01)


def test_two_stage_gmf_is_teeth_times_shaft_speed(two_stage_summary):
    g = _gears(TWO_STAGE)
    f_in = SPEED_RPM / 60.0
    f_mid = f_in * g["p1"][0] / g["w1"][0]
    meshes = two_stage_summary["meshes"]
    assert meshes["m1"]["gmf_hz"] == pytest.approx(g["p1"][0] * f_in, rel=1e-12)
    assert meshes["m2"]["gmf_hz"] == pytest.approx(g["p2"][0] * f_mid, rel=1e-12)
    assert meshes["m1"]["bearing"] == "in_b1" and meshes["m2"]["bearing"] == "mid_b1"
    assert all(len(m["gmf_harmonics_n"]) == 5 for m in meshes.values())
    assert set(two_stage_summary["bearing_force_rms_n"]) == {"in_b1", "in_b2", "mid_b1", "mid_b2", "out_b1", "out_b2"}
    assert two_stage_summary["samples"] == 3750 and two_stage_summary["method"] == "rk4"


def test_idler_text_names_each_mesh_and_its_forces_equal(idler_run):
    # through an idler both meshes carry T_load / r_b(output gear): the idler's teeth cancel
    out, record, _ = idler_run
    g = _gears(IDLER)
    force = 40.0 / _base_radius_m(*g["g_out"])
    lines = out.splitlines()
    for name, driver, driven in (("m1", "g_in", "g_idler"), ("m2", "g_idler", "g_out")):
        [line] = [s for s in lines if s.startswith(f"mesh {name} ({driver} -> {driven}, GMF ")]
        printed = float(line.split("mean force ")[1].split(" N")[0])
        assert printed == pytest.approx(force, rel=0.01)
    assert lines[-1] == f"record written to {record}"


def test_idler_record_round_trips(idler_run):
    from cmsim.features.record_summary import train_record_summary
    from cmsim.io.records import read_records
    from cmsim.io.transmission_file import load_drivetrain

    out, record, _ = idler_run
    [rec] = read_records(record)
    assert rec.sample_rate_hz == 75000.0 and rec.samples == 3750
    assert rec.units["bearing_id_b1_force_loa_n"] == "N" and rec.meta["torque_nm"] == 40.0
    summary = train_record_summary(rec, load_drivetrain(IDLER), SPEED_RPM)
    for name, m in summary["meshes"].items():  # the printed figures from the file's float32 channels
        assert f"mesh {name} ({m['driver']} -> {m['driven']}, GMF {m['gmf_hz']:.2f} Hz): mean force " in out
        printed = float(out.split(f"mesh {name} ")[1].split("mean force ")[1].split(" N")[0])
        assert m["mesh_force_mean_n"] == pytest.approx(printed, abs=0.01, rel=1e-6)


def test_idler_figures_are_written(idler_run):
    _, _, folder = idler_run
    for name in ("dte.png", "orbits.png", "pair_forces.png", "spectrum.png"):
        assert (folder / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_train_torque_limit_is_the_lowest_mesh_limit_over_its_torque_factor():
    from cmsim.dynamics.limits import contact_torque_limit_nm
    from cmsim.dynamics.trains import train_torque_limit_nm
    from cmsim.io.transmission_file import load_drivetrain

    train = load_drivetrain(TWO_STAGE)
    g = _gears(TWO_STAGE)
    # driver torque per unit load torque, from the tooth counts: T_p2 / T = z_p2 / z_w2, T_p1 / T_p2 = z_p1 / z_w1
    factor = {"m2": g["p2"][0] / g["w2"][0]}
    factor["m1"] = factor["m2"] * g["p1"][0] / g["w1"][0]
    limits = {k: contact_torque_limit_nm(train.mesh_pair(k)) / factor[k] for k in factor}
    limit, mesh = train_torque_limit_nm(train)
    assert mesh == min(limits, key=limits.get)
    assert limit == pytest.approx(limits[mesh], rel=1e-12)


def test_torque_above_the_train_limit_is_refused_in_one_line(tmp_path):
    from cmsim.dynamics.trains import train_torque_limit_nm
    from cmsim.io.transmission_file import load_drivetrain

    limit, mesh = train_torque_limit_nm(load_drivetrain(IDLER))
    record = tmp_path / "r.parquet"
    torque = f"{limit * 1.01:.6g}"
    code, out, err = _cli("simulate", "--transmission", str(IDLER), "--torque-nm", torque, *RUN, "-o", str(record))
    assert code == 2 and out == "" and err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("cmsim: error: --torque-nm: ") and f"mesh '{mesh}'" in err and f"{limit:.6g} N m" in err
    assert not record.exists()


def test_table_torque_above_the_first_pair_limit_is_refused_in_one_line():
    from cmsim.dynamics.limits import contact_torque_limit_nm
    from cmsim.io.transmission_file import load_drivetrain

    limit = contact_torque_limit_nm(load_drivetrain(IDLER).mesh_pair("m1"))
    args = ["--torque-nm", "40", "--mesh-torque-nm", f"{limit * 1.01:.6g}", *RUN]
    code, out, err = _cli("simulate", "--transmission", str(IDLER), *args)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert err.startswith("cmsim: error: --mesh-torque-nm: ") and "gear 'g_in'" in err and f"{limit:.6g} N m" in err
