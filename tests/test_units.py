"""cmsim.units against exact values, and no rpm or degree conversion written inline elsewhere in cmsim."""

from __future__ import annotations

import ast
import io
import math
import tokenize
from pathlib import Path

import numpy as np
import pytest

from cmsim import units

PACKAGE = Path(units.__file__).resolve().parent

#: inline conversions that stay, by their source line (stripped), with the reason; a site whose
#: replacement by a call of cmsim.units would change a float's last bit stays as it is written
ALLOWED_INLINE = {
    # 60 / (N z n) is not bit for bit 1 / rpm_to_hz(N z n)
    "mesh_step = 60.0 / (STEPS_PER_MESH_PERIOD * order * run_speed[1])": "bits",
    "revolution = 60.0 / self.speed_rpm": "bits",
    # not a speed: records per second to records per minute, a benchmark's figure
    "rates[workers] = result.records / (time.perf_counter() - t0) * 60.0": "not rpm",
    # angles shown on plot axes, and finite-element mesh-quality angles compared with a limit in degrees
    "deg = np.degrees(angle)": "display",
    "x = np.degrees(u + i * table.pitch_rad)": "display",
    "turn = np.degrees(np.arccos(np.clip((normals[fillet] * radial).sum(-1), -1, 1)))": "mesh quality",
    "fillet_turn = float(np.degrees(np.max(np.abs(np.diff(np.interp(nodes, arc, angle))))))": "mesh quality",
    # bit for bit rpm_to_hz / deg_to_rad calls, left to the modules' owners in this change
    "shaft_hz = speed_rpm / 60.0": "pending",
    "shaft_hz = spec.speed_rpm / 60.0": "pending",
    "n_pair = min(len(t), int(round((PAIR_CYCLES + 1) * fs / (spec.speed_rpm / 60.0 * z1))) + 1)": "pending",
    "[K.PK_SINE, 0.0, self.mean * scale, self.amplitude * scale, self.frequency_hz, math.radians(self.phase_deg)]": (
        "pending"
    ),
}

_ANGLE_FUNCTIONS = {"radians", "degrees", "deg2rad", "rad2deg"}

#: two units in the last place of a double near 1
ULP2 = 2.0 * 2.0**-52


def _number(text: str) -> complex:
    return complex(ast.literal_eval(text))


def inline_conversions(root: Path) -> list[tuple[str, int, str]]:
    """(module, line, source line) of each 60 next to * or / and each math/numpy angle conversion in the code.

    Tokens, not text: comments and docstrings do not count.
    """
    found = []
    for path in sorted(root.rglob("*.py")):
        if path == root / "units.py":
            continue
        text = path.read_text(encoding="utf-8")
        lines = text.splitlines()
        tokens = list(tokenize.generate_tokens(io.StringIO(text).readline))
        for i, tok in enumerate(tokens):
            before = tokens[i - 1].string if i > 0 else ""
            after = tokens[i + 1].string if i + 1 < len(tokens) else ""
            minutes = (
                tok.type == tokenize.NUMBER
                and _number(tok.string) == 60.0
                and (before in {"*", "/"} or after in {"*", "/"})
            )
            angle = (
                tok.type == tokenize.NAME
                and tok.string in _ANGLE_FUNCTIONS
                and i >= 2
                and before == "."
                and tokens[i - 2].string in {"math", "np", "numpy"}
            )
            if minutes or angle:
                found.append((str(path.relative_to(root.parent)), tok.start[0], lines[tok.start[0] - 1].strip()))
    return found


