"""Where tasks run: the executor seam of the experiment engine.

An executor takes picklable calls and yields each one's outcome as it finishes; that is the whole
seam (:class:`Executor`). A call's result never depends on where or in which order it ran: the
task carries its seed, and nothing is shared between calls.

* :class:`InProcess` runs the calls one after the other in this process (``jobs=1``; easiest to
  debug, and what a profiler sees).
* :class:`LocalProcesses` runs them on worker processes of this machine. Workers ignore SIGINT;
  when the run is interrupted the engine closes the executor, which kills its workers at once
  (a task's own checkpoints are written atomically, so killing loses at most the work since the
  task's last checkpoint). The workers start inside :func:`~marl.experiment.interrupts.
  deferred`, so a signal cannot fall between the fork of a worker and the pool's record of it,
  and on Linux each worker asks the kernel to end it when the parent dies, even by SIGKILL.

Progress inside a call (``report(units, note)``) reaches the engine through ``on_event``: a
queue from worker processes, a direct call in process.

Examples
--------
>>> calls = [Call(key="a", function=pow, args=(2, 3)), Call(key="b", function=pow, args=(3, 2))]
>>> with InProcess() as executor:
...     sorted((key, outcome.value) for key, outcome in executor.run(calls, lambda *e: None))
[('a', 8), ('b', 9)]
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import queue as queue_module
import signal
import sys
import traceback
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any, Protocol

from marl.experiment import interrupts

__all__ = ["Call", "EventSink", "Executor", "InProcess", "LocalProcesses", "Outcome"]

#: ``on_event(key, units_done, note)``: progress inside a running call.
EventSink = Callable[[str, int, str], None]


@dataclass(frozen=True)
class Call:
    """One unit of work: ``function(*args, report=...)`` when ``reports`` is true (``report``
    is a function ``report(units_done, note="")``), else ``function(*args)``."""

    key: str
    function: Callable[..., Any]
    args: tuple[Any, ...] = ()
    reports: bool = False


@dataclass(frozen=True)
class Outcome:
    """A finished call: its value, or the formatted traceback of the exception it raised."""

    value: Any = None
    error: str | None = None
    attempts: int = 1
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.error is None


class Executor(Protocol):
    """Runs calls and yields ``(key, Outcome)`` as each one finishes, in any order."""

    #: How many calls may run at once.
    workers: int

    def __enter__(self) -> Executor: ...

    def __exit__(self, *exc: object) -> None: ...

    def run(self, calls: Sequence[Call], on_event: EventSink) -> Iterator[tuple[str, Outcome]]:
        ...

    def describe(self) -> str:
        ...


def _no_report(units: int, note: str = "") -> None:
    return None


def execute(call: Call, report: Callable[[int, str], None] | None) -> Outcome:
    """Run one call, turning an exception into an :class:`Outcome` with its traceback (so no
    exception object has to cross a process boundary). :class:`~marl.experiment.interrupts.
    Interrupted` and ``KeyboardInterrupt`` are not caught."""
    try:
        if call.reports:
            value = call.function(*call.args, report=report or _no_report)
        else:
            value = call.function(*call.args)
    except Exception:
        return Outcome(error=traceback.format_exc())
    return Outcome(value=value)


class InProcess:
    """Run the calls one after the other in this process."""

    workers = 1

    def __enter__(self) -> InProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        return None

    def describe(self) -> str:
        return "this process"

    def run(self, calls: Sequence[Call], on_event: EventSink) -> Iterator[tuple[str, Outcome]]:
        for call in calls:
            def report(units: int, note: str = "", _key: str = call.key) -> None:
                interrupts.check()
                on_event(_key, int(units), note)

            yield call.key, execute(call, report)


# Worker-process side. The event queue is inherited through the pool's initializer.
_events: Any = None


def _init_worker(events: Any, parent: int) -> None:
    global _events
    interrupts.ignore_in_worker()
    _end_with_parent(parent)
    _events = events


#: ``prctl`` option: the signal the kernel sends this process when its parent dies.
_PR_SET_PDEATHSIG = 1


def _end_with_parent(parent: int) -> None:
    """On Linux, have the kernel send this worker SIGKILL when ``parent`` dies, so a parent
    killed without a chance to end its workers (SIGKILL, the OOM killer) leaves none behind.

    The kernel's parent is the thread that forked the worker: the pool forks in the thread
    that first calls :meth:`LocalProcesses.run`, which must outlive the run (the command lines
    run it in the main thread)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return  # no prctl to ask: the worker ends when the run ends it, as elsewhere
    prctl.argtypes = [ctypes.c_int, ctypes.c_ulong]
    if prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL)) != 0:
        return
    if os.getppid() != parent:  # the parent died before the request
        os._exit(1)


def _execute_in_worker(call: Call) -> Outcome:
    def report(units: int, note: str = "") -> None:
        if _events is not None:
            _events.put((call.key, int(units), note))

    return execute(call, report)


class LocalProcesses:
    """Run the calls on ``jobs`` worker processes of this machine."""

    def __init__(self, jobs: int) -> None:
        if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
            raise ValueError(f"`jobs` must be an integer >= 1; got {jobs!r}")
        self.workers = jobs
        method = "spawn" if sys.platform == "darwin" else "fork"
        self._context = multiprocessing.get_context(method)
        self._events: Any = None
        self._pool: ProcessPoolExecutor | None = None

    def describe(self) -> str:
        return f"{self.workers} local processes"

    def __enter__(self) -> LocalProcesses:
        self._events = self._context.Queue()
        self._pool = ProcessPoolExecutor(
            max_workers=self.workers, mp_context=self._context,
            initializer=_init_worker, initargs=(self._events, os.getpid()),
        )
        return self

    def __exit__(self, *exc: object) -> None:
        self.close(kill=exc[0] is not None)

    def close(self, *, kill: bool) -> None:
        with interrupts.deferred():  # a second signal does not cut the ending of the workers
            self._close(kill=kill)

    def _close(self, *, kill: bool) -> None:
        pool, self._pool = self._pool, None
        if pool is None:
            return
        if kill:
            # No public way to stop running workers of a ProcessPoolExecutor before 3.14; their
            # work is checkpointed atomically, so ending them at once loses nothing finished.
            processes = list(getattr(pool, "_processes", {}).values())
            for process in processes:
                process.kill()
            pool.shutdown(wait=False, cancel_futures=True)
            for process in processes:
                process.join(timeout=2)
        else:
            pool.shutdown(wait=True)
        if self._events is not None:
            self._events.close()
            self._events.cancel_join_thread()
            self._events = None

    def _drain(self, on_event: EventSink) -> None:
        while True:
            try:
                key, units, note = self._events.get_nowait()
            except (queue_module.Empty, OSError, ValueError):
                return
            on_event(key, units, note)

    def run(self, calls: Sequence[Call], on_event: EventSink) -> Iterator[tuple[str, Outcome]]:
        if self._pool is None:
            raise RuntimeError("LocalProcesses must be entered (`with`) before run()")
        with interrupts.deferred():  # the first submit forks the workers
            futures: dict[Future[Outcome], str] = {
                self._pool.submit(_execute_in_worker, call): call.key for call in calls
            }
        pending = set(futures)
        while pending:
            done, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            interrupts.check()  # a signal dropped where Python ignores exceptions
            self._drain(on_event)
            for future in done:
                try:
                    outcome = future.result()
                except BrokenProcessPool as exc:
                    outcome = Outcome(error=f"the worker process running it died ({exc})")
                yield futures[future], outcome
        self._drain(on_event)
