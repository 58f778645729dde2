"""The compiled kernels run as plain Python (numba's ``py_func``) against formulas written out here.

Every njit dispatcher of the kernel modules is replaced by its Python function for the test
(:func:`plain_kernels`), so that the calls between kernels run as Python too: a failure names
the line of the kernel. The expected numbers come from the laws, not from the code:

- ball forces: the Hertzian sum F = sum_j K max(r cos(psi_j - theta) - c - e_j, 0)^1.5 (cos psi_j, sin psi_j)
  over the balls at angles psi_j for a ring displaced by r at angle theta with radial play c
  (T. A. Harris & M. N. Kotzalas, *Rolling Bearing Analysis*, 5th ed., 2007, ch. 7);
- fault terms: a race defect of half-width a and depth h takes h cos(pi u / (2 a)) off the
  deflection of a ball u from its centre (|u| < a), a ball defect the same on its ball, waviness of
  order n and amplitude A adds A cos(n u) (the model of :mod:`cmsim.faults.bearing`);
- friction in the mesh: the sliding velocity of a contact s from the pitch point along the line of
  action is (omega_1 + omega_2) s, so Coulomb friction -mu N tanh(v_s / v0) changes sign at the pitch point;
- ball angles: cage phase + cage speed t + 2 pi j / Z + the linearly interpolated slip;
- the load sharing: the forces solve delta_j - (C F)_j = F_j (alpha_j - beta_j ln F_j) where F_j > 0.
"""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from numba.core.registry import CPUDispatcher

from cmsim.dynamics import _contact_kernels, _kernels, _profile_kernels, _time_kernels
from cmsim.dynamics.dofs import N_DOF, dof

K = _kernels
#: the six dofs of the paper's mesh (x, y, theta of gear 1 on node 1R1, then of gear 2 on 2R1)
MESH_DOFS = np.array([dof(n, c) for n in ("1R1", "2R1") for c in ("x", "y", "theta")])
G1X, G1Y, G1T, G2X, G2Y, G2T = MESH_DOFS

#: Hertz constant of a ball [N/m^1.5], radial play [m] and balls of the seed's 209 bearing
HERTZ, PLAY, BALLS = 1.2e10, 7.5e-6, 9


@pytest.fixture
def plain_kernels(monkeypatch):
    """Every compiled kernel replaced by its Python function in the kernel modules (restored afterwards)."""
    for module in (_kernels, _contact_kernels, _time_kernels, _profile_kernels):
        for name, value in list(vars(module).items()):
            if isinstance(value, CPUDispatcher):
                monkeypatch.setattr(module, name, value.py_func)
    assert not isinstance(K.bearing_forces, CPUDispatcher)
    return K


def harris_force(x, y, play, psi, loss=0.0):
    """Housing force [N] of one bearing: sum over the balls of K delta^1.5 along each ball's direction."""
    r, theta = math.hypot(x, y), math.atan2(y, x)
    delta = np.maximum(r * np.cos(psi - theta) - play - loss, 0.0)
    f = HERTZ * delta**1.5
    return np.array([np.sum(f * np.cos(psi)), np.sum(f * np.sin(psi))])


def one_bearing(psi, x_dof=0, faults=(), play=PLAY):
    """Kernel arrays of one bearing: balls at the angles psi [rad], faults (kind, ball, ref, rate, size, depth)
    and, for an edged race defect, (ball radius, race radius) after them."""
    b_int = np.zeros((1, K.BI_FIRST + 2 * max(len(faults), 1)), dtype=np.int64)
    b_real = np.zeros((1, K.BR_FIRST + K.FAULT_REAL * max(len(faults), 1)))
    b_int[0, [K.BI_DOF, K.BI_BALLS, K.BI_FAULTS]] = x_dof, len(psi), len(faults)
    b_real[0, [K.BR_HERTZ, K.BR_PLAY]] = HERTZ, play
    for f, (kind, ball, *values) in enumerate(faults):
        b_int[0, K.BI_FIRST + 2 * f : K.BI_FIRST + 2 * f + 2] = kind, ball
        b_real[0, K.BR_FIRST + K.FAULT_REAL * f : K.BR_FIRST + K.FAULT_REAL * f + len(values)] = values
    balls_cs = np.zeros((1, len(psi), K.N_BALL_CACHE))
    balls_cs[0, :, 0] = np.cos(psi)
    balls_cs[0, :, 1] = np.sin(psi)
    p = SimpleNamespace(bearings=SimpleNamespace(ints=b_int, reals=b_real, slip=None), mesh=None)
    return p, balls_cs


