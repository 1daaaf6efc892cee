"""The scene report: what `build_scene` would create, without allocating the fluid.

`describe_scene` gives, as plain data, the components, degrees of freedom, modes, particle
estimates, the expected time step, the cost and checkpoint estimates and the outputs the run
will write (`cosim check`, `cosim check --json`); `format_scene` prints it. A rigid scene names
no arch model; a fluid-only scene no coupling.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from cosim.config import CaseConfig, fluid_scheme
from cosim.hull import CaseHull
from cosim.registry import structures
from cosim.scene import body_centreline, check_geometry, structure_row
from cosim.symmetry import half_tank
from fluid_mps.schemes import describe, stage_of
from fluid_mps.stages import FreeSurface


def _water_area(cfg: CaseConfig) -> float:
    tank = cfg.tank
    return tank.width * tank.water_depth + sum(b.width * b.height for b in tank.water)


def describe_scene(cfg: CaseConfig) -> dict[str, Any]:
    """The scene a case would build, as plain data (printed by `cosim check`).

    The body and its structure are built as `cosim run` builds them (cosim.scene.build_body:
    whatever the run would refuse is refused here, with the same message); the fluid is not.
    The structure's part is its registry entry's report of the built structure (cosim/registry.py)
    and the datasets of its state() rows; the hull section file is read once."""
    hull = CaseHull(cfg)
    scene: dict[str, Any] = {"case": cfg.case.name, "source": cfg.source,
                             "end_time": cfg.case.end_time, "components": []}
    outputs = ["time", "timing/wall"]
    body, sensors = check_geometry(cfg, hull)  # builds the structure and sensors as `cosim run`
    if cfg.fluid is not None:
        f, tank = cfg.fluid, cfg.tank
        half = 0.5 if f.symmetry else 1.0   # the half domain: one side wall, half the floor
        n_fluid = round(half * _water_area(cfg) / f.spacing ** 2)
        layers = 1 + f.n_dummy_layers
        n_wall = round(((2 - half) * tank.height + half * tank.width) / f.spacing) * layers
        scene["components"].append("fluid")
        column = max([tank.water_depth] + [b.height for b in tank.water])
        u_scale = math.sqrt(2 * cfg.case.gravity * column)
        if cfg.body is not None:
            u_scale = max(u_scale, abs(cfg.body.initial_velocity))
        scene["fluid"] = {
            "solver": f.solver, "scheme": f.scheme, "stages": describe(fluid_scheme(f)),
            "free_surface": stage_of(fluid_scheme(f), FreeSurface).condition, "spacing": f.spacing,
            "particles_estimate": {"fluid": n_fluid, "tank_wall_and_dummy": n_wall},
            "dt_max": f.dt_max, "cfl": f.cfl,
            "expected_dt": min(f.dt_max, f.cfl * f.spacing / u_scale) if u_scale > 0 else f.dt_max,
            "symmetry": f.symmetry,
        }
        outputs += ["fluid/cg_iterations", "fluid/max_speed", "fluid/leaked"]
        if cfg.output.front:
            outputs.append("fluid/front")
        if sensors:
            scene["sensors"] = _sensors(cfg, sensors)
            if any(s["written"] for s in scene["sensors"]):
                outputs.append("sensors/pressure")
    if cfg.reference is not None:
        from cosim.validation.metrics import REFERENCE_TEXT

        scene["reference"] = {"kind": cfg.reference.kind,
                              "compares": REFERENCE_TEXT[cfg.reference.kind]}
    if cfg.structure is not None:
        s = cfg.structure
        model = structures.get(s.model)
        structure = body.structure if body is not None else None
        info = model.describe(cfg, hull, structure)
        if structure is not None:
            info["dofs"] = int(np.size(structure.displacement()))
        scene["components"].append(f"structure:{s.model}")
        scene["structure"] = {"model": s.model, "mass": s.mass, **info}
        if body is not None:  # the names of the rows Scene.step writes
            outputs += list(structure_row(structure.state(), body.arch_names, None))
            outputs += ["arch/clearance"] * bool(body.arch_names)
    if cfg.coupling is not None:
        c = cfg.coupling
        scene["components"].append(f"coupling:{c.scheme}")
        scene["coupling"] = {"scheme": c.scheme, "tolerance": c.tolerance,
                             "max_iterations": c.max_iterations,
                             "on_max_iterations": c.on_max_iterations}
        if c.scheme == "implicit":
            scene["coupling"]["acceleration"] = c.acceleration
            scene["coupling"]["expected_iterations"] = 3  # measured: docs/coupling.md
        outputs += ["coupling/iterations", "coupling/residual", "coupling/relaxation",
                    "coupling/backtracks"]
    scene["outputs"] = outputs
    scene["warnings"] = _warnings(cfg, scene)
    if "fluid" in scene:
        est = scene["fluid"]["particles_estimate"]
        calls = scene["coupling"].get("expected_iterations", 1) if "coupling" in scene else 1
        steps = cfg.case.end_time / scene["fluid"]["expected_dt"]
        per_step = (est["fluid"] + est["tank_wall_and_dummy"]) / PARTICLE_STEPS_PER_S * calls
        scene["cost_estimate"] = {"s_per_step": per_step, "steps": round(steps),
                                  "total_s": per_step * steps}
        from cosim.io.checkpoint import disk_estimate

        scene["checkpoints"] = disk_estimate(cfg, est["fluid"] + est["tank_wall_and_dummy"])
    return scene


PARTICLE_STEPS_PER_S = 4.0e5
"""Throughput of the MPS step used for cost estimates (docs/benchmarks.md: 0.40 M at 10k)."""


def _warnings(cfg: CaseConfig, scene: dict[str, Any]) -> list[str]:
    """The structure model's warnings against the expected fluid step (its registry entry)."""
    s, f = scene.get("structure"), scene.get("fluid")
    if not (s and f):
        return []
    return structures.get(cfg.structure.model).warnings(s, f["expected_dt"])


