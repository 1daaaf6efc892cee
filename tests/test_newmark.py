"""Newmark average acceleration: invariants and convergence (structure/newmark.py)."""

import numpy as np
import pytest

from structure.newmark import Newmark, newmark_acceleration, newmark_velocity


def chain():
    """Wall-spring-mass chain of 3 unequal masses: spring i links mass i-1 (or the wall) to i."""
    masses = np.array([1.0, 2.0, 0.5])
    springs = np.array([400.0, 150.0, 900.0])
    k = np.zeros((3, 3))
    for i, ki in enumerate(springs):
        k[i, i] += ki
        if i > 0:
            k[i - 1, i - 1] += ki
            k[i - 1, i] -= ki
            k[i, i - 1] -= ki
    return np.diag(masses), k


def test_energy_conserved_free_undamped():
    # Average acceleration conserves 1/2 v^T M v + 1/2 d^T K d exactly for a linear free system
    # (Hughes, The Finite Element Method, section 9.1.3); only rounding is left.
    m, k = chain()
    scheme = Newmark(m, k)
    d, v = np.array([0.01, -0.02, 0.03]), np.array([0.5, 0.0, -1.0])
    a = scheme.initial_acceleration(d, v, np.zeros(3))
    e0 = scheme.energy(d, v)
    dt = 0.013  # omega_max dt = 0.62: coarse, and still exactly conservative
    drift = 0.0
    for _ in range(1000):
        d, v, a = scheme.step(d, v, a, dt, np.zeros(3))
        drift = max(drift, abs(scheme.energy(d, v) - e0) / e0)
    # measured: 6.7e-15
    assert drift < 1e-12


def sdof_error(n_steps):
    """Forced SDOF m d'' + k d = F0 cos(W t), d(0) = 0.1, v(0) = 0: |d(T) - exact| at T = 1."""
    m, k, f0, big_w = 1.0, (2 * np.pi) ** 2, 3.0, 3.0
    omega = np.sqrt(k / m)
    scheme = Newmark([[m]], [[k]])
    dt = 1.0 / n_steps
    d, v = np.array([0.1]), np.array([0.0])
    a = scheme.initial_acceleration(d, v, np.array([f0]))
    for i in range(n_steps):
        d, v, a = scheme.step(d, v, a, dt, np.array([f0 * np.cos(big_w * (i + 1) * dt)]))
    particular = f0 / (k - m * big_w**2)
    exact = (0.1 - particular) * np.cos(omega) + particular * np.cos(big_w)
    return abs(d[0] - exact)


def test_second_order_in_dt():
    # Newmark with gamma = 1/2 is second-order accurate (Newmark 1959; Hughes 9.1.2)
    errors = np.array([sdof_error(n) for n in (40, 80, 160, 320)])
    orders = np.log2(errors[:-1] / errors[1:])
    # measured: 2.004 2.001 2.000
    assert np.all(np.abs(orders - 2.0) < 0.1), orders


def test_kinematic_relations_match_step():
    m, k = chain()
    scheme = Newmark(m, k)
    d, v = np.array([0.01, -0.02, 0.03]), np.array([0.5, 0.0, -1.0])
    a = scheme.initial_acceleration(d, v, np.zeros(3))
    f = np.array([1.0, -2.0, 0.5])
    d1, v1, a1 = scheme.step(d, v, a, 1e-3, f)
    np.testing.assert_allclose(newmark_acceleration(d1, d, v, a, 1e-3), a1, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(newmark_velocity(d1, d, v, a, 1e-3), v1, rtol=1e-12, atol=1e-12)
    # the equation of motion holds at the end of the step
    np.testing.assert_allclose(m @ a1 + k @ d1, f, rtol=1e-12, atol=1e-12)


def test_constant_force_is_integrated_exactly():
    # For constant acceleration average acceleration is exact: d = v0 t + a t^2 / 2
    scheme = Newmark([[2.0]], [[0.0]])
    d, v = np.zeros(1), np.array([-1.7])
    a = scheme.initial_acceleration(d, v, np.array([-19.62]))
    t = 0.0
    for dt in [1e-3, 2.5e-4, 7e-4] * 50:  # a varying step refactorises the matrix
        d, v, a = scheme.step(d, v, a, dt, np.array([-19.62]))
        t += dt
    assert d[0] == pytest.approx(-1.7 * t - 9.81 * t * t / 2, rel=1e-13)
    assert v[0] == pytest.approx(-1.7 - 9.81 * t, rel=1e-13)


def test_bad_parameters():
    with pytest.raises(ValueError, match="beta"):
        Newmark([[1.0]], [[1.0]], beta=0.0)
    with pytest.raises(ValueError, match="dt"):
        Newmark([[1.0]], [[1.0]]).step(np.zeros(1), np.zeros(1), np.zeros(1), 0.0, np.zeros(1))


def _hht_free(omega, dt, steps, alpha):
    """Free vibration of m = 1, k = omega^2 from d = 1 with the HHT alpha method."""
    nm = Newmark(np.eye(1), np.array([[omega ** 2]]), alpha=alpha)
    d, v = np.ones(1), np.zeros(1)
    a = nm.initial_acceleration(d, v, np.zeros(1))
    zero = np.zeros(1)
    for _ in range(steps):
        d, v, a = nm.step(d, v, a, dt, zero, zero)
    return d, v, nm


def test_hht_damps_unresolved_modes_and_keeps_resolved_ones():
    alpha = -0.05
    # omega dt = 50 (a mode far above the Nyquist limit): plain Newmark keeps its amplitude,
    # HHT removes it (measured 1.3e-4 after 100 steps; spectral radius -> 0.905 a step)
    for a, bound in ((0.0, None), (alpha, 1e-3)):
        d, v, nm = _hht_free(50.0, 1.0, 100, a)
        amplitude = np.sqrt(2 * nm.energy(d, v)) / 50.0
        if bound is None:
            assert amplitude == pytest.approx(1.0, abs=1e-12)
        else:
            assert amplitude < bound
    # omega dt = 0.25 (the soft arch's first mode at dt = 5e-4 s): 100 steps, < 0.5 % lost
    d, v, nm = _hht_free(0.25, 1.0, 100, alpha)
    assert np.sqrt(2 * nm.energy(d, v)) / 0.25 > 0.995


def test_hht_is_second_order_and_alpha_zero_is_newmark():
    omega, t_end = 2.0 * np.pi, 1.0
    errors = []
    for n in (50, 100, 200):
        d, _, _ = _hht_free(omega, t_end / n, n, -0.1)
        errors.append(abs(d[0] - np.cos(omega * t_end)))
    # at least second order (at t = one period the phase and amplitude errors partly cancel and
    # the ratio is ~8.5)
    assert errors[0] / errors[1] > 3.5 and errors[1] / errors[2] > 3.5
    plain = Newmark(np.eye(1), np.array([[4.0]]))
    hht0 = Newmark(np.eye(1), np.array([[4.0]]), alpha=0.0)
    args = (np.ones(1), np.zeros(1), np.array([-4.0]), 0.01, np.array([0.3]))
    for x, y in zip(plain.step(*args), hht0.step(*args, np.array([0.1]))):
        np.testing.assert_array_equal(x, y)
    with pytest.raises(ValueError, match="alpha"):
        Newmark(np.eye(1), np.eye(1), alpha=-0.5)
    with pytest.raises(ValueError, match="previous step"):
        Newmark(np.eye(1), np.eye(1), alpha=-0.1).step(*args)
