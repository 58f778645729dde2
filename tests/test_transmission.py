"""Tests of cmsim.transmission: the physical system as data."""

from __future__ import annotations

import dataclasses
import math
import os
import pickle

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from cmsim.errors import InputError
from cmsim.io.transmission_file import load_transmission
from cmsim.transmission import (
    BEARING_KEYS,
    PRESETS,
    SHAFT_KEYS,
    BallBearing,
    Coupling,
    FrozenMap,
    ShaftSegment,
    SpurGear,
    Transmission,
    paper_transmission,
)
from cmsim.transmission_config import transmission_from_mapping, transmission_to_mapping


@pytest.fixture
def paper() -> Transmission:
    return paper_transmission()


@pytest.fixture
def gear(paper: Transmission) -> SpurGear:
    return paper.gear1


@pytest.fixture
def bearing(paper: Transmission) -> BallBearing:
    return paper.bearings["1b1"]


def raises(match_field: str, *fragments: str):
    """Context manager: an InputError on ``match_field`` whose message holds ``fragments``."""

    class _Check:
        def __enter__(self):
            self._ctx = pytest.raises(InputError)
            self.info = self._ctx.__enter__()
            return self.info

        def __exit__(self, *exc):
            handled = self._ctx.__exit__(*exc)
            err = self.info.value
            assert err.field == match_field, str(err)
            text = str(err)
            assert text.startswith(f"{match_field}: "), text
            assert "\n" not in text
            for fragment in fragments:
                assert fragment in text, f"{fragment!r} not in {text!r}"
            return handled

    return _Check()


# --------------------------------------------------------------------------
# the paper's example
# --------------------------------------------------------------------------


def test_paper_gears_match_table(paper: Transmission) -> None:
    assert paper.gear1 == paper.gear2
    g = paper.gear1
    assert g.teeth == 28
    assert g.module_m == 3.175e-3
    assert g.pressure_angle_deg == 20.0
    assert g.face_width_m == 6.35e-3
    assert g.youngs_modulus_pa == 210e9
    assert g.poisson_ratio == 0.3
    assert g.rack_addendum_coef == 1.25
    assert g.rack_dedendum_coef == 1.0
    assert g.rack_tip_radius_coef == 0.25
    assert g.tip_rounding_coef == 0.05
    assert g.profile_shift_coef == 0.0
    assert g.mass_kg == 0.7999
    assert g.inertia_kg_m2 == 4.0e-4
    assert g.bore_radius_m == 0.020
    assert paper.gear_ratio == 1.0


def test_paper_bearings_match_table(paper: Transmission) -> None:
    assert tuple(paper.bearings) == BEARING_KEYS
    for b in paper.bearings.values():
        assert b.balls == 9
        assert b.ball_diameter_m == 12.7e-3
        assert b.outer_race_diameter_m == 77.706e-3
        assert b.inner_race_diameter_m == 52.291e-3
        assert b.outer_groove_radius_m == 6.6e-3
        assert b.inner_groove_radius_m == 6.6e-3
        assert b.contact_stiffness_n_per_m1_5 == 1.2e10
        assert b.damping_n_s_per_m == 334.27
        assert b.contact_angle_deg == 0.0
        assert b.diametral_clearance_m == pytest.approx(15e-6, abs=1e-12)
        assert b.radial_play_m == pytest.approx(7.5e-6, abs=1e-12)
        assert b.pitch_diameter_m == pytest.approx(64.9985e-3, abs=1e-12)
    masses = {k: b.node_mass_kg for k, b in paper.bearings.items()}
    inertias = {k: b.node_inertia_kg_m2 for k, b in paper.bearings.items()}
    assert masses == {"1b1": 0.490, "2b2": 0.490, "2b1": 0.245, "1b2": 0.245}
    assert inertias == {"1b1": 9.8e-5, "2b2": 9.8e-5, "2b1": 4.9e-5, "1b2": 4.9e-5}


def test_paper_shafts_couplings_and_scalars(paper: Transmission) -> None:
    assert tuple(paper.shafts) == SHAFT_KEYS
    for s in paper.shafts.values():
        assert s == ShaftSegment(6.24e8, 31.6, 4.0e5, 0.0)
    assert paper.input_coupling == Coupling(4.0e5, 3.5761)
    assert paper.output_coupling == Coupling(4.0e5, 3.5761)
    assert paper.output_inertia_kg_m2 == 3.56e-4
    assert paper.oil_viscosity_pa_s == 0.004
    assert paper.friction_coefficient == 0.0
    assert paper.backlash_m == 1.0e-4
    assert paper.center_distance_m is None
    assert paper.working_center_distance_m == pytest.approx(88.9e-3, rel=1e-14)
    assert PRESETS["paper"]() == paper


# --------------------------------------------------------------------------
# closed-form geometry
# --------------------------------------------------------------------------


