"""Tasks on a Dask cluster: the executor behind ``--cluster``, ``--scheduler`` and
``--scheduler-file``.

:class:`DaskExecutor` sends the calls of a run to Dask's ``distributed`` scheduler: a
``LocalCluster`` of worker processes started for the run (``--cluster local:N``), or an existing
cluster reached through its scheduler's address or scheduler file (a SLURM allocation through
``dask-jobqueue``, a Kubernetes deployment; ``docs/distributed.md``). The scheduler, its queue
and the protocol to the workers are Dask's own; this module only maps the executor seam of
:mod:`marl.experiment.executors` onto ``distributed.Client``:

* every call becomes one future; results are yielded as futures finish, and the engine writes
  each one atomically on the client's machine (the workers only write the checkpoints inside
  long tasks, which a retried task resumes when the run folder is shared:
  ``docs/distributed.md``);
* a worker that dies mid-task has its task rescheduled on another worker by the scheduler, up
  to its ``allowed-failures`` (Dask's default, 3: a worker's death also counts against the
  tasks waiting on it, so fewer would fail innocent tasks); a task whose function raises is run
  once more (:data:`RETRIES`); a task that fails twice comes back as a failed
  :class:`~marl.experiment.executors.Outcome` with its error, and the others go on;
* progress inside a task is sent with ``Worker.log_event`` (batched, never blocking the task),
  at most one event per task every :data:`EVENT_INTERVAL` seconds (the rest are dropped), and
  the client receives it through ``Client.subscribe_topic``;
* before any task runs, :meth:`DaskExecutor.open` checks that the scheduler answers within
  :data:`CONNECT_TIMEOUT` seconds and that every worker imports the project with the client's
  versions of Python (major.minor), numpy and the project itself; anything else is one line of
  :class:`~marl.experiment.options.JobError` (exit 2). Workers that join later check the same on
  their first task;
* on an interrupt the futures are cancelled and the client (and a local cluster) closed within
  about :data:`CLOSE_TIMEOUT` seconds; a task cancelled while running stops at its next progress
  report.

A task's result depends on its seed alone, so a run gives the same values here as in this
process or on local processes (RUN-DASK-1 in ``proofs_notes/experiments.md``). ``distributed``
is imported only when a cluster is used.

Examples
--------
>>> compatibility_problem({"python": "3.11", "numpy": "2.4.6"},
...                       {"tcp://10.0.0.7:4000": {"python": "3.11", "numpy": "2.3.1"}})
'the workers run other versions than this client: numpy 2.3.1 on tcp://10.0.0.7:4000, 2.4.6 here'
>>> compatibility_problem({"python": "3.11"}, {"tcp://10.0.0.7:4000": {"python": "3.11"}}) is None
True
"""

from __future__ import annotations

import logging
import queue
import sys
import time
import traceback
import uuid
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import IO, Any

from marl.experiment import interrupts
from marl.experiment.executors import Call, EventSink, Outcome, execute
from marl.experiment.options import JobError

__all__ = [
    "CLOSE_TIMEOUT",
    "CONNECT_TIMEOUT",
    "EVENT_INTERVAL",
    "RETRIES",
    "DaskExecutor",
    "TaskFailed",
    "compatibility",
    "compatibility_problem",
]

#: Seconds to wait for the scheduler to answer before giving up.
CONNECT_TIMEOUT = 5.0
#: Seconds given to closing the client and a local cluster.
CLOSE_TIMEOUT = 2.0
#: Minimum seconds between two progress events of one task; events in between are dropped.
EVENT_INTERVAL = 0.2
#: Further attempts of a task whose function raised.
RETRIES = 1

#: What must agree between the client and every worker for results to be the same.
_COMPARED = ("python", "numpy", "gametheory-marl-soccer", "git_commit")


class TaskFailed(Exception):
    """A task's function raised; the message is its formatted traceback (text crosses to the
    client and survives a retry on another worker, unlike an exception of the task's own)."""


_here: dict[str, str | None] | None = None


