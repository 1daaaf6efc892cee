"""Grid convergence (issue 17): Roache's GCI as written by Celik et al. (2008), the named
quantities of a run, and `cosim study --quantity` writing convergence.csv."""

import csv
import math

import numpy as np
import pytest

from cosim.cli import main
from cosim.config import ConfigError, load_case
from cosim.validation.quantities import evaluate, resolve
from cosim.validation.references import grid_convergence


def celik_fixed_point(f, h, iterations=200):
    """Celik et al. (2008) Eqs. (3)-(4) literally: p = |ln|e32/e21| + q(p)| / ln r21,
    q(p) = ln((r21^p - s)/(r32^p - s)), s = sign(e32/e21); f, h fine to coarse."""
    r21, r32 = h[1] / h[0], h[2] / h[1]
    e21, e32 = f[1] - f[0], f[2] - f[1]
    s = math.copysign(1.0, e32 / e21)
    p = 1.0
    for _ in range(iterations):
        p = abs(math.log(abs(e32 / e21)) + math.log((r21 ** p - s) / (r32 ** p - s))) / math.log(r21)
    return p


def test_gci_recovers_order_and_limit_of_a_power_law_with_nonuniform_ratios():
    f0, C, p = 3.25, -40.0, 2.0
    h = np.array([0.031, 0.02, 0.013, 0.01])      # coarse to fine: r = 1.3, 1.538, 1.55
    f = f0 + C * h ** p
    out = grid_convergence(f, h)
    assert out["type"] == "monotone" and out["verdict"] == "converged"
    assert out["order"] == pytest.approx(2.0, abs=1e-8)
    assert out["extrapolated"] == pytest.approx(f0, rel=1e-8, abs=0)
    assert out["r21"] == pytest.approx(1.3) and out["r32"] == pytest.approx(0.02 / 0.013)
    # GCI_fine = 1.25 |e21 / f1| / (r21^p - 1); for an exact power law |e21|/(r21^p - 1) is the
    # finest level's true error |f1 - f0|
    f1 = f0 + C * 0.01 ** 2
    assert out["gci_abs"] == pytest.approx(1.25 * abs(f1 - f0), rel=1e-7)
    assert out["gci"] == pytest.approx(1.25 * abs(f1 - f0) / abs(f1), rel=1e-7)
    assert out["spread"] == pytest.approx((f.max() - f.min()) / abs(f1), rel=1e-12)
    # the order solved by `richardson` is the fixed point of Celik's iteration
    fine = np.sort(h)[:3]
    assert out["order"] == pytest.approx(celik_fixed_point(f0 + C * fine ** p, fine), rel=1e-10)


def test_gci_reproduces_celik_et_al_worked_example():
    # Celik et al. (2008) Table 1, first column: N = 18000, 8000, 4500 cells (2D, h = N^-1/2),
    # phi = 6.063, 5.972, 5.863 -> r21 = 1.5, r32 = 1.333, p = 1.53, phi_ext = 6.1685,
    # e_a = 1.5 %, e_ext = 1.71 %, GCI_fine = 2.17 %
    h = [18000 ** -0.5, 8000 ** -0.5, 4500 ** -0.5]
    out = grid_convergence([6.063, 5.972, 5.863], h)
    assert out["r21"] == pytest.approx(1.5) and out["r32"] == pytest.approx(4 / 3)
    assert round(out["order"], 2) == 1.53
    assert round(out["extrapolated"], 4) == 6.1685
    assert round(100 * out["e_a"], 1) == 1.5
    assert round(100 * out["e_ext"], 2) == 1.71
    assert round(100 * out["gci"], 2) == 2.17
    assert out["type"] == "monotone"