def test_paper_gear_radii(gear: SpurGear) -> None:
    alpha = math.radians(20.0)
    m = 3.175e-3
    assert gear.pressure_angle_rad == pytest.approx(alpha)
    assert gear.pitch_radius_m == pytest.approx(44.45e-3, rel=1e-14)
    assert gear.base_radius_m == pytest.approx(44.45e-3 * math.cos(alpha), rel=1e-14)
    assert gear.tip_radius_m == pytest.approx(47.625e-3, rel=1e-14)
    assert gear.root_radius_m == pytest.approx(40.48125e-3, rel=1e-14)
    assert gear.base_pitch_m == pytest.approx(math.pi * m * math.cos(alpha), rel=1e-14)
    assert gear.tooth_thickness_m == pytest.approx(math.pi * m / 2.0, rel=1e-14)
    assert 0.0 < gear.tip_thickness_m < gear.tooth_thickness_m


def test_profile_shift_moves_tip_and_root(gear: SpurGear) -> None:
    x = 0.3
    shifted = dataclasses.replace(gear, profile_shift_coef=x)
    m = gear.module_m
    assert shifted.tip_radius_m == pytest.approx(gear.tip_radius_m + x * m, rel=1e-14)
    assert shifted.root_radius_m == pytest.approx(gear.root_radius_m + x * m, rel=1e-14)
    assert shifted.pitch_radius_m == gear.pitch_radius_m
    assert shifted.base_radius_m == gear.base_radius_m


def test_working_center_distance_from_profile_shifts(paper: Transmission) -> None:
    g = paper.gear1
    t = dataclasses.replace(
        paper,
        gear1=dataclasses.replace(g, profile_shift_coef=0.5),
        gear2=dataclasses.replace(g, profile_shift_coef=0.3),
    )
    alpha = math.radians(20.0)
    a_w = t.working_center_distance_m
    alpha_w = math.acos(88.9e-3 * math.cos(alpha) / a_w)

    def inv(a: float) -> float:
        return math.tan(a) - a

    assert inv(alpha_w) == pytest.approx(inv(alpha) + 2 * math.tan(alpha) * 0.8 / 56, rel=1e-12)
    assert a_w > 88.9e-3
    explicit = dataclasses.replace(paper, center_distance_m=89.0e-3)
    assert explicit.working_center_distance_m == 89.0e-3


def test_gear_ratio(paper: Transmission) -> None:
    g2 = dataclasses.replace(paper.gear2, teeth=56, bore_radius_m=0.02)
    t = dataclasses.replace(paper, gear2=g2)
    assert t.gear_ratio == 2.0


# --------------------------------------------------------------------------
# SpurGear validation
# --------------------------------------------------------------------------


def test_teeth_too_few(gear: SpurGear) -> None:
    with raises("teeth", "11", ">= 12", "<= 400"):
        dataclasses.replace(gear, teeth=11)


def test_teeth_too_many(gear: SpurGear) -> None:
    with raises("teeth", "401", "<= 400"):
        dataclasses.replace(gear, teeth=401)


def test_undercut_criterion(gear: SpurGear) -> None:
    # Limit for the 1.25 / 0.25 rack at 20 deg: 2 (1.25 - 0.25 (1 - sin a)) / sin^2 a ~ 18.6.
    alpha = math.radians(20.0)
    z_limit = 2 * (1.25 - 0.25 * (1 - math.sin(alpha))) / math.sin(alpha) ** 2
    fewest = math.ceil(z_limit)
    with raises("teeth", "14 teeth", "profile_shift_coef 0.0", "undercut", f">= {fewest} teeth"):
        dataclasses.replace(gear, teeth=14, bore_radius_m=0.01)
    with raises("teeth", f"{fewest - 1} teeth", f">= {fewest}"):
        dataclasses.replace(gear, teeth=fewest - 1, bore_radius_m=0.01)
    assert dataclasses.replace(gear, teeth=fewest, bore_radius_m=0.01).teeth == fewest
    assert dataclasses.replace(gear, teeth=19, bore_radius_m=0.01).teeth == 19
    shifted = dataclasses.replace(gear, teeth=14, bore_radius_m=0.01, profile_shift_coef=0.3)
    assert shifted.teeth == 14


def test_undercut_message_gives_minimum_shift(gear: SpurGear) -> None:
    alpha = math.radians(20.0)
    x_min = 1.25 - 0.25 * (1 - math.sin(alpha)) - 14 * math.sin(alpha) ** 2 / 2
    with raises("teeth", f"profile_shift_coef >= {x_min:.6g}"):
        dataclasses.replace(gear, teeth=14, bore_radius_m=0.01, profile_shift_coef=0.2)
    ok = dataclasses.replace(gear, teeth=14, bore_radius_m=0.01, profile_shift_coef=x_min + 1e-9)
    assert ok.profile_shift_coef > x_min


