"""Reference solutions and error metrics (cosim/validation/references.py)."""

import numpy as np
import pytest

from cosim.validation import references as ref

A = 0.05715  # column width, m (any value: front_error works in T, Z)
G = 9.81
TABLE_ANGLES = [4.0, 7.5, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 45.0, 60.0]


# --- dam break ---------------------------------------------------------------------------------

def test_martin_moyce_data():
    T, Z = ref.martin_moyce()
    assert T.shape == Z.shape == (10,)
    assert np.all(np.diff(T) > 0) and np.all(np.diff(Z) > 0)
    assert (T[0], Z[0]) == (0.849, 1.245)
    assert (T[-1], Z[-1]) == (5.316, 6.717)


def test_every_shipped_front_series():
    """Each series of DAM_BREAK_FRONTS is the n^2 = 2 collapse: its front starts within a
    quarter column of Z = 1 and advances, on average slower than the inviscid shallow-water
    front of Ritter's solution, 2 sqrt(g 2a), which is dZ/dT = 2 in these variables; the
    target series is martin_moyce() itself; an unknown name lists the shipped ones."""
    assert list(ref.DAM_BREAK_FRONTS)[0] == "martin_moyce"
    for name, (file, label) in ref.DAM_BREAK_FRONTS.items():
        T, Z = ref.dam_break_front(name)
        assert len(T) >= 9 and np.all(np.diff(T) > 0) and np.all(np.diff(Z) > 0), name
        assert 0.99 <= Z[0] <= 1.25 and T[0] <= 0.85, name
        assert (Z[-1] - Z[0]) / (T[-1] - T[0]) < 2.0, name
        assert file.endswith(".csv") and label
    T, Z = ref.dam_break_front("martin_moyce")
    T0, Z0 = ref.martin_moyce()
    assert np.array_equal(T, T0) and np.array_equal(Z, Z0)
    with pytest.raises(ValueError, match="martin_moyce_large"):
        ref.dam_break_front("martin_moyse")


def _synthetic_run(delay, T_end=4.0, n=400):
    """A 'simulation' that is the experiment itself shifted earlier by `delay` in T.

    Z_sim(T) = Z_exp(T + delay), the experiment's curve drawn piecewise linearly from (0, 1)
    through its points, so Z_sim(T - delay) = Z_exp(T) and the fit must return `delay`.
    """
    T_exp, Z_exp = ref.martin_moyce()
    Tc, Zc = np.r_[0.0, T_exp], np.r_[1.0, Z_exp]
    T_sim = np.union1d(np.linspace(0.0, T_end, n), Tc - delay)
    T_sim = T_sim[(T_sim >= 0.0) & (T_sim <= T_end)]
    Z_sim = np.interp(T_sim + delay, Tc, Zc)
    scale = np.sqrt(2 * G / A)
    return T_sim / scale, Z_sim * A


@pytest.mark.parametrize("delay", [0.0, 0.137, 0.31])
def test_front_error_recovers_a_known_delay(delay):
    t, x = _synthetic_run(delay)
    out = ref.front_error(t, x, A, g=G)
    assert set(out) == {"rms_raw", "rms_delayed", "delay"}
    assert out["delay"] == pytest.approx(delay, abs=1e-5)
    assert out["rms_delayed"] < 1e-5
    if delay > 0:
        assert out["rms_raw"] > 0.05


def test_front_error_raw_rms_by_hand():
    # Z_sim = 1 + 0.8 T (a straight line), compared with the 5 points with T <= 3.
    scale = np.sqrt(2 * G / A)
    T = np.linspace(0.0, 3.5, 50)
    out = ref.front_error(T / scale, A * (1.0 + 0.8 * T), A, g=G, t_max_T=3.0)
    points = [(0.849, 1.245), (1.212, 1.443), (1.602, 1.884), (2.283, 2.689), (2.950, 3.728)]
    squares = [(1.0 + 0.8 * Tk - Zk) ** 2 for Tk, Zk in points]
    assert out["rms_raw"] == pytest.approx((sum(squares) / 5) ** 0.5, rel=1e-12)
    # the delayed fit can only improve on dT = 0, and stays in its bounds
    assert out["rms_delayed"] <= out["rms_raw"]
    assert 0.0 <= out["delay"] <= 0.5


