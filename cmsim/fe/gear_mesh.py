"""Mapped quadrilateral mesh of a gear (or a sector of it) from its generated tooth.

Each half tooth pitch (tooth centre line to the middle of the tooth space) is
meshed as two transfinite (Coons) blocks built from the exact generated
outline (:class:`cmsim.geometry.ToothProfile`):

- the *tooth block*, between the tooth centre line, the tip land, the flank
  (tip rounding, involute and the upper part of the fillet) and an arc across
  the tooth at the radius of a fillet point F (where the fillet is inclined
  by FILLET_SPLIT_DEG to the root circle's tangent), graded towards the flank;
- the *rim block*, from the bore up to that arc and the rest of the outline
  (lower fillet and half the root circle), on radial lines, graded towards
  the root.

The half pitch is mirrored to the whole pitch and repeated around the gear;
coincident vertices are merged. ``density`` scales every element count, so
density 2 halves every element edge of density 1 (a uniform refinement, which
a convergence study needs). With ``sector_teeth`` < z only that many teeth,
centred on tooth 0, are meshed and the two radial cut faces are held fixed with
the bore.

Reference: W. J. Gordon & C. A. Hall, "Construction of curvilinear coordinate
systems and applications to mesh generation", Int. J. Numer. Meth. Eng. 7
(1973) 461-477 (transfinite interpolation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..geometry.tooth import FILLET, INVOLUTE, TIP_LAND, TIP_ROUNDING, ToothProfile

__all__ = [
    "ELEMENTS_PER_DENSITY",
    "FILLET_SPLIT_DEG",
    "MAX_FILLET_TURN_DEG",
    "RIM_GROWTH",
    "GearMesh",
    "check_fe_density",
    "gear_mesh",
]

#: the fillet point F where tooth and rim blocks meet: fillet inclined this much [deg]
FILLET_SPLIT_DEG = 60.0
#: largest turn of the fillet's normal over one element edge accepted [deg]
MAX_FILLET_TURN_DEG = 20.0
#: elements per unit of density: across half a tooth, up the flank, along the lower fillet and root
ELEMENTS_PER_DENSITY = (3, 10, 4)
#: growth of the radial element size from the root down to the bore
RIM_GROWTH = 1.3
#: flank of a tooth in the body frame: the left flank (x < 0) and the right flank (x > 0)
LEFT, RIGHT = 0, 1


@dataclass(frozen=True, eq=False)
class GearMesh:
    """Vertices, quadrilaterals and the flank vertices of a meshed gear or sector.

    Attributes
    ----------
    points_m : (n, 2) vertices [m], gear frame, tooth 0 centred on +y.
    quads : (m, 4) vertex numbers, counter-clockwise.
    teeth : tuple of the tooth numbers meshed (tooth k is tooth 0 turned by
        2 pi k / z counter-clockwise).
    flank_vertices : dict (tooth, flank) -> vertex numbers along that flank, root to tip.
    bore_radius_m, sector : the bore and whether the cut faces of a sector are fixed.
    fillet_turn_deg : the largest turn of the fillet's normal over one element edge [deg].
    """

    points_m: np.ndarray
    quads: np.ndarray
    teeth: tuple
    teeth_total: int
    flank_vertices: dict
    bore_radius_m: float
    sector: bool
    fillet_turn_deg: float

    def fixed(self, x: np.ndarray) -> np.ndarray:
        """Boundary facets held fixed: the bore, and a sector's two cut faces (x: (2, k))."""
        r = np.hypot(x[0], x[1])
        held = r < self.bore_radius_m * (1.0 + 1e-9)
        if self.sector:
            pitch = 2.0 * math.pi / self.teeth_total
            half = (len(self.teeth) / 2.0) * pitch
            angle = np.abs(np.arctan2(x[0], x[1]))
            held = held | (np.abs(angle - half) < 1e-9)
        return held


def _graded(n: int, ratio: float) -> np.ndarray:
    """n + 1 points on [0, 1] in geometric progression, last interval 1/ratio of the first."""
    if n < 1:
        raise ValueError("at least one interval")
    if abs(ratio - 1.0) < 1e-12:
        return np.linspace(0.0, 1.0, n + 1)
    q = (1.0 / ratio) ** (1.0 / max(n - 1, 1))
    steps = q ** np.arange(n)
    return np.concatenate([[0.0], np.cumsum(steps)]) / steps.sum()


def _resample(points, arc, targets):
    return np.stack([np.interp(targets, arc, points[:, 0]), np.interp(targets, arc, points[:, 1])], axis=-1)


def _coons(left, right, bottom, top, a, b):
    """Transfinite interpolation of four sides: left/right (nb, 2) at parameters b, bottom/top (na, 2) at a.

    Returns the grid (nb, na, 2); the sides are reproduced exactly.
    """
    a, b = np.asarray(a)[None, :, None], np.asarray(b)[:, None, None]
    corners = (1 - a) * (1 - b) * bottom[0] + a * (1 - b) * bottom[-1] + (1 - a) * b * top[0] + a * b * top[-1]
    return (
        (1 - a) * left[:, None, :]
        + a * right[:, None, :]
        + (1 - b) * bottom[None, :, :]
        + b * top[None, :, :]
        - corners
    )


