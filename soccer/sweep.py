"""``python -m soccer sweep SPEC.toml``: a grid of study settings times seeds.

The spec is a sweep spec of :mod:`marl.experiment.sweep` whose settings are those of
:class:`~soccer.study.StudyConfig` (``team_a``, ``team_b``, ``matches``, ``decision_interval``,
``eval_every``, ...; every one but ``seeds``, which the ``[sweep]`` section gives). Each cell and
seed is one task of the experiment engine, ``<cell>/seed-<s>``: one full study seed
(:func:`~soccer.study.run_seed`) with its checkpoints in its task folder, so an interrupted
sweep resumes where each task stopped (``--resume DIR``).

Outputs, beside the task folders (``<cell>/seed-<s>/``):

=============================  =================================================================
``<cell>/matches.csv``         every seed's match rows (also ``curves.csv``, ``evaluation.csv``)
``<cell>/per_seed.csv``        one row per seed: the measures of :data:`MEASURES`
``<cell>/table.csv``           per measure: seeds, mean, 95 % t interval over seeds, t-test and
                               exact sign test p-values (:func:`marl.experiment.stats.
                               location_test`)
``<cell>/*.png``               the study's figures with bands over seeds, and the curves
``cells.csv``                  one row per cell: its teams and its main measures with intervals
``cells.png``                  those measures per cell, mean and 95 % t interval over seeds
``summary.csv``                every cell's table, one row per cell and measure
=============================  =================================================================

``--dry-run`` prints the cells, the task count and an estimate of the CPU time from a short
calibration: every cell plays ``--calibration-time`` simulated seconds with its own teams, which
gives its CPU time per simulated second; a task is then charged its learning matches at
:data:`SECONDS_PER_MATCH` simulated seconds each (the median of the default study's ten-goal
matches, scaled by ``goals_per_match / 10`` and capped by ``max_match_time``) plus its
learning-curve and evaluation matches at their caps (upper bounds).

Examples
--------
>>> sweep = parse_study_sweep('''
... [sweep]
... seeds = 2
... [settings]
... matches = 3
... [grid]
... team_a = ["nash+regret-matching", "none+uniform"]
... ''')
>>> [t.key for t in sweep_tasks(sweep)][1:3]
['team_a=nash-regret-matching/seed-1', 'team_a=none-uniform/seed-0']
>>> parse_study_sweep("[sweep]\\nseeds = 2\\n[settings]\\nteam_a = 'nash+softmax'")
Traceback (most recent call last):
...
marl.experiment.options.JobError: sweep spec: `settings.team_a` 'nash+softmax': selection ...
"""

from __future__ import annotations

import functools
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np

from marl.experiment.engine import RunDirectory, RunError, Task, run_experiment, software_versions
from marl.experiment.executors import Executor, InProcess
from marl.experiment.files import OutputError, write_json, write_text
from marl.experiment.options import JobError
from marl.experiment.stats import location_test
from marl.experiment.sweep import Sweep, load_sweep, parse_sweep
from soccer.study.config import (
    Components,
    StudyConfig,
    StudyError,
    check_components,
    default_components,
    evaluation_matches,
)
from soccer.study.report import CURVE_FIELDS, EVAL_FIELDS, ROW_FIELDS, csv_text, plot_curves
from soccer.study.run import curve_units, run_seed

__all__ = [
    "JOB",
    "MEASURES",
    "SECONDS_PER_MATCH",
    "cell_config",
    "estimate",
    "parse_study_sweep",
    "per_seed_measures",
    "run_sweep",
    "sweep_command",
    "sweep_tasks",
]

#: The ``job`` name recorded in ``run.json``.
JOB = "soccer sweep"
#: Simulated seconds of a ten-goal learning match for the estimate: the median of the default
#: study's matches (docs/case_study.md).
SECONDS_PER_MATCH = 2700.0

#: Per-seed measures of a cell (``per_seed.csv`` columns after ``seed``); ``*_last`` are means
#: over the seed's last ``last_window`` matches.
MEASURES: tuple[str, ...] = (
    "d_all", "d_last", "d_first", "reward_a_last", "reward_b_last", "policy_changes_a_last",
    "entropy_a_last", "entropy_b_last", "coverage_a_last", "coverage_b_last",
    "q_change_a_last", "q_change_b_last", "new_states_a_last", "states_seen_a", "states_seen_b",
    "sim_time_per_match",
)


