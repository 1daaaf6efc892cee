"""Heave plus two symmetric fixed-fixed arches (paper Eq. 2.2.6-2.2.13).

Eq. 2.2.12, z = [Y, q_1..q_m], q = q_A = q_B the arch coordinates (eta = N(s)^T q):
    (1) M Y'' + 2 b^T q'' = Q_Y - M g
    (2) b Y'' + M_a q'' + K_a q = Q^_q - g b,      Q^_q = (Q_qA + Q_qB) / 2
with, for the modal basis N = phi (Eq. 2.2.6): b = psi_0 (Eq. 2.2.9), M_a = I (Eq. 2.2.4),
K_a = Lambda (Eq. 2.2.5); for the FE basis (fe_beam.py) the Hermite shape functions give
b = int rho_l N ds, M_a = M_ff, K_a = K_ff.

Row (2) is integrated multiplied by 2 (both arches), which makes the mass matrix
[[M, 2 b^T], [2 b, 2 M_a]] symmetric: it is the Hessian of the kinetic energy of Eq. 2.2.7.

The term -g b of row (2) is the weight of the arch itself.  The paper's U (Eq. 2.2.8) keeps only
(M_R + 2 M_F) g Y and so drops it; with it, the weight is -g (mass matrix) e_Y, a body in free
fall has Y'' = -g and q'' = 0 exactly, and the state q = 0 at water entry is the free-fall
equilibrium (without it, an arch released at q = 0 would start ringing at the entry with an
amplitude g psi_0 phi / omega^2, about 0.05 mm for the Soft arches).  gravity = 0 gives the
paper's equations for comparisons.

Q_Y is the vertical fluid force on all surfaces; Q_q = sum_i (f_i . e_eta) N(s_i) over an arch's
points (Eq. 2.2.11 with the point forces of SurfaceLoad, e_eta = (0, 1): the arches are horizontal
in the body frame and eta is positive upward).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse

from cosim.interfaces import GRAVITY, Surface, SurfaceLoad

from .arch import (
    ArchSection,
    clamped_beam_frequencies,
    mode_curvatures,
    mode_integrals,
    mode_shapes,
)
from .newmark import LinearBody


class ArchBody(LinearBody):
    """Eq. 2.2.12 for any arch basis; the modal and FE bodies differ only in the basis.

    arch_mass, arch_stiffness, arch_integral: M_a, K_a, b of one arch in its coordinates
    arch_values(s): (len(s), m) matrix of N(s)^T (dense or sparse)
    mid_value, mid_curvature: (m,) rows giving eta(L/2) and eta''(L/2) from q
    """

    def __init__(
        self,
        mass: float,
        section: ArchSection,
        surfaces: list[Surface],
        arch_names: tuple[str, str],
        arch_mass: np.ndarray,
        arch_stiffness: np.ndarray,
        arch_integral: np.ndarray,
        arch_values,
        mid_value: np.ndarray,
        mid_curvature: np.ndarray,
        initial_velocity: float = 0.0,
        gravity: float = GRAVITY,
        heave_fixed: bool = False,
        hht_alpha: float = 0.0,
    ) -> None:
        if not np.isfinite(mass) or mass - 2.0 * section.M_F <= 0.0:
            raise ValueError(
                f"mass {mass!r} kg/m must exceed the two arches' mass 2 M_F = {2 * section.M_F:.6g}"
                " kg/m (the rigid part M_R = mass - 2 M_F must be positive)"
            )
        names = [s.name for s in surfaces]
        arch_names = tuple(arch_names)
        if len(arch_names) != 2 or arch_names[0] == arch_names[1]:
            raise ValueError(f"arch_names must be two different surface names, got {arch_names}")
        for name in arch_names:
            if name not in names:
                raise ValueError(f"arch_names: no surface named {name!r} among {names}")
        span = section.span
        for surface in surfaces:
            if surface.name in arch_names:
                s = surface.s
                if np.any(s < -1e-12 * span) or np.any(s > span * (1.0 + 1e-12)):
                    raise ValueError(
                        f"surface {surface.name!r}: arch coordinates s must lie in [0, {span}]"
                    )

        self.mass = float(mass)
        self.section = section
        self.gravity = float(gravity)
        self.arch_names = arch_names
        self.heave_fixed = bool(heave_fixed)
        self.arch_mass = np.asarray(arch_mass, dtype=np.float64)
        self.arch_stiffness = np.asarray(arch_stiffness, dtype=np.float64)
        self.arch_integral = np.asarray(arch_integral, dtype=np.float64)
        self._mid_value = np.asarray(mid_value, dtype=np.float64)
        self._mid_curvature = np.asarray(mid_curvature, dtype=np.float64)
        m = len(self.arch_integral)

        mass_matrix = np.zeros((m + 1, m + 1))
        mass_matrix[0, 0] = self.mass
        mass_matrix[0, 1:] = 2.0 * self.arch_integral
        mass_matrix[1:, 0] = 2.0 * self.arch_integral
        mass_matrix[1:, 1:] = 2.0 * self.arch_mass
        stiffness = np.zeros((m + 1, m + 1))
        stiffness[1:, 1:] = 2.0 * self.arch_stiffness
        heave = np.zeros(m + 1)
        heave[0] = 1.0

        operators = {}
        for surface in surfaces:
            if surface.name in arch_names:
                values = scipy.sparse.csr_matrix(arch_values(surface.s))
                rigid = scipy.sparse.csr_matrix(np.ones((surface.n_points, 1)))
                operators[surface.name] = scipy.sparse.hstack([rigid, values], format="csr")
            else:
                op = np.zeros((surface.n_points, m + 1))
                op[:, 0] = 1.0
                operators[surface.name] = op
        free = np.ones(m + 1, dtype=bool)
        free[0] = not self.heave_fixed
        v0 = heave * (0.0 if self.heave_fixed else float(initial_velocity))
        super().__init__(
            mass=mass_matrix,
            stiffness=stiffness,
            gravity_force=-self.gravity * (mass_matrix @ heave),
            surfaces=surfaces,
            operators=operators,
            d0=np.zeros(m + 1),
            v0=v0,
            free=free,
            hht_alpha=hht_alpha,
        )

    # -- arch quantities ------------------------------------------------------------------

    def arch_force(self, loads: SurfaceLoad) -> np.ndarray:
        """Eq. 2.2.13(2): Q^_q = (Q_qA + Q_qB) / 2, generalised fluid force on one arch."""
        total = np.zeros(len(self.arch_integral))
        for surface in self._surfaces:
            if surface.name in self.arch_names:
                total += self._operators[surface.name][:, 1:].T @ loads.forces[surface.name][:, 1]
        return 0.5 * total

    def uniform_load_force(self, load: float) -> np.ndarray:
        """Generalised force int w N ds = (w / rho_l) b of a uniform upward load w (N/m per m)."""
        return load / self.section.rho_l * self.arch_integral

    def static_response(self, arch_force: np.ndarray) -> np.ndarray:
        """Arch coordinates q of a clamped arch at rest under Q (heave held): K_a q = Q."""
        return np.linalg.solve(self.arch_stiffness, np.asarray(arch_force, dtype=np.float64))

    def mid_deflection(self, q: np.ndarray) -> float:
        """eta(L/2) = N(L/2)^T q, m (upward positive)."""
        return float(self._mid_value @ q)

    def mid_stress(self, q: np.ndarray) -> float:
        """sigma = E (t/2) eta''(L/2), Pa: bending stress of the lower (wetted) outer fibre.

        Tension positive: a load from below bends the mid-span up (eta'' < 0) and compresses the
        wetted fibre, sigma < 0; the same fibre is in tension at the clamps.
        """
        section = self.section
        return section.youngs_modulus * 0.5 * section.thickness * float(self._mid_curvature @ q)

    def _load_outputs(self, loads: SurfaceLoad) -> dict[str, float]:
        return {
            "force": float(loads.total_force(self._surface_names)[1]),
            "arch_force": float(loads.total_force(list(self.arch_names))[1]),
        }

    def _modal_output(self, q: np.ndarray) -> np.ndarray:
        return q.copy()

    def state(self) -> dict[str, np.ndarray | float]:
        """Rigid outputs plus arch_force (vertical fluid force on both arches, N/m), deflection
        eta(L/2) (m, up positive), stress sigma = E (t/2) eta''(L/2) at the lower (wetted) outer
        fibre (Pa, tension positive; see `mid_stress`) and modal (the arch coordinates q)."""
        q = self._d[1:]
        return {
            **super().state(),
            "deflection": self.mid_deflection(q),
            "stress": self.mid_stress(q),
            "modal": self._modal_output(q),
        }


class ModalArchBody(ArchBody):
    """Heave + modal fixed-fixed arches, Eq. 2.2.12 with the modes of Eq. 2.2.6.

    mass: total 2D mass M = M_R + 2 M_F, kg/m;  n_modes: clamped-beam modes kept per arch;
    arch_names: the two arch surfaces (A, B), whose points carry s = 0..L from the left clamp.
    heave_fixed holds Y = 0 (an arch on a fixed base).  d = z = [Y, q_1..q_m].
    """

    def __init__(
        self,
        mass: float,
        section: ArchSection,
        n_modes: int,
        surfaces: list[Surface],
        arch_names: tuple[str, str],
        initial_velocity: float = 0.0,
        gravity: float = GRAVITY,
        heave_fixed: bool = False,
        hht_alpha: float = 0.0,
    ) -> None:
        if int(n_modes) != n_modes or n_modes < 1:
            raise ValueError(f"n_modes must be an integer >= 1, got {n_modes!r}")
        self.n_modes = int(n_modes)
        omega = clamped_beam_frequencies(section, self.n_modes)
        self._omega = omega
        mid = np.array([0.5 * section.span])
        super().__init__(
            mass=mass,
            section=section,
            surfaces=surfaces,
            arch_names=arch_names,
            arch_mass=np.eye(self.n_modes),
            arch_stiffness=np.diag(omega**2),
            arch_integral=mode_integrals(section, self.n_modes),
            arch_values=lambda s: mode_shapes(section, self.n_modes, s),
            mid_value=mode_shapes(section, self.n_modes, mid)[0],
            mid_curvature=mode_curvatures(section, self.n_modes, mid)[0],
            initial_velocity=initial_velocity,
            gravity=gravity,
            heave_fixed=heave_fixed,
            hht_alpha=hht_alpha,
        )

    def natural_frequencies(self) -> np.ndarray:
        """omega_i of the clamped arch alone (Eq. 2.2.5), rad/s."""
        return self._omega.copy()
