"""Reference solutions and error metrics for verification and validation.

Pure numpy/scipy functions, SI units, no state. Each function states its formula and its source;
docs/references.md collects them with the provenance and uncertainty of every number.

Contents
--------
- Dam break (Martin & Moyce 1952): :func:`martin_moyce`, :func:`front_error`; the other shipped
  front series (Koshizuka & Oka 1996, Martin & Moyce's wider column): :func:`dam_break_front`.
- Hydrostatics: :func:`hydrostatic_pressure`, :func:`hydrostatic_error`.
- Wedge water entry at constant velocity, 2D, per metre of span, before chine wetting:
  Wagner (1932) :func:`wagner_half_width`, :func:`wagner_pressure`, :func:`wagner_force`;
  modified Logvinovich model (Korobkin 2004) :func:`mlm_pressure`, :func:`mlm_force`;
  similarity solution (Dobrovol'skaya 1969, Zhao & Faltinsen 1993) :func:`similarity_force`
  from the table :data:`SIMILARITY_TABLE`; :func:`force_coefficient` for all three.
- A wedge falling freely into water: :func:`free_fall_wedge` (Wagner's momentum balance, or the
  MLM pressure with the body's deceleration, :func:`mlm_force_decelerating`).
- Convergence studies: :func:`richardson`, :func:`grid_convergence` (Roache's GCI, Celik et al.
  2008), :func:`observed_order`.
"""

from __future__ import annotations

import functools
from importlib.resources import files
from pathlib import Path

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from cosim.interfaces import GRAVITY

__all__ = [
    "MARTIN_MOYCE_CSV",
    "martin_moyce",
    "DAM_BREAK_FRONTS",
    "dam_break_front",
    "front_error",
    "hydrostatic_pressure",
    "hydrostatic_error",
    "wagner_half_width",
    "wagner_pressure",
    "wagner_force",
    "mlm_pressure",
    "mlm_force",
    "SIMILARITY_TABLE",
    "similarity_force",
    "force_coefficient",
    "mlm_force_decelerating",
    "free_fall_wedge",
    "richardson",
    "grid_convergence",
    "GCI_SAFETY_FACTOR",
    "observed_order",
]

RHO_WATER = 1000.0

# ---------------------------------------------------------------------------------------------
# Dam break: Martin & Moyce (1952)
# ---------------------------------------------------------------------------------------------

#: The one source of truth for the experiment's numbers: package data
#: (cosim/validation/references_data/), found through importlib.resources in a checkout and in a wheel.
REFERENCES_DATA = files("cosim.validation") / "references_data"

#: Every surge-front series of the n^2 = 2 column the project ships: name -> (file, label). The
#: first is the experiment the dam-break targets are set against; the others are the same
#: experiment with a column twice as wide, Koshizuka & Oka's experiment at the dam_break case's own
#: size, and their MPS simulation of it (a computed front, not a measurement). docs/references.md
#: section 1 compares them with each other.
DAM_BREAK_FRONTS = {
    "martin_moyce": ("dam_break_martin_moyce.csv", "Martin & Moyce (1952), a = 1.125 in"),
    "martin_moyce_large": ("dam_break_martin_moyce_large.csv",
                           "Martin & Moyce (1952), a = 2.25 in"),
    "koshizuka_oka_experiment": ("dam_break_koshizuka_oka_experiment.csv",
                                 "Koshizuka & Oka (1996), experiment, L = 0.146 m"),
    "koshizuka_oka_mps": ("dam_break_koshizuka_oka_mps.csv",
                          "Koshizuka & Oka (1996), MPS, L = 0.146 m"),
}
MARTIN_MOYCE_CSV = Path(str(REFERENCES_DATA / DAM_BREAK_FRONTS["martin_moyce"][0]))


