"""Plane finite-element tooth compliance: beam theory, convergence, ISO 6336-1, coupling, rim.

Literature tier. Sources: S. P. Timoshenko & J. N. Goodier, Theory of
Elasticity, 3rd ed. (1970), sec. 21 (cantilever under end shear); ISO
6336-1:2006 method B (c', c_gamma_alpha, the band of tests/test_contact_literature.py);
the torsion of an annular disc held at its bore (Timoshenko & Goodier sec. 30:
u_theta = T r / (4 pi G b) (1/r_i^2 - 1/r^2)).
"""

import dataclasses
import math

import numpy as np
import pytest
from skfem import FacetBasis, LinearForm, MeshQuad, asm
from test_contact_literature import iso6336_stiffness

from cmsim.contact import ContactModel
from cmsim.contact.fe_compliance import FECompliance, FESettings
from cmsim.errors import InputError
from cmsim.fe.elasticity import PlaneElasticBody
from cmsim.fe.gear_mesh import gear_mesh
from cmsim.geometry import pair_geometry
from cmsim.io.fe_cache import cached_fe_influence, pair_influences
from cmsim.io.mesh_tables import mesh_table
from cmsim.stiffness import single_pair_stiffness
from cmsim.transmission import paper_transmission

E, NU = 210e9, 0.3


def test_cantilever_strip_matches_timoshenko_beam_with_shear():
    # plane stress strip L x H x b, clamped at x = 0, parabolic shear P at x = L
    length, height, width, load = 0.05, 0.01, 0.01, 1000.0
    mesh = MeshQuad.init_tensor(np.linspace(0, length, 21), np.linspace(-height / 2, height / 2, 5))
    body = PlaneElasticBody(mesh.p.T, mesh.t.T, lambda x: x[0] < 1e-12, E, NU, width, "plane_stress")
    end = FacetBasis(body.mesh, body.basis.elem, facets=body.mesh.facets_satisfying(lambda x: x[0] > length - 1e-12))

    @LinearForm
    def shear(v, w):
        tau = 1.5 * load / (height * width) * (1.0 - (2.0 * w.x[1] / height) ** 2)
        return tau * v[1] * width

    f = asm(shear, end)
    u = np.zeros(body.dofs)
    u[body.free_dofs] = body._lu.solve(f[body.free_dofs])
    tip = body.probe(np.array([[length, 0.0]]), u[:, None])[0, 1, 0]
    inertia, area, shear_modulus = width * height**3 / 12, width * height, E / (2 * (1 + NU))
    timoshenko = load * length**3 / (3 * E * inertia) + load * length / (5 / 6 * shear_modulus * area)
    assert tip == pytest.approx(timoshenko, rel=0.02)
    # the shear term matters at this slenderness: Euler-Bernoulli alone is more than 2 % off
    assert abs(tip / (load * length**3 / (3 * E * inertia)) - 1) > 0.02


@pytest.fixture(scope="module")
def fe_model(paper):
    return _fe_model(paper)


def _fe_model(transmission, fe=None):
    """The FE contact model with the influence tensors of the test run's cache (computed once)."""
    return ContactModel(transmission, method="fe", fe=fe, influence=pair_influences(transmission, "plane_strain", fe))


@pytest.fixture(scope="module")
def analytic_model(paper):
    return ContactModel(paper)


def _flank_loads(tooth, radii_m):
    """Points and unit load directions (into the tooth) on the left flank at the given radii."""
    from cmsim.contact.fe_compliance import _profile_along_radius

    p, n = _profile_along_radius(tooth, np.asarray(radii_m))
    mirror = np.array([-1.0, 1.0])
    return p * mirror, -n * mirror


@pytest.mark.slow
def test_single_pair_stiffness_converges_under_mesh_refinement(paper):
    # sector of 7 teeth (cut faces held) so that the study stays quick; densities 2, 3, 4
    values = []
    for density in (2, 3, 4):
        model = ContactModel(paper, method="fe", fe=FESettings(density=density, sector_teeth=7))
        values.append(single_pair_stiffness(model, 100.0))
    k2, k3, k4 = values
    assert abs(k4 - k3) / k4 < 0.01
    assert abs(k3 - k2) / k3 < 0.01
    # observed order p from e23 / e34 = (h2^p - h3^p) / (h3^p - h4^p), h = 1 / density
    ratio = (k3 - k2) / (k4 - k3)
    assert ratio > 1.0  # the changes shrink
    p = next(p for p in np.arange(0.5, 8.0, 0.01) if (2.0**-p - 3.0**-p) / (3.0**-p - 4.0**-p) >= ratio)
    assert p > 1.0