def kernel_force(kernels, x, y, p, balls_cs, x_dof=0):
    q = np.zeros(N_DOF)
    q[x_dof], q[x_dof + 1] = x, y
    acc = np.zeros(N_DOF)
    housing = np.zeros((1, 2))
    kernels.bearing_forces(q, acc, p.bearings.ints, p.bearings.reals, balls_cs, housing)
    np.testing.assert_array_equal(acc[x_dof : x_dof + 2], -housing[0])  # the rings take the opposite force
    assert np.count_nonzero(acc) <= 2
    return housing[0]


def test_ball_forces_are_the_hertzian_sum_over_the_balls(plain_kernels):
    spacing = 2 * math.pi / BALLS
    for phase in (0.0, 0.13, 0.5 * spacing):
        psi = phase + spacing * np.arange(BALLS)
        for x_dof in (0, 6):
            p, balls_cs = one_bearing(psi, x_dof)
            for x, y in ((12e-6, 0.0), (-3e-6, 15e-6), (20e-6, -20e-6), (1e-6, 2e-6)):
                expected = harris_force(x, y, PLAY, psi)
                got = kernel_force(plain_kernels, x, y, p, balls_cs, x_dof)
                np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-9)


def test_ball_forces_one_loaded_ball_and_the_play(plain_kernels):
    psi = 2 * math.pi / BALLS * np.arange(BALLS)
    p, balls_cs = one_bearing(psi)
    # along ball 0, 2 um beyond the play: the neighbours at 40 deg stay unloaded (9.5 um cos 40 < 7.5 um)
    assert 9.5e-6 * math.cos(2 * math.pi / BALLS) < PLAY
    np.testing.assert_allclose(kernel_force(plain_kernels, 9.5e-6, 0.0, p, balls_cs), [HERTZ * 2e-6**1.5, 0.0])
    # within the play no ball touches
    for angle in np.linspace(0, 2 * math.pi, 13):
        r = 0.999 * PLAY
        assert np.all(kernel_force(plain_kernels, r * math.cos(angle), r * math.sin(angle), p, balls_cs) == 0.0)


def fault_losses(kernels, t, psi, faults):
    p, balls_cs = one_bearing(psi, faults=faults)
    balls_cs[0, :, K.B_E] = 99.0  # stale values of an earlier stage: overwritten
    kernels.fault_terms(t, p, balls_cs)
    return balls_cs[0, :, K.B_E], p, balls_cs


def test_race_defect_depth_is_taken_exactly_at_the_ball_angles_over_the_defect(plain_kernels):
    centre, half, depth = 0.3, 0.05, 5e-6
    offsets = np.array([0.0, half / 2, -half / 3, 0.999 * half, -1.001 * half, 1.5 * half, math.pi, 2.0, -2.5])
    psi = centre + offsets
    expected = np.where(np.abs(offsets) < half, depth * np.cos(math.pi * offsets / (2 * half)), 0.0)
    assert expected[0] == depth and expected[1] == pytest.approx(depth / math.sqrt(2))
    outer = [(K.FK_RACE_DEFECT, 0, centre, 0.0, half, depth)]
    losses, p, balls_cs = fault_losses(plain_kernels, 0.0123, psi, outer)
    np.testing.assert_allclose(losses, expected, rtol=1e-12, atol=1e-18)
    # an inner-race defect turning at 50 rad/s reaches the same angles at t = (centre - 0.1) / 50
    inner = [(K.FK_RACE_DEFECT, 0, 0.1, 50.0, half, depth)]
    losses, _, _ = fault_losses(plain_kernels, (centre - 0.1) / 50.0, psi, inner)
    np.testing.assert_allclose(losses, expected, rtol=1e-9, atol=1e-18)
    # the ball on the defect loses its depth of deflection: K (delta - h)^1.5
    losses, p, balls_cs = fault_losses(plain_kernels, 0.0, psi, outer)
    r = 14e-6
    x, y = r * math.cos(centre), r * math.sin(centre)
    np.testing.assert_allclose(
        kernel_force(plain_kernels, x, y, p, balls_cs), harris_force(x, y, PLAY, psi, expected), rtol=1e-12
    )
    # a ball alone on the defect's centre: K (r - c - h)^1.5 along its direction
    losses, p, balls_cs = fault_losses(plain_kernels, 0.0, np.array([centre]), outer)
    expected_force = HERTZ * (r - PLAY - depth) ** 1.5 * np.array([math.cos(centre), math.sin(centre)])
    np.testing.assert_allclose(kernel_force(plain_kernels, x, y, p, balls_cs), expected_force, rtol=1e-12)


