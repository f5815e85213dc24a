"""The errors a run can end in, apart from a fault in the case (case.CaseError).

- :class:`UsageError`: an option the command line cannot take. Exit code 2.
- :class:`SimulationError`: the run itself failed (went unstable, left the wire, the
  solver did not converge); the message says what, when and where. Exit code 3.
- :class:`UserItemError`: an Exudyn item of the user's own failed, not the simulation.
- :class:`Interrupted`: SIGINT or SIGTERM stopped the run (pantoexu.interrupt). It is a
  KeyboardInterrupt, so ``except Exception`` does not swallow it. Exit code 128 + signal.
"""
from __future__ import annotations

import signal


class UsageError(Exception):
    """Options that do not go together, or a value an option cannot take (exit status 2,
    like a bad case)."""


class SimulationError(RuntimeError):
    """A run that went unstable or off the wire: the message says what, when and where."""


class UserItemError(RuntimeError):
    """An item of the user's own in the Exudyn system (added through on_build or
    model.mbs: a sensor, a load, a user function) that Exudyn refused or that failed: a
    mistake in that item, not in the simulation."""


class Interrupted(KeyboardInterrupt):
    """A run stopped by a signal. t_s, s_m: the simulated time and the pantograph's
    position where it stopped (None: before the dynamics started)."""

    def __init__(self, signum: int = signal.SIGINT, t_s: float | None = None, s_m: float | None = None):
        self.signum, self.t_s, self.s_m = int(signum), t_s, s_m
        super().__init__(self.message)

    @property
    def message(self) -> str:
        if self.t_s is None:
            return "interrupted before the simulation started (during the static initialisation)"
        where = f" (s = {self.s_m:.1f} m)" if self.s_m is not None else ""
        return f"interrupted at t = {self.t_s:.3f} s{where}"

    @property
    def exit_code(self) -> int:
        """The shell's convention: 130 for SIGINT, 143 for SIGTERM."""
        return 128 + self.signum

    def at(self, t_s: float, s_m: float | None = None) -> "Interrupted":
        """The same interrupt, placed at simulated time t_s and position s_m."""
        return Interrupted(self.signum, t_s, s_m)
