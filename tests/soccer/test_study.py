"""The study runner with small fake components (proofs_notes/case_study.md).

The fakes of ``test_match.py`` make a study of a few matches run in a fraction of a second, so
the resume property can be checked at many interruption points.
"""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from soccer import __main__ as cli
from soccer.checkpoint import CheckpointError
from soccer.study import (
    FIGURES,
    ROW_FIELDS,
    Components,
    StudyConfig,
    StudyError,
    StudyInterrupted,
    run_seed,
    run_study,
    significance,
    study_tasks,
)
from tests.soccer.test_match import fake_handcoded, fake_team, fake_world

FAKES = Components(make_world=fake_world, make_team=fake_team, make_handcoded=fake_handcoded)
ROOT = Path(__file__).resolve().parents[2]


def _config(**changes: Any) -> StudyConfig:
    base = StudyConfig(matches=6, goals_per_match=4, seeds=(3,), eval_matches=2, last_window=3,
                       eval_opponents=("shoot",))
    return base.replace(**changes)


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as handle:
        return list(csv.DictReader(handle))


def _without_wall_time(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    return [{k: v for k, v in r.items() if k != "wall_time"} for r in rows]


def _checkpoint_arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as archive:
        return {k: archive[k] for k in archive.files if k != "__meta__"}


def test_short_study_writes_every_output(tmp_path: Path) -> None:
    """CASE-STUDY-1: a short study runs end to end.

    Property note: proofs_notes/case_study.md.
    """
    out = tmp_path / "run"
    summary = run_study(_config(), out, components=FAKES)
    rows = _rows(out / "matches.csv")
    assert [int(r["match"]) for r in rows] == list(range(1, 7))
    assert list(rows[0]) == list(ROW_FIELDS)
    for r in rows:
        assert int(r["goals_a"]) + int(r["goals_b"]) == 4
        assert int(r["score_difference"]) == int(r["goals_a"]) - int(r["goals_b"])
    assert summary["seeds"] == [3]
    assert summary["per_seed"][0]["goals_a"] == sum(int(r["goals_a"]) for r in rows)
    assert set(summary["evaluation"]) == {
        "learned_A_vs_learned_B", "learned_A_vs_shoot", "shoot_vs_learned_B"
    }
    assert len(_rows(out / "evaluation.csv")) == 6
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["study"] == _config().to_json()
    assert on_disk["versions"]["numpy"] == np.__version__
    for name in FIGURES:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # The engine's layout: the run record, and per seed its checkpoint, rows and result.
    record = json.loads((out / "run.json").read_text())
    assert record["job"]["job"] == "soccer study" and record["tasks"] == ["seed-3"]
    result = json.loads((out / "seed-3" / "result.json").read_text())
    assert _without_wall_time([{k: str(v) for k, v in r.items()} for r in result["rows"]]) == (
        _without_wall_time(rows))
    assert (out / "seed-3" / "checkpoint.npz").is_file()


def test_policy_changes_column_matches_the_checkpointed_tables(tmp_path: Path) -> None:
    """CASE-POLICY-1: the column is recomputed from saved policies.

    Property note: proofs_notes/case_study.md.
    """
    out = tmp_path / "run"
    policies = []
    config = _config(matches=4)

    def grab(seed: int, row: dict[str, Any]) -> None:
        arrays = _checkpoint_arrays(out / f"seed-{seed}" / "checkpoint.npz")
        policies.append((arrays["previous_policy_a"], arrays["seen_a"].copy(), row))

    run_study(config, out, components=FAKES, on_match=grab)
    known_before = np.zeros_like(policies[0][1])
    previous = np.zeros_like(policies[0][0])
    for policy, seen, row in policies:
        expected = float(((policy != previous) & known_before[:, None]).sum()) / 3.0
        assert row["policy_changes_a"] == expected
        previous, known_before = policy, seen


@pytest.mark.parametrize("stop_after", [1, 5, 9])
def test_resume_equals_an_uninterrupted_run(tmp_path: Path, stop_after: int) -> None:
    """CASE-RESUME-1: interrupt after match k, resume, compare all.

    Property note: proofs_notes/case_study.md.
    """
    config = _config(seeds=(3, 8))
    whole = tmp_path / "whole"
    run_study(config, whole, components=FAKES)
    cut = tmp_path / "cut"
    finished = []

    def stop(seed: int, row: dict[str, Any]) -> None:
        finished.append((seed, row["match"]))
        if len(finished) == stop_after:
            raise StudyInterrupted("stop")

    with pytest.raises(StudyInterrupted):
        run_study(config, cut, components=FAKES, on_match=stop)
    assert not (cut / "summary.json").exists()
    run_study(config, cut, components=FAKES, resume=True)
    assert _without_wall_time(_rows(cut / "matches.csv")) == _without_wall_time(
        _rows(whole / "matches.csv")
    )
    assert _without_wall_time(_rows(cut / "evaluation.csv")) == _without_wall_time(
        _rows(whole / "evaluation.csv")
    )
    for seed in config.seeds:
        a = _checkpoint_arrays(whole / f"seed-{seed}" / "checkpoint.npz")
        b = _checkpoint_arrays(cut / f"seed-{seed}" / "checkpoint.npz")
        assert set(a) == set(b)
        for name in a:
            assert a[name].dtype == b[name].dtype and a[name].tobytes() == b[name].tobytes()


def test_parallel_seeds_give_the_sequential_results(tmp_path: Path) -> None:
    """CASE-STUDY-2: worker processes change nothing but wall time.

    Property note: proofs_notes/case_study.md.
    """
    config = _config(matches=3, seeds=(1, 2))
    run_study(config, tmp_path / "one", components=FAKES, jobs=1)
    run_study(config, tmp_path / "two", components=FAKES, jobs=2)
    assert _without_wall_time(_rows(tmp_path / "one" / "matches.csv")) == _without_wall_time(
        _rows(tmp_path / "two" / "matches.csv")
    )


def test_corrupted_checkpoint_is_refused_on_resume(tmp_path: Path) -> None:
    """CASE-CHECKPOINT-2: a truncated checkpoint stops the resume.

    Property note: proofs_notes/case_study.md.
    """
    out = tmp_path / "run"
    with pytest.raises(StudyInterrupted):
        run_study(_config(), out, components=FAKES,
                  on_match=lambda s, r: (_ for _ in ()).throw(StudyInterrupted("stop")))
    path = out / "seed-3" / "checkpoint.npz"
    path.write_bytes(path.read_bytes()[:-100])
    with pytest.raises(CheckpointError, match="truncated or corrupted"):
        run_study(_config(), out, components=FAKES, resume=True)


def test_existing_run_is_never_overwritten(tmp_path: Path) -> None:
    """CASE-CHECKPOINT-2: a non-empty directory needs ``resume``.

    Property note: proofs_notes/case_study.md.
    """
    out = tmp_path / "run"
    run_study(_config(matches=2), out, components=FAKES)
    before = (out / "matches.csv").read_bytes()
    with pytest.raises(StudyError, match="not empty"):
        run_study(_config(matches=2), out, components=FAKES)
    with pytest.raises(StudyError, match=r"other settings \(differs in: gamma\)"):
        run_study(_config(matches=2, gamma=0.5), out, components=FAKES, resume=True)
    assert (out / "matches.csv").read_bytes() == before


def _interrupted_run(out: Path, config: StudyConfig, after: int) -> None:
    done: list[int] = []

    def stop(seed: int, row: dict[str, Any]) -> None:
        done.append(seed)
        if len(done) == after:
            raise StudyInterrupted("stop")

    with pytest.raises(StudyInterrupted):
        run_study(config, out, components=FAKES, on_match=stop)


@pytest.mark.parametrize("lost", ["checkpoint", "folder"])
def test_resume_refuses_a_seed_whose_work_was_deleted(tmp_path: Path, lost: str) -> None:
    """CASE-RESUME-2: a resume never silently restarts a seed whose finished matches are lost.

    Property note: proofs_notes/case_study.md.
    """
    config = _config(seeds=(3, 8), matches=3)
    out = tmp_path / "run"
    _interrupted_run(out, config, after=4)  # seed 3 finished, seed 8 after one match
    assert (out / "seed-3" / "result.json").is_file()
    if lost == "checkpoint":
        (out / "seed-8" / "checkpoint.npz").unlink()
        needle = r"seed 8: .* records 1 finished matches but its checkpoint.npz is gone"
    else:
        for path in (out / "seed-8").iterdir():
            path.unlink()
        (out / "seed-8").rmdir()
        needle = r"task seed-8 was started .* but its folder seed-8/ is gone"
    with pytest.raises(StudyError, match=needle):
        run_study(config, out, components=FAKES, resume=True)
    assert not (out / "matches.csv").exists()


def test_progress_counts_matches_and_evaluation_up_to_the_total(tmp_path: Path) -> None:
    """CASE-STUDY-5: a seed reports after every learning match and every evaluation match, never
    past its units, and a resumed seed starts from its finished matches.

    Property note: proofs_notes/case_study.md.
    """
    config = _config(matches=4)
    [task] = study_tasks(config, FAKES)
    assert task.units == 4 + 2 * 3  # 3 pairings of 2 evaluation matches
    reports: list[tuple[int, str]] = []
    run_seed(config, 3, tmp_path / "a", components=FAKES,
             report=lambda units, note="": reports.append((units, note)))
    units = [u for u, _ in reports]
    assert units == sorted(units) and units[-1] == task.units and max(units) == task.units
    assert [u for u, n in reports if "match" in n and "evaluation" not in n] == [1, 2, 3, 4]
    evaluating = [u for u, n in reports if "evaluation" in n]
    assert evaluating == list(range(4, 4 + 6))  # before each of the six evaluation matches

    def stop(seed: int, row: dict[str, Any]) -> None:
        if row["match"] == 2:
            raise StudyInterrupted("stop")

    with pytest.raises(StudyInterrupted):
        run_seed(config, 3, tmp_path / "b", components=FAKES, on_match=stop)
    again: list[int] = []
    run_seed(config, 3, tmp_path / "b", components=FAKES, resume=True,
             report=lambda units, note="": again.append(units))
    assert again[0] == 2 and again[-1] == task.units


def test_significance_matches_hand_computation() -> None:
    """CASE-STUDY-3: t statistic and exact sign test by hand.

    Property note: proofs_notes/case_study.md.
    """
    means = {0: 2.0, 1: 1.0, 2: -1.0, 3: 3.0, 4: 0.0, 5: 2.5}
    rows = []
    for s, m in means.items():
        for k in range(1, 11):
            d = 99.0 if k <= 5 else m + (0.5 if k % 2 else -0.5)  # early matches are ignored
            rows.append({"seed": s, "match": k, "score_difference": d})
    out = significance(rows, window=4)
    x = np.array(list(means.values()))
    t = x.mean() / (x.std(ddof=1) / math.sqrt(x.size))
    assert out["unit"] == "seed" and out["n"] == 6
    assert out["mean"] == pytest.approx(x.mean())
    assert out["t_statistic"] == pytest.approx(t)
    # 4 positive of 5 nonzero seeds: P = 2 * (C(5,4) + C(5,5)) / 2**5.
    assert out["positive"] == 4 and out["negative"] == 1
    assert out["sign_test_p"] == pytest.approx(2 * 6 / 32)
    lo, hi = out["ci95"]
    half = 2.5706 * x.std(ddof=1) / math.sqrt(6)  # t quantile 0.975 with 5 degrees of freedom
    assert lo < x.mean() < hi and (hi - lo) / 2 == pytest.approx(half, rel=1e-4)
    one = significance([r for r in rows if r["seed"] == 0], window=4)
    assert one["unit"] == "match" and one["n"] == 4 and "not independent" in one["note"]


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "soccer", *args], capture_output=True, text=True, cwd=ROOT,
        timeout=60,
    )