@pytest.mark.parametrize("module", [0.0, -1e-3, 0.1])
def test_module_out_of_range(gear: SpurGear, module: float) -> None:
    with raises("module_m", repr(module), ">= 0.0001", "< 0.1"):
        dataclasses.replace(gear, module_m=module)


@pytest.mark.parametrize("angle", [5.0, 36.0])
def test_pressure_angle_out_of_range(gear: SpurGear, angle: float) -> None:
    with raises("pressure_angle_deg", repr(angle), ">= 10", "<= 35"):
        dataclasses.replace(gear, pressure_angle_deg=angle)


def test_face_width_positive(gear: SpurGear) -> None:
    with raises("face_width_m", "0.0", "> 0"):
        dataclasses.replace(gear, face_width_m=0.0)


@pytest.mark.parametrize("field", ["rack_addendum_coef", "rack_dedendum_coef"])
def test_rack_coefficients_range(gear: SpurGear, field: str) -> None:
    with raises(field, "0.0", "> 0", "<= 2"):
        dataclasses.replace(gear, **{field: 0.0})
    with raises(field, "2.5", "<= 2"):
        dataclasses.replace(gear, **{field: 2.5})


def test_rack_tip_radius_must_fit_on_rack_tip_land(gear: SpurGear) -> None:
    alpha = math.radians(20.0)
    half_tip = math.pi / 4 - 1.25 * math.tan(alpha)
    rho_max = half_tip * math.cos(alpha) / (1 - math.sin(alpha))
    with raises("rack_tip_radius_coef", "0.5", f"<= {rho_max:.6g}"):
        dataclasses.replace(gear, rack_tip_radius_coef=0.5)
    with raises("rack_tip_radius_coef", "-0.1", ">= 0"):
        dataclasses.replace(gear, rack_tip_radius_coef=-0.1)
    assert dataclasses.replace(gear, rack_tip_radius_coef=0.47).rack_tip_radius_coef == 0.47


def test_pointed_rack_tooth(gear: SpurGear) -> None:
    with raises("rack_addendum_coef", "2.0", "rack tooth pointed"):
        dataclasses.replace(gear, rack_addendum_coef=2.0, pressure_angle_deg=30.0)


def test_tip_rounding_range_and_fit(gear: SpurGear) -> None:
    with raises("tip_rounding_coef", "0.6", "<= 0.5"):
        dataclasses.replace(gear, tip_rounding_coef=0.6)
    half_land = gear.tip_thickness_m / 2 / gear.module_m
    with raises("tip_rounding_coef", "0.5", "tip land", f"< {half_land:.6g}"):
        dataclasses.replace(gear, tip_rounding_coef=0.5)


def test_profile_shift_range(gear: SpurGear) -> None:
    with raises("profile_shift_coef", "1.5", ">= -1", "<= 1"):
        dataclasses.replace(gear, profile_shift_coef=1.5)


def test_pointed_tooth(gear: SpurGear) -> None:
    with raises("profile_shift_coef", "1.0", "pointed", "< 0.82"):
        dataclasses.replace(gear, teeth=12, bore_radius_m=0.01, profile_shift_coef=1.0)


def test_tip_inside_base_circle(gear: SpurGear) -> None:
    # A stub tooth at 10 deg on 12 teeth: r (1 - cos a) is 0.09 modules, more than addendum + shift.
    g = dataclasses.replace(
        gear,
        teeth=12,
        module_m=1e-3,
        bore_radius_m=2e-3,
        mass_kg=0.01,
        inertia_kg_m2=1e-7,
        pressure_angle_deg=10.0,
        rack_addendum_coef=0.05,
        rack_tip_radius_coef=0.0,
        rack_dedendum_coef=0.03,
        tip_rounding_coef=1e-4,
        profile_shift_coef=-0.1,
    )
    x_min = (g.base_radius_m - g.pitch_radius_m) / g.module_m - 0.03
    with raises("profile_shift_coef", "-0.125", "inside the base radius", f"> {x_min:.6g}"):
        dataclasses.replace(g, profile_shift_coef=-0.125)


def test_material_constants(gear: SpurGear) -> None:
    with raises("youngs_modulus_pa", "0.0", ">= 4e+10", "<= 7e+11"):
        dataclasses.replace(gear, youngs_modulus_pa=0.0)
    with raises("poisson_ratio", "0.5", ">= 0", "< 0.5"):
        dataclasses.replace(gear, poisson_ratio=0.5)
    with raises("poisson_ratio", "-0.1", ">= 0"):
        dataclasses.replace(gear, poisson_ratio=-0.1)


def test_mass_and_inertia_positive(gear: SpurGear) -> None:
    with raises("mass_kg", "0.0", "> 0"):
        dataclasses.replace(gear, mass_kg=0.0)
    with raises("inertia_kg_m2", "-1.0", "> 0"):
        dataclasses.replace(gear, inertia_kg_m2=-1.0)


