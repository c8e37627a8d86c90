"""The ``compare`` job: learners side by side on a repeated matrix game or a Markov game.

``python -m marl compare --game shapley --learners regret-matching,hedge --steps 20000`` and
``python -m marl compare --game grid-soccer --learners foe-q,friend-q --steps 100000`` are one
job with one :func:`compare` function, one :class:`CompareReport` and one command line
(:func:`compare_over` runs it at several values of one setting, ``--vary gamma=0.8,0.9``). The
game's registry decides the side: catalogue names and ``.nfg`` files are matrix games
(:mod:`marl.compare_matrix`, learners of :data:`marl.matrix.MATRIX_LEARNERS`), the names of
:data:`marl.envs.MARKOV_GAMES` are Markov games (:mod:`marl.compare_markov`, learners of
:data:`marl.learners.MARKOV_LEARNERS`).

Both sides run on the experiment engine (:mod:`marl.experiment`): one task per learner and
seed, each task's generator derived from its seed alone, so results are the same whatever the
executor and the number of workers (RUN-ENGINE-1); every finished task is saved atomically in
the run folder, an interrupted run continues with ``resume=True`` (``--resume DIR``), and the
statistics are 95% Student-t intervals over seeds (:mod:`marl.experiment.stats`). Options
that do not apply to the game (``gamma`` on a matrix game, ``checkpoints`` on a Markov game)
are refused, never ignored.

Examples
--------
>>> from pathlib import Path
>>> import tempfile
>>> out = Path(tempfile.mkdtemp()) / "run"
>>> report = compare("matching-pennies", ["regret-matching", "hedge"], steps=500, seeds=3,
...                  out=out, jobs=1, plots=False)
>>> report.kind, sorted(report.final)
('matrix', ['hedge', 'regret-matching'])
>>> sorted(p.name for p in out.iterdir() if p.is_file())
['curves.csv', 'run.json', 'runs.csv', 'summary.csv', 'summary.json']
>>> markov = compare("grid-game-1", ["friend-q"], steps=300, seeds=2, jobs=1, plots=False)
>>> markov.kind, markov.summary[0]["exact_status"]
('markov', 'success')
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from gametheory.errors import GameTheoryError
from marl import compare_markov, compare_matrix
from marl.envs import MARKOV_GAMES
from marl.experiment import Executor, ExperimentResult, RunDirectory, Task, run_experiment
from marl.experiment.options import JobError, available_cores, integer, number, positive_int
from marl.learners import MARKOV_LEARNERS, learner_spec
from marl.matrix import MATRIX_LEARNERS
from marl.reporting import format_table, write_csv

__all__ = [
    "KINDS", "VARIABLE", "CompareReport", "Plan", "check_settings", "compare", "compare_over",
    "game_kind", "parse_learners", "plan", "plan_over",
]

#: The options each side of the job takes beyond the shared ones.
KINDS: dict[str, tuple[str, ...]] = {
    "matrix": ("checkpoints", "engine"),
    "markov": ("gamma", "alpha_floor", "epsilon", "reward_scaling"),
}
_FLAGS = {"checkpoints": "--checkpoints", "engine": "--engine", "gamma": "--gamma",
          "alpha_floor": "--alpha-floor", "epsilon": "--epsilon",
          "reward_scaling": "--no-reward-scaling"}


@dataclass(frozen=True, eq=False)
class CompareReport:
    """What :func:`compare` computed, for a matrix or a Markov game.

    Attributes
    ----------
    kind
        ``"matrix"`` or ``"markov"``.
    seeds
        The seeds of the tasks (matrix games: the replicates ``r`` of
        ``default_rng([seed, r])``).
    final
        ``learner -> metric -> (S,)`` final values per seed.
    curves, times
        Matrix games: ``learner -> metric -> (S, C)`` at the checkpoint ``times``.
    summary, runs
        The rows of ``summary.csv`` and ``runs.csv``.
    exact
        Markov games: each learner's exact planning solution at the reference state.
    """

    game: str
    kind: str
    learners: tuple[str, ...]
    steps: int
    seeds: tuple[int, ...]
    final: dict[str, dict[str, np.ndarray]]
    summary: list[dict[str, Any]]
    runs: list[dict[str, Any]]
    headers: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    curves: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    times: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    exact: dict[str, dict[str, Any]] = field(default_factory=dict)
    out: Path | None = None
    files: tuple[Path, ...] = ()
    computed: tuple[str, ...] = ()
    skipped: tuple[str, ...] = ()
    variant: str = ""

    def table(self) -> str:
        """The printed table: mean and 95% interval half-width over seeds."""
        return format_table(list(self.headers), [list(r) for r in self.rows])

    def caption(self) -> str:
        note = ("" if self.kind == "matrix" else
                "; * exact solution did not converge")
        at = f" at {self.variant}" if self.variant else ""
        return (f"{self.game}{at}: {self.steps} steps, {len(self.seeds)} seeds "
                f"(mean ± 95% interval half-width over seeds{note})")


def game_kind(game: str) -> str:
    """``"markov"`` for a name of :data:`~marl.envs.MARKOV_GAMES`, else ``"matrix"``."""
    return "markov" if isinstance(game, str) and game in MARKOV_GAMES else "matrix"


def parse_learners(kind: str, text: str | Sequence[str] | None) -> list[str]:
    """Learner specs from a comma-separated list, checked against the side's registry."""
    side = compare_matrix if kind == "matrix" else compare_markov
    if text is None:
        return list(side.DEFAULT_LEARNERS)
    if isinstance(text, str):
        names = [s.strip() for s in text.split(",")]
    elif isinstance(text, Sequence) and all(isinstance(s, str) for s in text):
        names = [s.strip() for s in text]
    else:
        raise JobError(
            f"`--learners` must be a comma-separated string or a list of names; got {text!r}")
    names = [n for n in names if n]
    if not names:
        raise JobError("`--learners` must name at least one learner")
    for name in names:
        if kind == "matrix":
            if name not in MATRIX_LEARNERS:
                known = ", ".join(MATRIX_LEARNERS)
                raise JobError(f"`--learners`: unknown matrix-game learner {name!r}; known: "
                               f"{known} (Markov games take {', '.join(MARKOV_LEARNERS)})")
        else:
            try:
                learner_spec(name)
            except GameTheoryError as exc:
                raise JobError(str(exc)) from None
    if len(set(names)) != len(names):
        raise JobError(f"`--learners` lists a learner twice: {','.join(names)}")
    return names


