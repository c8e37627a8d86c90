"""Command line of the soccer package: ``python -m soccer study [options]``.

``study`` runs the case study (:mod:`soccer.study`) in a new folder ``results/study-s<first
seed>x<seeds>-<date>-<time>/`` (or ``--out DIR``); ``--resume DIR`` continues an interrupted
run with the settings recorded in ``DIR/run.json``, and refuses options that would change them.
Every option is checked before anything is created; an error is one line of standard error
with exit status 2. SIGINT or SIGTERM stops the run (its workers too) within a decision, with
exit status 130 or 143 and one line saying where the finished matches are and how to resume.
When the reader of standard output goes away (``| head``) the command ends silently with 141
(:mod:`gametheory._streams`).

Examples
--------
>>> main(["study", "--matches", "0"])
2
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from gametheory._streams import closed_output, guarded
from gametheory.errors import GameTheoryError

__all__ = ["main"]

PROG = "python -m soccer"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise _UsageError(message)


class _UsageError(Exception):
    pass


# The settings of StudyConfig that are options; with --resume none may be given.
_STUDY_OPTIONS = (
    "matches", "goals_per_match", "max_match_time", "team_a", "team_b", "gamma",
    "alpha_schedule", "alpha_power", "alpha", "alpha_decay", "alpha_floor", "decision_interval",
    "touch_unit", "eval_matches", "eval_max_match_time", "last_window", "eval_every",
    "curve_matches", "curve_match_time",
)


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _parser() -> _Parser:
    from marl.experiment.options import (
        add_run_options,
        fraction,
        integer,
        number,
        option_type,
        positive_int,
    )

    def typed(check: Callable[..., Any], name: str, **bounds: Any) -> Callable[[str], Any]:
        return option_type(lambda n, v: check(n, v, **bounds), name)

    from gametheory import __version__

    parser = _Parser(prog=PROG, description="The robot-soccer case study.")
    parser.add_argument(
        "--version", action="version", version=f"gametheory-marl-soccer {__version__}"
    )
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    study = sub.add_parser(
        "study", help="run the Nash-Q / regret-matching case study",
        description="Nash-Q with regret matching (team A) against Nash-Q with random actions "
        "(team B) over ten-goal matches; writes a per-match CSV, a JSON summary and figures.",
    )
    add_run_options(study, seeds=1, seeds_help="independent seeds")
    # None tells an option the user typed from its default (--resume refuses typed settings).
    study.set_defaults(seeds=None)
    add = study.add_argument
    add("--matches", type=typed(positive_int, "--matches"),
        help="learning matches per seed (default 100)")
    add("--goals-per-match", dest="goals_per_match", type=typed(positive_int, "--goals-per-match"),
        help="goals in total that end a match (default 10)")
    add("--max-match-time", dest="max_match_time",
        type=typed(number, "--max-match-time", low=0.0, closed="neither"),
        help="cap on the simulated time of a match, s (default 7200)")
    add("--team-a", dest="team_a", metavar="SPEC",
        help="team A: LEARNER+SELECTION[@reset=match] or a hand-coded team, e.g. "
        "nash+regret-matching (the default), ce:utilitarian+epsilon-greedy:0.1, "
        "q+boltzmann:0.5, none+fixed-random, reactive (docs/case_study.md)")
    add("--team-b", dest="team_b", metavar="SPEC",
        help="team B, as --team-a (default nash+uniform)")
    add("--operator", help="shorthand: the value operator of both default teams' learners, "
        "OPERATOR+regret-matching against OPERATOR+uniform (default nash)")
    add("--gamma", type=typed(fraction, "--gamma", closed="left"),
        help="discount factor per decision, in [0, 1) (default 0.95)")
    add("--alpha-schedule", dest="alpha_schedule", choices=("inverse", "constant", "exponential"))
    for name in ("alpha_power", "alpha", "alpha_decay"):
        add(_flag(name), dest=name, type=typed(fraction, _flag(name), closed="right"),
            help="in (0, 1]")
    add("--alpha-floor", dest="alpha_floor", type=typed(fraction, "--alpha-floor"),
        help="in [0, --alpha]")
    add("--decision-interval", dest="decision_interval",
        type=typed(positive_int, "--decision-interval"),
        help="control steps of 50 ms per decision (default 10)")
    add("--touch-unit", dest="touch_unit",
        type=typed(number, "--touch-unit", low=0.0, closed="neither"),
        help="unit of eq. 16's touch in seconds (0.001: milliseconds; default 1)")
    add("--eval-matches", dest="eval_matches", type=typed(integer, "--eval-matches", minimum=0),
        help="matches per evaluation pairing after learning; 0 skips the evaluation (default 3)")
    add("--eval-max-match-time", dest="eval_max_match_time",
        type=typed(number, "--eval-max-match-time", low=0.0, closed="neither"),
        help="cap on the simulated time of an evaluation match, s (default 600)")
    add("--last-window", dest="last_window", type=typed(positive_int, "--last-window"),
        help="final matches tested for team A's advantage (default 20)")
    add("--eval-every", dest="eval_every", type=typed(integer, "--eval-every", minimum=0),
        help="every K learning matches, freeze each learning team and measure its greedy and "
        "sampled policy against the reactive team and uniform play; 0 = off (default 0)")
    add("--curve-matches", dest="curve_matches", type=typed(positive_int, "--curve-matches"),
        help="matches per point, team, policy and opponent of a learning curve (default 4)")
    add("--curve-match-time", dest="curve_match_time",
        type=typed(number, "--curve-match-time", low=0.0, closed="neither"),
        help="cap on the simulated time of a learning-curve match, s (default 300)")
    _sweep_parser(sub)
    return parser


def _sweep_parser(sub: Any) -> None:
    from marl.experiment.options import add_cluster_options, number, option_type, positive_int

    sweep = sub.add_parser(
        "sweep", help="run a grid of study settings times seeds (docs/case_study.md)",
        description="A grid of soccer-study settings times seeds on the experiment engine: one "
        "task per cell and seed, one table per cell with means, 95 % t intervals over seeds and "
        "sign tests, figures with bands.",
    )
    sweep.add_argument("spec", type=Path, help="the sweep spec, a TOML file (docs/ablation.toml)")
    sweep.add_argument("--dry-run", dest="dry_run", action="store_true",
                       help="print the cells, the task count and the estimated CPU time from a "
                       "short calibration, and run nothing")
    sweep.add_argument("--calibration-time", dest="calibration_time", default=20.0,
                       type=option_type(lambda n, v: number(n, v, low=0.0, closed="neither"),
                                        "--calibration-time"),
                       help="simulated seconds per cell of the --dry-run calibration (default 20)")
    group = sweep.add_argument_group("running")
    group.add_argument("--jobs", type=option_type(positive_int, "--jobs"), default=None,
                       help="worker processes (default: every core, never more than the tasks)")
    group.add_argument("--out", type=Path, default=None,
                       help="the run folder (default: a new folder under results/)")
    group.add_argument("--resume", type=Path, default=None, metavar="DIR",
                       help="continue the interrupted sweep in DIR")
    bar = group.add_mutually_exclusive_group()
    bar.add_argument("--progress", dest="progress", action="store_true", default=None)
    bar.add_argument("--no-progress", dest="progress", action="store_false")
    add_cluster_options(group)


def _named_options(exc: Exception) -> str:
    """The message of a settings error with each setting named as its option."""
    message = str(exc)
    for name in _STUDY_OPTIONS + ("seeds",):
        message = message.replace(f"`{name}`", f"`{_flag(name)}`")
    return message


class _Run:
    """Where the run writes, once known, and how to continue it (for the message of an
    interrupted run)."""

    out: Path | None = None
    command: str = "study"


def _study(args: argparse.Namespace, run: _Run) -> int:
    from marl.experiment.files import new_folder
    from marl.experiment.options import JobError, executor_from, refuse_with_resume
    from soccer.study import (
        StudyConfig,
        StudyError,
        check_components,
        default_components,
        load_run_config,
        run_study,
    )

    given = {k: getattr(args, k) for k in _STUDY_OPTIONS if getattr(args, k) is not None}
    if args.operator is not None:
        from marl.operators import operator_spec

        try:
            operator_spec(args.operator)
        except GameTheoryError as exc:
            raise StudyError(f"`--operator` {args.operator!r}: {exc}") from None
        given.setdefault("team_a", f"{args.operator}+regret-matching")
        given.setdefault("team_b", f"{args.operator}+uniform")
    if args.resume is not None:
        if args.out is not None and Path(args.out) != Path(args.resume):
            raise JobError("give either `--out` or `--resume`, not both")
        refuse_with_resume(args, {
            "--seeds": args.seeds is not None, "--seed": args.seed is not None,
            "--operator": args.operator is not None,
            **{_flag(k): True for k in given if getattr(args, k) is not None},
        })
        config = load_run_config(args.resume)
    else:
        first = 0 if args.seed is None else args.seed
        n_seeds = 1 if args.seeds is None else args.seeds
        try:
            config = StudyConfig(seeds=tuple(range(first, first + n_seeds)), **given)
        except StudyError as exc:
            raise StudyError(_named_options(exc)) from None
    components = default_components()
    try:
        check_components(config, components)
    except StudyError as exc:
        raise StudyError(_named_options(exc)) from None
    executor = executor_from(args, tasks=len(config.seeds))
    if args.resume is not None:
        out = Path(args.resume)
    elif args.out is not None:
        out = Path(args.out)
    else:
        out = new_folder("results", f"study-s{config.seeds[0]}x{len(config.seeds)}")
    run.out = out
    progress = args.progress if args.progress is not None else sys.stderr.isatty()
    summary = run_study(config, out, resume=args.resume is not None, components=components,
                        progress=progress, executor=executor)
    sig: dict[str, Any] = summary["significance_last_matches"]
    units = "seeds" if sig["unit"] == "seed" else "matches"
    print(f"results in {out}")
    print(
        f"score difference over the last {sig['window']} matches: mean {sig['mean']:+.2f} "
        f"({units}: {sig['n']}, t-test p = {_p(sig['t_test_p'])}, "
        f"sign test p = {_p(sig['sign_test_p'])})"
    )
    if summary["capped_matches"]:
        print(f"{len(summary['capped_matches'])} matches stopped at the simulated-time cap")
    return 0


def _p(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.3g}"


def _interrupted(signum: int, out: Path | None, command: str = "study") -> str:
    name = signal.Signals(signum).name
    if out is None or not (out / "run.json").is_file():
        return f"{PROG}: interrupted by {name} before the run started; nothing to resume"
    return (f"{PROG}: interrupted by {name}; the finished matches are saved in {out}; "
            f"continue with: {PROG} {command} --resume {out}")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    return guarded(lambda: _command(argv))


def _command(argv: Sequence[str] | None) -> int:
    from marl.experiment import interrupts

    run = _Run()
    try:
        with interrupts.handling():
            args = _parser().parse_args(argv)
            if args.command is None:
                raise _UsageError("a command is required: study or sweep")
            if args.command == "sweep":
                from soccer.sweep import sweep_command

                return sweep_command(args, run)
            return _study(args, run)
    except _UsageError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return closed_output()
    except (GameTheoryError, OSError) as exc:
        print(f"{PROG}: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    except interrupts.Interrupted as stop:
        print(_interrupted(stop.signum, run.out, run.command), file=sys.stderr)
        return interrupts.exit_code(stop.signum)
    except KeyboardInterrupt:
        print(_interrupted(signal.SIGINT, run.out, run.command), file=sys.stderr)
        return interrupts.exit_code(signal.SIGINT)


if __name__ == "__main__":
    from marl.experiment.interrupts import exit_process

    exit_process(main())
