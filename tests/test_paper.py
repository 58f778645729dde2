"""``cmsim paper``: the seed's sections 4 and 5 (figures 3-8) on a reduced study.

The study here has two torques (10 and 100 N m, the seed's extremes), two
friction coefficients and records of two shaft revolutions; the numbers are
checked against physics from outside the code (torque and force balance,
the Hertz law of the balls, the GMF of 28 teeth at 1000 rpm) and against the
seed's findings (figure 3: the 10 N m table overestimates the DTE; figure 5:
friction widens the orbit off the line of action; figure 8: 2 x GMF leads at
low torque, 5 x GMF at high torque).
"""

import json
import math

import numpy as np
import pytest
from cli_helpers import cmsim
from scipy.optimize import brentq

from cmsim.errors import InputError
from cmsim.studies.paper import (
    PaperOptions,
    paper_study,
    plan_runs,
    study_numbers,
)
from cmsim.transmission import paper_transmission

pytestmark = pytest.mark.slow  # every test reads the reduced study (about a minute of runs) or runs the command line

#: GMF of the paper's 28-tooth pinion at 1000 rpm [Hz] (seed section 5)
GMF_HZ = 28 * 1000.0 / 60.0

REDUCED = {
    "torques_nm": (10.0, 100.0),
    "frictions": (0.0, 0.05),
    "duration_s": 0.12,  # two revolutions of shaft 1
    "settle_s": 0.1,
    "quasi_static_duration_s": 0.25,
}


@pytest.fixture(scope="module")
def study():
    return paper_study(PaperOptions(**REDUCED, workers=1))


@pytest.fixture(scope="module")
def numbers(study):
    return study_numbers(study)


def _sweep(numbers, figure, torque):
    return next(row for row in numbers[figure]["torques"] if row["torque_nm"] == torque)


def test_report_files_are_valid_and_do_not_depend_on_the_workers(tmp_path, numbers):
    out = tmp_path / "report"
    args = ["paper", "-o", str(out), "--torque-nm", "10", "--torque-nm", "100"]
    proc = cmsim(*args, "--duration-s", "0.12", "--settle-s", "0.1", "--workers", "2")
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""  # no progress bar in a pipe
    pngs = sorted(out.glob("*.png"))
    assert [p.name[:4] for p in pngs] == ["fig3", "fig4", "fig5", "fig6", "fig7", "fig8"]
    for p in pngs:
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
        assert width > 300 and height > 300
    report = json.loads((out / "report.json").read_text())
    text = (out / "report.md").read_text()
    for k in range(3, 9):
        assert f"## Figure {k}:" in text
    for link in (line.split("](")[1].rstrip(")") for line in text.splitlines() if line.startswith("![")):
        assert (out / link).is_file()
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == [".cmsim-report"]  # the listing, no staging
    # the sweep runs of the 2-worker CLI run and the 1-worker study in this process agree exactly
    assert report["figure8"] == numbers["figure8"]
    assert report["figure7"] == numbers["figure7"]
    assert report["figure3"]["curves"] == numbers["figure3"]["curves"]


def test_largest_line_of_the_bearing_force_spectrum_sits_on_a_gmf_harmonic(study):
    for torque in (10.0, 100.0):
        r = study[f"sweep:{torque:g}"]
        assert r.gmf_hz == pytest.approx(GMF_HZ)
        freqs = r.spectrum_orders * r.gmf_hz
        bin_hz = freqs[1] - freqs[0]
        assert bin_hz == pytest.approx(1.0 / 0.12, rel=1e-3)
        above = freqs > 0.25 * GMF_HZ
        top = freqs[above][np.argmax(r.spectrum_n[above])]
        order = top / GMF_HZ
        assert abs(order - round(order)) * GMF_HZ <= 0.5 * bin_hz