def test_bore_must_leave_rim(gear: SpurGear) -> None:
    limit = gear.root_radius_m - gear.module_m
    with raises("bore_radius_m", "0.041", "0.0404812", f"{limit:.6g}", "rim"):
        dataclasses.replace(gear, bore_radius_m=0.041)
    with raises("bore_radius_m", "0.038", "rim"):
        dataclasses.replace(gear, bore_radius_m=0.038)
    with raises("bore_radius_m", "0.0", "> 0"):
        dataclasses.replace(gear, bore_radius_m=0.0)


@pytest.mark.parametrize(
    ("value", "fragment"),
    [
        (float("nan"), "nan is not a finite number"),
        (float("inf"), "inf is not a finite number"),
        (True, "True is a boolean, expected a finite real number"),
        ("3e-3", "'3e-3' is a string, expected a finite real number"),
        ({"a": 1}, "is a table"),
        (None, "None is a NoneType"),
    ],
)
def test_float_fields_reject_non_numbers(gear: SpurGear, value: object, fragment: str) -> None:
    with raises("module_m", fragment, "allowed: >= 0.0001 and < 0.1"):
        dataclasses.replace(gear, module_m=value)


@pytest.mark.parametrize(
    ("value", "fragment"),
    [(28.0, "28.0 is a float, expected an integer"), (True, "True is a boolean"), ("28", "string")],
)
def test_int_fields_reject_non_integers(gear: SpurGear, value: object, fragment: str) -> None:
    with raises("teeth", fragment, ">= 12"):
        dataclasses.replace(gear, teeth=value)


def test_int_given_for_float_is_converted(gear: SpurGear) -> None:
    g = dataclasses.replace(gear, pressure_angle_deg=20)
    assert isinstance(g.pressure_angle_deg, float)
    assert g == gear


# --------------------------------------------------------------------------
# BallBearing validation
# --------------------------------------------------------------------------


def test_race_diameters_leave_no_room(bearing: BallBearing) -> None:
    with raises(
        "ball_diameter_m",
        "race diameters leave no room for the balls",
        "0.077706",
        "0.052291",
        "0.0128",
        "-0.000185",
    ):
        dataclasses.replace(bearing, ball_diameter_m=12.8e-3)
    with raises("ball_diameter_m", "no room", "0.06"):
        dataclasses.replace(bearing, outer_race_diameter_m=0.06)


def test_outer_race_larger_than_inner(bearing: BallBearing) -> None:
    with raises("outer_race_diameter_m", "0.05", "0.052291"):
        dataclasses.replace(bearing, outer_race_diameter_m=0.05)


def test_too_many_balls(bearing: BallBearing) -> None:
    assert dataclasses.replace(bearing, balls=15).balls == 15
    with raises("balls", "16 balls", "overlap", "<= 15"):
        dataclasses.replace(bearing, balls=16)
    with raises("balls", "61", "<= 60"):
        dataclasses.replace(bearing, balls=61)
    with raises("balls", "2", ">= 3"):
        dataclasses.replace(bearing, balls=2)


@pytest.mark.parametrize("field", ["outer_groove_radius_m", "inner_groove_radius_m"])
def test_groove_radius_at_least_ball_radius(bearing: BallBearing, field: str) -> None:
    with raises(field, "0.006", ">= 0.00635", "<= 0.0127"):
        dataclasses.replace(bearing, **{field: 6.0e-3})
    with raises(field, "0.013", "<= 0.0127"):
        dataclasses.replace(bearing, **{field: 13.0e-3})


def test_bearing_scalars(bearing: BallBearing) -> None:
    with raises("contact_stiffness_n_per_m1_5", "0.0", ">= 1e+09", "<= 1e+11"):
        dataclasses.replace(bearing, contact_stiffness_n_per_m1_5=0.0)
    with raises("damping_n_s_per_m", "-1.0", ">= 0"):
        dataclasses.replace(bearing, damping_n_s_per_m=-1.0)
    assert dataclasses.replace(bearing, damping_n_s_per_m=0).damping_n_s_per_m == 0.0
    with raises("node_mass_kg", "0.0", "> 0"):
        dataclasses.replace(bearing, node_mass_kg=0.0)
    with raises("node_inertia_kg_m2", "0.0", "> 0"):
        dataclasses.replace(bearing, node_inertia_kg_m2=0.0)
    with raises("contact_angle_deg", "45.0", "< 45"):
        dataclasses.replace(bearing, contact_angle_deg=45.0)
    with raises("ball_diameter_m", "nan", "finite"):
        dataclasses.replace(bearing, ball_diameter_m=float("nan"))
    with raises("balls", "9.0", "integer"):
        dataclasses.replace(bearing, balls=9.0)


# --------------------------------------------------------------------------
# shafts and couplings
# --------------------------------------------------------------------------


