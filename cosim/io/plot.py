"""PNG figures of one or more run folders (results.h5, summary.json, particle snapshots).

`plot_runs` writes time_histories.png (one panel per quantity any run has, runs overlaid; a
run with several flexible panels adds one figure panel each for their forces, deflections and
stresses, panel/<name>/*, one line style a panel),
coupling.png (when a run has coupling/iterations) and snapshots.png (when the first run has
particle snapshots). `panels_for` says which time-history panels would be drawn.

A dam break's fluid/front is drawn as Z = x/a against T = t sqrt(2g/a) when every run that has
it carries the column width a (m) as an attribute `column_width` (or `a`) of fluid/front or of
the file root; g is the attribute `g` there, else 9.81 m/s^2. That panel overlays the Martin &
Moyce (1952) surge-front data shipped with cosim.validation.references.

Each pressure-sensor panel names the sensor and its position: x, y in m in its frame, the
attributes `frames` and `frame_positions` of sensors/pressure ("tank": the tank frame; "body": the
hull section's frame, from the centreline and the keel), or, for results without them, `positions`
(the tank frame at t = 0). Overlaid runs share a sensor's panel where they have a sensor of that
name at the same place: the same frame and position (within SAME_PLACE m) when both runs give
frames, else the same `positions`; a sensor of the same name elsewhere gets a panel of its own.

The snapshot colour scale is set so that both the hydrostatic field and the slamming pressures
can be read (`pressure_norm`). Why: a scale set by the whole fluid is set by hydrostatics; a
keel's slamming pressure sits on the body's wall particles and a few dozen fluid particles next
to them, out of thousands, above the 99.5th percentile, so it is drawn in the same saturated
colour as the tank floor (and the wall particles that carry it were drawn grey). So the scale is
linear over the bulk of the fluid (0.5th to 99.5th percentile) and, when a moving body's wall
particles and the water within 3 spacings of them reach higher pressures, a second linear slope
runs from the bulk's top to the robust peak there (the median of the five largest of those
pressures, in the snapshot where it is highest: a slam loads a handful of particles, and one
stray particle does not set the scale). The body's wall particles (the walls that move; they carry the
load on the hull) are drawn in that scale too, as squares; the tank's walls and the dummies stay
grey. The snapshot axes are limited to the box the wall and dummy particles enclose (the tank,
with the body), so that spray thrown out of it does not shrink the tank to a corner.
"""

from __future__ import annotations

import json
import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.colors import Normalize, TwoSlopeNorm  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from cosim.interfaces import GRAVITY  # noqa: E402
from cosim.io.output import read_results  # noqa: E402
from cosim.io.snapshots import read_snapshot  # noqa: E402

try:
    from fluid_mps.particles import DUMMY, FLUID, WALL
except ImportError:  # fluid_mps not importable: its documented codes
    FLUID, WALL, DUMMY = 0, 1, 2

# dataset -> (axis label, factor from the SI value to the plotted one)
QUANTITIES: dict[str, tuple[str, float]] = {
    "body/acceleration": ("body acceleration (m/s$^2$)", 1.0),
    "body/force": ("vertical water force on the body $Q_Y$ (N/m)", 1.0),
    "arch/force": ("arch force (N/m)", 1.0),
    "arch/deflection": ("arch mid-span deflection (mm)", 1e3),
    "arch/stress": ("arch mid-span stress (MPa)", 1e-6),
    "panel/*/force": ("force on each panel (N/m)", 1.0),
    "panel/*/deflection": ("each panel's mid-span deflection (mm)", 1e3),
    "panel/*/stress": ("each panel's mid-span stress (MPa)", 1e-6),
    "sensors/pressure": ("pressure {name} (kPa){where}", 1e-3),
    "fluid/front": ("surge front x (m)", 1.0),
    "fluid/cg_iterations": ("CG iterations", 1.0),
}
_SENSOR = "sensors/pressure"
SAME_PLACE = 1e-6
"""m: two runs' sensors of one name are one sensor when their positions are this close (the
positions are the numbers of the case and section files, not snapped to particles)."""
_LINE_STYLES = ("-", "--", ":", "-.")
_WIDTH_ATTRS = ("column_width", "a")
_MAX_SNAPSHOTS = 6