def test_edged_race_defect_is_the_path_of_the_ball_over_the_edges(plain_kernels):
    """A ball of radius R over a spall of width w on a race of radius r pivots on the nearer edge, at s
    from it: its centre drops R - sqrt(R^2 - s^2) until it reaches the bottom h (circle geometry)."""
    ball_r, race_r, width, depth = 6e-3, 30e-3, 3e-3, 40e-6
    centre, half = 0.3, 0.5 * width / race_r
    edge = math.sqrt(2 * ball_r * depth - depth**2)  # the length over which the ball reaches the bottom
    s = np.array([0.0, 0.25 * edge, 0.5 * edge, 0.9 * edge, 1.1 * edge, 0.5 * width, -1e-4])  # from the edge
    psi = centre - half + s / race_r
    drop = ball_r - np.sqrt(ball_r**2 - np.clip(s, 0.0, None) ** 2)
    expected = np.where(s > 0, np.minimum(depth, drop), 0.0)
    assert expected[3] < depth and expected[4] == depth and expected[5] == depth and expected[6] == 0.0
    # the drop over a quarter of the edge length is a sixteenth of the depth (s^2 / 2R to first order)
    assert expected[1] == pytest.approx(depth / 16, rel=0.01)
    edged = [(K.FK_RACE_DEFECT, 0, centre, 0.0, half, depth, ball_r, race_r)]
    losses, _, _ = fault_losses(plain_kernels, 0.0, psi, edged)
    np.testing.assert_allclose(losses, expected, rtol=1e-9, atol=1e-18)
    # symmetric about the centre: the trailing edge as the leading one
    losses, _, _ = fault_losses(plain_kernels, 0.0, 2 * centre - psi, edged)
    np.testing.assert_allclose(losses, expected, rtol=1e-9, atol=1e-18)


@pytest.mark.parametrize("offset", [0.0, 0.02])
def test_edged_spall_impact_is_a_half_sine_of_its_impulse_after_each_kink(plain_kernels, offset):
    """The impact force on a ball passing a kink at cage speed omega: (pi J / 2 t_c) sin(pi tau / t_c) for
    0 <= tau < t_c after it, so that its integral over the passage is the impulse J (one kink at the
    centre, or two at +-offset)."""
    ball_r, race_r, half, depth, impulse, duration, cage = 6.35e-3, 38.85e-3, 0.04, 2e-4, 3e-3, 5e-5, 60.0
    times = np.linspace(-1.5e-3, 1.5e-3, 30001)  # the ball's passage: u = cage t about the centre
    forces = []
    for t in times:
        p, balls_cs = one_bearing(
            np.array([cage * t]),
            faults=[(K.FK_RACE_DEFECT, 0, 0.0, 0.0, half, depth, ball_r, race_r, offset, impulse, duration)],
        )
        p.bearings.reals[0, K.BR_CAGE_SPEED] = cage
        plain_kernels.fault_terms(0.0, p, balls_cs)
        forces.append(balls_cs[0, 0, K.B_F])
    forces = np.array(forces)
    kinks = (0.0,) if offset == 0.0 else (-offset, offset)
    expected = np.zeros_like(times)
    for u_k in kinks:
        tau = times - u_k / cage
        inside = (tau >= 0) & (tau < duration)
        expected[inside] += 0.5 * math.pi * impulse / duration * np.sin(math.pi * tau[inside] / duration)
    np.testing.assert_allclose(forces, expected, rtol=1e-9, atol=1e-9)
    assert np.trapezoid(forces, times) == pytest.approx(len(kinks) * impulse, rel=1e-3)
    # the impact adds to the contact force of a ball the rings press (past the play), along its direction,
    # even where the defect takes it off the race; a ball within the play takes none
    p, balls_cs = one_bearing(np.array([0.3]))
    balls_cs[0, 0, K.B_F] = 250.0
    balls_cs[0, 0, K.B_E] = 1e-3
    r = PLAY + 1e-6
    np.testing.assert_allclose(
        kernel_force(plain_kernels, r * math.cos(0.3), r * math.sin(0.3), p, balls_cs),
        [250.0 * math.cos(0.3), 250.0 * math.sin(0.3)],
    )
    r = PLAY - 1e-6
    assert np.all(kernel_force(plain_kernels, r * math.cos(0.3), r * math.sin(0.3), p, balls_cs) == 0.0)