def test_shaft_segment_validation() -> None:
    with raises("flexion_stiffness_n_per_m", "0.0", ">= 1e+06"):
        ShaftSegment(0.0, 1.0, 1e4, 0.0)
    with raises("flexion_damping_n_s_per_m", "-1.0", ">= 0"):
        ShaftSegment(1e8, -1.0, 1e4, 0.0)
    with raises("torsion_stiffness_n_m_per_rad", "0.0", ">= 1000"):
        ShaftSegment(1e8, 1.0, 0.0, 0.0)
    with raises("torsion_damping_n_m_s_per_rad", "True", "boolean"):
        ShaftSegment(1e8, 1.0, 1e4, True)


def test_coupling_validation() -> None:
    with raises("torsion_stiffness_n_m_per_rad", "-5.0", ">= 1000"):
        Coupling(-5.0, 0.0)
    with raises("torsion_damping_n_m_s_per_rad", "inf", "finite"):
        Coupling(1e4, math.inf)


# --------------------------------------------------------------------------
# Transmission validation
# --------------------------------------------------------------------------


def test_mismatched_modules(paper: Transmission) -> None:
    g2 = dataclasses.replace(paper.gear2, module_m=4e-3)
    with raises("gear2.module_m", "0.004", "gear1", "0.003175"):
        dataclasses.replace(paper, gear2=g2)


def test_mismatched_pressure_angles(paper: Transmission) -> None:
    g2 = dataclasses.replace(paper.gear2, pressure_angle_deg=25.0)
    with raises("gear2.pressure_angle_deg", "25.0", "gear1", "20.0"):
        dataclasses.replace(paper, gear2=g2)


def test_unknown_bearing_key(paper: Transmission) -> None:
    bearings = dict(paper.bearings)
    bearings["1b3"] = bearings.pop("1b2")
    with raises("bearings.1b3", "unknown key", "did you mean", "1b1, 1b2, 2b1, 2b2"):
        dataclasses.replace(paper, bearings=bearings)


def test_missing_and_wrong_components(paper: Transmission) -> None:
    bearings = dict(paper.bearings)
    del bearings["2b2"]
    with raises("bearings", "missing", "2b2"):
        dataclasses.replace(paper, bearings=bearings)
    shafts = dict(paper.shafts)
    shafts["1b1_1R1"] = paper.input_coupling
    with raises("shafts.1b1_1R1", "expected a ShaftSegment"):
        dataclasses.replace(paper, shafts=shafts)
    with raises("shafts.1b1_1R2", "unknown key", "did you mean '1b1_1R1'"):
        dataclasses.replace(paper, shafts={**paper.shafts, "1b1_1R2": paper.shafts["1b1_1R1"]})
    with raises("gear1", "expected a SpurGear"):
        dataclasses.replace(paper, gear1=None)
    with raises("input_coupling", "expected a Coupling"):
        dataclasses.replace(paper, input_coupling=paper.shafts["1b1_1R1"])


def test_center_distance_too_large(paper: Transmission) -> None:
    # the upper bound is the contact ratio of 1 (tests/test_transmission_safety.py), below r_a1 + r_a2
    with raises("center_distance_m", "0.1", "no longer overlap", "contact ratio 1"):
        dataclasses.replace(paper, center_distance_m=0.1)
    with raises("center_distance_m", "0.09525", "no longer overlap", "contact ratio 1"):
        dataclasses.replace(paper, center_distance_m=0.09525)


def test_center_distance_too_small(paper: Transmission) -> None:
    # below r_a + r_f the tips hit the roots; the lower bound is the tight mesh (no backlash, ISO 21771):
    # inv(alpha_w0) = inv(alpha) - j / (m (z1 + z2)), a_0 = 2 r_b / cos(alpha_w0)
    m = 3.175e-3
    r_a, r_f = paper.gear1.tip_radius_m, paper.gear2.root_radius_m
    assert (r_a, r_f) == (pytest.approx(28 * m / 2 + m), pytest.approx(28 * m / 2 - 1.25 * m))
    assert 0.088 < r_a + r_f
    alpha = math.radians(20.0)
    target = math.tan(alpha) - alpha - 1e-4 / (3.175e-3 * 56)
    alpha_w0 = brentq(lambda a: math.tan(a) - a - target, 0.1, 1.0, xtol=1e-15)
    low = 2 * 44.45e-3 * math.cos(alpha) / math.cos(alpha_w0)
    with raises("center_distance_m", "0.088", "hit the roots", f">= {low:.6g}"):
        dataclasses.replace(paper, center_distance_m=0.088)
    with raises("center_distance_m", "-1.0", "> 0"):
        dataclasses.replace(paper, center_distance_m=-1.0)


