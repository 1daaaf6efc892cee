"""The error metric of a case against its declared reference ([reference] in the case file).

`case_metrics(cfg, results)` reads a finished (or stopped) run's results and returns plain
numbers; `error` is the one figure a convergence study plots against wall time:

- dam_break:   surge front Z = x/a against Martin & Moyce (1952), RMS after fitting one start
               delay (`front_rms_delayed`; also the raw RMS and the delay), and the RMS of Z from
               Koshizuka & Oka's (1996) MPS front of the same column (`front_rms_koshizuka_oka_mps`,
               no delay: a computed front, the converged inviscid solvers' answer);
- hydrostatic: the probe's mean over t >= t_start against rho g (H - y_probe), relative
               (`bottom_rel_error`), its spread relative to rho g H, and the largest speed;
- wedge_entry: the vertical force impulse over 0 < t <= 0.9 t_chine (Wagner) against the modified
               Logvinovich model and Wagner (`force_ratio_mlm`, `force_ratio_wagner`; error
               |ratio_mlm - 1|); also the same impulse with the still-water buoyancy removed
               (`force_ratio_mlm_no_buoyancy`: the references are gravity-free), and the
               least-squares line F = C rho V^3 (t - t_onset) over the window
               (`force_slope_ratio_mlm` = C / C_MLM, `force_onset_time` = t_onset, s);
- finest:      no closed form: peak acceleration and peak arch force, compared with the finest
               run of a study (cosim.validation.study does that).
"""

from __future__ import annotations

import math

import numpy as np

from cosim.config import CaseConfig


def _front(cfg: CaseConfig, r: dict) -> dict:
    from cosim.validation.references import front_error

    a = cfg.reference.column_width
    try:
        err = front_error(r["time"], r["fluid/front"], a)
    except ValueError as exc:  # a run too short for the experiment's window
        return {"error": math.nan, "note": str(exc)}
    out = {"front_rms_raw": err["rms_raw"], "front_rms_delayed": err["rms_delayed"],
           "front_delay": err["delay"], "error": err["rms_delayed"]}
    # the MPS front starts at T = 0; the results start after the first step, the column at
    # rest (Z = 1) before it
    t, x = r["time"], r["fluid/front"]
    if t[0] > 0.0:
        t, x = np.r_[0.0, t], np.r_[a, x]
    out["front_rms_koshizuka_oka_mps"] = front_error(t, x, a, max_delay=0.0,
                                                     series="koshizuka_oka_mps")["rms_raw"]
    return out


def _hydrostatic(cfg: CaseConfig, r: dict) -> dict:
    from cosim.validation.references import hydrostatic_error

    ref = cfg.reference
    names = [str(n) for n in r["sensors/pressure@names"]]
    k = names.index(ref.probe)
    y_probe = float(r["sensors/pressure@positions"][k][1])
    H = cfg.tank.water_depth
    if r["time"][-1] < ref.t_start:
        return {"error": math.nan, "note": f"run ended before reference.t_start = {ref.t_start} s"}
    err = hydrostatic_error(r["sensors/pressure"][:, k], r["time"], y_probe, H,
                            rho=cfg.fluid.density, g=cfg.case.gravity, t_start=ref.t_start,
                            delta=ref.delta * cfg.fluid.spacing)
    return {"bottom_mean": err["mean"], "bottom_reference": err["reference"],
            "bottom_rel_error": err["rel_error_mean"], "bottom_rel_std": err["rel_std"],
            "max_speed_run": float(np.max(r["fluid/max_speed"])),
            "error": abs(err["rel_error_mean"])}


def _wedge(cfg: CaseConfig, r: dict) -> dict:
    from cosim.hull import load_section
    from cosim.validation.references import mlm_force, wagner_force, wagner_half_width

    section = load_section(cfg.body.section)
    deadrise = section_deadrise(section)
    V = abs(cfg.structure.velocity or cfg.body.initial_velocity)
    x_min, _, x_max, _ = section.bounds()
    chine = 0.5 * (x_max - x_min)
    t, F = r["time"], r["body/force"]
    t_chine = float(np.interp(chine, wagner_half_width(np.linspace(0, 1, 2001), V, deadrise),
                              np.linspace(0, 1, 2001)))
    window = (t > 0.0) & (t <= min(t[-1], 0.9 * t_chine))
    if window.sum() < 3:
        return {"error": math.nan, "note": "no steps between keel contact and chine wetting"}
    tw = t[window]
    impulse = np.trapezoid(F[window], tw)
    ratios = {}
    for name, model in (("mlm", mlm_force), ("wagner", wagner_force)):
        ratios[name] = float(impulse / np.trapezoid(model(tw, V, deadrise), tw))
    mlm_w = np.trapezoid(mlm_force(tw, V, deadrise), tw)
    # the references are gravity-free: the still-water buoyancy rho g h^2 / tan(beta) of the
    # penetration h (from the heave; Y = 0 at the start, keel `gap` above the water) is removed
    gap = cfg.body.initial_gap if cfg.body.initial_gap >= 0 else cfg.fluid.spacing
    h = np.clip(-np.asarray(r["body/heave"], float) - gap, 0.0, None)
    buoyancy = cfg.fluid.density * cfg.case.gravity * h ** 2 / math.tan(math.radians(deadrise))
    # least-squares line F = C rho V^3 (t - t_onset) over the window (insensitive to the onset)
    slope, intercept = np.polyfit(tw, F[window], 1)
    c_mlm = mlm_force(1.0, 1.0, deadrise, rho=cfg.fluid.density)
    return {"force_ratio_mlm": ratios["mlm"], "force_ratio_wagner": ratios["wagner"],
            "force_ratio_mlm_no_buoyancy":
                float(np.trapezoid((F - buoyancy)[window], tw) / mlm_w),
            "force_slope_ratio_mlm": float(slope / (c_mlm * V ** 3)),
            "force_onset_time": float(-intercept / slope) if slope > 0 else math.nan,
            "t_chine_wagner": t_chine, "error": abs(ratios["mlm"] - 1.0)}


