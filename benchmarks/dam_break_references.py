"""The dam-break front against every shipped front series, by the one metric of the targets.

The one-scheme targets score the a/40 front against Martin & Moyce's (1952) a = 1.125 in
column. The project ships three more series of the same n^2 = 2 collapse
(cosim.validation.references.DAM_BREAK_FRONTS): Martin & Moyce's a = 2.25 in column, Koshizuka
& Oka's (1996) experiment at the dam_break case's own size (L = 0.146 m), and their MPS
simulation of it. This script scores every front it has, computed or measured, against every
series' points, with the metric of benchmarks/dam_break_validation.py (RMS of Z over the points
with Z <= 3.75, the 4a tank's window; raw, and after one fitted start delay 0 <= dT <= 0.5):

- cosim's `default` and `paper` at a/40 and a/80 (dam_break_validation.run to T = 3.2);
- PySPH's dam break example with its WCSPH and its EDAC scheme (`pysph run dam_break_2d
  --openmp --scheme S --dx 0.03`, a = 1 m: a/33), when the `pysph` command is installed (pip
  install pysph); its front is the largest x of fluid within 2 dx of the floor, measured from
  the wall face dx/2 in front of the boundary particles, in units of its column's width 1 + dx.
  (Finer spacings did not run with PySPH 1.0b2 here: WCSPH stopped with a segmentation fault at
  dx = 0.025 (t = 0.36 s) and at 0.015 (at its first step, with and without --openmp), and at
  0.02 its time step fell to 1e-10 s by t = 0.066 s.);
- the published fronts and experiments themselves, each a curve through (0, 1) and its points.

    python benchmarks/dam_break_references.py [--reuse DIR] [--output docs/benchmarks.md]

--reuse DIR keeps each computed front as DIR/NAME.json and reads it back instead of rerunning.
Writes the DAM BREAK REFERENCES section of docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np

from common import machine, write_generated
from cosim.validation.references import DAM_BREAK_FRONTS, dam_break_front
from dam_break_validation import front_rms, rms_points

T_END = 3.2                     # past the last point of every series inside the 4a window
COSIM_RUNS = [("default", 40), ("paper", 40), ("default", 80), ("paper", 80)]
PYSPH_RUNS = [("wcsph", 0.03), ("edac", 0.03)]      # (scheme, dx) with a = 1 m: a/33
PYSPH_G = 9.81


def cosim_front(scheme: str, resolution: int, reuse: Path | None) -> dict:
    """The front of dam_break_validation.run(resolution, scheme, T_END), or its saved copy."""
    from dam_break_validation import run

    saved = reuse / f"cosim_{scheme}_a{resolution}.json" if reuse else None
    if saved and saved.is_file():
        return json.loads(saved.read_text())
    r = run(resolution, scheme, T_END)
    out = {"T": r["T"], "Z": r["Z"], "wall_time_s": r["wall_time_s"], "error": r["error"],
           "label": f"cosim `{scheme}`, a/{resolution}"}
    if saved:
        saved.write_text(json.dumps(out))
    return out


def pysph_front(scheme: str, dx: float, reuse: Path | None) -> dict | None:
    """The front of PySPH's dam_break_2d with one of its schemes at spacing dx (a = 1 m), or
    None when the `pysph` command is not installed."""
    saved = reuse / f"pysph_{scheme}_dx{dx:g}.json" if reuse else None
    if saved and saved.is_file():
        return json.loads(saved.read_text())
    if shutil.which("pysph") is None:
        return None
    from pysph.solver.utils import get_files, load

    a_eff = 1.0 + dx            # its block is (1/dx + 1) particles wide, the face D/2 from the wall
    tf = T_END / np.sqrt(2 * PYSPH_G / a_eff)
    with tempfile.TemporaryDirectory() as tmp:
        cmd = ["pysph", "run", "dam_break_2d", "--openmp", "--scheme", scheme, "--dx", f"{dx:g}",
               "--tf",
               f"{tf:.4f}", "--pfreq", "50", "-d", f"{tmp}/out"]
        start = time.perf_counter()
        done = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - start
        T, Z = [], []
        for f in get_files(f"{tmp}/out", "dam_break_2d"):
            data = load(f)
            fluid = data["arrays"]["fluid"]
            face = dx / 2
            near_floor = fluid.y < face + 2 * dx
            T.append(float(data["solver_data"]["t"]) * np.sqrt(2 * PYSPH_G / a_eff))
            Z.append(float((fluid.x[near_floor].max() - face) / a_eff))
    error = None if done.returncode == 0 else f"exit {done.returncode} at T = {T[-1]:.3g}" \
        if T else f"exit {done.returncode}"
    out = {"T": T, "Z": Z, "wall_time_s": wall, "error": error,
           "label": f"PySPH {scheme.upper()}, a/{1 / dx:.0f}",
           "command": " ".join(cmd[:-2])}
    if saved:
        saved.write_text(json.dumps(out))
    return out


def series_curve(name: str) -> dict:
    """A shipped series as a front: the piecewise-linear curve through (0, 1) and its points."""
    T, Z = dam_break_front(name)
    if T[0] > 0:
        T, Z = np.r_[0.0, T], np.r_[1.0, Z]
    return {"T": T.tolist(), "Z": Z.tolist(), "error": None,
            "label": DAM_BREAK_FRONTS[name][1] + (" (computed)" if name.endswith("mps") else "")}


def score(front: dict) -> dict:
    """{series: (raw, delayed, delay)} of one front against every series' points."""
    T, Z = np.asarray(front["T"]), np.asarray(front["Z"])
    return {name: front_rms(T, Z, 4.0, name) for name in DAM_BREAK_FRONTS}


