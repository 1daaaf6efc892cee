"""Model name -> factory (the `type` strings of a case file pick classes here).

Each registry maps a name used in a case file ("rigid", "modal", "aitken", ...) to a factory.
Factories import their modules lazily, so a scene imports and allocates only the models it names
(a rigid scene never imports scikit-fem). Adding a model is one function plus one line here.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from cosim.config import ConfigError


class Registry:
    """A named set of factories; unknown names are a ConfigError listing the known ones."""

    def __init__(self, kind: str, key: str):
        self.kind = kind
        self.key = key
        self._factories: dict[str, Callable[..., Any]] = {}

    def register(self, name: str) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
        def add(factory: Callable[..., Any]) -> Callable[..., Any]:
            self._factories[name] = factory
            return factory
        return add

    def names(self) -> list[str]:
        return sorted(self._factories)

    def create(self, name: str, *args: Any, **kwargs: Any) -> Any:
        if name not in self._factories:
            allowed = ", ".join(f'"{n}"' for n in self.names())
            raise ConfigError(self.key, f'unknown {self.kind} "{name}"; known: {allowed}')
        return self._factories[name](*args, **kwargs)


structures = Registry("structure model", "structure.model")
fluids = Registry("fluid solver", "fluid.solver")


def arch_section(cfg):
    """The structure package's ArchSection for the case's [structure.arch] (span resolved)."""
    from structure.arch import ArchSection

    a = cfg.structure.arch
    span = resolved_span(cfg)
    arch_mass = a.density * a.thickness * span
    if cfg.structure.mass <= 2 * arch_mass:
        raise ConfigError("structure.mass", f"{cfg.structure.mass:g} kg/m is not more than the two "
                          f"arches' mass 2 rho t L = {2 * arch_mass:.4g} kg/m: the rigid part "
                          "M_R = M - 2 M_F must be > 0")
    return ArchSection(youngs_modulus=a.youngs_modulus, density=a.density,
                       thickness=a.thickness, span=span)


def resolved_span(cfg) -> float:
    """structure.arch.span, or the span of the hull section's arches when it is 0."""
    span = cfg.structure.arch.span
    section_span = None
    if cfg.body is not None:
        from cosim.hull import load_section

        try:
            section = load_section(cfg.body.section)
        except ValueError as exc:  # the hull loader names the key inside the section file
            raise ConfigError("body.section", str(exc)) from None
        if section.arch_parts():
            section_span = section.arch_span()
    if span == 0.0:
        if section_span is None:
            raise ConfigError("structure.arch.span", "no span: set it, or use a body section "
                              "with arch parts")
        return section_span
    if section_span is not None and abs(section_span - span) > 1e-9 * span:
        raise ConfigError("structure.arch.span", f"{span:g} m contradicts the hull section's arch "
                          f"span {section_span:.9g} m: set 0 to take the section's, or match it")
    return span


@structures.register("rigid")
def _rigid(cfg, surfaces, **kw):
    from structure.rigid import RigidBody

    return RigidBody(mass=cfg.structure.mass, surfaces=surfaces, gravity=cfg.case.gravity,
                     initial_velocity=cfg.body.initial_velocity if cfg.body else 0.0, **kw)


@structures.register("prescribed")
def _prescribed(cfg, surfaces, **kw):
    from structure.prescribed import PrescribedBody

    velocity = cfg.structure.velocity or (cfg.body.initial_velocity if cfg.body else 0.0)
    return PrescribedBody(surfaces=surfaces, velocity=velocity, **kw)


@structures.register("modal")
def _modal(cfg, surfaces, arch_names, **kw):
    from structure.modal_beam import ModalArchBody

    return ModalArchBody(mass=cfg.structure.mass, section=arch_section(cfg),
                         n_modes=modal_count(cfg), surfaces=surfaces, arch_names=arch_names,
                         initial_velocity=cfg.body.initial_velocity if cfg.body else 0.0,
                         hht_alpha=cfg.structure.hht_alpha, gravity=cfg.case.gravity, **kw)


@structures.register("fe")
def _fe(cfg, surfaces, arch_names, **kw):
    from structure.fe_beam import FEArchBody

    return FEArchBody(mass=cfg.structure.mass, section=arch_section(cfg),
                      n_elements=cfg.structure.n_elements, surfaces=surfaces,
                      arch_names=arch_names,
                      initial_velocity=cfg.body.initial_velocity if cfg.body else 0.0,
                      hht_alpha=cfg.structure.hht_alpha, gravity=cfg.case.gravity, **kw)


def modal_count(cfg) -> int:
    """Modes kept: n_modes, or all below structure.mode_cutoff when a cutoff is set."""
    s = cfg.structure
    if s.mode_cutoff <= 0.0:
        return s.n_modes
    from structure.arch import clamped_beam_frequencies

    omega = clamped_beam_frequencies(arch_section(cfg), 50)
    count = int((omega <= s.mode_cutoff).sum())
    if count < 1:
        raise ConfigError("structure.mode_cutoff", f"{s.mode_cutoff:g} rad/s is below the first "
                          f"mode ({omega[0]:.6g} rad/s): raise it or set 0 and use n_modes")
    return count


@fluids.register("mps")
def _mps(options, tank, blocks, probes, surfaces, tank_x0=0.0, tank_width=None,
         symmetry_plane=False, body_symmetry_x=None):
    from fluid_mps.builder import build_tank_scene

    return build_tank_scene(options, tank_width or tank.width, tank.height, blocks, probes=probes,
                            wall_surfaces=surfaces, tank_x0=tank_x0,
                            symmetry_plane=symmetry_plane, body_symmetry_x=body_symmetry_x)


def coupling_scheme(cfg, fluid, structure):
    """The case's [coupling] as a coupling-layer scheme (names are validated by the config)."""
    from coupling import make_scheme

    c = cfg.coupling
    if c.scheme == "explicit":
        return make_scheme("explicit", fluid, structure)
    first = {"aitken": "omega_0", "constant": "omega", "iqn-ils": "initial_relaxation"}
    settings = {first[c.acceleration]: c.relaxation}
    if c.acceleration == "iqn-ils":
        settings["reuse"] = c.reuse
    return make_scheme("implicit", fluid, structure, acceleration=c.acceleration,
                       acceleration_settings=settings, rel_tol=c.tolerance,
                       abs_tol=c.abs_tolerance, max_iterations=c.max_iterations,
                       on_max_iterations=c.on_max_iterations)