def check_settings(kind: str, given: Mapping[str, Any], learners: Sequence[str]
                   ) -> dict[str, Any]:
    """Every setting of the job, checked, with the side's defaults for those not given."""
    other = "markov" if kind == "matrix" else "matrix"
    wrong = [_FLAGS[k] for k in KINDS[other] if given.get(k) is not None]
    if wrong:
        which = "Markov" if other == "markov" else "matrix"
        raise JobError(f"{', '.join(wrong)} appl{'y' if len(wrong) > 1 else 'ies'} to {which} "
                       f"games only; drop {'them' if len(wrong) > 1 else 'it'} for this game")
    defaults = (compare_matrix if kind == "matrix" else compare_markov).DEFAULTS
    out = {k: (defaults[k] if given.get(k) is None else given[k]) for k in defaults}
    out["steps"] = positive_int("--steps", out["steps"])
    out["seeds"] = positive_int("--seeds", out["seeds"])
    out["seed"] = integer("--seed", 0 if given.get("seed") is None else given["seed"], minimum=0)
    if kind == "matrix":
        out["checkpoints"] = positive_int("--checkpoints", out["checkpoints"])
        if out["engine"] not in ("numpy", "auto"):
            raise JobError(f"`--engine` must be 'numpy' or 'auto'; got {out['engine']!r}")
        return out
    out["gamma"] = number("--gamma", out["gamma"], low=0.0, high=1.0, closed="left")
    out["alpha_floor"] = number("--alpha-floor", out["alpha_floor"], low=0.0, high=1.0,
                                closed="right")
    out["epsilon"] = number("--epsilon", out["epsilon"], low=0.0, high=1.0)
    out["reward_scaling"] = bool(out["reward_scaling"])
    readers = [n for n in learners if learner_spec(n)[1].reads_epsilon]
    if given.get("epsilon") is not None and not readers:
        users = ", ".join(n for n, s in MARKOV_LEARNERS.items() if s.reads_epsilon)
        raise JobError(f"`--epsilon` is read by {users} only, and none of the learners "
                       f"{','.join(learners)} is; drop it")
    return out


