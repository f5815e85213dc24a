"""The loads the model sets from the Newton iterate: contact forces and slack droppers' loads.

Every pantograph's contacts and the droppers are solved together: they are coupled
through the catenary (a train's pantographs far apart only through the dropper loads
between them, in practice not at all) and each head's contacts through that head.

In Exudyn's pre-Newton residual function the contact (dynamics.contact_loads) and the
slack droppers' compensating loads (dynamics.droppers) are evaluated from the current
iterate, so they are implicit. With the step solve (step_compliance) they are solved
together with the step's linear model: in a step's first iteration from the
predictor's own Newton step (the catenary's share through the influences, the
pantograph's through its step matrix), so most steps converge after one solve. Exudyn's
convergence check after that solve keeps those loads; the post-Newton function compares
them with the converged state's and repeats the step if they differ by more than
predicted_load_tol_N, or if the slack set changed (Exudyn's discontinuous iteration, as
the published scheme iterates f^d).

With a prescribed head load (a frequency response) the contact is replaced by that load.
"""
from __future__ import annotations

import numpy as np

from ..contact import nodal_load
from ..options import ModelOptions
from ..passage import Passage
from ..step_compliance import ContactLoad, StepCompliance
from .contact_loads import ContactPart
from .droppers import DropperPart
from .pantograph import PantographPart