def panels_for(results_list: Sequence[dict[str, Any]]) -> list[str]:
    """Time-history panels for `read_results` dicts: dataset names, "sensors/pressure[p1]" per sensor."""
    panels: list[str] = []
    for key in QUANTITIES:
        if key == _SENSOR:
            panels += [f"{_SENSOR}[{panel}]" for panel in _sensor_groups(results_list)]
        elif "*" in key:  # one curve a panel, where a run has several (one: arch/* is it)
            if any(len(_panel_names(res, key)) > 1 for res in results_list):
                panels.append(key)
        elif any(_has(res, key) for res in results_list):
            panels.append(key)
    return panels


def _panel_names(res: dict[str, Any], pattern: str) -> list[str]:
    """The panels of a run that have the quantity of `pattern` ("panel/*/deflection")."""
    head, _, tail = pattern.partition("*")
    return [key[len(head):-len(tail)] for key in res
            if key.startswith(head) and key.endswith(tail) and "@" not in key
            and "/" not in key[len(head):-len(tail)] and _has(res, key)]


def plot_runs(run_dirs: Sequence[Path], out_dir: Path | None = None,
              labels: Sequence[str] | None = None,
              window: Sequence[float] | None = None,
              snapshot_times: Sequence[float] | None = None) -> list[Path]:
    """Write the figures of `run_dirs` into `out_dir` (default: first run's plots/); return paths.

    window: (x_min, x_max, y_min, y_max) in m: the snapshots show only that part of the domain
    (the hull of a 1.5 m tank, say); default: everything.
    snapshot_times: draw the snapshots nearest these times (s); default: up to 6 evenly spaced.
    """
    run_dirs = [Path(d) for d in run_dirs]
    if not run_dirs:
        raise ValueError("no run folders given")
    results, summaries = [], []
    for d in run_dirs:
        if not (d / "results.h5").is_file():
            raise FileNotFoundError(f"no results.h5 in run folder {d}")
        results.append(read_results(d / "results.h5"))
        summary = d / "summary.json"
        summaries.append(json.loads(summary.read_text()) if summary.is_file() else {})
    labels = list(labels) if labels is not None else _labels(run_dirs, results, summaries)
    if len(labels) != len(run_dirs):
        raise ValueError(f"{len(labels)} labels for {len(run_dirs)} runs")
    out_dir = Path(out_dir) if out_dir is not None else run_dirs[0] / "plots"
    out_dir.mkdir(parents=True, exist_ok=True)

    written = []
    panels = panels_for(results)
    if panels:
        written.append(_time_histories(panels, results, labels, out_dir / "time_histories.png"))
    if any(_has(res, "coupling/iterations") for res in results):
        written.append(_coupling(results, labels, out_dir / "coupling.png"))
    xdmf = _snapshot_file(run_dirs[0])
    if xdmf is not None:
        path = _snapshots(xdmf, labels[0], out_dir / "snapshots.png", window, snapshot_times)
        if path is not None:
            written.append(path)
    return written


# --- time histories -----------------------------------------------------------------------------

def _has(res: dict[str, Any], key: str) -> bool:
    return key in res and "time" in res and len(res[key]) > 0


def _sensor_names(res: dict[str, Any]) -> list[str]:
    if not _has(res, _SENSOR):
        return []
    k = int(np.prod(res[_SENSOR].shape[1:]))
    names = res.get(f"{_SENSOR}@names")
    names = [str(n) for n in np.atleast_1d(names)] if names is not None else []
    return names if len(names) == k else [f"p{i + 1}" for i in range(k)]


