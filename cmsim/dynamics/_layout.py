"""Layout of the compiled kernel's arrays: the packed parameter groups, their columns, caches and output rows.

The layout itself is documented in :mod:`cmsim.dynamics._kernels`; these
constants and the named tuples of the parameter groups are shared by the
kernel modules and re-exported by it. numba compiles (and caches on disk)
functions of named tuples of arrays: the kernels read every group and array by
its name (``p.mesh.reals``), every column by a constant below.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Linear(NamedTuple):
    """The linear part: M^-1 (n,), [K | C] (n x 2n, acting on y) as CSR, C alone as CSR, f_ext (n,)."""

    minv: np.ndarray
    kc_data: np.ndarray
    kc_index: np.ndarray
    kc_pointer: np.ndarray
    c_data: np.ndarray
    c_index: np.ndarray
    c_pointer: np.ndarray
    f_ext: np.ndarray


class Roles(NamedTuple):
    """What each dof is: its nominal speed over the input speed (0 on lateral dofs), whether it is a
    rotation, the dof the input coupling acts on, the dof the load torque acts on and the sign of the
    load's generalised force per unit load torque (+1 on a load turning negatively, -1 on one turning
    positively: the load always opposes its nominal rotation), and the motor's rotor (-1 when the speed is
    imposed)."""

    speed_factor: np.ndarray
    rotation: np.ndarray
    input_dof: int
    load_dof: int
    load_sign: float
    motor_dof: int


class Bearings(NamedTuple):
    """The bearings: integer columns (B, BI_FIRST + 2 F), real columns (B, BR_FIRST + FAULT_REAL F),
    the balls' slip angles (B, Zmax, knots)."""

    ints: np.ndarray
    reals: np.ndarray
    slip: np.ndarray


class Meshes(NamedTuple):
    """The meshes, each a row of a leading mesh axis (M meshes): integer and real parameters (M, I_*)
    and (M, M_*), the six dofs of its gears (M, 6: x, y, theta of the driver, then of the driven gear),
    its table curves (M, T, 2, Q, S, fields) and the original model's compliance curves, padded to the
    largest pair curves Q and samples S among the meshes (each mesh's own counts in its ints), and
    the load torques of the tables (T,), shared by the meshes."""

    ints: np.ndarray
    reals: np.ndarray
    dofs: np.ndarray
    curves: np.ndarray
    compliance: np.ndarray
    table_torques: np.ndarray


class Drive(NamedTuple):
    """The operating point of the run: integer flags (OP_TORQUE_VARIES, OP_SPEED_VARIES, OP_TABLES) and
    reals (OP_*: the reference input speed, the constant load torque, the input coupling, the slip knots)."""

    ints: np.ndarray
    reals: np.ndarray


class Profiles(NamedTuple):
    """The packed operating profiles: load torque [N m], input speed [rad/s] (with a motor, the nominal
    motion the kernel writes as it goes, a table with a knot per sample) and the motor's supply
    (synchronous speed [rad/s] of an induction motor, armature voltage [V] of a DC motor)."""

    torque: np.ndarray
    speed: np.ndarray
    supply: np.ndarray


class Forces(NamedTuple):
    """The shaft-locked forces (:mod:`cmsim.dynamics._force_kernels`): a row per force, integer columns
    (F, N_FORCE_INT: FI_*) and real columns (F, N_FORCE_REAL: FR_*); (0, ...) arrays on a healthy machine."""

    ints: np.ndarray
    reals: np.ndarray


class Params(NamedTuple):
    """Every group of the kernel's parameters, and the work array of the contact solve."""

    linear: Linear
    roles: Roles
    bearings: Bearings
    mesh: Meshes
    drive: Drive
    profiles: Profiles
    rows: np.ndarray
    contact_work: np.ndarray
    forces: Forces


# the columns of Meshes.dofs: the driver's x, y, theta, the driven gear's x, y, theta
MD_X1, MD_Y1, MD_T1, MD_X2, MD_Y2, MD_T2 = 0, 1, 2, 3, 4, 5
# Params.rows: where the output row's parts start (after q and dq/dt: 2 n), and its width
R_BEARING, R_MESH, R_POWER, R_ENERGY, R_JUMP, R_PAIRS, R_WIDTH = 0, 1, 2, 3, 4, 5, 6
N_ROWS = 7
# the output row's mesh totals (working, reverse, squeeze, friction torques on gear 1, 2)
N_MESH_OUT = 5