def test_gci_classifies_oscillatory_and_divergent_sequences():
    h = [0.01, 0.015, 0.02]
    osc = grid_convergence([1.00, 1.10, 1.05], h)      # e21 = +0.1, e32 = -0.05: R = -2
    assert osc["type"] == "oscillatory" and osc["R"] == pytest.approx(-2.0)
    assert osc["verdict"] == "not converged"
    assert math.isnan(osc["order"]) and math.isnan(osc["gci"]) and math.isnan(osc["extrapolated"])
    assert osc["spread"] == pytest.approx(0.10)
    div = grid_convergence([1.30, 1.10, 1.00], h)      # e21 = -0.2, e32 = -0.1: R = 2
    assert div["type"] == "divergent" and div["R"] == pytest.approx(2.0)
    assert div["verdict"] == "not converged" and math.isnan(div["gci"])
    assert div["spread"] == pytest.approx(0.3 / 1.3)
    # with unequal ratios R's bounds move: f = C h at r21 = 2, r32 = 1.5 has R = 1 and p = 1
    lin = grid_convergence([0.001, 0.002, 0.003], [0.01, 0.02, 0.03])
    assert lin["R"] == pytest.approx(1.0) and lin["type"] == "monotone"
    assert lin["order"] == pytest.approx(1.0, abs=1e-10)
    assert lin["extrapolated"] == pytest.approx(0.0, abs=1e-15)
    # the levels may come in any order: sorted by spacing
    assert grid_convergence([1.05, 1.00, 1.10], [0.02, 0.01, 0.015])["R"] == pytest.approx(-2.0)


def test_gci_a_coarse_level_that_breaks_monotonicity_is_not_converged():
    h = [0.04, 0.02, 0.01, 0.005]
    f = [2.0, 1.0 + 0.02 ** 2, 1.0 + 0.01 ** 2, 1.0 + 0.005 ** 2]   # coarse -> fine
    f[0] = 0.5                                                        # below the limit
    out = grid_convergence(f, h)
    assert out["type"] == "monotone" and out["order"] == pytest.approx(2.0, abs=1e-8)
    assert out["verdict"] == "not converged" and "whole sequence" in out["note"]


def test_gci_two_levels_constant_and_undefined():
    two = grid_convergence([1.0, 1.2], [0.01, 0.02])
    assert two["type"] == "two levels" and two["spread"] == pytest.approx(0.2)
    const = grid_convergence([5.0, 5.0, 5.0], [0.01, 0.02, 0.04])
    assert const["type"] == "constant" and const["gci"] == 0.0 and const["extrapolated"] == 5.0
    assert grid_convergence([1.0, math.nan, 1.1], [0.01, 0.02, 0.04])["type"] == "undefined"
    with pytest.raises(ValueError, match="distinct"):
        grid_convergence([1.0, 1.1], [0.01, 0.01])


def _synthetic_run():
    t = np.arange(101) * 1e-3                       # 0 ... 0.1 s
    force = np.zeros_like(t)
    force[30:51] = 500.0                            # a 500 N/m plateau over 0.030 ... 0.050 s
    force[40] = 800.0                               # its peak
    force[80] = -600.0                              # a suction smaller in magnitude
    accel = 30.0 * np.sin(2 * np.pi * 10 * t)
    accel[60] = -50.0
    pressure = np.zeros((t.size, 2))
    pressure[:, 0] = 2000.0 * np.exp(-((t - 0.04) / 0.005) ** 2)
    pressure[33, 0] = 3000.0
    pressure[:, 1] = -100.0
    return {"time": t, "arch/force": force, "arch/clearance": 0.0455 - t,
            "body/acceleration": accel, "arch/deflection": -1e-3 * np.sin(np.pi * t / 0.1),
            "arch/stress": 2e6 * np.sin(np.pi * t / 0.1), "sensors/pressure": pressure,
            "sensors/pressure@names": np.array(["p1", "x9"])}


