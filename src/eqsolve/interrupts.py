"""Ctrl-C and SIGTERM: a run stops within about a second, also inside an IPOPT solve,
and says so in one line (docs/robustness.md).

Python's own SIGINT handler raises KeyboardInterrupt wherever the main thread is. Inside
a solve that is a Python callback called by CasADi (the compiled NLP's kernels, the
IPOPT iteration callback): CasADi catches the exception as an evaluation error, IPOPT
backs off and retries, and the run goes on as if nothing had happened. So while
handling() is in force the handler only raises where that cannot happen:

  * in plain Python code it raises Interrupted at once;
  * inside a CasADi call (a casadi frame on the stack) it records the signal and
    returns; IPOPT's iteration callback (methods/nlp/stop.py) sees it and asks IPOPT
    to stop, and check(), called when the solver returns, raises Interrupted;
  * inside deferred() (the moves that put a run's files in place, which must finish
    or be undone whole) it records the signal, and the block's owner acts on it.

Interrupted is a KeyboardInterrupt, so code that lets Ctrl-C through lets it through;
its exit_code is 130 for SIGINT and 143 for SIGTERM (128 + the signal's number).
"""

from __future__ import annotations

import contextlib
import signal
import threading


class Interrupted(KeyboardInterrupt):
    """The run was interrupted by signal `signum`."""

    def __init__(self, signum=signal.SIGINT):
        super().__init__(f"interrupted by {signal.Signals(signum).name}")
        self.signum = int(signum)

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


_state = {"signum": None, "deferred": 0}


def requested():
    """The number of the signal received since handling() began, or None."""
    return _state["signum"]


def check() -> None:
    """Raise Interrupted if a signal has been received (and not raised yet)."""
    signum = _state["signum"]
    if signum is not None and not _state["deferred"]:
        raise Interrupted(signum)


def _inside_casadi(frame) -> bool:
    while frame is not None:
        name = frame.f_globals.get("__name__", "")
        if name == "casadi" or name.startswith("casadi."):
            return True
        frame = frame.f_back
    return False


def _handler(signum, frame):
    _state["signum"] = signum
    if _state["deferred"] or _inside_casadi(frame):
        return  # acted on where it is safe (module doc)
    raise Interrupted(signum)


@contextlib.contextmanager
def deferred():
    """A block that a signal does not break into: it is recorded, and check() after the
    block (or requested() inside it) tells the owner."""
    _state["deferred"] += 1
    try:
        yield
    finally:
        _state["deferred"] -= 1


@contextlib.contextmanager
def handling(signals=(signal.SIGINT, signal.SIGTERM), only_default=False):
    """Install the handler for `signals` within the block (main thread only; elsewhere
    the block runs unchanged). only_default: leave a signal alone whose handler is not
    Python's default (a program embedding eqsolve that handles Ctrl-C itself)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    saved = {}
    for s in signals:
        current = signal.getsignal(s)
        if only_default and current not in (signal.default_int_handler, signal.SIG_DFL):
            continue
        if current is _handler:
            continue  # an outer block has it
        saved[s] = current
        signal.signal(s, _handler)
    outer = _state["signum"]
    if saved:
        _state["signum"] = None
    try:
        yield
    finally:
        for s, h in saved.items():
            signal.signal(s, h)
        if saved:
            _state["signum"] = outer
