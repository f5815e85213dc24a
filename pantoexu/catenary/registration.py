"""What holds a steady arm's hinge: the registration tube on the cantilever (method.md 4).

A steady arm hangs from the end of a registration tube, an aluminium tube clamped to
the cantilever and lying roughly horizontal across the track. At its tip the tube gives
way in bending (vertically and along the track) and hardly along its own axis (across
the track). A tube cantilevered over L [m] of Young's modulus E [Pa] and second moment
I [m^4] has the tip stiffness 3 E I / L^3 in bending and E A / L axially; its mass at
the tip, for the first bending mode, is 33/140 of the tube's (Rayleigh's estimate).

The case's default support (case.SteadyArm) is this estimate for the tube DEFAULT_TUBE.
Its size is assumed, not quoted from a catalogue: aluminium tubes of 34-48 mm outside
diameter, 4 mm wall, 0.7-1.3 m from the clamp to the hinge (notes/initialisation.md
says where the figures come from and what they leave out). TUBE_BAND spans that range.

Units: m, kg, N, Pa; directions [along the track, across it, vertical] in the pole's
horizontal axes (catenary.statics._pole_axes).

>>> k = DEFAULT_TUBE.stiffness_N_per_m()
>>> [float(f"{x:.3g}") for x in k]
[18300.0, 33400000.0, 18300.0]
>>> round(DEFAULT_TUBE.tip_mass_kg(), 3)
0.304
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class RegistrationTube:
    """A round tube cantilevered from the cantilever to the steady arm's hinge."""

    outer_diameter_m: float
    wall_m: float
    length_m: float
    youngs_modulus_Pa: float = 70e9  # aluminium alloy
    density_kg_per_m3: float = 2700.0

    def area_m2(self) -> float:
        d, t = self.outer_diameter_m, self.wall_m
        return math.pi / 4 * (d**2 - (d - 2 * t) ** 2)

    def second_moment_m4(self) -> float:
        d, t = self.outer_diameter_m, self.wall_m
        return math.pi / 64 * (d**4 - (d - 2 * t) ** 4)

    def stiffness_N_per_m(self) -> tuple[float, float, float]:
        """The tip's stiffness [along, across, vertical] [N/m]: bending 3EI/L^3 along the
        track and vertically, axial EA/L across it."""
        E, L = self.youngs_modulus_Pa, self.length_m
        bending = 3 * E * self.second_moment_m4() / L**3
        return (bending, E * self.area_m2() / L, bending)

    def tip_mass_kg(self) -> float:
        """The tube's mass at its tip for its first bending mode: 33/140 of the whole [kg]."""
        return 33 / 140 * self.density_kg_per_m3 * self.area_m2() * self.length_m


DEFAULT_TUBE = RegistrationTube(outer_diameter_m=0.042, wall_m=0.004, length_m=1.0)
# the softest and stiffest tubes of the assumed range (the estimate's uncertainty band)
TUBE_BAND = (RegistrationTube(outer_diameter_m=0.0337, wall_m=0.004, length_m=1.3),
             RegistrationTube(outer_diameter_m=0.0483, wall_m=0.004, length_m=0.7))
# the hinge's fitting (hook, clamp) carried with the tube's tip [kg] (assumed)
HINGE_FITTING_KG = 0.3
# the support's damping ratio, bolted aluminium frames (assumed 2 % of critical)
SUPPORT_DAMPING_RATIO = 0.02


def support_damping(stiffness_N_per_m, mass_kg: float) -> tuple[float, ...]:
    """The damping [N s/m] per direction of a support of these stiffnesses [N/m] and this
    mass at its hinge [kg]: SUPPORT_DAMPING_RATIO of critical (at least 1 g)."""
    return tuple(2 * SUPPORT_DAMPING_RATIO * math.sqrt(x * max(mass_kg, 1e-3)) for x in stiffness_N_per_m)


def default_support() -> tuple[tuple[float, float, float], tuple[float, ...], float]:
    """The case's default support: stiffness [N/m] and damping [N s/m] per direction
    [along, across, vertical], and the mass at the hinge [kg] (tube tip and fitting)."""
    k = DEFAULT_TUBE.stiffness_N_per_m()
    m = DEFAULT_TUBE.tip_mass_kg() + HINGE_FITTING_KG
    return k, support_damping(k, m), m


@dataclass(frozen=True)
class Support:
    """A steady arm's hinge support as the model uses it: stiffness and damping per
    direction [along, across, vertical] [N/m, N s/m] and the mass at the hinge [kg]."""

    stiffness_N_per_m: tuple[float, float, float]
    damping_Ns_per_m: tuple[float, ...]
    mass_kg: float


def support_of(arm) -> Support | None:
    """The support a case's steady arm (case.SteadyArm) asks for, its defaults filled in:
    the tube's estimate where its stiffness is "tube", the tube's mass where none is given,
    SUPPORT_DAMPING_RATIO of critical where no damping is given; None for a rigid hinge.

    >>> from pantoexu.case import SteadyArm
    >>> s = support_of(SteadyArm(1.0, 1.0, 1e7, 0.2))
    >>> round(s.stiffness_N_per_m[2]), round(s.mass_kg, 3)
    (18301, 0.604)
    """
    if arm.support_stiffness_N_per_m is None:
        return None
    tube_k, _, tube_m = default_support()
    k = tube_k if isinstance(arm.support_stiffness_N_per_m, str) else tuple(arm.support_stiffness_N_per_m)
    m = tube_m if arm.registration_mass_kg is None else arm.registration_mass_kg
    c = support_damping(k, m) if arm.support_damping_Ns_per_m is None else tuple(arm.support_damping_Ns_per_m)
    return Support(k, c, m)