def test_front_error_global_minimum_over_the_bounds():
    t, x = _synthetic_run(0.42)
    out = ref.front_error(t, x, A, g=G, max_delay=0.5)
    grid = np.linspace(0, 0.5, 2001)
    T_exp, Z_exp = ref.martin_moyce()
    keep = T_exp <= 3.0
    scale = np.sqrt(2 * G / A)
    brute = [np.sqrt(np.mean((np.interp(T_exp[keep] - d, t * scale, x / A) - Z_exp[keep]) ** 2))
             for d in grid]
    assert out["rms_delayed"] <= min(brute) + 1e-12


def test_front_error_too_short_run_raises():
    t, x = _synthetic_run(0.2, T_end=2.5)
    with pytest.raises(ValueError, match="too short"):
        ref.front_error(t, x, A, g=G, t_max_T=3.0)
    # the same run is long enough when compared only up to T = 2.3
    ref.front_error(t, x, A, g=G, t_max_T=2.3)


def test_front_error_against_another_series():
    """series= scores against any shipped series: Koshizuka & Oka's MPS front against itself is
    0, and against Martin & Moyce's points it gives the benchmark table's 0.279 raw / 0.057
    delayed (benchmarks/dam_break_references.py, its own implementation of the metric)."""
    T, Z = ref.dam_break_front("koshizuka_oka_mps")
    t, x = T / np.sqrt(2 * G / A), Z * A
    same = ref.front_error(t, x, A, g=G, max_delay=0.0, series="koshizuka_oka_mps")
    assert same["rms_raw"] < 1e-12 and same["delay"] == 0.0
    # the MPS front ends at the far wall (Z = 3.997, T = 2.943), held there past its last point
    # as the benchmark's interpolation holds it, to reach Martin & Moyce's T = 2.95
    t, x = np.r_[t, 3.0 / np.sqrt(2 * G / A)], np.r_[x, x[-1]]
    mm = ref.front_error(t, x, A, g=G)
    assert mm["rms_raw"] == pytest.approx(0.279, abs=5e-4)
    assert mm["rms_delayed"] == pytest.approx(0.057, abs=1e-3)
    with pytest.raises(ValueError, match="martin_moyce_large"):
        ref.front_error(t, x, A, g=G, series="koshizuka")


def test_front_error_bad_input():
    with pytest.raises(ValueError):
        ref.front_error([0.0, 0.0, 1.0], [A, A, 2 * A], A)


# --- hydrostatics ----------------------------------------------------------------------------

def test_hydrostatic_pressure():
    assert ref.hydrostatic_pressure(0.5) == pytest.approx(1000 * 9.81 * 0.5)
    np.testing.assert_allclose(ref.hydrostatic_pressure([0.0, 2.0], rho=1025, g=9.8),
                               [0.0, 1025 * 9.8 * 2.0])


def test_hydrostatic_error():
    rho, g, H, y = 1000.0, 9.81, 0.5, 0.1
    t = np.linspace(0.0, 1.0, 1001)
    p_ref = rho * g * (H + 0.005 - y)
    rng = np.random.default_rng(0)
    noise = rng.normal(0.0, 20.0, t.size)
    p = 1.02 * p_ref + noise
    p[t < 0.2] = 0.0  # start-up transient, excluded by t_start
    out = ref.hydrostatic_error(p, t, y, H, rho, g, t_start=0.2, delta=0.005)
    sel = t >= 0.2
    assert out["mean"] == pytest.approx(np.mean(p[sel]))
    assert out["std"] == pytest.approx(np.std(p[sel]))
    assert out["rel_error_mean"] == pytest.approx(np.mean(p[sel]) / p_ref - 1.0)
    assert out["rel_std"] == pytest.approx(np.std(p[sel]) / (rho * g * H))
    assert out["n"] == int(sel.sum())
    # several probes at once
    ys = np.array([0.0, 0.25])
    P = rho * g * (H - ys)[None, :] * np.ones((t.size, 1))
    many = ref.hydrostatic_error(P, t, ys, H, rho, g, t_start=0.0)
    np.testing.assert_allclose(many["rel_error_mean"], 0.0, atol=1e-14)
    np.testing.assert_allclose(many["rel_std"], 0.0, atol=1e-12)
    with pytest.raises(ValueError):
        ref.hydrostatic_error(p, t, y, H, t_start=2.0)