def compatibility() -> dict[str, str | None]:
    """The versions that must agree between the client and the workers: Python (major.minor),
    numpy, the project, and the git commit of a checkout (``None`` when unknown)."""
    global _here
    if _here is None:
        from marl.experiment.engine import software_versions

        versions = software_versions()
        python = versions["python"] or ""
        _here = {name: versions.get(name) for name in _COMPARED}
        _here["python"] = ".".join(python.split(".")[:2])
    return dict(_here)


def compatibility_problem(client: Mapping[str, str | None],
                          workers: Mapping[str, Mapping[str, Any]]) -> str | None:
    """What keeps ``workers`` (address -> :func:`compatibility` or ``{"error": text}``) from
    giving this client's results, in one line, or ``None``. A version unknown on either side
    (``None``) is not compared."""
    for address, report in sorted(workers.items()):
        if "error" in report:
            return (f"the worker {address} cannot import the project ({report['error']}); "
                    "install gametheory-marl-soccer on every worker (docs/distributed.md)")
    for name in _COMPARED:
        for address, report in sorted(workers.items()):
            theirs, ours = report.get(name), client.get(name)
            if theirs is not None and ours is not None and theirs != ours:
                return (f"the workers run other versions than this client: {name} {theirs} "
                        f"on {address}, {ours} here")
    return None


def _probe() -> Callable[[], dict[str, Any]]:
    # Defined inside a function so cloudpickle sends it by value: it must run on a worker
    # that cannot import this module, and say so.
    def probe() -> dict[str, Any]:
        import importlib

        try:
            module = importlib.import_module("marl.experiment.dask")
            return dict(module.compatibility())
        except Exception as exc:
            return {"error": f"{type(exc).__name__}: {exc}"}

    return probe


class _Cancelled(Exception):
    """The client no longer wants this task (cancelled, or the client is gone)."""


def _run_on_worker(call: Call, topic: str, expected: dict[str, str | None]) -> Outcome:
    """Run ``call`` on a Dask worker: check the versions, send progress events, raise
    :class:`TaskFailed` (so the scheduler retries) when the call raised."""
    from distributed import get_worker

    worker = get_worker()
    problem = compatibility_problem(expected, {worker.address: compatibility()})
    if problem is not None:
        raise TaskFailed(problem)
    dask_key = worker.get_current_task()
    last = [-float("inf")]

    def report(units: int, note: str = "") -> None:
        state = worker.state.tasks.get(dask_key)
        if state is None or state.state in ("cancelled", "released", "forgotten"):
            raise _Cancelled(f"task {call.key} was cancelled")
        now = time.monotonic()
        if now - last[0] >= EVENT_INTERVAL:
            last[0] = now
            worker.log_event(topic, [call.key, int(units), str(note)])

    outcome = execute(call, report)
    if not outcome.ok:
        raise TaskFailed(outcome.error)
    return outcome