class StepLoads:
    """The pre- and post-Newton work on the contacts (one ContactPart per pantograph) and
    the droppers' loads.

    `predictions_refused`: steps repeated because the converged state did not confirm the
    loads predicted in their first iteration. `last_contact`: the last evaluation, (t, its
    coordinates' key, [(points, head position, strip normal) per pantograph]), which the
    record reuses."""

    def __init__(self, passage: Passage, pantographs: list[PantographPart], contacts: list[ContactPart],
                 droppers: DropperPart, compliance: StepCompliance | None, options: ModelOptions, head_load=None):
        self.passage, self.pantographs, self.contacts, self.droppers = passage, pantographs, contacts, droppers
        self.compliance, self.options, self.head_load = compliance, options, head_load
        self.predictions_refused = 0
        self.last_contact = None
        self._predicted = False  # the last pre-Newton call solved the loads from a predictor
        self._kept_prediction = False  # the iterate Exudyn checks has the predicted loads

    def evaluate_contact(self, q, t, converged: bool = False) -> list[tuple]:
        """Per pantograph: the contact points of every wire its strips cross (by slot:
        ContactPart.slot), the head's position and the strip normal, from coordinates q at
        time t."""
        out = []
        for part, contact in zip(self.pantographs, self.contacts):
            A = part.motion.frame_at(t)
            pts = contact.evaluate(q, t, A, part.strip_points(q), part.pantograph, converged)
            out.append((pts, part.head(q), A[:, 2]))
        return out

    def _key(self, q, evaluated) -> bytes:
        return b"".join(c.key(q, e[0], p.strip_xyz) for c, e, p in zip(self.contacts, evaluated, self.pantographs))

    def _evaluated(self, q, t):
        evaluated = self.evaluate_contact(q, t)
        self.last_contact = (t, self._key(q, evaluated), evaluated)
        return evaluated

    def pre_newton(self, views, t, newton_it: int, disc_it: int) -> None:
        """Set the droppers' and the contacts' loads for the residual of iterate `views`."""
        if newton_it == 1 and disc_it == 0 and self._predicted:
            # the convergence check of a predicted step: the loads stay; post_newton
            # checks them against the converged state
            self._kept_prediction, self._predicted = True, False
            return
        self._kept_prediction = False
        q, v = views.q, views.v
        idx, comp = self.droppers.loads(q, v)
        if self.head_load is not None:
            self.droppers.apply(idx, comp)
            for part in self.pantographs:  # shared equally by the strips
                f = float(self.head_load(t)) / len(part.strip_forces) * part.motion.frame_at(t)[:, 2]
                for load in part.strip_forces:
                    part.mbs.SetLoadParameter(load, 'loadVector', f.tolist())
            return
        # an iterate off the strip carries no contact force there; a converged state off
        # the strip stops the run (the model's record)
        evaluated = self._evaluated(q, t)
        self._predicted = self.compliance is not None and newton_it == 0
        if self.compliance is not None:
            # first iteration: the predictor has not responded to any load yet
            evaluated, idx, comp = self._solve(views, evaluated, idx, comp, t, predictor=newton_it == 0)
        self.droppers.apply(idx, comp)
        for contact, part, (pts, _, zeta) in zip(self.contacts, self.pantographs, evaluated):
            contact.apply(pts, zeta, part.strip_forces)

    def _solve(self, views, evaluated: list, idx, comp, t, predictor: bool):
        """Contact forces, the slack set and the slack droppers' loads of the step's linear
        model, the slack set predicted among the slack droppers and the candidates (the
        post-Newton check still decides it). predictor: the iterate has not responded to
        any load (a step's first iteration). Returns the evaluations with their points'
        loads, the slack droppers and their loads."""
        q, v, a = views.q, views.v, views.a
        s = float(self.passage.s_at(t))
        cand, cand_forces = self.droppers.candidates(q, v, s if len(self.pantographs) == 1 else
                                                     [s - off for off in self.passage.offsets_m])
        both, drops = self.droppers.step_loads(idx, comp, cand, cand_forces)
        wires = self.passage.wires
        on, contacts = [], []
        for p, ((pts, _, zeta), contact) in enumerate(zip(evaluated, self.contacts)):
            for slot, cp in enumerate(pts):
                if cp is not None and cp.on_strip:
                    w = slot % len(wires)
                    on.append((p, slot))
                    contacts.append(ContactLoad(cp.gap_m, contact.applied_force[slot],
                                                self.compliance.element(w, wires[w], cp.element, zeta), cp.xi, p,
                                                slot // len(wires)))
        state = None
        if predictor:
            n = self.droppers.catenary.n
            state = (q[:n], v[:n], a[:n])
            heads = [part.head_step(views, ev[2], t) for part, ev in zip(self.pantographs, evaluated)]
            for c in contacts:  # the predictor's own step, without the contact loads
                c.gap_m -= heads[c.pantograph][c.strip]
                c.applied_N = 0.0
        forces, loads, slack = self.compliance.solve(contacts, drops, self.passage.contact_stiffness,
                                                     self.options.droppers.slack_tol_N, state)
        self.droppers.slack[both] = slack
        points = [list(pts) for pts, _, _ in evaluated]  # the evaluated points stay as they were
        for (p, slot), f in zip(on, forces.tolist()):
            cp = points[p][slot]
            points[p][slot] = cp.loaded(f, nodal_load(wires[slot % len(wires)], cp.element, cp.xi, f * evaluated[p][2]))
        for pts in points:  # off the strip: no load
            for w, cp in enumerate(pts):
                if cp is not None and cp.node_forces is None:
                    pts[w] = cp.loaded(cp.force_N, np.zeros(12))
        return [(pts, r3, zeta) for pts, (_, r3, zeta) in zip(points, evaluated)], both[slack], loads[slack]

    def post_newton(self, views, t) -> float:
        """After a converged step: 1.0 to repeat it (a predicted load the converged state
        does not confirm: loads re-solved in every iteration then), else the number of
        droppers whose state changed (a change repeats the step too)."""
        q, v = views.q, views.v
        N = self.droppers.forces(q, v)
        kept, self._kept_prediction = self._kept_prediction, False
        if kept and self._prediction_error(q, t, N) > self.options.newton.predicted_load_tol_N:
            self.predictions_refused += 1
            return 1.0
        return float(self.droppers.after_newton(N))

    def _prediction_error(self, q, t, N) -> float:
        """Largest difference [N] between the loads set from the first iteration's
        prediction and the converged state's (contact forces and their shift along the
        element, slack droppers' loads)."""
        evaluated = self._evaluated(q, t)
        off = max(c.mismatch(e[0]) for c, e in zip(self.contacts, evaluated))
        for d, c in self.droppers.applied.items():
            off = max(off, abs(float(N[d]) - c))
        return off

    def converged_contact(self, q, t) -> list[tuple]:
        """The contacts at the accepted state of the step ending at t: the last residual's
        evaluation when the coordinates are unchanged since (Exudyn accepts the iterate of
        its last residual), else evaluated again. Per pantograph (points, r3, zeta)."""
        last = self.last_contact
        if last is not None and last[0] == t and last[1] == self._key(q, last[2]):
            for contact, (pts, _, _) in zip(self.contacts, last[2]):
                for w_i, cp in enumerate(pts):
                    if cp is not None:
                        contact.elements[w_i] = cp.element
            return last[2]
        return self.evaluate_contact(q, t, converged=True)