# --- wedge entry -----------------------------------------------------------------------------

@pytest.mark.parametrize("beta", [10.0, 30.0])
def test_wagner_closed_form(beta):
    rho, V = 1000.0, 1.7
    t = np.array([0.0, 1e-3, 5e-3, 2e-2])
    tb = np.tan(np.radians(beta))
    c = np.pi / 2 * V * t / tb
    np.testing.assert_allclose(ref.wagner_half_width(t, V, beta), c, rtol=1e-14)
    # F = d/dt (rho pi c^2 / 2 * V) = rho pi c c' V
    F = rho * np.pi * c * (np.pi / 2 * V / tb) * V
    np.testing.assert_allclose(ref.wagner_force(t, V, beta, rho), F, rtol=1e-13)
    np.testing.assert_allclose(F, rho * V ** 3 * t * np.pi ** 3 / (4 * tb ** 2), rtol=1e-13)
    assert ref.force_coefficient(beta, "wagner") == pytest.approx(np.pi ** 3 / (4 * tb ** 2))
    # the force is the integral of Wagner's pressure
    from scipy.integrate import quad
    ci = c[-1]
    Fi = quad(lambda x: ref.wagner_pressure(x, t[-1], V, beta, rho), -ci, ci, limit=200)[0]
    assert Fi == pytest.approx(F[-1], rel=1e-8)


def test_wagner_before_contact_and_chine():
    assert ref.wagner_force(-1.0, 2.0, 30.0) == 0.0
    with pytest.raises(ValueError, match="chine"):
        ref.wagner_force([0.01, 0.1], 2.0, 30.0, chine_half_width=0.1)
    with pytest.raises(ValueError):
        ref.wagner_force(0.01, 2.0, 0.0)


@pytest.mark.parametrize("beta", [10.0, 30.0, 45.0])
def test_mlm_closed_form_is_the_integral_of_its_pressure(beta):
    from scipy.integrate import quad
    V, t = 2.0, 0.01
    c = float(ref.wagner_half_width(t, V, beta))
    F = 2 * quad(lambda x: ref.mlm_pressure(x, t, V, beta), 0.0, c, limit=400)[0]
    assert F / (1000 * V ** 3 * t) == pytest.approx(ref.force_coefficient(beta, "mlm"), rel=1e-7)
    assert ref.mlm_force(t, V, beta) == pytest.approx(F, rel=1e-7)


def test_wagner_over_predicts_mlm_and_they_meet_at_small_deadrise():
    ratios = [ref.force_coefficient(b, "mlm") / ref.force_coefficient(b, "wagner")
              for b in TABLE_ANGLES]
    assert all(0 < r < 1 for r in ratios)
    assert all(np.diff(ratios) < 0)  # Wagner's excess grows with deadrise
    small = [ref.force_coefficient(b, "mlm") / ref.force_coefficient(b, "wagner")
             for b in (0.5, 0.1, 0.01)]
    assert small[0] > 0.98 and np.all(np.diff(small) > 0) and small[-1] > 0.998
    with pytest.raises(ValueError, match="does not apply"):
        ref.force_coefficient(81.0, "mlm")


def test_similarity_table_is_not_invented():
    # No verified copy of Zhao & Faltinsen (1993) was available: the shipped table is empty and
    # the similarity reference says so instead of returning a number.
    assert ref.SIMILARITY_TABLE == {}
    with pytest.raises(ValueError, match="no similarity"):
        ref.similarity_force(0.01, 1.7, 30.0)
    with pytest.raises(ValueError, match="no similarity"):
        ref.force_coefficient(30.0)


