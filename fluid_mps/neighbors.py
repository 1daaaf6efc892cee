"""Cell-linked list and neighbour lists (rebuilt each step, shared by all kernels).

Argument naming: arrays over all particles are indexed by j (the neighbour), rows by i (an active
particle: fluid or wall). The neighbour list is CSR: the neighbours of row i are
nbr[start[i]:start[i + 1]], with the separation dx = x_j - x_i, dy = y_j - y_i and distance r
(floored at r_min so that coincident particles keep a finite weight).

Symmetry plane (`mirror_x`): the scene is the half x > mirror_x of a domain symmetric about
x = mirror_x. Each particle j of that half also stands for its image (2 mirror_x - x_j, y_j), and
a row's list holds the images within the radius too (the row's own image included), with the
image separation in dx and sign[k] = -1: a vector field of the image is (-u_j, v_j). For a
direct neighbour sign[k] = +1. Particles within 1e-9 l0 of the plane have no image (it would
coincide with them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass
class NeighborList:
    start: np.ndarray
    nbr: np.ndarray
    dx: np.ndarray
    dy: np.ndarray
    r: np.ndarray
    radius: float
    sign: np.ndarray | None = None    # +1 direct neighbour, -1 mirror image (symmetry plane)

    @property
    def n_pairs(self) -> int:
        return len(self.nbr)


@njit(cache=True)
def _cell_index(x, y, xmin, ymin, cell, ncx, ncy):
    n = x.size
    cid = np.empty(n, np.int64)
    for i in range(n):
        cx = int((x[i] - xmin) / cell)
        cy = int((y[i] - ymin) / cell)
        cx = min(max(cx, 0), ncx - 1)
        cy = min(max(cy, 0), ncy - 1)
        cid[i] = cy * ncx + cx
    return cid


@njit(cache=True)
def build_cells(x, y, xmin, ymin, cell, ncx, ncy):
    """Counting sort of particles into square cells of side `cell` (>= the largest radius).

    Returns (cell_start, order, cid): particles of cell c are order[cell_start[c]:cell_start[c+1]].
    Particles outside the box are clamped into the edge cells (distances stay exact).
    """
    cid = _cell_index(x, y, xmin, ymin, cell, ncx, ncy)
    nc = ncx * ncy
    cell_start = np.zeros(nc + 1, np.int64)
    for i in range(x.size):
        cell_start[cid[i] + 1] += 1
    for c in range(nc):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    order = np.empty(x.size, np.int64)
    for i in range(x.size):
        c = cid[i]
        order[fill[c]] = i
        fill[c] += 1
    return cell_start, order, cid


@njit(cache=True)
def _scan_cells(i, qx, qy, mirror_x, image, cell_start, order, xs, ys, cid_q, ncx, ncy,
                r2max, r_min, end, q, nbr, dxs, dys, rs, sgn, plane_tol):
    """Append to the CSR arrays, from slot q, the candidates j in the 3 x 3 cells around cell
    cid_q within the radius of row i at (qx, qy) (image = True: j's image
    (2 mirror_x - x_j, y_j) against the row's position). Returns the next free slot, or -1 if
    the arrays (`end` slots) are full."""
    cx = cid_q % ncx
    cy = cid_q // ncx
    s = -1.0 if image else 1.0
    for gy in range(max(cy - 1, 0), min(cy + 2, ncy)):
        row = gy * ncx
        m0 = cell_start[row + max(cx - 1, 0)]
        m1 = cell_start[row + min(cx + 2, ncx)]
        for m in range(m0, m1):
            if image:
                if xs[m] - mirror_x <= plane_tol:
                    continue
                ddx = (2.0 * mirror_x - xs[m]) - qx
            else:
                ddx = xs[m] - qx
            ddy = ys[m] - qy
            d2 = ddx * ddx + ddy * ddy
            if d2 < r2max:
                j = order[m]
                if image or j != i:
                    if q == end:
                        return -1
                    nbr[q] = j
                    dxs[q] = ddx
                    dys[q] = ddy
                    rs[q] = max(np.sqrt(d2), r_min)
                    sgn[q] = s
                    q += 1
    return q


@njit(cache=True)
def _neighbor_csr(x, y, n_rows, cell_start, order, cid, ncx, ncy, radius, r_min, xs, ys,
                  count, nbr, dxs, dys, rs, sgn, mirror_x, xmin, ymin, plane_tol):
    """One pass over the 3 x 3 cells around each row (and, next to a symmetry plane, around
    the row's mirror point for the images), appending each row's neighbours to the CSR arrays
    (preallocated by the caller and reused every step).

    Coordinates are gathered in cell order first, so the candidate scan reads memory in
    sequence. mirror_x = NaN: no symmetry plane. Returns the number of pairs, or -1 if the
    arrays are too small.
    """
    r2max = radius * radius
    n = x.size
    end = nbr.size
    mirrored = not np.isnan(mirror_x)
    for m in range(n):
        xs[m] = x[order[m]]
        ys[m] = y[order[m]]
    count[0] = 0
    q = 0
    for i in range(n_rows):
        q = _scan_cells(i, x[i], y[i], mirror_x, False, cell_start, order, xs, ys, cid[i], ncx,
                        ncy, r2max, r_min, end, q, nbr, dxs, dys, rs, sgn, plane_tol)
        if q < 0:
            return -1
        if mirrored and x[i] - mirror_x < radius:
            # images j' within the radius of i  <=>  real j within the radius of i's image
            mx = 2.0 * mirror_x - x[i]
            cx = min(max(int((mx - xmin) / radius), 0), ncx - 1)
            cy = min(max(int((y[i] - ymin) / radius), 0), ncy - 1)
            q = _scan_cells(i, x[i], y[i], mirror_x, True, cell_start, order, xs, ys,
                            cy * ncx + cx, ncx, ncy, r2max, r_min, end, q, nbr, dxs, dys, rs,
                            sgn, plane_tol)
            if q < 0:
                return -1
        count[i + 1] = q
    return q


class NeighborSearch:
    """Cell-linked list + CSR neighbour lists with work arrays kept between steps (allocating
    some 10 MB each step cost more than the search itself at 10k particles). The arrays hold
    `cap` pairs a row on average and double when the pairs outgrow them."""

    def __init__(self, radius: float, r_min: float, box: tuple[float, float, float, float],
                 cap: int = 64, mirror_x: float | None = None) -> None:
        self.radius = radius
        self.mirror_x = float("nan") if mirror_x is None else float(mirror_x)
        self.r_min = r_min
        self.box = box
        self.cap = cap
        self._size = (-1, -1)

    def _allocate(self, n: int, n_rows: int) -> None:
        c = self.cap
        self._xs, self._ys = np.empty(n), np.empty(n)
        self._sgn = np.empty(n_rows * c)
        self._count = np.zeros(n_rows + 1, np.int64)
        self._nbr = np.empty(n_rows * c, np.int64)
        self._dx, self._dy, self._r = np.empty(n_rows * c), np.empty(n_rows * c), np.empty(n_rows * c)
        self._size = (n, n_rows)

    def __call__(self, x: np.ndarray, y: np.ndarray, n_rows: int) -> NeighborList:
        """All neighbours j (any kind) within radius of the first n_rows particles.

        The cell grid covers `box`; particles outside it are clamped into the edge cells, so a
        particle flying away cannot blow up the grid (distances stay exact)."""
        xmin, ymin, xmax, ymax = self.box
        cell = self.radius
        ncx = max(int((xmax - xmin) / cell) + 1, 1)
        ncy = max(int((ymax - ymin) / cell) + 1, 1)
        cell_start, order, cid = build_cells(x, y, xmin, ymin, cell, ncx, ncy)
        while True:
            if self._size != (len(x), n_rows):
                self._allocate(len(x), n_rows)
            total = _neighbor_csr(x, y, n_rows, cell_start, order, cid, ncx, ncy, self.radius,
                                  self.r_min, self._xs, self._ys, self._count, self._nbr, self._dx,
                                  self._dy, self._r, self._sgn, self.mirror_x, xmin, ymin,
                                  1e-9 * self.radius)
            if total >= 0:
                break
            self.cap *= 2
            self._size = (-1, -1)
        return NeighborList(start=self._count, nbr=self._nbr[:total], dx=self._dx[:total],
                            dy=self._dy[:total], r=self._r[:total], radius=self.radius,
                            sign=self._sgn[:total])


def neighbor_list(x: np.ndarray, y: np.ndarray, n_rows: int, radius: float, r_min: float,
                  box: tuple[float, float, float, float],
                  mirror_x: float | None = None) -> NeighborList:
    """One-off neighbour list (tests, set-up); the solver keeps a NeighborSearch."""
    return NeighborSearch(radius, r_min, box, mirror_x=mirror_x)(x, y, n_rows)
