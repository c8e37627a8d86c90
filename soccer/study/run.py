"""Running the soccer case study on the experiment engine: one task per seed.

:func:`run_study` turns a :class:`~soccer.study.config.StudyConfig` into one
:class:`~marl.experiment.engine.Task` per seed (``seed-<s>``, with ``matches`` plus the
evaluation matches as its progress units) and runs them with
:func:`~marl.experiment.engine.run_experiment`. The task function, :func:`seed_task`, plays that
seed's learning matches in the task's folder, writes ``checkpoint.npz`` (and the rows so far,
``matches.csv``) after every match, then plays the evaluation matches, and returns the seed's
rows; it reports progress after every learning match and every evaluation match. The engine
writes the returned rows to ``seed-<s>/result.json``; the aggregation
(:mod:`soccer.study.report`) reads them back from there, so a resumed run and an uninterrupted
one aggregate the very same values.

Resuming (``resume=True``) skips the seeds whose ``result.json`` exists and continues the others
from their checkpoints, giving exactly the rows and tables of an uninterrupted run
(CASE-RESUME-1, ``proofs_notes/case_study.md``): everything a match depends on (tables, regrets,
the three generators' states, the bookkeeping of visited states and of the previous policy) is in
the checkpoint, and the world is reset at the start of every match. A seed whose finished
matches are on record but whose checkpoint is gone is refused, as is a seed whose folder is gone
(the engine's check): restarting it would silently replace finished work.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from marl.experiment.engine import RunDirectory, RunError, Task, run_experiment, software_versions
from marl.experiment.executors import Executor, InProcess, LocalProcesses
from marl.experiment.files import OutputError, write_text
from soccer.checkpoint import load_checkpoint, save_checkpoint
from soccer.match import (
    LearningTeam,
    World,
    joint_coverage,
    play_match,
    policy_changes,
    policy_entropy,
    q_change,
)
from soccer.study.config import (
    Components,
    StudyConfig,
    StudyError,
    check_components,
    default_components,
    evaluation_matches,
    team_specs,
)
from soccer.study.evaluation import Report, _evaluate, curve_point, curve_units
from soccer.study.report import ROW_FIELDS, csv_text, write_outputs

__all__ = [
    "JOB",
    "SeedResult",
    "curve_point",
    "curve_units",
    "load_run_config",
    "run_seed",
    "run_study",
    "seed_task",
    "study_tasks",
]

#: The ``job`` name recorded in ``run.json``.
JOB = "soccer study"


@dataclass(frozen=True)
class SeedResult:
    """Rows of one seed: its learning matches and its evaluation matches."""

    seed: int
    rows: list[dict[str, Any]]
    evaluation: list[dict[str, Any]]
    curves: list[dict[str, Any]] = dataclasses.field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {"seed": self.seed, "rows": self.rows, "evaluation": self.evaluation,
                "curves": self.curves}


def _generators(seed: int) -> list[np.random.Generator]:
    # Streams: world, team A, team B, evaluation. Spawned, so they are independent.
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(4)]


def _strip(arrays: Mapping[str, np.ndarray], prefix: str) -> dict[str, np.ndarray]:
    return {k.removeprefix(prefix): v for k, v in arrays.items() if k.startswith(prefix)}


def _no_report(units: int, note: str = "") -> None:
    return None


def _rows_on_record(directory: Path) -> int:
    path = directory / "matches.csv"
    return max(0, len(path.read_text().splitlines()) - 1) if path.is_file() else 0


def _check_resumable(directory: Path, seed: int) -> None:
    """Refuse a seed whose finished matches are recorded but whose checkpoint is gone."""
    done = _rows_on_record(directory)
    if done and not (directory / "checkpoint.npz").is_file():
        raise StudyError(
            f"seed {seed}: {directory} records {done} finished matches but its checkpoint.npz "
            "is gone, so they cannot be continued: restore the checkpoint or start a new run"
        )


def _state(team: Any) -> dict[str, np.ndarray]:
    # Hand-coded teams keep nothing.
    return team.state_dict() if isinstance(team, LearningTeam) else {}


def _load(team: Any, arrays: Mapping[str, np.ndarray]) -> None:
    if isinstance(team, LearningTeam):
        team.load_state_dict(arrays)


def _most_likely(team: Any, mask: np.ndarray) -> np.ndarray:
    if isinstance(team, LearningTeam):
        return team.most_likely_actions(mask)
    return np.zeros((mask.shape[0], 3), dtype=np.int64)


def _q(team: Any) -> np.ndarray | None:
    return team.q_table() if isinstance(team, LearningTeam) else None


def _entropy(team: Any, world: World, states: np.ndarray) -> float:
    probabilities = getattr(team, "probabilities", None)
    if probabilities is None:
        return 0.0
    return policy_entropy([probabilities(int(s), world) for s in states])


def _measures(team: Any, world: World, played: np.ndarray, known: np.ndarray,
              tried: np.ndarray, q_before: np.ndarray | None) -> dict[str, Any]:
    """The convergence measures of one team over one match (CASE-MEASURE-1)."""
    states = np.flatnonzero(played)
    return {
        "entropy": _entropy(team, world, states),
        "coverage": joint_coverage(tried, states),
        "q_change": q_change(q_before, _q(team)),
        "new_states": int((played & ~known).sum()),
    }


def run_seed(
    config: StudyConfig,
    seed: int,
    directory: Path | str,
    *,
    components: Components | None = None,
    resume: bool = False,
    report: Report = _no_report,
    on_match: Callable[[int, dict[str, Any]], None] | None = None,
) -> SeedResult:
    """Play the learning matches and the evaluation of one seed, checkpointing after each match.

    Parameters
    ----------
    config
        The study's settings.
    seed
        The seed of this run (its four generators are spawned from it).
    directory
        The seed's own folder (``<run>/seed-<seed>/``): ``checkpoint.npz`` and ``matches.csv``.
    components
        World and team factories (:func:`~soccer.study.config.default_components` if omitted).
    resume
        Continue from ``checkpoint.npz`` if it exists.
    report
        Called as ``report(units_done, note)`` after every learning, curve and evaluation match.
    on_match
        Called as ``on_match(seed, row)`` after each match's checkpoint is written; an exception
        raised there stops the run with all finished matches saved.
    """
    comps = components if components is not None else default_components()
    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "checkpoint.npz"
    world = comps.make_world(config)
    n_states = int(world.n_team_states)
    team_a = comps.make_team(config, "A", n_states)
    team_b = comps.make_team(config, "B", n_states)
    specs = team_specs(config)
    # What a team reset every match starts each match from.
    fresh = {"A": _state(team_a), "B": _state(team_b)}
    rngs = _generators(seed)
    seen_a = np.zeros(n_states, dtype=bool)
    seen_b = np.zeros(n_states, dtype=bool)
    tried_a = np.zeros((n_states, 27), dtype=bool)
    tried_b = np.zeros((n_states, 27), dtype=bool)
    previous = _most_likely(team_a, seen_a)
    rows: list[dict[str, Any]] = []
    curves: list[dict[str, Any]] = []
    expected = {"study": config.to_json(), "seed": seed}
    done = 0

    def tick(note: str) -> None:
        nonlocal done
        done += 1
        report(done, note)

    if resume:
        _check_resumable(folder, seed)
    if resume and path.exists():
        ckpt = load_checkpoint(path, expected_config=expected)
        arrays = ckpt.arrays
        _load(team_a, _strip(arrays, "team_a."))
        _load(team_b, _strip(arrays, "team_b."))
        previous = arrays["previous_policy_a"].copy()
        seen_a = arrays["seen_a"].copy()
        seen_b = arrays["seen_b"].copy()
        tried_a = arrays["tried_a"].copy()
        tried_b = arrays["tried_b"].copy()
        for g, state in zip(rngs, ckpt.meta["generators"], strict=True):
            g.bit_generator.state = state
        rows = [dict(r) for r in ckpt.meta["rows"]]
        curves = [dict(r) for r in ckpt.meta["curves"]]
        done = len(rows) + sum(int(r["matches"]) for r in curves)
        report(done, f"seed {seed} resumed after match {len(rows)}")
    elif path.exists():
        raise StudyError(f"{path} exists; pass resume=True to continue that run")
    for k in range(len(rows), config.matches):
        for side, team in (("A", team_a), ("B", team_b)):
            if specs[side].reset == "match":
                _load(team, fresh[side])
        known_a, known_b = seen_a.copy(), seen_b.copy()
        played_a = np.zeros(n_states, dtype=bool)
        played_b = np.zeros(n_states, dtype=bool)
        q_a, q_b = _q(team_a), _q(team_b)
        outcome = play_match(
            world, team_a, team_b, rngs=(rngs[0], rngs[1], rngs[2]),
            goals_per_match=config.goals_per_match, max_match_time=config.max_match_time,
            visited_a=played_a, visited_b=played_b, tried_a=tried_a, tried_b=tried_b,
        )
        seen_a |= played_a
        seen_b |= played_b
        current = _most_likely(team_a, seen_a)
        row = {"seed": seed, "match": k + 1, **outcome.as_row()}
        row["policy_changes_a"] = policy_changes(previous, current, known_a)
        row["states_seen_a"] = int(seen_a.sum())
        row["states_seen_b"] = int(seen_b.sum())
        for side, team, played, known, tried, q0 in (
            ("a", team_a, played_a, known_a, tried_a, q_a),
            ("b", team_b, played_b, known_b, tried_b, q_b),
        ):
            for name, value in _measures(team, world, played, known, tried, q0).items():
                row[f"{name}_{side}"] = value
        row = {c: row[c] for c in ROW_FIELDS}
        previous = current
        rows.append(row)
        capped = " (time cap)" if row["capped"] else ""
        tick(f"seed {seed} match {k + 1} {row['goals_a']}:{row['goals_b']}{capped}")
        if config.eval_every and (k + 1) % config.eval_every == 0:
            curves.extend(curve_point(config, seed, k + 1, {"A": team_a, "B": team_b}, comps,
                                      report=tick))
        arrays = {f"team_a.{k2}": v for k2, v in _state(team_a).items()}
        arrays.update({f"team_b.{k2}": v for k2, v in _state(team_b).items()})
        arrays.update(previous_policy_a=previous, seen_a=seen_a, seen_b=seen_b,
                      tried_a=tried_a, tried_b=tried_b)
        save_checkpoint(
            path,
            arrays=arrays,
            meta={
                "config": expected,
                "matches_done": len(rows),
                "generators": [g.bit_generator.state for g in rngs],
                "rows": rows,
                "curves": curves,
            },
        )
        # The checkpoint first: rows on record without it are refused on resume.
        write_text(folder / "matches.csv", csv_text(rows, ROW_FIELDS))
        if on_match is not None:
            on_match(seed, row)
    evaluation = _evaluate(config, seed, world, team_a, team_b, comps, rngs[3],
                           lambda units, note="": report(done + units, note))
    return SeedResult(seed=seed, rows=rows, evaluation=evaluation, curves=curves)


def seed_task(
    config: StudyConfig,
    components: Components,
    on_match: Callable[[int, dict[str, Any]], None] | None,
    task: Task,
    workdir: Path,
    resume: bool,
    report: Report,
) -> dict[str, Any]:
    """The engine's task function (bound to the study with :func:`functools.partial`): one
    seed in its task folder; returns ``{"seed", "rows", "evaluation"}``."""
    result = run_seed(config, task.seed, workdir, components=components, resume=resume,
                      report=report, on_match=on_match)
    return result.to_json()


def study_tasks(config: StudyConfig, components: Components) -> list[Task]:
    """One task per seed, keyed ``seed-<s>``, with its learning and evaluation matches as
    units."""
    units = config.matches + curve_units(config, components) + evaluation_matches(config,
                                                                                   components)
    return [Task(key=f"seed-{s}", seed=s, units=units) for s in config.seeds]


def job_document(config: StudyConfig) -> dict[str, Any]:
    """What ``run.json`` records as the job: its name and every setting."""
    return {"job": JOB, **config.to_json()}


def load_run_config(out_dir: Path | str) -> StudyConfig:
    """The configuration recorded in a run folder's ``run.json``."""
    run = RunDirectory(out_dir)
    if not (run.path / "run.json").is_file() and (run.path / "config.json").is_file():
        raise StudyError(f"{run.path} was written by an earlier version of the study (it has "
                         "config.json, not run.json) and cannot be resumed; start a new run")
    job = run.stored_job()
    if job.get("job") != JOB:
        raise StudyError(f"{run.path} holds a run of {job.get('job')!r}, not of {JOB!r}")
    try:
        return StudyConfig.from_json({k: v for k, v in job.items() if k != "job"})
    except (TypeError, ValueError) as exc:
        raise StudyError(f"{run.path}/run.json holds no valid study settings ({exc})") from None


