"""Progress of a run on stderr: the `progress` callable that solve_curve calls per state."""

from __future__ import annotations

import math
import sys
import time


class Progress:
    """callable(done, total, heel_deg), called by a solver after each state.

    On a terminal: one bar redrawn in place with \\r,
        [########------------]  8/19  heel +35.0 deg  12.3 s
    elsewhere (a pipe, a log file): one plain line per state, so logs stay readable,
        eqsolve: state 8/19 heel +35.0 deg done, 12.3 s
    enabled=False (--quiet) writes nothing.
    """

    WIDTH = 20  # characters of the bar

    def __init__(self, stream=None, enabled=True, clock=time.monotonic):
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled
        self.clock = clock
        self.t0 = clock()
        try:
            self.tty = bool(self.stream.isatty())
        except (AttributeError, ValueError):
            self.tty = False
        self._drawn = False

    def __call__(self, done, total, heel_deg):
        if not self.enabled:
            return
        elapsed = self.clock() - self.t0
        h = float("nan") if heel_deg is None else float(heel_deg)
        # a free heel that found no attitude (capsize) has no heel to show
        heel = f"heel {h + 0.0:+6.1f} deg" if math.isfinite(h) else "heel free (none found)"
        if self.tty:
            filled = int(self.WIDTH * done / total) if total else self.WIDTH
            bar = "#" * filled + "-" * (self.WIDTH - filled)
            self.stream.write(f"\r[{bar}] {done:>3}/{total}  {heel}  {elapsed:7.1f} s")
            self._drawn = True
        else:
            self.stream.write(f"eqsolve: state {done}/{total} {heel} done, {elapsed:.1f} s\n")
        self.stream.flush()

    def close(self):
        """End the bar's line (terminal only), so later output starts on a fresh line."""
        if self.enabled and self.tty and self._drawn:
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = False
