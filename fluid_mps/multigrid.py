"""Conjugate gradients preconditioned by an aggregation multigrid on the background cells.

The PPE matrix A (Eq. 2.1.9, assemble_ppe) is symmetric positive definite. Its rows are
particles; the first coarse level groups them by the cells of side `cell` (the neighbour
search's, the Laplacian radius) they lie in, and every further level groups 2 x 2 cells of the
last (a geometric coarsening of the background cells, as Osaki, Morikawa & Asai's ISPH
multigrid preconditioner on the neighbour-search cells). The prolongation P is piecewise
constant (a coarse unknown is its cells' particles' common value) and the coarse matrices are
Galerkin products A_c = P^T A P, summed entry by entry. Dirichlet rows belong to no aggregate.

One cycle is the preconditioner. On the particles: a forward Gauss-Seidel sweep from zero,
the residual (after a sweep from zero it is -U z, the strict upper part's product, gathered by
columns inside the sweep since A is symmetric), restricted by P^T; the coarse correction
(scaled by OVER_F); a backward Gauss-Seidel sweep. On the coarse levels the same with
COARSE_CYCLES corrections a level (a W-cycle, scaled by OVER_C); the last level (at most
COARSEST unknowns) is solved by a dense Cholesky factorisation. The backward sweeps mirror the
forward ones and the scalings are constants, so the cycle is a symmetric positive definite
operator and CG stays CG (tests/test_multigrid.py). Piecewise-constant aggregation makes the
coarse corrections too small (its coarse matrices are stiffer than a rediscretisation); the
over-corrections 1.4 and 1.5 were the best of a sweep of these constants on the PPEs below
(fewer iterations than plain corrections on each).

Measured (`python benchmarks/bench_pressure_solve.py --parts multigrid`, docs/benchmarks.md),
to a relative residual of 1e-8 from the solver's warm start: 10-11 iterations at 2.4k-10k rows
against SSOR-PCG's 23-48, 7-13 at 38-41k against 57-80, 14 at 151k against 220. An iteration
costs about three of SSOR's (three sweeps against one), so the multigrid is 0.65-1.03x SSOR's
speed at 2.4k-10k rows, 1.14-2.35x at 38-41k and 3.9x at 151k: the pressure_solve stage's
"auto" takes it from 20,000 rows.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .pressure import _matvec

COARSEST = 200     # unknowns of the level solved by dense Cholesky
MAX_LEVELS = 16
OVER_F = 1.4       # scaling of the first coarse level's correction of the particles
OVER_C = 1.5       # scaling of a coarser level's correction of a coarse level
COARSE_CYCLES = 2  # coarse corrections a coarse level makes (2: a W-cycle below the particles)


@njit(cache=True)
def _aggregate(cx, cy, active):
    """Compact numbers of the occupied cells (cx, cy) of the active items, in cell order (row
    by row of the cell grid). Returns (agg per item, -1 for inactive; cell x, y of each
    aggregate). The cells are marked on the grid of the items' bounding box, or, when that box
    holds more than 16 cells an item (a particle flung far from the water), sorted."""
    n = cx.size
    x0, y0 = 1 << 62, 1 << 62
    x1, y1 = -(1 << 62), -(1 << 62)
    for i in range(n):
        if active[i]:
            x0, x1 = min(x0, cx[i]), max(x1, cx[i])
            y0, y1 = min(y0, cy[i]), max(y1, cy[i])
    agg = np.full(n, -1, np.int64)
    if x1 < x0:
        return agg, np.empty(0, np.int64), np.empty(0, np.int64)
    w = x1 - x0 + 1
    key = np.full(n, -1, np.int64)
    for i in range(n):
        if active[i]:
            key[i] = (cy[i] - y0) * w + cx[i] - x0
    nc = w * (y1 - y0 + 1)
    if nc <= 16 * n + 1024:
        slot = np.full(nc, -1, np.int64)
        for i in range(n):
            if key[i] >= 0:
                slot[key[i]] = 0
        m = 0
        for c in range(nc):
            if slot[c] == 0:
                slot[c] = m
                m += 1
        ax = np.empty(m, np.int64)
        ay = np.empty(m, np.int64)
        for c in range(nc):
            if slot[c] >= 0:
                ax[slot[c]] = x0 + c % w
                ay[slot[c]] = y0 + c // w
        for i in range(n):
            if key[i] >= 0:
                agg[i] = slot[key[i]]
        return agg, ax, ay
    order = np.argsort(key)
    m = 0
    last = -1
    for i in order:
        if key[i] >= 0 and key[i] != last:
            m += 1
            last = key[i]
    ax = np.empty(m, np.int64)
    ay = np.empty(m, np.int64)
    m = -1
    last = -1
    for i in order:
        if key[i] < 0:
            continue
        if key[i] != last:
            m += 1
            last = key[i]
            ax[m] = x0 + key[i] % w
            ay[m] = y0 + key[i] // w
        agg[i] = m
    return agg, ax, ay


@njit(cache=True)
def _galerkin(indptr, indices, data, agg, n_coarse):
    """A_c = P^T A P for the piecewise-constant P of agg (CSR, diagonal first in each row).

    One pass over A's entries in row order, each added to its coarse row's short table of
    columns (a cell aggregate meets its 3 x 3 neighbourhood, and a few more next to a
    symmetry plane); the tables double when a row outgrows them."""
    width = 16
    while True:
        tcol = np.empty((n_coarse, width), np.int64)
        tval = np.empty((n_coarse, width))
        cnt = np.ones(n_coarse, np.int64)
        for c in range(n_coarse):
            tcol[c, 0] = c
            tval[c, 0] = 0.0
        full = False
        for i in range(indptr.size - 1):
            ci = agg[i]
            if ci < 0:
                continue
            for k in range(indptr[i], indptr[i + 1]):
                cj = agg[indices[k]]
                if cj < 0:
                    continue
                m = cnt[ci]
                s = 0
                while s < m and tcol[ci, s] != cj:
                    s += 1
                if s == m:
                    if m == width:
                        full = True
                        break
                    tcol[ci, m] = cj
                    tval[ci, m] = 0.0
                    cnt[ci] = m + 1
                tval[ci, s] += data[k]
            if full:
                break
        if not full:
            break
        width *= 2
    cp = np.zeros(n_coarse + 1, np.int64)
    for c in range(n_coarse):
        cp[c + 1] = cp[c] + cnt[c]
    cols = np.empty(cp[n_coarse], np.int64)
    vals = np.empty(cp[n_coarse])
    for c in range(n_coarse):
        q = cp[c]
        for s in range(cnt[c]):
            cols[q + s] = tcol[c, s]
            vals[q + s] = tval[c, s]
    return cp, cols, vals


@njit(cache=True)
def _cholesky(indptr, indices, data):
    """Dense Cholesky factor of a small CSR matrix; (L, ok), ok False if not positive definite."""
    n = indptr.size - 1
    a = np.zeros((n, n))
    for i in range(n):
        for k in range(indptr[i], indptr[i + 1]):
            a[i, indices[k]] += data[k]
    for j in range(n):
        s = a[j, j]
        for k in range(j):
            s -= a[j, k] * a[j, k]
        if not s > 1e-300:
            return a, False
        d = np.sqrt(s)
        a[j, j] = d
        for i in range(j + 1, n):
            t = a[i, j]
            for k in range(j):
                t -= a[i, k] * a[j, k]
            a[i, j] = t / d
    return a, True


@njit(cache=True)
def _split(indptr, indices, data):
    """The fine matrix as its diagonal and strict lower and upper parts (CSR, int32 columns)."""
    n = indptr.size - 1
    dg = np.empty(n)
    lp = np.zeros(n + 1, np.int64)
    up = np.zeros(n + 1, np.int64)
    for i in range(n):
        cl = 0
        cu = 0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if j < i:
                cl += 1
            elif j > i:
                cu += 1
        lp[i + 1] = lp[i] + cl
        up[i + 1] = up[i] + cu
    li = np.empty(lp[n], np.int32)
    ld = np.empty(lp[n])
    ui = np.empty(up[n], np.int32)
    ud = np.empty(up[n])
    for i in range(n):
        ql = lp[i]
        qu = up[i]
        d = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if j < i:
                li[ql] = j
                ld[ql] = data[k]
                ql += 1
            elif j > i:
                ui[qu] = j
                ud[qu] = data[k]
                qu += 1
            else:
                d += data[k]
        dg[i] = d
    return dg, lp, li, ld, up, ui, ud


@njit(cache=True)
def build_coarse(indptr, indices, data, x, y, dirichlet, cell):
    """The fine rows' aggregates (agg0) and the coarse levels 1, 2, ..., concatenated: level
    l's CSR (diagonal first in each row) is rows row0[l-1]:row0[l] of (ptr, col, val), with
    pointers and columns local to the level, and agg[row0[l-1]:row0[l]] the aggregate of each
    of its rows on level l + 1 (-1 on the last level). chol: the last level's Cholesky factor
    (ok False if it is not positive definite to round-off)."""
    n = indptr.size - 1
    cx = np.empty(n, np.int64)
    cy = np.empty(n, np.int64)
    x0 = x[:n].min()
    y0 = y[:n].min()
    for i in range(n):
        cx[i] = int((x[i] - x0) / cell)
        cy[i] = int((y[i] - y0) / cell)
    agg0, ax, ay = _aggregate(cx, cy, ~dirichlet[:n])
    ptrs = []
    cols = []
    vals = []
    aggs = []
    cp, ci, cd = _galerkin(indptr, indices, data, agg0, ax.size)
    level_n = ax.size
    while True:
        ptrs.append(cp)
        cols.append(ci)
        vals.append(cd)
        if len(ptrs) + 1 >= MAX_LEVELS or level_n <= COARSEST:
            break
        agg, bx, by = _aggregate(ax // 2, ay // 2, np.ones(level_n, np.bool_))
        if bx.size >= level_n:
            break
        aggs.append(agg)
        cp, ci, cd = _galerkin(cp, ci, cd, agg, bx.size)
        level_n = bx.size
        ax, ay = bx, by
    aggs.append(np.full(level_n, -1, np.int64))
    levels = len(ptrs)
    row0 = np.zeros(levels + 1, np.int64)
    nz0 = np.zeros(levels + 1, np.int64)
    for lv in range(levels):
        row0[lv + 1] = row0[lv] + ptrs[lv].size - 1
        nz0[lv + 1] = nz0[lv] + cols[lv].size
    ptr = np.empty(row0[levels] + levels, np.int64)
    col = np.empty(nz0[levels], np.int64)
    val = np.empty(nz0[levels])
    agg_all = np.empty(row0[levels], np.int64)
    for lv in range(levels):
        ptr[row0[lv] + lv:row0[lv + 1] + lv + 1] = ptrs[lv]
        col[nz0[lv]:nz0[lv + 1]] = cols[lv]
        val[nz0[lv]:nz0[lv + 1]] = vals[lv]
        agg_all[row0[lv]:row0[lv + 1]] = aggs[lv]
    last = levels - 1
    chol, ok = _cholesky(ptrs[last], cols[last], vals[last])
    return agg0, row0, nz0, ptr, col, val, agg_all, chol, ok


@njit(cache=True)
def _coarse_sweep(p, c, v, r, z, n, forward, from_zero):
    """A Gauss-Seidel sweep on a coarse level (CSR with the diagonal first in each row)."""
    p0 = p[0]
    for s in range(n):
        i = s if forward else n - 1 - s
        t = r[i]
        k0 = p[i] - p0
        for k in range(k0 + 1, p[i + 1] - p0):
            j = c[k]
            if not from_zero or j < i:
                t -= v[k] * z[j]
        z[i] = t / v[k0]


@njit(cache=True)
def _coarse_residual(p, c, v, r, z, n, a, rc, after_zero_sweep):
    """rc = P^T (r - A z) on a coarse level; right after a forward sweep from zero the
    residual is -U z (the strict upper part only)."""
    rc[:] = 0.0
    p0 = p[0]
    for i in range(n):
        k0 = p[i] - p0
        if after_zero_sweep:
            t = 0.0
            for k in range(k0 + 1, p[i + 1] - p0):
                j = c[k]
                if j > i:
                    t -= v[k] * z[j]
        else:
            t = r[i]
            for k in range(k0, p[i + 1] - p0):
                t -= v[k] * z[c[k]]
        rc[a[i]] += t


@njit(cache=True)
def _coarsest(chol, ok, p, c, v, r, z, n):
    """The last level: L L^T z = r, or symmetric Gauss-Seidel sweeps if its matrix was not
    positive definite to round-off."""
    if ok:
        for i in range(n):
            t = r[i]
            for k in range(i):
                t -= chol[i, k] * z[k]
            z[i] = t / chol[i, i]
        for i in range(n - 1, -1, -1):
            t = z[i]
            for k in range(i + 1, n):
                t -= chol[k, i] * z[k]
            z[i] = t / chol[i, i]
    else:
        _coarse_sweep(p, c, v, r, z, n, True, True)
        for _ in range(10):
            _coarse_sweep(p, c, v, r, z, n, False, False)
            _coarse_sweep(p, c, v, r, z, n, True, False)
        _coarse_sweep(p, c, v, r, z, n, False, False)


@njit(cache=True)
def _coarse_cycle(row0, nz0, ptr, col, val, agg, chol, ok, R, Z, rem):
    """Z[:n1] = B_1 R[:n1]: a W-cycle (COARSE_CYCLES coarse corrections a level) from the
    first coarse level, without recursion (rem: the corrections left on each level). R, Z:
    every coarse level's vectors, level l at row0[l-1]:row0[l]; R's coarser parts are
    overwritten."""
    levels = row0.size - 1
    lv = 0
    down = True
    while True:
        a0, a1 = row0[lv], row0[lv + 1]
        n = a1 - a0
        p = ptr[a0 + lv:a1 + lv + 1]
        c = col[nz0[lv]:nz0[lv + 1]]
        v = val[nz0[lv]:nz0[lv + 1]]
        r = R[a0:a1]
        z = Z[a0:a1]
        if lv == levels - 1:
            _coarsest(chol, ok, p, c, v, r, z, n)
            if lv == 0:
                return
            lv -= 1
            down = False
            continue
        a = agg[a0:a1]
        if down:
            _coarse_sweep(p, c, v, r, z, n, True, True)
            rem[lv] = COARSE_CYCLES
            _coarse_residual(p, c, v, r, z, n, a, R[a1:row0[lv + 2]], True)
            lv += 1
            continue
        zc = Z[a1:row0[lv + 2]]
        for i in range(n):
            z[i] += OVER_C * zc[a[i]]
        rem[lv] -= 1
        if rem[lv] > 0:
            _coarse_residual(p, c, v, r, z, n, a, R[a1:row0[lv + 2]], False)
            lv += 1
            down = True
            continue
        _coarse_sweep(p, c, v, r, z, n, False, False)
        if lv == 0:
            return
        lv -= 1


@njit(cache=True)
def _fine_cycle(fine, coarse, work, r, z):
    """z = B r: forward Gauss-Seidel from zero, the residual -U z restricted, the coarse
    correction, a backward Gauss-Seidel sweep."""
    dg, lp, li, ld, la, up, ui, ud, agg0 = fine
    row0, nz0, ptr, col, val, agg, chol, ok = coarse
    R, Z, rem = work
    n = r.size
    rc = R[:row0[1]]
    rc[:] = 0.0
    for i in range(n):
        t = r[i]
        for k in range(lp[i], lp[i + 1]):
            t -= ld[k] * z[li[k]]
        zi = t / dg[i]
        z[i] = zi
        # the residual -U z restricted, by columns: row i's lower entries a_ij (j < i) are
        # the upper entries a_ji of the rows j before it (A is symmetric)
        for k in range(lp[i], lp[i + 1]):
            a = la[k]
            if a >= 0:
                rc[a] -= ld[k] * zi
    _coarse_cycle(row0, nz0, ptr, col, val, agg, chol, ok, R, Z, rem)
    for i in range(n):
        a = agg0[i]
        if a >= 0:
            z[i] += OVER_F * Z[a]
    for i in range(n - 1, -1, -1):
        t = r[i]
        for k in range(lp[i], lp[i + 1]):
            t -= ld[k] * z[li[k]]
        for k in range(up[i], up[i + 1]):
            t -= ud[k] * z[ui[k]]
        z[i] = t / dg[i]


@njit(cache=True)
def _hierarchy(indptr, indices, data, px, py, dirichlet, cell):
    """What a cycle needs, built once a solve: the fine matrix split (with each lower entry's
    column aggregate, la), the coarse levels, and the cycle's work vectors."""
    dg, lp, li, ld, up, ui, ud = _split(indptr, indices, data)
    agg0, row0, nz0, ptr, col, val, agg, chol, ok = build_coarse(indptr, indices, data, px, py,
                                                                 dirichlet, cell)
    la = np.empty(li.size, np.int32)
    for k in range(li.size):
        la[k] = agg0[li[k]]
    fine = (dg, lp, li, ld, la, up, ui, ud, agg0)
    coarse = (row0, nz0, ptr, col, val, agg, chol, ok)
    work = (np.zeros(row0[-1]), np.zeros(row0[-1]), np.zeros(row0.size, np.int64))
    return fine, coarse, work