def _setting_checker(name: str) -> Any:
    def check(where: str, value: Any) -> Any:
        if name in ("eval_opponents", "curve_opponents") and isinstance(value, list):
            value = tuple(value)
        if name == "world":
            if not isinstance(value, Mapping):
                raise JobError(f"`{where}` must be a table of soccer settings; got {value!r}")
            value = tuple(value.items())
        try:
            StudyConfig(**{name: value})
        except StudyError as exc:
            raise JobError(str(exc).replace(f"`{name}`", f"`{where}`")) from None
        except TypeError as exc:
            raise JobError(f"`{where}`: {exc}") from None
        return list(value) if isinstance(value, tuple) and name != "world" else (
            dict(value) if name == "world" else value)

    return check


def _operator(where: str, value: Any) -> str:
    from gametheory.errors import GameTheoryError
    from marl.operators import operator_spec

    try:
        operator_spec(str(value))
    except GameTheoryError as exc:
        raise JobError(f"`{where}` {value!r}: {exc}") from None
    return str(value)


#: The sweep schema: every StudyConfig setting but ``seeds``, and ``operator``, the command
#: line's shorthand for the default teams with that learner (``OPERATOR+regret-matching``
#: against ``OPERATOR+uniform``) where a cell gives no team.
SCHEMA = {f.name: _setting_checker(f.name) for f in fields(StudyConfig) if f.name != "seeds"}
SCHEMA["operator"] = _operator


def parse_study_sweep(text: str, *, source: str = "sweep spec") -> Sweep:
    """The sweep a spec's text describes, every setting checked (see the module docstring)."""
    return _checked_cells(parse_sweep(text, SCHEMA, source=source), source)


def _checked_cells(sweep: Sweep, source: str) -> Sweep:
    # Settings that are fine alone may not be together (alpha_floor above alpha, ...).
    for cell in sweep.cells:
        try:
            cell_config(cell.settings, sweep.seeds[0])
        except StudyError as exc:
            raise JobError(f"{source}: cell {cell.name}: {exc}") from None
    return sweep


def cell_config(settings: Mapping[str, Any], seed: int) -> StudyConfig:
    """The study configuration of one cell and seed."""
    values = dict(settings)
    operator = values.pop("operator", None)
    if operator is not None:
        values.setdefault("team_a", f"{operator}+regret-matching")
        values.setdefault("team_b", f"{operator}+uniform")
    return StudyConfig.from_json({**values, "seeds": [seed]})


def sweep_tasks(sweep: Sweep, components: Components | None = None) -> list[Task]:
    """One task per cell and seed, ``<cell>/seed-<s>``, with the seed's matches as units."""
    comps = components if components is not None else default_components()
    out: list[Task] = []
    for cell in sweep.cells:
        config = cell_config(cell.settings, sweep.seeds[0])
        units = config.matches + curve_units(config, comps) + evaluation_matches(config, comps)
        out.extend(Task(key=f"{cell.name}/seed-{s}", seed=s, config=dict(cell.settings),
                        units=units) for s in sweep.seeds)
    return out


def sweep_task(components: Components, task: Task, workdir: Path, resume: bool,
               report: Any) -> dict[str, Any]:
    """The engine's task function: one study seed of one cell in the task's folder."""
    config = cell_config(task.config, task.seed)
    result = run_seed(config, task.seed, workdir, components=components, resume=resume,
                      report=report)
    return result.to_json()


def per_seed_measures(config: StudyConfig, result: Mapping[str, Any]) -> dict[str, Any]:
    """The :data:`MEASURES` of one seed's result, and its last learning-curve points
    (``curve_<team>_<policy>_<opponent>``, the point after the last ``eval_every``)."""
    rows = sorted(result["rows"], key=lambda r: int(r["match"]))
    window = min(config.last_window, len(rows))
    last = rows[-window:]

    def mean(column: str, sel: Sequence[Mapping[str, Any]]) -> float:
        return float(np.mean([float(r[column]) for r in sel]))

    out: dict[str, Any] = {
        "seed": int(result["seed"]),
        "d_all": mean("score_difference", rows),
        "d_last": mean("score_difference", last),
        "d_first": mean("score_difference", rows[:window]),
        "states_seen_a": int(rows[-1]["states_seen_a"]),
        "states_seen_b": int(rows[-1]["states_seen_b"]),
        "sim_time_per_match": mean("sim_time", rows),
    }
    for column in ("reward_a", "reward_b", "policy_changes_a", "entropy_a", "entropy_b",
                   "coverage_a", "coverage_b", "q_change_a", "q_change_b", "new_states_a"):
        out[f"{column}_last"] = mean(column, last)
    curves = result.get("curves", [])
    if curves:
        final = max(int(r["after_match"]) for r in curves)
        for r in curves:
            if int(r["after_match"]) == final:
                out[f"curve_{r['team']}_{r['policy']}_{r['opponent']}"] = float(
                    r["score_difference"])
    return {k: out[k] for k in ("seed", *MEASURES)} | {
        k: v for k, v in out.items() if k.startswith("curve_")}


