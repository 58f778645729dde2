"""Compiled load sharing of the original mesh model: plain arrays and scalars only.

At every evaluation of the equations of motion the forces of the candidate
contacts solve the complementarity problem of the quasi-static model
(:func:`solve_contacts`) for the current approaches; the slots' cache rows
(:mod:`cmsim.dynamics._layout`) hold the local-law coefficients, the row of
global compliances and the forces, which are also the next solve's warm
start. Nothing is allocated on the way from the right-hand side: the solve
works on the work array p.contact_work (:func:`contact_work_size`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import _numba_cache  # noqa: F401  (numba's cache folder, before any njit)
from ._layout import (
    C_ALPHA,
    C_BETA,
    C_FORCE,
    C_GAP,
    C_NX,
    C_NY,
    C_PITCH,
    C_R1,
    C_R2,
    C_ROW,
    C_VALID,
    CONTACT_MAX_ITERATIONS,
    CONTACT_TOL_M,
    I_SLOTS,
    M_HCUT,
    MD_T1,
    MD_T2,
    MD_X1,
    MD_X2,
    MD_Y1,
    MD_Y2,
)


@njit(cache=True)
def shift_warm_start(mesh_cache, mesh, slots, m):
    """Move mesh ``mesh``'s cached forces with their pairs (mesh_cache (M, 2, slots, C_SIZE)): a pair in
    slot j at pitch count m0 is in slot j + m - m0 at m."""
    old = mesh_cache[mesh, 0, 0, C_PITCH]
    if old == m:
        return
    d = int(m - old)
    for flank in range(2):
        if d >= slots or -d >= slots:
            for j in range(slots):
                mesh_cache[mesh, flank, j, C_FORCE] = 0.0
        elif d > 0:
            for j in range(slots - 1, -1, -1):
                mesh_cache[mesh, flank, j, C_FORCE] = mesh_cache[mesh, flank, j - d, C_FORCE] if j - d >= 0 else 0.0
        else:
            for j in range(slots):
                mesh_cache[mesh, flank, j, C_FORCE] = mesh_cache[mesh, flank, j - d, C_FORCE] if j - d < slots else 0.0
    mesh_cache[mesh, 0, 0, C_PITCH] = m


# work array of the contact solve (p.contact_work, one vector of W_SLOTS blocks of length c = 2 slots, then two c x c
# matrices): approach, alpha, beta, force, room, right-hand side, candidate index, active index; C; Jacobian
W_APPROACH, W_ALPHA, W_BETA, W_FORCE, W_ROOM, W_RHS, W_INDEX, W_ACTIVE = 0, 1, 2, 3, 4, 5, 6, 7
W_SLOTS = 8


def contact_work_size(candidates):
    """Length of the contact solve's work array for up to ``candidates`` contacts (its last
    element counts the solves that did not converge)."""
    return W_SLOTS * candidates + 2 * candidates * candidates + 1


@njit(cache=True)
def _solve_contacts_work(w, c, n, tol, max_iterations):
    """:func:`solve_contacts` on the work array w (capacity c, n contacts); no allocation (it runs in the rhs)."""
    a0 = W_APPROACH * c
    al = W_ALPHA * c
    be = W_BETA * c
    fo = W_FORCE * c
    ro = W_ROOM * c
    rh = W_RHS * c
    ac = W_ACTIVE * c
    cm = W_SLOTS * c
    ja = cm + c * c
    for it in range(max_iterations):
        entered = False
        for i in range(n):
            s = w[a0 + i]
            for k in range(n):
                s -= w[cm + i * c + k] * w[fo + k]
            w[ro + i] = s
        for i in range(n):
            room = w[ro + i]
            if w[fo + i] <= 0.0 and room > tol:
                f = 2e8 * room
                for _ in range(4):
                    f = room / (w[cm + i * c + i] + w[al + i] - w[be + i] * math.log(f))
                w[fo + i] = f
                entered = True
        if entered:
            continue
        m = 0
        worst = 0.0
        for i in range(n):
            f = w[fo + i]
            if f > 0.0:
                r = w[ro + i] - f * (w[al + i] - w[be + i] * math.log(f))
                w[ac + m] = i
                w[rh + m] = -r
                worst = max(worst, abs(r))
                m += 1
        if m == 0 or worst <= tol:
            return it
        for a in range(m):
            i = int(w[ac + a])
            for b in range(m):
                w[ja + a * c + b] = -w[cm + i * c + int(w[ac + b])]
            w[ja + a * c + a] -= w[al + i] - w[be + i] * (math.log(w[fo + i]) + 1.0)
        # Gaussian elimination with partial pivoting on the m x m Jacobian
        for col in range(m):
            piv = col
            for r in range(col + 1, m):
                if abs(w[ja + r * c + col]) > abs(w[ja + piv * c + col]):
                    piv = r
            if piv != col:
                for k in range(m):
                    tmp = w[ja + col * c + k]
                    w[ja + col * c + k] = w[ja + piv * c + k]
                    w[ja + piv * c + k] = tmp
                tmp = w[rh + col]
                w[rh + col] = w[rh + piv]
                w[rh + piv] = tmp
            inv = 1.0 / w[ja + col * c + col]
            for r in range(col + 1, m):
                f = w[ja + r * c + col] * inv
                if f != 0.0:
                    for k in range(col, m):
                        w[ja + r * c + k] -= f * w[ja + col * c + k]
                    w[rh + r] -= f * w[rh + col]
        for r in range(m - 1, -1, -1):
            acc = w[rh + r]
            for k in range(r + 1, m):
                acc -= w[ja + r * c + k] * w[rh + k]
            w[rh + r] = acc / w[ja + r * c + r]
        for a in range(m):
            i = int(w[ac + a])
            f = w[fo + i] + w[rh + a]
            if f > 0.0:
                w[fo + i] = f
            elif w[ro + i] + w[cm + i * c + i] * w[fo + i] <= 0.0:
                w[fo + i] = 0.0
            else:
                w[fo + i] *= 0.1
    return max_iterations


@njit(cache=True)
def solve_contacts(approach, cmat, alpha, beta, force, n, tol, max_iterations):
    """Load sharing of n candidate contacts for given approaches: forces >= 0 (in place), iterations used.

    Solves the complementarity problem of the seed's quasi-static model (its
    section 3; :mod:`cmsim.contact.load_sharing` with the approach imposed
    instead of the torque):

        r_j = a_j - (C F)_j - F_j (alpha_j - beta_j ln F_j) = 0   where F_j > 0,
        s_j = a_j - (C F)_j <= 0                                 where F_j = 0,

    a_j = delta_j - g_j [m] the approach beyond the unloaded gap, C [m/N] the
    global compliance among the candidates, delta_H = F (alpha - beta ln F)
    the Weber-Banaschek local approach. Newton's method on the active set from
    the forces given (in the kernel the previous step's: one or two
    iterations suffice); a contact whose room s_j > tol [m] at zero force
    enters with the force its own compliance gives, one whose Newton step
    ends at F <= 0 leaves when its room without its own force is <= 0 and is
    otherwise shrunk tenfold. The kernel runs the same iteration on its work
    array (:func:`_solve_contacts_work`); this entry allocates one.
    """
    w = np.zeros(W_SLOTS * n + 2 * n * n)
    for i in range(n):
        w[W_APPROACH * n + i] = approach[i]
        w[W_ALPHA * n + i] = alpha[i]
        w[W_BETA * n + i] = beta[i]
        w[W_FORCE * n + i] = force[i]
        for k in range(n):
            w[W_SLOTS * n + i * n + k] = cmat[i, k]
    it = _solve_contacts_work(w, n, n, tol, max_iterations)
    for i in range(n):
        force[i] = w[W_FORCE * n + i]
    return it


@njit(cache=True)
def mesh_contact_forces(q, m_int, m_real, dofs, mesh_cache, mesh, w):
    """Solve the original model's load sharing of mesh ``mesh`` at q; each valid slot's force goes to its C_FORCE.

    m_int, m_real, dofs: the meshes' packed rows (p.mesh.ints, reals, dofs: MD_* the six gear dofs);
    mesh_cache (M, 2, slots, C_SIZE); w: the work array (p.contact_work) of capacity 2 slots. The arrays
    are indexed in full with the mesh's index (a slice costs numba a reference count).
    """
    g1x, g1y, g1t = dofs[mesh, MD_X1], dofs[mesh, MD_Y1], dofs[mesh, MD_T1]
    g2x, g2y, g2t = dofs[mesh, MD_X2], dofs[mesh, MD_Y2], dofs[mesh, MD_T2]
    slots = m_int[mesh, I_SLOTS]
    hcut = m_real[mesh, M_HCUT]
    c = 2 * slots
    dx = q[g1x] - q[g2x]
    dy = q[g1y] - q[g2y]
    n = 0
    for flank in range(2):
        for j in range(slots):
            if mesh_cache[mesh, flank, j, C_VALID] == 0.0:
                mesh_cache[mesh, flank, j, C_FORCE] = 0.0
                continue
            pen = (
                dx * mesh_cache[mesh, flank, j, C_NX]
                + dy * mesh_cache[mesh, flank, j, C_NY]
                + mesh_cache[mesh, flank, j, C_R1] * q[g1t]
                - mesh_cache[mesh, flank, j, C_R2] * q[g2t]
                - mesh_cache[mesh, flank, j, C_GAP]
            )
            if pen < -hcut:
                mesh_cache[mesh, flank, j, C_FORCE] = 0.0
                continue
            w[W_INDEX * c + n] = flank * slots + j
            w[W_APPROACH * c + n] = pen
            w[W_ALPHA * c + n] = mesh_cache[mesh, flank, j, C_ALPHA]
            w[W_BETA * c + n] = mesh_cache[mesh, flank, j, C_BETA]
            w[W_FORCE * c + n] = max(0.0, mesh_cache[mesh, flank, j, C_FORCE])
            n += 1
    if n == 0:
        return
    cm = W_SLOTS * c
    for a in range(n):
        ia = int(w[W_INDEX * c + a])
        for b in range(n):
            w[cm + a * c + b] = mesh_cache[mesh, ia // slots, ia % slots, C_ROW + int(w[W_INDEX * c + b])]
    if _solve_contacts_work(w, c, n, CONTACT_TOL_M, CONTACT_MAX_ITERATIONS) >= CONTACT_MAX_ITERATIONS:
        w[w.shape[0] - 1] += 1.0  # not converged: counted, reported in the record's meta
    for a in range(n):
        ia = int(w[W_INDEX * c + a])
        mesh_cache[mesh, ia // slots, ia % slots, C_FORCE] = w[W_FORCE * c + a]


@njit(cache=True)
def contact_energy(q, m_int, m_real, dofs, mesh_cache, mesh, w):
    """Elastic energy [J] of mesh ``mesh``'s contacts (original model) at q: max over F >= 0 of F.a - W*(F).

    W*(F) = F.C F / 2 + sum_j F_j^2 / 2 (alpha_j - beta_j ln F_j + beta_j / 2) is the
    complementary energy of the global compliance and of the Weber-Banaschek
    law (int_0^F f (alpha - beta ln f) df); the maximum is at the solved forces,
    whose error therefore enters only to second order. The arguments are those of
    :func:`mesh_contact_forces`.
    """
    mesh_contact_forces(q, m_int, m_real, dofs, mesh_cache, mesh, w)
    g1x, g1y, g1t = dofs[mesh, MD_X1], dofs[mesh, MD_Y1], dofs[mesh, MD_T1]
    g2x, g2y, g2t = dofs[mesh, MD_X2], dofs[mesh, MD_Y2], dofs[mesh, MD_T2]
    slots = m_int[mesh, I_SLOTS]
    dx = q[g1x] - q[g2x]
    dy = q[g1y] - q[g2y]
    energy = 0.0
    for flank in range(2):
        for j in range(slots):
            c = mesh_cache[mesh, flank, j]
            f = c[C_FORCE]
            if c[C_VALID] == 0.0 or f <= 0.0:
                continue
            pen = dx * c[C_NX] + dy * c[C_NY] + c[C_R1] * q[g1t] - c[C_R2] * q[g2t] - c[C_GAP]
            energy += f * pen - 0.5 * f * f * (c[C_ALPHA] - c[C_BETA] * math.log(f) + 0.5 * c[C_BETA])
            for f2 in range(2):
                for j2 in range(slots):
                    g = mesh_cache[mesh, f2, j2, C_FORCE]
                    if g > 0.0 and mesh_cache[mesh, f2, j2, C_VALID] != 0.0:
                        energy -= 0.5 * f * c[C_ROW + f2 * slots + j2] * g
    return energy
