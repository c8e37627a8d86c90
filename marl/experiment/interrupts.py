"""Clean stops on SIGINT and SIGTERM.

While :func:`handling` is active, SIGINT and SIGTERM raise :class:`Interrupted` in the main
thread. Python runs signal handlers between bytecodes, so the exception can land where Python
cannot pass it on and drops it: inside a callback that native code calls through cffi (the
soccer world's ball deceleration), a hook around ``os.fork`` (logging registers one), a
``__del__`` method, a weakref callback. Two guards keep such a signal from being lost
(RUN-STOP-1 in ``proofs_notes/experiments.md``):

* where the drop can be foreseen the handler does not raise but records the signal, which the
  next :func:`check` raises: inside the callbacks registered with :func:`defer_inside`, and
  inside a :func:`deferred` block, which raises it when the block ends (code that forks runs in
  one);
* an :class:`Interrupted` that Python drops anyway reaches ``sys.unraisablehook``, which the
  block replaces: the signal is recorded there (and not printed) for the next :func:`check`.

Long loops call :func:`check` at safe points (once per control step, once per wait of the
executors), and the outermost :func:`handling` block calls it when it ends, so a run stops
within one step of the signal whatever it was doing, and never finishes as if no signal had
come. A signal raised and caught is not raised again.

A command line ends an interrupted run with :func:`exit_process`, which skips the interpreter's
teardown, so the process is gone a fraction of a second after the signal.

Examples
--------
>>> check()  # nothing pending
>>> with handling():
...     pending()
0
>>> import os, signal
>>> with handling():
...     with deferred():
...         os.kill(os.getpid(), signal.SIGINT)
...         pending()
...     print("not reached")
Traceback (most recent call last):
    ...
marl.experiment.interrupts.Interrupted: interrupted by SIGINT
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import CodeType, FrameType, ModuleType
from typing import Any, NoReturn

__all__ = [
    "Interrupted", "check", "defer_inside", "deferred", "exit_code", "exit_process", "handling",
    "pending",
]

_SIGNALS = (signal.SIGINT, signal.SIGTERM)
_pending = 0
#: How many :func:`handling` blocks are open (only the outermost installs the handlers).
_depth = 0
#: How many :func:`deferred` blocks are open.
_deferring = 0


class Interrupted(BaseException):
    """A run was stopped by a signal; ``signum`` says which.

    A ``BaseException`` (like ``KeyboardInterrupt``), so ``except Exception`` in a task does not
    swallow it.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(f"interrupted by {signal.Signals(signum).name}")
        self.signum = int(signum)


def exit_code(signum: int) -> int:
    """The shell's exit status for a process stopped by ``signum``: 130 for SIGINT, 143 for
    SIGTERM."""
    return 128 + int(signum)


def pending() -> int:
    """The signal received and not yet raised by :func:`check`, or 0."""
    return _pending


def check() -> None:
    """Raise :class:`Interrupted` if a signal arrived (and was perhaps swallowed)."""
    global _pending
    if _pending:
        signum, _pending = _pending, 0
        raise Interrupted(signum)


#: Code objects and file-path prefixes of functions that native code calls back (see
#: :func:`defer_inside`): a signal landing in one of them is only recorded, never raised there.
_deferred_codes: set[CodeType] = set()
_deferred_paths: list[str] = []


def defer_inside(*functions: Callable[..., object], packages: tuple[ModuleType, ...] = ()) -> None:
    """Never raise :class:`Interrupted` inside ``functions`` or the modules of ``packages``.

    They are callbacks that native code calls (through cffi, which prints an exception raised
    there as "Exception ignored" and goes on); a signal arriving inside one is recorded and
    raised by the next :func:`check` instead, once control is back in ordinary Python code.
    """
    for function in functions:
        _deferred_codes.add(getattr(function, "__func__", function).__code__)
    for package in packages:
        _deferred_paths.append(os.path.dirname(package.__file__ or ""))


def _inside_callback(frame: FrameType | None) -> bool:
    while frame is not None:
        code = frame.f_code
        if code in _deferred_codes or any(code.co_filename.startswith(p) for p in _deferred_paths):
            return True
        frame = frame.f_back
    return False


def _handler(signum: int, frame: FrameType | None) -> None:
    global _pending
    if _deferring or _inside_callback(frame):
        _pending = signum  # raised by the next check(), outside the callback
        return
    raise Interrupted(signum)


def _keeping_dropped(previous: Callable[[Any], object]) -> Callable[[Any], object]:
    """A ``sys.unraisablehook`` that records an :class:`Interrupted` Python drops (for the next
    :func:`check`) instead of printing it, and passes everything else to ``previous``."""
    def hook(unraisable: Any) -> object:
        global _pending
        if isinstance(unraisable.exc_value, Interrupted):
            _pending = unraisable.exc_value.signum
            return None
        return previous(unraisable)

    return hook


@contextmanager
def deferred() -> Iterator[None]:
    """Only record a signal that arrives inside the block, and raise it when the block ends.

    For code during which an exception would be dropped or would leave things half done:
    starting worker processes, where the signal would land in a fork hook and be lost, or a
    worker be forked that the pool does not know yet and so cannot end.
    """
    global _deferring
    _deferring += 1
    try:
        yield
    finally:
        _deferring -= 1
    check()


@contextmanager
def handling() -> Iterator[None]:
    """Turn SIGINT and SIGTERM into :class:`Interrupted` for the duration of the block.

    Outside the main thread (where Python cannot set handlers) it does nothing, and so does a
    block nested in another (the outer one's handlers stay, and so does a pending signal). When
    the outermost block ends normally, a signal received and not yet raised (it was swallowed)
    is raised then; the previous handlers are restored in any case.
    """
    global _pending, _depth
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    if _depth:
        _depth += 1
        try:
            yield
        finally:
            _depth -= 1
        return
    previous = {s: signal.getsignal(s) for s in _SIGNALS}
    previous_hook = sys.unraisablehook
    _pending = 0
    _depth = 1
    try:
        sys.unraisablehook = _keeping_dropped(previous_hook)
        for s in _SIGNALS:  # inside the try: a signal between the two still restores both
            signal.signal(s, _handler)
        yield
        check()
    finally:
        _depth = 0
        for s, h in previous.items():
            signal.signal(s, h)
        sys.unraisablehook = previous_hook
        _pending = 0


def ignore_in_worker() -> None:
    """For worker processes: ignore SIGINT (the parent decides when workers stop and ends them
    itself), take SIGTERM's default action, and forget the state a fork copied from the
    parent (its open blocks, a signal it had not raised yet)."""
    global _pending, _depth, _deferring
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _pending = _depth = _deferring = 0


def exit_process(code: int) -> NoReturn:
    """End a command-line process with ``code``; after an interrupt (130, 143) at once.

    An interrupted job has written everything finished atomically and ended its workers, so
    the interpreter's teardown (freeing the compiled kernels and the modules, about a second of
    CPU) only delays the exit the user asked for: the standard streams are flushed and the
    process ends with :func:`os._exit`. Any other status goes through :func:`sys.exit`.
    """
    if code in (exit_code(signal.SIGINT), exit_code(signal.SIGTERM)):
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(code)
    sys.exit(code)