def test_ball_defect_acts_on_its_ball_when_it_faces_a_race(plain_kernels):
    psi = 2 * math.pi / BALLS * np.arange(BALLS)
    half, depth, ball = 0.03, 4e-6, 4
    for spin, u in ((math.pi - 0.01, -0.01), (2 * math.pi + 0.02, 0.02), (0.0, 0.0), (math.pi / 2, None)):
        losses, _, _ = fault_losses(plain_kernels, 0.0, psi, [(K.FK_BALL_DEFECT, ball, spin, 0.0, half, depth)])
        expected = np.zeros(BALLS)
        if u is not None:
            expected[ball] = depth * math.cos(math.pi * u / (2 * half))
        np.testing.assert_allclose(losses, expected, rtol=1e-9, atol=1e-18)
    # spinning at 300 rad/s from 1 rad, it faces the outer race (2 pi) at t = (2 pi - 1) / 300
    losses, _, _ = fault_losses(
        plain_kernels, (2 * math.pi - 1.0) / 300.0, psi, [(K.FK_BALL_DEFECT, ball, 1.0, 300.0, half, depth)]
    )
    assert losses[ball] == pytest.approx(depth, rel=1e-9) and np.count_nonzero(losses) == 1


def test_waviness_and_two_faults_add_up(plain_kernels):
    psi = 0.2 + 2 * math.pi / BALLS * np.arange(BALLS)
    crest, order, amplitude = 0.7, 3.0, 1e-6
    wavy = (K.FK_WAVINESS, 0, crest, 0.0, order, amplitude)
    losses, _, _ = fault_losses(plain_kernels, 0.0, psi, [wavy])
    np.testing.assert_allclose(losses, -amplitude * np.cos(order * (psi - crest)), rtol=1e-12, atol=1e-18)
    defect = (K.FK_RACE_DEFECT, 0, psi[2], 0.0, 0.05, 5e-6)
    both, _, _ = fault_losses(plain_kernels, 0.0, psi, [wavy, defect])
    expected = -amplitude * np.cos(order * (psi - crest))
    expected[2] += 5e-6
    np.testing.assert_allclose(both, expected, rtol=1e-12, atol=1e-18)


def test_a_healthy_bearing_keeps_no_fault_terms(plain_kernels):
    psi = 2 * math.pi / BALLS * np.arange(BALLS)
    p, balls_cs = one_bearing(psi)
    plain_kernels.fault_terms(0.0, p, balls_cs)
    assert np.all(balls_cs[0, :, K.B_E] == 0.0)


