"""The interface every part of the monolithic model offers (pantoexu.dynamics).

A part is one physical piece of the Exudyn system. MonolithicModel builds each part from
the static state and the run's start, then, in this order for every part:

1. ``add_to(mbs)``: add its Exudyn items (nodes, objects, markers, loads);
2. ``index(mbs)``: after ``mbs.Assemble()``, read its coordinates' indices;
3. ``before_step(views, t, step)``: its work before the step that ends at time t [s]
   (step its number), from Exudyn's state (dynamics.views.StateViews); most parts have
   none. The loads that come from the Newton iterate are not set by the parts
   themselves but by dynamics.step_loads, which couples the contact and the droppers.

A part that a moving window hands over also has ``handover(...)``: its state for the next
model (monolithic.Handover collects them).
"""
from __future__ import annotations


class Part:
    """A part of the monolithic model (see the module docstring)."""

    def add_to(self, mbs) -> None:
        raise NotImplementedError

    def index(self, mbs) -> None:
        """Read the part's coordinate indices after Assemble (nothing to read by default)."""

    def before_step(self, views, t: float, step: int) -> None:
        """The part's work before the step ending at t (none by default)."""