class DaskExecutor:
    """Run calls on a Dask cluster (see the module docstring).

    Parameters
    ----------
    local_workers
        Start a ``LocalCluster`` of this many worker processes (one thread each) for the run.
    scheduler
        Or connect to the scheduler at this address (``tcp://HOST:8786``).
    scheduler_file
        Or to the scheduler that wrote this file (``dask scheduler --scheduler-file``).
    connect_timeout
        Seconds to wait for the scheduler.
    dashboard
        The local cluster's dashboard address (``":0"``: any free port; ``None``: none).
    stream
        Where the dashboard's address is printed.
    """

    def __init__(self, *, local_workers: int | None = None, scheduler: str | None = None,
                 scheduler_file: str | None = None, connect_timeout: float = CONNECT_TIMEOUT,
                 dashboard: str | None = ":0", stream: IO[str] | None = None) -> None:
        choices = (("--cluster", local_workers), ("--scheduler", scheduler),
                   ("--scheduler-file", scheduler_file))
        given = [name for name, value in choices if value is not None]
        if len(given) != 1:
            raise JobError("give exactly one of --cluster, --scheduler and --scheduler-file; "
                           f"got {', '.join(given) or 'none'}")
        if local_workers is not None and (isinstance(local_workers, bool)
                                          or not isinstance(local_workers, int)
                                          or local_workers < 1):
            raise JobError(f"`--cluster` must start at least 1 worker; got {local_workers!r}")
        self.option = given[0]
        self.local_workers = local_workers
        self.scheduler = scheduler
        self.scheduler_file = scheduler_file
        self.connect_timeout = float(connect_timeout)
        self.dashboard = dashboard
        self.stream = stream
        self.workers = local_workers or 1
        self._client: Any = None
        self._cluster: Any = None
        self._futures: list[Any] = []
        self._topics: list[str] = []

    def describe(self) -> str:
        if self.local_workers is not None:
            plural = "es" if self.local_workers != 1 else ""
            return f"a Dask LocalCluster of {self.local_workers} worker process{plural}"
        where = self.scheduler or f"the scheduler of {self.scheduler_file}"
        return f"the Dask cluster at {where} ({self.workers} worker threads)"

    @property
    def client(self) -> Any:
        """The ``distributed.Client`` (after :meth:`open`)."""
        return self._client

    # -- connecting and checking ---------------------------------------------------------------

    def open(self) -> DaskExecutor:
        """Connect (starting the local cluster if asked) and check the workers; idempotent.

        Raises :class:`~marl.experiment.options.JobError` naming the option when the scheduler
        does not answer, or when its workers cannot import the project or run other versions.
        """
        if self._client is not None:
            return self
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise JobError(f"`{self.option}` needs Dask: pip install "
                           "'gametheory-marl-soccer[dask]'") from None
        try:
            if self.local_workers is not None:
                # Without a dashboard the scheduler still serves health checks over HTTP, by
                # default on the dashboard's port 8787; any free port avoids a clash warning.
                quiet = {} if self.dashboard is not None else {"dashboard_address": ":0"}
                self._cluster = LocalCluster(
                    n_workers=self.local_workers, threads_per_worker=1, processes=True,
                    dashboard_address=self.dashboard, silence_logs=logging.ERROR,
                    scheduler_kwargs=quiet,
                )
                self._client = Client(self._cluster, set_as_default=False,
                                      timeout=self.connect_timeout)
            elif self.scheduler is not None:
                self._client = Client(self.scheduler, set_as_default=False,
                                      timeout=self.connect_timeout)
            else:
                self._client = Client(scheduler_file=self.scheduler_file, set_as_default=False,
                                      timeout=self.connect_timeout)
        except (OSError, TimeoutError, ValueError) as exc:
            self.close(kill=True)
            where = self.scheduler or self.scheduler_file or "the local cluster"
            reason = " ".join(str(exc).split()) or type(exc).__name__
            raise JobError(f"`{self.option}`: cannot reach the Dask scheduler of {where} within "
                           f"{self.connect_timeout:g} s ({reason})") from None
        try:
            self._check_workers()
        except BaseException:
            self.close(kill=True)
            raise
        self._print_dashboard()
        return self

    def _check_workers(self) -> None:
        client = self._client
        info = client.scheduler_info()
        threads = sum(int(w.get("nthreads", 1)) for w in info.get("workers", {}).values())
        self.workers = max(1, threads)
        if not info.get("workers"):
            # A cluster still queueing its workers (dask-jobqueue): they check on their first
            # task instead.
            print(f"note: the Dask scheduler at {info.get('address')} has no workers yet; "
                  "tasks wait for them", file=self._stream())
            return
        try:
            reports = client.run(_probe(), wait=True)
        except Exception as exc:
            raise JobError(f"`{self.option}`: the Dask workers cannot run a check "
                           f"({type(exc).__name__}: {exc})") from None
        problem = compatibility_problem(compatibility(), reports)
        if problem is None:
            versions = client.get_versions(check=False)
            problem = _dask_version_problem(versions)
        if problem is not None:
            raise JobError(f"`{self.option}`: {problem}")

    def _stream(self) -> IO[str]:
        return self.stream if self.stream is not None else sys.stderr

    def _print_dashboard(self) -> None:
        try:
            services = self._client.scheduler_info().get("services", {})
            wanted = self.local_workers is None or self.dashboard is not None
            link = self._client.dashboard_link if wanted and "dashboard" in services else None
        except Exception:
            link = None
        if link:
            print(f"Dask dashboard: {link}", file=self._stream())

    # -- the executor seam ---------------------------------------------------------------------

    def __enter__(self) -> DaskExecutor:
        return self.open()

    def __exit__(self, *exc: object) -> None:
        self.close(kill=exc[0] is not None)

    def close(self, *, kill: bool) -> None:
        """Cancel what is still pending (``kill``), then close the client and a local cluster."""
        client, self._client = self._client, None
        cluster, self._cluster = self._cluster, None
        futures, self._futures = self._futures, []
        topics, self._topics = self._topics, []
        if client is not None:
            try:
                for topic in topics:
                    client.unsubscribe_topic(topic)
                if kill and futures:
                    client.cancel(futures, force=True)
            except Exception:  # closing a client whose scheduler may be gone
                pass
            del futures
            try:
                client.close(timeout=CLOSE_TIMEOUT)
            except Exception:  # already closing; nothing more to do
                pass
        if cluster is not None:
            try:
                cluster.close(timeout=CLOSE_TIMEOUT)
            except Exception:  # already closing; nothing more to do
                pass

    def run(self, calls: Sequence[Call], on_event: EventSink) -> Iterator[tuple[str, Outcome]]:
        if self._client is None:
            raise RuntimeError("DaskExecutor must be entered (`with`) before run()")
        from distributed import as_completed

        client = self._client
        token = uuid.uuid4().hex[:12]
        topic = f"marl-progress-{token}"
        events: queue.SimpleQueue[Any] = queue.SimpleQueue()
        client.subscribe_topic(topic, events.put)
        self._topics.append(topic)
        expected = compatibility()
        keys: dict[str, str] = {}
        for call in calls:
            dask_key = f"{call.key}-{token}"
            keys[dask_key] = call.key
            self._futures.append(client.submit(_run_on_worker, call, topic, expected,
                                               key=dask_key, pure=False, retries=RETRIES))

        def drain() -> None:
            while True:
                try:
                    _, (key, units, note) = events.get_nowait()
                except queue.Empty:
                    return
                on_event(key, int(units), note)

        # Results are fetched in the client's event loop as futures finish (one round trip
        # per future, overlapped), and this thread only polls: it stays free for signals.
        finished = as_completed(self._futures, loop=client.loop, with_results=True,
                                raise_errors=False)
        while not finished.is_empty():
            batch = finished.next_batch(block=False)
            interrupts.check()  # a signal dropped where Python ignores exceptions
            drain()
            if not batch:
                time.sleep(_POLL)
            for future, value in batch:
                outcome = _outcome(future.status, value)
                future.release()
                yield keys[future.key], outcome
        drain()
        self._futures = []


