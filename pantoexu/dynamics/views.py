"""Views of Exudyn's current state, shared by the model's parts during a run."""
from __future__ import annotations


class StateViews:
    """Exudyn's current coordinates q, velocities v, accelerations a and multipliers lam
    (the ODE2 and AE vectors) as numpy views: Exudyn updates them in place during the
    solve, and each Get...(copy=False) costs 0.6-2 us (13 per curved step). `check()`,
    called once per step, binds them again if Exudyn ever moves its state."""

    def __init__(self, mbs):
        self.mbs = mbs
        self.bind()

    def bind(self) -> None:
        sd = self.mbs.systemData
        self.q, self.v = sd.GetODE2Coordinates(copy=False), sd.GetODE2Coordinates_t(copy=False)
        self.a, self.lam = sd.GetODE2Coordinates_tt(copy=False), sd.GetAECoordinates(copy=False)
        self._address = self._q_address()

    def _q_address(self) -> int:
        return self.mbs.systemData.GetODE2Coordinates(copy=False).__array_interface__["data"][0]

    def check(self) -> None:
        """Bind again if Exudyn's coordinates are no longer where the views point (they
        are, in Exudyn 1.13.6)."""
        if self._q_address() != self._address:
            self.bind()
