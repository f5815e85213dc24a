"""How a monolithic model's run starts, resolved into one object before the model is built.

A run starts in one of five ways (RunStart's constructors):

- ``RunStart()``: pressed on the elastic static catenary (passage.quasi_static_contact),
  what every passage does;
- ``RunStart.from_contact(contact)``: from a static start computed elsewhere (a window
  of the catenary starts from the whole line's);
- ``RunStart.continued(handover)``: going on from the state another model ended in (the
  moving window's next model; the passage must start where that one ended);
- ``RunStart.rigid_wire()``: in contact with the static wire held rigid (no load on the
  catenary);
- ``RunStart.under_head_load(load)``: with a force load(t) [N] on the head along zeta in
  place of the contact (frequency responses).

``preload_force_N`` (any of them): the upper stages' preloads for this contact force in
place of the equilibrium one (a deliberately disturbed start, for tests).

:meth:`RunStart.resolve` turns it into a :class:`Start`: the static contact the parts
are built from, and what each part needs to know of it.
"""
from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np

from ..passage import QuasiStaticContact, quasi_static_contact, rigid_wire_start
from .pantograph import PantographHandover


@dataclasses.dataclass(frozen=True)
class Entry:
    """A pantograph entering the line at a handover (pantoexu.entering): its quasi-static
    contact force [N] and head height above its base along zeta [m] (the state it starts
    from, as a new run's pantograph does), in Handover.pantographs' place for it."""

    force_N: float
    z3_m: float


@dataclasses.dataclass
class Handover:
    """The state a model ends its passage in, for a next model to go on from (the moving
    catenary window, pantoexu.window): the parts' states.

    u, v, a (n_dofs,): the catenary's displacement [m], velocity [m/s] and acceleration
    [m/s^2] in mesh numbering, global axes (DOFs a model did not have: static, at rest);
    pantographs: each one's chain state and set-up (an Entry for one that enters the line
    there: its elements and applied_force are then not used); slack (D,), drop_applied: the slack
    set and the loads it had; elements, applied_force: per pantograph and contact wire,
    the last element and force [N]; start_forces_N: the run's static start forces per
    pantograph; patch_reach: how far the step solve's influences reach [m] per kind of
    load (None: not known); multipliers: the constraints' multipliers (Exudyn's AE
    coordinates; None with a None: the next model has Exudyn compute its accelerations)."""

    u: np.ndarray
    v: np.ndarray
    a: np.ndarray | None
    pantographs: list[PantographHandover]
    slack: np.ndarray
    drop_applied: dict
    elements: list[list]
    applied_force: list[list]
    start_forces_N: np.ndarray
    patch_reach: dict | None = None
    multipliers: np.ndarray | None = None


@dataclasses.dataclass(frozen=True)
class RunStart:
    """How a run starts (the module docstring lists the ways)."""

    contact: QuasiStaticContact | None = None
    handover: Handover | None = None
    rigid: bool = False
    head_load: Callable[[float], float] | None = None
    preload_force_N: float | None = None

    @classmethod
    def from_contact(cls, contact: QuasiStaticContact, preload_force_N: float | None = None) -> "RunStart":
        return cls(contact=contact, preload_force_N=preload_force_N)

    @classmethod
    def continued(cls, handover: Handover) -> "RunStart":
        return cls(handover=handover)

    @classmethod
    def rigid_wire(cls, preload_force_N: float | None = None) -> "RunStart":
        return cls(rigid=True, preload_force_N=preload_force_N)

    @classmethod
    def under_head_load(cls, load: Callable[[float], float]) -> "RunStart":
        return cls(head_load=load)

    def resolve(self, state, pantographs, passages) -> "Start":
        """The start for pantograph models `pantographs` on their passages (the leading
        one first)."""
        return Start(self._contact(state, pantographs, passages), self.handover, self.rigid, self.head_load,
                     self.preload_force_N)

    def _contact(self, state, pantographs, passages) -> QuasiStaticContact:
        n = len(pantographs)
        if self.handover is not None:
            handover = self.handover
            return QuasiStaticContact(np.asarray(handover.start_forces_N, float), np.zeros(n), handover.u,
                                      np.array([p.z3_m if isinstance(p, Entry) else float(p.z0[-1])
                                                for p in handover.pantographs]), ~handover.slack)
        if self.contact is not None:
            return self.contact
        if self.rigid or self.head_load is not None:  # the static wire held rigid
            F, z3 = np.array([rigid_wire_start(state, p, passage, passage.start_m)
                              for p, passage in zip(pantographs, passages)]).T
            return QuasiStaticContact(F, np.zeros(n), state.u, z3, state.taut)
        return quasi_static_contact(state, pantographs, passages[0], passages[0].start_m)


@dataclasses.dataclass(frozen=True)
class Start:
    """A resolved start: the static contact the parts start from, the handover they go on
    from (None: a new run), whether the wire is held rigid, the head's load in place of
    the contact, and the upper stages' preload force [N] of a deliberately disturbed start
    (None: the equilibrium's; preloads_N gives each pantograph's pair)."""

    contact: QuasiStaticContact
    handover: Handover | None
    rigid_wire: bool
    head_load: Callable[[float], float] | None
    preload_force_N: float | None

    @property
    def loads_contact(self) -> bool:
        """Whether the contact loads an elastic catenary (no rigid wire, no head load)."""
        return not self.rigid_wire and self.head_load is None

    def preloads_N(self, k: int) -> tuple[float, float]:
        """Pantograph k's preload forces: the start's contact force (none under a head
        load), and for the upper stages of the leading one the disturbed start's, if any."""
        first = float(self.contact.forces_N[k]) if self.head_load is None else 0.0
        if k > 0 or self.preload_force_N is None:
            return first, first
        return first, self.preload_force_N

    def of_pantograph(self, k: int) -> PantographHandover | None:
        """Pantograph k's handed-over state (None: it starts from the contact, new or entering)."""
        handed = self.handover.pantographs[k] if self.handover is not None else None
        return None if isinstance(handed, Entry) else handed

    def of_contact(self, k: int) -> tuple[list, list] | None:
        if self.of_pantograph(k) is None:
            return None
        return self.handover.elements[k], self.handover.applied_force[k]