def section_deadrise(section) -> float:
    """Deadrise angle of a section's bottom at the keel, degrees (from its lowest segment)."""
    loop = section.outline()
    k = int(np.argmin(loop[:, 1]))
    nxt = loop[(k + 1) % len(loop)] - loop[k]
    return float(np.degrees(np.arctan2(abs(nxt[1]), abs(nxt[0]))))


def _peaks(cfg: CaseConfig, r: dict) -> dict:
    from cosim.validation.quantities import peak_signed

    out = {}
    for key, name in (("body/acceleration", "peak_acceleration"), ("arch/force", "peak_arch_force")):
        if key in r:
            out[name] = peak_signed(r[key])
    out["error"] = math.nan  # defined against the finest run of a study
    return out


METRICS = {"dam_break": _front, "hydrostatic": _hydrostatic, "wedge_entry": _wedge,
           "finest": _peaks}

#: What each reference kind compares, and the summary.json keys it writes (`cosim check`).
REFERENCE_TEXT = {
    "dam_break": "surge front against Martin & Moyce (1952), raw and after one start delay "
                 "(front_rms_raw, front_rms_delayed = error, front_delay), and against Koshizuka "
                 "& Oka's (1996) MPS front (front_rms_koshizuka_oka_mps)",
    "hydrostatic": "the probe's mean against rho g (H + delta - y) (bottom_rel_error, error = "
                   "|bottom_rel_error|, bottom_rel_std, max_speed_run)",
    "wedge_entry": "the force impulse over 0 < t <= 0.9 t_chine against MLM and Wagner "
                   "(force_ratio_mlm, error = |force_ratio_mlm - 1|, force_ratio_wagner, "
                   "force_ratio_mlm_no_buoyancy, force_slope_ratio_mlm, force_onset_time)",
    "finest": "peak acceleration and peak arch force against the finest run of a study "
              "(cosim study; a single run reports the peaks)",
    "frequency": "the FE arch frequencies against the closed form (Eq. 2.2.5), in a study "
                 "(cosim study)",
}


def case_metrics(cfg: CaseConfig, results: dict) -> dict:
    """The case's error metric from its results (read with cosim.io.output.read_results)."""
    if cfg.reference is None:
        return {"error": math.nan}
    return METRICS[cfg.reference.kind](cfg, results)


def summary_metrics(cfg: CaseConfig, results_path) -> dict:
    """The error against the case's reference for summary.json, from the run's results.h5.

    {} when there is nothing to compare: no [reference], a reference defined over a study
    ("finest", "frequency"), or no committed step. A run whose numbers defeat the metric (a
    fault's NaN) gets error NaN and a note.
    """
    from cosim.io.output import read_results

    if cfg.reference is None or cfg.reference.kind in ("finest", "frequency"):
        return {}
    results = read_results(results_path)
    if "time" not in results:
        return {}
    try:
        return case_metrics(cfg, results)
    except (ValueError, np.linalg.LinAlgError) as exc:
        return {"error": math.nan, "note": f"metric not computed: {exc}"}


# ------------------------------------------------------------------ trimaran arch loads (Table 2)

ARCH_CONTACT_THRESHOLD = 10.0
"""N/m: |arch force| above which the arches count as wet (about 2 % of the paper's first-peak
mean arch load, 161.7 N / 0.3 m = 539 N/m). The first step above it is the arch contact time."""


def arch_contact_time(time, arch_force, threshold: float = ARCH_CONTACT_THRESHOLD) -> float:
    """Time of the first step whose |arch force| (N/m) exceeds `threshold`; nan if none does."""
    t = np.asarray(time, dtype=float)
    f = np.asarray(arch_force, dtype=float)
    hit = np.flatnonzero(np.abs(f) > threshold)
    return float(t[hit[0]]) if len(hit) else math.nan


def arch_touch_time(time, clearance) -> float:
    """Time of the first step at which the water touches the arches: the clearance (the
    smallest fluid-to-arch-wall-particle distance less l0, `arch/clearance`) is <= 0; nan if
    never. The arch force starts earlier (arch_contact_time), since the pressure reaches a wall
    row once fluid enters its Laplacian radius."""
    t = np.asarray(time, dtype=float)
    c = np.asarray(clearance, dtype=float)
    hit = np.flatnonzero(c <= 0.0)
    return float(t[hit[0]]) if len(hit) else math.nan