@pytest.mark.slow
def test_fe_and_analytic_agree_within_15_percent_and_iso_band(paper, paper_pair, fe_model, analytic_model):
    c_single, c_mesh = iso6336_stiffness(28, 28, 0, 0, 1.25, 20, paper_pair.contact_ratio_sharp_tips, 6.35)
    fe_table, _ = mesh_table(paper, 100.0, method="fe")
    an_table, _ = mesh_table(paper, 100.0)
    fe_single = single_pair_stiffness(fe_model, 100.0)
    an_single = single_pair_stiffness(analytic_model, 100.0)
    assert fe_table.meta["method"] == "fe"
    assert fe_single == pytest.approx(an_single, rel=0.15)
    assert fe_table.mesh_stiffness_mean_n_per_m == pytest.approx(an_table.mesh_stiffness_mean_n_per_m, rel=0.15)
    for value, iso in ((fe_single, c_single), (an_single, c_single)):
        assert value == pytest.approx(iso, rel=0.25)
    for table in (fe_table, an_table):
        assert table.mesh_stiffness_mean_n_per_m == pytest.approx(c_mesh, rel=0.25)
    assert np.max(fe_table.torque_error) < 1e-9


class _Uncoupled:
    """An FE compliance with the coupling between teeth removed (the analytic model's assumption)."""

    def __init__(self, inner):
        self.inner = inner

    def matrix(self, teeth, points, directions):
        teeth = np.asarray(teeth)
        return np.where(teeth[:, None] == teeth[None, :], self.inner.matrix(teeth, points, directions), 0.0)


@pytest.mark.slow
def test_coupling_is_why_fe_single_pair_is_stiffer_but_mesh_stiffness_agrees(paper):
    from cmsim.stiffness.build import build_mesh_table

    coupled = _fe_model(paper)
    uncoupled = _fe_model(paper)
    uncoupled.compliance1 = _Uncoupled(coupled.compliance1)
    uncoupled.compliance2 = _Uncoupled(coupled.compliance2)
    analytic = build_mesh_table(paper, 100.0).mesh_stiffness_mean_n_per_m
    with_coupling = build_mesh_table(paper, 100.0, model=coupled).mesh_stiffness_mean_n_per_m
    without = build_mesh_table(paper, 100.0, model=uncoupled).mesh_stiffness_mean_n_per_m
    single_gain = single_pair_stiffness(coupled, 100.0) / single_pair_stiffness(ContactModel(paper), 100.0)
    # single contact: no neighbour loaded, coupling plays no part
    assert single_pair_stiffness(uncoupled, 100.0) == pytest.approx(single_pair_stiffness(coupled, 100.0), rel=1e-9)
    # without coupling the FE mesh stiffness would be as much above the analytic one as its single pair
    assert without / analytic == pytest.approx(single_gain, rel=0.05)
    # the deflection of the loaded neighbour takes most of that back
    assert with_coupling / analytic - 1 < 0.5 * (single_gain - 1)


def _influence(gear, settings=None):
    settings = settings or FESettings()
    pair = pair_geometry(dataclasses.replace(paper_transmission(), gear1=gear, gear2=gear))
    return pair.tooth1, cached_fe_influence(pair.tooth1, gear, "plane_strain", settings)[0]


@pytest.mark.slow
def test_gear_body_under_loads_on_every_tooth_twists_as_a_disc_held_at_its_bore(paper, paper_pair):
    # equal tangential loads on all teeth: the rim turns as an annulus under a torque T at its rim,
    # u_theta(r) = T r / (4 pi G b) (1 / r_i^2 - 1 / r^2) (Timoshenko & Goodier, sec. 30)
    g, tooth = paper.gear1, paper_pair.tooth1
    mesh = gear_mesh(tooth, g.bore_radius_m, density=2)
    body = PlaneElasticBody(mesh.points_m, mesh.quads, mesh.fixed, E, NU, g.face_width_m, "plane_strain")
    rhs = np.zeros(body.dofs)
    force = 100.0
    torque = 0.0
    for k in mesh.teeth:
        tip = mesh.points_m[mesh.flank_vertices[(k, 1)][-1]]  # a node on each tooth's right flank
        dofs = body.node_dofs(tip[None, :])[0]
        t = np.array([tip[1], -tip[0]]) / np.hypot(*tip)  # clockwise tangent
        rhs[dofs] += force * t
        torque += force * np.hypot(*tip)
    u = np.zeros(body.dofs)
    u[body.free_dofs] = body._lu.solve(rhs[body.free_dofs])
    shear_modulus = E / (2 * (1 + NU))
    for r in (0.5 * (g.bore_radius_m + tooth.root_radius_m), tooth.root_radius_m - g.module_m):
        angles = np.linspace(0, 2 * np.pi, 13)[:-1]
        pts = r * np.stack([np.sin(angles), np.cos(angles)], axis=-1)
        disp = body.probe(pts, u[:, None])[:, :, 0]
        u_theta = np.mean(disp[:, 0] * np.cos(angles) - disp[:, 1] * np.sin(angles))
        expected = torque * r / (4 * math.pi * shear_modulus * g.face_width_m) * (1 / g.bore_radius_m**2 - 1 / r**2)
        assert u_theta == pytest.approx(expected, rel=0.02)


