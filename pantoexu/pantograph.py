"""Pantograph quantities both solvers need (method.md 7).

Three lumped masses m1 (frame), m2, m3 (head, carrying the strip) on a base that
follows the vehicle roof: r_0 = r_t(s) + A_t(s) [0, 0, h_roof], frame A_t(s),
s = s_0 + v t. Stage coordinates z_k are positions along the base normal zeta_0.
Spring-dampers k1/c1 (base-m1), k2/c2 (m1-m2), k3/c3 (m2-m3); the static uplift acts on m1.

The case's `static_force_N` F0 is the force pressed against a rigid wire on level
track. The uplift adds the masses' weight so that this holds:
f_up = F0 + g (m1 + m2 + m3), a constant actuator force.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .case import PantographSpec
from .constants import G



@dataclass(frozen=True)
class PantographModel:
    m: np.ndarray  # (3,) masses [kg]
    k: np.ndarray  # (3,) stage stiffnesses [N/m]: base-m1, m1-m2, m2-m3
    c: np.ndarray  # (3,) stage dampings [N s/m]
    F0: float  # static contact force against a rigid level wire [N]
    uplift_N: float  # constant force on m1 along zeta_0
    strip_length_m: float
    roof_height_m: float
    offset_m: float = 0.0  # behind the train's leading pantograph along the track [m]

    @classmethod
    def from_spec(cls, p: PantographSpec) -> "PantographModel":
        m = np.array([p.m1_kg, p.m2_kg, p.m3_kg])
        return cls(m, np.array([p.k1_N_per_m, p.k2_N_per_m, p.k3_N_per_m]),
                   np.array([p.c1_Ns_per_m, p.c2_Ns_per_m, p.c3_Ns_per_m]),
                   p.static_force_N, p.static_force_N + G * m.sum(), p.strip_length_m, p.roof_height_m, p.offset_m)

    def stage_preloads(self, contact_force_N: float, g_zeta: float = G) -> np.ndarray:
        """Compressive forces [N] in the three stage springs in static equilibrium with
        contact force F and gravity component g_zeta along -zeta_0."""
        m1, m2, m3 = self.m
        s3 = contact_force_N + m3 * g_zeta
        s2 = s3 + m2 * g_zeta
        s1 = s2 + m1 * g_zeta - self.uplift_N
        return np.array([s1, s2, s3])

    def frequency_response(self, f_hz: np.ndarray) -> np.ndarray:
        """Apparent compliance of the head X3/F3 [m/N] for a harmonic force on m3, base fixed."""
        w = 2 * np.pi * np.asarray(f_hz, float)
        out = np.empty(w.shape, complex)
        for i, wi in enumerate(np.atleast_1d(w)):
            Z = self.dynamic_stiffness(wi)
            out.flat[i] = np.linalg.solve(Z, np.array([0, 0, 1.0]))[2]
        return out

    def base_transmissibility(self, f_hz: np.ndarray, contact_stiffness: float) -> np.ndarray:
        """Contact force per vertical base displacement F_c/z_b [N/m] against a rigid wire
        (the head held by the penalty spring of `contact_stiffness` [N/m]), harmonic at
        f_hz: (Z + K e3 e3^T) X = (k1 + i w c1) e1 z_b, F_c = K X3."""
        out = []
        for w in 2 * np.pi * np.atleast_1d(np.asarray(f_hz, float)):
            Z = self.dynamic_stiffness(w)
            Z[2, 2] += contact_stiffness
            X = np.linalg.solve(Z, np.array([self.k[0] + 1j * w * self.c[0], 0.0, 0.0]))
            out.append(contact_stiffness * X[2])
        return np.array(out)

    def dynamic_stiffness(self, w: float) -> np.ndarray:
        k, c, m = self.k, self.c, self.m
        kc = k + 1j * w * c
        Z = np.array([[kc[0] + kc[1], -kc[1], 0], [-kc[1], kc[1] + kc[2], -kc[2]], [0, -kc[2], kc[2]]])
        return Z - w**2 * np.diag(m)

    def step_matrix(self, h: float, beta: float, gamma: float) -> np.ndarray:
        """Newmark iteration matrix K + gamma/(beta h) C + M/(beta h^2) of the three masses
        (base fixed) [N/m]; its inverse's [2, 2] entry is the head's compliance in a step."""
        k, c = self.k, self.c

        def chain(x):
            return np.array([[x[0] + x[1], -x[1], 0], [-x[1], x[1] + x[2], -x[2]], [0, -x[2], x[2]]])
        return chain(k) + gamma / (beta * h) * chain(c) + np.diag(self.m) / (beta * h * h)
