"""What the solvers need from a pantograph (method.md 7, 13): the interface every
pantograph model implements.

A pantograph is a chain of lumped masses moving along its base's normal zeta_0 above a
base that follows the vehicle roof. The solvers read from it:

- its DOFs' masses, and its stiffness and damping matrices (base fixed) [kg, N/m, N s/m];
- the head (the DOF carrying the strips) and the strips that touch the wire;
- the static preload: the uplift on the first stage and the stage springs' preloads in
  equilibrium with a contact force, and the static stiffness its head's rise meets;
- its frequency responses (apparent compliance of the head, base transmissibility) and
  its Newmark step matrix.

A model is frozen data; a new one subclasses :class:`Pantograph` in its own module of
this package and fills in the abstract members (see :mod:`.lumped` for the chain).
"""
from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np


class Pantograph(ABC):
    """The interface of a pantograph model. Positions along zeta_0 [m], forces [N]."""

    F0: float  # contact force against a rigid level wire at the working height, at the run's speed [N]
    uplift_N: float  # constant force on the first stage along zeta_0 [N]
    aero_N: float  # the aerodynamic uplift on the head at the run's speed [N] (in F0)
    strip_length_m: float
    roof_height_m: float
    offset_m: float  # behind the train's leading pantograph along the track [m]

    @property
    @abstractmethod
    def masses_kg(self) -> np.ndarray:
        """The DOFs' masses (n,), the first on the base, the last the head [kg]."""

    @abstractmethod
    def stiffness_matrix(self) -> np.ndarray:
        """K (n, n) [N/m] with the base fixed."""

    @abstractmethod
    def damping_matrix(self) -> np.ndarray:
        """C (n, n) [N s/m] with the base fixed."""

    @property
    def n_dofs(self) -> int:
        return len(self.masses_kg)

    @property
    def head(self) -> int:
        """The index of the DOF that carries the strips (the last)."""
        return self.n_dofs - 1

    @property
    @abstractmethod
    def stage_stiffness_N_per_m(self) -> np.ndarray:
        """The chain's springs (n,) [N/m]: spring i joins DOF i to DOF i - 1 (the base for
        i = 0). The Exudyn model builds its stages from these and stage_damping_Ns_per_m."""

    @property
    @abstractmethod
    def stage_damping_Ns_per_m(self) -> np.ndarray:
        """The chain's dampers (n,) [N s/m], beside the springs."""

    @property
    def base_stiffness_N_per_m(self) -> float:
        """The spring between the base and the first stage [N/m]."""
        return float(self.stage_stiffness_N_per_m[0])

    @property
    def base_damping_Ns_per_m(self) -> float:
        """The damper between the base and the first stage [N s/m]."""
        return float(self.stage_damping_Ns_per_m[0])

    @property
    def static_stiffness_N_per_m(self) -> float:
        """The stiffness the head's static rise meets at the start [N/m]: the frame spring
        (the stages above it carry the contact force whatever the rise)."""
        return self.base_stiffness_N_per_m

    @property
    def strips(self) -> int:
        """How many collector strips the head carries (1 here; two-strip heads: issue of
        real hardware)."""
        return 1

    def strip_ends(self, r_head: np.ndarray, A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The strip's ends a, b [m] (global) with the head at r_head in the base frame A
        (columns: xi, eta, zeta): r_head -+ l/2 eta."""
        half = 0.5 * self.strip_length_m * A[:, 1]
        return r_head - half, r_head + half

    @abstractmethod
    def stage_preloads(self, contact_force_N: float, g_zeta: float) -> np.ndarray:
        """Compressive forces [N] in the stage springs (n,) in static equilibrium with the
        contact force and gravity component g_zeta along -zeta_0."""

    def dynamic_stiffness(self, w) -> np.ndarray:
        """K + i w C - w^2 M (..., n, n) at angular frequencies w [rad/s] (a number or an
        array), base fixed."""
        w = np.asarray(w, float)[..., None, None]
        return self.stiffness_matrix() + 1j * w * self.damping_matrix() - w**2 * np.diag(self.masses_kg)

    def frequency_response(self, f_hz) -> np.ndarray:
        """Apparent compliance of the head X_head / F_head [m/N] at f_hz (all at once), base
        fixed."""
        w = 2 * np.pi * np.asarray(f_hz, float)
        e = np.zeros((*w.shape, self.n_dofs, 1))
        e[..., self.head, 0] = 1.0
        return np.linalg.solve(self.dynamic_stiffness(w), e)[..., self.head, 0]

    def base_transmissibility(self, f_hz: np.ndarray, contact_stiffness: float) -> np.ndarray:
        """Contact force per vertical base displacement F_c / z_b [N/m] against a rigid wire
        (the head held by the penalty spring of contact_stiffness [N/m]), harmonic at f_hz:
        (Z + K e_h e_h^T) X = (k_b + i w c_b) e_1 z_b, F_c = K X_h."""
        out = []
        for w in 2 * np.pi * np.atleast_1d(np.asarray(f_hz, float)):
            Z = self.dynamic_stiffness(w)
            Z[self.head, self.head] += contact_stiffness
            rhs = np.zeros(self.n_dofs, complex)
            rhs[0] = self.base_stiffness_N_per_m + 1j * w * self.base_damping_Ns_per_m
            out.append(contact_stiffness * np.linalg.solve(Z, rhs)[self.head])
        return np.array(out)

    def step_matrix(self, h: float, beta: float, gamma: float) -> np.ndarray:
        """Newmark iteration matrix K + gamma/(beta h) C + M/(beta h^2) (base fixed) [N/m]."""
        return (self.stiffness_matrix() + gamma / (beta * h) * self.damping_matrix()
                + np.diag(self.masses_kg) / (beta * h * h))

    def head_step_compliance(self, h: float, beta: float, gamma: float) -> float:
        """The head's compliance within one Newmark step [m/N]: the head's entry of the
        step matrix's inverse."""
        return float(np.linalg.inv(self.step_matrix(h, beta, gamma))[self.head, self.head])