def _half_pitch(tooth: ToothProfile, bore_radius_m: float, density: int):
    """Vertex grids (rows, columns, 2) of the right half pitch's tooth and rim blocks, and the largest
    turn [deg] of the fillet's normal over one element edge."""
    pts, arc, seg = tooth.points_m, tooth.arc_length_m, tooth.segment
    normals = tooth.normals
    # F: the fillet point whose outward normal is turned FILLET_SPLIT_DEG from the radial direction
    fillet = np.where(seg == FILLET)[0]
    radial = pts[fillet] / np.hypot(pts[fillet, 0], pts[fillet, 1])[:, None]
    turn = np.degrees(np.arccos(np.clip((normals[fillet] * radial).sum(-1), -1, 1)))
    k_f = fillet[min(int(np.searchsorted(turn, FILLET_SPLIT_DEG)), len(fillet) - 1)]
    s_f = arc[k_f]
    # E: the middle of the tip rounding (or the involute's corner with the tip land)
    rounding = np.where(seg == TIP_ROUNDING)[0]
    land = np.where(seg == TIP_LAND)[0]
    s_e = 0.5 * (arc[rounding[0]] + arc[rounding[-1]]) if len(rounding) else arc[land[0]]
    s_root_end = arc[fillet[0]]
    s_form = arc[np.where(seg == INVOLUTE)[0][0]]
    s_tip = arc[-1]
    # element counts: across half the tooth, up the flank, outline from F down to the space middle
    n_across, n_up, n_lower = (k * density for k in ELEMENTS_PER_DENSITY)
    # tooth block: right side F -> E along the outline (a little finer near the fillet), across graded
    # towards the flank, bottom an arc through F, top the tip land (and upper rounding)
    up = _graded(n_up, 0.5)
    across = _graded(n_across, 2.5)
    r_f = float(np.hypot(*pts[k_f]))
    phi_f = float(np.arctan2(pts[k_f, 0], pts[k_f, 1]))
    right = _resample(pts, arc, s_f + (s_e - s_f) * up)
    top = _resample(pts, arc, s_tip + (s_e - s_tip) * across)
    bottom = r_f * np.stack([np.sin(phi_f * across), np.cos(phi_f * across)], axis=-1)
    left = np.stack([np.zeros(n_up + 1), r_f + (tooth.tip_radius_m - r_f) * up], axis=-1)
    tooth_grid = _coons(left, right, bottom, top, across, up)
    # rim block: radial lines from the bore to its top side, the arc through F and then the
    # outline F -> space middle (fine near F), graded towards the root
    lower = _graded(n_lower, 0.4)
    s_lower = s_f + (arc[0] - s_f) * lower
    top_side = np.concatenate([bottom, _resample(pts, arc, s_lower)[1:]])
    rho = np.hypot(top_side[:, 0], top_side[:, 1])
    phi = np.arctan2(top_side[:, 0], top_side[:, 1])
    # radial layers growing by RIM_GROWTH from the root's element size towards the bore
    depth = tooth.root_radius_m - bore_radius_m
    h_root = float(np.mean(np.hypot(*np.diff(top_side, axis=0).T)))  # mean element edge at the root
    n_rim = max(2 * density, math.ceil(math.log(1.0 + depth * (RIM_GROWTH - 1.0) / h_root) / math.log(RIM_GROWTH)))
    steps = RIM_GROWTH ** np.arange(n_rim)[::-1]
    radial = np.concatenate([[0.0], np.cumsum(steps)]) / steps.sum()
    radius = bore_radius_m + radial[:, None] * (rho[None, :] - bore_radius_m)
    rim_grid = np.stack([radius * np.sin(phi)[None, :], radius * np.cos(phi)[None, :]], axis=-1)
    # the largest turn of the outline's normal over one element edge on the fillet (root circle
    # to form circle): straight edges resolve the fillet when it is small
    nodes = np.unique(np.concatenate([s_lower, s_f + (s_e - s_f) * up, [s_root_end, s_form]]))
    nodes = nodes[(nodes >= s_root_end - 1e-12) & (nodes <= s_form + 1e-12)]
    angle = np.unwrap(np.arctan2(normals[:, 1], normals[:, 0]))
    fillet_turn = float(np.degrees(np.max(np.abs(np.diff(np.interp(nodes, arc, angle))))))
    return tooth_grid, rim_grid, fillet_turn


def check_fe_density(tooth: ToothProfile, bore_radius_m: float, density: int, name: str = "fe_density") -> None:
    """Refuse (InputError naming ``name``) a density whose elements cannot resolve the fillet."""
    fillet_turn = _half_pitch(tooth, bore_radius_m, density)[2]
    if fillet_turn > MAX_FILLET_TURN_DEG:
        finer = next(
            (d for d in range(density + 1, 65) if _half_pitch(tooth, bore_radius_m, d)[2] <= MAX_FILLET_TURN_DEG), None
        )
        raise InputError(
            name,
            f"{density} is too coarse to resolve the fillet (its normal turns {fillet_turn:.0f} deg over one "
            "element edge); allowed: a density "
            + (f">= {finer}" if finer else f"turning at most {MAX_FILLET_TURN_DEG:g} deg"),
        )


