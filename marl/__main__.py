"""Command line of the ``marl`` package: ``python -m marl compare --game ... [options]``.

Sub-commands are a registry (:data:`COMMANDS`). ``compare`` runs :func:`marl.compare.compare`
on a matrix game or a Markov game (the game's registry decides which); its running options
(``--seeds``, ``--seed``, ``--jobs``, ``--out``, ``--resume``, ``--progress``) are the ones
every job shares (:func:`marl.experiment.options.add_run_options`), and every option is checked
before anything is created.

Bad arguments print one line ``error: ...`` on standard error and exit with status 2. SIGINT
and SIGTERM stop a run within a step, workers included, and print one line saying where the
finished work is and how to resume it (exit status 130 and 143). When the reader of standard
output goes away (``| head``) the command ends silently with 141 (:mod:`gametheory._streams`).
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Any, NoReturn

# Only the standard library at the top: a signal that arrives while the toolkit is still being
# imported must already find main() and its handlers in place.

__all__ = ["COMMANDS", "Command", "build_parser", "main"]


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line and exit status 2."""

    def error(self, message: str) -> NoReturn:
        from marl.experiment.options import fail

        fail(message)


def _add_compare_arguments(parser: argparse.ArgumentParser) -> None:
    from marl.envs import MARKOV_GAMES
    from marl.experiment.options import (
        add_run_options,
        fraction,
        number,
        option_type,
        positive_int,
    )
    from marl.learners import MARKOV_LEARNERS
    from marl.matrix import MATRIX_LEARNERS

    parser.add_argument("--game", default=None,
                        help="a catalogue name or a .nfg file (matrix game), or one of "
                        f"{', '.join(MARKOV_GAMES)} (Markov game)")
    from marl.operators import VALUE_OPERATORS

    optional = [n for n, spec in MARKOV_LEARNERS.items()
                if spec.operator and any(VALUE_OPERATORS[spec.operator].options)]
    parser.add_argument("--learners", default=None,
                        help=f"comma-separated learners; matrix games: {', '.join(MATRIX_LEARNERS)}"
                        f"; Markov games: {', '.join(MARKOV_LEARNERS)} ({', '.join(optional)} "
                        "take ':<option>')")
    parser.add_argument("--steps", type=option_type(positive_int, "--steps"), default=None,
                        help="steps per run (default 20000 on matrix games, 200000 on Markov "
                        "games)")
    parser.add_argument("--no-plots", action="store_true", help="do not draw the figures")
    parser.add_argument("--vary", default=None, metavar="OPTION=V1,V2,...",
                        type=option_type(vary_option, "--vary"),
                        help="run the comparison at several values of one option, as one run "
                        "(matrix games: steps; Markov games: steps, gamma, alpha-floor, "
                        "epsilon); each value's tables go to OUT/OPTION=VALUE/, all of them to "
                        "OUT/grid.csv")
    add_run_options(parser, seeds=None,
                    seeds_help="seeds per learner (default 10 on matrix games, 5 on Markov "
                    "games)")
    matrix = parser.add_argument_group("matrix games only")
    matrix.add_argument("--checkpoints", type=option_type(positive_int, "--checkpoints"),
                        default=None, help="log-spaced report times (default 30)")
    matrix.add_argument("--engine", choices=("numpy", "auto"), default=None,
                        help="auto: the compiled self-play loop where available, same results")
    markov = parser.add_argument_group("Markov games only")
    markov.add_argument("--gamma", default=None, help="discount factor in [0, 1) (default 0.9)",
                        type=option_type(lambda n, v: number(n, v, low=0.0, high=1.0,
                                                         closed="left"), "--gamma"))
    markov.add_argument("--alpha-floor", default=None,
                        help="floor of the decaying learning rate, in (0, 1] (default 0.001)",
                        type=option_type(lambda n, v: fraction(n, v, closed="right"),
                                     "--alpha-floor"))
    markov.add_argument("--epsilon", default=None, type=option_type(fraction, "--epsilon"),
                        help="Q-learning's exploration rate in [0, 1] (default 0.1)")
    markov.add_argument("--no-reward-scaling", dest="reward_scaling", action="store_const",
                        const=False, default=None, help="do not scale rewards by (1 - gamma)")


_SETTINGS = ("steps", "seeds", "seed", "checkpoints", "engine", "gamma", "alpha_floor",
             "epsilon", "reward_scaling")


def vary_option(name: str, text: str) -> tuple[str, list[str]]:
    """``OPTION=V1,V2,...`` as the setting's name and its (unchecked) values.

    >>> vary_option("--vary", "alpha-floor=0.01,0.001")
    ('alpha_floor', ['0.01', '0.001'])
    """
    from marl.experiment.options import JobError

    option, sep, values = str(text).partition("=")
    items = [v.strip() for v in values.split(",") if v.strip()]
    if not sep or not option.strip() or len(items) < 2:
        raise JobError(f"`{name}` must be OPTION=V1,V2,... with at least two values; "
                       f"got {text!r}")
    return option.strip().lstrip("-").replace("-", "_"), items