def _sensors(cfg: CaseConfig, sensors) -> list[dict]:
    """The sensors as plain data, each with `written`: False for one outside a half domain
    (fluid.symmetry models x >= x_c only; cosim.symmetry.half_tank)."""
    kept = {s.name for s in sensors}
    if cfg.fluid.symmetry:
        x_c = body_centreline(cfg)
        kept = {p[0] for p in half_tank(cfg.tank.width, [], [s.probe() for s in sensors], x_c)[3]}
    return [{**s.describe(), "written": s.name in kept} for s in sensors]


def _sensor_line(s: dict) -> str:
    """One sensor of describe_scene: its name, position in its frame and in the tank at t = 0,
    radius and the walls it averages."""
    def at(xy):
        return f"({xy[0]:.6g}, {xy[1]:.6g})"

    where = f"tank {at(s['tank_position'])} m" if s["frame"] == "tank" else \
        f"body {at(s['position'])} m = tank {at(s['tank_position'])} m at t = 0"
    walls = ", ".join(s["walls"])
    line = (f"{s['name']}: {where}, radius {s['radius']:.4g} m, the mean of "
            f"{s['wall_particles']} wall particle{'s' * (s['wall_particles'] != 1)} ({walls})")
    return line if s["written"] else line + "; not written: outside the half domain"


def format_scene(scene: dict[str, Any]) -> str:
    """Human-readable form of describe_scene's result."""
    lines = [f"case {scene['case']}  ({scene['source']})", f"  end time     {scene['end_time']:g} s",
             f"  components   {', '.join(scene['components'])}"]
    if "fluid" in scene:
        f = scene["fluid"]
        est = f["particles_estimate"]
        lines += [f"  fluid        {f['solver']}, scheme {f['scheme']} (free surface "
                  f"{f['free_surface']}), l0 = {f['spacing']:g} m",
                  f"               stages: {f['stages']}",
                  f"               ~{est['fluid']} fluid + ~{est['tank_wall_and_dummy']} tank "
                  f"wall/dummy particles",
                  f"               dt ~ {f['expected_dt']:.3g} s (CFL {f['cfl']:g}, "
                  f"dt_max {f['dt_max']:g} s)"]
    if "structure" in scene:
        s = scene["structure"]
        lines.append(f"  structure    {s['model']}, M = {s['mass']:g} kg/m, {s['dofs']} DOFs")
        lines += structures.get(s["model"]).report(s)
    if "coupling" in scene:
        c = scene["coupling"]
        acc = f", {c['acceleration']}" if "acceleration" in c else ""
        lines.append(f"  coupling     {c['scheme']}{acc}, tol {c['tolerance']:g}, "
                     f"max {c['max_iterations']} it. ({c['on_max_iterations']})")
    for i, s in enumerate(scene.get("sensors", [])):
        lines.append(f"  {'sensors' if i == 0 else '':12s} {_sensor_line(s)}")
    lines.append(f"  outputs      {', '.join(scene['outputs'])}")
    if "reference" in scene:
        r = scene["reference"]
        lines.append(f"  reference    {r['kind']}: {r['compares']}")
    if "cost_estimate" in scene:
        c = scene["cost_estimate"]
        lines.append(f"  cost         ~{c['s_per_step'] * 1e3:.3g} ms/step x {c['steps']} steps "
                     f"~ {c['total_s']:.3g} s (at {PARTICLE_STEPS_PER_S:.2g} particle-steps/s)")
    if "checkpoints" in scene:
        k = scene["checkpoints"]
        lines.append(f"  checkpoints  every {k['interval']:.4g} s ({k['per_run']} a run, the last at "
                     f"the end), ~{k['bytes_each'] / 1e6:.2g} MB each, {k['kept']} kept: "
                     f"~{k['bytes_on_disk'] / 1e6:.2g} MB on disk" if k["per_run"] else
                     "  checkpoints  none (output.checkpoint_interval = 0)")
    lines += [f"  warning      {w}" for w in scene["warnings"]]
    return "\n".join(lines)
