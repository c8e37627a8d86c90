"""How every command line of the project ends when its reader goes away (``... | head``).

Python ignores SIGPIPE, so a write to a closed pipe raises :class:`BrokenPipeError`: at the
write itself when standard output is unbuffered or flushed, else at the next flush, which may
be the interpreter's own at exit, outside any ``try`` (and then Python prints "Exception
ignored" and exits with 120). So an entry point runs its body through :func:`guarded`, which
flushes standard output before returning (an ``argparse`` help or usage message included) and
turns a broken pipe into :func:`closed_output`: the standard streams are pointed at
``/dev/null`` so nothing more is printed, and the status is that of a process ended by
SIGPIPE, 141, as a shell reports for other tools in a pipeline. Results a job has written to
disk are complete files (they are written atomically); a run cut this way resumes like an
interrupted one.

Examples
--------
>>> import os, subprocess, sys
>>> env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
>>> child = subprocess.Popen([sys.executable, "-m", "gametheory", "catalog"],
...                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
>>> child.stdout.close()  # the reader goes away before the first line
>>> child.stderr.read(), child.wait()
(b'', 141)
"""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Callable

__all__ = ["closed_output", "guarded"]


def guarded(body: Callable[[], int]) -> int:
    """Run a command's ``body`` and flush standard output; return its status, or 141 (silently)
    if the reader of standard output went away. A ``SystemExit`` from ``body`` (``--help``)
    passes through once its output is flushed."""
    try:
        try:
            return body()
        finally:
            sys.stdout.flush()
    except BrokenPipeError:
        return closed_output()


def closed_output() -> int:
    """Silence the standard streams after a reader closed one; return 141 (128 + SIGPIPE)."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    for stream in (sys.stdout, sys.stderr):
        try:
            os.dup2(devnull, stream.fileno())
        except (AttributeError, OSError, ValueError):
            pass  # not a file descriptor (a test's StringIO)
    os.close(devnull)
    return 128 + int(signal.SIGPIPE)