@pytest.mark.slow
def test_a_load_deflects_the_neighbours_less_with_distance(paper, paper_pair):
    tooth, influence = _influence(paper.gear1)
    fe = FECompliance(influence)
    p, f = _flank_loads(tooth, [tooth.pitch_radius_m])
    teeth = np.arange(0, 4)
    c = fe.matrix(teeth, np.repeat(p, 4, axis=0), np.repeat(f, 4, axis=0))
    own, neighbours = c[0, 0], c[1:, 0]
    assert np.all(neighbours > 0.05 * own)
    assert np.all(np.diff(neighbours) < 0)
    # the analytic model has no coupling at all
    analytic = ContactModel(paper).compliance1.matrix(teeth, np.repeat(p, 4, axis=0), np.repeat(f, 4, axis=0))
    assert np.all(analytic[1:, 0] == 0.0)


@pytest.mark.slow
def test_a_thinner_rim_held_at_its_bore_is_stiffer_and_couples_less(paper):
    # held at the bore, a thinner rim leaves less body to twist and to bend under the tooth:
    # the direction of Sainsot et al.'s published fit (analytic model) and of the disc torsion
    # u_theta ~ (1/r_i^2 - 1/r^2); both models must agree on it
    g = paper.gear1
    results = []
    for bore in (g.bore_radius_m, 0.03):
        gear = dataclasses.replace(g, bore_radius_m=bore)
        tooth, influence = _influence(gear)
        p, f = _flank_loads(tooth, [tooth.pitch_radius_m])
        c = FECompliance(influence).matrix(np.array([0, 1]), np.repeat(p, 2, axis=0), np.repeat(f, 2, axis=0))
        analytic = ContactModel(dataclasses.replace(paper, gear1=gear, gear2=gear)).compliance1
        results.append((c[0, 0], c[1, 0] / c[0, 0], analytic.matrix(np.array([0]), p, f)[0, 0]))
    (own_thick, coupling_thick, an_thick), (own_thin, coupling_thin, an_thin) = results
    assert own_thin < 0.9 * own_thick and an_thin < an_thick
    assert coupling_thin < 0.7 * coupling_thick


@pytest.mark.slow
def test_influence_matrices_are_cached_on_disk(paper, paper_pair, tmp_path):
    settings = FESettings(density=2, sector_teeth=7)
    first, hit1 = cached_fe_influence(paper_pair.tooth1, paper.gear1, "plane_strain", settings, folder=tmp_path)
    second, hit2 = cached_fe_influence(paper_pair.tooth1, paper.gear1, "plane_strain", settings, folder=tmp_path)
    assert (hit1, hit2) == (False, True)
    np.testing.assert_array_equal(first.tensor, second.tensor)
    stress, hit3 = cached_fe_influence(paper_pair.tooth1, paper.gear1, "plane_stress", settings, folder=tmp_path)
    assert not hit3  # the plane model is part of the key
    p, f = _flank_loads(paper_pair.tooth1, [paper_pair.tooth1.pitch_radius_m])
    strain_c = FECompliance(first).matrix(np.array([0]), p, f)[0, 0]
    stress_c = FECompliance(stress).matrix(np.array([0]), p, f)[0, 0]
    assert stress_c > strain_c  # plane stress is the more compliant model


def test_bad_fe_input_is_refused(paper, paper_pair):
    tooth = paper_pair.tooth1
    with pytest.raises(InputError, match="too coarse to resolve the fillet.*>= 2"):
        gear_mesh(tooth, paper.gear1.bore_radius_m, density=1)
    with pytest.raises(InputError, match="bore_radius_m.*below the root radius"):
        gear_mesh(tooth, tooth.root_radius_m * 1.01, density=2)
    with pytest.raises(InputError, match="fe_sector_teeth"):
        FESettings(sector_teeth=4)
    with pytest.raises(InputError, match="fe_density"):
        FESettings(density=0)
    with pytest.raises(InputError, match="root crack"):
        from cmsim.faults.gear import RootCrack

        ContactModel(paper, method="fe", faults=(RootCrack(1, 0, 1e-3),))
    with pytest.raises(InputError, match="method"):
        ContactModel(paper, method="bem")