def first_positive_lobe(time, arch_force, t_contact: float,
                        threshold: float = ARCH_CONTACT_THRESHOLD) -> tuple[int, int]:
    """Index range [i0, i1] of the first positive load peak from t_contact on: the first run of
    consecutive steps whose force exceeds `threshold` (N/m).

    Both ends are threshold crossings rather than zero crossings: a rigid arch reads tiny
    positive forces (1e-3 N/m) for several steps before the water reaches it (a fluid particle
    entering the Laplacian radius of its wall particles), which would stretch a zero-to-zero lobe
    by a quarter and lower its mean. Raises ValueError when the force never exceeds the
    threshold from t_contact on.
    """
    t = np.asarray(time, dtype=float)
    f = np.asarray(arch_force, dtype=float)
    above = np.flatnonzero((t >= t_contact) & (f > threshold))
    if not len(above):
        raise ValueError(f"no arch force above {threshold:g} N/m after t = {t_contact:g} s")
    i0 = i1 = int(above[0])
    while i1 + 1 < len(f) and f[i1 + 1] > threshold:
        i1 += 1
    return i0, i1


def _time_mean(t: np.ndarray, f: np.ndarray) -> float:
    """Time average of f over [t[0], t[-1]] (trapezoidal); the value itself for one sample."""
    if len(t) < 2 or t[-1] <= t[0]:
        return float(f[0]) if len(f) else math.nan
    return float(np.trapezoid(f, t) / (t[-1] - t[0]))


def arch_load_table(time, arch_force, t_contact: float | None = None, t_end: float = 0.4,
                    span_length: float = 0.3,
                    threshold: float = ARCH_CONTACT_THRESHOLD) -> dict:
    """The two load figures of the paper's Table 2, from a 2D arch-force history (N/m).

    first_peak_mean: time average of the arch force over its first positive lobe
                     (first_positive_lobe: above `threshold`, closed by the linearly
                     interpolated threshold crossings at both ends), N/m;
    contact_mean:    time average from the arch contact time t_contact to t_end (the paper:
                     "from touching water to 0.4 s"), N/m;
    first_peak_impulse: integral of the force over that lobe, N s/m (less sensitive to where
                     the lobe ends than its mean);
    *_model:         the means times span_length (m): the load on the paper's 0.3 m model, N,
                     the unit of Table 2;
    also t_contact, the lobe's start and end times, and the peak force and its time.
    t_contact defaults to arch_contact_time(time, arch_force, threshold). The contact mean
    needs the run to reach t_end (within one step), else it is nan with a note.
    """
    t = np.asarray(time, dtype=float)
    f = np.asarray(arch_force, dtype=float)
    if t_contact is None:
        t_contact = arch_contact_time(t, f, threshold)
    out: dict = {"t_contact": float(t_contact)}
    if not math.isfinite(t_contact):
        out.update(first_peak_mean=math.nan, contact_mean=math.nan, first_peak_mean_model=math.nan,
                   contact_mean_model=math.nan, note="the arches never touched the water")
        return out
    i0, i1 = first_positive_lobe(t, f, t_contact, threshold)
    k = i0 + int(np.argmax(f[i0:i1 + 1]))
    out.update(peak=float(f[k]), t_peak=float(t[k]))
    # the lobe runs between the threshold crossings, interpolated linearly between the steps
    tl, fl = t[i0:i1 + 1], f[i0:i1 + 1]
    if i0 > 0:
        ta = t[i0 - 1] + (t[i0] - t[i0 - 1]) * (threshold - f[i0 - 1]) / (f[i0] - f[i0 - 1])
        tl, fl = np.concatenate([[ta], tl]), np.concatenate([[threshold], fl])
    if i1 + 1 < len(f):
        tb = t[i1] + (t[i1 + 1] - t[i1]) * (f[i1] - threshold) / (f[i1] - f[i1 + 1])
        tl, fl = np.concatenate([tl, [tb]]), np.concatenate([fl, [threshold]])
    out["lobe_start"], out["lobe_end"] = float(tl[0]), float(tl[-1])
    out["first_peak_mean"] = _time_mean(tl, fl)
    out["first_peak_impulse"] = float(np.trapezoid(fl, tl)) if len(tl) > 1 else 0.0
    window = (t >= t_contact) & (t <= t_end + 1e-12)
    dt_last = t[-1] - t[-2] if len(t) > 1 else 0.0
    if t[-1] < t_end - max(dt_last, 1e-12) or window.sum() < 1:
        out["contact_mean"] = math.nan
        out["note"] = f"run ends at t = {t[-1]:.4g} s, before t_end = {t_end:g} s"
    else:
        out["contact_mean"] = _time_mean(t[window], f[window])
    out["first_peak_mean_model"] = out["first_peak_mean"] * span_length
    out["contact_mean_model"] = out["contact_mean"] * span_length
    return out