def test_ball_angles_are_cage_spacing_and_interpolated_slip(plain_kernels):
    rng = np.random.default_rng(3)
    cage_rate, cage_phase, slip_dt, knots = 43.0, 0.4, 1e-3, 6
    p, balls_cs = one_bearing(np.zeros(BALLS))
    p.bearings.reals[0, K.BR_CAGE_SPEED : K.BR_STEP_SIN + 1] = (
        cage_rate,
        cage_phase,
        0.0,
        math.cos(2 * math.pi / BALLS),
        math.sin(2 * math.pi / BALLS),
    )
    slip = rng.uniform(-0.3, 0.3, (1, BALLS, knots))
    slip[0, 1] = 0.0  # a ball without slip
    p.bearings.slip = slip
    p.drive = SimpleNamespace(reals=np.zeros(K.N_DRIVE_REAL))
    p.drive.reals[K.OP_SLIP_DT] = slip_dt
    for t in (0.0, 0.00137, 0.0031, 0.0049999):
        plain_kernels.ball_terms(t, p, balls_cs)
        k = int(t / slip_dt)
        w = t / slip_dt - k
        s = (1 - w) * slip[0, :, k] + w * slip[0, :, k + 1]
        psi = cage_phase + cage_rate * t + 2 * math.pi * np.arange(BALLS) / BALLS + s
        np.testing.assert_allclose(balls_cs[0, :, 0], np.cos(psi), atol=1e-12)
        np.testing.assert_allclose(balls_cs[0, :, 1], np.sin(psi), atol=1e-12)


def test_catmull_rom_weights_reproduce_quadratics(plain_kernels):
    for t in np.linspace(0.0, 0.99, 12):
        w = np.array(plain_kernels.catmull_rom_weights(t))
        nodes = np.array([-1.0, 0.0, 1.0, 2.0])
        for poly in ((1.0, 0.0, 0.0), (0.3, -2.0, 0.0), (0.5, 1.5, -0.7)):
            assert w @ np.polyval(poly[::-1], nodes) == pytest.approx(np.polyval(poly[::-1], t), abs=1e-12)


# ---- friction in the mesh --------------------------------------------------------------------------------

#: the seed's gears: 28 teeth, module 3.175 mm, 20 deg; centre distance [m], base radius [m]
CENTRE = 28 * 3.175e-3
RB = 28 * 3.175e-3 / 2 * math.cos(math.radians(20.0))


def one_contact(s, omega, mu=0.05, v0=0.01, ratio=1.0, stiffness=3e8, penetration=1e-5):
    """Kernel arrays of one contact s [m] from the pitch point along the line of action of gears on
    (0, 0) and (0, CENTRE) turning at omega and -ratio omega."""
    alpha = math.radians(20.0)
    n = np.array([math.cos(alpha), -math.sin(alpha)])  # normal on gear 1 (unit), along the line of action
    pitch = np.array([0.0, ratio / (1.0 + ratio) * CENTRE])
    point = pitch + s * n
    m_real = np.zeros(K.N_MESH_REAL)
    m_real[[K.M_RATIO, K.M_FRICTION, K.M_V0, K.M_HMIN, K.M_HCUT, K.M_CENTRE]] = ratio, mu, v0, 1e-6, 1e-3, CENTRE
    cache = np.zeros((2, 1, K.C_ROW + 2))
    c = cache[0, 0]
    c[K.C_VALID], c[K.C_GAP], c[K.C_K] = 1.0, -penetration, stiffness
    c[K.C_NX], c[K.C_NY], c[K.C_R1], c[K.C_R2] = n[0], n[1], RB, -RB
    # the contact point from gear 1's centre and from gear 2's (the cache keeps both in the kernel's frame)
    c[K.C_P1X], c[K.C_P1Y], c[K.C_P2X], c[K.C_P2Y] = point[0], point[1], point[0], point[1] - CENTRE
    return m_real, cache, n, point


def mesh_acc(kernels, s, omega, **kw):
    m_real, cache, n, point = one_contact(s, omega, **kw)
    acc = np.zeros(N_DOF)
    diag = np.zeros(K.N_MESH_DIAG + 1)
    q, qd = np.zeros(N_DOF), np.zeros(N_DOF)
    factor = np.zeros(N_DOF)
    factor[[G1T, G2T]] = 1.0, -kw.get("ratio", 1.0)  # gear 2 turns the other way at the ratio
    kernels._add_pair_forces(
        q, qd, acc, m_real[None], MESH_DOFS[None], factor, cache[None], 0, diag[None], True, 1, omega, False
    )
    return acc, diag, n, point