def test_quantities_of_a_synthetic_run():
    cfg = load_case("trimaran_rigid")
    r = _synthetic_run()
    q = {n: evaluate(n, cfg, r) for n in resolve(["all"], cfg, outputs=list(r))}
    assert q["peak_arch_force"] == 800.0                  # signed value of largest magnitude
    assert q["peak_heave_acceleration"] == -50.0
    assert q["arch_force_onset"] == pytest.approx(0.030)  # first step above 10 N/m
    assert q["arch_touch_time"] == pytest.approx(0.046)   # first step with clearance <= 0
    # the lobe between the interpolated 10 N/m crossings t = 0.02902 and 0.05098: the plateau
    # 500 x 0.020, two edge trapezoids (10 + 500)/2 x 0.00098, the peak's triangle 300 x 0.001
    impulse = 500 * 0.020 + 2 * 255 * 0.00098 + 300 * 0.001
    assert q["first_peak_impulse"] == pytest.approx(impulse, rel=1e-9)
    assert q["first_peak_mean"] == pytest.approx(impulse / (0.05098 - 0.02902), rel=1e-9)
    assert q["max_deflection"] == pytest.approx(-1e-3)
    assert q["max_stress"] == pytest.approx(2e6)
    # the run ends at 0.1 s: before the impact window (0.2 s) and the contact mean's 0.4 s
    assert math.isnan(q["impact_impulse"]) and math.isnan(q["contact_mean"])
    # on a run to 0.4 s: the plateau and the suction, integrated over 0-0.2 s by trapezoids
    # (each spike a triangle one step either side, both edges of the plateau 250 x 1 ms), and
    # averaged from the onset 0.030 s on (the rising edge before it left out)
    t = np.arange(401) * 1e-3
    long = dict(r, time=t, **{"arch/force": np.concatenate([r["arch/force"], np.zeros(300)])})
    lobe = 500 * 0.020 + 300 * 0.001 - 600 * 0.001
    assert evaluate("impact_impulse", cfg, long) == pytest.approx(lobe + 2 * 250 * 0.001,
                                                                  rel=1e-9)
    assert evaluate("contact_mean", cfg, long) == pytest.approx((lobe + 250 * 0.001)
                                                                / (0.4 - 0.030), rel=1e-9)
    assert q["sensor_peak:p1"] == 3000.0
    assert "sensor_peak:x9" not in q   # not a sensor of trimaran_rigid (p1-p5)
    assert evaluate("sensor_peak:x9", cfg, r) == -100.0
    # no contact: the arch figures are nan, not an error
    dry = dict(r, **{"arch/force": np.zeros_like(r["time"]),
                     "arch/clearance": np.ones_like(r["time"])})
    for name in ("arch_force_onset", "arch_touch_time", "first_peak_mean", "first_peak_impulse"):
        assert math.isnan(evaluate(name, cfg, dry))
    # a run that ends inside the lobe: its mean and impulse are unknown, its onset is not
    short = {k: (v[:45] if k != "sensors/pressure@names" else v) for k, v in r.items()}
    assert math.isnan(evaluate("first_peak_mean", cfg, short))
    assert math.isnan(evaluate("first_peak_impulse", cfg, short))
    assert evaluate("arch_force_onset", cfg, short) == pytest.approx(0.030)
    # a dataset the run lacks
    assert math.isnan(evaluate("max_stress", cfg, {"time": r["time"]}))


def test_resolve_names_the_flag_and_the_allowed_quantities():
    cfg = load_case("trimaran_rigid")
    names = resolve(["peak_arch_force,sensor_peak:p1", "peak_arch_force", "arch_touch_time"], cfg)
    assert names == ["peak_arch_force", "sensor_peak:p1", "arch_touch_time"]
    everything = resolve(["all"], cfg)
    assert [f"sensor_peak:p{i}" for i in range(1, 6)] == everything[-5:]
    assert "max_stress" not in everything and "error" not in everything   # rigid, no [reference]
    with pytest.raises(ConfigError, match="--quantity.*unknown quantity 'peak_force'.*"
                                          "peak_arch_force"):
        resolve(["peak_force"], cfg)
    with pytest.raises(ConfigError, match="max_stress needs arch/stress"):
        resolve(["max_stress"], cfg)
    with pytest.raises(ConfigError, match="no pressure sensor 'p9'.*p1, p2, p3, p4, p5"):
        resolve(["sensor_peak:p9"], cfg)
    assert "max_stress" in resolve(["all"], load_case("trimaran_soft1"))