def _executor(jobs: int | None, tasks: int) -> Executor:
    from marl.experiment import InProcess, LocalProcesses

    count = available_cores() if jobs is None else positive_int("--jobs", jobs)
    workers = min(count, max(1, tasks))
    return InProcess() if workers == 1 else LocalProcesses(workers)


@dataclass(frozen=True)
class Plan:
    """A compare run before it runs: the game, its checked settings and its tasks."""

    kind: str
    name: str
    nfg: Any
    learners: list[str]
    settings: dict[str, Any]
    tasks: list[Task]
    function: Any


def plan(game: str, learners: Sequence[str] | str | None = None, **options: Any) -> Plan:
    """Check a compare run's game, learners and ``options`` (:func:`compare`'s settings) and
    list its tasks, creating nothing; raises :class:`JobError` as :func:`compare` does."""
    kind = game_kind(game)
    names = parse_learners(kind, learners)
    unknown = sorted(set(options) - set(_SETTINGS))
    if unknown:
        raise JobError(f"unknown compare settings {', '.join(unknown)}; known: "
                       f"{', '.join(_SETTINGS)}")
    settings = check_settings(kind, options, names)
    if kind == "matrix":
        name, nfg = compare_matrix.load_game(game)
        return Plan(kind, name, nfg, names, settings, compare_matrix.tasks(nfg, names, settings),
                    compare_matrix.run_task)
    return Plan(kind, game, None, names, settings, compare_markov.tasks(game, names, settings),
                compare_markov.run_task)


_SETTINGS = ("steps", "seeds", "seed", "checkpoints", "engine", "gamma", "alpha_floor",
             "epsilon", "reward_scaling")


def compare(
    game: str,
    learners: Sequence[str] | str | None = None,
    *,
    steps: int | None = None,
    seeds: int | None = None,
    seed: int | None = None,
    out: str | os.PathLike[str] | None = None,
    resume: bool = False,
    jobs: int | None = None,
    executor: Executor | None = None,
    progress: bool = False,
    plots: bool = True,
    checkpoints: int | None = None,
    engine: str | None = None,
    gamma: float | None = None,
    alpha_floor: float | None = None,
    epsilon: float | None = None,
    reward_scaling: bool | None = None,
) -> CompareReport:
    """Run the compare job on ``game`` (see the module docstring) and return its report.

    Parameters
    ----------
    game
        A catalogue name or ``.nfg`` path (matrix game) or a name of
        :data:`~marl.envs.MARKOV_GAMES`.
    learners
        Names (comma-separated or a list) of the side's learner registry; ``None``: its
        defaults.
    steps, seeds, seed
        Steps per run (matrix 20,000, Markov 200,000), number of seeds (10, 5), first seed (0).
    out
        The run folder; it must not exist or be empty unless ``resume``. ``None``: a temporary
        folder, deleted afterwards (nothing is kept).
    resume
        Continue the run in ``out`` (same settings): finished tasks are read back, not rerun.
    jobs, executor
        Worker processes (``None``: every core; 1: this process), or an executor to use.
    progress, plots
        Show one progress bar over all tasks; draw the figures.
    checkpoints, engine
        Matrix games only: log-spaced report times (30); ``"auto"`` runs the learners the
        compiled self-play loop implements through it, with the same results.
    gamma, alpha_floor, epsilon, reward_scaling
        Markov games only: discount (0.9), learning-rate floor (0.001), Q-learning's
        exploration rate (0.1), scale rewards by ``1 - gamma`` (true).

    Raises
    ------
    JobError
        For a bad or inapplicable option, before anything is created.
    """
    given = {"steps": steps, "seeds": seeds, "seed": seed, "checkpoints": checkpoints,
             "engine": engine, "gamma": gamma, "alpha_floor": alpha_floor, "epsilon": epsilon,
             "reward_scaling": reward_scaling}
    made = plan(game, learners, **given)
    job = {"job": "compare", "kind": made.kind, "game": str(game),
           "learners": made.learners} | made.settings
    result, folder = _run(made.tasks, made.function, job, made.name, out=out, resume=resume,
                          jobs=jobs, executor=executor, progress=progress)
    return _report(made, result, folder, plots)


