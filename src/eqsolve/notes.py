"""Notes: facts a run tells its user that are neither errors nor warnings (a case folder
that could not be read back and is solved again, --jobs capped to the machine).

    note(text)            hand text to the current sink (none: dropped)
    notes_to(sink)        a context in which sink(text) receives every note

The command line's sink prints one `eqsolve: note: <text>` line on stderr; in Python
the default is silence, and a caller who wants the notes passes its own sink.
"""

from __future__ import annotations

import contextlib
import contextvars

_SINK = contextvars.ContextVar("eqsolve_note_sink", default=None)


def note(text: str) -> None:
    sink = _SINK.get()
    if sink is not None:
        sink(" ".join(str(text).split()))


@contextlib.contextmanager
def notes_to(sink):
    token = _SINK.set(sink)
    try:
        yield
    finally:
        _SINK.reset(token)
