"""FE influence tensors: data for the contact model, kept on disk only by cmsim.io.fe_cache.

The contact model (physics) takes the tensors or computes them, and touches no disk; the cache
and ``--no-cache`` reach the tensors through the io layer, as they reach the mesh tables. The FE
solve itself is replaced by a stand-in tensor (a constant compliance on each tooth, no coupling),
so these tests check where tensors come from and go, in seconds; tests/test_fe_compliance.py checks
the tensors.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cmsim.contact import ContactModel
from cmsim.contact.fe_compliance import FEInfluence, FESettings
from cmsim.errors import InputError
from cmsim.io.fe_cache import pair_influences
from cmsim.io.mesh_tables import mesh_table
from cmsim.transmission import paper_transmission

SMALL = FESettings(density=2, sector_teeth=7)
#: compliance of the stand-in tensor [m/N] (the order of a tooth of the paper's gears)
COMPLIANCE_M_PER_N = 1e-8


@pytest.fixture(autouse=True)
def computed(monkeypatch) -> list:
    """Replace the FE solve by a stand-in tensor; the list holds one entry per tensor computed."""
    calls = []

    def stand_in(tooth, gear, plane, settings=None):
        settings = settings or FESettings()
        calls.append((tooth.teeth, plane))
        k, d = 8, settings.neighbours
        radius = np.linspace(tooth.form_radius_m, tooth.tip_radius_m, k)
        tensor = np.zeros((2 * d + 1, 2, 2, k, k, 2, 2))
        tensor[d] = COMPLIANCE_M_PER_N * np.eye(2)  # own tooth only, isotropic
        return FEInfluence(radius, tensor, tooth.teeth, {"dofs": 0, "model_version": "stand-in"})

    monkeypatch.setattr("cmsim.contact.ltca.gear_fe_influence", stand_in)
    monkeypatch.setattr("cmsim.io.fe_cache.gear_fe_influence", stand_in)
    return calls


def _files(folder) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


@pytest.fixture
def cache_env(tmp_path, monkeypatch):
    """The default cache folder of this test, empty."""
    folder = tmp_path / "cache"
    folder.mkdir()
    monkeypatch.setenv("CMSIM_CACHE_DIR", str(folder))
    return folder


def test_the_contact_model_computes_its_fe_tensors_without_touching_disk(cache_env, computed):
    model = ContactModel(paper_transmission(), method="fe", fe=SMALL)
    assert model.compliance1.influence is model.compliance2.influence  # equal gears: one tensor
    assert computed == [(28, "plane_strain")]
    assert _files(cache_env) == []


def test_given_tensors_are_used_as_they_are(tmp_path, computed):
    paper = paper_transmission()
    tensors = pair_influences(paper, "plane_strain", SMALL, folder=tmp_path)
    model = ContactModel(paper, method="fe", fe=SMALL, influence=tensors)
    assert model.compliance1.influence is tensors[0] and model.compliance2.influence is tensors[1]
    assert len(computed) == 1


def test_no_cache_reaches_the_fe_tensors(cache_env, computed):
    mesh_table(paper_transmission(), 100.0, positions=8, method="fe", fe=SMALL, cache=False)
    mesh_table(paper_transmission(), 100.0, positions=8, method="fe", fe=SMALL, cache=False)
    assert _files(cache_env) == []
    assert len(computed) == 2  # computed again for each table: nothing kept


def test_the_cache_keeps_one_tensor_for_two_equal_gears_beside_the_table(tmp_path, computed):
    paper = paper_transmission()
    table, hit = mesh_table(paper, 100.0, positions=8, method="fe", fe=SMALL, folder=tmp_path)
    files = _files(tmp_path)
    assert not hit
    assert [f.split("/")[0] for f in files] == ["influence", "mesh_tables"]
    again, hit = mesh_table(paper, 100.0, positions=8, method="fe", fe=SMALL, folder=tmp_path)
    assert hit and _files(tmp_path) == files
    np.testing.assert_array_equal(again.curves, table.curves)
    _, hit = mesh_table(paper, 50.0, positions=8, method="fe", fe=SMALL, folder=tmp_path)
    assert not hit and len(computed) == 1  # a new table, its tensors read back from the cache
    assert len(_files(tmp_path)) == 3


def test_tensors_that_do_not_fit_the_model_are_refused():
    paper = paper_transmission()
    tensors = pair_influences(paper, "plane_strain", SMALL, cache=False)
    with pytest.raises(InputError, match="influence"):
        ContactModel(paper, influence=tensors)  # method analytic
    fewer = dataclasses.replace(paper.gear1, teeth=30)
    other = dataclasses.replace(paper, gear1=fewer, gear2=fewer)
    with pytest.raises(InputError, match="28 teeth"):
        ContactModel(other, method="fe", fe=SMALL, influence=tensors)
