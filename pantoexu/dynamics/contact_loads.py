"""The strip-wire contact's loads in the Exudyn system (method.md 8).

The geometry and the penalty law are pantoexu.contact's; this part puts them into the
model: each contact wire gets NodeCoordinate markers on the coordinates the strip can
reach (within marker_reach_m of the track in plan, marker_margin_m beyond the passage's
ends) and 12 coordinate loads per strip that are re-targeted to the element in contact;
the strip gets the opposite force. Several contact wires (an overlap) each have their own
loads, and each strip carries the sum of its own. The contact points of one pantograph
are numbered strip by strip, each strip's wires in the passage's order: slot
strip * W + wire (`slot`).

The contact is evaluated from the current Newton iterate in the pre-Newton residual,
so it is implicit. Its search starts from the element of the last converged step: only
a converged state moves that start (an iterate far from convergence must not drag the
search along the wire).

Units: N, m; loads in the catenary's nodal frames, the head's force global.
"""
from __future__ import annotations

import math

import numpy as np
from exudyn.utilities import LoadCoordinate

from ..catenary.assemble import node_dofs
from ..catenary.frames import element_to_nodal
from ..catenary.statics import StaticState
from ..contact import WireDofs, contact
from ..errors import SimulationError
from ..pantographs import Pantograph
from ..passage import Passage
from .catenary import CatenaryPart
from .part import Part

MISSING_MARKER = -2  # a coordinate the model has but no marker was made for


