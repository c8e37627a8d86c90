"""Options shared by every job, checked in one place before anything is created.

Each checker takes the option's name as the user typed it and raises :class:`JobError` naming
it, with what was expected and what was given; the command lines call them while parsing, so a
bad value fails before any folder, worker or progress bar exists.

Examples
--------
>>> positive_int("--seeds", "3")
3
>>> positive_int("--seeds", "-1")
Traceback (most recent call last):
...
marl.experiment.options.JobError: `--seeds` must be an integer >= 1; got '-1'
>>> fraction("--alpha-floor", "nan", low=0.0, high=1.0, closed="right")
Traceback (most recent call last):
...
marl.experiment.options.JobError: `--alpha-floor` must be a number in (0, 1]; got 'nan'
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn

from gametheory.errors import GameTheoryError

__all__ = [
    "JobError",
    "add_cluster_options",
    "add_run_options",
    "available_cores",
    "cluster_workers",
    "existing_file",
    "executor_from",
    "fail",
    "fraction",
    "integer",
    "number",
    "option_type",
    "positive_int",
    "refuse_with_resume",
    "scheduler_address",
]


class JobError(GameTheoryError, ValueError):
    """Bad input to a job (an unknown name, a bad option); printed as one line, exit 2."""


def fail(message: str, *, code: int = 2) -> NoReturn:
    """Print ``error: <message>`` (one line) to standard error and exit with ``code``."""
    line = " ".join(str(message).split())
    print(f"error: {line}", file=sys.stderr)
    raise SystemExit(code)


def available_cores() -> int:
    """The number of cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def integer(name: str, value: Any, *, minimum: int | None = None,
            maximum: int | None = None) -> int:
    """``value`` as an int within ``[minimum, maximum]``, or :class:`JobError` naming ``name``."""
    bounds = (f" >= {minimum}" if maximum is None else f" in [{minimum}, {maximum}]"
              ) if minimum is not None else (f" <= {maximum}" if maximum is not None else "")
    try:
        if isinstance(value, bool) or isinstance(value, float):
            raise ValueError
        number_ = int(str(value).strip()) if isinstance(value, str) else int(value)
    except (TypeError, ValueError):
        raise JobError(f"`{name}` must be an integer{bounds}; got {value!r}") from None
    if (minimum is not None and number_ < minimum) or (maximum is not None and number_ > maximum):
        raise JobError(f"`{name}` must be an integer{bounds}; got {value!r}")
    return number_


def positive_int(name: str, value: Any) -> int:
    """An integer >= 1."""
    return integer(name, value, minimum=1)


def number(name: str, value: Any, *, low: float = -math.inf, high: float = math.inf,
           closed: str = "both") -> float:
    """A finite float in the interval from ``low`` to ``high``; ``closed`` is ``"both"``,
    ``"left"``, ``"right"`` or ``"neither"`` (which ends belong to it)."""
    left = "[" if closed in ("both", "left") else "("
    right = "]" if closed in ("both", "right") else ")"

    def show(x: float) -> str:
        return f"{x:g}" if math.isfinite(x) else ("-inf" if x < 0 else "inf")

    interval = ("a finite number" if low == -math.inf and high == math.inf
                else f"a number in {left}{show(low)}, {show(high)}{right}")
    try:
        if isinstance(value, bool):
            raise ValueError
        x = float(value)
    except (TypeError, ValueError):
        raise JobError(f"`{name}` must be {interval}; got {value!r}") from None
    above = x >= low if left == "[" else x > low
    below = x <= high if right == "]" else x < high
    if not (math.isfinite(x) and above and below):
        raise JobError(f"`{name}` must be {interval}; got {value!r}")
    return x


def fraction(name: str, value: Any, *, low: float = 0.0, high: float = 1.0,
             closed: str = "both") -> float:
    """A number in ``[0, 1]`` (or the interval given)."""
    return number(name, value, low=low, high=high, closed=closed)


def option_type(check: Callable[[str, Any], Any], name: str) -> Callable[[str], Any]:
    """An argparse ``type=`` that applies ``check(name, text)``, so a bad value fails while
    parsing with the checker's one-line message (the checker's :class:`GameTheoryError` becomes
    argparse's error, which the command lines print as one line).

    Examples
    --------
    >>> parser = argparse.ArgumentParser()
    >>> _ = parser.add_argument("--jobs", type=option_type(positive_int, "--jobs"))
    >>> parser.parse_args(["--jobs", "2"]).jobs
    2
    """

    def convert(text: str) -> Any:
        try:
            return check(name, text)
        except GameTheoryError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = name.lstrip("-")
    return convert


def add_run_options(parser: argparse.ArgumentParser, *, seeds: int | None,
                    seeds_help: str) -> None:
    """The options every job shares: ``--seeds``, ``--seed``, ``--jobs``, ``--out``,
    ``--resume``, ``--progress``/``--no-progress``, and where the tasks run on a Dask cluster
    (one of ``--cluster``, ``--scheduler``, ``--scheduler-file``).

    ``seeds=None`` leaves ``--seeds`` unset when not given (for jobs whose default depends on
    other options; ``seeds_help`` then says what it is)."""
    group = parser.add_argument_group("running")
    group.add_argument("--seeds", type=option_type(positive_int, "--seeds"), default=seeds,
                       help=seeds_help if seeds is None else f"{seeds_help} (default {seeds})")
    group.add_argument("--seed", type=option_type(lambda n, v: integer(n, v, minimum=0), "--seed"),
                       default=None, help="the first seed; seeds are SEED, SEED+1, ... "
                       "(default 0)")
    group.add_argument("--jobs", type=option_type(positive_int, "--jobs"), default=None,
                       help="worker processes (default: every core, never more than the tasks; "
                       "1 runs in this process)")
    group.add_argument("--out", type=Path, default=None,
                       help="the run folder (default: a new folder under results/)")
    group.add_argument("--resume", type=Path, default=None, metavar="DIR",
                       help="continue the interrupted run in DIR with its stored settings")
    bar = group.add_mutually_exclusive_group()
    bar.add_argument("--progress", dest="progress", action="store_true", default=None,
                     help="show a progress bar (default: when standard error is a terminal)")
    bar.add_argument("--no-progress", dest="progress", action="store_false")
    add_cluster_options(group)