def test_transmission_scalars(paper: Transmission) -> None:
    with raises("friction_coefficient", "0.6", "<= 0.5"):
        dataclasses.replace(paper, friction_coefficient=0.6)
    with raises("backlash_m", "-1e-05", ">= 0"):
        dataclasses.replace(paper, backlash_m=-1e-5)
    quarter = 0.25 * math.pi * 3.175e-3
    with raises("backlash_m", "0.003", f"< {quarter:.6g}"):
        dataclasses.replace(paper, backlash_m=3e-3)
    with raises("output_inertia_kg_m2", "0.0", "> 0"):
        dataclasses.replace(paper, output_inertia_kg_m2=0.0)
    with raises("oil_viscosity_pa_s", "-0.001", ">= 0"):
        dataclasses.replace(paper, oil_viscosity_pa_s=-0.001)
    assert dataclasses.replace(paper, backlash_m=0).backlash_m == 0.0


def test_backlash_thinning_must_leave_tip_land(paper: Transmission) -> None:
    g = dataclasses.replace(paper.gear1, tip_rounding_coef=0.3)
    t = dataclasses.replace(paper, gear1=g, gear2=g, backlash_m=0.0)
    with raises("backlash_m", "0.002", "gear1", "tip rounding"):
        dataclasses.replace(t, backlash_m=2e-3)


# --------------------------------------------------------------------------
# immutability, equality, hashing
# --------------------------------------------------------------------------


def test_frozen(paper: Transmission) -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper.backlash_m = 0.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper.gear1.teeth = 30  # type: ignore[misc]
    with pytest.raises(TypeError):
        paper.bearings["1b1"] = paper.bearings["1b2"]  # type: ignore[index]
    with pytest.raises(AttributeError):
        paper.bearings._items = ()  # type: ignore[attr-defined]
    assert isinstance(paper.bearings, FrozenMap)
    assert isinstance(paper.shafts, FrozenMap)


def test_equal_transmissions_compare_equal(paper: Transmission) -> None:
    other = paper_transmission()
    assert other == paper
    assert hash(other) == hash(paper)
    assert paper.bearings == dict(paper.bearings)
    rebuilt = dataclasses.replace(paper, bearings=dict(reversed(list(paper.bearings.items()))))
    assert rebuilt == paper
    assert tuple(rebuilt.bearings) == BEARING_KEYS
    assert dataclasses.replace(paper, backlash_m=2e-4) != paper
    assert len({paper, other}) == 1


def test_pickle_round_trip(paper: Transmission) -> None:
    assert pickle.loads(pickle.dumps(paper)) == paper


# --------------------------------------------------------------------------
# mappings and TOML
# --------------------------------------------------------------------------