# bearing_int columns: x-dof (the y-dof follows it), balls, number of faults, then (kind, ball) per fault
BI_DOF, BI_BALLS, BI_FAULTS, BI_FIRST = 0, 1, 2, 3
# bearing_real columns: the healthy bearing's 7 (Hertz constant, radial play, cage speed, cage phase, viscous
# damping, cos and sin of the ball spacing), then FAULT_REAL per fault (module doc)
BR_HERTZ, BR_PLAY, BR_CAGE_SPEED, BR_CAGE_PHASE, BR_DAMPING, BR_STEP_COS, BR_STEP_SIN = 0, 1, 2, 3, 4, 5, 6
BR_FIRST, FAULT_REAL = 7, 9
# fault kinds: a race defect (the ball column is 1 where its angle follows the load zone), a ball defect, waviness
FK_RACE_DEFECT, FK_BALL_DEFECT, FK_WAVINESS = 1, 2, 3
# ball cache (4, Zmax, N_BALL_CACHE): cos and sin of each ball's angle, its fault term e_j and the force of an
# edged spall's impact on it [N] (both 0 on healthy bearings)
B_E, B_F, N_BALL_CACHE = 2, 3, 4

# Drive.reals: reference input speed [rad/s], constant load torque [N m], input coupling stiffness
# [N m/rad] and damping [N m s/rad], the spacing of the ball-slip knots [s]; the motor: breakdown torque
# [N m] and breakdown slip speed [rad/s] (induction) or torque constant [N m/A] and armature resistance
# [ohm] (DC); the load law: the load's rated speed [rad/s], the ripple fraction, its order per load
# revolution and phase [rad]; the spacing of the nominal motion's knots with a motor [s], the rigid
# inertia sum s_i^2 m_i over the rotations [kg m^2]
OP_OMEGA, OP_TLOAD, OP_KIN, OP_CIN, OP_SLIP_DT = 0, 1, 2, 3, 4
OP_MOTOR_A, OP_MOTOR_B, OP_LOAD_RATED, OP_RIPPLE, OP_RIPPLE_ORDER, OP_RIPPLE_PHASE = 5, 6, 7, 8, 9, 10
OP_KNOT_DT, OP_RIGID_J = 11, 12
N_DRIVE_REAL = 13
# Drive.ints: 1 where the load torque / the input speed follow a profile, the number of tables T; the
# drive (DRIVE_*), the load law (LAW_*), 1 where the load torque depends on the state or the angle (a
# law or a ripple: applied in the right-hand side)
OP_TORQUE_VARIES, OP_SPEED_VARIES, OP_TABLES, OP_DRIVE, OP_LOAD_LAW, OP_LOAD_DYNAMIC = 0, 1, 2, 3, 4, 5
N_DRIVE_INT = 6
DRIVE_SPEED, DRIVE_INDUCTION, DRIVE_DC = 0, 1, 2
LAW_CONSTANT, LAW_FAN, LAW_VISCOUS = 0, 1, 2
# mesh_real columns (a row per mesh): the table's angular step and pitch [rad], the ratio z_driver / z_driven,
# friction coefficient, its velocity threshold [m/s], squeeze-film constant, film threshold and cut-off [m],
# centre distance [m], base radii [m], the working line of action (x, y) in the mesh's frame, and the
# orientation of the mesh's frame in the kernel's: cos and sin of the angle from the kernel's +y to its line
# of centres, and its handedness (+1, or -1 for a driver turning negatively: the table mirrored), and the
# table angle at t = 0 [rad] (the mesh's phase: where a gear's teeth stand as another of its meshes placed them)
M_DU, M_PITCH, M_RATIO, M_FRICTION, M_V0, M_SQUEEZE, M_HMIN = 0, 1, 2, 3, 4, 5, 6
M_CENTRE, M_RB1, M_RB2, M_LOAX, M_LOAY, M_HCUT = 7, 8, 9, 10, 11, 12
M_COS, M_SIN, M_HAND, M_PHASE = 13, 14, 15, 16
N_MESH_REAL = 17
# mesh_int columns (a row per mesh)
I_N, I_SAMPLES, I_SLOTS, I_CURVES, I_Z1, I_JMIN, I_PERIOD, I_MODEL = 0, 1, 2, 3, 4, 5, 6, 7
N_MESH_INT = 8
# mesh models (mesh_int[I_MODEL])
MODEL_PRECALCULATED, MODEL_ORIGINAL = 0, 1
# compliance-curve fields: alpha, beta, then the couplings (module doc)
CC_ALPHA, CC_BETA, CC_FIRST = 0, 1, 2
# curve field indices (cmsim.stiffness.table.FIELDS)
F_K, F_GAP, F_NX, F_NY, F_R1, F_R2, F_P1X, F_P1Y, F_P2X, F_P2Y, F_RHO1, F_RHO2, F_EGAP = range(13)
N_FIELDS_USED = 13
#: added by the packer: 1 where the gap at samples k-1..k+2 all exceed FAR_SKIP_M
F_FAR = 13