def _run_compare(args: argparse.Namespace) -> int:
    from marl.compare import compare, compare_over, plan, plan_over
    from marl.experiment import RunDirectory, interrupts
    from marl.experiment.files import new_folder
    from marl.experiment.options import executor_from, fail, refuse_with_resume
    from marl.learners import learner_spec

    refuse_with_resume(args, {
        "--game": args.game is not None, "--learners": args.learners is not None,
        "--out": args.out is not None,
        **{f"--{k.replace('_', '-')}": getattr(args, k) is not None for k in _SETTINGS
           if k != "reward_scaling"},
        "--no-reward-scaling": args.reward_scaling is not None,
    })
    vary = args.vary
    if args.resume is not None:
        if vary is not None:
            fail("`--resume` continues the run with its stored settings; drop `--vary`")
        job = RunDirectory(args.resume).stored_job()
        if job.get("job") != "compare":
            fail(f"`--resume`: {args.resume} holds a {job.get('job')!r} run, not a compare run")
        options: dict[str, Any] = {k: job[k] for k in _SETTINGS if k in job}
        if job.get("kind") == "markov" and not any(
                learner_spec(n)[1].reads_epsilon for n in job["learners"]):
            options.pop("epsilon", None)  # stored as its default; refused if given
        if "vary" in job:
            vary = (job["vary"], job["values"])
            options.pop(job["vary"], None)
        game, learners, out, resume = job["game"], job["learners"], Path(args.resume), True
    else:
        if args.game is None:
            fail("`--game` is required (or `--resume DIR` to continue a run)")
        options = {k: getattr(args, k) for k in _SETTINGS}
        game, learners, resume = args.game, args.learners, False
    # Every option is checked, and the tasks counted, before a folder or a cluster exists.
    if vary is None:
        tasks = len(plan(game, learners, **options).tasks)
    else:
        tasks = sum(len(p.tasks) for p in plan_over(vary[0], vary[1], game, learners, **options))
    if not resume:
        name = plan(game, learners, **options).name
        out = args.out if args.out is not None else new_folder("results", f"compare-{name}")
    executor = executor_from(args, tasks=tasks)
    progress = sys.stderr.isatty() if args.progress is None else args.progress
    running = {"out": out, "resume": resume, "executor": executor, "progress": progress,
               "plots": not args.no_plots}
    try:
        with interrupts.handling():
            if vary is None:
                reports: tuple[Any, ...] = (compare(game, learners, **running, **options),)
            else:
                reports = compare_over(vary[0], vary[1], game, learners, **running, **options)
            for report in reports:
                print(report.caption())
                print(report.table())
            files = sum(len(r.files) for r in reports) + (len(reports) > 1)  # + grid.csv
            skipped = sum(len(r.skipped) for r in reports)
            resumed = f" ({skipped} tasks read back)" if skipped else ""
            print(f"wrote {files} files to {out}{resumed}")
    except interrupts.Interrupted as exc:
        finished = sum(1 for _ in Path(out).glob("**/result.json"))
        print(f"interrupted by {signal.Signals(exc.signum).name}: {finished} finished tasks are "
              f"saved in {out}; continue with: python -m marl compare --resume {out}",
              file=sys.stderr)
        return interrupts.exit_code(exc.signum)
    return 0


@dataclass(frozen=True)
class Command:
    """A sub-command: its help line, how to add its options, and how to run it."""

    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


COMMANDS: dict[str, Command] = {
    "compare": Command(
        "compare learners on a repeated matrix game or a Markov game",
        _add_compare_arguments,
        _run_compare,
    ),
}


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with one sub-parser per registered command."""
    from gametheory import __version__

    parser = _Parser(prog="python -m marl", description="Multi-agent learning jobs.")
    parser.add_argument(
        "--version", action="version", version=f"gametheory-marl-soccer {__version__}"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, command in COMMANDS.items():
        command.add_arguments(sub.add_parser(name, help=command.help, description=command.help))
    return parser


class _Stopped(BaseException):
    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _stop(signum: int, frame: FrameType | None) -> None:
    raise _Stopped(signum)


def main(argv: Sequence[str] | None = None) -> int:
    """Parse ``argv`` and run the command; return the exit status."""
    # Until a run installs its own handlers (marl.experiment.interrupts), a signal stops the
    # command with one line too.
    previous = {s: signal.signal(s, _stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        from gametheory._streams import guarded

        return guarded(lambda: _command(argv))
    except (_Stopped, KeyboardInterrupt) as exc:
        signum = exc.signum if isinstance(exc, _Stopped) else int(signal.SIGINT)
        print(f"interrupted by {signal.Signals(signum).name} before any task started",
              file=sys.stderr)
        return 128 + signum
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def _command(argv: Sequence[str] | None) -> int:
    from gametheory._streams import closed_output
    from gametheory.errors import GameTheoryError
    from marl.experiment.options import fail

    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        fail(f"a command is required: {', '.join(COMMANDS)} (see python -m marl --help)")
    try:
        return COMMANDS[args.command].run(args)
    except BrokenPipeError:
        return closed_output()
    except (GameTheoryError, ValueError, OSError) as exc:
        fail(str(exc))


if __name__ == "__main__":
    sys.exit(main())
