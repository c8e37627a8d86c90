"""The soccer sweep: a grid of study settings times seeds (proofs_notes/case_study.md,
CASE-SWEEP-1)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from marl.experiment.options import JobError
from soccer.study import Components
from soccer.sweep import MEASURES, estimate, parse_study_sweep, run_sweep, sweep_tasks
from tests.soccer.test_match import fake_handcoded, fake_team, fake_world

FAKES = Components(make_world=fake_world, make_team=fake_team, make_handcoded=fake_handcoded)

TINY = """
[sweep]
name = "tiny"
seeds = 2
first_seed = 4

[settings]
matches = 1
goals_per_match = 3
eval_matches = 0
last_window = 1

[[cell]]
name = "rm"
team_a = "nash+regret-matching"

[[cell]]
name = "fixed"
team_a = "none+fixed-random"
team_b = "friend+epsilon-greedy:0.2"
"""


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as handle:
        return list(csv.DictReader(handle))


def _close(a: str, b: float | None) -> bool:
    if b is None or (isinstance(b, float) and math.isnan(b)):
        return a == ""
    return math.isclose(float(a), b, rel_tol=1e-12, abs_tol=1e-12)


def test_sweep_tables_equal_a_direct_computation_from_the_seed_rows(tmp_path: Path) -> None:
    """CASE-SWEEP-1: 2 cells x 2 seeds x 1 match; each task is one study seed in its folder;
    per_seed.csv is recomputed from the seeds' own match rows and table.csv (mean, 95 % t
    interval, t-test, sign test) from per_seed.csv with scipy; a resume recomputes nothing and
    writes the same tables.

    Property note: proofs_notes/case_study.md.
    """
    sweep = parse_study_sweep(TINY)
    tasks = sweep_tasks(sweep, FAKES)
    assert [t.key for t in tasks] == ["rm/seed-4", "rm/seed-5", "fixed/seed-4", "fixed/seed-5"]
    out = tmp_path / "run"
    run_sweep(sweep, out, spec_text=TINY, components=FAKES)
    for cell in ("rm", "fixed"):
        per_seed = _rows(out / cell / "per_seed.csv")
        assert [int(r["seed"]) for r in per_seed] == [4, 5]
        for r in per_seed:
            own = _rows(out / cell / f"seed-{r['seed']}" / "matches.csv")
            assert len(own) == 1
            assert float(r["d_all"]) == float(own[0]["score_difference"]) == float(r["d_last"])
            assert float(r["entropy_a_last"]) == float(own[0]["entropy_a"])
            assert float(r["coverage_b_last"]) == float(own[0]["coverage_b"])
            assert int(r["states_seen_a"]) == int(own[0]["states_seen_a"])
        table = {r["measure"]: r for r in _rows(out / cell / "table.csv")}
        assert set(MEASURES) <= set(table)
        for name in MEASURES:
            x = np.array([float(r[name]) for r in per_seed])
            row = table[name]
            assert int(row["seeds"]) == 2 and _close(row["mean"], float(x.mean()))
            if x.std(ddof=1) > 0:
                half = stats.t.ppf(0.975, 1) * x.std(ddof=1) / np.sqrt(2)
                assert _close(row["ci_low"], float(x.mean() - half))
                assert _close(row["ci_high"], float(x.mean() + half))
                assert _close(row["t_test_p"], float(stats.ttest_1samp(x, 0.0).pvalue))
            else:
                assert row["ci_low"] == row["ci_high"] == row["t_test_p"] == ""
            nonzero = int((x != 0).sum())
            sign = stats.binomtest(int((x > 0).sum()), nonzero, 0.5).pvalue if nonzero else None
            assert _close(row["sign_test_p"], sign)
    cells = {r["cell"]: r for r in _rows(out / "cells.csv")}
    assert cells["fixed"]["team_b"] == "friend+epsilon-greedy:0.2"
    assert _close(cells["rm"]["d_last"], np.mean(
        [float(r["d_last"]) for r in _rows(out / "rm" / "per_seed.csv")]))
    summary = _rows(out / "summary.csv")
    assert len(summary) == 2 * len(_rows(out / "rm" / "table.csv"))
    assert (out / "rm" / "score_difference.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "cells.png").read_bytes()[:4] == b"\x89PNG"
    before = (out / "summary.csv").read_text()
    run_sweep(sweep, out, spec_text=TINY, components=FAKES, resume=True)
    assert (out / "summary.csv").read_text() == before


def test_bad_sweep_specs_are_refused_naming_the_setting() -> None:
    """CASE-SWEEP-1: a spec's settings are the study's, checked before anything runs.

    Property note: proofs_notes/case_study.md.
    """
    cases = [
        ("[sweep]\nseeds = 2\n[settings]\nmatches = 0", "`settings.matches` must be a positive"),
        ("[sweep]\nseeds = 2\n[grid]\nteam_b = ['nash+uniform', 'foe+uniform']",
         "`grid.team_b[1]` 'foe+uniform': learner 'foe'"),
        ("[sweep]\nseeds = 2\n[settings]\nseeds = 3", "unknown setting `settings.seeds`"),
        ("[sweep]\nseeds = 2\n[settings]\nalpha = 0.05\nalpha_floor = 0.08",
         "cell base: `alpha_floor` must lie in [0, alpha"),
    ]
    for text, needle in cases:
        with pytest.raises(JobError) as info:
            parse_study_sweep(text)
        assert needle in str(info.value) and "\n" not in str(info.value), str(info.value)


def test_the_documented_ablation_specs_parse_to_their_documented_cells() -> None:
    """CASE-SWEEP-1: ``docs/ablation.toml`` is the 20 cells of 5 seeds (100 tasks) and
    ``docs/ablation_50ms.toml`` the one 50 ms cell of 5 seeds that docs/case_study.md describes,
    every one with 20 matches and learning curves after matches 10 and 20.

    Property note: proofs_notes/case_study.md.
    """
    docs = Path(__file__).resolve().parents[2] / "docs"
    grid = parse_study_sweep((docs / "ablation.toml").read_text())
    fine = parse_study_sweep((docs / "ablation_50ms.toml").read_text())
    assert len(grid.cells) == 20 and len(grid.tasks()) == 100 and grid.seeds == (0, 1, 2, 3, 4)
    assert [c.name for c in fine.cells] == ["rm-vs-random-50ms"] and fine.seeds == grid.seeds
    default = next(c for c in grid.cells if c.name == "rm-vs-random").settings
    assert fine.cells[0].settings == {**default, "decision_interval": 1}
    intervals = {c.name: c.settings.get("decision_interval") for c in grid.cells}
    assert intervals["rm-vs-random-1s"] == 20 and intervals["rm-vs-random-2s"] == 40
    for cell in (*grid.cells, *fine.cells):
        assert cell.settings["matches"] == 20 and cell.settings["eval_every"] == 10


def test_dry_run_estimate_scales_with_the_matches() -> None:
    """CASE-SWEEP-1: the estimate charges each task its matches at the calibrated CPU rate.

    Property note: proofs_notes/case_study.md.
    """
    sweep = parse_study_sweep(TINY.replace("matches = 1", "matches = 4"))
    rows = estimate(sweep, seconds=50.0, components=FAKES)
    assert [r["cell"] for r in rows] == ["rm", "fixed"] and all(r["tasks"] == 2 for r in rows)
    for r in rows:
        assert r["cpu_per_sim_second"] > 0
        assert r["sim_seconds_per_task"] == pytest.approx(4 * 2700.0 * 3 / 10)
        assert r["cpu_seconds_per_task"] == pytest.approx(
            r["cpu_per_sim_second"] * r["sim_seconds_per_task"])