def add_cluster_options(group: Any) -> None:
    """Where the tasks run on a Dask cluster: one of ``--cluster``, ``--scheduler``,
    ``--scheduler-file`` (read by :func:`executor_from`)."""
    cluster = group.add_mutually_exclusive_group()
    cluster.add_argument("--cluster", type=option_type(cluster_workers, "--cluster"), default=None,
                         metavar="local[:N]", help="run the tasks on a Dask LocalCluster of N "
                         "worker processes started for the run (default N: every core); "
                         "see docs/distributed.md")
    cluster.add_argument("--scheduler", type=option_type(scheduler_address, "--scheduler"),
                         default=None, metavar="ADDRESS",
                         help="run the tasks on the Dask cluster whose scheduler is at ADDRESS "
                         "(tcp://HOST:8786)")
    cluster.add_argument("--scheduler-file", type=option_type(existing_file, "--scheduler-file"),
                         default=None, metavar="PATH",
                         help="run the tasks on the Dask cluster whose scheduler wrote PATH")


def refuse_with_resume(args: argparse.Namespace, given: dict[str, bool]) -> None:
    """With ``--resume`` the run keeps its stored settings: refuse options that would change
    them (``given`` maps each option to whether the user typed it)."""
    if getattr(args, "resume", None) is None:
        return
    typed = [name for name, was_given in given.items() if was_given]
    if typed:
        raise JobError(
            f"`--resume` continues a run with its stored settings; drop {', '.join(typed)}"
        )


_CLUSTER = re.compile(r"^local(?::(.*))?$")
_ADDRESS = re.compile(r"^(?:(tcp|tls|ws|wss|ucx)://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+)"
                      r"(?::(\d{1,5}))?$")


def cluster_workers(name: str, value: Any) -> int:
    """The worker count of ``local`` (every core) or ``local:N``.

    >>> cluster_workers("--cluster", "local:3"), cluster_workers("--cluster", "local") >= 1
    (3, True)
    >>> cluster_workers("--cluster", "local:0")
    Traceback (most recent call last):
    ...
    marl.experiment.options.JobError: `--cluster` must be local or local:N ...; got 'local:0'
    """
    match = _CLUSTER.match(str(value).strip())
    problem = JobError(f"`{name}` must be local or local:N with N an integer >= 1; got {value!r}")
    if match is None:
        raise problem
    if match.group(1) is None:
        return available_cores()
    try:
        return integer(name, match.group(1), minimum=1)
    except JobError:
        raise problem from None


def scheduler_address(name: str, value: Any) -> str:
    """A Dask scheduler address, ``[tcp://]HOST[:PORT]`` (also ``tls``, ``ws``, ``wss``,
    ``ucx``), returned with its protocol.

    >>> scheduler_address("--scheduler", "10.0.0.5:8786")
    'tcp://10.0.0.5:8786'
    >>> scheduler_address("--scheduler", "http://x:1/")
    Traceback (most recent call last):
    ...
    marl.experiment.options.JobError: `--scheduler` must be a Dask scheduler ...; got 'http://x:1/'
    """
    text = str(value).strip()
    match = _ADDRESS.match(text)
    if match is None or (match.group(3) is not None and not 0 < int(match.group(3)) < 65536):
        raise JobError(f"`{name}` must be a Dask scheduler address such as tcp://HOST:8786; "
                       f"got {value!r}")
    return text if match.group(1) else f"tcp://{text}"


def existing_file(name: str, value: Any) -> str:
    """The path of a file that exists."""
    path = Path(str(value)).expanduser()
    if not path.is_file():
        raise JobError(f"`{name}` must be an existing file; got {str(value)!r}")
    return str(path)


def executor_from(args: argparse.Namespace, *, tasks: int) -> Any:
    """The executor the options ask for: a Dask cluster with ``--cluster``, ``--scheduler`` or
    ``--scheduler-file``; this process with ``--jobs 1`` or a single task; local processes
    otherwise.

    A Dask executor is connected and its workers checked here (:meth:`~marl.experiment.dask.
    DaskExecutor.open`), so an unreachable scheduler or unfit workers fail with one line before
    the run folder is touched.
    """
    from marl.experiment.executors import InProcess, LocalProcesses

    cluster = getattr(args, "cluster", None)
    scheduler = getattr(args, "scheduler", None)
    scheduler_file = getattr(args, "scheduler_file", None)
    if cluster is not None or scheduler is not None or scheduler_file is not None:
        if getattr(args, "jobs", None) is not None:
            raise JobError("`--jobs` counts local processes; on a Dask cluster drop it "
                           "(`--cluster local:N` gives the number of workers)")
        from marl.experiment.dask import DaskExecutor

        return DaskExecutor(
            local_workers=None if cluster is None else min(cluster, max(1, tasks)),
            scheduler=scheduler, scheduler_file=scheduler_file,
        ).open()

    jobs = args.jobs if getattr(args, "jobs", None) is not None else available_cores()
    workers = min(jobs, max(1, tasks))
    return InProcess() if workers == 1 else LocalProcesses(workers)
