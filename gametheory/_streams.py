"""How every command line of the project ends when its reader goes away (``... | head``).

Python ignores SIGPIPE, so a write to a closed pipe raises :class:`BrokenPipeError`, and the
interpreter's last flush of standard output raises it again while shutting down. A command
catches the first one and returns :func:`closed_output`: the standard streams are pointed at
``/dev/null`` so nothing more is printed, and the status is that of a process ended by SIGPIPE,
141, as a shell reports for other tools in a pipeline. Results a job has written to disk are
complete files (they are written atomically); a run cut this way resumes like an interrupted one.

Examples
--------
>>> import subprocess, sys
>>> child = subprocess.Popen([sys.executable, "-m", "gametheory", "catalog"],
...                          stdout=subprocess.PIPE, stderr=subprocess.PIPE)
>>> child.stdout.close()  # the reader goes away before the first line
>>> child.stderr.read(), child.wait()
(b'', 141)
"""

from __future__ import annotations

import os
import signal
import sys

__all__ = ["closed_output"]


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