def test_sector_and_whole_gear_meshes_share_the_loaded_tooth(paper, paper_pair):
    whole = gear_mesh(paper_pair.tooth1, paper.gear1.bore_radius_m, density=2)
    sector = gear_mesh(paper_pair.tooth1, paper.gear1.bore_radius_m, density=2, sector_teeth=7)
    assert len(whole.teeth) == 28 and len(sector.teeth) == 7
    assert len(whole.quads) == 4 * len(sector.quads)
    np.testing.assert_allclose(
        whole.points_m[whole.flank_vertices[(0, 0)]], sector.points_m[sector.flank_vertices[(0, 0)]]
    )
    # area of the meshed gear against the generated outline (shoelace of the tooth, annulus of the body)
    p = whole.points_m[whole.quads]
    area = 0.5 * np.sum(p[:, :, 0] * np.roll(p[:, :, 1], -1, axis=1) - np.roll(p[:, :, 0], -1, axis=1) * p[:, :, 1])
    outline = paper_pair.tooth1.points_m
    x, y = outline[:, 0], outline[:, 1]
    half_tooth = 0.5 * abs(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))  # sector from the centre: origin-closed
    expected = 28 * 2 * half_tooth - math.pi * paper.gear1.bore_radius_m**2
    assert area == pytest.approx(expected, rel=2e-3)


@pytest.mark.slow
def test_cli_mesh_with_fe_and_the_comparison(tmp_path):
    import json

    from cli_helpers import cmsim

    out = cmsim("mesh", "--method", "fe", "--torque-nm", "50", "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["method"] == "fe"
    png = tmp_path / "compare.png"
    out = cmsim(
        "mesh", "--compare", "analytic,fe", "--torque-nm", "10", "--torque-nm", "100", "--plot", str(png), "--json"
    )
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert set(report["methods"]) == {"analytic", "fe"}
    assert [r["torque_nm"] for r in report["differences"]] == [10.0, 100.0]
    for row in report["differences"]:
        assert abs(row["mesh_stiffness_rel"]) < 0.15 and abs(row["single_pair_stiffness_rel"]) < 0.15
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for args, words in (
        (("--compare", "analytic"), "fewer than two"),
        (("--compare", "analytic,bem"), "'bem' is not a compliance method"),
        (("--method", "fe", "--fe-density", "1"), "too coarse to resolve the fillet"),
        (("--method", "fe", "--fe-density", "0"), "--fe-density"),
    ):
        out = cmsim("mesh", "--torque-nm", "10", *args)
        assert out.returncode == 2 and words in out.stderr, out.stderr
        assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr


@pytest.mark.slow
def test_scenario_selects_fe_and_the_manifest_records_it(tmp_path):
    import json

    from cmsim.engine.runner import generate
    from cmsim.engine.scenario import scenario_from_mapping

    base = {
        "name": "fe_small",
        "seed": 3,
        "record": {"duration_s": 0.03, "settle_s": 0.01, "channels": ["dte", "housing_accel"]},
        "sweep": {"torque_nm": [50.0], "speed_rpm": [1000.0], "repeats": 1},
        "split": {"method": "none"},
    }
    with pytest.raises(InputError, match="model.compliance.*root crack"):
        scenario_from_mapping(
            {
                **base,
                "model": {"compliance": "fe"},
                "faults": [{"type": "root_crack", "gear": 1, "tooth": 0, "depth_mm": 1}],
            }
        )
    with pytest.raises(InputError, match="model.fe_density.*only for model.compliance 'fe'"):
        scenario_from_mapping({**base, "model": {"fe_density": 3}})
    with pytest.raises(InputError, match="model.compliance"):
        scenario_from_mapping({**base, "model": {"compliance": "bem"}})
    with pytest.raises(InputError, match="model.fe_density: 1 is too coarse to resolve the fillet"):
        scenario_from_mapping({**base, "model": {"compliance": "fe", "fe_density": 1}})
    dte = {}
    for method in ("analytic", "fe"):
        out = tmp_path / method
        generate(scenario_from_mapping({**base, "model": {"compliance": method}}), out, workers=1, progress=False)
        manifest = json.loads((out / "manifest.json").read_text())
        assert manifest["scenario"]["model"].get("compliance", "analytic") == method
        from cmsim.engine.reader import load_dataset

        dte[method] = load_dataset(out).channel("dte_m")[1]
    # the FE table's static transmission error sets the record's mean DTE (within the dynamic ripple)
    fe_table, _ = mesh_table(paper_transmission(), 50.0, method="fe")
    assert np.mean(dte["fe"]) == pytest.approx(np.mean(fe_table.transmission_error_m), rel=0.03)
    assert not np.array_equal(dte["fe"], dte["analytic"])