def _labels(run_dirs: list[Path], results: list[dict], summaries: list[dict]) -> list[str]:
    cases = [str(res.get("@case", summ.get("case", d.name)))
             for d, res, summ in zip(run_dirs, results, summaries)]
    labels = []
    for c, d in zip(cases, run_dirs):
        twins = [e for e, other in zip(run_dirs, cases) if other == c]
        if len(twins) == 1:
            labels.append(c)
            continue
        names = [e.name for e in twins]  # folder name, or the path below the twins' common folder
        root = Path(os.path.commonpath([e.resolve() for e in twins]))
        suffix = d.name if names.count(d.name) == 1 else str(d.resolve().relative_to(root))
        labels.append(f"{c} ({suffix})")
    return [f"{lab} (stopped)" if summ.get("status") == "fault" else lab
            for lab, summ in zip(labels, summaries)]


def _series(res: dict[str, Any], key: str, column: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(t, y) of a dataset, cut to the common length (a crash may leave them uneven)."""
    y = np.asarray(res[key], dtype=float)
    y = y.reshape(len(y), -1)
    if column is not None:
        y = y[:, column:column + 1]
    t = np.asarray(res["time"], dtype=float)
    n = min(len(t), len(y))
    return t[:n], y[:n]


def _attr(res: dict[str, Any], names: Sequence[str], dataset: str) -> float | None:
    for name in names:
        for key in (f"{dataset}@{name}", f"@{name}"):
            if key in res:
                return float(np.asarray(res[key]).ravel()[0])
    return None


def _draw(ax, t: np.ndarray, y: np.ndarray, color: str, label: str) -> None:
    marker = "o" if len(t) == 1 else None
    for j in range(y.shape[1]):
        ax.plot(t, y[:, j], color=color, marker=marker, lw=1.0, alpha=1.0 if j == 0 else 0.6,
                ls=("-", "--", ":", "-.")[j % 4], label=label if j == 0 else None)


def _grid(n: int, panel_height: float) -> tuple[Figure, list]:
    ncols = 1 if n <= 3 else 2
    nrows = math.ceil(n / ncols)
    fig = Figure(figsize=(6.0 * ncols, panel_height * nrows + 0.6), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax in axes[n:]:
        ax.set_visible(False)
    return fig, list(axes[:n])


def _legend(fig: Figure, axes: list) -> None:
    handles, names = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in names:
                handles.append(h)
                names.append(lab)
    if names:
        wide = max(len(n) for n in names) > 24      # long labels (the front series): two columns
        fig.legend(handles, names, loc="outside upper center",
                   ncols=min(len(names), 2 if wide else 4), fontsize="small", frameon=False)


@dataclass
class _SensorPanel:
    """One sensor panel: the sensor's name, frame (None: results without frames) and position
    there (None: not recorded), and the (run, column) pairs drawn on it."""

    name: str
    frame: str | None
    position: tuple[float, float] | None
    tank: tuple[float, float] | None
    columns: list[tuple[int, int]] = field(default_factory=list)

    def same_place(self, frame: str | None, position, tank) -> bool:
        if frame is not None and self.frame is not None:
            return frame == self.frame and _near(position, self.position)
        return _near(tank, self.tank)

    def where(self) -> str:
        if self.position is None:
            return ""
        frame = f" ({self.frame} frame)" if self.frame else ""
        return f"\nat x = {self.position[0]:.4g}, y = {self.position[1]:.4g} m{frame}"


def _near(a, b) -> bool:
    """Whether two positions are one place (unknown matches anything)."""
    return a is None or b is None or math.dist(a, b) <= SAME_PLACE


def _sensor_places(res: dict[str, Any]) -> list[tuple[str | None, Any, Any]]:
    """(frame, position in that frame, tank position at t = 0) of each sensor column of a run;
    None where the results do not say."""
    names = _sensor_names(res)

    def rows(attr: str):
        value = res.get(f"{_SENSOR}@{attr}")
        if value is None:
            return [None] * len(names)
        xy = np.asarray(value, dtype=float).reshape(len(names), -1)
        return [(float(p[0]), float(p[1])) if len(p) >= 2 and np.all(np.isfinite(p[:2]))
                else None for p in xy]

    tank = rows("positions")
    frames = res.get(f"{_SENSOR}@frames")
    if frames is None:
        return [(None, xy, xy) for xy in tank]
    return list(zip([str(f) for f in np.atleast_1d(frames)], rows("frame_positions"), tank))


def _sensor_groups(results: Sequence[dict[str, Any]]) -> dict[str, _SensorPanel]:
    """The sensor panels of overlaid runs by panel name: a sensor's name, or "name@k" (k = 2, ...)
    for the k-th place a sensor of that name has among the runs."""
    groups: list[_SensorPanel] = []
    for i, res in enumerate(results):
        for column, (name, (frame, own, tank)) in enumerate(zip(_sensor_names(res),
                                                                _sensor_places(res))):
            group = next((g for g in groups if g.name == name and g.same_place(frame, own, tank)),
                         None)
            if group is None:
                group = _SensorPanel(name, frame, own, tank)
                groups.append(group)
            elif group.position is None:  # the first run with a position places the panel
                group.frame, group.position, group.tank = frame, own, tank
            group.columns.append((i, column))
    panels: dict[str, _SensorPanel] = {}
    for g in groups:
        k = sum(other.name == g.name for other in panels.values())
        panels[g.name if k == 0 else f"{g.name}@{k + 1}"] = g
    return panels


def time_histories_figure(panels: list[str], results: list[dict], labels: list[str]) -> Figure:
    """The time-history figure: one axis a panel (panels_for), runs overlaid."""
    fig, axes = _grid(len(panels), 2.3)
    sensors = _sensor_groups(results)
    for ax, panel in zip(axes, panels):
        key, _, sensor = panel.partition("[")
        sensor = sensor[:-1]
        text, factor = QUANTITIES[key]
        xlabel = "t (s)"
        front_runs = [res for res in results if _has(res, key)]
        widths = [_attr(res, _WIDTH_ATTRS, key) for res in front_runs]
        nondim = key == "fluid/front" and all(w is not None and w > 0 for w in widths)
        for i, (res, label) in enumerate(zip(results, labels)):
            if "*" not in key and not _has(res, key):
                continue
            column = None
            if sensor:
                column = dict(sensors[sensor].columns).get(i)
                if column is None:
                    continue
            if "*" in key:  # each panel of the run, in its own line style
                for j, name in enumerate(_panel_names(res, key)):
                    t, y = _series(res, key.replace("*", name))
                    ax.plot(t, y[:, 0] * factor, color=f"C{i}", lw=1.0,
                            ls=_LINE_STYLES[j % len(_LINE_STYLES)], label=f"{label}: {name}")
                continue
            t, y = _series(res, key, column)
            if nondim:
                a = _attr(res, _WIDTH_ATTRS, key)
                g = _attr(res, ("g",), key) or GRAVITY
                t, y = t * math.sqrt(2 * g / a), y / a
            _draw(ax, t, y * (1.0 if nondim else factor), f"C{i}", label)
        if nondim:
            text, xlabel = "front $Z = x/a$", r"$T = t\sqrt{2g/a}$"
            _martin_moyce(ax)
        name, where = (sensors[sensor].name, sensors[sensor].where()) if sensor else ("", "")
        ax.set_ylabel(text.format(name=name, where=where), fontsize="small")
        if key == "fluid/cg_iterations":
            ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlabel(xlabel, fontsize="small")
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize="small")
    _legend(fig, axes)
    return fig


_FRONT_STYLES = {  # the shipped front series: experiments as markers, the computed one as a line
    "martin_moyce": dict(marker="s", color="k"),
    "martin_moyce_large": dict(marker="^", color="0.35"),
    "koshizuka_oka_experiment": dict(marker="o", color="0.55"),
    "koshizuka_oka_mps": dict(marker="", color="0.45", ls="--", lw=0.9),
}


def _martin_moyce(ax) -> None:
    """Overlay the shipped surge-front series (T, Z) on a front panel, within its time range:
    Martin & Moyce's two columns and Koshizuka & Oka's experiment as markers, Koshizuka & Oka's
    MPS as a dashed line (cosim.validation.references.DAM_BREAK_FRONTS)."""
    from cosim.validation.references import DAM_BREAK_FRONTS, dam_break_front

    runs = [float(np.nanmax(ln.get_xdata())) for ln in ax.get_lines() if len(ln.get_xdata())]
    for name, (_, label) in DAM_BREAK_FRONTS.items():
        try:
            T, Z = dam_break_front(name)
        except (FileNotFoundError, ValueError):  # an installed wheel without the source tree
            continue
        t_max = max(runs, default=float(T[-1]))   # the runs' range, before any series is drawn
        keep = T <= max(t_max, float(T[0]))
        style = {"ms": 3.0, "mfc": "none", "mew": 0.8, "ls": "none", **_FRONT_STYLES[name]}
        ax.plot(T[keep], Z[keep], label=label, **style)


def _time_histories(panels: list[str], results: list[dict], labels: list[str], path: Path) -> Path:
    time_histories_figure(panels, results, labels).savefig(path, dpi=110)
    return path


# --- coupling -----------------------------------------------------------------------------------

def _coupling(results: list[dict], labels: list[str], path: Path) -> Path:
    has_residual = any(_has(res, "coupling/residual") for res in results)
    fig, axes = _grid(2 if has_residual else 1, 2.5)
    for i, (res, label) in enumerate(zip(results, labels)):
        if _has(res, "coupling/iterations"):
            t, y = _series(res, "coupling/iterations")
            axes[0].step(t, y[:, 0], where="mid", color=f"C{i}", lw=1.0, label=label,
                         marker="o" if len(t) == 1 else None)
        if has_residual and _has(res, "coupling/residual"):
            t, y = _series(res, "coupling/residual")
            y = np.where(y > 0, y, np.nan)
            _draw(axes[1], t, y, f"C{i}", label)
    axes[0].set_ylabel("coupling iterations per step", fontsize="small")
    axes[0].yaxis.set_major_locator(MaxNLocator(integer=True))
    if has_residual:
        axes[1].set_yscale("log")
        axes[1].set_ylabel("final coupling residual (m)", fontsize="small")
    for ax in axes:
        ax.set_xlabel("t (s)", fontsize="small")
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize="small")
    _legend(fig, axes)
    fig.savefig(path, dpi=110)
    return path


# --- particle snapshots -------------------------------------------------------------------------

def _snapshot_file(run_dir: Path) -> Path | None:
    preferred = run_dir / "particles.xdmf"
    if preferred.is_file():
        return preferred
    return next(iter(sorted(run_dir.glob("*.xdmf"))), None)


def _snapshot_times(xdmf: Path) -> list[float]:
    collection = ET.parse(xdmf).getroot().find("Domain/Grid[@GridType='Collection']")
    if collection is None:
        return []
    return [float(g.find("Time").get("Value")) for g in collection.findall("Grid")]


def _pick(times: list[float], k: int) -> list[int]:
    """Up to k snapshot indices, nearest to k evenly spaced times (first and last included)."""
    t = np.asarray(times)
    wanted = np.linspace(t[0], t[-1], min(k, len(t)))
    return sorted({int(np.argmin(np.abs(t - w))) for w in wanted})


def _crop(snapshot: tuple, window: Sequence[float]) -> tuple:
    """The snapshot's particles inside window = (x_min, x_max, y_min, y_max)."""
    t, pts, fields = snapshot
    x0, x1, y0, y1 = (float(v) for v in window)
    inside = (pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0) & (pts[:, 1] <= y1)
    return t, pts[inside], {k: np.asarray(v)[inside] for k, v in fields.items()}


def _snapshots(xdmf: Path, label: str, path: Path,
               window: Sequence[float] | None = None,
               wanted: Sequence[float] | None = None) -> Path | None:
    fig = snapshots_figure(xdmf, label, window, wanted)
    if fig is None:
        return None
    fig.savefig(path, dpi=110)
    return path


_NEAR_BODY = 3.0       # spacings: fluid this close to a moving wall particle is "next to the body"
_BODY_TOP = 5          # the robust peak next to the body: the median of its 5 largest pressures
_BULK_PERCENTILES = (0.5, 99.5)


def _spacing(snapshot: tuple) -> float:
    """About one particle spacing (m), from the packing of the fluid in a snapshot."""
    _, pts, fields = snapshot
    xy = pts[fields["kind"] == FLUID, :2]
    if len(xy) < 2:
        xy = pts[:, :2]
    area = float(np.prod(np.ptp(xy, axis=0))) if len(xy) > 1 else 0.0
    return math.sqrt(area / len(xy)) if area > 0 else 0.0


def _body_walls(fields: dict) -> np.ndarray:
    """Mask of the wall particles that move (a body's wall; the tank's walls are at rest)."""
    speed = np.hypot(*np.asarray(fields["velocity"], dtype=float)[:, :2].T)
    return (fields["kind"] == WALL) & (speed > 0.0)


def _near_body_pressure(snapshot: tuple, spacing: float) -> np.ndarray:
    """Pressures (Pa) of a moving body's wall particles and of the fluid particles within
    _NEAR_BODY spacings of them (empty when no wall particle moves)."""
    from scipy.spatial import cKDTree

    _, pts, fields = snapshot
    body = _body_walls(fields)
    wet = fields["kind"] == FLUID
    if not body.any():
        return np.zeros(0)
    pressure = np.asarray(fields["pressure"], dtype=float)
    if not wet.any() or spacing <= 0:
        return pressure[body]
    dist, _ = cKDTree(pts[body, :2]).query(pts[wet, :2], distance_upper_bound=_NEAR_BODY * spacing)
    return np.concatenate([pressure[body], pressure[wet][np.isfinite(dist)]])


def pressure_norm(snaps: Sequence[tuple]) -> Normalize:
    """Colour scale of the snapshots' fluid pressure (kPa); see the module docstring.

    Linear from the 0.5th to the 99.5th percentile of all the fluid (the hydrostatic range);
    when a moving body's wall and the fluid next to it peak higher (the median of the five largest
    of those pressures, in the snapshot where that is largest), a two-slope scale: the bulk range takes the lower half of
    the colours, the bulk's top to that peak the upper half.
    """
    fluid_p = np.concatenate([np.asarray(f["pressure"], float)[f["kind"] == FLUID]
                              for _, _, f in snaps]) * 1e-3
    if fluid_p.size == 0:
        fluid_p = np.zeros(1)
    vmin, vtop = (float(v) for v in np.percentile(fluid_p, _BULK_PERCENTILES))
    if vtop <= vmin:
        vmin, vtop = vmin - 1.0, vtop + 1.0
    spacing = _spacing(snaps[0])
    peaks = [np.median(np.sort(p)[-_BODY_TOP:]) * 1e-3
             for p in (_near_body_pressure(s, spacing) for s in snaps) if p.size]
    peak = max(peaks, default=-math.inf)
    if peak > vtop + 0.25 * (vtop - vmin):
        return TwoSlopeNorm(vcenter=vtop, vmin=vmin, vmax=float(peak))
    return Normalize(vmin=vmin, vmax=vtop)


def _domain(snaps: Sequence[tuple]) -> tuple[np.ndarray, np.ndarray]:
    """(lower-left, upper-right) corner, m: the box of the wall and dummy particles (the tank and
    the body), else of all particles when a snapshot has no walls."""
    solid = [pts[fields["kind"] != FLUID, :2] for _, pts, fields in snaps]
    boxes = [p for p in solid if len(p)]
    if not boxes:
        boxes = [pts[:, :2] for _, pts, _ in snaps]
    lo = np.min([b.min(axis=0) for b in boxes], axis=0)
    hi = np.max([b.max(axis=0) for b in boxes], axis=0)
    return lo, hi


def snapshots_figure(xdmf: Path, label: str, window: Sequence[float] | None = None,
                     wanted: Sequence[float] | None = None) -> Figure | None:
    """The snapshot figure of a particles.xdmf (None when it holds no snapshot)."""
    times = _snapshot_times(xdmf)
    if not times:
        return None
    if wanted:
        picks = sorted({int(np.argmin(np.abs(np.asarray(times) - w))) for w in wanted})
    else:
        picks = _pick(times, _MAX_SNAPSHOTS)
    snaps = [read_snapshot(xdmf, i) for i in picks]
    norm = pressure_norm(snaps)  # from the whole snapshot: the body stays in view when cropped
    if window is not None:
        if len(window) != 4 or not (window[0] < window[1] and window[2] < window[3]):
            raise ValueError(f"window must be (x_min, x_max, y_min, y_max), got {window!r}")
        snaps = [_crop(s, window) for s in snaps]
        if any(len(pts) == 0 for _, pts, _ in snaps):
            raise ValueError(f"window {tuple(window)} holds no particles in some snapshot")

    n = len(snaps)
    ncols = min(n, 3)
    nrows = math.ceil(n / ncols)
    if window is not None:
        lo = np.min([pts[:, :2].min(axis=0) for _, pts, _ in snaps], axis=0)
        hi = np.max([pts[:, :2].max(axis=0) for _, pts, _ in snaps], axis=0)
    else:
        lo, hi = _domain(snaps)
    span = np.maximum(hi - lo, 1e-9)
    panel_w = 4.0
    panel_h = float(np.clip(panel_w * span[1] / span[0], 1.2, 6.0)) + 0.4
    fig = Figure(figsize=(panel_w * ncols + 1.2, panel_h * nrows + 0.5), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True, sharey=True).ravel()
    for ax in axes[n:]:
        ax.set_visible(False)
    size = _marker_size(snaps[0], panel_w * 72.0 * 0.85 / span[0])
    mappable = None
    for ax, (t, pts, fields) in zip(axes, snaps):
        kind = fields["kind"]
        body = _body_walls(fields)
        for sel, grey in ((kind == DUMMY, "0.8"), ((kind == WALL) & ~body, "0.5")):
            ax.scatter(pts[sel, 0], pts[sel, 1], s=size, c=grey, linewidths=0, marker="o")
        fluid = kind == FLUID
        free = fluid & (fields.get("free_surface", np.zeros_like(kind)) != 0)
        mappable = ax.scatter(pts[fluid, 0], pts[fluid, 1], s=size, c=fields["pressure"][fluid] * 1e-3,
                              cmap="viridis", norm=norm, linewidths=0, marker="o")
        # the moving body's wall particles carry the slamming load: coloured, edged in grey
        ax.scatter(pts[body, 0], pts[body, 1], s=size * 1.3, c=fields["pressure"][body] * 1e-3,
                   cmap="viridis", norm=norm, edgecolors="0.3", linewidths=0.3, marker="s")
        ax.scatter(pts[free, 0], pts[free, 1], s=size * 1.6, facecolors="none", edgecolors="k",
                   linewidths=0.4, marker="o")
        ax.set_aspect("equal")
        ax.set_title(f"t = {t:.4g} s", fontsize="small")
        ax.tick_params(labelsize="x-small")
    pad = 0.02 * span
    axes[0].set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    axes[0].set_ylim(lo[1] - pad[1], hi[1] + pad[1])
    for ax in axes[(nrows - 1) * ncols:n]:
        ax.set_xlabel("x (m)", fontsize="small")
    for ax in axes[::ncols]:
        ax.set_ylabel("y (m)", fontsize="small")
    two = isinstance(norm, TwoSlopeNorm)
    fig.colorbar(mappable, ax=list(axes[:n]), extend="both", shrink=0.9,
                 label="pressure (kPa)" + ("\ntwo slopes: the bulk below the middle, "
                                            "next to the body above" if two else ""))
    has_body = any(_body_walls(fields).any() for _, _, fields in snaps)
    body_key = "; squares: the body's wall" if has_body else ""
    fig.suptitle(f"{label}: particles (grey: walls, dummies{body_key}; outlined: free surface)",
                 fontsize="small")
    return fig


def _marker_size(snapshot: tuple, points_per_m: float) -> float:
    """Scatter size (pt^2) of about one particle spacing, from the first snapshot's packing."""
    spacing = _spacing(snapshot)
    return float(np.clip((0.8 * spacing * points_per_m) ** 2, 0.05, 20.0)) if spacing else 4.0