def test_friction_follows_the_sliding_velocity_and_changes_sign_at_the_pitch_point(plain_kernels):
    mu, v0, k, pen = 0.05, 0.01, 3e8, 1e-5
    normal = k * pen
    for ratio in (1.0, 0.5):
        for omega in (104.72, -104.72):
            signs = []
            for s in (-6e-3, -1e-3, -1e-6, 0.0, 1e-6, 1e-3, 6e-3):
                acc, diag, n, point = mesh_acc(plain_kernels, s, omega, mu=mu, v0=v0, ratio=ratio)
                t = np.array([-n[1], n[0]])
                sliding = (omega + ratio * omega) * s  # (omega_1 + omega_2) s, omega_2 = ratio omega the other way
                friction = -mu * normal * math.tanh(sliding / v0) * t  # on gear 1
                np.testing.assert_allclose(acc[[G1X, G1Y]], -normal * n + friction, rtol=1e-9, atol=1e-9)
                np.testing.assert_allclose(acc[[G2X, G2Y]], normal * n - friction, rtol=1e-9, atol=1e-9)
                moment1 = point[0] * friction[1] - point[1] * friction[0]
                lever2 = point - [0.0, CENTRE]
                moment2 = lever2[0] * friction[1] - lever2[1] * friction[0]
                assert acc[G1T] == pytest.approx(-normal * RB + moment1, rel=1e-9, abs=1e-9)
                assert acc[G2T] == pytest.approx(-normal * RB - moment2, rel=1e-9, abs=1e-9)
                assert diag[3] == pytest.approx(moment1, rel=1e-9, abs=1e-12)
                along = (acc[[G1X, G1Y]] + normal * n) @ t
                signs.append(np.sign(round(along, 9)))
            # against the sliding: opposite to s for omega > 0, none at the pitch point
            expected = -np.sign(omega) * np.array([-1, -1, -1, 0, 1, 1, 1])
            np.testing.assert_array_equal(signs, expected)


def test_no_friction_without_load_or_coefficient(plain_kernels):
    acc, diag, n, _ = mesh_acc(plain_kernels, 3e-3, 100.0, mu=0.0)
    np.testing.assert_allclose(acc[[G1X, G1Y]], -3e8 * 1e-5 * n, rtol=1e-12)
    acc, diag, n, _ = mesh_acc(plain_kernels, 3e-3, 100.0, penetration=-1e-7)  # a film, no contact
    assert acc[G1X] == 0.0 and acc[G1Y] == 0.0 and diag[3] == 0.0


# ---- the original model's load sharing -------------------------------------------------------------------


def weber_banaschek_coefficients(b=6.35e-3, r_eff=7.6e-3, depth=2.6e-3, e=210e9, nu=0.3):
    """alpha, beta [m/N] of delta_H = F (alpha - beta ln F) for two equal steel bodies (Weber & Banaschek 1953)."""
    e_star = e / (2 * (1 - nu**2))
    one = 2 * (1 - nu**2) / (math.pi * e * b)
    beta = one
    alpha = 2 * one * (math.log(2 * depth) - nu / (2 * (1 - nu))) - beta * math.log(4 * r_eff / (math.pi * b * e_star))
    return alpha, beta


def test_contact_forces_solve_the_complementarity_problem(plain_kernels):
    alpha, beta = weber_banaschek_coefficients()
    forces = np.array([900.0, 350.0, 0.0])
    cmat = np.array([[2.0e-9, 0.6e-9, 0.2e-9], [0.6e-9, 2.2e-9, 0.5e-9], [0.2e-9, 0.5e-9, 1.9e-9]])
    a = np.array([f * (alpha - beta * math.log(f)) if f > 0 else 0.0 for f in forces]) + cmat @ forces
    a[2] = (cmat @ forces)[2] - 2e-7  # no room: stays out of contact
    got = np.zeros(3)
    iterations = plain_kernels.solve_contacts(a, cmat, np.full(3, alpha), np.full(3, beta), got, 3, 1e-15, 60)
    assert iterations < 60
    np.testing.assert_allclose(got, forces, rtol=1e-9, atol=0.0)
    # from the solution as a warm start: no iteration needed
    assert plain_kernels.solve_contacts(a, cmat, np.full(3, alpha), np.full(3, beta), got, 3, 1e-15, 60) == 0
