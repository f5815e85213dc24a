"""What the solvers need from a pantograph (method.md 7, 13): the interface every
pantograph model implements.

A pantograph is a tree of lumped masses moving along its base's normal zeta_0 above a
base that follows the vehicle roof: a chain of stages from the base to the head and, on
a head with two collector strips, each strip on its own spring and damper on the head.
The solvers read from it:

- its DOFs' masses, each DOF's parent (the stage spring's lower end), and its stiffness
  and damping matrices (base fixed) [kg, N/m, N s/m];
- the head (the DOF carrying the strips) and the strips that touch the wire: the DOFs
  they are (`contact_dofs`) and where they sit along the track from the head's axis
  (`strip_offsets_m`, along xi_0: the masses translate along zeta_0 only, no pitch);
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

from ..constants import G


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

    def stiffness_matrix(self) -> np.ndarray:
        """K (n, n) [N/m] with the base fixed."""
        return tree_matrix(self.parents, self.stage_stiffness_N_per_m)

    def damping_matrix(self) -> np.ndarray:
        """C (n, n) [N s/m] with the base fixed."""
        return tree_matrix(self.parents, self.stage_damping_Ns_per_m)

    @property
    def n_dofs(self) -> int:
        return len(self.masses_kg)

    @property
    def parents(self) -> np.ndarray:
        """Each DOF's parent (n,): stage spring i joins DOF i to DOF parents[i] (-1: the
        base). Parents come before their children. A chain: -1, 0, 1, ..."""
        return np.arange(self.n_dofs) - 1

    @property
    def stages_below_strips(self) -> np.ndarray:
        """How many stages each DOF sits below the strips (n,): the strips 0, the head 1
        under a two-strip head, the base's stage the most (start geometry)."""
        depth = np.zeros(self.n_dofs, int)
        for i, parent in enumerate(self.parents):
            depth[i] = depth[parent] + 1 if parent >= 0 else 0
        return depth.max() - depth

    @property
    def head(self) -> int:
        """The index of the DOF that carries the strips (a chain's last)."""
        return self.n_dofs - 1

    @property
    def contact_dofs(self) -> np.ndarray:
        """The DOFs the strips are (S,), in the order of strip_offsets_m: the head itself
        for a strip fixed on it."""
        return np.array([self.head])

    @property
    def strip_offsets_m(self) -> np.ndarray:
        """Each strip's centre from the head's axis along the track xi_0 (S,) [m], the
        leading strip first."""
        return np.zeros(1)

    @property
    def strips(self) -> int:
        """How many collector strips the head carries."""
        return len(self.contact_dofs)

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

    def strip_ends(self, r_dof: np.ndarray, A: np.ndarray, strip: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Strip `strip`'s ends a, b [m] (global) with its DOF at r_dof on the base's axis
        in the base frame A (columns: xi, eta, zeta): r_dof + offset xi -+ l/2 eta."""
        half = 0.5 * self.strip_length_m * A[:, 1]
        offset = self.strip_offsets_m[strip]
        centre = r_dof + offset * A[:, 0] if offset else r_dof
        return centre - half, centre + half

    def stage_preloads(self, contact_force_N: float, g_zeta: float = G) -> np.ndarray:
        """Compressive forces [N] in the stage springs (n,) in static equilibrium with the
        contact force (shared equally by the strips, the aerodynamic uplift aero_N on
        them likewise) and gravity component g_zeta along -zeta_0, the uplift on the
        first stage."""
        m, parents, strips = self.masses_kg, self.parents, self.contact_dofs
        share = (contact_force_N - self.aero_N if self.aero_N else contact_force_N) / len(strips)
        s = np.zeros(len(m))
        s[strips] = share
        for i in range(len(m) - 1, -1, -1):  # each stage carries its own and its children's
            s[i] = s[i] + m[i] * g_zeta
            if parents[i] >= 0:
                s[parents[i]] += s[i]
        s[0] = s[0] - self.uplift_N
        return s

    def axial_forces(self, preloads: np.ndarray) -> np.ndarray:
        """The constant forces along zeta_0 on the DOFs (n,) [N]: each stage's preload
        pushes its DOF up and its parent down; the uplift on the first, the aerodynamic
        uplift shared by the strips."""
        f = np.asarray(preloads, float).copy()
        for i, parent in enumerate(self.parents):
            if parent >= 0:
                f[parent] -= preloads[i]
        f[0] += self.uplift_N
        if self.aero_N:
            f[self.contact_dofs] += self.aero_N / self.strips
        return f

    def dynamic_stiffness(self, w) -> np.ndarray:
        """K + i w C - w^2 M (..., n, n) at angular frequencies w [rad/s] (a number or an
        array), base fixed."""
        w = np.asarray(w, float)[..., None, None]
        return self.stiffness_matrix() + 1j * w * self.damping_matrix() - w**2 * np.diag(self.masses_kg)

    def frequency_response(self, f_hz) -> np.ndarray:
        """Apparent compliance of the head at its strips X / F [m/N] at f_hz (all at once),
        base fixed: the force F shared equally by the strips, X their mean displacement
        (a fixed strip: the head's own)."""
        w = 2 * np.pi * np.asarray(f_hz, float)
        strips = self.contact_dofs
        e = np.zeros((*w.shape, self.n_dofs, 1))
        e[..., strips, 0] = 1.0 / len(strips)
        return np.linalg.solve(self.dynamic_stiffness(w), e)[..., strips, 0].mean(axis=-1)

    def base_transmissibility(self, f_hz: np.ndarray, contact_stiffness: float) -> np.ndarray:
        """Contact force per vertical base displacement F_c / z_b [N/m] against a rigid wire
        (each strip held by the penalty spring of contact_stiffness [N/m]), harmonic at
        f_hz: (Z + K sum_s e_s e_s^T) X = (k_b + i w c_b) e_1 z_b, F_c = K sum_s X_s."""
        strips = self.contact_dofs
        out = []
        for w in 2 * np.pi * np.atleast_1d(np.asarray(f_hz, float)):
            Z = self.dynamic_stiffness(w)
            Z[strips, strips] += contact_stiffness
            rhs = np.zeros(self.n_dofs, complex)
            rhs[0] = self.base_stiffness_N_per_m + 1j * w * self.base_damping_Ns_per_m
            out.append(contact_stiffness * np.linalg.solve(Z, rhs)[strips].sum())
        return np.array(out)

    def step_matrix(self, h: float, beta: float, gamma: float) -> np.ndarray:
        """Newmark iteration matrix K + gamma/(beta h) C + M/(beta h^2) (base fixed) [N/m]."""
        return (self.stiffness_matrix() + gamma / (beta * h) * self.damping_matrix()
                + np.diag(self.masses_kg) / (beta * h * h))

    def strip_step_compliance(self, h: float, beta: float, gamma: float) -> np.ndarray:
        """The strips' compliances within one Newmark step (S, S) [m/N]: the strips'
        block of the step matrix's inverse (off the diagonal: coupled through the head)."""
        strips = self.contact_dofs
        return np.linalg.inv(self.step_matrix(h, beta, gamma))[np.ix_(strips, strips)]


def tree_matrix(parents: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The matrix (n, n) of springs x (n,) joining DOF i to DOF parents[i] (-1: ground).

    >>> tree_matrix(np.array([-1, 0, 1]), np.array([1.0, 2.0, 3.0])).tolist()
    [[3.0, -2.0, 0.0], [-2.0, 5.0, -3.0], [0.0, -3.0, 3.0]]
    >>> tree_matrix(np.array([-1, 0, 0]), np.array([1.0, 2.0, 3.0])).tolist()
    [[6.0, -2.0, -3.0], [-2.0, 2.0, 0.0], [-3.0, 0.0, 3.0]]
    """
    n = len(x)
    A = np.zeros((n, n), dtype=np.result_type(x, float))
    for i, parent in enumerate(parents):
        A[i, i] += x[i]
        if parent >= 0:
            A[parent, parent] += x[i]
            A[i, parent] = A[parent, i] = -x[i]
    return A