@njit(cache=True)
def pcg_multigrid(indptr, indices, data, b, x, rtol, maxiter, px, py, dirichlet, cell):
    """CG on A x = b preconditioned by one cycle of the cell-aggregation multigrid (module
    docstring), from the start x; stops when the true residual ||b - A x|| <= rtol ||b||.
    Returns (iterations, relative residual, levels); iterations -1 on a breakdown (the
    preconditioned system stopped being positive definite)."""
    n = b.size
    bnorm = np.sqrt(np.dot(b, b))
    if bnorm == 0.0:
        x[:] = 0.0
        return 0, 0.0, 0
    fine, coarse, work = _hierarchy(indptr, indices, data, px, py, dirichlet, cell)
    levels = coarse[0].size
    r = np.empty(n)
    _matvec(indptr, indices, data, x, r)
    for i in range(n):
        r[i] = b[i] - r[i]
    z = np.empty(n)
    q = np.empty(n)
    _fine_cycle(fine, coarse, work, r, z)
    pvec = z.copy()
    rz = np.dot(r, z)
    rr = np.dot(r, r)
    tol2 = (rtol * bnorm) ** 2
    it = 0
    while it < maxiter:
        if rr <= tol2:
            # confirm on the true residual
            _matvec(indptr, indices, data, x, q)
            tr = 0.0
            for i in range(n):
                r[i] = b[i] - q[i]
                tr += r[i] * r[i]
            if tr <= tol2:
                break
            rr = tr
            _fine_cycle(fine, coarse, work, r, z)
            pvec[:] = z
            rz = np.dot(r, z)
        _matvec(indptr, indices, data, pvec, q)
        pq = np.dot(pvec, q)
        if pq <= 0.0 or rz <= 0.0:
            return -1, np.sqrt(rr) / bnorm, levels
        a = rz / pq
        rr = 0.0
        for i in range(n):
            x[i] += a * pvec[i]
            r[i] -= a * q[i]
            rr += r[i] * r[i]
        _fine_cycle(fine, coarse, work, r, z)
        rz_new = np.dot(r, z)
        beta = rz_new / rz
        rz = rz_new
        for i in range(n):
            pvec[i] = z[i] + beta * pvec[i]
        it += 1
    _matvec(indptr, indices, data, x, q)
    rel = np.sqrt(np.sum((b - q) ** 2)) / bnorm
    return it, rel, levels


@njit(cache=True)
def multigrid_cycle(indptr, indices, data, px, py, dirichlet, cell, r):
    """One cycle of the preconditioner applied to r, z = B r (tests, diagnostics)."""
    fine, coarse, work = _hierarchy(indptr, indices, data, px, py, dirichlet, cell)
    z = np.empty(r.size)
    _fine_cycle(fine, coarse, work, r, z)
    return z