def test_rpm_conversions_are_exact_where_the_numbers_are():
    # the functions keep the operation order of the inline expressions they replaced, so these hold
    # to the last bit or two, not exactly
    assert units.rpm_to_rad_s(60.0) == pytest.approx(2.0 * math.pi, rel=ULP2, abs=0.0)
    assert units.rpm_to_rad_s(30.0) == pytest.approx(math.pi, rel=ULP2, abs=0.0)
    assert units.rpm_to_rad_s(0.0) == 0.0
    assert units.rad_s_to_rpm(2.0 * math.pi) == pytest.approx(60.0, rel=ULP2, abs=0.0)
    assert units.rad_s_to_rpm(math.pi) == pytest.approx(30.0, rel=ULP2, abs=0.0)
    assert units.rpm_to_hz(60.0) == 1.0
    assert units.rpm_to_hz(1000.0) == pytest.approx(50.0 / 3.0, rel=1e-15)
    # the seed's 1000 rpm and 28 teeth: 16.667 Hz shaft, 466.67 Hz mesh
    assert 28 * units.rpm_to_hz(1000.0) == pytest.approx(1400.0 / 3.0, rel=1e-15)


def test_rpm_conversions_accept_arrays():
    omega = np.array([0.0, math.pi, 2.0 * math.pi])
    assert units.rad_s_to_rpm(omega) == pytest.approx([0.0, 30.0, 60.0], rel=ULP2, abs=0.0)


def test_angle_and_length_conversions():
    assert units.deg_to_rad(180.0) == math.pi
    assert units.deg_to_rad(90.0) == math.pi / 2.0
    assert units.rad_to_deg(math.pi) == 180.0
    assert units.rad_to_deg(units.deg_to_rad(20.0)) == pytest.approx(20.0, rel=1e-15)
    assert units.mm_to_m(1.0) == 1e-3
    assert units.mm_to_m(3.175) == pytest.approx(0.003175, rel=1e-15)
    assert units.m_to_mm(0.1) == 100.0
    assert units.um_to_m(1.0) == 1e-6
    assert units.um_to_m(20.0) == pytest.approx(2e-5, rel=1e-15)


def test_each_function_computes_the_inline_expression_it_replaced_bit_for_bit():
    rng = np.random.default_rng(20261216)
    for x in [*rng.uniform(0.0, 1e5, 2000), *rng.uniform(-360.0, 360.0, 2000), 1000.0, 1330.0, 997.3]:
        x = float(x)
        assert units.rpm_to_rad_s(x) == x * 2.0 * math.pi / 60.0
        assert units.rad_s_to_rpm(x) == x * 60.0 / (2.0 * math.pi)
        assert units.rpm_to_hz(x) == x / 60.0
        assert units.deg_to_rad(x) == math.radians(x)
        assert units.rad_to_deg(x) == math.degrees(x)
        assert units.mm_to_m(x) == x * 1e-3
        assert units.m_to_mm(x) == x * 1e3
        assert units.um_to_m(x) == x * 1e-6
    assert units.rpm_to_rad_s(1.0) == 2.0 * math.pi / 60.0  # the speed profile's rpm -> rad/s scale


def test_no_rpm_or_degree_conversion_is_written_inline_outside_units():
    unexpected = [f"{m}:{n}: {line}" for m, n, line in inline_conversions(PACKAGE) if line not in ALLOWED_INLINE]
    assert not unexpected, "convert through cmsim.units:\n" + "\n".join(unexpected)


def test_the_scan_finds_an_inline_conversion(tmp_path):
    root = tmp_path / "pkg"
    root.mkdir()
    (root / "units.py").write_text("def f(x):\n    return x * 2.0 * math.pi / 60.0\n")
    (root / "a.py").write_text(
        '"""60 / 2 in a docstring."""\n'
        "# 60 * 3 in a comment\n"
        "omega = speed_rpm * 2.0 * math.pi / 60.0\n"
        "hz = rpm / 60\n"
        "angle = np.deg2rad(angle_deg)\n"
        "teeth = 60\n"
    )
    found = inline_conversions(root)
    assert [(n, line) for _, n, line in found] == [
        (3, "omega = speed_rpm * 2.0 * math.pi / 60.0"),
        (4, "hz = rpm / 60"),
        (5, "angle = np.deg2rad(angle_deg)"),
    ]