def test_leading_gmf_harmonic_follows_the_seed(numbers):
    """Seed figure 8: 2 x GMF leads at low torque, 5 x GMF at high torque (here by 6 % at 100 N m)."""
    low, high = _sweep(numbers, "figure8", 10.0), _sweep(numbers, "figure8", 100.0)
    assert low["leading_harmonic"] == 2
    assert high["leading_harmonic"] == 5
    h = np.array(low["harmonics_n"])
    assert h[1] > 3 * np.delete(h, 1).max()
    assert max(low["half_record_drift"], high["half_record_drift"]) < 0.01  # stationary records


def test_a_pair_alone_in_contact_carries_the_whole_load(numbers):
    """Quasi-statically a pair alone in contact carries T / r_b; on average so does the mesh at speed."""
    rows = {row["torque_nm"]: row for row in numbers["figure6"]["torques"]}
    rb = paper_transmission().gear1.base_radius_m
    for torque, row in rows.items():
        assert row["normaliser_n"] == pytest.approx(torque / rb, rel=1e-12)
        assert row["quasi_static_single_contact_mean"] == pytest.approx(1.0, abs=0.02)
        assert row["quasi_static_pair_force_max"] == pytest.approx(1.0, abs=0.02)
        assert row["mesh_force_mean"] == pytest.approx(1.0, abs=0.005)  # mean torque balance
    # seed figure 6: the higher torque shortens single contact
    assert rows[100.0]["quasi_static_single_contact_fraction"] < rows[10.0]["quasi_static_single_contact_fraction"]


def test_mesh_table_at_the_wrong_torque_overestimates_the_dte(numbers):
    """Seed figure 3: at 100 N m the 10 N m table overestimates the DTE (the seed gives no figure):
    by more than 3 %, and by more than ten times the right table's difference from the original model."""
    diffs = numbers["figure3"]["relative_differences"]
    diff = next(d for d in diffs if d["curve"] == "wrong_table" and d["against"] == "table")
    right = next(d for d in diffs if d["curve"] == "table" and d["against"] == "original")
    for key in ("dte_rms", "dte_ac_rms"):
        assert diff[key] > max(0.03, 10 * abs(right[key]))


def test_table_at_the_run_torque_reproduces_the_original_model(numbers):
    """Seed figure 3: the table at the run's torque gives practically the DTE of the original model."""
    diff = next(d for d in numbers["figure3"]["relative_differences"] if d["curve"] == "table")
    assert diff["against"] == "original"
    assert abs(diff["dte_rms"]) < 0.05


def _hertz_radius(bearing, force_n: float) -> float:
    """Ring displacement [m] under a radial load: sum_j K (r cos psi_j - c)^1.5 cos psi_j = F, mean over ball phase."""
    k, z, c = bearing.contact_stiffness_n_per_m1_5, bearing.balls, bearing.radial_play_m

    def excess(r, phase):
        psi = phase + 2 * np.pi * np.arange(z) / z
        return np.sum(k * np.clip(r * np.cos(psi) - c, 0, None) ** 1.5 * np.cos(psi)) - force_n

    phases = np.linspace(0, 2 * np.pi / z, 12, endpoint=False)
    return float(np.mean([brentq(excess, c, c + 1e-3, args=(p,)) for p in phases]))


def test_orbits_sit_where_the_bearing_loads_put_them(study, numbers):
    transmission = paper_transmission()
    rb = transmission.gear1.base_radius_m
    for torque in (10.0, 100.0):
        run = study[f"sweep:{torque:g}"]
        # the bearings of shaft 1 take the mesh force T / r_b
        total = np.add(run.bearing_force_mean_n["1b1"], run.bearing_force_mean_n["1b2"])
        assert np.hypot(*total) == pytest.approx(torque / rb, rel=0.005)
        row = next(r for r in numbers["figure4"]["torques"] if r["torque_nm"] == torque)
        for node in ("1b1", "1b2", "2b1", "2b2"):
            b = row["bearings"][node]
            play = transmission.bearings[node].radial_play_m
            assert b["mean_radius_m"] > play
            assert b["mean_radius_m"] == pytest.approx(
                _hertz_radius(transmission.bearings[node], b["force_mean_n"]), rel=0.03
            )
            assert (
                math.hypot(b["mean_x_m"] - b["static_x_m"], b["mean_y_m"] - b["static_y_m"]) < 0.05 * b["mean_radius_m"]
            )


