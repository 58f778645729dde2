"""Gear faults through the LTCA: per-tooth tables, and their signatures in the dynamic response."""

import math

import numpy as np
import pytest

from cmsim.dynamics.options import RunOptions
from cmsim.dynamics.simulate import simulate
from cmsim.engine.scenario import scenario_from_mapping
from cmsim.errors import InputError
from cmsim.faults.gear import ChippedTip, Eccentricity, MissingTooth, ProfileErrors, RootCrack, iso1328_tolerances_m
from cmsim.features.extract import FeatureOptions, extract_features
from cmsim.features.spectrum import amplitude_spectrum
from cmsim.io.mesh_tables import mesh_table
from cmsim.stiffness import FIELDS

K = FIELDS.index("stiffness_n_per_m")
F = FIELDS.index("force_n")


@pytest.fixture(scope="module")
def healthy(paper):
    return mesh_table(paper, 100.0)[0]


@pytest.mark.slow
def test_crack_lowers_only_its_pairs_and_more_with_depth(paper, healthy):
    peaks = []
    for depth in (1.0e-3, 2.0e-3, 3.0e-3):
        table, _ = mesh_table(paper, 100.0, faults=(RootCrack(1, 5, depth),))
        k = table.curves[0, :, K]
        cracked = k[5]
        # pairs never in mesh together with tooth 5 keep their stiffness exactly; its two neighbours share
        # load with it, and their (load-dependent) secant stiffness moves a little
        far = [p for p in range(28) if min((p - 5) % 28, (5 - p) % 28) >= 2]
        np.testing.assert_allclose(k[far], np.broadcast_to(healthy.curves[0, 0, K], k[far].shape), rtol=1e-9)
        np.testing.assert_allclose(k[[4, 6]], np.broadcast_to(healthy.curves[0, 0, K], (2, k.shape[1])), rtol=0.03)
        assert (cracked <= healthy.curves[0, 0, K] * (1 + 1e-9)).all()
        peaks.append(cracked.max())
        assert table.torque_error.max() < 1e-9
    assert peaks[0] > peaks[1] > peaks[2]
    assert peaks[2] < 0.97 * healthy.curves[0, 0, K].max()


@pytest.mark.slow
def test_missing_tooth_carries_nothing_and_its_neighbours_take_the_load(paper, healthy):
    table, _ = mesh_table(paper, 100.0, faults=(MissingTooth(1, 5),))
    force = table.curves[0, :, F]
    assert force[5].max() == 0.0
    assert force[4].max() > 0.99 * 100.0 / table.base_radius1_m
    assert force[6].max() >= healthy.curves[0, 0, F].max() * 0.999
    # torque still in balance everywhere, though one pair is gone
    assert table.torque_error.max() < 1e-9
    assert (table.pairs_loaded >= 1).all()


@pytest.mark.slow
def test_chipped_tip_shortens_contact_of_its_tooth(paper, healthy):
    table, _ = mesh_table(paper, 100.0, faults=(ChippedTip(1, 5, 0.6e-3),))
    loaded = (table.curves[0, :, F] > 0).sum(axis=1)
    assert loaded[5] < loaded[4] and loaded[4] == loaded[10]


@pytest.mark.slow
def test_eccentricity_modulates_the_gap_at_shaft_order(paper):
    e = 20e-6
    table, _ = mesh_table(paper, 100.0, faults=(Eccentricity(1, e),))
    # static transmission error over a revolution: a once-per-revolution swing of about 2 e along the LOA
    ste = table.transmission_error_m
    spectrum = np.abs(np.fft.rfft(ste - ste.mean())) * 2 / len(ste)
    first_order = spectrum[1]
    assert first_order == pytest.approx(e * math.cos(paper_pressure := math.radians(20)), rel=0.15)
    assert paper_pressure > 0


