"""Named scalar quantities of a run, for grid-convergence studies (`cosim study --quantity`).

Each quantity is a small function of a run's results (cosim.io.output.read_results: "time",
"arch/force", ...) and its case config, returning one number in its unit, or nan when the run
never reached it (no arch contact, no lobe, a run that ends inside the lobe) or has no such
dataset. `sensor_peak:<name>` is one
quantity per pressure sensor ([[output.sensors]] and the hull section's sensors, e.g. the
trimaran's p1-p5).

The arch figures reuse cosim.validation.metrics (arch_touch_time, arch_contact_time, arch_load_table); the
peaks follow case_metrics' convention: the signed value of largest magnitude.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

SENSOR_PREFIX = "sensor_peak:"


@dataclass(frozen=True)
class Quantity:
    name: str
    unit: str
    doc: str
    fn: Callable[..., float]
    needs: tuple[str, ...] = ()
    reference: str | None = None    # the [reference] it needs: "any", a kind, or None


def _has_reference(q: Quantity, cfg) -> bool:
    """Whether the case has the [reference] the quantity needs."""
    if q.reference is None:
        return True
    return cfg.reference is not None and q.reference in ("any", cfg.reference.kind)


def peak_signed(x) -> float:
    """The entry of largest magnitude, with its sign (nan for an empty or all-nan array)."""
    a = np.asarray(x, dtype=float).ravel()
    a = a[np.isfinite(a)]
    if not a.size:
        return math.nan
    return float(a[np.argmax(np.abs(a))])


def _peak_of(key: str) -> Callable[..., float]:
    def fn(cfg, r) -> float:
        return peak_signed(r[key])
    return fn


def _arch_touch(cfg, r) -> float:
    from cosim.validation.metrics import arch_touch_time

    return arch_touch_time(r["time"], r["arch/clearance"])


def _arch_onset(cfg, r) -> float:
    from cosim.validation.metrics import arch_contact_time

    return arch_contact_time(r["time"], r["arch/force"])


def _lobe(field: str) -> Callable[..., float]:
    def fn(cfg, r) -> float:
        from cosim.validation.metrics import arch_load_table

        try:
            table = arch_load_table(r["time"], r["arch/force"])
        except ValueError:  # contact, but no lobe above the threshold within the run
            return math.nan
        if table.get("lobe_end", math.nan) >= r["time"][-1]:
            return math.nan  # the run ends inside the lobe: its mean and impulse are unknown
        return float(table.get(field, math.nan))
    return fn


def _contact_mean(cfg, r) -> float:
    from cosim.validation.metrics import arch_load_table

    return float(arch_load_table(r["time"], r["arch/force"]).get("contact_mean", math.nan))


IMPACT_WINDOW = 0.2
"""s: the arches' wet period of the trimaran drop (the water leaves them by ~0.2 s), the window of
`impact_impulse` and of the modal-against-FE comparison (docs/trimaran.md)."""


def _impact_impulse(cfg, r) -> float:
    """Integral of the arch force over 0 <= t <= IMPACT_WINDOW (trapezoid over the steps); nan
    for a run that ends before it."""
    t, f = np.asarray(r["time"], dtype=float), np.asarray(r["arch/force"], dtype=float)
    if t[-1] < IMPACT_WINDOW - 1e-9:
        return math.nan
    w = (t >= 0.0) & (t <= IMPACT_WINDOW + 1e-12)
    return float(np.trapezoid(f[w], t[w]))


def _error(cfg, r) -> float:
    from cosim.validation.metrics import case_metrics

    return float(case_metrics(cfg, r).get("error", math.nan))


def _front_mps(cfg, r) -> float:
    from cosim.validation.metrics import case_metrics

    return float(case_metrics(cfg, r).get("front_rms_koshizuka_oka_mps", math.nan))


QUANTITIES: dict[str, Quantity] = {q.name: q for q in (
    Quantity("peak_heave_acceleration", "m/s^2", "body heave acceleration of largest magnitude",
             _peak_of("body/acceleration"), ("body/acceleration",)),
    Quantity("peak_arch_force", "N/m", "arch force of largest magnitude",
             _peak_of("arch/force"), ("arch/force",)),
    Quantity("arch_touch_time", "s", "first step with arch clearance <= 0 "
             "(cosim.validation.metrics.arch_touch_time)", _arch_touch, ("arch/clearance",)),
    Quantity("arch_force_onset", "s", "first step with |arch force| above 10 N/m "
             "(cosim.validation.metrics.arch_contact_time)", _arch_onset, ("arch/force",)),
    Quantity("first_peak_mean", "N/m", "mean arch force over its first positive lobe "
             "(cosim.validation.metrics.arch_load_table)", _lobe("first_peak_mean"), ("arch/force",)),
    Quantity("first_peak_impulse", "N s/m", "arch force integrated over its first positive lobe",
             _lobe("first_peak_impulse"), ("arch/force",)),
    Quantity("contact_mean", "N/m", "mean arch force from the contact to 0.4 s (the paper's Table 2, "
             "second column; cosim.validation.metrics.arch_load_table)", _contact_mean,
             ("arch/force",)),
    Quantity("impact_impulse", "N s/m", "arch force integrated over 0 <= t <= 0.2 s (the arches' "
             "wet period): an impulse that does not depend on where a spiky lobe closes",
             _impact_impulse, ("arch/force",)),
    Quantity("max_deflection", "m", "arch mid-span deflection of largest magnitude",
             _peak_of("arch/deflection"), ("arch/deflection",)),
    Quantity("max_stress", "Pa", "arch mid-span stress of largest magnitude",
             _peak_of("arch/stress"), ("arch/stress",)),
    Quantity("front_rms_koshizuka_oka_mps", "-", "dam break: RMS of Z = x/a from Koshizuka & "
             "Oka's (1996) MPS front of the same column (cosim.validation.metrics; a computed "
             "front that the inviscid solvers converge onto)", _front_mps, ("fluid/front",),
             "dam_break"),
    Quantity("error", "-", "the case's error against its [reference] (cosim.validation.metrics; a study "
             "with reference.kind = \"finest\": relative distance of the peaks to the finest run)",
             _error, reference="any"),
)}


def sensor_peak(name: str) -> Quantity:
    """The largest pressure (Pa) the sensor `name` reads over the run."""
    def fn(cfg, r) -> float:
        names = [str(n) for n in r.get("sensors/pressure@names", [])]
        if name not in names:
            return math.nan
        p = np.asarray(r["sensors/pressure"], dtype=float)[:, names.index(name)]
        p = p[np.isfinite(p)]
        return float(p.max()) if p.size else math.nan
    return Quantity(SENSOR_PREFIX + name, "Pa", f"largest pressure at sensor {name}", fn,
                    ("sensors/pressure",))


def sensor_names(cfg) -> list[str]:
    """The case's pressure sensors: [[output.sensors]], then the hull section's."""
    from cosim.hull import CaseHull

    names = [s.name for s in cfg.output.sensors]
    return names + [n for n in CaseHull(cfg).sensor_points() if n not in names]


def case_quantities(cfg, outputs: list[str] | None = None) -> list[str]:
    """The quantities the case can give: those whose datasets it records (`outputs`, default
    cosim.report.describe_scene(cfg)["outputs"]), the error where it has a [reference]."""
    if outputs is None:
        from cosim.report import describe_scene

        outputs = describe_scene(cfg)["outputs"]
    names = [n for n, q in QUANTITIES.items()
             if all(k in outputs for k in q.needs) and _has_reference(q, cfg)]
    if "sensors/pressure" in outputs:
        names += [SENSOR_PREFIX + n for n in sensor_names(cfg)]
    return names


def resolve(names: list[str], cfg, outputs: list[str] | None = None,
            flag: str = "--quantity") -> list[str]:
    """The quantity names asked for (repeated flags, commas; "all": every one the case can
    give), checked against the case (case_quantities). ConfigError naming `flag`, the reason
    and the case's quantities for an unknown name or one the case does not record."""
    from cosim.config import ConfigError

    names = [n.strip() for text in names for n in text.split(",") if n.strip()]
    if not names:
        return []
    have = case_quantities(cfg, outputs)
    out: list[str] = []
    for name in names:
        if name == "all":
            out += [n for n in have if n not in out]
            continue
        if name not in have:
            listed = ", ".join(have + ["all"])
            if name in QUANTITIES and not _has_reference(QUANTITIES[name], cfg):
                need = QUANTITIES[name].reference
                why = (f"{cfg.case.name} has no [reference], so no {name}" if need == "any" else
                       f"{name} is a {need} case's: {cfg.case.name} has no reference.kind = "
                       f"\"{need}\"")
            elif name in QUANTITIES:
                why = (f"{name} needs {', '.join(QUANTITIES[name].needs)}, which "
                       f"{cfg.case.name} does not record")
            elif name.startswith(SENSOR_PREFIX):
                why = (f"{cfg.case.name} has no pressure sensor "
                       f"{name[len(SENSOR_PREFIX):]!r} (its sensors: "
                       f"{', '.join(sensor_names(cfg)) or 'none'})")
            else:
                why = f"unknown quantity {name!r}"
            raise ConfigError(flag, f"{why}; {cfg.case.name}'s quantities: {listed}")
        if name not in out:
            out.append(name)
    return out


def get(name: str) -> Quantity:
    if name.startswith(SENSOR_PREFIX):
        return sensor_peak(name[len(SENSOR_PREFIX):])
    return QUANTITIES[name]


def evaluate(name: str, cfg, results: dict) -> float:
    """The quantity `name` of one run; nan when its datasets are absent or it is undefined."""
    q = get(name)
    if "time" not in results or not all(k in results for k in q.needs):
        return math.nan
    try:
        return float(q.fn(cfg, results))
    except (ValueError, IndexError, np.linalg.LinAlgError):
        return math.nan