def _quads_of_grid(rows: int, cols: int, offset: int) -> np.ndarray:
    i, j = np.meshgrid(np.arange(rows - 1), np.arange(cols - 1), indexing="ij")
    v = offset + i * cols + j
    return np.stack([v, v + 1, v + cols + 1, v + cols], axis=-1).reshape(-1, 4)


def gear_mesh(
    tooth: ToothProfile, bore_radius_m: float, *, density: int = 2, sector_teeth: int | None = None
) -> GearMesh:
    """The mapped quadrilateral mesh of a gear (see module doc).

    Parameters
    ----------
    tooth : ToothProfile
        The generated tooth.
    bore_radius_m : float
        Bore radius [m], below the root radius.
    density : int
        Mesh density, >= 1: 3 density elements across half a tooth, 10 density
        up the flank.
    sector_teeth : int, optional
        Mesh only this many teeth (odd, >= 3) around tooth 0; None: the whole gear.
    """
    z = tooth.teeth
    if isinstance(density, bool) or not isinstance(density, int | np.integer) or density < 1:
        raise InputError("fe_density", f"{density!r} is not allowed; allowed: an integer >= 1")
    if not (math.isfinite(bore_radius_m) and 0.0 < bore_radius_m < tooth.root_radius_m):
        raise InputError(
            "bore_radius_m",
            f"{bore_radius_m!r} is not allowed; allowed: > 0 and below the root radius {tooth.root_radius_m:.6g} m",
        )
    if sector_teeth is None:
        teeth = tuple(range(z))
    else:
        if isinstance(sector_teeth, bool) or not isinstance(sector_teeth, int) or not (3 <= sector_teeth <= z):
            raise InputError("sector_teeth", f"{sector_teeth!r} is not allowed; allowed: an odd integer in [3, {z}]")
        if sector_teeth % 2 == 0:
            raise InputError("sector_teeth", f"{sector_teeth} is not allowed; allowed: an odd integer in [3, {z}]")
        half = sector_teeth // 2
        teeth = tuple(range(-half, half + 1))
    check_fe_density(tooth, bore_radius_m, density)
    tooth_grid, rim_grid, fillet_turn = _half_pitch(tooth, bore_radius_m, density)
    # one pitch: right half, then the mirrored left half (columns reversed to keep the orientation)
    blocks = []
    for grid in (tooth_grid, rim_grid):
        mirrored = grid[:, ::-1] * np.array([-1.0, 1.0])
        blocks.append(mirrored)
        blocks.append(grid)
    points, quads = [], []
    offset = 0
    pitch = 2.0 * math.pi / z
    flank_rows = {}
    for k in teeth:
        c, s = math.cos(k * pitch), math.sin(k * pitch)
        rot = np.array([[c, -s], [s, c]])
        for b, grid in enumerate(blocks):
            rows, cols = grid.shape[:2]
            points.append(grid.reshape(-1, 2) @ rot.T)
            quads.append(_quads_of_grid(rows, cols, offset))
            if b in (0, 1):  # tooth blocks: the flank is the outer column, rows root -> tip
                col = 0 if b == 0 else cols - 1
                flank_rows[(k, LEFT if b == 0 else RIGHT)] = offset + np.arange(rows) * cols + col
            offset += rows * cols
    points = np.concatenate(points)
    quads = np.concatenate(quads)
    # merge coincident vertices
    scale = tooth.tip_radius_m
    key = np.round(points / (scale * 1e-9)).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    order = np.argsort(first)
    renumber = np.empty_like(order)
    renumber[order] = np.arange(len(order))
    points = points[first[order]]
    quads = renumber[inverse[quads]]
    flank_vertices = {key_: renumber[inverse[v]] for key_, v in flank_rows.items()}
    _check_quads(points, quads)
    return GearMesh(
        points_m=points,
        quads=quads,
        teeth=teeth,
        teeth_total=z,
        flank_vertices=flank_vertices,
        bore_radius_m=float(bore_radius_m),
        sector=sector_teeth is not None and len(teeth) < z,
        fillet_turn_deg=fillet_turn,
    )


def _check_quads(points, quads):
    """Every quadrilateral convex and counter-clockwise (positive corner cross products)."""
    p = points[quads]
    e1 = np.roll(p, -1, axis=1) - p
    e0 = p - np.roll(p, 1, axis=1)
    cross = e0[..., 0] * e1[..., 1] - e0[..., 1] * e1[..., 0]
    if not np.all(cross > 0):
        bad = int(np.sum(np.any(cross <= 0, axis=1)))
        raise InputError("fe_density", f"the gear mesh has {bad} inverted or non-convex elements")