def write(tmp_path, text: str, name: str = "t.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_toml_preset_and_overrides(tmp_path) -> None:
    path = write(
        tmp_path,
        """
preset = "paper"
friction_coefficient = 0.03
backlash_m = 5e-5

[gear2]
teeth = 56
bore_radius_m = 0.03

[shafts.2b1_2R1]
flexion_stiffness_n_per_m = 5e8

[output_coupling]
torsion_damping_n_m_s_per_rad = 2.0
""",
    )
    t = load_transmission(path)
    paper = paper_transmission()
    assert t.friction_coefficient == 0.03
    assert t.backlash_m == 5e-5
    assert t.gear1 == paper.gear1
    # teeth and bore overridden, mass and inertia not: derived from the new geometry
    derived = dataclasses.replace(paper.gear2, teeth=56, bore_radius_m=0.03, mass_kg=t.gear2.mass_kg)
    assert t.gear2 == dataclasses.replace(derived, inertia_kg_m2=t.gear2.inertia_kg_m2)
    assert t.gear2.mass_kg != paper.gear2.mass_kg
    assert t.gear_ratio == 2.0
    assert t.shafts["2b1_2R1"].flexion_stiffness_n_per_m == 5e8
    assert t.shafts["1b1_1R1"] == paper.shafts["1b1_1R1"]
    assert t.output_coupling == Coupling(4.0e5, 2.0)
    assert t.input_coupling == paper.input_coupling
    assert t.bearings == paper.bearings


def test_toml_transmission_table_and_str_path(tmp_path) -> None:
    path = write(tmp_path, "[transmission]\nbacklash_m = 0.0\n\n[other]\nx = 1\n")
    t = load_transmission(str(path))
    assert t.backlash_m == 0.0


def test_toml_empty_file_is_paper(tmp_path) -> None:
    assert load_transmission(write(tmp_path, "")) == paper_transmission()


def test_toml_stream(tmp_path) -> None:
    path = write(tmp_path, "friction_coefficient = 0.1\n")
    with open(path, "rb") as stream:
        assert load_transmission(stream).friction_coefficient == 0.1


def test_gears_applies_to_both_and_gear1_wins() -> None:
    t = transmission_from_mapping({"gears": {"face_width_m": 8e-3, "mass_kg": 1.0}, "gear1": {"face_width_m": 9e-3}})
    assert t.gear1.face_width_m == 9e-3
    assert t.gear2.face_width_m == 8e-3
    assert t.gear1.mass_kg == t.gear2.mass_kg == 1.0


def test_gears_and_gear1_are_merged_before_validation() -> None:
    # 14 teeth alone are undercut; with the shift from [gear1] they are fine.
    t = transmission_from_mapping(
        {
            "gears": {"teeth": 14, "bore_radius_m": 0.01},
            "gear1": {"profile_shift_coef": 0.3},
            "gear2": {"profile_shift_coef": 0.3},
        }
    )
    assert t.gear1.teeth == t.gear2.teeth == 14


def test_shared_table_error_names_the_failing_gear() -> None:
    data = {"gears": {"teeth": 14, "bore_radius_m": 0.01}, "gear1": {"profile_shift_coef": 0.3}}
    with raises("transmission.gears.teeth", "undercut", "(applied to transmission.gear2)"):
        transmission_from_mapping(data)
    with raises("transmission.gear1.teeth", "undercut"):
        transmission_from_mapping({"gear1": {"teeth": 14, "bore_radius_m": 0.01}})


def test_bearings_all_and_specific() -> None:
    t = transmission_from_mapping(
        {"bearings": {"all": {"damping_n_s_per_m": 100.0}, "2b1": {"damping_n_s_per_m": 50.0}}}
    )
    assert [t.bearings[k].damping_n_s_per_m for k in BEARING_KEYS] == [100.0, 100.0, 50.0, 100.0]
    assert t.bearings["1b1"].node_mass_kg == 0.490
    s = transmission_from_mapping({"shafts": {"all": {"torsion_damping_n_m_s_per_rad": 1.0}}})
    assert all(x.torsion_damping_n_m_s_per_rad == 1.0 for x in s.shafts.values())


def test_toml_unknown_key_with_did_you_mean(tmp_path) -> None:
    path = write(tmp_path, "[gear1]\nteth = 30\n")
    with raises(
        "transmission.gear1.teth",
        "unknown key (did you mean 'teeth'?)",
        "allowed: teeth, module_m, face_width_m",
    ):
        load_transmission(path)


@pytest.mark.parametrize(
    ("data", "field", "fragment"),
    [
        ({"frition_coefficient": 0.1}, "transmission.frition_coefficient", "'friction_coefficient'"),
        ({"bearings": {"1b3": {}}}, "transmission.bearings.1b3", "did you mean"),
        ({"bearings": {"all": {"bals": 8}}}, "transmission.bearings.all.bals", "'balls'"),
        ({"shafts": {"1b1_1R1": {"flexion": 1.0}}}, "transmission.shafts.1b1_1R1.flexion", "allowed"),
        ({"input_coupling": {"stiffness": 1.0}}, "transmission.input_coupling.stiffness", "allowed"),
        ({"preset": "papr"}, "transmission.preset", "did you mean 'paper'"),
    ],
)
def test_unknown_keys_everywhere(data, field: str, fragment: str) -> None:
    with raises(field, "unknown", fragment):
        transmission_from_mapping(data)


def test_toml_wrong_types(tmp_path) -> None:
    with raises("transmission.gear1.module_m", "'big' is a string", "expected a finite real number"):
        load_transmission(write(tmp_path, '[gear1]\nmodule_m = "big"\n'))
    with raises("transmission.gear1.teeth", "is a table", "expected an integer"):
        load_transmission(write(tmp_path, "[gear1.teeth]\nvalue = 3\n"))
    with raises("transmission.gear1", "3 is an integer", "expected a table"):
        load_transmission(write(tmp_path, "gear1 = 3\n"))
    with raises("transmission.friction_coefficient", "is an array", "expected a finite real number"):
        load_transmission(write(tmp_path, "friction_coefficient = [0.1]\n"))
    with raises("transmission.preset", "expected a string"):
        load_transmission(write(tmp_path, "preset = 1\n"))
    with raises("transmission.gears.teeth", "28.5 is a float", "expected an integer"):
        load_transmission(write(tmp_path, "[gears]\nteeth = 28.5\n"))
    with raises("transmission", "expected a table"):
        load_transmission(write(tmp_path, "transmission = 5\n"))


def test_toml_out_of_range_with_path_prefix(tmp_path) -> None:
    with raises("transmission.gear1.teeth", "10 is out of range; allowed: >= 12"):
        load_transmission(write(tmp_path, "[gear1]\nteeth = 10\n"))
    with raises("transmission.gears.teeth", "10 is out of range", "(applied to transmission.gear1)"):
        load_transmission(write(tmp_path, "[gears]\nteeth = 10\n"))
    with raises("transmission.bearings.2b2.balls", "16 balls", "<= 15"):
        load_transmission(write(tmp_path, "[bearings.2b2]\nballs = 16\n"))
    with raises("transmission.bearings.all.ball_diameter_m", "no room", "applied to transmission.bearings.1b1"):
        load_transmission(write(tmp_path, "[bearings.all]\nball_diameter_m = 0.013\n"))
    with raises("transmission.gear2.module_m", "differs from gear1"):
        load_transmission(write(tmp_path, "[gear2]\nmodule_m = 0.004\n"))
    with raises("transmission.center_distance_m", "no longer overlap"):
        load_transmission(write(tmp_path, "center_distance_m = 0.2\n"))
    with raises("transmission.backlash_m", ">= 0"):
        load_transmission(write(tmp_path, "[transmission]\nbacklash_m = -1.0\n"))


def test_custom_path_prefix() -> None:
    with raises("cfg.gear1.teeth", "out of range"):
        transmission_from_mapping({"gear1": {"teeth": 5}}, path="cfg")
    with raises("gear1.teeth", "out of range"):
        transmission_from_mapping({"gear1": {"teeth": 5}}, path="")


def test_missing_file(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    with raises("nothere.toml", "no such file"):
        load_transmission("nothere.toml")


def test_directory(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "adir").mkdir()
    with raises("adir", "is a directory"):
        load_transmission("adir")


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root can read any file")
def test_unreadable_file(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    path = write(tmp_path, "backlash_m = 0.0\n", "locked.toml")
    path.chmod(0)
    try:
        with raises("locked.toml", "permission denied"):
            load_transmission("locked.toml")
    finally:
        path.chmod(0o644)


def test_unreadable_file_reported(tmp_path, monkeypatch) -> None:
    """A real file that opening refuses (as for any user; a mode of 0 does not stop root)."""
    import builtins

    real_open = builtins.open
    locked = write(tmp_path, "backlash_m = 0.0\n", "locked.toml")

    def deny(file, *args, **kwargs):
        if os.fspath(file) == "locked.toml":
            raise PermissionError(13, "Permission denied", file)
        return real_open(file, *args, **kwargs)

    monkeypatch.chdir(tmp_path)
    assert locked.read_text() == "backlash_m = 0.0\n"
    with monkeypatch.context() as patch:
        patch.setattr(builtins, "open", deny)
        with raises("locked.toml", "permission denied"):
            load_transmission("locked.toml")


def test_invalid_toml(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    write(tmp_path, "backlash_m = 0.0\n[gear1\nteeth = 3\n", "bad.toml")
    with raises("bad.toml", "invalid TOML", "line 2", "column"):
        load_transmission("bad.toml")


def test_not_utf8(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "latin.toml").write_bytes(b"# \xe9\n")
    with raises("latin.toml", "not UTF-8"):
        load_transmission("latin.toml")


def test_round_trip_through_mapping(paper: Transmission) -> None:
    data = transmission_to_mapping(paper)
    assert set(data) == {f.name for f in dataclasses.fields(Transmission)}
    assert set(data["bearings"]) == set(BEARING_KEYS)
    assert data["gear1"]["teeth"] == 28
    assert data["center_distance_m"] is None
    assert transmission_from_mapping({"preset": "paper", **data}) == paper

    modified = transmission_from_mapping(
        {
            "gear1": {"teeth": 30, "profile_shift_coef": 0.2},
            "gear2": {"teeth": 45, "bore_radius_m": 0.025},
            "bearings": {"1b2": {"balls": 8, "contact_angle_deg": 10.0}},
            "center_distance_m": 0.1200,
            "friction_coefficient": 0.05,
        }
    )
    again = transmission_from_mapping({"preset": "paper", **transmission_to_mapping(modified)})
    assert again == modified
    assert again.center_distance_m == 0.12


@settings(max_examples=50, deadline=None)
@given(
    z1=st.integers(min_value=19, max_value=120),
    z2=st.integers(min_value=19, max_value=120),
    x1=st.floats(min_value=-0.2, max_value=0.5),
    x2=st.floats(min_value=-0.2, max_value=0.5),
    friction=st.floats(min_value=0.0, max_value=0.5),
)
def test_round_trip_property(z1: int, z2: int, x1: float, x2: float, friction: float) -> None:
    data = {
        "gears": {"bore_radius_m": 0.01},
        "gear1": {"teeth": z1, "profile_shift_coef": x1},
        "gear2": {"teeth": z2, "profile_shift_coef": x2},
        "friction_coefficient": friction,
    }
    try:
        t = transmission_from_mapping(data)
    except InputError:
        return  # e.g. undercut at small z with negative shift
    back = transmission_from_mapping({"preset": "paper", **transmission_to_mapping(t)})
    assert back == t
    assert hash(back) == hash(t)
    a = t.working_center_distance_m
    assert t.gear1.tip_radius_m + t.gear2.root_radius_m < a < t.gear1.tip_radius_m + t.gear2.tip_radius_m
