"""Interrupts held back while work must not be cut in half.

Ctrl-C (SIGINT) and SIGTERM normally raise KeyboardInterrupt wherever Python happens to be. Some
places cannot take that: Blender's start-up scripts and property callbacks (loading Blender's module,
registering, opening a .blend) catch the exception, print it and go on half-initialised, and at
times crash the process; replacing a set of report files or a .blend must either happen whole or
not at all. :func:`held_interrupts` records such signals instead and acts on them when the block
ends: KeyboardInterrupt for SIGINT, the previous handler (by default: termination) for SIGTERM.
Only the main thread can install signal handlers; elsewhere the block runs unprotected.
"""

from __future__ import annotations

import os
import signal
import threading
from contextlib import contextmanager

HELD = tuple(s for s in (getattr(signal, "SIGINT", None), getattr(signal, "SIGTERM", None)) if s is not None)


class Pending:
    """The signals received while held, in order; ``check()`` acts on the first one now."""

    def __init__(self):
        self.signals: list[int] = []
        self._previous: dict[int, object] = {}

    def __bool__(self):
        return bool(self.signals)

    def check(self):
        """Raise (or terminate) for a held signal now, inside the block, at a point of our choosing."""
        if self.signals:
            self._deliver(self.signals[0])

    def _deliver(self, signum: int):
        previous = self._previous.get(signum, signal.SIG_DFL)
        if signum == signal.SIGINT and previous in (signal.default_int_handler, signal.SIG_DFL):
            raise KeyboardInterrupt
        if callable(previous):
            previous(signum, None)
        elif previous == signal.SIG_DFL:
            signal.signal(signum, signal.SIG_DFL)
            os.kill(os.getpid(), signum)


@contextmanager
def held_interrupts():
    """Hold SIGINT and SIGTERM for the block (see the module docstring); yields a :class:`Pending`.

    On leaving, the first held signal is acted on (after the handlers are restored), unless the
    block raised already."""
    pending = Pending()
    if threading.current_thread() is not threading.main_thread():
        yield pending
        return

    def hold(signum, _frame):
        pending.signals.append(signum)

    for signum in HELD:
        pending._previous[signum] = signal.signal(signum, hold)
    try:
        yield pending
    finally:
        for signum, previous in pending._previous.items():
            signal.signal(signum, previous)
    if pending.signals:
        pending._deliver(pending.signals[0])