#: Seconds between two looks at finished futures and progress events.
_POLL = 0.02


def _outcome(status: str, value: Any) -> Outcome:
    """The outcome of a future of :func:`_run_on_worker` that ended with ``status``; ``value``
    is its result, or what ``as_completed`` gives for an erred or cancelled future."""
    from distributed import KilledWorker

    if status == "finished":
        return value  # type: ignore[no-any-return]
    if isinstance(value, tuple) and len(value) == 3:
        value = value[1]  # an erred future's (type, exception, traceback)
    if status == "cancelled" or not isinstance(value, BaseException):
        return Outcome(error="the Dask scheduler cancelled it (the scheduler restarted or the "
                             "client lost it)")
    if isinstance(value, TaskFailed):
        return Outcome(error=str(value), attempts=1 + RETRIES)
    if isinstance(value, KilledWorker):
        tries = getattr(value, "allowed_failures", 0) + 1
        return Outcome(error=f"the Dask workers running it died {tries} times ({value})",
                       attempts=tries)
    return Outcome(error="".join(traceback.format_exception(value)))


def _dask_version_problem(versions: Mapping[str, Any]) -> str | None:
    """A mismatch of Dask's own packages between the client, the scheduler and the workers."""
    mine = versions.get("client", {}).get("packages", {})
    others = {"the scheduler": versions.get("scheduler", {}).get("packages", {})}
    for address, worker in versions.get("workers", {}).items():
        others[address] = worker.get("packages", {})
    for name in ("dask", "distributed", "cloudpickle", "msgpack"):
        for where, packages in sorted(others.items()):
            theirs, ours = packages.get(name), mine.get(name)
            if theirs is not None and ours is not None and theirs != ours:
                return f"{where} runs {name} {theirs}, this client {ours}; install the same"
    return None
