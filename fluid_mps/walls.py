"""Walls: dummy pressure (Neumann condition), rigid dummy motion, wall penetration.

A wall is one layer of wall particles (PPE rows) plus dummy layers behind it (number density
only). Each dummy has a parent wall particle: it moves rigidly with it (translation by the
parent's displacement from the reference) and takes its velocity.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def dummy_pressure(p, x, y, parent, ax, ay, rho, g, n_active):
    """Neumann wall condition dp/dn = rho (g - a_wall).n, extrapolated from the parent:
    p_d = p_w + rho (g - a_w).(r_d - r_w), g = (0, -g). Used by the pressure gradient only."""
    for d in range(n_active, p.size):
        w = parent[d]
        p[d] = p[w] + rho * (-ax[w] * (x[d] - x[w]) - (g + ay[w]) * (y[d] - y[w]))


@njit(cache=True)
def follow_parents(x, y, u, v, ax, ay, parent, offset_x, offset_y, n_active):
    """Dummies move rigidly with their wall particle: r_d = r_w + (r_d0 - r_w0), u_d = u_w."""
    for d in range(n_active, x.size):
        w = parent[d]
        x[d] = x[w] + offset_x[d]
        y[d] = y[w] + offset_y[d]
        u[d] = u[w]
        v[d] = v[w]
        ax[d] = ax[w]
        ay[d] = ay[w]


@njit(cache=True)
def wall_penetration(start, nbr, x, y, u, v, nx, ny, parent, n_fluid, n_active, spacing,
                     sign=None):
    """Fluid particles behind a wall: put back in front of it, with no normal velocity into it.

    For each fluid particle the nearest wall or dummy particle within the neighbour list is
    found; if it is a dummy closer than 0.75 l0 (inside the dummy lattice), or a wall particle
    closer than l0 with (r_i - r_w).n_w < 0, the particle has passed through the wall. (Farther
    ones are beside an open wall end, not through it.) It is moved to (r_i - r_w).n_w = l0/2 (the wall face) and its normal
    velocity relative to the wall is removed if it points into the wall. Returns the count.
    Image neighbours (sign = -1, symmetry plane) are skipped: the image walls lie beyond the
    plane, and a particle that crosses it is reflected back (MPSFluid._reflect).
    """
    count = 0
    for i in range(n_fluid):
        best = -1
        best_d2 = 1e300
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            if sign is not None and sign[k] < 0.0:
                continue
            if j >= n_fluid:
                ddx = x[j] - x[i]
                ddy = y[j] - y[i]
                d2 = ddx * ddx + ddy * ddy
                if d2 < best_d2:
                    best_d2 = d2
                    best = j
        if best < 0:
            continue
        w = best if best < n_active else parent[best]
        dn = (x[i] - x[w]) * nx[w] + (y[i] - y[w]) * ny[w]
        if best >= n_active:
            through = best_d2 < (0.75 * spacing) ** 2
        else:
            through = dn < 0.0 and best_d2 < spacing * spacing
        if through:
            shift = 0.5 * spacing - dn
            x[i] += shift * nx[w]
            y[i] += shift * ny[w]
            un = (u[i] - u[w]) * nx[w] + (v[i] - v[w]) * ny[w]
            if un < 0.0:
                u[i] -= un * nx[w]
                v[i] -= un * ny[w]
            count += 1
    return count


@njit(cache=True)
def collisions(start, nbr, x, y, u, v, n_fluid, distance, restitution, dt, sign=None,
               mirror_x=0.0):
    """Collision model (Koshizuka's MPS practice): a fluid particle closer than `distance` to
    another particle and approaching it loses (1 + e)/2 of the approaching normal velocity
    (fluid-fluid pairs share it; against a wall or dummy it takes all of it), and its position
    moves by dt times that change. Returns the number of collisions.

    An image neighbour (sign = -1, symmetry plane at mirror_x) sits at (2 mirror_x - x_j, y_j)
    with velocity (-u_j, v_j); only row i takes its share (the mirrored pair, seen from j's row,
    gives j its share)."""
    count = 0
    d2max = distance * distance
    for i in range(n_fluid):
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            image = sign is not None and sign[k] < 0.0
            xj = 2.0 * mirror_x - x[j] if image else x[j]
            uj = -u[j] if image else u[j]
            ddx = xj - x[i]
            ddy = y[j] - y[i]
            d2 = ddx * ddx + ddy * ddy
            if d2 >= d2max or d2 == 0.0:
                continue
            d = np.sqrt(d2)
            ex = ddx / d
            ey = ddy / d
            vn = (u[i] - uj) * ex + (v[i] - v[j]) * ey
            if vn <= 0.0:
                continue
            count += 1
            if j < n_fluid and image:
                m = 0.5 * (1.0 + restitution) * vn
                u[i] -= m * ex
                v[i] -= m * ey
                x[i] -= dt * m * ex
                y[i] -= dt * m * ey
            elif j < n_fluid:
                m = 0.5 * (1.0 + restitution) * vn
                u[i] -= m * ex
                v[i] -= m * ey
                x[i] -= dt * m * ex
                y[i] -= dt * m * ey
                u[j] += m * ex
                v[j] += m * ey
                x[j] += dt * m * ex
                y[j] += dt * m * ey
            else:
                m = (1.0 + restitution) * vn
                u[i] -= m * ex
                v[i] -= m * ey
                x[i] -= dt * m * ex
                y[i] -= dt * m * ey
    return count
