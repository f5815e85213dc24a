"""The dropper law (method.md 4): a tension-only bar.

A dropper of unstressed length l0 [m] and axial stiffness EA [N] between its clamps,
linearised about its mesh length l [m]: its pre-tension N0 = EA (l - l0) / l0 [N], its
stiffness k = EA / l0 [N/m], and its total force with elongation e [m] from the mesh and
elongation rate e' [m/s]

    N = N0 + k (e + beta_R e')

(beta_R [s]: the Rayleigh stiffness factor; the viscous part is the dropper's beta K
damping). The dropper carries N while taut and nothing while slack.

Slack rule: statically a dropper is taut when its force is positive (``is_taut``).
In time, a slack dropper turns taut only above +tol and a taut one slack only below
-tol (``is_slack_after``): within the band the dropper keeps its state, so the set does
not chatter on round-off.

>>> N0, k = pretension_N(2e5, 1.001, 1.0), stiffness_N_per_m(2e5, 1.0)
>>> round(N0, 6), k
(200.0, 200000.0)
>>> round(total_force(N0, k, -0.002, 0.0, 0.0), 6), bool(is_slack_after(-300.0, False, 1e-3))
(-200.0, True)
"""
from __future__ import annotations

import numpy as np
from numba import njit


def stiffness_N_per_m(EA_N, l0_m):
    """k = EA / l0 [N/m] (arrays or scalars)."""
    return EA_N / l0_m


def pretension_N(EA_N, length_m, l0_m):
    """N0 = EA (l - l0) / l0 [N]: the force at the mesh length l (arrays or scalars)."""
    return EA_N * (length_m - l0_m) / l0_m


@njit(inline="always")
def total_force(N0, k, e, e_dot, beta):
    """N = N0 + k (e + beta e') [N]: elastic and beta K viscous (scalars)."""
    return N0 + k * (e + beta * e_dot)


def axial_force(N0, k, e):
    """The elastic force N0 + k e [N] (arrays): what a taut dropper carries statically."""
    return N0 + k * e


def is_taut(N):
    """The static rule: taut where the force is positive (arrays)."""
    return np.asarray(N) > 0


@njit(inline="always")
def is_slack_after(N, was_slack, tol):
    """The rule in time: slack below -tol, taut above +tol, unchanged within +-tol [N]."""
    return N <= tol if was_slack else N < -tol
