"""Interrupts (SIGINT, SIGTERM) that stop a run cleanly, never as a simulation failure.

Exudyn calls pantoexu's Python user functions from inside its solver and turns any
exception raised there — a KeyboardInterrupt too — into a solver failure with a stack
dump. So while a passage is simulated the signals are *deferred*: the handler only
records the signal, the solvers poll :func:`pending` once per step (Exudyn's pre-step
function stops the solve by returning False) and then raise
:class:`~pantoexu.errors.Interrupted` with the time and place they stopped at.

Outside :func:`deferred` a signal raises Interrupted at once when :func:`handled` is in
force (the command line), or behaves as Python's default otherwise (a plain
KeyboardInterrupt for SIGINT; SIGTERM kills the process, unless a handler of the
caller's is installed, which deferred() then defers as well).

>>> import signal
>>> from pantoexu import interrupt
>>> with interrupt.handled(), interrupt.deferred():
...     signal.raise_signal(signal.SIGTERM)   # recorded, not raised
...     interrupt.pending()
15
>>> interrupt.pending() is None               # cleared when the deferred block ends
True
"""
from __future__ import annotations

import contextlib
import signal
import threading

from .errors import Interrupted

_SIGNALS = (signal.SIGINT, signal.SIGTERM)
_pending: int | None = None


def pending() -> int | None:
    """The signal received while deferred (None: none)."""
    return _pending


def check(t_s: float, s_m: float | None = None) -> None:
    """Raise Interrupted at simulated time t_s [s] (position s_m [m]) if a signal is pending."""
    if _pending is not None:
        raise Interrupted(_pending, t_s, s_m)


def _raise(signum, frame):
    raise Interrupted(signum)


def _record(signum, frame):
    global _pending
    if _pending is None:
        _pending = signum


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextlib.contextmanager
def handled():
    """SIGINT and SIGTERM raise Interrupted (for the command line). A signal the process
    was started to ignore (SIGINT of a background job) stays ignored."""
    if not _in_main_thread():
        yield
        return
    old = {s: signal.getsignal(s) for s in _SIGNALS}
    for s, h in old.items():
        if h is not signal.SIG_IGN:
            signal.signal(s, _raise)
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


@contextlib.contextmanager
def deferred():
    """Inside: SIGINT (and SIGTERM where a Python handler is installed) are recorded for
    the solvers to poll, not raised. Nested use is allowed; the outermost clears."""
    global _pending
    if not _in_main_thread():
        yield
        return
    old = {s: signal.getsignal(s) for s in _SIGNALS}
    for s, h in old.items():
        if h not in (signal.SIG_IGN, signal.SIG_DFL, None) and h is not _record:
            signal.signal(s, _record)
    outermost = all(h is not _record for h in old.values())
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        if outermost:
            _pending = None