def compare_over(
    option: str,
    values: Sequence[Any],
    game: str,
    learners: Sequence[str] | str | None = None,
    *,
    out: str | os.PathLike[str] | None = None,
    resume: bool = False,
    jobs: int | None = None,
    executor: Executor | None = None,
    progress: bool = False,
    plots: bool = True,
    **options: Any,
) -> tuple[CompareReport, ...]:
    """The compare job at several values of one setting, as one run on the engine.

    Every value's tasks (keys ``<option>=<value>/<learner>/...``) share one run folder, one
    executor and one progress bar, so the grid runs in parallel and resumes as one run. Each
    value's report is written to ``<out>/<option>=<value>/`` as :func:`compare` writes it, and
    ``<out>/grid.csv`` stacks their summaries with the value as first column.

    Parameters
    ----------
    option
        The setting that varies: one of :data:`VARIABLE` for the game's side.
    values
        At least two distinct values, each checked as ``option`` itself would be.
    game, learners, out, resume, jobs, executor, progress, plots, options
        As for :func:`compare` (``options`` are its other settings, fixed across values).

    Examples
    --------
    >>> reports = compare_over("steps", [200, 400], "matching-pennies", "regret-matching",
    ...                        seeds=2, jobs=1, plots=False)
    >>> [(r.variant, r.steps) for r in reports]
    [('steps=200', 200), ('steps=400', 400)]
    """
    plans = plan_over(option, values, game, learners, **options)
    checked = [p.settings[option] for p in plans]
    labels = [f"{option}={v}" for v in checked]
    tasks = [replace(t, key=f"{label}/{t.key}") for label, p in zip(labels, plans, strict=True)
             for t in p.tasks]
    fixed = {k: v for k, v in plans[0].settings.items() if k != option}
    job = {"job": "compare", "kind": plans[0].kind, "game": str(game),
           "learners": plans[0].learners, "vary": option, "values": checked} | fixed
    result, folder = _run(tasks, plans[0].function, job, plans[0].name, out=out,
                          resume=resume, jobs=jobs, executor=executor, progress=progress)
    _refuse_failures(result, len(tasks))
    reports = []
    for label, made in zip(labels, plans, strict=True):
        prefix = f"{label}/"
        part = ExperimentResult(
            directory=result.directory / label,
            values={k[len(prefix):]: v for k, v in result.values.items() if k.startswith(prefix)},
            failures={},
            computed=[k for k in result.computed if k.startswith(prefix)],
            skipped=[k for k in result.skipped if k.startswith(prefix)])
        reports.append(_report(made, part, None if folder is None else folder / label, plots,
                               variant=label))
    if folder is not None:
        rows = [{option: v} | row for v, r in zip(checked, reports, strict=True)
                for row in r.summary]
        write_csv(folder / "grid.csv", rows)
    return tuple(reports)


