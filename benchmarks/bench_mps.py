"""MPS step speed: particle-steps per second and where the time goes.

Scene: dam break (column a x 2a, a = 0.146 m, tank 4a x 4a) at a / resolution; the default
a/60 has ~9.9k particles in all (7,200 fluid). The numba kernels are compiled (or loaded from
the cache) before timing; compile time is reported apart. Phases: predict (predictor, wall
motion), neighbours (cell list + CSR neighbour list), density (number densities, divergence,
surface flags), assembly (PPE source and matrix), solve (PCG), correct (pressure gradient,
corrector), shifting, rest (collisions, wall penetration, checks, bookkeeping).

    python benchmarks/bench_mps.py [--resolution 60] [--steps 300] [--warmup 50]
        [--solver multigrid|ssor]                     # one scene: JSON on stdout
    python benchmarks/bench_mps.py --scaling [--out runs/bench_mps]
        # cost per step against N (a/30, a/60, a/120, a/240: 2.6k-155k particles), both
        # pressure solvers, each run in its own process for its peak memory; prints the table
        # with the log-log slopes and writes OUT/scaling.md and OUT/scaling.json
    python benchmarks/bench_mps.py --pysph-case
        # the PySPH comparison: the dam break at a/33 to T = 3.145 as `cosim run` end to end and,
        # if PySPH is installed, its WCSPH example on 2 threads (the wall times and their ratio)
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from cosim.memory import keep_freed_memory  # noqa: E402

A, G = 0.146, 9.81


def scene(resolution: int, **opts):
    from fluid_mps.builder import build_tank_scene
    from fluid_mps.options import MPSOptions
    return build_tank_scene(MPSOptions(spacing=A / resolution, **opts), 4 * A, 4 * A,
                            [(0.0, 0.0, A, 2 * A)])


def _rss_mb() -> tuple[float, float]:
    """(resident, peak resident) memory of this process, MB."""
    import resource
    with open("/proc/self/statm") as fh:
        pages = int(fh.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20, \
        resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def bench(resolution: int, steps: int, warmup: int, solver: str | None = None, **opts) -> dict:
    if solver is not None:
        from fluid_mps.schemes import scheme
        opts["scheme"] = scheme(settings={"pressure_solve": {"solver": solver}})
    t0 = time.perf_counter()
    f = scene(10, **opts)
    f.advance(f.stable_dt(), None)
    compile_s = time.perf_counter() - t0
    rss0, _ = _rss_mb()
    f = scene(resolution, **opts)
    for _ in range(warmup):
        f.advance(f.stable_dt(), None)
    for k in f.timings:
        f.timings[k] = 0.0
    iters = []
    t0 = time.perf_counter()
    for _ in range(steps):
        f.advance(f.stable_dt(), None)
        iters.append(f.stats.cg_iterations)
    wall = time.perf_counter() - t0
    _, peak = _rss_mb()
    phases = {k: round(1e3 * v / steps, 3) for k, v in f.timings.items()}
    return {"resolution": resolution, "solver": solver or "default",
            "n_particles": f.n_particles, "n_fluid": f.n_fluid,
            "peak_rss_mb": peak, "rss_before_scene_mb": rss0,
            "bytes_per_particle": (peak - rss0) * 2**20 / f.n_particles,
            "steps": steps, "ms_per_step": 1e3 * wall / steps,
            "particle_steps_per_s": f.n_particles * steps / wall,
            "fluid_particle_steps_per_s": f.n_fluid * steps / wall,
            "mean_cg_iterations": float(np.mean(iters)), "phases_ms_per_step": phases,
            "compile_or_cache_load_s": compile_s}


PYSPH_T = 3.145      # T = t sqrt(2 g / a) of the comparison
PYSPH_RESOLUTION = 33   # a / l0 on both sides (PySPH's default spacing is a/33.3)
# PySPH's WCSPH dam break example (Gomez-Gesteira et al. 2010): column 1 m x 2 m at
# dx = 1 / PYSPH_RESOLUTION m (about its default spacing, 0.03 m), run to T = PYSPH_T. The speed issue's figure was a/50 (dx = 0.02 m, 30.3 s with an older PySPH); PySPH
# 1.0b2 on this project's machine does not run that example finer than its default (2026-12-25:
# its time step fell to 1e-10 s by t = 0.066 s at dx = 0.02, and it stopped with a segmentation
# fault at dx = 0.025 and 0.015), so both sides run a/33.
PYSPH_CMD = ["pysph", "run", "dam_break_2d", "--openmp", "--dx", f"{1 / PYSPH_RESOLUTION:.6g}"]
PYSPH_TIMEOUT_S = 900


def pysph_case() -> dict:
    """The dam break of the PySPH comparison, a/33 to T = 3.145, as a user runs each: `cosim run
    dam_break` end to end (start-up, outputs, snapshots and checks included) and, if PySPH is
    installed, its WCSPH example on 2 OpenMP threads, one after the other. PySPH's column is
    1 + dx wide (its block starts one spacing off the wall), so its T uses that width."""
    import shutil
    import subprocess
    import tempfile

    t_end = PYSPH_T / np.sqrt(2 * G / A)
    out: dict = {"case": f"dam break a/{PYSPH_RESOLUTION} to T = {PYSPH_T}"}
    with tempfile.TemporaryDirectory() as tmp:
        cmd = ["cosim", "run", "dam_break", "--set", f"fluid.spacing={A / PYSPH_RESOLUTION!r}",
               "--set", f"case.end_time={t_end:.6f}", "--out", f"{tmp}/cosim", "--force",
               "--quiet"]
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        out["cosim_command"] = " ".join(cmd[:-4])
        out["cosim_wall_s"] = time.perf_counter() - t0
        summary = json.loads(Path(f"{tmp}/cosim/summary.json").read_text())
        out["n_particles"], out["steps"] = summary["n_particles"], summary["steps"]
        if shutil.which("pysph") is None:
            out["pysph"] = "not installed (no `pysph` command): pip install pysph, then rerun"
            return out
        width = 1.0 + 1.0 / PYSPH_RESOLUTION
        cmd = PYSPH_CMD + ["--tf", f"{PYSPH_T / np.sqrt(2 * G / width):.4f}", "-d",
                           f"{tmp}/pysph"]
        out["pysph_command"] = " ".join(cmd[:-2])
        t0 = time.perf_counter()
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, timeout=PYSPH_TIMEOUT_S,
                                  env={**os.environ, "OMP_NUM_THREADS": "2"})
        except subprocess.TimeoutExpired:
            out["pysph"] = f"did not finish in {PYSPH_TIMEOUT_S} s"
            return out
        if done.returncode != 0:
            out["pysph"] = f"failed (exit {done.returncode}): {done.stderr.strip()[-300:]}"
            return out
        out["pysph_wall_s"] = time.perf_counter() - t0
        out["ratio"] = out["cosim_wall_s"] / out["pysph_wall_s"]
    return out


SCALING = (25, 60, 130, 270)   # 2.5k, 10k, 40k, 160k particles: the speed issue's sizes


def scaling(out: Path, steps: int, warmup: int) -> list[dict]:
    """bench() at each SCALING resolution with each solver, each in a fresh process."""
    import subprocess
    rows = []
    for solver in ("multigrid", "ssor"):
        for res in SCALING:
            cmd = [sys.executable, __file__, "--resolution", str(res), "--steps", str(steps),
                   "--warmup", str(warmup), "--solver", solver]
            r = json.loads(subprocess.run(cmd, check=True, capture_output=True,
                                          text=True).stdout)
            print(f"  a/{res} {solver}: {r['n_particles']} particles, "
                  f"{r['ms_per_step']:.1f} ms a step", flush=True)
            rows.append(r)
    lines = ["| solver | a / l0 | particles | ms a step | M particle-steps/s | CG iterations "
             "| solve ms a step | peak memory MB | bytes a particle |", "|---" * 9 + "|"]
    slopes = {}
    for solver in ("multigrid", "ssor"):
        mine = [r for r in rows if r["solver"] == solver]
        n = np.array([r["n_particles"] for r in mine], float)
        ms = np.array([r["ms_per_step"] for r in mine])
        solve = np.array([r["phases_ms_per_step"].get("pressure_solve", np.nan) for r in mine])
        slopes[solver] = (float(np.polyfit(np.log(n), np.log(ms), 1)[0]),
                          float(np.polyfit(np.log(n), np.log(solve), 1)[0]))
        for r in mine:
            lines.append(f"| {solver} | {r['resolution']} | {r['n_particles']:,} | "
                         f"{r['ms_per_step']:.1f} | {r['particle_steps_per_s'] / 1e6:.3f} | "
                         f"{r['mean_cg_iterations']:.1f} | "
                         f"{r['phases_ms_per_step'].get('pressure_solve', float('nan')):.1f} | "
                         f"{r['peak_rss_mb']:.0f} | {r['bytes_per_particle']:.0f} |")
    lines.append("")
    for solver, (step, solve) in slopes.items():
        lines.append(f"log-log slope of the cost per step against N, {solver}: {step:.2f} "
                     f"(the pressure solve alone: {solve:.2f})")
    text = "\n".join(lines)
    print(text)
    out.mkdir(parents=True, exist_ok=True)
    (out / "scaling.md").write_text(text + "\n")
    (out / "scaling.json").write_text(json.dumps({"rows": rows, "slopes": slopes}, indent=1))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolution", type=int, default=60)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--warmup", type=int, default=50)
    ap.add_argument("--laplacian-radius", type=float, default=None)
    ap.add_argument("--pysph-case", action="store_true")
    ap.add_argument("--solver", choices=("multigrid", "ssor"), default=None,
                    help="the pressure solve's preconditioner (default: the stage's default)")
    ap.add_argument("--scaling", action="store_true")
    ap.add_argument("--out", default="runs/bench_mps")
    args = ap.parse_args()
    keep_freed_memory()  # as the cosim command does (cosim.memory): time what a user gets
    if args.scaling:
        scaling(Path(args.out), 20, 10)
        return
    if args.pysph_case:
        print(json.dumps(pysph_case(), indent=1))
        return
    extra = {} if args.laplacian_radius is None else {"laplacian_radius": args.laplacian_radius}
    print(json.dumps(bench(args.resolution, args.steps, args.warmup, args.solver, **extra),
                     indent=1))


if __name__ == "__main__":
    main()