_TABLE_FIELDS = ("measure", "seeds", "mean", "ci_low", "ci_high", "t_test_p", "sign_test_p")


def cell_table(per_seed: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per measure: the number of seeds, the mean, the 95 % t interval over seeds, the t-test
    and the exact sign test of mean 0 (:func:`marl.experiment.stats.location_test`)."""
    measures = [k for k in per_seed[0] if k != "seed"]
    table = []
    for name in measures:
        with warnings.catch_warnings():
            # scipy warns on values that are nearly equal; the t-test is then just undefined
            warnings.simplefilter("ignore", RuntimeWarning)
            test = location_test([float(r[name]) for r in per_seed])
        table.append({
            "measure": name, "seeds": test.n, "mean": test.mean,
            "ci_low": None if test.ci is None else test.ci[0],
            "ci_high": None if test.ci is None else test.ci[1],
            "t_test_p": test.t_p, "sign_test_p": test.sign_p,
        })
    return table


def _csv(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    return csv_text([{c: ("" if r.get(c) is None else r.get(c)) for c in columns} for r in rows],
                    columns)


#: The measures of ``cells.csv`` (mean and interval each).
CELL_COLUMNS: tuple[str, ...] = (
    "d_last", "d_all", "curve_A_greedy_reactive", "curve_A_greedy_random",
    "curve_A_sampled_reactive", "curve_A_sampled_random", "curve_B_greedy_reactive",
    "curve_B_greedy_random", "entropy_a_last", "coverage_a_last", "policy_changes_a_last",
)


def write_sweep_outputs(sweep: Sweep, out: Path, values: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Write every cell's tables and figures and the sweep's ``cells.csv`` and
    ``summary.csv``; return the rows of ``summary.csv``."""
    from soccer.study.report import plot_study

    summary: list[dict[str, Any]] = []
    compact: list[dict[str, Any]] = []
    for cell in sweep.cells:
        results = [values[f"{cell.name}/seed-{s}"] for s in sweep.seeds
                   if f"{cell.name}/seed-{s}" in values]
        if not results:
            continue
        config = cell_config(cell.settings, sweep.seeds[0])
        folder = out / cell.name
        rows = [r for res in results for r in res["rows"]]
        curves = [r for res in results for r in res.get("curves", [])]
        evaluation = [r for res in results for r in res["evaluation"]]
        write_text(folder / "matches.csv", csv_text(rows, ROW_FIELDS))
        write_text(folder / "evaluation.csv", csv_text(evaluation, EVAL_FIELDS))
        per_seed = [per_seed_measures(config, res) for res in results]
        columns = list(per_seed[0])
        write_text(folder / "per_seed.csv", _csv(per_seed, columns))
        table = cell_table(per_seed)
        write_text(folder / "table.csv", _csv(table, _TABLE_FIELDS))
        plot_study(rows, folder)
        if curves:
            write_text(folder / "curves.csv", csv_text(curves, CURVE_FIELDS))
            plot_curves(curves, folder / "learning_curves.png")
        summary.extend({"cell": cell.name, **r} for r in table)
        by_name = {r["measure"]: r for r in table}
        line: dict[str, Any] = {"cell": cell.name, "team_a": config.team_a,
                                "team_b": config.team_b,
                                "decision_interval": config.decision_interval,
                                "matches": config.matches, "seeds": len(results)}
        for name in CELL_COLUMNS:
            r = by_name.get(name, {})
            line[name] = r.get("mean")
            line[f"{name}_ci_low"] = r.get("ci_low")
            line[f"{name}_ci_high"] = r.get("ci_high")
        line["d_last_sign_test_p"] = by_name["d_last"]["sign_test_p"]
        compact.append(line)
    write_text(out / "summary.csv", _csv(summary, ("cell", *_TABLE_FIELDS)))
    if compact:
        write_text(out / "cells.csv", _csv(compact, list(compact[0])))
        plot_cells(compact, out / "cells.png")
    return summary


#: The panels of ``cells.png``: a measure of ``cells.csv`` and its axis label.
CELL_PANELS: tuple[tuple[str, str], ...] = (
    ("d_last", "D per match over the last matches, against the cell's team B"),
    ("curve_A_greedy_reactive", "team A frozen, greedy, against the reactive team"),
    ("curve_A_greedy_random", "team A frozen, greedy, against uniform play"),
)


def plot_cells(cells: Sequence[Mapping[str, Any]], path: Path) -> Path:
    """Every cell's mean and 95 % t interval over seeds of each measure of
    :data:`CELL_PANELS`, one row per cell (a cell without the measure is left blank)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from marl.experiment.files import write_with
    from soccer.study.report import _save_png

    names = [str(c["cell"]) for c in cells]
    y = np.arange(len(names))[::-1]
    fig, axes = plt.subplots(1, len(CELL_PANELS), figsize=(4.2 * len(CELL_PANELS) + 2.0,
                                                        0.32 * len(names) + 1.4),
                             dpi=110, sharey=True, squeeze=False)
    for ax, (measure, label) in zip(axes[0], CELL_PANELS, strict=True):
        for row, level in zip(cells, y, strict=True):
            mean = row.get(measure)
            if mean is None:
                continue
            low, high = row.get(f"{measure}_ci_low"), row.get(f"{measure}_ci_high")
            if low is not None and high is not None:
                ax.plot([low, high], [level, level], color="C0", linewidth=2)
            ax.plot([mean], [level], "o", color="C0", markersize=4)
        ax.axvline(0.0, color="0.5", linewidth=0.8)
        ax.set_xlabel(label, fontsize=8)
        ax.grid(axis="x", linewidth=0.3)
    axes[0][0].set_yticks(y, names, fontsize=8)
    fig.suptitle("mean over seeds, 95 % t interval", fontsize=9)
    fig.tight_layout()
    written = write_with(path, functools.partial(_save_png, fig), binary=True)
    plt.close(fig)
    return written


def run_sweep(
    sweep: Sweep,
    out_dir: Path | str,
    *,
    spec_text: str = "",
    resume: bool = False,
    components: Components | None = None,
    executor: Executor | None = None,
    progress: bool = False,
) -> list[dict[str, Any]]:
    """Run (or resume) every task of ``sweep`` and write the tables; return ``summary.csv``'s
    rows.

    Raises
    ------
    StudyError
        A run folder that cannot take the sweep, or tasks that failed (their tracebacks are in
        ``<cell>/seed-<s>/error.txt``; the others are saved, resume to retry).
    """
    comps = components if components is not None else default_components()
    for cell in sweep.cells:
        check_components(cell_config(cell.settings, sweep.seeds[0]), comps)
    run = RunDirectory(out_dir)
    tasks = sweep_tasks(sweep, comps)
    job = {"job": JOB, "name": sweep.name, "seeds": list(sweep.seeds),
           "cells": [{"name": c.name, "settings": dict(c.settings)} for c in sweep.cells]}
    try:
        result = run_experiment(tasks, functools.partial(sweep_task, comps), run, job=job,
                                resume=resume, executor=executor or InProcess(),
                                progress=progress, description="matches", unit="match")
    except (RunError, OutputError) as exc:
        raise StudyError(str(exc)) from None
    if spec_text:
        write_text(run.path / "spec.toml", spec_text)
    summary = write_sweep_outputs(sweep, run.path, result.values)
    write_json(run.path / "versions.json", software_versions())
    if result.failures:
        failed = ", ".join(sorted(result.failures))
        raise StudyError(f"{len(result.failures)} of {len(tasks)} tasks failed ({failed}); "
                         f"tracebacks in {run.path}/<cell>/<seed>/error.txt; the others are "
                         "saved, resume to retry")
    return summary


def _calibrate(config: StudyConfig, comps: Components, seconds: float) -> float:
    """CPU seconds per simulated second of the cell's teams, over ``seconds`` of play."""
    from soccer.match import play_match

    world = comps.make_world(config)
    n = int(world.n_team_states)
    a, b = comps.make_team(config, "A", n), comps.make_team(config, "B", n)
    g = [np.random.default_rng(s) for s in np.random.SeedSequence(0).spawn(3)]
    rngs = (g[0], g[1], g[2])
    start = time.process_time()
    out = play_match(world, a, b, rngs=rngs, goals_per_match=10**6, max_match_time=seconds)
    return (time.process_time() - start) / max(out.sim_time, 1e-9)


def estimate(sweep: Sweep, *, seconds: float = 20.0,
             components: Components | None = None) -> list[dict[str, Any]]:
    """Per cell: tasks, simulated seconds per task and estimated CPU seconds per task (see the
    module docstring for how)."""
    comps = components if components is not None else default_components()
    out = []
    for cell in sweep.cells:
        config = cell_config(cell.settings, sweep.seeds[0])
        rate = _calibrate(config, comps, seconds)
        learning = config.matches * min(config.max_match_time,
                                        SECONDS_PER_MATCH * config.goals_per_match / 10)
        curves = curve_units(config, comps) * config.curve_match_time
        evaluation = evaluation_matches(config, comps) * config.eval_max_match_time
        simulated = learning + curves + evaluation
        out.append({"cell": cell.name, "tasks": len(sweep.seeds), "cpu_per_sim_second": rate,
                    "sim_seconds_per_task": simulated, "cpu_seconds_per_task": rate * simulated,
                    "specs": f"{config.team_a} vs {config.team_b}",
                    "decision_interval": config.decision_interval})
    return out


def sweep_command(args: Any, run: Any) -> int:
    """``python -m soccer sweep``: parse, check, then estimate (``--dry-run``) or run."""
    import sys

    from marl.experiment.files import new_folder
    from marl.experiment.options import executor_from

    try:
        text = Path(args.spec).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise JobError(f"cannot read the sweep spec {args.spec} ({exc.__class__.__name__}: "
                       f"{exc})") from None
    sweep = _checked_cells(load_sweep(args.spec, SCHEMA), Path(args.spec).name)
    comps = default_components()
    for cell in sweep.cells:
        try:
            check_components(cell_config(cell.settings, sweep.seeds[0]), comps)
        except StudyError as exc:
            raise JobError(f"{Path(args.spec).name}: cell {cell.name}: {exc}") from None
    tasks = sweep_tasks(sweep, comps)
    if args.dry_run:
        rows = estimate(sweep, seconds=args.calibration_time, components=comps)
        total = sum(r["tasks"] * r["cpu_seconds_per_task"] for r in rows)
        for r in rows:
            print(f"{r['cell']:<34} {r['tasks']} x {r['cpu_seconds_per_task'] / 60:6.1f} min  "
                  f"({r['specs']}, {r['cpu_per_sim_second'] * 1e3:.2f} ms CPU per simulated s)")
        print(f"{len(sweep.cells)} cells x {len(sweep.seeds)} seeds = {len(tasks)} tasks; "
              f"estimated CPU time {total / 3600:.1f} h (calibration: "
              f"{args.calibration_time:g} simulated s per cell)")
        return 0
    if args.resume is not None and args.out is not None and Path(args.out) != Path(args.resume):
        raise JobError("give either `--out` or `--resume`, not both")
    executor = executor_from(args, tasks=len(tasks))
    out = Path(args.resume if args.resume is not None else (
        args.out if args.out is not None else new_folder("results", f"sweep-{sweep.name or 'x'}")))
    run.out = out
    run.command = f"sweep {args.spec}"
    progress = args.progress if args.progress is not None else sys.stderr.isatty()
    summary = run_sweep(sweep, out, spec_text=text, resume=args.resume is not None,
                        components=comps, executor=executor, progress=progress)
    print(f"results in {out}")
    for r in summary:
        if r["measure"] == "d_last":
            ci = ("" if r["ci_low"] is None
                  else f", 95 % CI {r['ci_low']:+.2f} to {r['ci_high']:+.2f}")
            print(f"{r['cell']}: D over the last matches {r['mean']:+.2f}{ci} "
                  f"(sign test p = {r['sign_test_p']})")
    return 0