def test_cli_errors_are_one_line_with_nonzero_exit(tmp_path: Path) -> None:
    """CASE-STUDY-4: bad options fail fast on one line of stderr.

    Property note: proofs_notes/case_study.md.
    """
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("x")
    fresh = tmp_path / "fresh"
    cases = [
        (("study", "--matches", "0"), "`--matches` must be an integer >= 1; got '0'"),
        (("study", "--matches", "ten"), "`--matches` must be an integer >= 1; got 'ten'"),
        (("study", "--out", str(tmp_path / "full")), "not empty"),
        (("study", "--resume", str(tmp_path / "missing")), "no run.json"),
        (("study", "--gamma", "1.5"), "`--gamma` must be a number in [0, 1)"),
        (("study", "--seed", "-1"), "`--seed` must be an integer >= 0"),
        (("study", "--max-match-time", "inf"), "`--max-match-time`"),
        (("study", "--alpha-floor", "0.5"), "`--alpha-floor` must lie in [0, alpha"),
        (("study", "--operator", "foo", "--out", str(fresh)), "`--operator` 'foo'"),
        (("study", "--team-a", "nash+softmax", "--out", str(fresh)),
         "`--team-a` 'nash+softmax': selection 'softmax': `spec`: unknown exploration rule"),
        (("study", "--team-b", "median+uniform", "--out", str(fresh)),
         "`--team-b` 'median+uniform': learner 'median'"),
        (("study", "--team-a", "none+greedy", "--out", str(fresh)), "learner 'none'"),
        (("study", "--eval-every", "-1"), "`--eval-every` must be an integer >= 0"),
        (("study", "--resume", str(tmp_path / "full"), "--seed", "1"), "drop --seed"),
        (("study", "--resume", str(tmp_path / "full"), "--matches", "3"), "drop --matches"),
        (("study", "--out", str(fresh), "--resume", str(tmp_path / "full")), "not both"),
        ((), "command is required"),
        (("sweep", str(tmp_path / "missing.toml")), "cannot read the sweep spec"),
    ]
    for args, needle in cases:
        done = _cli(*args)
        assert done.returncode == 2, (args, done.stderr)
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and needle in lines[0], (args, done.stderr)
        assert done.stdout == ""
    # Checked before anything is created: the refused run leaves no folder to block a retry.
    assert not fresh.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["full"]