def test_profile_error_tolerances_iso1328():
    tol = iso1328_tolerances_m(3.175e-3, 88.9e-3, 5)
    # grade 5: f_pt = 0.3 (m + 0.4 sqrt(d)) + 4 um, f_Halpha = 2 sqrt(m) + 0.14 sqrt(d) + 0.5 um
    assert tol["f_pt"] == pytest.approx((0.3 * (3.175 + 0.4 * math.sqrt(88.9)) + 4) * 1e-6, rel=1e-12)
    assert tol["f_halpha"] == pytest.approx((2 * math.sqrt(3.175) + 0.14 * math.sqrt(88.9) + 0.5) * 1e-6, rel=1e-12)
    assert iso1328_tolerances_m(3.175e-3, 88.9e-3, 7)["f_pt"] == pytest.approx(2 * tol["f_pt"], rel=1e-12)


@pytest.mark.slow
def test_profile_errors_raise_the_transmission_error(paper, healthy):
    table, _ = mesh_table(paper, 100.0, faults=(ProfileErrors(1, 8, seed=4),))
    assert np.ptp(table.transmission_error_m) > 2 * np.ptp(healthy.transmission_error_m)


def _gear_metrics(paper, faults, seed):
    r = simulate(
        paper,
        RunOptions(
            torque_nm=100.0,
            speed_rpm=1000.0,
            duration_s=0.3,
            settle_s=0.05,
            cage_slip=0.01,
            seed=seed,
            gear_faults=faults,
        ),
    )
    x = r["dte_m"][None, :].astype(float)
    tacho = r["tacho1"][None, :].astype(float)
    out = extract_features(
        {"dte": x},
        75000.0,
        shaft_hz=np.array([1000 / 60]),
        teeth=28,
        bearing_hz={"dte": {}},
        tacho=tacho,
        options=FeatureOptions(),
    )
    return out["dte__FM4"][0], out["dte__NA4"][0], r


@pytest.mark.slow
def test_crack_raises_fm4_and_na4_above_the_healthy_spread(paper):
    healthy = np.array([_gear_metrics(paper, (), s)[:2] for s in range(3)])
    cracked = np.array(_gear_metrics(paper, (RootCrack(1, 0, 3.0e-3),), 0)[:2])
    spread = healthy.max(axis=0)
    assert cracked[0] > spread[0] and cracked[1] > spread[1]


@pytest.mark.slow
def test_eccentricity_puts_shaft_sidebands_around_gmf(paper):
    _, _, healthy = _gear_metrics(paper, (), 0)
    _, _, ecc = _gear_metrics(paper, (Eccentricity(1, 20e-6),), 0)
    gmf, shaft = 28 * 1000 / 60, 1000 / 60

    def sidebands(r):
        f, a = amplitude_spectrum(r["bearing_1b1_force_loa_n"], 75000)
        return sum(a[np.abs(f - (gmf + s * shaft)) < 2.0].max() for s in (-1, 1))

    # the mesh is modulated once per revolution (a kinematic error, not an unbalance: the
    # once-per-revolution force itself stays small, the torsional system follows it)
    assert sidebands(ecc) > 3 * sidebands(healthy)


@pytest.mark.parametrize(
    "fault, field",
    [
        ({"type": "root_crack", "gear": 1, "tooth": 28, "depth_mm": 1.0}, "faults[0].tooth"),
        ({"type": "root_crack", "gear": 1, "tooth": 0, "depth_mm": 9.0}, "faults[0].depth_mm"),
        ({"type": "chipped_tip", "gear": 2, "tooth": 0, "height_mm": 9.0}, "faults[0].height_mm"),
        ({"type": "root_crack", "gear": 3, "tooth": 0, "depth_mm": 1.0}, "faults[0].gear"),
        ({"type": "missing_tooth", "gear": 1}, "faults[0].tooth"),
    ],
)
def test_bad_gear_faults_are_refused(fault, field):
    with pytest.raises(InputError) as err:
        scenario_from_mapping({"name": "x", "sweep": {"torque_nm": [10.0], "speed_rpm": [1000.0]}, "faults": [fault]})
    assert err.value.field == field