def table(fronts: list[dict]) -> list[str]:
    names = list(DAM_BREAK_FRONTS)
    head = ["front"] + [f"{DAM_BREAK_FRONTS[n][1]} ({len(rms_points(4.0, n)[0])} points)"
                        for n in names]
    rows = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for f in fronts:
        s = score(f)
        cells = [f["label"] + (f" ({f['error']})" if f.get("error") else "")]
        for n in names:
            raw, delayed, delay = s[n]
            same = f.get("series") == n
            cells.append("-" if same else f"{raw:.3f} / {delayed:.3f} ({delay:.2f})")
        rows.append("| " + " | ".join(cells) + " |")
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reuse", type=Path, default=None, help="keep / read the computed fronts here")
    ap.add_argument("--output", default="docs/benchmarks.md")
    args = ap.parse_args()
    if args.reuse:
        args.reuse.mkdir(parents=True, exist_ok=True)
    fronts = [cosim_front(s, n, args.reuse) for s, n in COSIM_RUNS]
    pysph = [pysph_front(s, dx, args.reuse) for s, dx in PYSPH_RUNS]
    missing = any(p is None for p in pysph)
    fronts += [p for p in pysph if p is not None]
    for name in DAM_BREAK_FRONTS:
        fronts.append({**series_curve(name), "series": name})
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        f"Made by `python benchmarks/dam_break_references.py` on {stamp}, {machine()}.",
        "",
        "Each cell: RMS of Z against that column's points, raw / after one fitted start delay "
        "(the delay dT, 0 <= dT <= 0.5), the metric of the one-scheme targets (raw <= 0.25, "
        "delayed <= 0.04 against the first column). A published series is scored as the "
        "piecewise-linear curve through (0, 1) and its points.",
        "",
        *table(fronts),
    ]
    if missing:
        lines += ["", "PySPH rows: not run (no `pysph` command; `pip install pysph`, then rerun)."]
    runs = [f"`{f['command']}` ({f['wall_time_s']:.0f} s)" for f in fronts
            if f.get("command")]
    if runs:
        lines += ["", "PySPH: " + "; ".join(runs) + "."]
    text = "\n".join(lines)
    print(text)
    path = write_generated(args.output, "DAM BREAK REFERENCES", text)
    print(f"\nwritten to {path}")


if __name__ == "__main__":
    main()
