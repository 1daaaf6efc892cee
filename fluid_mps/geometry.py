"""Particle generation: fluid blocks, tank walls, polylines -> wall + dummy layers.

Conventions. Fluid particles of a block sit at the centres of l0 x l0 cells, so a block
(x0, y0, width, height) holds round(width/l0) x round(height/l0) particles, the outermost l0/2
inside its edges. Tank wall particles sit l0/2 outside the tank's inner faces: fluid, wall and
dummy particles then form one uniform lattice, and the number density next to a wall equals n0.
Polyline walls (structure surfaces) put one wall particle on each surface point; dummies go
behind it, opposite the normal, with fans at corners where the columns spread apart, so the
support behind convex and concave corners is filled without overlaps.
"""

from __future__ import annotations

import numpy as np
from matplotlib.path import Path
from numba import njit
from scipy.spatial import cKDTree


def fluid_block(x0: float, y0: float, width: float, height: float, spacing: float) -> np.ndarray:
    """Cell-centred lattice of a rectangular fluid block, (n, 2)."""
    nx = round(width / spacing)
    ny = round(height / spacing)
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    xy = np.column_stack([x0 + (i.ravel() + 0.5) * spacing, y0 + (j.ravel() + 0.5) * spacing])
    return xy


def tank_walls(x0: float, width: float, height: float, spacing: float, n_dummy: int,
               open_left: bool = False):
    """Open-top rectangular tank with inner faces x = x0, x = x0 + width, y = 0.

    Returns (wall_xy, wall_normal, wall_dl, dummy_xy). The wall layer is one U of particles l0/2
    outside the faces (corners included, with bisector normals); dummy layer m is the U at
    (m + 1/2) l0, so the corner blocks are filled. Side walls reach at least `height`.
    open_left: no wall at x = x0 (a symmetry plane there): the floor and its dummies start l0/2
    right of x0, and their mirror images continue the lattice.
    """
    h = spacing
    nb = round(width / h) + 2          # bottom wall particles, corners included
    ny = int(np.ceil((height + 0.5 * h) / h)) + 1
    xs = x0 - 0.5 * h + h * np.arange(nb)
    ys = -0.5 * h + h * np.arange(ny)
    walls, normals = [], []
    for k, xv in enumerate(xs):
        if k == 0 and open_left:
            continue
        walls.append((xv, -0.5 * h))
        if k == 0:
            normals.append((np.sqrt(0.5), np.sqrt(0.5)))
        elif k == nb - 1:
            normals.append((-np.sqrt(0.5), np.sqrt(0.5)))
        else:
            normals.append((0.0, 1.0))
    for yv in ys[1:]:
        if not open_left:
            walls.append((xs[0], yv))
            normals.append((1.0, 0.0))
        walls.append((xs[-1], yv))
        normals.append((-1.0, 0.0))
    dummies = []
    for m in range(1, n_dummy + 1):
        xl, xr, yb = xs[0] - m * h, xs[-1] + m * h, -0.5 * h - m * h
        for xv in xl + h * np.arange(nb + 2 * m):
            if not (open_left and xv < x0):
                dummies.append((xv, yb))
        for yv in yb + h * np.arange(1, ny + m):
            if not open_left:
                dummies.append((xl, yv))
            dummies.append((xr, yv))
    wall_xy = np.array(walls)
    return wall_xy, np.array(normals), np.full(len(wall_xy), h), np.array(dummies)


@njit(cache=True)
def _greedy_spread(cand, occupied_near, min_dist):
    """Accept candidates in order unless closer than min_dist to an accepted one."""
    n = cand.shape[0]
    keep = np.zeros(n, np.bool_)
    for a in range(n):
        if occupied_near[a]:
            continue
        ok = True
        for b in range(a):
            if keep[b]:
                dx = cand[a, 0] - cand[b, 0]
                dy = cand[a, 1] - cand[b, 1]
                if dx * dx + dy * dy < min_dist * min_dist:
                    ok = False
                    break
        keep[a] = ok
    return keep


def polyline_dummies(points: np.ndarray, normals: np.ndarray, spacing: float, n_dummy: int,
                     all_wall_xy: np.ndarray, all_wall_normals: np.ndarray,
                     occupied_xy: np.ndarray) -> np.ndarray:
    """Dummy layers behind a polyline of wall particles (points ordered along the surface).

    Candidates: columns p_i - k l0 n_i (k = 1..n_dummy) and, between consecutive points whose
    columns spread apart (convex corners), extra points spaced ~l0 along each layer. Rejected:
    candidates closer than 0.6 l0 to another wall/dummy particle, and candidates on the fluid
    side of the nearest wall particle of any group ((c - p_w).n_w > -0.3 l0).
    """
    h = spacing
    cand = []
    for k in range(1, n_dummy + 1):
        cand.append(points - k * h * normals)
    n = len(points)
    pairs = [(i, i + 1) for i in range(n - 1)]
    if is_closed(points, spacing):
        pairs.append((n - 1, 0))
    for i, j in pairs:
        if np.linalg.norm(points[j] - points[i]) > 1.5 * h:
            continue
        for k in range(1, n_dummy + 1):
            a = points[i] - k * h * normals[i]
            b = points[j] - k * h * normals[j]
            m = round(np.linalg.norm(b - a) / h) - 1
            for q in range(1, m + 1):
                cand.append((a + (b - a) * q / (m + 1))[None, :])
    cand = np.concatenate(cand)
    tree = cKDTree(all_wall_xy)
    _, near = tree.query(cand)
    side = np.einsum("ij,ij->i", cand - all_wall_xy[near], all_wall_normals[near])
    reject = side > -0.3 * h
    if len(occupied_xy):
        d, _ = cKDTree(occupied_xy).query(cand)
        reject |= d < 0.6 * h
    keep = _greedy_spread(np.ascontiguousarray(cand), reject, 0.6 * h)
    return cand[keep]


def nearest_parent(dummy_xy: np.ndarray, wall_xy: np.ndarray) -> np.ndarray:
    """Index of the nearest wall particle of each dummy."""
    if len(dummy_xy) == 0:
        return np.zeros(0, np.int64)
    _, idx = cKDTree(wall_xy).query(dummy_xy)
    return idx.astype(np.int64)


def is_closed(points: np.ndarray, spacing: float) -> bool:
    """A polyline whose ends are neighbours (within 1.5 l0) bounds a body."""
    return len(points) > 2 and np.linalg.norm(points[-1] - points[0]) <= 1.5 * spacing


def fluid_outside(fluid_xy: np.ndarray, points: np.ndarray, normals: np.ndarray,
                  dummies: np.ndarray, spacing: float, n_dummy: int) -> np.ndarray:
    """Mask of the fluid particles that stay when a wall polyline is added.

    Removed: particles within 0.75 l0 of its wall or dummy particles; for a closed polyline, the
    particles inside it; for an open one, those behind it (opposite the normal of the nearest
    wall particle) within the dummy depth.
    """
    if len(fluid_xy) == 0:
        return np.zeros(0, bool)
    d, _ = cKDTree(np.concatenate([points, dummies])).query(fluid_xy)
    keep = d >= 0.75 * spacing
    if is_closed(points, spacing):
        keep &= ~Path(points).contains_points(fluid_xy)
    else:
        dw, near = cKDTree(points).query(fluid_xy)
        side = np.einsum("ij,ij->i", fluid_xy - points[near], normals[near])
        keep &= ~((side < 0) & (dw < (n_dummy + 1) * spacing))
    return keep
