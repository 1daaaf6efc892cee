"""MPSFluid: the modified-MPS fluid participant (implements cosim.interfaces.FluidSolver).

One step (DESIGN section 3, paper section 2.1):
  1. predictor   u* = u_n + dt (g + nu lap u), r* = r_n + dt u*          (fluid only)
  2. walls       moving groups take the end-of-step positions/velocities; dummies follow
  3. neighbours  cell-linked list on r*, one list (radius re_lap) shared by all kernels
  4. PPE         n*, div u*, surface flags, source (Eq. 2.1.6-2.1.7), matrix (Eq. 2.1.9), PCG
  5. corrector   u = u* - dt/rho grad p, r = r* + dt (u - u*)               (Eq. 2.1.1, 2.1.2-1)
  6. collisions (optional), shifting, wall penetration check, NaN/velocity/CFL checks
"""

from __future__ import annotations

import os
import time as _time
from dataclasses import dataclass, field

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
from numba import njit
from scipy.spatial import cKDTree
from threadpoolctl import threadpool_limits

from cosim.interfaces import Surface, SurfaceLoad, SurfaceMotion

from . import geometry
from .errors import FluidCFLError, FluidDivergedError
from .neighbors import NeighborSearch
from .operators import (
    close_number_density,
    corrected_gradient,
    wall_normal_repulsion,
    divergence,
    gradient,
    laplacian,
    lattice_constants,
    neighbor_minimum,
    number_density,
)
from .options import MPSOptions
from .particles import DUMMY, FLUID, WALL, ParticleSet, assemble
from .pressure import (
    assemble_ppe,
    conceptual_deficit,
    density_floor,
    dirichlet_values,
    free_surface_flags,
    pcg_jacobi,
    pcg_ssor,
    ppe_rhs,
    ppe_source,
    surface_head_pressure,
    walls_without_fluid,
)
from .sensors import Probe, probe_members, probe_pressures, wall_forces
from .shifting import shift_particles
from .walls import collisions, dummy_pressure, follow_parents, wall_penetration

_BLAS_LIMIT = None


@njit(cache=True)
def _predict(x, y, u, v, lap_u, lap_v, nu, g, dt, n_fluid):
    """u* = u + dt (g + nu lap u), r* = r + dt u* (explicit predictor)."""
    for i in range(n_fluid):
        u[i] += dt * nu * lap_u[i]
        v[i] += dt * (nu * lap_v[i] - g)
        x[i] += dt * u[i]
        y[i] += dt * v[i]


@njit(cache=True)
def _correct(x, y, u, v, gx, gy, dt, rho, n_fluid):
    """u = u* - dt/rho grad p, r = r* + dt (u - u*)."""
    for i in range(n_fluid):
        du = -dt / rho * gx[i]
        dv = -dt / rho * gy[i]
        u[i] += du
        v[i] += dv
        x[i] += dt * du
        y[i] += dt * dv


def _mirror(xy: np.ndarray, plane: float) -> np.ndarray:
    """Images (2 plane - x, y) of points (plane = 0 mirrors direction vectors)."""
    out = np.array(xy, float).reshape(-1, 2).copy()
    out[:, 0] = 2.0 * plane - out[:, 0]
    return out


def _ordered_run(pts: np.ndarray, nrm: np.ndarray, spacing: float):
    """The points of a surface on one side of a symmetry line, as one run along the surface:
    where the kept points of a closed outline wrap around the array's end, start the run after
    the single gap (consecutive points more than 1.5 l0 apart)."""
    if len(pts) < 3:
        return pts, nrm
    gap = np.linalg.norm(np.roll(pts, -1, axis=0) - pts, axis=1) > 1.5 * spacing
    if gap.sum() == 1:
        k = int(np.argmax(gap)) + 1
        return np.roll(pts, -k, axis=0), np.roll(nrm, -k, axis=0)
    return pts, nrm


@njit(cache=True)
def _reflect(x, u, n_fluid, mirror_x):
    """Symmetry plane: a fluid particle that crossed x = mirror_x is its image's partner coming
    the other way; put it back on its side, x -> 2 x_m - x, u -> -u."""
    for i in range(n_fluid):
        if x[i] < mirror_x:
            x[i] = 2.0 * mirror_x - x[i]
            u[i] = -u[i]


@njit(cache=True)
def _max_speed(u, v, n):
    m = 0.0
    for i in range(n):
        s = u[i] * u[i] + v[i] * v[i]
        m = max(m, s)
    return np.sqrt(m)


@njit(cache=True)
def _first_bad(x, y, u, v, p, n, vmax):
    """Index of the first particle with a NaN/inf or a speed above vmax (-1 if none)."""
    v2 = vmax * vmax
    for i in range(n):
        s = u[i] * u[i] + v[i] * v[i]
        if not (np.isfinite(x[i]) and np.isfinite(y[i]) and np.isfinite(p[i])) or not s <= v2:
            return i
    return -1


