"""The soccer study gives the same rows on local processes and on a real Dask LocalCluster."""

from __future__ import annotations

import csv
from pathlib import Path

from soccer.__main__ import main

SHORT = ["study", "--matches", "2", "--goals-per-match", "1", "--max-match-time", "60",
         "--eval-matches", "0", "--seeds", "2", "--no-progress"]


def _rows(run: Path) -> list[dict[str, str]]:
    with open(run / "matches.csv", newline="") as stream:
        return [{k: v for k, v in row.items() if k != "wall_time"}
                for row in csv.DictReader(stream)]


def test_study_rows_are_the_same_on_local_processes_and_a_local_cluster(tmp_path, capsys) -> None:
    """RUN-DASK-1 (proofs_notes/experiments.md): a 2-match, 2-seed study on two local processes
    and on a real two-worker LocalCluster writes the same rows (wall time aside)."""
    assert main([*SHORT, "--jobs", "2", "--out", str(tmp_path / "processes")]) == 0
    assert main([*SHORT, "--cluster", "local:2", "--out", str(tmp_path / "cluster")]) == 0
    processes, cluster = _rows(tmp_path / "processes"), _rows(tmp_path / "cluster")
    assert len(processes) == 4 and {r["seed"] for r in processes} == {"0", "1"}
    assert cluster == processes
    assert "Dask dashboard" in capsys.readouterr().err


SWEEP = """
[sweep]
name = "on-a-cluster"
seeds = 2

[settings]
matches = 1
goals_per_match = 1
max_match_time = 60.0
eval_matches = 0
last_window = 1

[[cell]]
name = "rm"
team_a = "nash+regret-matching"
"""


def _table(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as stream:
        return [{k: v for k, v in row.items() if "wall" not in k}
                for row in csv.DictReader(stream)]


def test_a_sweep_sent_to_a_scheduler_writes_the_tables_of_a_local_run(tmp_path, capsys) -> None:
    """RUN-DASK-1 (proofs_notes/experiments.md): ``soccer sweep --scheduler ADDRESS`` runs its
    tasks on that cluster (the scheduler saw both keys) and writes the per-seed rows and tables
    of the same sweep run in this process (wall time aside)."""
    from distributed import Client, LocalCluster

    spec = tmp_path / "tiny.toml"
    spec.write_text(SWEEP)
    assert main(["sweep", str(spec), "--jobs", "1", "--no-progress",
                 "--out", str(tmp_path / "here")]) == 0
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster:
        assert main(["sweep", str(spec), "--scheduler", cluster.scheduler_address,
                     "--no-progress", "--out", str(tmp_path / "there")]) == 0
        with Client(cluster, set_as_default=False) as client:
            keys = client.run_on_scheduler(
                lambda dask_scheduler: sorted({str(e[0]) for e in dask_scheduler.transition_log}))
    assert all(any(k.startswith(f"rm/seed-{s}-") for k in keys) for s in (0, 1))
    for name in ("per_seed.csv", "table.csv", "seed-0/matches.csv", "seed-1/matches.csv"):
        here = _table(tmp_path / "here" / "rm" / name)
        assert here and _table(tmp_path / "there" / "rm" / name) == here, name
    assert "Dask dashboard" in capsys.readouterr().err
