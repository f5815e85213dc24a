"""The turbulent wind's drag in the Exudyn system (pantoexu.wind, method.md 12).

The mean wind is in the static state (its blow-out, its constant load f0 and its
aerodynamic damping in C), so the catenary's ObjectGenericODE2 carries it already. The
turbulent part is a load in time: before every step its value at the step's end is
written into that object's forceVector, f0 + f_mean (factor per node), in the
coordinates' nodal frames. Setting the vector costs ~0.04 ms per step at 12 000
coordinates (notes/performance.md has what a turbulent run costs against a calm one).
"""
from __future__ import annotations

import numpy as np

from ..catenary.statics import StaticState
from ..passage import Passage, train_time_s
from .catenary import CatenaryPart
from .part import Part


class WindPart(Part):
    """The turbulent drag on the catenary's free coordinates; `active` False without
    turbulence (then it does nothing)."""

    def __init__(self, state: StaticState, catenary: CatenaryPart, passage: Passage):
        self.state, self.passage, self.drag, self.catenary = state, passage, state.turbulence, catenary
        model_catenary = catenary.model_catenary
        self.active = self.drag is not None
        if not self.active:
            return
        g = model_catenary.frames.to_nodal(self.drag.f_mean)[model_catenary.free]
        self.coords = np.flatnonzero(g)  # the loaded coordinates (translations of wire nodes)
        self.g = g[self.coords]
        self.nodes = model_catenary.free[self.coords] // 6
        self.f0 = np.asarray(model_catenary.f0, float)
        self.mbs = self.object = None

    def add_to(self, mbs) -> None:
        """Nothing of its own: it writes the catenary object's force vector."""
        self.mbs, self.object = mbs, self.catenary.object

    def load(self, t: float) -> np.ndarray:
        """The catenary object's force vector at model time t: f0 plus the turbulent drag."""
        f = self.f0.copy()
        t_train = float(train_time_s(self.state, self.passage, t))
        f[self.coords] += self.g * self.drag.factor(t_train, self.nodes)
        return f

    def before_step(self, views, t: float, step: int) -> None:
        """Set the load for the step that ends at t."""
        if self.active:
            self.mbs.SetObjectParameter(self.object, "forceVector", self.load(t))