def martin_moyce(path: str | Path | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Surge-front data of Martin & Moyce (1952) for a column a wide and 2a high (n^2 = 2).

    Returns ``(T, Z)`` with T = t sqrt(2 g / a) and Z = x_front / a, x measured from the wall
    behind the column (so Z = 1 at T = 0). Source: Martin, J.C. & Moyce, W.J. (1952) Phil.
    Trans. R. Soc. Lond. A 244, 312-324, Figure 3 (a = 1.125 in); the numbers are read from
    ``cosim/validation/references_data/dam_break_martin_moyce.csv`` (package data, transcribed from the
    public table in PySPH's examples, db_exp_data.py), the only copy in the project. The other
    shipped series: :func:`dam_break_front`.
    """
    return _front_csv(Path(path) if path is not None else MARTIN_MOYCE_CSV)


def dam_break_front(name: str) -> tuple[np.ndarray, np.ndarray]:
    """``(T, Z)`` of one shipped surge-front series of the n^2 = 2 column (:data:`DAM_BREAK_FRONTS`),
    in the variables of :func:`martin_moyce`; each file's header names its source."""
    if name not in DAM_BREAK_FRONTS:
        raise ValueError(f"unknown dam-break front series {name!r}; the shipped ones: "
                         f"{', '.join(DAM_BREAK_FRONTS)}")
    return _front_csv(Path(str(REFERENCES_DATA / DAM_BREAK_FRONTS[name][0])))


def _front_csv(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Rows 'T,Z' of a front file, sorted by T ('#' comments and the header line skipped)."""
    if not path.is_file():
        raise FileNotFoundError(
            f"dam-break front data not found at {path}"
            + ("; it is package data of cosim (cosim/validation/references_data/): reinstall cosim"
               if path.parent == Path(str(REFERENCES_DATA)) else ""))
    rows = []
    for line in path.read_text().splitlines():
        line = line.strip()
        if not line or line.startswith("#") or line[0].isalpha():
            continue
        rows.append([float(v) for v in line.split(",")])
    data = np.asarray(rows, dtype=float)
    if data.ndim != 2 or data.shape[1] != 2 or len(data) < 2:
        raise ValueError(f"{path}: expected rows 'T,Z', found shape {data.shape}")
    order = np.argsort(data[:, 0])
    return data[order, 0].copy(), data[order, 1].copy()


def front_error(t, x_front, a, g: float = GRAVITY, t_max_T: float = 3.0,
                max_delay: float = 0.5, series: str = "martin_moyce") -> dict:
    """Surge-front error of a simulated dam break against Martin & Moyce (1952), or against
    another shipped front series (``series``, a name of :data:`DAM_BREAK_FRONTS`).

    The simulation (time ``t`` in s, front position ``x_front`` in m from the wall behind the
    column of width ``a``) is made dimensionless, T = t sqrt(2 g / a), Z = x / a, and compared
    with the experimental points with T <= ``t_max_T``:

    - ``rms_raw`` = sqrt(mean_i (Z_sim(T_i) - Z_exp,i)^2), Z_sim linearly interpolated at the
      experiment's T_i;
    - ``rms_delayed`` = min over 0 <= dT <= ``max_delay`` of
      sqrt(mean_i (Z_sim(T_i - dT) - Z_exp,i)^2): one constant start delay, the simulated
      curve shifted later by dT, standing for the experiment's finite-time release of the
      column (the gate was not removed instantaneously). Found by a grid of 201 delays
      (global minimum) refined by bounded scalar minimisation around the best grid point.
    - ``delay`` = the minimising dT (dimensionless, in units of sqrt(a / (2 g))).

    Before its first sample the simulation is taken to hold its first value (the column at
    rest, Z = 1 at T = 0) if it starts at T <= 0; experimental points that fall after the
    last simulated time (T_i - dT > T_sim,end, binding at dT = 0) raise ValueError: the run
    is too short for the comparison, and points are never silently dropped.
    """
    t = np.asarray(t, dtype=float).ravel()
    x_front = np.asarray(x_front, dtype=float).ravel()
    if t.shape != x_front.shape or t.size < 2:
        raise ValueError("front_error: t and x_front must be 1D arrays of the same length >= 2")
    if not np.all(np.diff(t) > 0):
        raise ValueError("front_error: t must be strictly increasing")
    if a <= 0 or g <= 0 or max_delay < 0:
        raise ValueError("front_error: need a > 0, g > 0, max_delay >= 0")
    scale = np.sqrt(2.0 * g / a)
    T_sim, Z_sim = t * scale, x_front / a
    T_exp, Z_exp = dam_break_front(series)
    keep = T_exp <= t_max_T
    if not np.any(keep):
        raise ValueError(f"front_error: no experimental point has T <= t_max_T = {t_max_T}")
    T_exp, Z_exp = T_exp[keep], Z_exp[keep]
    tol = 1e-9 * max(1.0, abs(T_sim[-1]))
    if T_exp[-1] > T_sim[-1] + tol:
        raise ValueError(
            f"front_error: the run is too short: it ends at T = {T_sim[-1]:.4g} "
            f"(t = {t[-1]:.4g} s) but the experiment is compared up to T = {T_exp[-1]:.4g} "
            f"(t = {T_exp[-1] / scale:.4g} s)")

    def shifted(dT):
        Ts = T_exp - dT
        if Ts[0] < T_sim[0] - tol and T_sim[0] > tol:
            raise ValueError(
                f"front_error: the simulation starts at T = {T_sim[0]:.4g} > 0 and does not "
                f"cover T = {Ts[0]:.4g} needed for delay {dT:.4g}")
        return np.interp(Ts, T_sim, Z_sim)  # holds Z_sim[0] before the start (column at rest)

    def rms(dT):
        return float(np.sqrt(np.mean((shifted(dT) - Z_exp) ** 2)))

    rms_raw = rms(0.0)
    if max_delay == 0:
        return {"rms_raw": rms_raw, "rms_delayed": rms_raw, "delay": 0.0}
    grid = np.linspace(0.0, max_delay, 201)
    values = np.array([rms(d) for d in grid])
    k = int(np.argmin(values))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    best_d, best_v = float(grid[k]), float(values[k])
    res = minimize_scalar(rms, bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-10 * max(1.0, max_delay)})
    if res.success and res.fun <= best_v:
        best_d, best_v = float(res.x), float(res.fun)
    return {"rms_raw": rms_raw, "rms_delayed": best_v, "delay": best_d}


# ---------------------------------------------------------------------------------------------
# Hydrostatics
# ---------------------------------------------------------------------------------------------

def hydrostatic_pressure(depth_below_surface, rho: float = RHO_WATER, g: float = GRAVITY):
    """Hydrostatic gauge pressure p = rho g d at depth d below the free surface (Pa)."""
    return rho * g * np.asarray(depth_below_surface, dtype=float)


def hydrostatic_error(p_probe_series, t, y_probe, water_depth, rho: float = RHO_WATER,
                      g: float = GRAVITY, t_start: float = 0.0, delta: float = 0.0) -> dict:
    """Still-water pressure at probes against hydrostatics, over the samples with t >= t_start.

    Reference p_ref = rho g (H + delta - y_probe), with H = ``water_depth`` above the tank
    bottom at y = 0 and ``delta`` a shift of the effective free surface (e.g. half a particle
    spacing for particle methods, where the surface sits between particle layers).
    ``p_probe_series`` has shape (N,) or (N, k) for k probes (``y_probe`` scalar or (k,)).

    Returns (per probe where k > 1) ``mean`` and ``std`` of the probe pressure (Pa),
    ``rel_error_mean`` = (mean - p_ref) / p_ref, ``rel_std`` = std / (rho g H) (noise relative
    to the bottom pressure), plus ``reference`` = p_ref and ``n`` samples used.
    """
    p = np.asarray(p_probe_series, dtype=float)
    t = np.asarray(t, dtype=float).ravel()
    if p.shape[0] != t.size:
        raise ValueError(f"hydrostatic_error: {p.shape[0]} pressure rows but {t.size} times")
    if water_depth <= 0:
        raise ValueError("hydrostatic_error: water_depth must be > 0")
    sel = t >= t_start
    n = int(np.count_nonzero(sel))
    if n == 0:
        raise ValueError(f"hydrostatic_error: no sample with t >= t_start = {t_start}")
    p = p[sel]
    p_ref = rho * g * (water_depth + delta - np.asarray(y_probe, dtype=float))
    if np.any(p_ref <= 0):
        raise ValueError("hydrostatic_error: a probe is at or above the free surface")
    mean = p.mean(axis=0)
    std = p.std(axis=0)
    out = {"mean": mean, "std": std, "rel_error_mean": (mean - p_ref) / p_ref,
           "rel_std": std / (rho * g * water_depth), "reference": p_ref, "n": n}
    if p.ndim == 1:
        out = {k: (float(v) if k != "n" and np.ndim(v) == 0 else v) for k, v in out.items()}
    return out


# ---------------------------------------------------------------------------------------------
# Wedge water entry at constant velocity
# ---------------------------------------------------------------------------------------------

def _beta(deadrise_deg) -> float:
    beta = float(deadrise_deg)
    if not 0.0 < beta < 90.0:
        raise ValueError(f"deadrise angle must be in (0, 90) deg, got {deadrise_deg}")
    return np.radians(beta)


def _wetting_factor(deadrise_deg) -> float:
    """kappa = c / (V t) = pi / (2 tan beta), Wagner's wetting factor for a wedge."""
    return np.pi / (2.0 * np.tan(_beta(deadrise_deg)))


def _check_chine(c, chine_half_width):
    if chine_half_width is not None and np.any(np.asarray(c) > chine_half_width):
        raise ValueError(
            f"wedge entry reference used past chine wetting: wetted half-width "
            f"{float(np.max(c)):.4g} m > chine half-width {chine_half_width:.4g} m")


def wagner_half_width(t, V, deadrise_deg):
    """Wagner (1932) wetted half-width of a wedge entering at constant speed V (m).

    c(t) = (pi / 2) V t / tan(beta): Wagner's condition for a wedge y = |x| tan(beta),
    penetration h = V t (the pile-up factor pi/2 over the static intersection V t / tan beta).
    Zero for t <= 0. Source: Wagner, H. (1932) ZAMM 12, 193-215; e.g. Faltinsen (2005)
    Hydrodynamics of High-Speed Marine Vehicles, ch. 8.
    """
    t = np.asarray(t, dtype=float)
    return _wetting_factor(deadrise_deg) * V * np.where(t > 0, t, 0.0)


def wagner_pressure(x, t, V, deadrise_deg, rho: float = RHO_WATER):
    """Wagner's (linear) pressure on the wedge, p = rho V c c' / sqrt(c^2 - x^2) for |x| < c.

    From p = -rho dphi/dt of the expanding flat plate, phi = -V sqrt(c^2 - x^2); c' = dc/dt.
    Integrable singular at the spray root; zero outside |x| < c. Pa.
    """
    x = np.asarray(x, dtype=float)
    c = wagner_half_width(t, V, deadrise_deg)
    cdot = _wetting_factor(deadrise_deg) * V
    with np.errstate(divide="ignore", invalid="ignore"):
        p = rho * V * c * cdot / np.sqrt(c ** 2 - x ** 2)
    return np.where(np.abs(x) < c, p, 0.0)


def wagner_force(t, V, deadrise_deg, rho: float = RHO_WATER, chine_half_width=None):
    """Wagner (1932) vertical force per unit span on a wedge at constant speed V (N/m).

    Added mass of a flat plate of half-width c, one side wetted (2D): m_a = rho pi c^2 / 2;
    F = d(m_a V)/dt = rho pi c c' V = rho V^3 t pi (pi / (2 tan beta))^2, i.e.
    F / (rho V^3 t) = pi^3 / (4 tan^2 beta) (= integral of :func:`wagner_pressure`).
    Valid before chine wetting (pass ``chine_half_width`` to have that checked); zero for
    t <= 0. Over-predicts the exact (similarity) force, increasingly with deadrise.
    """
    t = np.asarray(t, dtype=float)
    _check_chine(wagner_half_width(t, V, deadrise_deg), chine_half_width)
    return force_coefficient(deadrise_deg, "wagner") * rho * V ** 3 * np.where(t > 0, t, 0.0)


def mlm_pressure(x, t, V, deadrise_deg, rho: float = RHO_WATER):
    """Modified Logvinovich model (Korobkin 2004) pressure on a wedge at constant speed (Pa).

    Body y = f(x) - h(t), f = |x| tan(beta), h = V t; wetted half-width c(t) from Wagner's
    condition (:func:`wagner_half_width`). MLM takes the potential on the body surface as
    phi_b = -h'(sqrt(c^2 - x^2) + f(x) - h) (Wagner's flat-plate potential carried to the body
    by a Taylor step, Logvinovich's correction) and the full Bernoulli equation with the exact
    body boundary condition; derived here (tangential derivative of phi_b + normal velocity
    -h' n_y) it gives

        p / rho = h' c c' / sqrt(c^2 - x^2) + h''(sqrt(c^2 - x^2) + f - h)
                  - h'^2 / 2 - h'^2 x^2 / (2 (c^2 - x^2)(1 + f'^2)),

    with h'' = 0 here: p / (rho V^2) = kappa / sqrt(1 - xi^2) - 1/2
    - cos^2(beta) xi^2 / (2 (1 - xi^2)), xi = x / c, kappa = pi / (2 tan beta).
    Negative near the spray root; the model's load is its positive part (returned clipped at
    0, as in Korobkin 2004). Source: Korobkin, A. (2004) Eur. J. Appl. Math. 15, 821-838.
    """
    x = np.asarray(x, dtype=float)
    beta = _beta(deadrise_deg)
    kappa = _wetting_factor(deadrise_deg)
    c = wagner_half_width(t, V, deadrise_deg)
    with np.errstate(divide="ignore", invalid="ignore"):
        xi2 = (x / c) ** 2
        p = rho * V ** 2 * (kappa / np.sqrt(1.0 - xi2) - 0.5
                            - 0.5 * np.cos(beta) ** 2 * xi2 / (1.0 - xi2))
    return np.where((np.abs(x) < c) & (p > 0), p, 0.0)


def _mlm_coefficient(deadrise_deg) -> float:
    """F / (rho V^3 t) of the MLM at constant speed, integrating the positive pressure.

    With s = sqrt(1 - xi^2), p = 0 at s* = (kappa - sqrt(kappa^2 - sin^2 b cos^2 b)) / sin^2 b,
    xi* = sqrt(1 - s*^2); then
    C = 2 kappa [kappa asin(xi*) - xi*/2 - cos^2(b) (atanh(xi*) - xi*) / 2].
    """
    beta = _beta(deadrise_deg)
    kappa = _wetting_factor(deadrise_deg)
    s2, c2 = np.sin(beta) ** 2, np.cos(beta) ** 2
    # the root s* above, written without cancellation: c2 / (kappa + sqrt(kappa^2 - s2 c2))
    s_star = c2 / (kappa + np.sqrt(kappa ** 2 - s2 * c2))
    xi = np.sqrt(1.0 - s_star ** 2)
    coeff = float(2.0 * kappa * (kappa * np.arcsin(xi) - 0.5 * xi
                                 - 0.5 * c2 * (np.arctanh(xi) - xi)))
    if coeff <= 0.0:  # happens above ~76.6 deg: the model (a small-deadrise theory) is void there
        raise ValueError(f"MLM force coefficient is not positive at deadrise {deadrise_deg} deg "
                         f"({coeff:.4g}); the model does not apply at such large deadrise")
    return coeff


def mlm_force(t, V, deadrise_deg, rho: float = RHO_WATER, chine_half_width=None):
    """MLM (Korobkin 2004) vertical force per unit span on a wedge at constant speed (N/m).

    F = C_MLM(beta) rho V^3 t, C_MLM from integrating :func:`mlm_pressure` over its positive
    part (closed form in :func:`force_coefficient`). Korobkin (2004) reports the MLM force
    within a few per cent of the similarity solution for moderate deadrise; below Wagner's
    force for every angle. Zero for t <= 0.
    """
    t = np.asarray(t, dtype=float)
    _check_chine(wagner_half_width(t, V, deadrise_deg), chine_half_width)
    return _mlm_coefficient(deadrise_deg) * rho * V ** 3 * np.where(t > 0, t, 0.0)


#: Similarity solution of constant-speed wedge entry (Dobrovol'skaya 1969), as tabulated by
#: Zhao & Faltinsen (1993) J. Fluid Mech. 246, 593-612 (Table 1/2): deadrise (deg) ->
#: {"cp_max": max of p / (rho V^2 / 2), "z_max_Vt": z of the pressure maximum / (V t),
#: "force": F / (rho V^3 t)}.
#:
#: Deliberately EMPTY: no copy of the table could be found with the search tools available
#: when this module was written, and no number here may be invented. Fill rows from the paper
#: (or Faltinsen 2005, Table 8.x) with their page/table cited next to them; until then
#: :func:`similarity_force` raises and :func:`mlm_force` is the closest derived reference.
SIMILARITY_TABLE: dict[float, dict[str, float]] = {}


def _similarity_coefficient(deadrise_deg, table=None) -> float:
    """Interpolated similarity force coefficient F / (rho V^3 t).

    Interpolation: piecewise linear in beta of the ratio to Wagner,
    C_sim(beta) / C_Wagner(beta) (smooth, O(1), -> 1 as beta -> 0), between tabulated angles;
    no extrapolation: ValueError outside [min, max] of the tabulated angles.
    """
    table = SIMILARITY_TABLE if table is None else table
    rows = sorted((float(b), r["force"]) for b, r in table.items() if "force" in r)
    beta = float(deadrise_deg)
    if not rows:
        raise ValueError(
            "similarity_force: no similarity-solution force coefficients are tabulated "
            "(cosim.validation.references.SIMILARITY_TABLE is empty: the Zhao & Faltinsen (1993) table "
            "could not be verified; see docs/references.md); use model='mlm' or pass table=")
    angles = np.array([r[0] for r in rows])
    if not angles[0] <= beta <= angles[-1]:
        raise ValueError(
            f"similarity_force: deadrise {beta} deg is outside the tabulated range "
            f"[{angles[0]}, {angles[-1]}] deg; no extrapolation")
    ratio = np.array([r[1] / force_coefficient(r[0], "wagner") for r in rows])
    return float(np.interp(beta, angles, ratio) * force_coefficient(beta, "wagner"))


def similarity_force(t, V, deadrise_deg, rho: float = RHO_WATER, table=None,
                     chine_half_width=None):
    """Similarity-solution vertical force per unit span on a wedge at constant speed (N/m).

    F = C_sim(beta) rho V^3 t with C_sim from ``table`` (default :data:`SIMILARITY_TABLE`,
    rows deadrise_deg -> {"force": F / (rho V^3 t), ...}), interpolated as stated in
    :func:`_similarity_coefficient` (linear in beta of C_sim / C_Wagner); ValueError for angles
    outside the tabulated range, or when nothing is tabulated.
    """
    t = np.asarray(t, dtype=float)
    coeff = _similarity_coefficient(deadrise_deg, table)
    _check_chine(wagner_half_width(t, V, deadrise_deg), chine_half_width)
    return coeff * rho * V ** 3 * np.where(t > 0, t, 0.0)


def force_coefficient(deadrise_deg, model: str = "similarity", table=None) -> float:
    """Vertical force coefficient F / (rho V^3 t) of constant-speed wedge entry, 2D.

    - ``"wagner"``: pi^3 / (4 tan^2 beta) (Wagner 1932, :func:`wagner_force`);
    - ``"mlm"``: modified Logvinovich model, closed form in :func:`_mlm_coefficient`
      (Korobkin 2004);
    - ``"similarity"``: tabulated similarity solution (:func:`similarity_force`).
    """
    if model == "wagner":
        return float(np.pi ** 3 / (4.0 * np.tan(_beta(deadrise_deg)) ** 2))
    if model == "mlm":
        return _mlm_coefficient(deadrise_deg)
    if model == "similarity":
        return _similarity_coefficient(deadrise_deg, table)
    raise ValueError(f"force_coefficient: unknown model {model!r}; "
                     "expected 'similarity', 'wagner' or 'mlm'")


# ---------------------------------------------------------------------------------------------
# Wedge falling freely into water (the body decelerates)
# ---------------------------------------------------------------------------------------------

@functools.lru_cache(maxsize=1)
def _theta_rule() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gauss-Legendre on (0, pi/2), 2000 nodes: their cosines, sines and weights (built on first
    use: 0.7 s, kept out of the module's import)."""
    theta, weight = np.polynomial.legendre.leggauss(2000)
    theta = 0.25 * np.pi * (theta + 1.0)
    return np.cos(theta), np.sin(theta), 0.25 * np.pi * weight


def mlm_force_decelerating(h, hdot, hddot, deadrise_deg, rho: float = RHO_WATER) -> float:
    """MLM vertical force per unit span on a wedge at penetration h > 0, speed h' and
    acceleration h'' (h downward, N/m): the integral of :func:`mlm_pressure`'s pressure with its
    h'' term kept, over its positive part, F = 2 c int_0^1 max(p, 0) dxi, c = kappa h. With
    xi = sin(theta), p / rho dxi = [kappa h'^2 + (h'' h B - h'^2 / 2) cos(theta)
    - h'^2 cos^2(beta) sin^2(theta) / (2 cos(theta))] dtheta, B = kappa cos(theta) +
    (pi / 2) sin(theta) - 1 (f - h = h (pi xi / 2 - 1) on a wedge); Gauss-Legendre in theta.
    At h'' = 0 it is :func:`mlm_force` (C_MLM rho V^3 t with h = V t)."""
    if h <= 0.0:
        return 0.0
    beta = _beta(deadrise_deg)
    kappa = _wetting_factor(deadrise_deg)
    cos_t, sin_t, weight = _theta_rule()
    b_term = kappa * cos_t + 0.5 * np.pi * sin_t - 1.0
    q = (kappa * hdot ** 2 + (hddot * h * b_term - 0.5 * hdot ** 2) * cos_t
         - 0.5 * hdot ** 2 * np.cos(beta) ** 2 * sin_t ** 2 / cos_t)
    return float(2.0 * kappa * h * rho * np.sum(weight * np.maximum(q, 0.0)))


def free_fall_wedge(t_end, mass, speed, deadrise_deg, chine_half_width, model: str = "mlm",
                    rho: float = RHO_WATER, g: float = GRAVITY, n_steps: int = 1000) -> dict:
    """A rigid wedge of `mass` (kg/m) entering still water at `speed` (m/s, downward, keel at
    the surface at t = 0) and then moving freely under gravity and the water's force: m h'' =
    m g - F - rho g h^2 / tan(beta), h the penetration (downward), integrated by RK4 in n_steps
    to t_end or to chine wetting (c = kappa h = chine_half_width), whichever comes first. The
    last term is the buoyancy of the wedge's volume below the undisturbed level (the pile-up's
    hydrostatics left out), which the gravity-free models do not carry: 5 % of the force at
    the trimaran keel's chine wetting (V^2 / (g b) = 3), 14 % at the wedge drop's (0.4), and
    1.7 % / 6.8 % of the impulse by then (docs/references.md 3.4).

    - ``"wagner"``: von Karman's momentum balance with Wagner's wetting (Wagner 1932; e.g.
      Faltinsen 2005, ch. 8): F = d(m_a h')/dt, m_a = rho pi c^2 / 2, so h'' = (m g - rho g
      h^2 / tan(beta) - rho pi c c' h') / (m + m_a). Without gravity h' = m V / (m + m_a)
      exactly.
    - ``"mlm"``: Korobkin's (2004) modified Logvinovich pressure with its h'' term
      (:func:`mlm_force_decelerating`), h'' solved from the implicit balance at every stage
      (F grows with h'': one root). MLM is Korobkin's; carrying it to a decelerating wedge by its
      own pressure formula is this function's step.

    Returns arrays t, h, speed, acceleration (h'', downward), force (the water's, buoyancy
    included), and t_chine (nan when the chine is not wetted by t_end)."""
    if model not in ("mlm", "wagner"):
        raise ValueError(f"free_fall_wedge: unknown model {model!r}; expected 'mlm' or 'wagner'")
    if mass <= 0.0 or speed <= 0.0 or chine_half_width <= 0.0:
        raise ValueError("free_fall_wedge: mass, speed and chine_half_width must be positive")
    kappa = _wetting_factor(deadrise_deg)
    tan_beta = np.tan(_beta(deadrise_deg))

    def accel(h, v):
        if h <= 0.0:
            return g
        weight = mass * g - rho * g * h * h / tan_beta     # less the buoyancy
        if model == "wagner":
            c = kappa * h
            return (weight - rho * np.pi * c * kappa * v * v) / (mass + 0.5 * rho * np.pi * c * c)

        def balance(a):
            return mass * a - weight + mlm_force_decelerating(h, v, a, deadrise_deg, rho)
        if balance(g) <= 0.0:
            return g
        lo = -1.0
        while balance(lo) > 0.0:
            lo *= 4.0
        return brentq(balance, lo, g, xtol=1e-12, rtol=1e-12)

    def rk4(h0, v0, a0, step):
        k2v = v0 + 0.5 * step * a0
        k2a = accel(h0 + 0.5 * step * v0, k2v)
        k3v = v0 + 0.5 * step * k2a
        k3a = accel(h0 + 0.5 * step * k2v, k3v)
        k4v = v0 + step * k3a
        k4a = accel(h0 + step * k3v, k4v)
        return (h0 + step / 6.0 * (v0 + 2 * k2v + 2 * k3v + k4v),
                v0 + step / 6.0 * (a0 + 2 * k2a + 2 * k3a + k4a))

    dt = float(t_end) / n_steps
    h_chine = chine_half_width / kappa
    t, h, v = [0.0], [0.0], [float(speed)]
    a = [accel(0.0, speed)]
    t_chine = np.nan
    for _ in range(n_steps):
        h0, v0 = h[-1], v[-1]
        h1, v1 = rk4(h0, v0, a[-1], dt)
        if h1 > h_chine:
            # the step that wets the chine: shortened (secant on its length) to land on it
            lo, hi, h_lo, h_hi = 0.0, dt, h0, h1
            for _ in range(30):
                part = lo + (hi - lo) * (h_chine - h_lo) / (h_hi - h_lo)
                hp, vp = rk4(h0, v0, a[-1], part)
                if abs(hp - h_chine) < 1e-15 * max(h_chine, 1.0):
                    break
                if hp < h_chine:
                    lo, h_lo = part, hp
                else:
                    hi, h_hi = part, hp
            t_chine = t[-1] + part
            t.append(t_chine)
            h.append(hp)
            v.append(vp)
            a.append(accel(hp, vp))
            break
        t.append(t[-1] + dt)
        h.append(h1)
        v.append(v1)
        a.append(accel(h1, v1))
    t, h, v, a = (np.array(x) for x in (t, h, v, a))
    return {"t": t, "h": h, "speed": v, "acceleration": a, "force": mass * (g - a),
            "t_chine": t_chine}  # force: the water's, buoyancy included


# ---------------------------------------------------------------------------------------------
# Convergence studies
# ---------------------------------------------------------------------------------------------

def richardson(values, spacings) -> dict:
    """Richardson extrapolation of a three-level convergence study.

    Levels are sorted by spacing, h1 < h2 < h3 (fine to coarse), f_i = f(h_i), and
    f(h) = f0 + C h^p assumed. Observed order p from (f3 - f2)/(f2 - f1) =
    (h3^p - h2^p)/(h2^p - h1^p), which for a constant ratio r = h2/h1 = h3/h2 is
    p = log((f3 - f2)/(f2 - f1)) / log(r); otherwise solved for p numerically (brentq).
    extrapolated f0 = f1 + (f1 - f2) / (r21^p - 1), r21 = h2/h1;
    error_estimate = |f0 - f1| (estimated error of the finest level).
    Source: Richardson (1911); Roache (1998) Verification and Validation in Computational
    Science and Engineering, ch. 5.

    ValueError for oscillatory convergence ((f3 - f2)/(f2 - f1) < 0), for no change between
    levels (order undefined), and for divergence (p <= 0).
    """
    f = np.asarray(values, dtype=float).ravel()
    h = np.asarray(spacings, dtype=float).ravel()
    if f.size != 3 or h.size != 3:
        raise ValueError("richardson: needs exactly three values and three spacings")
    if np.any(h <= 0) or len(np.unique(h)) != 3:
        raise ValueError("richardson: spacings must be positive and distinct")
    order = np.argsort(h)
    f1, f2, f3 = f[order]
    h1, h2, h3 = h[order]
    d21, d32 = f2 - f1, f3 - f2
    if d21 == 0.0 or d32 == 0.0:
        raise ValueError("richardson: two levels give the same value; the order is undefined "
                         "(converged to rounding, or not in the asymptotic range)")
    R = d32 / d21
    if R < 0:
        raise ValueError(f"richardson: oscillatory convergence ((f3 - f2)/(f2 - f1) = {R:.4g} "
                         "< 0); Richardson extrapolation does not apply")
    r21, r32 = h2 / h1, h3 / h2
    if np.isclose(r21, r32, rtol=1e-12, atol=0.0):
        p = np.log(R) / np.log(r21)
    else:
        def g(q):
            if q == 0.0:  # the limit q -> 0
                return np.log(r32) / np.log(r21) - R
            return (h3 ** q - h2 ** q) / (h2 ** q - h1 ** q) - R
        lo, hi = -50.0, 50.0
        if g(lo) * g(hi) > 0:
            raise ValueError(f"richardson: no order in [{lo}, {hi}] fits ratio {R:.4g}")
        p = brentq(g, lo, hi, xtol=1e-14, rtol=1e-14, maxiter=500)
    if p <= 0:
        raise ValueError(f"richardson: divergent sequence (observed order {p:.4g} <= 0)")
    f0 = f1 + (f1 - f2) / (r21 ** p - 1.0)
    return {"order": float(p), "extrapolated": float(f0), "error_estimate": float(abs(f0 - f1))}


GCI_SAFETY_FACTOR = 1.25
"""Fs of Roache's grid convergence index for a three-grid study (Celik et al. 2008, Eq. 7)."""


def grid_convergence(values, spacings, safety_factor: float = GCI_SAFETY_FACTOR) -> dict:
    """Grid convergence of one quantity over two or more levels: Roache's GCI procedure as
    written by Celik, Ghia, Roache, Freitas, Coleman & Raad (2008), "Procedure for estimation
    and reporting of uncertainty due to discretization in CFD applications", J. Fluids Eng. 130,
    078001, on the three finest levels.

    Levels sorted fine to coarse, h1 < h2 < h3, f_i = f(h_i); eps21 = f2 - f1, eps32 = f3 - f2,
    r21 = h2/h1, r32 = h3/h2 (need not be equal).

    - convergence ratio R = eps21/eps32: oscillatory R < 0; for R > 0 monotone convergence
      when the observed order p (below) is > 0, divergent when p <= 0 (also eps32 = 0 with
      eps21 != 0); "constant" when eps21 = eps32 = 0. For r21 = r32 = r, R = r^-p, so this is
      the usual 0 < R < 1 monotone, R >= 1 divergent; for unequal ratios those bounds move
      (f = C h at r21 = 2, r32 = 1.5 has R = 1 and p = 1), and the order decides;
    - observed order p (monotone only), Celik et al. Eqs. (3)-(4):
      p = |ln|eps32/eps21| + q(p)| / ln r21, q(p) = ln((r21^p - s)/(r32^p - s)),
      s = sign(eps32/eps21) = +1. The fixed point of that iteration is the root of
      eps32/eps21 = (h3^p - h2^p)/(h2^p - h1^p), which `richardson` solves (closed form for
      r21 = r32, brentq otherwise): one solver for one equation;
    - extrapolated value, Eq. (5): f_ext = (r21^p f1 - f2)/(r21^p - 1);
    - approximate and extrapolated relative errors, Eq. (6): e_a = |(f1 - f2)/f1|,
      e_ext = |(f_ext - f1)/f_ext|;
    - fine-grid convergence index, Eq. (7): GCI_fine = Fs e_a / (r21^p - 1), Fs = 1.25
      (relative, `gci`; `gci_abs` = Fs |eps21| / (r21^p - 1), in the quantity's unit);
    - spread = (max - min)/|f1| over all levels given: the statement for a sequence that is
      not monotone (oscillatory, divergent) or has only two levels, with verdict
      "not converged"; also for more than three levels whose whole sequence is not monotone
      though the three finest are (p, f_ext and the GCI are then reported, but not trusted).

    Returns type, verdict ("converged" for a monotone sequence with an order, else "not
    converged"), R, order, extrapolated, e_a, e_ext, gci, gci_abs, spread, r21, r32, the sorted
    spacings and values, and a note. Non-finite values (a run that faulted, a quantity a run
    never reached) give type "undefined". ValueError for fewer than two levels, or spacings
    that are not positive and distinct.
    """
    f = np.asarray(values, dtype=float).ravel()
    h = np.asarray(spacings, dtype=float).ravel()
    if f.size != h.size or f.size < 2:
        raise ValueError("grid_convergence: needs values and spacings of equal length >= 2")
    if np.any(h <= 0) or len(np.unique(h)) != h.size:
        raise ValueError("grid_convergence: spacings must be positive and distinct")
    order = np.argsort(h)
    f, h = f[order], h[order]
    nan = float("nan")
    out = {"spacings": h.tolist(), "values": f.tolist(), "type": "", "verdict": "not converged",
           "R": nan, "order": nan, "extrapolated": nan, "e_a": nan, "e_ext": nan, "gci": nan,
           "gci_abs": nan, "spread": nan, "r21": float(h[1] / h[0]),
           "r32": float(h[2] / h[1]) if h.size > 2 else nan, "note": ""}
    if not np.all(np.isfinite(f)):
        out.update(type="undefined", note="a level has no finite value (a run that faulted, or a "
                                          "quantity the case does not record or the run never "
                                          "reached)")
        return out
    out["spread"] = float(np.ptp(f) / abs(f[0])) if f[0] != 0 else (0.0 if np.ptp(f) == 0
                                                                      else float("inf"))
    if f.size < 3:
        out.update(type="two levels", note="three levels are needed for an order and a GCI")
        return out
    f1, f2, f3 = (float(x) for x in f[:3])
    e21, e32 = f2 - f1, f3 - f2
    if e21 == 0.0 and e32 == 0.0:
        out.update(type="constant", verdict="converged", extrapolated=float(f1), e_a=0.0,
                   e_ext=0.0, gci=0.0, gci_abs=0.0,
                   note="the three finest levels give the same value")
        return out
    if e32 == 0.0:
        out.update(type="divergent", R=float("inf"))
        return out
    R = e21 / e32
    out["R"] = float(R)
    if R < 0:
        out["type"] = "oscillatory"
        return out
    if R == 0.0:
        out.update(type="monotone", note="the two finest levels give the same value; no order")
        return out
    try:
        rich = richardson(f[:3], h[:3])
    except ValueError as exc:  # p <= 0 (or no order in [-50, 50])
        out.update(type="divergent" if R >= 1 or "divergent" in str(exc) else "monotone",
                   note=str(exc))
        return out
    out["type"] = "monotone"
    p, f_ext = rich["order"], rich["extrapolated"]
    rp = out["r21"] ** p - 1.0
    e_a = abs(e21 / f1) if f1 != 0 else float("inf")
    out.update(verdict="converged", order=p, extrapolated=f_ext, e_a=e_a,
               e_ext=abs((f_ext - f1) / f_ext) if f_ext != 0 else float("inf"),
               gci=safety_factor * e_a / rp, gci_abs=safety_factor * abs(e21) / rp)
    steps = np.diff(f)
    if f.size > 3 and not (np.all(steps > 0) or np.all(steps < 0)):
        out.update(verdict="not converged",
                   note="the three finest levels converge monotonically, the whole sequence "
                        "does not (a coarser level breaks it): outside the asymptotic range")
    return out


def observed_order(errors, spacings) -> float:
    """Observed order of convergence: least-squares slope of log|e| against log h.

    errors e_i (against an exact or reference solution) at spacings h_i, at least two
    levels, all e_i != 0 and h_i > 0: fits log|e| = log C + p log h, returns p.
    """
    e = np.abs(np.asarray(errors, dtype=float).ravel())
    h = np.asarray(spacings, dtype=float).ravel()
    if e.size != h.size or e.size < 2:
        raise ValueError("observed_order: needs errors and spacings of equal length >= 2")
    if np.any(h <= 0) or np.any(e == 0) or not np.all(np.isfinite(e)):
        raise ValueError("observed_order: spacings must be > 0 and errors finite and non-zero")
    if np.ptp(np.log(h)) == 0:
        raise ValueError("observed_order: spacings must not all be equal")
    slope, _ = np.polyfit(np.log(h), np.log(e), 1)
    return float(slope)