@dataclass
class WallGroup:
    name: str
    index: int
    walls: np.ndarray                 # global particle indices of its wall particles
    moving: bool = False


@dataclass
class StepStats:
    cg_iterations: int = 0
    cg_residual: float = 0.0
    max_speed: float = 0.0
    leaked_through_walls: int = 0
    n_surface: int = 0
    max_shift: float = 0.0
    collisions: int = 0
    timings: dict = field(default_factory=dict)


class MPSFluid:
    """Modified-MPS fluid solver over a ParticleSet (build it with builder.build_tank_scene).

    Attributes: time (s), step, n_particles, n_fluid, options, particles.

    mirror_x: a symmetry plane x = mirror_x (the scene is the half x > mirror_x of a symmetric
    domain): every kernel sees each particle's mirror image as well (neighbors.py), so the half
    computes the flow of the whole; no wall stands on the plane.
    """

    def __init__(self, options: MPSOptions, particles: ParticleSet, group_names: list[str],
                 tank: tuple[float, float, float] | None = None,
                 probes: list[Probe] | None = None, mirror_x: float | None = None) -> None:
        global _BLAS_LIMIT
        if _BLAS_LIMIT is None:
            _BLAS_LIMIT = threadpool_limits(limits=1, user_api="blas")
        self.options = options
        self.time = 0.0
        self.step = 0
        self.tank = tank
        l0 = options.spacing
        self.re_grad = options.gradient_radius * l0
        self.re_lap = options.laplacian_radius * l0
        self.n0_grad, self.lam_grad = lattice_constants(self.re_grad, l0)
        self.n0_lap, self.lam_lap = lattice_constants(self.re_lap, l0)
        self.r_min = 0.1 * l0
        self.mirror_x = None if mirror_x is None else float(mirror_x)
        self._probes: list[Probe] = list(probes or [])
        self._set_particles(particles, group_names)
        self.stats = StepStats()
        self._saved = None
        self._pass_flags = None   # (surface, isolated, dirichlet) of the first pass since save()
        self._repeat = False      # the next advance re-runs the saved step
        self.timings = {k: 0.0 for k in ("predict", "neighbors", "density", "assembly", "solve",
                                         "correct", "shifting", "rest")}

    # ---- set-up ----
    def _set_particles(self, particles: ParticleSet, group_names: list[str],
                       moving: set[str] | None = None) -> None:
        P = particles
        self.particles = P
        self.n_fluid = P.n_fluid
        self.n_particles = P.n
        self.n_active = P.n_active
        self.groups: dict[str, WallGroup] = {}
        moving = moving or set()
        wall_idx = np.arange(P.n_fluid, P.n_active)
        for k, name in enumerate(group_names):
            self.groups[name] = WallGroup(name, k, wall_idx[P.group[P.n_fluid:P.n_active] == k],
                                          name in moving)
        self._offset_x = np.zeros(P.n)
        self._offset_y = np.zeros(P.n)
        d = slice(P.n_active, P.n)
        self._offset_x[d] = P.x[d] - P.x[P.parent[d]]
        self._offset_y[d] = P.y[d] - P.y[P.parent[d]]
        static = slice(P.n_fluid, P.n)
        pad = 20 * self.re_lap
        self._box = (P.x[static].min() - pad, P.y[static].min() - pad,
                     P.x[static].max() + pad, P.y[static].max() + pad)
        self._probe_members = [self._resolve_probe(pr) for pr in self._probes]
        self._search = NeighborSearch(self.re_lap, self.r_min, self._box, mirror_x=self.mirror_x)
        self._surface = np.zeros(P.n, np.bool_)
        self._n = np.zeros(P.n)

    def _resolve_probe(self, probe: Probe) -> np.ndarray:
        P = self.particles
        members = probe_members(probe, P.x[P.n_fluid:P.n_active], P.y[P.n_fluid:P.n_active])
        if len(members) == 0:
            raise ValueError(f"probes: probe {probe.name!r} at ({probe.x}, {probe.y}) has no wall "
                             f"particle within radius {probe.radius} m")
        return members + P.n_fluid

    def add_probe(self, name: str, x: float, y: float, radius: float) -> None:
        """A probe on any wall (tank or body): mean wall-particle pressure within radius."""
        if not radius > 0:
            raise ValueError(f"probes: probe {name!r} radius must be positive, got {radius!r}")
        if any(p.name == name for p in self._probes):
            raise ValueError(f"probes: duplicate probe name {name!r}")
        probe = Probe(name, float(x), float(y), float(radius))
        self._probe_members.append(self._resolve_probe(probe))
        self._probes.append(probe)

    def surfaces_from(self, surfaces: list[Surface], offset: tuple[float, float] = (0.0, 0.0),
                      symmetry_x: float | None = None) -> None:
        """Moving wall groups from structure Surfaces: one wall particle per Surface point at its
        reference position (+ offset), dummy layers behind it (opposite the normal). Fluid
        particles within 0.75 l0 of the new particles, or inside the body, are removed
        (geometry.fluid_outside).

        A body symmetric about x = symmetry_x (the surfaces together are their own mirror image)
        gets mirror-symmetric dummies: they are made for the half x > symmetry_x and mirrored
        (geometry.polyline_dummies, which picks candidates in surface order, is not itself
        mirror-symmetric). With a symmetry plane (mirror_x) the surfaces are that half and the
        dummies are made the same way, so the half domain sees exactly the full domain's walls.
        """
        o = self.options
        l0 = o.spacing
        P = self.particles
        off = np.asarray(offset, float)
        names = list(self.groups)
        moving = {g.name for g in self.groups.values() if g.moving}
        plane = self.mirror_x if self.mirror_x is not None else symmetry_x
        wall_xy = np.column_stack([P.x[P.n_fluid:P.n_active], P.y[P.n_fluid:P.n_active]])
        wall_n = np.column_stack([P.nx[P.n_fluid:P.n_active], P.ny[P.n_fluid:P.n_active]])
        wall_dl = P.dl[P.n_fluid:P.n_active]
        wall_g = P.group[P.n_fluid:P.n_active]
        dummy_xy = np.column_stack([P.x[P.n_active:], P.y[P.n_active:]])
        dummy_parent = P.parent[P.n_active:] - P.n_fluid
        fluid_xy = np.column_stack([P.x[:P.n_fluid], P.y[:P.n_fluid]])
        fluid_uv = np.column_stack([P.u[:P.n_fluid], P.v[:P.n_fluid]])
        geo = []
        for s in surfaces:
            if s.name in names:
                raise ValueError(f"wall_surfaces: duplicate surface name {s.name!r}")
            pts = np.asarray(s.points, float) + off
            nrm = np.asarray(s.normals, float)
            nrm = nrm / np.linalg.norm(nrm, axis=1)[:, None]
            if np.any(np.asarray(s.lengths) > 1.5 * l0):
                raise ValueError(f"spacing: surface {s.name!r} has panels longer than 1.5 spacing "
                                 f"({np.max(s.lengths):.4g} m > 1.5 x {l0} m); sample it finer")
            if self.mirror_x is not None and np.any(pts[:, 0] <= self.mirror_x):
                raise ValueError(f"wall_surfaces: surface {s.name!r} reaches the symmetry plane "
                                 f"x = {self.mirror_x:g} m (give only its points with x > x_m)")
            names.append(s.name)
            moving.add(s.name)
            geo.append((s, pts, nrm))
        dummies = self._surface_dummies([(pts, nrm) for _, pts, nrm in geo], wall_xy, wall_n,
                                        dummy_xy, plane)
        for (s, pts, nrm), dums in zip(geo, dummies):
            if len(wall_xy):
                d, _ = cKDTree(np.concatenate([wall_xy, dummy_xy])).query(pts)
                if np.any(d < 0.5 * l0):
                    raise ValueError(f"wall_surfaces: surface {s.name!r} overlaps another wall "
                                     f"group (a point is {d.min():.3g} m from its particles)")
            base = len(wall_xy)
            parent = geometry.nearest_parent(dums, pts) + base
            gidx = names.index(s.name)
            wall_xy = np.concatenate([wall_xy, pts])
            wall_n = np.concatenate([wall_n, nrm])
            wall_dl = np.concatenate([wall_dl, np.asarray(s.lengths, float)])
            wall_g = np.concatenate([wall_g, np.full(len(pts), gidx, np.int32)])
            dummy_xy = np.concatenate([dummy_xy, dums])
            dummy_parent = np.concatenate([dummy_parent, parent])
            if self.mirror_x is not None:
                # the whole body decides what is inside it: this half and its image
                poly = np.concatenate([pts, _mirror(pts, plane)[::-1]])
                pn = np.concatenate([nrm, _mirror(nrm, 0.0)[::-1]])
                keep = geometry.fluid_outside(fluid_xy, poly, pn,
                                              np.concatenate([dums, _mirror(dums, plane)]), l0,
                                              o.n_dummy_layers)
            else:
                keep = geometry.fluid_outside(fluid_xy, pts, nrm, dums, l0, o.n_dummy_layers)
            fluid_xy, fluid_uv = fluid_xy[keep], fluid_uv[keep]
        new = assemble(fluid_xy, wall_xy, wall_n, wall_dl, wall_g, dummy_xy, dummy_parent, fluid_uv)
        self._set_particles(new, names, moving)

    def _surface_dummies(self, geo, wall_xy, wall_n, dummy_xy, plane):
        """Dummy layers of each new surface [(points, normals)], in order (each sees the walls
        and dummies made before it). With a symmetry line `plane`: made from the points with
        x > plane against the walls of both halves, kept where x > plane + 0.3 l0 (nearer, a
        dummy and its image would be closer than the 0.6 l0 spacing rule), and, for a full
        symmetric body (no mirror_x), completed by the images, each given to the surface that
        holds the mirror of its parent."""
        o = self.options
        l0 = o.spacing
        out = []
        if plane is None:
            for pts, nrm in geo:
                all_w = np.concatenate([wall_xy, pts])
                all_n = np.concatenate([wall_n, nrm])
                dums = geometry.polyline_dummies(pts, nrm, l0, o.n_dummy_layers, all_w, all_n,
                                                 np.concatenate([wall_xy, dummy_xy, pts]))
                wall_xy, wall_n = all_w, all_n
                dummy_xy = np.concatenate([dummy_xy, dums])
                out.append(dums)
            return out
        tol = 1e-9 * l0
        for pts, nrm in geo:
            side = pts[:, 0] > plane + tol
            hp, hn = _ordered_run(pts[side], nrm[side], l0)
            if len(hp) == 0:
                out.append(np.zeros((0, 2)))
                continue
            both = np.concatenate([hp, _mirror(hp, plane)])
            both_n = np.concatenate([hn, _mirror(hn, 0.0)])
            all_w = np.concatenate([wall_xy, both])
            all_n = np.concatenate([wall_n, both_n])
            dums = geometry.polyline_dummies(hp, hn, l0, o.n_dummy_layers, all_w, all_n,
                                             np.concatenate([wall_xy, dummy_xy, both]))
            dums = dums[dums[:, 0] > plane + 0.3 * l0]
            wall_xy, wall_n = all_w, all_n
            dummy_xy = np.concatenate([dummy_xy, dums, _mirror(dums, plane)])
            out.append(dums)
        if self.mirror_x is not None:
            return out
        images = np.concatenate([_mirror(d, plane) for d in out])
        owner = np.concatenate([np.full(len(pts), k) for k, (pts, _) in enumerate(geo)])
        _, near = cKDTree(np.concatenate([pts for pts, _ in geo])).query(images)
        return [np.concatenate([out[k], images[owner[near] == k]]) for k in range(len(geo))]

    # ---- FluidSolver ----
    def stable_dt(self) -> float:
        """dt = min(dt_max, C l0 / u_max) over fluid and wall particles."""
        o = self.options
        P = self.particles
        umax = _max_speed(P.u, P.v, P.n_active)
        if umax <= 0.0:
            return o.dt_max
        return min(o.dt_max, o.cfl * o.spacing / umax)

    def _apply_motion(self, motion: SurfaceMotion | None) -> None:
        P = self.particles
        if motion is None:
            return
        for name, pos in motion.positions.items():
            g = self.groups.get(name)
            if g is None or not g.moving:
                raise ValueError(f"motion: unknown moving surface {name!r}")
            pos = np.asarray(pos, float)
            vel = np.asarray(motion.velocities[name], float)
            if pos.shape != (len(g.walls), 2) or vel.shape != pos.shape:
                raise ValueError(f"motion: surface {name!r} needs ({len(g.walls)}, 2) positions "
                                 f"and velocities, got {pos.shape} and {vel.shape}")
            P.x[g.walls], P.y[g.walls] = pos[:, 0], pos[:, 1]
            P.u[g.walls], P.v[g.walls] = vel[:, 0], vel[:, 1]
            acc = motion.accelerations.get(name)
            if acc is not None:
                acc = np.asarray(acc, float)
                P.ax[g.walls], P.ay[g.walls] = acc[:, 0], acc[:, 1]
        follow_parents(P.x, P.y, P.u, P.v, P.ax, P.ay, P.parent, self._offset_x, self._offset_y,
                       P.n_active)

    def advance(self, dt: float, motion: SurfaceMotion | None = None) -> SurfaceLoad:
        """Advance by dt with the moving walls at `motion` (end of step). Returns the loads."""
        o = self.options
        P = self.particles
        nf, na = P.n_fluid, P.n_active
        l0 = o.spacing
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a positive finite number, got {dt!r}")
        limit = self.stable_dt()
        if dt > limit * (1 + 1e-9):
            raise FluidCFLError(self.step + 1, self.time,
                                f"dt = {dt:.3e} s exceeds the CFL limit {limit:.3e} s "
                                f"(C = {o.cfl}, l0 = {l0}, u_max = "
                                f"{_max_speed(P.u, P.v, na):.4g} m/s)")
        clock = _time.perf_counter
        tm = self.timings
        t0 = clock()
        step = self.step + 1

        # 1. predictor
        if o.viscosity > 0.0:
            nl0 = self._search(P.x, P.y, na)
            lap_u = laplacian(nl0.start, nl0.nbr, nl0.r, P.u, self.re_lap, self.n0_lap,
                              self.lam_lap, nf, self._sign(nl0))
            lap_v = laplacian(nl0.start, nl0.nbr, nl0.r, P.v, self.re_lap, self.n0_lap,
                              self.lam_lap, nf)
            del nl0
        else:
            lap_u = lap_v = np.zeros(nf)
        _predict(P.x, P.y, P.u, P.v, lap_u, lap_v, o.viscosity, o.gravity, dt, nf)
        if self.mirror_x is not None:
            _reflect(P.x, P.u, nf, self.mirror_x)
        # 2. walls at the end of the step
        self._apply_motion(motion)
        t1 = clock()
        tm["predict"] += t1 - t0

        # 3. neighbours on r*
        nl = self._search(P.x, P.y, na)
        st, nb, dx, dy, r = nl.start, nl.nbr, nl.dx, nl.dy, nl.r
        sg = self._sign(nl)
        t2 = clock()
        tm["neighbors"] += t2 - t1

        # 4. PPE
        n = number_density(st, nb, r, self.re_grad, na)
        n_lap = number_density(st, nb, r, self.re_lap, na)
        div = divergence(st, nb, dx, dy, r, P.u, P.v, self.re_grad, self.n0_grad, na, sg)
        frozen = self._pass_flags if self._repeat else None
        if frozen is not None and len(frozen[0]) != na:
            frozen = None  # the active set changed since the first pass
        if frozen is None:
            surface = free_surface_flags(st, nb, dx, dy, r, n, self.n0_grad, o.surface_beta,
                                         self.re_grad, l0, nf, na)
        else:
            surface = frozen[0].copy()
        t3 = clock()
        tm["density"] += t3 - t2
        floor = density_floor(st, nb, r, surface, self.re_grad, nf, na)
        source = ppe_source(n, div, self.n0_grad, o.density, dt, floor, surface, na,
                            o.density_relaxation_time)
        if not o.wall_density_source:
            # wall rows: the velocity divergence only (their number density counts the wall's own
            # dummy layout, whose excess over n0 reads as compression when water comes near)
            source[nf:] = o.density * div[nf:] / dt
        if frozen is None:
            isolated = walls_without_fluid(st, nb, r, self.re_lap, nf, na)
        else:
            isolated = frozen[1].copy()
        if o.free_surface == "conceptual":
            n_tilde = close_number_density(st, nb, r, self.re_lap, l0, self.n0_lap, na)
            extra = conceptual_deficit(n_lap, n_tilde, na)
            dirichlet = isolated.copy()
        else:
            extra = np.zeros(na)
            dirichlet = isolated | surface
            # the original condition: wall particles with a free-surface number density are
            # surface particles too
            dirichlet[nf:] |= n[nf:] < o.surface_beta * self.n0_grad
        if frozen is not None:
            dirichlet = frozen[2].copy()
        elif o.iteration_flags == "first_pass" and self._saved is not None:
            self._pass_flags = (surface.copy(), isolated.copy(), dirichlet.copy())
        indptr, indices, data = assemble_ppe(st, nb, r, self.re_lap, na, dirichlet, extra)
        b = ppe_rhs(source, self.lam_lap, self.n0_lap, dirichlet, na)
        t4 = clock()
        tm["assembly"] += t4 - t3
        p = P.p[:na].copy()
        p[dirichlet] = 0.0
        if o.free_surface == "zero_pressure" and o.surface_head > 0.0:
            # the surface (and wet low-density wall) rows hold rho g h l0; dry walls stay at 0
            p_d = np.where(dirichlet & ~isolated, o.density * o.gravity * o.surface_head * l0, 0.0)
            dirichlet_values(st, nb, r, self.re_lap, na, dirichlet, p_d, b)
            p[dirichlet] = p_d[dirichlet]
        if o.cg_preconditioner == "ssor":
            iters, resid = pcg_ssor(indptr, indices, data, b, p, o.cg_tolerance,
                                    o.cg_max_iterations, o.ssor_omega)
        else:
            iters, resid = pcg_jacobi(indptr, indices, data, b, p, o.cg_tolerance,
                                      o.cg_max_iterations)
        t5 = clock()
        tm["solve"] += t5 - t4
        if iters < 0 or not resid <= o.cg_tolerance or not np.all(np.isfinite(p)):
            bad = int(np.argmax(~np.isfinite(p))) if not np.all(np.isfinite(p)) else -1
            raise FluidDivergedError(step, self.time + dt,
                                     f"pressure solve did not converge (iterations {iters}, "
                                     f"relative residual {resid:.3e} > {o.cg_tolerance:.1e})",
                                     self._where(bad) if bad >= 0 else "")
        P.p[:na] = p
        dummy_pressure(P.p, P.x, P.y, P.parent, P.ax, P.ay, o.density, o.gravity, na)

        # 5. corrector with the stabilised gradient (p_min; conceptual surface particles see the
        #    zero-pressure conceptual particles, so p_min <= 0 there)
        pmin = neighbor_minimum(st, nb, r, P.p, self.re_grad, nf)
        if o.free_surface == "conceptual":
            s = surface[:nf]
            pmin[s] = np.minimum(pmin[s], 0.0)
        if o.gradient == "stabilised":
            gx, gy = gradient(st, nb, dx, dy, r, P.p, pmin, self.re_grad, self.n0_grad, nf)
        else:
            gx, gy = self._corrected_gradient(st, nb, dx, dy, r, n, surface, dirichlet, pmin, sg)
        if o.pair_repulsion > 0.0 or o.pair_repulsion_pressure > 0.0:
            # short-range pair repulsion: P_s d/n0 sum_{r_ij < l0} (l0/r - 1) r_ij / r^2, zero at
            # and beyond the lattice spacing (no pre-stress, hydrostatics unchanged)
            zero = np.zeros(P.n)      # phi of every neighbour kind (dummies included)
            ref = -(o.pair_repulsion + o.pair_repulsion_pressure * np.maximum(P.p[:nf], 0.0))
            ex, ey = gradient(st, nb, dx, dy, r, zero, ref, l0, self.n0_grad, nf)
            gx += ex
            gy += ey
        _correct(P.x, P.y, P.u, P.v, gx, gy, dt, o.density, nf)
        t6 = clock()
        tm["correct"] += t6 - t5

        # 6. collisions, shifting, walls, checks
        n_coll = 0
        if o.collision_distance > 0.0:
            n_coll = collisions(st, nb, P.x, P.y, P.u, P.v, nf, o.collision_distance * l0,
                                o.collision_restitution, dt, sg, self._mx())
        max_shift = 0.0
        umax = _max_speed(P.u, P.v, nf)
        if o.shifting_mode == "lind" and nf:
            amp = o.shifting_coefficient * l0 * umax * dt
            max_shift = shift_particles(st, nb, P.x, P.y, surface, nf, self.re_grad, self.n0_grad,
                                        amp, 0.1 * l0, sg, self._mx())
        t7 = clock()
        tm["shifting"] += t7 - t6
        if self.mirror_x is not None:
            _reflect(P.x, P.u, nf, self.mirror_x)
        leaked = wall_penetration(st, nb, P.x, P.y, P.u, P.v, P.nx, P.ny, P.parent, nf, na, l0,
                                  sg)
        bad = _first_bad(P.x, P.y, P.u, P.v, P.p, na, o.max_speed)
        if bad >= 0:
            val = np.hypot(P.u[bad], P.v[bad])
            cause = ("NaN/inf in the state" if not np.isfinite(val + P.p[bad] + P.x[bad] + P.y[bad])
                     else f"velocity {val:.4g} m/s above max_speed = {o.max_speed} m/s")
            raise FluidDivergedError(step, self.time + dt, cause, self._where(bad))
        self.time += dt
        self.step = step
        self._surface[:na] = surface
        self._n[:na] = n
        self.stats = StepStats(cg_iterations=int(iters), cg_residual=float(resid),
                               max_speed=float(umax),
                               leaked_through_walls=self.stats.leaked_through_walls + int(leaked),
                               n_surface=int(surface.sum()), max_shift=float(max_shift),
                               collisions=int(n_coll))
        if self.stable_dt() < o.dt_min:
            raise FluidCFLError(step, self.time, f"the CFL step {self.stable_dt():.3e} s fell below "
                                f"dt_min = {o.dt_min:.1e} s (u_max = {umax:.4g} m/s)")
        tm["rest"] += clock() - t7
        return self.loads()

    def _sign(self, nl):
        """The neighbour list's image signs, or None without a symmetry plane (the kernels'
        plain path)."""
        return None if self.mirror_x is None else nl.sign

    def _mx(self) -> float:
        return 0.0 if self.mirror_x is None else self.mirror_x

    def _corrected_gradient(self, st, nb, dx, dy, r, n, surface, dirichlet, pmin, sg=None):
        """The `gradient="corrected"` pressure gradient (docs/stability.md):

        - C_i sum_j (p_j - p_i) r_ij w / r^2 with the kernel-gradient correction matrix C_i
          (exact for a linear pressure field on any particle arrangement);
        - dry wall particles (Dirichlet rows, or n < beta n0: the wall column at and above the
          water line) and their dummies are left out of both the sum and C_i: their p = 0 (or
          the conceptual rows' positive p above the water) is not on the hydrostatic line and,
          through C_i's off-diagonal term, pushed the corner particles sideways;
        - conceptual condition: surface rows keep the stabilised form with p^ <= 0 (their
          support is completed by the zero-pressure conceptual particles, so no correction);
          with surface_head h > 0 instead (`surface_head_pressure`), every row takes the calm
          surface particles at p = rho g h l0 in the corrected gradient, their solved pressure
          staying in the PPE: a surface particle that rises no longer sees its own solved
          pressure drop (the conceptual deficit grows) and steepen its gradient, the feedback
          that made the corrected surface rows shoot up; and a calm surface row takes the
          corrected gradient, so no p_min pre-stress slides it over the row below. Dynamic
          surface particles (solved p two heads or more from the head) keep their solved p and
          the stabilised surface row, linearly in between (docs/stability.md);
        - gradient_repulsion k adds k (p_i - p^_i) d/n0 sum_j r_ij w / r^2, the repulsive part of
          the stabilised gradient, to the fluid rows; with repulsion_wall_normal only the
          wall-normal component of r_ij counts for wall and dummy neighbours (the tangential
          one is a compressed spring against the fixed wall lattice: negative transverse
          stiffness, the first fluid column slides along the wall).
        """
        o = self.options
        P = self.particles
        nf, na = P.n_fluid, P.n_active
        skip = np.zeros(P.n, np.bool_)
        skip[nf:na] = dirichlet[nf:] | (n[nf:] < o.surface_beta * self.n0_grad)
        skip[na:] = skip[P.parent[na:]]
        p, theta = P.p, None
        if o.free_surface == "conceptual" and o.surface_head > 0.0:
            # surface particles in the gradient: at the head while calm, at their solved
            # pressure when dynamic (their solved p stays in the PPE, the loads and the outputs)
            p, theta = surface_head_pressure(P.p, surface[:nf],
                                             o.density * o.gravity * o.surface_head * o.spacing)
        gx, gy = corrected_gradient(st, nb, dx, dy, r, p, skip, self.re_grad, self.n0_grad,
                                    nf, 0.25)
        if o.gradient_repulsion > 0.0 or o.free_surface == "conceptual":
            hx, hy = gradient(st, nb, dx, dy, r, P.p, pmin, self.re_grad, self.n0_grad, nf)
            if o.gradient_repulsion > 0.0 and o.repulsion_wall_normal:
                qx, qy = wall_normal_repulsion(st, nb, dx, dy, r,
                                         o.gradient_repulsion * (P.p[:nf] - pmin),
                                         P.nx, P.ny, P.parent, self.re_grad, self.n0_grad,
                                         nf, nf, na, sg)
                gx += qx
                gy += qy
            elif o.gradient_repulsion > 0.0:
                px, py = gradient(st, nb, dx, dy, r, P.p, P.p[:nf], self.re_grad,
                                  self.n0_grad, nf)
                gx += o.gradient_repulsion * (hx - px)
                gy += o.gradient_repulsion * (hy - py)
            if o.free_surface == "conceptual":
                s = surface[:nf]
                if theta is None:
                    gx[s] = hx[s]
                    gy[s] = hy[s]
                else:   # calm: the corrected gradient with the head; dynamic: stabilised
                    gx[s] = (1.0 - theta) * gx[s] + theta * hx[s]
                    gy[s] = (1.0 - theta) * gy[s] + theta * hy[s]
        return gx, gy

    def _where(self, i: int) -> str:
        P = self.particles
        kind = {FLUID: "fluid", WALL: "wall", DUMMY: "dummy"}[int(P.kind[i])]
        return f"{kind} particle {i} at ({P.x[i]:.5g}, {P.y[i]:.5g}) m"

    def loads(self) -> SurfaceLoad:
        """Forces f_i = p_i n_in,i dl_i and pressures of each moving wall group."""
        P = self.particles
        forces, pressures = {}, {}
        for g in self.groups.values():
            if g.moving:
                w = g.walls
                pressures[g.name] = P.p[w].copy()
                forces[g.name] = wall_forces(P.p[w], P.nx[w], P.ny[w], P.dl[w])
        return SurfaceLoad(forces=forces, pressures=pressures)

    def commit(self) -> None:
        """Accept the last advance (the state already holds it; nothing to copy)."""

    def save(self) -> None:
        self._saved = (self.particles.copy_state(), self.time, self.step, self.stats,
                       self._surface.copy(), self._n.copy())
        self._pass_flags, self._repeat = None, False

    def restore(self) -> None:
        if self._saved is None:
            raise RuntimeError("restore() called before save()")
        state, self.time, self.step, self.stats, surf, n = self._saved
        self.particles.set_state(state)
        self._surface[:] = surf
        self._n[:] = n
        self._repeat = self.options.iteration_flags == "first_pass"

    # ---- outputs ----
    def front(self) -> float:
        """x of the surge front on the floor: the largest x - tank_x0 of fluid particles within
        2 l0 of the floor (tank frame), m."""
        P = self.particles
        x0 = self.tank[0] if self.tank else 0.0
        nf = P.n_fluid
        low = P.y[:nf] < 2.0 * self.options.spacing
        return float(P.x[:nf][low].max() - x0) if np.any(low) else float("nan")

    def outside_tank(self) -> int:
        """Fluid particles beyond the tank's wall-particle lines (l0/2 outside the inner faces):
        through a side wall, over its top and down the outside, or below the floor."""
        if self.tank is None:
            return 0
        x0, w, _ = self.tank
        h = 0.5 * self.options.spacing
        P = self.particles
        nf = P.n_fluid
        return int(np.sum((P.x[:nf] < x0 - h) | (P.x[:nf] > x0 + w + h) | (P.y[:nf] < -h)))

    def clearance(self, names) -> float:
        """Gap between the water and the walls of the named groups, m: the smallest distance
        from a fluid particle to one of their wall particles, less l0 (particles touching across
        a wall sit one spacing apart, so <= 0 is contact); inf when no fluid is within 10 l0.
        The pressure reaches a wall before that (a wall row is solved once fluid is within the
        Laplacian radius, 3.1 l0), so the wall feels the water about one spacing early."""
        walls = [self.groups[n].walls for n in names if n in self.groups]
        if not walls:
            return float("inf")
        P = self.particles
        w = np.concatenate(walls)
        l0 = self.options.spacing
        d, _ = cKDTree(np.column_stack([P.x[w], P.y[w]])).query(
            np.column_stack([P.x[:P.n_fluid], P.y[:P.n_fluid]]), distance_upper_bound=10 * l0)
        return float(d.min() - l0) if len(d) and np.isfinite(d.min()) else float("inf")

    def probe(self) -> dict:
        P = self.particles
        s = self.stats
        outside = self.outside_tank()
        return {
            "pressure": probe_pressures(P.p, self._probe_members),
            "probe_names": [p.name for p in self._probes],
            "cg_iterations": s.cg_iterations,
            "cg_residual": s.cg_residual,
            "n_particles": self.n_particles,
            "n_fluid": self.n_fluid,
            "max_speed": _max_speed(P.u, P.v, P.n_fluid),
            "leaked": s.leaked_through_walls + outside,
            "leaked_through_walls": s.leaked_through_walls,
            "outside_tank": outside,
            "front": self.front() if self.tank else float("nan"),
            "n_surface": s.n_surface,
            "max_pressure": float(P.p[:P.n_active].max()),
            "time": self.time,
        }

    def fields(self) -> dict[str, np.ndarray]:
        """Per-particle arrays for snapshots (copies)."""
        P = self.particles
        return {"x": P.x.copy(), "y": P.y.copy(), "u": P.u.copy(), "v": P.v.copy(),
                "p": P.p.copy(), "kind": P.kind.copy(), "free_surface": self._surface.copy(),
                "number_density": self._n.copy()}

    # ---- restart checkpoints (cosim.checkpoint) ----
    def checkpoint_state(self) -> dict:
        """Everything that carries from one step to the next: the particle state arrays (what
        save() copies; p is the warm start of the next pressure solve), clock, step counter,
        step statistics (the leak count accumulates), surface flags and number density."""
        stats = {k: v for k, v in vars(self.stats).items() if k != "timings"}
        return {"particles": self.particles.copy_state(), "time": self.time, "step": self.step,
                "stats": stats, "surface": self._surface.copy(), "n": self._n.copy()}

    def load_checkpoint_state(self, state: dict) -> None:
        """Inverse of checkpoint_state on a solver built from the same case."""
        n = len(state["particles"]["x"])
        if n != self.particles.n:
            raise ValueError(f"checkpoint: {n} particles, this scene has {self.particles.n}")
        self.particles.set_state(state["particles"])
        self.time, self.step = float(state["time"]), int(state["step"])
        self.stats = StepStats(**state["stats"])
        self._surface[:] = state["surface"]
        self._n[:] = state["n"]
        self._saved = None
        self._pass_flags, self._repeat = None, False
