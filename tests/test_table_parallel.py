"""Per-tooth mesh tables built over a process pool: the same table bit for bit as the serial build."""

import dataclasses
import math
import sys

import numpy as np
import pytest

import cmsim.faults.gear as gf
from cmsim.contact.ltca import ContactModel
from cmsim.stiffness import build_mesh_table
from cmsim.stiffness.build import _placement
from cmsim.transmission import paper_transmission

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the pool forks (Linux)")


def _coprime(z1: int = 19, z2: int = 20):
    p = paper_transmission()
    return dataclasses.replace(
        p, gear1=dataclasses.replace(p.gear1, teeth=z1), gear2=dataclasses.replace(p.gear2, teeth=z2)
    )


def _same(a, b) -> bool:
    x, y = a.to_arrays(), b.to_arrays()
    return x.keys() == y.keys() and all(
        x[k].dtype == y[k].dtype and x[k].shape == y[k].shape and x[k].tobytes() == y[k].tobytes() for k in x
    )


@pytest.mark.parametrize(
    ("transmission", "faults"),
    [
        # hunting teeth, a faulty tooth on each gear: lcm(19, 20) = 380 pitch offsets, shared placements
        (_coprime(), (gf.RootCrack(gear=1, tooth=0, depth_m=1e-3), gf.RootCrack(gear=2, tooth=5, depth_m=1.5e-3))),
        # a fault of the whole gear: every one of the 28 offsets solved
        (paper_transmission(), (gf.Eccentricity(gear=1, eccentricity_m=20e-6),)),
    ],
    ids=["coprime-two-cracks", "eccentricity"],
)
def test_pool_build_is_bit_identical_to_the_serial_one(transmission, faults):
    serial = build_mesh_table(transmission, 60.0, positions=16, faults=faults, workers=1)
    pooled = build_mesh_table(transmission, 60.0, positions=16, faults=faults, workers=2)
    z1, z2 = transmission.gear1.teeth, transmission.gear2.teeth
    assert serial.curves.shape[1] == math.lcm(z1, z2)
    assert _same(serial, pooled)
    # and a pair curve of the faulty tooth differs from a healthy one (the table is per tooth indeed)
    k = serial.curves[0, :, 0]
    assert not np.allclose(k[0], k[1], equal_nan=True)


def test_progress_counts_the_distinct_analyses_and_estimates_first():
    t = _coprime()
    faults = (gf.RootCrack(gear=1, tooth=0, depth_m=1e-3),)
    calls = []
    build_mesh_table(t, 60.0, positions=16, faults=faults, workers=2, progress=lambda *a: calls.append(a))
    done, total, estimate = calls[0]
    assert done == 1 and estimate > 0 and math.isfinite(estimate)
    assert [c[0] for c in calls] == list(range(1, total + 1))
    assert all(c[1] == total for c in calls)
    # the analyses are those of the distinct placements of the faulty tooth among the candidates
    # (offset 0, then each later placement once), far fewer than the 380 pitch offsets
    model = ContactModel(t, faults=faults)
    pair = model.pair
    theta = pair.gear1_rotation_for_contact_rad(pair.start_of_contact_m) + np.arange(16) * 2 * math.pi / 19 / 16
    slots = model.solve(theta, 60.0).geometry
    placements = {_placement(model, slots, m) for m in range(1, 380)}
    assert total == 1 + len(placements) < 380 / 10


def test_healthy_table_has_one_analysis_and_no_pool():
    calls = []
    table = build_mesh_table(
        paper_transmission(), 60.0, positions=16, workers=None, progress=lambda *a: calls.append(a)
    )
    assert table.curves.shape[1] == 1 and [c[:2] for c in calls] == [(1, 1)]


def test_a_long_build_prints_its_estimate_first_and_a_short_one_nothing():
    import io

    from cmsim.io.mesh_tables import LONG_BUILD_S, BuildReport

    out = io.StringIO()
    report = BuildReport("mesh table at 60 N m", stream=out)
    report(1, 40, 3 * LONG_BUILD_S)
    for done in range(2, 41):
        report(done, 40, math.nan)
    report.close()
    lines = out.getvalue().splitlines()
    assert len(lines) == 1 and "mesh table at 60 N m: 40 contact analyses" in lines[0] and "about 60 s" in lines[0]
    quiet = io.StringIO()
    short = BuildReport("mesh table", stream=quiet)
    short(1, 40, 0.5 * LONG_BUILD_S)
    short.close()
    assert quiet.getvalue() == ""


def test_mesh_table_reports_a_long_build_on_stderr(monkeypatch, capsys):
    from cmsim.io import mesh_tables

    monkeypatch.setattr(mesh_tables, "LONG_BUILD_S", 0.0)  # every build is "long"
    faults = (gf.RootCrack(gear=1, tooth=0, depth_m=1e-3),)
    mesh_tables.mesh_table(_coprime(), 60.0, positions=16, faults=faults, cache=False, workers=1)
    err = capsys.readouterr().err
    assert "mesh table at 60 N m:" in err and "contact analyses" in err and "about" in err


def test_one_worker_starts_no_pool(monkeypatch):
    import concurrent.futures

    def no_pool(*args, **kwargs):
        raise AssertionError("a pool was started")

    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", no_pool)
    faults = (gf.Eccentricity(gear=1, eccentricity_m=20e-6),)
    table = build_mesh_table(paper_transmission(), 60.0, positions=16, faults=faults, workers=1)
    assert table.curves.shape[1] == 28
    with pytest.raises(AssertionError, match="a pool was started"):
        build_mesh_table(paper_transmission(), 60.0, positions=16, faults=faults, workers=2)
