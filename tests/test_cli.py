"""The command line: help, version, geometry output and one-line errors with exit code 2."""

import json

import pytest
from cli_helpers import cmsim

from cmsim import __version__
from cmsim.cli import run


def test_version_and_help():
    out = cmsim("--version")
    assert out.returncode == 0 and __version__ in out.stdout
    out = cmsim("--help")
    assert out.returncode == 0
    assert "geometry" in out.stdout and "Tooth, mesh and bearing geometry" in out.stdout


def test_geometry_json(capsys):
    assert run(["geometry", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for gear in ("gear1", "gear2"):
        for key in (
            "pitch_radius_m",
            "base_radius_m",
            "tip_radius_m",
            "root_radius_m",
            "form_radius_m",
            "sap_radius_m",
        ):
            assert data[gear][key] > 0
    assert 1.0 < data["contact_ratio"] < data["contact_ratio_sharp_tips"]
    b = data["bearings"]["1b1"]
    assert b["diametral_clearance_m"] == pytest.approx(15e-6, rel=1e-9)
    for key in ("pitch_diameter_m", "ftf_order", "bpfo_order", "bpfi_order", "bsf_order"):
        assert b[key] > 0
    assert set(data["bearings"]) == {"1b1", "1b2", "2b1", "2b2"}


@pytest.mark.slow
def test_geometry_plot_and_transmission_file(tmp_path, capsys):
    cfg = tmp_path / "t.toml"
    cfg.write_text('preset = "paper"\n[gears]\nteeth = 30\n')
    png = tmp_path / "tooth.png"
    assert run(["geometry", "--transmission", str(cfg), "--plot", str(png), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["gear1"]["teeth"] == 30
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
@pytest.mark.parametrize(
    "args, words",
    [
        (["geometry", "--transmission", "missing.toml"], ["missing.toml"]),
        (["geometry", "--plot", "out.jpg"], ["--plot", ".png"]),
        (["geometry", "--plot", "no/such/dir/out.png"], ["--plot", "does not exist"]),
        (["geometry", "--bogus"], ["--bogus"]),
        (["nosuchcommand"], ["nosuchcommand"]),
    ],
)
def test_bad_arguments_one_line_exit_2(tmp_path, args, words):
    out = cmsim(*args, cwd=tmp_path)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert "Traceback" not in out.stderr
    for w in words:
        assert w in lines[0]


@pytest.mark.slow
def test_bad_transmission_value_names_the_field(tmp_path):
    cfg = tmp_path / "bad.toml"
    cfg.write_text("[gear1]\nteeth = 8\n")
    out = cmsim("geometry", "--transmission", str(cfg), cwd=tmp_path)
    assert out.returncode == 2
    assert "gear1.teeth" in out.stderr and len(out.stderr.strip().splitlines()) == 1


def test_plot_path_errors_name_the_option_given(tmp_path, capsys):
    assert run(["geometry", "--plot", str(tmp_path / "missing" / "g.png")]) == 2
    assert capsys.readouterr().err.startswith("cmsim: error: --plot:")
    (tmp_path / "ds").mkdir()
    assert run(["plot", str(tmp_path / "ds"), "--kind", "spectrum", "-o", str(tmp_path / "missing" / "s.png")]) == 2
    assert capsys.readouterr().err.startswith("cmsim: error: -o:")
