"""The strip-wire penalty contact law (method.md 8).

With the signed gap g [m] along the strip's normal (negative: the wire presses into the
strip) and the penalty stiffness K [N/m], the normal force is

    F = K max(0, -g)    [N],   dF/dg = -K where g < 0, else 0.

A contact is active while it penetrates (g < 0). Inverted: a force F needs the
penetration F / K (``penetration_m``), which places a head on the wire with its static
force.

>>> force(-0.001, 2e5), force(0.001, 2e5), derivative(-0.001, 2e5), penetration_m(150.0, 2e5)
(200.0, 0.0, -200000.0, 0.00075)
"""
from __future__ import annotations

from numba import njit


@njit(inline="always")
def force(gap_m, K):
    """F = K max(0, -g) [N]."""
    return K * -gap_m if gap_m < 0.0 else 0.0


@njit(inline="always")
def derivative(gap_m, K):
    """dF/dg [N/m]: -K while the contact penetrates, 0 when it is open."""
    return -K if gap_m < 0.0 else 0.0


@njit(inline="always")
def is_active(gap_m):
    """Whether the contact presses: it penetrates."""
    return gap_m < 0.0


def penetration_m(force_N, K):
    """The penetration [m] at which the law gives force_N [N]: F / K."""
    return force_N / K