def test_cli_default_study_and_distinct_default_folders(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """CASE-STUDY-4: the command line's defaults are StudyConfig's, and two runs started in
    the same second get two folders.

    Property note: proofs_notes/case_study.md.
    """
    import soccer.study

    calls: list[tuple[StudyConfig, Path, bool]] = []

    def record(config: StudyConfig, out: Path, **kwargs: Any) -> dict[str, Any]:
        calls.append((config, Path(out), kwargs["resume"]))
        return {"significance_last_matches": {"unit": "match", "window": 20, "n": 0,
                                              "mean": 0.0, "t_test_p": None,
                                              "sign_test_p": None}, "capped_matches": []}

    monkeypatch.setattr(soccer.study, "run_study", record)
    monkeypatch.chdir(tmp_path)
    assert cli.main(["study", "--no-progress"]) == 0
    assert cli.main(["study", "--no-progress"]) == 0
    (first, out_1, resume), (second, out_2, _) = calls
    assert first == second == StudyConfig() and not resume
    assert out_1 != out_2 and out_1.is_dir() and out_2.is_dir()
    assert out_1.parent == out_2.parent == Path("results")


def test_default_study_gives_the_documented_rows(tmp_path: Path) -> None:
    """CASE-STUDY-6: the default study's first two matches are, bit for bit, the first two rows
    of docs/figures/case_study_matches.csv (every column but wall_time, the convergence
    measures included); a match's rows do not depend on the number of
    matches or on the evaluation. The default teams are the paper's pair, given explicitly here
    as specs too.

    Property note: proofs_notes/case_study.md.
    """
    config = StudyConfig(matches=2, eval_matches=0)
    assert (config.team_a, config.team_b) == ("nash+regret-matching", "nash+uniform")
    run_study(config, tmp_path / "run")
    documented = _rows(ROOT / "docs" / "figures" / "case_study_matches.csv")[:2]
    columns = list(documented[0])
    assert set(columns) == set(ROW_FIELDS)
    got = [{c: r[c] for c in columns} for r in _rows(tmp_path / "run" / "matches.csv")]
    assert _without_wall_time(got) == _without_wall_time(documented)


def test_real_study_end_to_end_and_exact_resume(tmp_path: Path) -> None:
    """CASE-STUDY-1 and CASE-RESUME-1 (proofs_notes/case_study.md) with the soccer world and Nash-Q.

    A short study (three one-goal matches) runs end to end; the same study interrupted after a
    match drawn at random and then resumed gives the same rows and bit-identical tables.
    """
    config = StudyConfig(matches=3, goals_per_match=1, max_match_time=400.0, eval_matches=1,
                         eval_max_match_time=60.0, last_window=2, seeds=(5,))
    whole = tmp_path / "whole"
    summary = run_study(config, whole, progress=True)
    rows = _rows(whole / "matches.csv")
    assert len(rows) == 3
    for r in rows:
        assert int(r["goals_a"]) + int(r["goals_b"]) == 1 or r["capped"] == "True"
    assert summary["per_seed"][0]["matches"] == 3
    evaluation = _rows(whole / "evaluation.csv")
    assert [r["pairing"] for r in evaluation] == [
        "learned_A_vs_learned_B", "learned_A_vs_all-shoot", "all-shoot_vs_learned_B",
        "learned_A_vs_goalie-2-fwd", "goalie-2-fwd_vs_learned_B", "learned_A_vs_reactive",
        "reactive_vs_learned_B",
    ]
    assert all((whole / name).is_file() for name in FIGURES)
    stop_after = int(np.random.default_rng(17).integers(1, 3))
    cut = tmp_path / "cut"

    def stop(seed: int, row: dict[str, Any]) -> None:
        if row["match"] == stop_after:
            raise StudyInterrupted("stop")

    with pytest.raises(StudyInterrupted):
        run_study(config, cut, on_match=stop)
    run_study(config, cut, resume=True)
    assert _without_wall_time(_rows(cut / "matches.csv")) == _without_wall_time(rows)
    assert _without_wall_time(_rows(cut / "evaluation.csv")) == _without_wall_time(
        _rows(whole / "evaluation.csv")
    )
    a = _checkpoint_arrays(whole / "seed-5" / "checkpoint.npz")
    b = _checkpoint_arrays(cut / "seed-5" / "checkpoint.npz")
    assert set(a) == set(b) and all(a[k].tobytes() == b[k].tobytes() for k in a)