def test_the_dam_breaks_distance_from_koshizuka_and_okas_mps_front():
    """front_rms_koshizuka_oka_mps: a dam break's quantity only. A front that is Koshizuka &
    Oka's MPS front itself is 0 from it, one 0.1 column ahead of it ~0.1; a case without a
    dam-break reference names why it has none."""
    from cosim.validation.references import dam_break_front

    cfg = load_case("dam_break")
    a = cfg.reference.column_width
    assert "front_rms_koshizuka_oka_mps" in resolve(["all"], cfg, outputs=["fluid/front"])
    T, Z = dam_break_front("koshizuka_oka_mps")
    t = np.linspace(1e-3, 3.2, 400) / math.sqrt(2 * 9.81 / a)   # results start after step 1
    front = np.interp(t * math.sqrt(2 * 9.81 / a), T, Z) * a
    run = {"time": t, "fluid/front": front}
    assert evaluate("front_rms_koshizuka_oka_mps", cfg, run) < 1e-3
    ahead = dict(run, **{"fluid/front": front + 0.1 * a})
    # 0.1 at each of its 18 points but the first: at T = 0 the column at rest (Z = 1) is the
    # front before the run's first step, 0.002 from the series' 1.002
    expected = math.sqrt((17 * 0.1 ** 2 + 0.002 ** 2) / 18)
    assert evaluate("front_rms_koshizuka_oka_mps", cfg, ahead) == pytest.approx(expected, abs=5e-4)
    with pytest.raises(ConfigError, match="no reference.kind = .dam_break."):
        resolve(["front_rms_koshizuka_oka_mps"], load_case("wedge_drop"),
                outputs=["fluid/front"])


