"""Pantograph models behind one interface (pantoexu.pantographs.base.Pantograph).

- :mod:`.base`: what the solvers need from a pantograph — its DOFs' mass, stiffness and
  damping, the head and its strips, the static preload and the stiffness of its static
  rise, its frequency responses and step matrix;
- :mod:`.lumped`: the chain of lumped masses, stage springs and dampers (today's
  three-stage model of a case's [pantograph] is one).

The solvers (passage, step_compliance, dynamics.pantograph, render, bench) use only the
interface; the co-simulation reference has its own pantograph (cosim.PantographBDF) on
purpose. `model_of(spec)` gives the model a case's pantograph asks for.
"""
from .base import Pantograph
from .lumped import LumpedChain, chain_matrix


def model_of(spec, speed_kmh: float = 0.0) -> Pantograph:
    """The model of a case's pantograph (case.PantographSpec) at speed_kmh (its aerodynamic
    uplift)."""
    return LumpedChain.from_spec(spec, speed_kmh)


__all__ = ["LumpedChain", "Pantograph", "chain_matrix", "model_of"]
