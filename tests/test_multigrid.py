"""The multigrid-preconditioned CG of the pressure solve (fluid_mps/multigrid.py): it solves the
PPE to its tolerance, its cycle is a symmetric positive definite operator (so CG stays CG), and
its iterations grow far slower than SSOR's as the rows grow in number."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from fluid_mps.multigrid import multigrid_cycle, pcg_multigrid
from fluid_mps.neighbors import neighbor_list
from fluid_mps.operators import close_number_density, lattice_constants, number_density
from fluid_mps.pressure import assemble_ppe, conceptual_deficit, pcg_ssor, to_scipy

L0 = 0.01
RE = 3.1 * L0


def _tank_ppe(mx, my, seed=0, mirror=False, deficit=1.0):
    """The PPE of a jittered water block mx x my spacings: its top row is the free surface
    (Dirichlet rows), the conceptual deficit on the diagonal (Eq. 2.1.9). mirror: a symmetry
    plane half a spacing left of the block (every row near it sees images)."""
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(mx), np.arange(my))
    xy = (np.column_stack([i.ravel(), j.ravel()]) + rng.uniform(-0.2, 0.2, (mx * my, 2))) * L0
    x, y = xy[:, 0].copy(), xy[:, 1].copy()
    n = len(x)
    plane = x.min() - 0.5 * L0 if mirror else None
    nl = neighbor_list(x, y, n, RE, 0.1 * L0, (x.min() - RE, y.min() - RE, x.max() + RE,
                                               y.max() + RE), mirror_x=plane)
    n0, _ = lattice_constants(RE, L0)
    n_all = number_density(nl.start, nl.nbr, nl.r, RE, n)
    extra = deficit * conceptual_deficit(n_all, close_number_density(nl.start, nl.nbr, nl.r, RE, L0, n0,
                                                           n), n)
    dirichlet = j.ravel() == my - 1
    indptr, indices, data = assemble_ppe(nl.start, nl.nbr, nl.r, RE, n, dirichlet, extra)
    return indptr, indices, data, x, y, dirichlet


def _solved_exactly(indptr, indices, data, x, y, dirichlet, seed, max_iterations):
    """pcg_multigrid on a random right side (0 on the Dirichlet rows) against a direct solve;
    returns the solution."""
    b = np.random.default_rng(seed).normal(size=len(x))
    b[dirichlet] = 0.0
    p = np.zeros(len(x))
    it, res, levels = pcg_multigrid(indptr, indices, data, b, p, 1e-10, 500, x, y, dirichlet, RE)
    assert levels >= 2 and 0 < it < max_iterations and res <= 1e-10
    ref = spla.spsolve(to_scipy(indptr, indices, data).tocsc(), b)
    np.testing.assert_allclose(p, ref, rtol=0, atol=1e-8 * np.abs(ref).max())
    return p


@pytest.mark.parametrize("mirror", [False, True])
def test_multigrid_pcg_matches_a_direct_solve(mirror):
    ppe = _tank_ppe(40, 30, seed=1, mirror=mirror)
    p = _solved_exactly(*ppe, seed=2, max_iterations=30)
    assert np.all(p[ppe[5]] == 0.0)


@pytest.mark.parametrize("mirror", [False, True])
def test_the_cycle_is_symmetric_positive_definite(mirror):
    """CG needs B = B^T > 0: u.Bv = v.Bu and v.Bv > 0 for random u, v (the forward sweep before
    the coarse correction and the backward one after mirror each other)."""
    indptr, indices, data, x, y, dirichlet = _tank_ppe(36, 24, seed=3, mirror=mirror)
    rng = np.random.default_rng(4)
    for _ in range(3):
        u, v = rng.normal(size=len(x)), rng.normal(size=len(x))
        bu = multigrid_cycle(indptr, indices, data, x, y, dirichlet, RE, u)
        bv = multigrid_cycle(indptr, indices, data, x, y, dirichlet, RE, v)
        assert u @ bv == pytest.approx(v @ bu, rel=1e-11)
        assert v @ bv > 0 and u @ bu > 0


def test_iterations_grow_far_slower_than_ssors():
    """The hardest PPE of the kind (no conceptual deficit on the diagonal: a plain Poisson
    problem with its free surface on top), 16 times the rows (40 x 40 -> 160 x 160 spacings):
    SSOR-PCG's count grows as the square root of the condition number, ~ 1/l0 (measured 33 ->
    121); the multigrid's by less than 2x (measured 13 -> 21), 5 times fewer at the finer."""
    counts = {}
    for m in (40, 160):
        indptr, indices, data, x, y, dirichlet = _tank_ppe(m, m, seed=5, deficit=0.0)
        b = np.where(dirichlet, 0.0, 1.0)
        p = np.zeros(len(x))
        counts[m, "mg"] = pcg_multigrid(indptr, indices, data, b, p, 1e-8, 500, x, y, dirichlet,
                                        RE)[0]
        p = np.zeros(len(x))
        counts[m, "ssor"] = pcg_ssor(indptr, indices, data, b, p, 1e-8, 5000, 1.5)[0]
    assert counts[160, "ssor"] > 3 * counts[40, "ssor"], counts
    assert counts[160, "mg"] < 2 * counts[40, "mg"], counts
    assert counts[160, "mg"] < counts[160, "ssor"] / 5, counts


def test_the_stage_switches_to_the_multigrid_at_its_row_count(monkeypatch):
    """solver = "auto": SSOR below MULTIGRID_ROWS rows, the multigrid from there; one step of
    a water column gives the same pressure either way, to the solver's tolerance."""
    import fluid_mps.stages as stages
    from fluid_mps.builder import build_tank_scene
    from fluid_mps.options import MPSOptions

    calls = {"multigrid": 0}
    real = stages.pcg_multigrid

    def counted(*args):
        calls["multigrid"] += 1
        return real(*args)

    monkeypatch.setattr(stages, "pcg_multigrid", counted)
    pressures = {}
    for limit in (10**9, 0):
        monkeypatch.setattr(stages, "MULTIGRID_ROWS", limit)
        f = build_tank_scene(MPSOptions(spacing=0.02), 0.6, 0.4, [(0.0, 0.0, 0.6, 0.3)])
        for _ in range(3):
            f.advance(f.stable_dt(), None)
        pressures[limit] = f.particles.p[:f.n_fluid].copy()
        assert calls["multigrid"] == (0 if limit else 3)
    a, b = pressures[10**9], pressures[0]
    assert np.abs(a - b).max() < 1e-5 * np.abs(a).max()


def test_a_particle_flung_far_away_keeps_the_cycle_exact():
    """One row 1 km from the water: its cell is found by sorting rather than on the bounding
    box's grid (a billion cells), and the solve is still exact."""
    indptr, indices, data, x, y, dirichlet = _tank_ppe(30, 20, seed=6)
    x, y = x.copy(), y.copy()
    x[0], y[0] = 1000.0, 1000.0        # the matrix is kept: only the aggregation changes
    _solved_exactly(indptr, indices, data, x, y, dirichlet, seed=7, max_iterations=40)
