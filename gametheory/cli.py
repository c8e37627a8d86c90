"""The command line: ``python -m gametheory {nash,ce,cce,catalog,demo}``.

``nash GAME --method M`` prints the equilibria found by one method as JSON,
``{"status", "method", "equilibria": [{"strategies", "payoffs", "gap"}], ...}``; ``ce GAME`` and
``cce GAME`` print ``{"status", "concept", "objective", "distribution", "payoffs", "gap", ...}``.
``GAME`` is a Gambit ``.nfg`` file or a catalog name (``python -m gametheory catalog`` lists
them). ``--format text`` prints a table for people; ``--certify`` adds exact certificates with
every rational written as a string (``"2/3"``).

Exit status: 0 when the solve succeeded, 1 when it ran but found nothing verified (the status
says why), 2 for bad input (missing or malformed file, unknown game, method or objective, a
method that does not apply to the game), 141 when the reader of standard output went away
(``| head``, silently). Errors are one line on stderr, ``error: ...``; the
command never prints a traceback. The methods, their checks and the demonstration's solvers come
from the solver registry (:mod:`gametheory.solvers.registry`); solver modules are imported only
when their method is asked for, so a missing optional module is reported by name.

This module holds the parser and the entry point; the commands are in the private
``gametheory._cli_commands`` and the printing in ``gametheory._cli_format``.

Examples
--------
>>> import contextlib, io, json
>>> out = io.StringIO()
>>> with contextlib.redirect_stdout(out):
...     code = main(["nash", "prisoners-dilemma", "--method", "pure"])
>>> code, json.loads(out.getvalue())["equilibria"][0]["strategies"]
(0, [[0.0, 1.0], [0.0, 1.0]])
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from collections.abc import Sequence
from typing import NoReturn

from gametheory import __version__
from gametheory._cli_commands import METHODS, OBJECTIVES, CliError, _correlated, _demo, _nash
from gametheory._cli_format import _catalog_text, _correlated_text, _nash_text
from gametheory._streams import closed_output, guarded
from gametheory.errors import GameTheoryError

__all__ = ["CliError", "main"]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise CliError(message)


# -- entry point ----------------------------------------------------------------------------


def _parser() -> _Parser:
    game_help = (
        "a Gambit .nfg file (payoff or outcome version) or a catalog name such as chicken, "
        "shapley, coordination-3 (see `python -m gametheory catalog`)"
    )
    parser = _Parser(
        prog="python -m gametheory",
        description="Nash, correlated and coarse correlated equilibria of normal-form games; "
        "every answer is verified, and can be certified in exact rationals.",
        epilog="GAME is a Gambit .nfg file or a catalog name (`python -m gametheory catalog`).\n"
        "examples:\n"
        "  python -m gametheory nash game.nfg --method vertex --certify\n"
        "  python -m gametheory nash chicken --method lemke-howson --format text\n"
        "  python -m gametheory ce shapley --objective max-entropy\n"
        "exit status: 0 solved, 1 nothing verified found, 2 bad input",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--version", action="version", version=f"gametheory-marl-soccer {__version__}"
    )
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    commands.required = True

    def common(sub: argparse.ArgumentParser) -> None:
        sub.add_argument("game", metavar="GAME", help=game_help)
        sub.add_argument("--format", choices=("json", "text"), default="json",
                         help="JSON (default) or a table for people")
        sub.add_argument("--certify", action="store_true",
                         help="add exact certificates (rationals written as strings)")
        sub.add_argument("--payoff-rationals", choices=("decimal", "exact", "limit"),
                         default="decimal",
                         help="how float payoffs become rationals for --certify (default "
                         "decimal: the shortest decimal of each float; .nfg files use their "
                         "exact numbers)")
        sub.add_argument("--tol", type=float, default=None,
                         help="equilibrium tolerance, relative to the payoff range (default 1e-6)")

    nash = commands.add_parser("nash", help="Nash equilibria by one method",
                               description="Nash equilibria of GAME by one method.")
    common(nash)
    nash.add_argument("--method", choices=tuple(METHODS), default=None,
                      help="default: support for two players, n-player otherwise")
    nash.add_argument("--initial-label", type=int, default=None,
                      help="the label Lemke-Howson drops first (default 0)")
    nash.add_argument("--max-equilibria", type=int, default=None,
                      help="n-player: stop after this many (0 for all; default 1)")
    nash.add_argument("--seed", type=int, default=None,
                      help="n-player: seed of the random starting points (default 0)")
    for concept, label in (("ce", "correlated"), ("cce", "coarse correlated")):
        sub = commands.add_parser(concept, help=f"a {label} equilibrium (LP)",
                                  description=f"A {label} equilibrium of GAME that is optimal "
                                  f"for the objective.")
        common(sub)
        sub.add_argument("--objective", default="utilitarian", metavar="OBJECTIVE",
                         help=f"one of {', '.join(OBJECTIVES)} (default utilitarian)")
        sub.add_argument("--weights", default=None,
                         help="for --objective linear: a JSON array of the game's shape")
        sub.add_argument("--backend", default=None,
                         help="backend: highs, clarabel or cvxpy (default: the solver's for "
                         "LP objectives, clarabel for max-gini and max-entropy)")
    commands.add_parser("catalog", help="list the catalog games")
    commands.add_parser("demo", help="a short demonstration on catalog games")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit status.

    Warnings (for instance that a game is degenerate) are printed after the run, one line each
    on stderr as ``warning: ...``, without the source line Python's default display adds.
    """
    return guarded(lambda: _command(argv))


def _command(argv: Sequence[str] | None) -> int:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code = _main(argv)
    for message in dict.fromkeys(" ".join(str(w.message).split()) for w in caught):
        print(f"warning: {message}", file=sys.stderr)
    return code


def _main(argv: Sequence[str] | None) -> int:
    try:
        args = _parser().parse_args(argv)
        if args.command == "catalog":
            print(_catalog_text())
            return 0
        if args.command == "demo":
            _demo(print)
            return 0
        if args.tol is not None and not (math.isfinite(args.tol) and args.tol >= 0):
            raise CliError(f"--tol must be a non-negative number; got {args.tol}")
        if args.command == "nash":
            out, ok = _nash(args)
            text = _nash_text
        else:
            out, ok = _correlated(args)
            text = _correlated_text
        print(text(out) if args.format == "text" else json.dumps(out, indent=2))
        return 0 if ok else 1
    except CliError as exc:
        return _fail(str(exc), 2)
    except BrokenPipeError:
        return closed_output()
    except (GameTheoryError, ValueError, OSError) as exc:
        return _fail(str(exc) or type(exc).__name__, 2)
    except KeyboardInterrupt:
        return _fail("interrupted", 130)
    except Exception as exc:  # the command line never shows a traceback
        return _fail(f"unexpected {type(exc).__name__}: {exc}", 1)


def _fail(message: str, code: int) -> int:
    print("error: " + " ".join(message.split()), file=sys.stderr)
    return code
