"""LTCA against outside references: ISO 6336-1 stiffness, Hertz/Weber-Banaschek, half-plane elasticity.

Literature tier. Sources: ISO 6336-1:2006 method B (coefficients C1..C9,
C_M, C_B, c_gamma_alpha); K. L. Johnson, Contact Mechanics (1985), eqs. 4.43
(half-width) and 2.23 (stresses on the axis of a Hertzian line contact);
Weber & Banaschek (1953) approach formula.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from cmsim.contact import ContactModel, hertz_half_width, weber_banaschek_approach
from cmsim.contact.hertz import LocalContactLaw
from cmsim.io.mesh_tables import mesh_table
from cmsim.stiffness import single_pair_stiffness

E, NU = 210e9, 0.3


def iso6336_stiffness(z1, z2, x1, x2, h_fp_over_m, alpha_deg, eps_alpha, b_mm):
    """ISO 6336-1:2006 method B: c' and c_gamma_alpha times face width [N/m]."""
    c = (0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182)
    q = c[0] + c[1] / z1 + c[2] / z2 + c[3] * x1 + c[4] * x1 / z1 + c[5] * x2 + c[6] * x2 / z2
    q += c[7] * x1**2 + c[8] * x2**2  # mm um / N
    c_th = 1.0 / q
    c_m, c_r = 0.8, 1.0
    c_b = (1 + 0.5 * (1.2 - h_fp_over_m)) * (1 - 0.02 * (20 - alpha_deg))
    c_prime = c_th * c_m * c_r * c_b  # N / (mm um)
    c_gamma = c_prime * (0.75 * eps_alpha + 0.25)
    return c_prime * b_mm * 1e6, c_gamma * b_mm * 1e6


@pytest.fixture(scope="module")
def model(paper):
    return ContactModel(paper)


def test_mesh_stiffness_within_iso6336_band(paper, paper_pair, model):
    table, _ = mesh_table(paper, 100.0)
    # ISO 6336-1 applies c' without its low-load correction when F_t / b >= 100 N/mm, F_t = 2 T / d = 2 T / (z m)
    gear = paper.gear1
    load_per_width_n_per_mm = table.torque_nm / gear.pitch_radius_m / (gear.face_width_m * 1e3)
    assert load_per_width_n_per_mm == pytest.approx(2 * 100.0 / (28 * 3.175e-3) / 6.35, rel=1e-12)
    assert load_per_width_n_per_mm > 100.0
    c_single, c_mesh = iso6336_stiffness(28, 28, 0, 0, 1.25, 20, paper_pair.contact_ratio_sharp_tips, 6.35)
    assert table.mesh_stiffness_mean_n_per_m == pytest.approx(c_mesh, rel=0.25)
    assert single_pair_stiffness(model, 100.0) == pytest.approx(c_single, rel=0.25)


def test_stiffness_rises_with_torque(paper, model):
    means = [mesh_table(paper, t)[0].mesh_stiffness_mean_n_per_m for t in (10.0, 30.0, 60.0, 100.0)]
    assert np.all(np.diff(means) > 0)
    singles = [single_pair_stiffness(model, t) for t in (10.0, 100.0)]
    assert singles[1] > singles[0]


def test_hertz_half_width_formula():
    f, b, r1, r2 = 635.0, 6.35e-3, 15.2e-3, 15.2e-3
    e_star = 1 / (2 * (1 - NU**2) / E)
    r = 1 / (1 / r1 + 1 / r2)
    expected = math.sqrt(4 * f * r / (math.pi * b * e_star))
    assert hertz_half_width(f, b, r1, r2, E, NU, E, NU) == pytest.approx(expected, rel=1e-14)
    # dissimilar bodies (steel on bronze, a 10 mm against a 40 mm radius): 1 / E* = (1 - nu1^2) / E1 + (1 - nu2^2) / E2
    e2, nu2, r2 = 110e9, 0.34, 40e-3
    r1 = 10e-3
    e_star = 1 / ((1 - NU**2) / E + (1 - nu2**2) / e2)
    r = 1 / (1 / r1 + 1 / r2)
    expected = math.sqrt(4 * f * r / (math.pi * b * e_star))
    assert hertz_half_width(f, b, r1, r2, E, NU, e2, nu2) == pytest.approx(expected, rel=1e-14)
    assert hertz_half_width(f, b, r2, r1, e2, nu2, E, NU) == pytest.approx(expected, rel=1e-14)


def test_weber_banaschek_formula_and_law():
    f, b, h1, h2 = 635.0, 6.35e-3, 2.6e-3, 2.6e-3
    a = hertz_half_width(f, b, 15.2e-3, 15.2e-3, E, NU, E, NU)
    expected = 2 * f * (1 - NU**2) / (math.pi * E * b) * (math.log(2 * h1 / a) + math.log(2 * h2 / a) - NU / (1 - NU))
    assert weber_banaschek_approach(f, b, a, h1, h2, E, NU, E, NU) == pytest.approx(expected, rel=1e-13)
    law = LocalContactLaw(b, 15.2e-3, 15.2e-3, h1, h2, E, NU, E, NU)
    assert float(law.approach(f)) == pytest.approx(expected, rel=1e-12)
    # derivative matches a central difference
    d = (law.approach(f * (1 + 1e-6)) - law.approach(f * (1 - 1e-6))) / (2e-6 * f)
    assert float(law.derivative(f)) == pytest.approx(float(d), rel=1e-6)
    # non-linear, less than proportional to the load
    assert law.approach(2 * f) < 2 * law.approach(f)


def test_weber_banaschek_is_the_deep_limit_of_the_half_plane():
    """Integrate the plane-strain strain on the axis of a Hertzian strip (Johnson eq. 2.23)."""
    p_per_m, a = 1e5, 1e-4
    p0 = 2 * p_per_m / (math.pi * a)

    def eps_z(z):
        s = math.sqrt(a * a + z * z)
        sz = -p0 * a / s
        sx = -p0 * ((a * a + 2 * z * z) / (a * s) - 2 * z / a)
        return ((1 - NU**2) * sz - NU * (1 + NU) * sx) / E

    for h in (50 * a, 200 * a):
        numeric = -quad(eps_z, 0, h, limit=200, points=[a])[0]
        one_body = 2 * p_per_m * (1 - NU**2) / (math.pi * E) * (math.log(2 * h / a) - NU / (2 * (1 - NU)))
        assert numeric == pytest.approx(one_body, rel=2e-4)