def test_similarity_interpolation_with_a_supplied_table():
    # A user-supplied table (here made of Wagner's own values times a known ratio) is
    # interpolated linearly in beta of C / C_Wagner, and refused outside its range.
    ratio = {10.0: 0.9, 20.0: 0.8, 30.0: 0.7}
    table = {b: {"force": r * ref.force_coefficient(b, "wagner")} for b, r in ratio.items()}
    assert ref.force_coefficient(30.0, table=table) == pytest.approx(
        0.7 * ref.force_coefficient(30.0, "wagner"))
    assert ref.force_coefficient(25.0, table=table) == pytest.approx(
        0.75 * ref.force_coefficient(25.0, "wagner"))
    assert ref.similarity_force(0.01, 2.0, 15.0, table=table) == pytest.approx(
        0.85 * ref.force_coefficient(15.0, "wagner") * 1000 * 8 * 0.01)
    for beta in (5.0, 35.0):
        with pytest.raises(ValueError, match="outside the tabulated range"):
            ref.similarity_force(0.01, 2.0, beta, table=table)
    with pytest.raises(ValueError, match="unknown model"):
        ref.force_coefficient(30.0, "exact")


@pytest.mark.skipif(not ref.SIMILARITY_TABLE, reason="no verified similarity table shipped")
def test_similarity_table_against_wagner_and_mlm():
    for beta, row in ref.SIMILARITY_TABLE.items():
        wagner = ref.force_coefficient(beta, "wagner")
        assert row["force"] < wagner  # Wagner over-predicts
        if beta <= 30.0:  # Korobkin (2004): MLM within a few per cent at moderate deadrise
            assert ref.force_coefficient(beta, "mlm") == pytest.approx(row["force"], rel=0.06)


# --- convergence -----------------------------------------------------------------------------

def test_richardson_second_order():
    h = np.array([0.01, 0.02, 0.04])
    out = ref.richardson(1.0 + h ** 2, h)
    assert out["order"] == pytest.approx(2.0, rel=1e-10)
    assert out["extrapolated"] == pytest.approx(1.0, abs=1e-12)
    assert out["error_estimate"] == pytest.approx(1e-4, rel=1e-8)
    # order of the arguments does not matter
    assert ref.richardson((1.0 + h ** 2)[::-1], h[::-1])["order"] == pytest.approx(2.0)


def test_richardson_random_order_and_ratio():
    rng = np.random.default_rng(42)
    for _ in range(20):
        p = rng.uniform(0.5, 4.0)
        f0, C = rng.normal(), rng.uniform(-3, 3)
        h1 = rng.uniform(0.001, 0.1)
        r = rng.uniform(1.3, 3.0)
        h = np.array([h1, h1 * r, h1 * r * r])
        out = ref.richardson(f0 + C * h ** p, h)
        assert out["order"] == pytest.approx(p, rel=1e-8)
        assert out["extrapolated"] == pytest.approx(f0, abs=1e-9 * max(1, abs(C)))
        # non-constant refinement ratio: solved numerically
        h = np.array([h1, h1 * r, h1 * r * rng.uniform(1.3, 3.0)])
        out = ref.richardson(f0 + C * h ** p, h)
        assert out["order"] == pytest.approx(p, rel=1e-8)
        assert out["extrapolated"] == pytest.approx(f0, abs=1e-8 * max(1, abs(C)))


def test_richardson_refuses_oscillation_and_divergence():
    with pytest.raises(ValueError, match="oscillatory"):
        ref.richardson([1.0, 1.1, 1.05], [0.01, 0.02, 0.04])
    with pytest.raises(ValueError, match="divergent"):
        ref.richardson([1.0, 1.5, 1.6], [0.01, 0.02, 0.04])
    with pytest.raises(ValueError):
        ref.richardson([1.0, 1.0, 1.2], [0.01, 0.02, 0.04])
    with pytest.raises(ValueError):
        ref.richardson([1.0, 1.1], [0.01, 0.02])


def test_observed_order():
    h = np.array([0.1, 0.05, 0.025, 0.0125])
    assert ref.observed_order(3.0 * h ** 1.5, h) == pytest.approx(1.5, rel=1e-12)
    assert ref.observed_order(-3.0 * h ** 2, h) == pytest.approx(2.0, rel=1e-12)
    rng = np.random.default_rng(1)
    noisy = 2.0 * h ** 2 * np.exp(rng.normal(0, 0.01, h.size))
    assert ref.observed_order(noisy, h) == pytest.approx(2.0, abs=0.05)
    with pytest.raises(ValueError):
        ref.observed_order([0.1], [0.1])
    with pytest.raises(ValueError):
        ref.observed_order([0.1, 0.0], [0.1, 0.05])