def test_cli_study_bad_quantity_exit_2_before_running(tmp_path, capsys):
    assert main(["study", "wedge_drop", "--spacings", "0.04,0.032", "--quantity", "peak_force",
                 "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "--quantity" in err and "peak_heave_acceleration" in err
    assert not list(tmp_path.iterdir())
    # a level whose spacing does not divide the tank: exit 2 before the first run too
    assert main(["study", "wedge_drop", "--spacings", "0.04,0.03", "--out", str(tmp_path)]) == 2
    assert "tank.width" in capsys.readouterr().err and not list(tmp_path.iterdir())


def test_cli_study_writes_the_convergence_of_each_quantity(tmp_path, capsys):
    # four coarse dam breaks (a/5 ... a/10, ratios 1.2, 1.33, 1.25) to T = 3.5: the front
    # error and the wall sensor's peak, per level, with their convergence
    spacings = [0.146 / n for n in (5, 6, 8, 10)]
    assert main(["study", "dam_break", "--spacings", ",".join(repr(s) for s in spacings),
                 "--set", "case.end_time=0.3", "--set", "output.snapshot_interval=0.0",
                 "--quantity", "error", "--quantity", "sensor_peak:impact_wall",
                 "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert "GCI_fine" in printed and "sensor_peak:impact_wall" in printed
    with open(tmp_path / "convergence.csv") as fh:
        conv = list(csv.DictReader(fh))
    assert [c["quantity"] for c in conv] == ["error", "sensor_peak:impact_wall"]
    levels = [f"fluid.spacing={s:g}" for s in spacings]
    for column in ["unit", *levels, "type", "verdict", "R", "order", "extrapolated", "gci",
                   "spread"]:
        assert column in conv[0]
    assert conv[1]["unit"] == "Pa"
    assert (tmp_path / "convergence.png").stat().st_size > 10_000
    with open(tmp_path / "study.csv") as fh:
        rows = list(csv.DictReader(fh))
    for c in conv:   # the per-level values are the study's columns
        assert [float(c[lv]) for lv in levels] == [float(r[c["quantity"]]) for r in rows]
        vals = [float(c[lv]) for lv in levels]
        assert float(c["spread"]) == pytest.approx((max(vals) - min(vals)) / abs(vals[-1]))
        R = (vals[2] - vals[3]) / (vals[1] - vals[2])   # e21 / e32, 1 the finest
        assert float(c["R"]) == pytest.approx(R)
        assert c["type"] == ("oscillatory" if R < 0 else "divergent" if R >= 1 else "monotone")
    # the surge hits the wall: an impact pressure of several rho g 2a = 2.9 kPa
    assert 5e3 < float(conv[1][levels[-1]]) < 5e4


def test_study_convergence_of_rows_names_a_faulted_level_and_uses_counts_as_1_over_n():
    from cosim.validation.study import convergence

    rows = [{"value": v, "status": s, "peak_arch_force": f} for v, s, f in
            ((0.02, "completed", 1.0), (0.015, "fault: max_speed", math.nan),
             (0.01, "completed", 1.1))]
    out = convergence(rows, "fluid.spacing", "peak_arch_force")
    assert out["type"] == "undefined" and out["unit"] == "N/m"
    assert out["note"].startswith("no value at fluid.spacing=0.015 (fault)")
    assert out["level_values"][0] == 1.0 and math.isnan(out["level_values"][1])
    # element counts refine as they grow: h = 1/n, so n = 4, 8, 16 is r = 2, 2
    counts = [{"value": n, "status": "completed", "error": 1.0 / n ** 2} for n in (4, 8, 16)]
    out = convergence(counts, "structure.n_elements", "error")
    assert out["r21"] == 2.0 and out["order"] == pytest.approx(2.0, abs=1e-12)
    assert out["extrapolated"] == pytest.approx(0.0, abs=1e-15)


def test_convergence_figure_has_a_panel_per_quantity_and_the_richardson_line():
    from cosim.validation.study import convergence, convergence_figure

    rows = [{"value": v, "status": "completed", "peak_arch_force": 1 + v ** 2,
             "first_peak_mean": (-1) ** i * v} for i, v in enumerate((0.04, 0.03, 0.02, 0.01))]
    conv = [convergence(rows, "fluid.spacing", n) for n in ("peak_arch_force", "first_peak_mean")]
    fig = convergence_figure(conv, "fluid.spacing")
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in axes] == ["peak_arch_force: monotone, p = 2",
                                               "first_peak_mean: oscillatory"]
    dashed = [ln for ln in axes[0].get_lines() if ln.get_linestyle() == "--"]
    assert dashed and dashed[0].get_ydata()[0] == pytest.approx(1.0, abs=1e-10)
    assert not [ln for ln in axes[1].get_lines() if ln.get_linestyle() == "--"]


def test_study_convergence_of_a_finest_reference_error_skips_the_finest_level():
    from cosim.validation.study import convergence

    # reference.kind = "finest": the error is the distance to the finest run, which has none
    rows = [{"value": v, "status": "completed", "error": e} for v, e in
            ((0.04, 0.16), (0.03, 0.09), (0.02, 0.04), (0.01, math.nan))]
    out = convergence(rows, "fluid.spacing", "error", finest=True)
    assert out["spacings"] == [0.02, 0.03, 0.04] and out["type"] == "monotone"
    assert out["order"] == pytest.approx(2.0, abs=1e-10)   # e = 100 h^2 on the three others
    assert out["note"].startswith("levels without the finest run")
    assert convergence(rows, "fluid.spacing", "error")["type"] == "undefined"