def plan_over(option: str, values: Sequence[Any], game: str,
              learners: Sequence[str] | str | None = None, **options: Any) -> list[Plan]:
    """:func:`plan` at each of ``values`` of ``option``, checked as :func:`compare_over` does."""
    kind = game_kind(game)
    flag = _FLAGS.get(option, f"--{option.replace('_', '-')}")
    if option not in VARIABLE[kind]:
        raise JobError(f"`--vary`: on {kind} games one of {', '.join(VARIABLE[kind])} can vary; "
                       f"got {option!r}")
    if options.get(option) is not None:
        raise JobError(f"`{flag}` is given both alone and in `--vary`; give it once")
    if isinstance(values, str) or len(values) < 2:
        raise JobError(f"`--vary` needs at least two values of {option}; got {values!r}")
    plans = [plan(game, learners, **(options | {option: v})) for v in values]
    checked = [p.settings[option] for p in plans]
    if len(set(checked)) != len(checked):
        raise JobError(f"`--vary` lists a value of {option} twice: {checked}")
    return plans


#: The settings :func:`compare_over` can vary, per side of the job.
VARIABLE: dict[str, tuple[str, ...]] = {
    "matrix": ("steps",),
    "markov": ("steps", "gamma", "alpha_floor", "epsilon"),
}


def _run(tasks: list[Task], function: Any, job: dict[str, Any], name: str, *,
         out: str | os.PathLike[str] | None, resume: bool, jobs: int | None,
         executor: Executor | None, progress: bool) -> tuple[ExperimentResult, Path | None]:
    """Run ``tasks`` in ``out`` (a temporary folder if ``None``, deleted afterwards)."""
    runner = executor if executor is not None else _executor(jobs, len(tasks))
    if out is None:
        if resume:
            raise JobError("`resume` needs the run folder `out`")
        with tempfile.TemporaryDirectory(prefix="compare-") as folder:
            run = RunDirectory(Path(folder) / "run")
            return run_experiment(tasks, function, run, job=job, executor=runner,
                                  progress=progress, description=f"compare {name}"), None
    run = RunDirectory(out)
    return run_experiment(tasks, function, run, job=job, resume=resume, executor=runner,
                          progress=progress, description=f"compare {name}"), Path(out)


def _refuse_failures(result: ExperimentResult, tasks: int) -> None:
    if result.failures:
        key, error = next(iter(result.failures.items()))
        last = error.strip().splitlines()[-1] if error.strip() else "failed"
        raise JobError(f"{len(result.failures)} of {tasks} tasks failed (first: {key}: "
                       f"{last}); the traceback is in {result.directory / key / 'error.txt'}")


def _report(made: Plan, result: ExperimentResult, out: Path | None, plots: bool,
            variant: str = "") -> CompareReport:
    _refuse_failures(result, len(made.tasks))
    kind, name, names, settings = made.kind, made.name, made.learners, made.settings
    all_tasks = made.tasks
    common = {"game": name, "kind": kind, "learners": tuple(names), "steps": settings["steps"],
              "out": out, "computed": tuple(result.computed), "skipped": tuple(result.skipped),
              "variant": variant}
    if kind == "matrix":
        made_ = compare_matrix.summarise(result.values, all_tasks, names)
        report = CompareReport(
            **common, seeds=tuple(range(settings["seeds"])), final=made_["final"],
            summary=made_["summary"], runs=made_["runs"], headers=tuple(made_["headers"]),
            rows=tuple(tuple(r) for r in made_["rows"]), curves=made_["curves"],
            times=made_["times"])
        if out is None:
            return report
        files = compare_matrix.write(report, out, plots=plots, shape=made.nfg.shape,
                                     seed=settings["seed"], curve_rows=made_["curve_rows"])
    else:
        made_ = compare_markov.summarise(result.values, all_tasks, names,
                                         {"game": name} | settings)
        report = CompareReport(
            **common, seeds=tuple(settings["seed"] + k for k in range(settings["seeds"])),
            final=made_["final"], summary=made_["summary"], runs=made_["runs"],
            headers=tuple(made_["headers"]), rows=tuple(tuple(r) for r in made_["rows"]),
            exact=made_["exact"])
        if out is None:
            return report
        files = compare_markov.write(report, out, plots=plots, exact=made_["exact"])
    return CompareReport(**{**report.__dict__, "files": tuple(files)})
