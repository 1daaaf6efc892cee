"""MPS operators on lattices (paper Eq. 2.1.2-2.1.5) and the neighbour search."""

import numpy as np
import pytest

from fluid_mps.neighbors import NeighborSearch, neighbor_list
from fluid_mps.operators import divergence, gradient, laplacian, lattice_constants, number_density
from reference_kernels import (
    brute_force_pairs,
    gradient_reference,
    laplacian_reference,
    number_density_reference,
)

L0 = 0.01


def lattice(m=9, jitter=0.0, seed=0):
    i, j = np.meshgrid(np.arange(m), np.arange(m))
    xy = np.column_stack([i.ravel(), j.ravel()]).astype(float) * L0
    if jitter:
        xy += np.random.default_rng(seed).uniform(-jitter, jitter, xy.shape) * L0
    return xy[:, 0].copy(), xy[:, 1].copy()


def centre_first(x, y):
    """Reorder so the lattice centre is particle 0 (rows are the first particles)."""
    c = np.argmin((x - x.mean()) ** 2 + (y - y.mean()) ** 2)
    order = np.r_[c, np.delete(np.arange(len(x)), c)]
    return x[order].copy(), y[order].copy()


def test_n0_and_lambda_by_hand():
    # re = 2.1 l0: neighbours at 1 (x4), sqrt(2) (x4), 2 (x4); w = re/r - 1 (Eq. 2.1.3)
    w1, w2, w3 = 1.1, 2.1 / np.sqrt(2) - 1, 0.05
    n0 = 4 * (w1 + w2 + w3)
    lam = L0 ** 2 * 4 * (w1 * 1 + w2 * 2 + w3 * 4) / n0
    got_n0, got_lam = lattice_constants(2.1 * L0, L0)
    assert got_n0 == pytest.approx(n0, rel=1e-12)
    assert got_lam == pytest.approx(lam, rel=1e-12)


@pytest.mark.parametrize("re", [2.1, 3.1, 4.0])
def test_number_density_of_lattice_centre_is_n0(re):
    x, y = centre_first(*lattice())
    nl = neighbor_list(x, y, len(x), re * L0, 0.1 * L0, (x.min(), y.min(), x.max(), y.max()))
    n = number_density(nl.start, nl.nbr, nl.r, re * L0, len(x))
    n0, _ = lattice_constants(re * L0, L0)
    assert n[0] == pytest.approx(n0, rel=1e-12)
    np.testing.assert_allclose(n, number_density_reference(x, y, len(x), re * L0), rtol=1e-12)


def test_neighbor_list_matches_brute_force():
    x, y = lattice(12, jitter=0.3, seed=3)
    nl = neighbor_list(x, y, 100, 3.1 * L0, 1e-6, (x.min(), y.min(), x.max(), y.max()))
    got = {(i, int(j)) for i in range(100) for j in nl.nbr[nl.start[i]:nl.start[i + 1]]}
    assert got == brute_force_pairs(x, y, 100, 3.1 * L0)


def test_neighbor_search_grows_its_arrays_and_keeps_the_list():
    # 2 slots a row hold far fewer than the ~30 pairs a row has at 3.1 l0: the search must
    # grow its arrays and return the same list as a search that never had to
    x, y = lattice(12, jitter=0.3, seed=4)
    box = (x.min(), y.min(), x.max(), y.max())
    small = NeighborSearch(3.1 * L0, 1e-6, box, cap=2)
    nl = small(x, y, 100)
    assert small.cap > 2
    ref = neighbor_list(x, y, 100, 3.1 * L0, 1e-6, box)
    for name in ("start", "nbr", "dx", "dy", "r", "sign"):
        np.testing.assert_array_equal(getattr(nl, name), getattr(ref, name))
    got = {(i, int(j)) for i in range(100) for j in nl.nbr[nl.start[i]:nl.start[i + 1]]}
    assert got == brute_force_pairs(x, y, 100, 3.1 * L0)


@pytest.mark.parametrize("re", [3.1, 4.0])
def test_laplacian_of_quadratic_is_exact_at_lattice_centre(re):
    # phi = 3x^2 + 3y^2 + x - 2y: lap phi = 12; on a lattice sum w r^2 = lambda n0 makes it exact
    x, y = centre_first(*lattice(11))
    phi = 3 * x ** 2 + 3 * y ** 2 + x - 2 * y
    n0, lam = lattice_constants(re * L0, L0)
    nl = neighbor_list(x, y, len(x), re * L0, 0.1 * L0, (x.min(), y.min(), x.max(), y.max()))
    lap = laplacian(nl.start, nl.nbr, nl.r, phi, re * L0, n0, lam, len(x))
    assert lap[0] == pytest.approx(12.0, rel=1e-10)
    np.testing.assert_allclose(lap, laplacian_reference(x, y, phi, len(x), re * L0, n0, lam),
                               rtol=1e-9, atol=1e-9)


def test_gradient_and_divergence_of_linear_fields_at_lattice_centre():
    re = 2.1 * L0
    x, y = centre_first(*lattice())
    n0, _ = lattice_constants(re, L0)
    nl = neighbor_list(x, y, len(x), re, 0.1 * L0, (x.min(), y.min(), x.max(), y.max()))
    phi = 5.0 * x - 7.0 * y + 1.0
    gx, gy = gradient(nl.start, nl.nbr, nl.dx, nl.dy, nl.r, phi, phi, re, n0, len(x))
    assert (gx[0], gy[0]) == (pytest.approx(5.0, rel=1e-12), pytest.approx(-7.0, rel=1e-12))
    rx, ry = gradient_reference(x, y, phi, len(x), re, n0)
    np.testing.assert_allclose(gx, rx, rtol=1e-10, atol=1e-8)
    np.testing.assert_allclose(gy, ry, rtol=1e-10, atol=1e-8)
    # div (2x + y, x - 3y) = 2 - 3 = -1
    div = divergence(nl.start, nl.nbr, nl.dx, nl.dy, nl.r, 2 * x + y, x - 3 * y, re, n0, len(x))
    assert div[0] == pytest.approx(-1.0, rel=1e-12)
