"""The lumped-mass chain (method.md 7, 13): masses m_i on springs k_i and dampers c_i,
stage 1 on the base, the last stage the head; the head carries one strip fixed on it, or
strips each on its own spring and damper (a high-speed head's two collector strips,
strip_spacing_m apart along the track).

Stage coordinates z_i are positions along the base normal zeta_0. Spring-damper i joins
mass i to mass i - 1 (the base for i = 1), a strip's to the head; the static uplift acts
on the first mass. The case's `static_force_N` is the force pressed against a rigid wire
on level track at rest; the uplift adds the masses' weight so that this holds:
f_up = static_force_N + g sum(m), a constant actuator force. The aerodynamic uplift at
the run's speed, a + b v^2 (aero_N), acts on the strips; F0 is their sum, the force at the
working height at that speed.

>>> from pantoexu.case import load_case
>>> p = LumpedChain.from_spec(load_case("tests/data/short_straight.toml").pantograph)
>>> p.n_dofs, p.head, p.contact_dofs.tolist(), round(float(p.uplift_N - p.F0), 3)
(3, 2, [2], 220.725)
>>> two = LumpedChain.with_strips(p, 2, 0.4)  # the head stage split into two strips
>>> two.n_dofs, two.head, two.contact_dofs.tolist(), two.strip_offsets_m.tolist()
(4, 1, [2, 3], [0.2, -0.2])
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..case import PantographSpec
from ..constants import G
from .base import Pantograph, tree_matrix


def chain_matrix(x: np.ndarray) -> np.ndarray:
    """The tridiagonal matrix (n, n) of a chain of springs x (n,), the first to ground.

    >>> chain_matrix(np.array([1.0, 2.0, 3.0])).tolist()
    [[3.0, -2.0, 0.0], [-2.0, 5.0, -3.0], [0.0, -3.0, 3.0]]
    """
    return tree_matrix(np.arange(len(x)) - 1, x)


@dataclass(frozen=True)
class LumpedChain(Pantograph):
    m: np.ndarray  # (n,) masses [kg], from the base up, then the strips on their suspensions
    k: np.ndarray  # (n,) stage stiffnesses [N/m]: base-m1, m1-m2, ..., head-strip
    c: np.ndarray  # (n,) stage dampings [N s/m]
    F0: float
    uplift_N: float
    strip_length_m: float
    roof_height_m: float
    offset_m: float = 0.0
    aero_N: float = 0.0
    suspended_strips: int = 0  # how many of the last DOFs are strips on the head (0: one strip fixed on it)
    strip_spacing_m: float = 0.0  # between two strips' centres along the track [m]

    @classmethod
    def from_spec(cls, p: PantographSpec, speed_kmh: float = 0.0) -> "LumpedChain":
        """The case's pantograph at speed_kmh: its stages from the base to the head, then
        its head's strips; F0 its static force plus the aerodynamic uplift at that speed."""
        stages = p.stages + ((p.head.strip,) * p.head.strips if p.head is not None else ())
        m = np.array([s.mass_kg for s in stages])
        aero = p.aerodynamic_N(speed_kmh)
        return cls(m, np.array([s.stiffness_N_per_m for s in stages]), np.array([s.damping_Ns_per_m for s in stages]),
                   p.static_force_N + aero if aero else p.static_force_N, p.static_force_N + G * m.sum(),
                   p.strip_length_m, p.roof_height_m, p.offset_m, aero,
                   p.head.strips if p.head is not None else 0, p.head.strip_spacing_m if p.head is not None else 0.0)

    @classmethod
    def with_strips(cls, chain: "LumpedChain", strips: int, spacing_m: float) -> "LumpedChain":
        """`chain` (one strip fixed on its last stage) with that stage split into `strips`
        equal strips on the stage below, spacing_m apart: each strip 1/strips of the
        stage's mass, spring and damper (at zero spacing the same pantograph)."""
        share = np.ones(strips) / strips
        return replace(chain, m=np.concatenate([chain.m[:-1], chain.m[-1] * share]),
                       k=np.concatenate([chain.k[:-1], chain.k[-1] * share]),
                       c=np.concatenate([chain.c[:-1], chain.c[-1] * share]),
                       suspended_strips=strips, strip_spacing_m=spacing_m)

    @property
    def masses_kg(self) -> np.ndarray:
        return self.m

    @property
    def parents(self) -> np.ndarray:
        n, s = len(self.m), self.suspended_strips
        return np.concatenate([np.arange(n - s) - 1, np.full(s, n - s - 1)])

    @property
    def head(self) -> int:
        return len(self.m) - 1 - self.suspended_strips

    @property
    def contact_dofs(self) -> np.ndarray:
        n, s = len(self.m), self.suspended_strips
        return np.arange(n - s, n) if s else np.array([n - 1])

    @property
    def strip_offsets_m(self) -> np.ndarray:
        s = self.suspended_strips
        if s <= 1:
            return np.zeros(1)
        return self.strip_spacing_m * (0.5 - np.arange(s) / (s - 1))  # the leading strip first

    @property
    def stage_stiffness_N_per_m(self) -> np.ndarray:
        return self.k

    @property
    def stage_damping_Ns_per_m(self) -> np.ndarray:
        return self.c

    @classmethod
    def bare(cls, masses_kg, stiffness_N_per_m, damping_Ns_per_m) -> "LumpedChain":
        """A chain of these stages alone (no static force or strip: for its responses)."""
        return cls(np.asarray(masses_kg, float), np.asarray(stiffness_N_per_m, float),
                   np.asarray(damping_Ns_per_m, float), 0.0, 0.0, 1.0, 0.0)