# slot cache layout (time terms of one pair slot; a cache is (M, 2 flanks, slots, C_SIZE)); the normal, the
# contact points (point 2 from the driven gear's centre) and the lever arms in the kernel's frame
C_VALID, C_TOOTH, C_GAP, C_REFF, C_FIRST = 0, 1, 2, 3, 4
CACHED_FIELDS = (F_K, F_NX, F_NY, F_R1, F_R2, F_P1X, F_P1Y, F_P2X, F_P2Y)
N_CACHED = len(CACHED_FIELDS)
C_K, C_NX, C_NY, C_R1, C_R2, C_P1X, C_P1Y, C_P2X, C_P2Y = range(C_FIRST, C_FIRST + N_CACHED)
C_SQMAX = C_FIRST + N_CACHED
# original model: the solved force (also the next solve's warm start), the pitch count m
# of the slots it belongs to, the local-law coefficients
C_FORCE, C_PITCH, C_ALPHA, C_BETA = C_SQMAX + 1, C_SQMAX + 2, C_SQMAX + 3, C_SQMAX + 4
# time terms of the operating point, kept in row [0, 0] of every mesh's cache: omega(t) [rad/s], T(t) [N m],
# d omega / dt [rad/s^2] of the nominal motion
C_OMEGA, C_TORQUE, C_ACCEL = C_SQMAX + 5, C_SQMAX + 6, C_SQMAX + 7
# pre-calculated model: elastic gap minus gap, g_e - g (the elastic force is k max(pen - shift, 0))
C_SHIFT = C_SQMAX + 8
# the input shaft's nominal rotation Phi(t) [rad] (row [0, 0]; the angle of shaft-locked forces and ripples),
# the motor's supply at t (synchronous speed [rad/s] or voltage [V]) and the load torque before its law, T(t)
# [N m] (C_TORQUE is the load torque at the nominal motion, that of the tables)
C_PHI, C_SUPPLY, C_TBASE = C_SQMAX + 9, C_SQMAX + 10, C_SQMAX + 11
# then the row of global compliances to the 2 slots candidates (flank f' * slots + slot j')
C_ROW = C_SQMAX + 12
C_SIZE = C_ROW
#: displacement tolerance of the contact solve [m]
CONTACT_TOL_M = 1e-15
CONTACT_MAX_ITERATIONS = 60
#: a slot whose gap exceeds this carries no force and is not evaluated [m]
FAR_SKIP_M = 5e-4
# mesh diagnostics: working total, reverse total, squeeze total, friction torques on gear 1, 2,
# power dissipated in the mesh, then the working force of each pair channel
N_MESH_DIAG = 6

# shaft-locked forces (Forces.ints): the x and y dofs the force acts on and the rotation its torque acts on
# (-1 where it has none)
FI_X, FI_Y, FI_THETA = 0, 1, 2
N_FORCE_INT = 3
# Forces.reals: the speed factor s of the shaft it is locked to, its shaft order k, its phase [rad], the
# coefficients of its amplitude A = c_w2 (k s omega)^2 + c_torque T + c_const and of the tangential part
# B = c_accel k s alpha (:func:`cmsim.dynamics._force_kernels.shaft_forces`)
FR_SPEED, FR_ORDER, FR_PHASE, FR_W2, FR_ACCEL, FR_TORQUE, FR_CONST = 0, 1, 2, 3, 4, 5, 6
N_FORCE_REAL = 7