def test_friction_widens_the_orbit_off_the_line_of_action(numbers):
    """Seed figure 5."""
    rows = {row["friction"]: row["bearings"]["1b1"] for row in numbers["figure5"]["frictions"]}
    assert rows[0.05]["oloa_pp_m"] > 2.0 * rows[0.0]["oloa_pp_m"]
    assert rows[0.05]["loa_pp_m"] == pytest.approx(rows[0.0]["loa_pp_m"], rel=0.25)


def test_figure_3_has_the_original_model_and_both_tables(numbers):
    assert "dte:original" in plan_runs(PaperOptions(**REDUCED))
    assert numbers["original_model_available"]
    assert len(numbers["figure3"]["curves"]) == 3


def test_a_failed_write_leaves_nothing_behind(tmp_path, study, monkeypatch):
    import cmsim.studies.paper_figures as plots
    from cmsim.studies.paper_report import write_paper_report

    def broken(study, folder):
        plots._figure3(study, folder / plots.FIGURES[3])
        raise InputError("plot", "disk full")

    monkeypatch.setattr(plots, "plot_paper_figures", broken)
    with pytest.raises(InputError, match="disk full"):
        write_paper_report(study, tmp_path / "new")
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "report.md").write_text("previous")
    with pytest.raises(InputError):
        write_paper_report(study, tmp_path / "old")
    assert [p.name for p in (tmp_path / "old").iterdir()] == ["report.md"]
    assert (tmp_path / "old" / "report.md").read_text() == "previous"


def test_bad_output_paths_and_options_exit_2_with_one_line(tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    for args in (
        ["-o", str(a_file)],
        ["-o", str(a_file / "sub")],
        ["-o", str(tmp_path / "missing" / "sub")],
        ["-o", "/proc/cmsim-report"],
        ["-o", str(tmp_path / "r"), "--duration-s", "0.01"],
        ["-o", str(tmp_path / "r"), "--torque-nm", "-5"],
        ["-o", str(tmp_path / "r"), "--workers", "0"],
    ):
        proc = cmsim("paper", *args, timeout=60)
        assert proc.returncode == 2, (args, proc.stderr)
        assert proc.stderr.startswith("cmsim: error: ") and proc.stderr.count("\n") == 1, proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


def test_report_draws_the_original_model_and_both_tables_as_three_runs(tmp_path, study):
    """Figure 3 of the report: three curves from three distinct runs (the original model's among them)."""
    from cmsim.studies.paper_report import write_paper_report

    assert study["dte:original"].spec.original and not study["dte:table"].spec.original
    assert study["dte:original"].spec != study["dte:table"].spec != study["dte:wrong_table"].spec
    write_paper_report(study, tmp_path / "r")
    numbers = json.loads((tmp_path / "r" / "report.json").read_text())
    curves = {c["role"]: c for c in numbers["figure3"]["curves"]}
    assert list(curves) == ["original", "table", "wrong_table"]
    for role, curve in curves.items():
        assert curve["dte_rms_m"] == study[f"dte:{role}"].dte_rms_m
    # two models, two records: their DTEs differ (within 5 %: test_table_at_the_run_torque_reproduces...)
    assert curves["table"]["dte_rms_m"] != curves["original"]["dte_rms_m"]
    assert curves["wrong_table"]["dte_rms_m"] != curves["table"]["dte_rms_m"]
    differences = {(d["curve"], d["against"]): d for d in numbers["figure3"]["relative_differences"]}
    assert set(differences) == {("table", "original"), ("wrong_table", "original"), ("wrong_table", "table")}
    for (curve, against), d in differences.items():
        a, b = curves[curve]["dte_rms_m"], curves[against]["dte_rms_m"]
        assert d["dte_rms"] == pytest.approx(a / b - 1.0, rel=1e-9)
    text = (tmp_path / "r" / "report.md").read_text()
    assert "| original model |" in text and "not available" not in text
