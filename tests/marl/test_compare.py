"""The compare job on matrix and Markov games: outputs, statistics, independence of the
executor, one-line errors for every bad or inapplicable option, and resume."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.stats import t as student_t

from gametheory.nfg import write_nfg
from marl import __main__ as cli
from marl.compare import compare
from marl.compare_markov import exact_solution
from marl.envs import MARKOV_GAMES, GridSoccer
from marl.experiment import InProcess, LocalProcesses
from marl.experiment.options import JobError


def test_cli_writes_table_files_and_plots(tmp_path, capsys) -> None:
    """RUN-STATS-1."""
    out = tmp_path / "cmp"
    status = cli.main(["compare", "--game", "shapley", "--learners",
                       "regret-matching,conditional-rm,q-learning", "--steps", "400",
                       "--seeds", "3", "--jobs", "1", "--out", str(out), "--no-progress"])
    assert status == 0
    printed = capsys.readouterr().out
    assert "conditional-rm" in printed and "CE gap" in printed and "±" in printed
    names = sorted(p.name for p in out.iterdir() if p.is_file())
    assert names == sorted(["summary.csv", "runs.csv", "curves.csv", "summary.json", "run.json",
                            "cce_gap.png", "ce_gap.png", "nash_gap.png",
                            "external_regret.png", "internal_regret.png"])
    assert (out / "ce_gap.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    document = json.loads((out / "summary.json").read_text())
    assert document["game"] == "shapley" and document["steps"] == 400
    with open(out / "runs.csv") as stream:
        runs = list(csv.DictReader(stream))
    assert len(runs) == 9
    with open(out / "summary.csv") as stream:
        summary = list(csv.DictReader(stream))
    row = next(r for r in summary if r["learner"] == "conditional-rm" and r["metric"] == "ce_gap")
    values = [float(r["ce_gap"]) for r in runs if r["learner"] == "conditional-rm"]
    assert float(row["mean"]) == pytest.approx(np.mean(values))
    half = student_t.ppf(0.975, 2) * np.std(values, ddof=1) / np.sqrt(3)
    assert float(row["ci_high"]) - float(row["mean"]) == pytest.approx(half)


def _without_time(report) -> list[list[str]]:
    return [list(r[:-1]) for r in report.rows]


@pytest.mark.parametrize(("game", "learners"), [
    ("rock-paper-scissors", ["hedge", "rm-plus"]),
    ("grid-game-1", ["friend-q", "q-learning"]),
])
def test_results_do_not_depend_on_the_executor_or_the_workers(game, learners) -> None:
    """RUN-ENGINE-1 through the job: in process, on 2 and on 3 worker processes the tables
    (all but the wall time) and every seed's final values are equal; in matrix games every
    learner sees the same replicate generators, and the CCE gap is the positive part of the
    largest external regret."""
    kwargs = dict(steps=300, seeds=3, plots=False)
    serial = compare(game, learners, executor=InProcess(), **kwargs)
    for workers in (2, 3):
        parallel = compare(game, learners, executor=LocalProcesses(workers), **kwargs)
        assert _without_time(parallel) == _without_time(serial)
        for learner in learners:
            for metric, values in serial.final[learner].items():
                if metric != "seconds":
                    np.testing.assert_array_equal(values, parallel.final[learner][metric])
    if serial.kind == "matrix":
        for learner in learners:
            final = serial.final[learner]
            np.testing.assert_allclose(final["cce_gap"], np.maximum(final["external_regret"], 0),
                                       atol=1e-12)


def test_matrix_results_do_not_depend_on_the_replicate_blocks(monkeypatch) -> None:
    """RUN-ENGINE-1: one replicate per task, blocks of two, or all in one task give the same
    numbers: replicate r draws from default_rng([seed, r]) whatever its block."""
    from marl import compare_matrix

    reports = []
    for block in (1, 2, 10):
        monkeypatch.setattr(compare_matrix, "REPLICATES_PER_TASK", block)
        report = compare("shapley", ["hedge", "q-learning"], steps=300, seeds=3, jobs=1,
                         plots=False)
        assert len(report.computed) == 2 * -(-3 // block)
        reports.append(report)
    for report in reports[1:]:
        assert _without_time(report) == _without_time(reports[0])
        for learner in ("hedge", "q-learning"):
            for metric in ("cce_gap", "ce_gap", "nash_gap", "welfare"):
                np.testing.assert_array_equal(report.curves[learner][metric],
                                              reports[0].curves[learner][metric])


def test_cli_tables_with_one_and_two_jobs_are_equal(tmp_path, capsys) -> None:
    """RUN-ENGINE-1."""
    tables = []
    for jobs in ("1", "2"):
        cli.main(["compare", "--game", "shapley", "--learners", "hedge,fictitious-play",
                  "--steps", "300", "--seeds", "3", "--jobs", jobs, "--no-plots",
                  "--out", str(tmp_path / jobs)])
        lines = capsys.readouterr().out.splitlines()[1:-1]
        tables.append([line.rsplit(None, 1)[0] for line in lines])  # all but the time column
    assert tables[0] == tables[1] and len(tables[0]) == 4


def test_nfg_file_games_are_accepted(tmp_path) -> None:
    from gametheory.game import NormalFormGame

    game = NormalFormGame.from_bimatrix([[3, 0], [5, 1]], [[3, 5], [0, 1]])
    path = tmp_path / "pd.nfg"
    write_nfg(game, path)
    report = compare(str(path), "fictitious-play", steps=50, seeds=2, jobs=1, plots=False)
    assert report.game == "pd"
    assert report.final["fictitious-play"]["welfare"] == pytest.approx([2.0 - 6 / 50] * 2,
                                                                       abs=0.2)


def test_markov_compare_writes_files_and_agrees_with_planning(tmp_path) -> None:
    report = compare("grid-soccer", ["friend-q", "foe-q", "q-learning"], steps=400, seeds=2,
                     jobs=1, out=tmp_path / "run")
    assert {p.name for p in report.files} == {"summary.csv", "runs.csv", "summary.json",
                                              "q_difference.png"}
    document = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert [row["learner"] for row in document["summary"]] == ["friend-q", "foe-q", "q-learning"]
    # exact values on the learners' scale: Greenwald & Hall's (1 - gamma) scaling of rewards
    env = GridSoccer()
    spec = MARKOV_GAMES["grid-soccer"]
    s, joint, _ = spec.reference_entry(env)
    key, friend = exact_solution(spec, env, "friend-q", gamma=0.9)
    assert key == "friend"
    assert document["exact"]["friend-q"]["values"] == pytest.approx(
        (0.1 * friend.values[s]).tolist())
    key, minimax = exact_solution(spec, env, "foe-q", gamma=0.9)
    assert key == "minimax" and exact_solution(spec, env, "q-learning", gamma=0.9)[0] == key
    assert document["exact"]["foe-q"]["q"] == pytest.approx(0.1 * minimax.q[(0, s, *joint)])
    assert len(document["runs"]) == 6
    assert "friend-q" in report.table() and "converged" in report.table()
    # after 400 steps the values are far from the fixed points; Foe-Q's reference entry has
    # stopped moving (difference 0), which alone must not count as converged
    assert [row["converged"] for row in report.summary] == [0.0, 0.0, 0.0]
    assert all(row["distance"] > 0.5 for row in report.summary)
    assert report.summary[1]["final_difference"] <= 1e-12


def test_general_sum_games_plan_with_each_learners_operator() -> None:
    spec = MARKOV_GAMES["grid-game-1"]
    env = spec.make()
    assert exact_solution(spec, env, "ce-q:egalitarian", gamma=0.9)[0] == "ce:egalitarian"
    assert exact_solution(spec, env, "q-learning", gamma=0.9)[0] == "friend"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["compare", "--game", "no-such-game"], "error: `--game`: unknown catalog game"),
        (["compare", "--game", "chicken", "--learners", "sarsa"],
         "unknown matrix-game learner 'sarsa'"),
        (["compare", "--game", "grid-soccer", "--learners", "sarsa"],
         "unknown Markov-game learner 'sarsa'"),
        (["compare", "--game", "grid-soccer", "--learners", "ce-q:fair"], "`objective` must be"),
        (["compare", "--game", "chicken", "--steps", "0"], "`--steps` must be an integer >= 1"),
        (["compare", "--game", "chicken", "--seeds", "-2"], "`--seeds` must be an integer >= 1"),
        (["compare", "--game", "chicken", "--steps", "ten"], "`--steps` must be an integer"),
        (["compare", "--game", "chicken", "--seed", "-1"], "`--seed` must be an integer >= 0"),
        (["compare", "--game", "missing.nfg"], "`--game` file 'missing.nfg' does not exist"),
        (["compare", "--game", "grid-soccer", "--alpha-floor", "-1"],
         "`--alpha-floor` must be a number in (0, 1]; got '-1'"),
        (["compare", "--game", "grid-soccer", "--alpha-floor", "0"], "`--alpha-floor`"),
        (["compare", "--game", "grid-soccer", "--alpha-floor", "2"], "`--alpha-floor`"),
        (["compare", "--game", "grid-soccer", "--alpha-floor", "nan"], "`--alpha-floor`"),
        (["compare", "--game", "grid-soccer", "--gamma", "1"], "`--gamma` must be a number"),
        (["compare", "--game", "grid-soccer", "--epsilon", "1.5"], "`--epsilon` must be"),
        (["compare", "--game", "shapley", "--gamma", "0.5"],
         "--gamma applies to Markov games only"),
        (["compare", "--game", "shapley", "--epsilon", "0.2", "--no-reward-scaling"],
         "--epsilon, --no-reward-scaling apply to Markov games only"),
        (["compare", "--game", "grid-soccer", "--checkpoints", "5"],
         "--checkpoints applies to matrix games only"),
        (["compare", "--game", "grid-soccer", "--learners", "foe-q", "--epsilon", "0.2"],
         "`--epsilon` is read by q-learning only"),
        (["compare", "--resume", "somewhere", "--seed", "3"],
         "`--resume` continues a run with its stored settings; drop --seed"),
        (["compare", "--game", "grid-soccer", "--vary", "gamma=0.8"],
         "`--vary` must be OPTION=V1,V2,... with at least two values; got 'gamma=0.8'"),
        (["compare", "--game", "grid-soccer", "--vary", "engine=numpy,auto"],
         "`--vary`: on markov games one of steps, gamma, alpha_floor, epsilon can vary"),
        (["compare", "--game", "shapley", "--vary", "gamma=0.8,0.9"],
         "`--vary`: on matrix games one of steps can vary; got 'gamma'"),
        (["compare", "--game", "grid-soccer", "--gamma", "0.5", "--vary", "gamma=0.8,0.9"],
         "`--gamma` is given both alone and in `--vary`"),
        (["compare", "--game", "grid-soccer", "--vary", "gamma=0.8,1"],
         "`--gamma` must be a number in [0, 1); got '1'"),
        (["compare", "--game", "grid-soccer", "--vary", "gamma=0.8,0.80"],
         "`--vary` lists a value of gamma twice"),
        (["compare", "--resume", "somewhere", "--vary", "gamma=0.8,0.9"], "drop `--vary`"),
        (["compare"], "`--game` is required"),
        ([], "a command is required"),
        (["train"], "invalid choice: 'train'"),
    ],
)
def test_bad_arguments_give_one_line_and_status_2(argv, message, capsys, tmp_path,
                                                  monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # a default results/ folder would land here
    with pytest.raises(SystemExit) as info:
        cli.main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "results").exists()  # nothing created before the check


def test_output_folders_that_cannot_take_the_run_are_refused_up_front(tmp_path, capsys) -> None:
    """RUN-FILES-1."""
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "old.csv").write_text("stale\n")
    blocker = tmp_path / "file"
    blocker.write_text("")
    for out, message in ((busy, "exists and is not empty"), (blocker / "run", "cannot write")):
        with pytest.raises(SystemExit) as info:
            cli.main(["compare", "--game", "shapley", "--steps", "100000000", "--seeds", "50",
                      "--jobs", "1", "--out", str(out)])
        assert info.value.code == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1
    assert sorted(p.name for p in busy.iterdir()) == ["old.csv"]


def test_a_bad_nfg_file_is_one_line_from_a_real_process(tmp_path) -> None:
    path = tmp_path / "broken.nfg"
    path.write_text("this is not a game\n")
    done = subprocess.run([sys.executable, "-m", "marl", "compare", "--game", str(path)],
                          capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.startswith("error: `--game` file") and done.stderr.count("\n") == 1


def test_resume_reads_back_finished_tasks_and_gives_the_same_table(tmp_path, capsys) -> None:
    """RUN-ENGINE-1."""
    argv = ["compare", "--game", "grid-game-1", "--learners", "friend-q,q-learning",
            "--steps", "300", "--seeds", "2", "--jobs", "1", "--no-plots"]
    cli.main([*argv, "--out", str(tmp_path / "whole")])
    whole = capsys.readouterr().out.splitlines()
    cli.main([*argv, "--out", str(tmp_path / "part")])
    capsys.readouterr()
    for lost in ("q-learning/seed-1", "friend-q/seed-0"):
        (tmp_path / "part" / lost / "result.json").unlink()
    assert cli.main(["compare", "--resume", str(tmp_path / "part"), "--jobs", "1"]) == 0
    resumed = capsys.readouterr().out.splitlines()
    assert "(2 tasks read back)" in resumed[-1]
    assert [r.rsplit(None, 1)[0] for r in resumed[1:-1]] == [
        r.rsplit(None, 1)[0] for r in whole[1:-1]]


def test_library_errors_name_the_argument() -> None:
    with pytest.raises(JobError, match="`--learners` must name at least one learner"):
        compare("chicken", "", steps=5, seeds=1)
    with pytest.raises(JobError, match="`--engine` must be 'numpy' or 'auto'"):
        compare("shapley", steps=5, seeds=1, engine="fast")
    with pytest.raises(JobError, match="needs the run folder"):
        compare("shapley", steps=5, seeds=1, resume=True)


def test_auto_engine_gives_the_same_report(monkeypatch: pytest.MonkeyPatch) -> None:
    """SELFPLAY-ENGINE-1 through the job: ``engine="auto"`` (the compiled loop for the
    learners it implements, numpy for the others) reproduces the numpy engine's numbers
    exactly; the compiled loop is seen to run under ``auto`` and not under ``numpy``."""
    from marl.matrix import _compiled

    calls = []
    run_steps = _compiled.run_steps
    monkeypatch.setattr(_compiled, "run_steps", lambda *a: calls.append(1) or run_steps(*a))
    kwargs = dict(steps=700, seeds=2, jobs=1, plots=False)
    learners = ["regret-matching", "fictitious-play", "hedge"]
    numpy_report = compare("shapley", learners, engine="numpy", **kwargs)
    assert not calls
    auto_report = compare("shapley", learners, engine="auto", **kwargs)
    assert calls
    for learner in learners:
        for metric in ("cce_gap", "ce_gap", "nash_gap", "welfare"):
            np.testing.assert_array_equal(numpy_report.curves[learner][metric],
                                          auto_report.curves[learner][metric])


def _timeless(rows) -> list[dict]:
    return [{k: v for k, v in r.items() if not k.startswith(("seconds", "steps_per"))}
            for r in rows]


def test_a_grid_over_an_option_equals_one_run_per_value_and_resumes(tmp_path, capsys) -> None:
    """RUN-ENGINE-1: ``compare_over`` (``--vary``) gives, for each value, the summary of a plain
    compare run at that value (times aside), writes them to ``OPTION=VALUE/`` and stacks them in
    ``grid.csv``; a resume after losing two results recomputes only those two and writes the
    same grid."""
    from marl.compare import compare_over

    common = {"steps": 300, "seeds": 2, "jobs": 1, "plots": False}
    reports = compare_over("gamma", [0.8, 0.9], "grid-game-1", ["friend-q", "q-learning"],
                           out=tmp_path / "grid", **common)
    assert [r.variant for r in reports] == ["gamma=0.8", "gamma=0.9"]
    for gamma, report in zip((0.8, 0.9), reports, strict=True):
        alone = compare("grid-game-1", ["friend-q", "q-learning"], gamma=gamma, **common)
        assert _timeless(report.summary) == _timeless(alone.summary)
        assert (tmp_path / "grid" / f"gamma={gamma}" / "summary.csv").is_file()
    assert reports[0].summary[0]["exact_value_A"] != reports[1].summary[0]["exact_value_A"]
    with open(tmp_path / "grid" / "grid.csv") as stream:
        grid = list(csv.DictReader(stream))
    assert [(r["gamma"], r["learner"]) for r in grid] == [
        ("0.8", "friend-q"), ("0.8", "q-learning"), ("0.9", "friend-q"), ("0.9", "q-learning")]
    for lost in ("gamma=0.8/q-learning/seed-1", "gamma=0.9/friend-q/seed-0"):
        (tmp_path / "grid" / lost / "result.json").unlink()
    capsys.readouterr()
    assert cli.main(["compare", "--resume", str(tmp_path / "grid"), "--jobs", "1",
                     "--no-plots"]) == 0
    assert "(6 tasks read back)" in capsys.readouterr().out
    with open(tmp_path / "grid" / "grid.csv") as stream:
        assert _timeless(csv.DictReader(stream)) == _timeless(grid)