def run_study(
    config: StudyConfig,
    out_dir: Path | str,
    *,
    jobs: int = 1,
    resume: bool = False,
    components: Components | None = None,
    progress: bool = False,
    on_match: Callable[[int, dict[str, Any]], None] | None = None,
    executor: Executor | None = None,
) -> dict[str, Any]:
    """Run (or resume) the study and write every output; return the summary.

    Parameters
    ----------
    config
        The settings; with ``resume`` they must equal those stored in ``out_dir``.
    out_dir
        The run folder; without ``resume`` it must not exist or be empty.
    jobs
        Worker processes for the seeds (1 runs them one after the other in this process).
    resume
        Continue an interrupted run in ``out_dir``.
    components
        World and team factories (:func:`~soccer.study.config.default_components` if omitted).
    progress
        Show one progress bar over every seed's matches on standard error.
    on_match
        Called as ``on_match(seed, row)`` after every match, in this process, so only with
        ``jobs=1``; an exception raised there stops the study with all finished work saved.
    executor
        Where the seeds run; overrides ``jobs``.

    Raises
    ------
    StudyError
        Bad settings; a run folder that cannot take this run (not empty, other settings, not
        writable, not a study run); a seed that cannot be resumed; or seeds that failed (their
        tracebacks are in ``seed-<s>/error.txt``; resume to retry them).
    marl.experiment.interrupts.Interrupted
        On SIGINT or SIGTERM (while the study runs): every finished match is saved.
    """
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise StudyError(f"`jobs` must be a positive int; got {jobs!r}")
    comps = components if components is not None else default_components()
    runner = executor if executor is not None else (
        InProcess() if jobs == 1 or len(config.seeds) == 1
        else LocalProcesses(min(jobs, len(config.seeds))))
    if on_match is not None and not isinstance(runner, InProcess):
        raise StudyError("`on_match` is called in this process, so it needs jobs=1")
    check_components(config, comps)
    run = RunDirectory(out_dir)
    tasks = study_tasks(config, comps)
    function = functools.partial(seed_task, config, comps, on_match)
    try:
        if resume:
            load_run_config(run.path)
            # Refuse a seed that cannot continue now, not after the others have run.
            for task in tasks:
                folder = run.task_dir(task.key)
                if not run.finished(task.key):
                    _check_resumable(folder, task.seed)
                    if (folder / "checkpoint.npz").is_file():
                        load_checkpoint(folder / "checkpoint.npz", expected_config={
                            "study": config.to_json(), "seed": task.seed})
        result = run_experiment(tasks, function, run, job=job_document(config), resume=resume,
                                executor=runner, progress=progress, description="matches",
                                unit="match")
    except (RunError, OutputError) as exc:
        raise StudyError(str(exc)) from None
    if result.failures:
        failed = ", ".join(sorted(result.failures))
        last = result.failures[sorted(result.failures)[0]].strip().splitlines()[-1:] or ["?"]
        raise StudyError(
            f"{len(result.failures)} of {len(tasks)} seeds failed ({failed}; first: {last[0]}); "
            f"tracebacks in {run.path}/<seed>/error.txt; the others are saved, resume to retry"
        )
    ordered = [result.values[t.key] for t in tasks]
    return write_outputs(config, run.path, ordered, versions=software_versions())