class ContactPart(Part):
    """One pantograph's contact loads on every contact wire and their state between steps.

    `elements` (S W,): per strip and wire, the element the search starts from (the last
    converged step's); `applied_force` (S W,) [N] and `applied_at` (element, xi): the loads
    set last."""

    def __init__(self, state: StaticState, passage: Passage, catenary: CatenaryPart, margin_m: float, reach_m: float,
                 rigid_wire: bool, node_forces: bool, handover: tuple[list, list] | None, strips: int = 1):
        """rigid_wire: the wire is held rigid (no load on it); node_forces: the contact
        evaluation computes the wire's nodal loads itself (False: the step solve sets
        them); handover: (elements, applied_force) of the model this one goes on from;
        strips: how many strips the pantograph's head carries."""
        self.state, self.passage, self.catenary = state, passage, catenary
        self.margin_m, self.reach_m = margin_m, reach_m
        self.rigid_wire, self.node_forces = rigid_wire, node_forces
        self.strips, self.n_wires = strips, len(passage.wires)
        n = strips * self.n_wires
        self.elements, self.applied_force = (list(handover[0]), list(handover[1])) if handover else ([0] * n, [0.0] * n)
        self.load_element = [-1] * n
        self.applied_at = [(-1, 0.0)] * n
        self._key_index: dict[tuple, np.ndarray] = {}

    def _passage_nodes(self, wire) -> np.ndarray:
        """Which nodes of a contact wire (n,) lie where the strip passes."""
        passage, track = self.passage, self.state.track
        s = np.arange(max(passage.start_m - self.margin_m, 0.0), min(passage.end_m + self.margin_m, track.length_m) + 0.5, 0.5)
        s[-1] = min(s[-1], track.length_m)
        xy_track = track.position(s)[:, :2]
        xy = wire.x0[:, :2]
        box = np.flatnonzero(((xy >= xy_track.min(axis=0) - self.reach_m) &
                              (xy <= xy_track.max(axis=0) + self.reach_m)).all(axis=1))
        near = np.zeros(len(wire.nodes), bool)
        d2 = ((xy[box, None] - xy_track[None]) ** 2).sum(axis=2)
        near[box] = d2.min(axis=1) <= self.reach_m ** 2
        return near

    def add_to(self, mbs) -> None:
        """Markers on the wires' coordinates the strip can reach (-1: a coordinate the model
        does not have, MISSING_MARKER: one it has but without a marker) and 12 loads per
        wire (none for a wire held entirely outside a catenary window)."""
        local = self.catenary.local
        self.mbs = mbs
        self.wire_markers = []
        self.wire_mesh_dofs = [node_dofs(w.nodes) for w in self.passage.wires]  # (n, 6) per wire
        for w, dofs in zip(self.passage.wires, self.wire_mesh_dofs):
            marks = np.where(local[dofs] >= 0, MISSING_MARKER, -1)
            near = self._passage_nodes(w)
            for idx in zip(*np.nonzero((local[dofs] >= 0) & near[:, None])):
                marks[idx] = int(self.catenary.marker(int(dofs[idx])))
            self.wire_markers.append(marks)
        self.wire_loads = []  # per slot (strip, wire)
        for _ in range(self.strips):
            for marks in self.wire_markers:
                any_marker = int(marks[marks >= 0][0]) if (marks >= 0).any() else None
                self.wire_loads.append([mbs.AddLoad(LoadCoordinate(markerNumber=any_marker, load=0.0))
                                        for _ in range(12)] if any_marker is not None else [])

    def index(self, mbs) -> None:
        """Where each wire's nodal values are read from Exudyn's coordinates (what a DOF the
        model does not have stays at: zero at supports, static outside a window), and each
        wire node's global -> nodal axes (6, 6)."""
        catenary = self.catenary
        self.wire_dofs = [WireDofs(catenary.gidx[d], catenary.model_catenary.u[d], catenary.model_catenary.frames.R[w.nodes])
                          for w, d in zip(self.passage.wires, self.wire_mesh_dofs)]
        self.wire_to_nodal = [catenary.model_catenary.frames.blocks(w.nodes) for w in self.passage.wires]

    def slot(self, strip: int, wire: int) -> int:
        """Where strip `strip`'s contact with wire `wire` is in a list of contact points."""
        return strip * self.n_wires + wire

    def evaluate(self, q, t: float, A: np.ndarray, r_strips: np.ndarray, pantograph: Pantograph,
                 converged: bool = False):
        """Contact points (pantoexu.contact.ContactPoint or None) of every wire with each
        strip of `pantograph`'s head, its DOFs at r_strips (S, 3) in the base frame A, from
        coordinates q at time t; by slot."""
        zeta = A[:, 2]
        passage = self.passage
        pts = []
        for strip, r in enumerate(r_strips):
            ra, rb = pantograph.strip_ends(r, A, strip)
            for w_i, (wire, dofs) in enumerate(zip(passage.wires, self.wire_dofs)):
                slot = len(pts)
                cp = contact(wire, dofs, q, ra, rb, zeta, passage.contact_stiffness, passage.wire_radius_m,
                             self.elements[slot], loads=self.node_forces)
                if cp is not None and cp.on_strip and not self.wire_loads[slot]:
                    raise SimulationError(f"the strip touches contact wire {w_i} at t = {t:.4f} s, but the model "
                                          f"does not load that wire: it is outside the catenary window (make the "
                                          f"window larger) or more than {self.reach_m} m from the track")
                pts.append(cp)
                if cp is not None and converged:
                    self.elements[slot] = cp.element
        return pts

    def apply(self, pts, zeta: np.ndarray, strip_forces: list[int]) -> None:
        """Set the wires' loads of the contact points (by slot) and each strip's load
        (strip_forces: its Exudyn load number)."""
        mbs = self.mbs
        totals = np.zeros((self.strips, 3))
        for slot, cp in enumerate(pts):
            w_i = slot % self.n_wires
            loads = self.wire_loads[slot]
            if cp is None or self.rigid_wire or not cp.on_strip:  # no force on this wire
                for ld in loads:
                    mbs.SetLoadParameter(ld, 'load', 0.0)
                continue
            marks = self.wire_markers[w_i][cp.element:cp.element + 2].ravel()
            if self.load_element[slot] != cp.element:
                if (marks == MISSING_MARKER).any():
                    raise SimulationError(f"the strip touches contact wire {w_i} at element {cp.element}, outside "
                                          f"the stretch the model loads (options.ModelOptions.marker_margin_m, "
                                          f"marker_reach_m)")
                for ld, mk in zip(loads, marks):
                    if mk >= 0:
                        mbs.SetLoadParameter(ld, 'markerNumber', int(mk))
                self.load_element[slot] = cp.element
            forces = element_to_nodal(self.wire_to_nodal[w_i][cp.element:cp.element + 2], cp.node_forces)
            for ld, mk, f in zip(loads, marks, forces.tolist()):
                mbs.SetLoadParameter(ld, 'load', f if mk >= 0 else 0.0)
        for slot, cp in enumerate(pts):
            self.applied_force[slot] = cp.force_N if cp is not None and not self.rigid_wire else 0.0
            self.applied_at[slot] = (cp.element, cp.xi) if cp is not None else (-1, 0.0)
            if cp is not None:
                totals[slot // self.n_wires] -= cp.force_N * zeta
        for load, total in zip(strip_forces, totals.tolist()):
            mbs.SetLoadParameter(load, 'loadVector', total)

    def mismatch(self, pts) -> float:
        """Largest difference [N] between the contact loads set last and those of points
        `pts` (forces, and their shift along the element; inf if the element changed)."""
        off = 0.0
        for w, cp in enumerate(pts):
            f = cp.force_N if cp is not None and cp.on_strip else 0.0
            off = max(off, abs(f - self.applied_force[w]))
            if f > 0.0:
                e, xi = self.applied_at[w]
                if e != cp.element:
                    return math.inf
                off = max(off, f * abs(xi - cp.xi))
        return off

    def key(self, q, pts, strip_xyz: np.ndarray) -> bytes:
        """The coordinates a contact evaluation depends on (strips and crossing elements)."""
        elements = tuple(-1 if cp is None else cp.element for cp in pts)
        idx = self._key_index.get(elements)
        if idx is None:
            wire_dofs = self.wire_dofs * self.strips
            idx = np.concatenate([strip_xyz.ravel()] + [d.index[e:e + 2].ravel() for d, e in zip(wire_dofs, elements)
                                                        if e >= 0])
            idx = self._key_index[elements] = idx[idx >= 0]
        return q.take(idx).tobytes()
