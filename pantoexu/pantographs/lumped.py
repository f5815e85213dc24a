"""The lumped-mass chain (method.md 7): masses m_i on springs k_i and dampers c_i, stage 1
on the base, the last stage the head carrying the strip.

Stage coordinates z_i are positions along the base normal zeta_0. Spring-damper i joins
mass i to mass i - 1 (the base for i = 1); the static uplift acts on the first mass. The
case's `static_force_N` is the force pressed against a rigid wire on level track at rest;
the uplift adds the masses' weight so that this holds: f_up = static_force_N + g sum(m),
a constant actuator force. The aerodynamic uplift at the run's speed, a + b v^2 (aero_N),
acts on the head; F0 is their sum, the force at the working height at that speed.

>>> from pantoexu.case import load_case
>>> p = LumpedChain.from_spec(load_case("tests/data/short_straight.toml").pantograph)
>>> p.n_dofs, p.head, round(float(p.uplift_N - p.F0), 3)
(3, 2, 220.725)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..case import PantographSpec
from ..constants import G
from .base import Pantograph


def chain_matrix(x: np.ndarray) -> np.ndarray:
    """The tridiagonal matrix (n, n) of a chain of springs x (n,), the first to ground.

    >>> chain_matrix(np.array([1.0, 2.0, 3.0])).tolist()
    [[3.0, -2.0, 0.0], [-2.0, 5.0, -3.0], [0.0, -3.0, 3.0]]
    """
    n = len(x)
    A = np.zeros((n, n), dtype=np.result_type(x, float))
    for i in range(n):
        A[i, i] = x[i] + x[i + 1] if i + 1 < n else x[i]
        if i + 1 < n:
            A[i, i + 1] = A[i + 1, i] = -x[i + 1]
    return A


@dataclass(frozen=True)
class LumpedChain(Pantograph):
    m: np.ndarray  # (n,) masses [kg], from the base up
    k: np.ndarray  # (n,) stage stiffnesses [N/m]: base-m1, m1-m2, ...
    c: np.ndarray  # (n,) stage dampings [N s/m]
    F0: float
    uplift_N: float
    strip_length_m: float
    roof_height_m: float
    offset_m: float = 0.0
    aero_N: float = 0.0

    @classmethod
    def from_spec(cls, p: PantographSpec, speed_kmh: float = 0.0) -> "LumpedChain":
        """The case's pantograph at speed_kmh: its stages from the base to the head; F0 its
        static force plus the aerodynamic uplift at that speed."""
        m = np.array([s.mass_kg for s in p.stages])
        aero = p.aerodynamic_N(speed_kmh)
        return cls(m, np.array([s.stiffness_N_per_m for s in p.stages]), np.array([s.damping_Ns_per_m for s in p.stages]),
                   p.static_force_N + aero if aero else p.static_force_N, p.static_force_N + G * m.sum(),
                   p.strip_length_m, p.roof_height_m, p.offset_m, aero)

    @property
    def masses_kg(self) -> np.ndarray:
        return self.m

    def stiffness_matrix(self) -> np.ndarray:
        return chain_matrix(self.k)

    def damping_matrix(self) -> np.ndarray:
        return chain_matrix(self.c)

    @property
    def stage_stiffness_N_per_m(self) -> np.ndarray:
        return self.k

    @property
    def stage_damping_Ns_per_m(self) -> np.ndarray:
        return self.c

    def stage_preloads(self, contact_force_N: float, g_zeta: float = G) -> np.ndarray:
        s = np.empty(len(self.m))
        above = contact_force_N - self.aero_N if self.aero_N else contact_force_N  # the air lifts the head
        for i in range(len(self.m) - 1, -1, -1):
            above = above + self.m[i] * g_zeta
            s[i] = above
        s[0] = s[0] - self.uplift_N
        return s

    @classmethod
    def bare(cls, masses_kg, stiffness_N_per_m, damping_Ns_per_m) -> "LumpedChain":
        """A chain of these stages alone (no static force or strip: for its responses)."""
        return cls(np.asarray(masses_kg, float), np.asarray(stiffness_N_per_m, float),
                   np.asarray(damping_Ns_per_m, float), 0.0, 0.0, 1.0, 0.0)
