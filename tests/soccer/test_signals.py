"""Real signals sent to real `soccer study` and `soccer.teams` processes
(proofs_notes/case_study.md, CASE-STOP-1).

Each child starts with SIGINT at its default action (a background job would inherit it
ignored), runs a short study, and gets SIGINT or SIGTERM at a chosen moment: during the first
match, after a checkpoint, during the evaluation, or with worker processes running. It must exit
within 2 s with 130 or 143, print one line that says where the finished work is and how to
resume, leave no worker behind, and its resume must give the rows of an uninterrupted run.
"""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
#: A short study: two one-goal matches per seed and one match per evaluation pairing, with
#: short time caps; the evaluation's is long enough that it is still running 0.3 s after the
#: last training match, even with the compiled world.
STUDY = ("--matches", "2", "--goals-per-match", "1", "--max-match-time", "120",
         "--eval-matches", "1", "--eval-max-match-time", "600", "--no-progress")
#: Seconds from the signal to the exit of the process (workers included).
DEADLINE = 2.0


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(*args: str) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=_default_sigint)


def _wait_for(condition: Callable[[], bool], process: subprocess.Popen[str],
              timeout: float = 240.0) -> None:
    end = time.monotonic() + timeout
    while not condition():
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < end, "the moment to interrupt never came"
        time.sleep(0.05)


def _children(pid: int) -> list[int]:
    out: list[int] = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        out += [int(k) for k in (task / "children").read_text().split()]
    return out


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except (FileNotFoundError, ProcessLookupError):
        return False


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as handle:
        return [{k: v for k, v in r.items() if k != "wall_time"} for r in csv.DictReader(handle)]


def _matches_done(path: Path) -> int:
    return max(0, len(path.read_text().splitlines()) - 1) if path.is_file() else 0


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The study with seeds 0 and 1 on two workers, never interrupted."""
    out = tmp_path_factory.mktemp("signals") / "whole"
    done = subprocess.run([sys.executable, "-m", "soccer", "study", *STUDY, "--seeds", "2",
                           "--jobs", "2", "--out", str(out)], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return out


MOMENTS = {
    # name: (signal, seeds and jobs, when to send it)
    "first-match": (signal.SIGINT, ("--seeds", "1"),
                    lambda out: (out / "run.json").is_file()),
    "after-checkpoint": (signal.SIGINT, ("--seeds", "1"),
                         lambda out: (out / "seed-0" / "checkpoint.npz").is_file()),
    "evaluation": (signal.SIGTERM, ("--seeds", "1"),
                   lambda out: _matches_done(out / "seed-0" / "matches.csv") == 2),
    "workers": (signal.SIGTERM, ("--seeds", "2", "--jobs", "2"),
                lambda out: (out / "seed-1").is_dir() and (out / "seed-0").is_dir()),
}


@pytest.mark.parametrize("moment", sorted(MOMENTS))
def test_a_signal_stops_the_study_cleanly_and_the_resume_completes(
    tmp_path: Path, uninterrupted: Path, moment: str
) -> None:
    """CASE-STOP-1 and CASE-RESUME-1 with real signals.

    Property note: proofs_notes/case_study.md.
    """
    signum, seeds, ready = MOMENTS[moment]
    out = tmp_path / "run"
    process = _start("-m", "soccer", "study", *STUDY, *seeds, "--out", str(out))
    _wait_for(lambda: ready(out), process)
    time.sleep(0.1)
    workers = _children(process.pid)
    assert len(workers) == (2 if moment == "workers" else 0)
    assert not (out / "seed-0" / "result.json").exists()  # the moment is inside the run
    sent = time.monotonic()
    os.kill(process.pid, signum)
    _, stderr = process.communicate(timeout=60)
    elapsed = time.monotonic() - sent
    assert process.returncode == 128 + signum, stderr
    assert elapsed < DEADLINE, f"exit took {elapsed:.2f} s"
    assert not [pid for pid in workers if _alive(pid)]
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    name = signal.Signals(signum).name
    assert f"interrupted by {name}" in lines[0] and f"--resume {out}" in lines[0]
    assert not (out / "matches.csv").exists()
    resumed = subprocess.run([sys.executable, "-m", "soccer", "study", "--resume", str(out),
                              "--no-progress"], cwd=ROOT, capture_output=True, text=True,
                             timeout=600)
    assert resumed.returncode == 0, resumed.stderr
    n_seeds = int(seeds[1])
    for table in ("matches.csv", "evaluation.csv"):
        whole = [r for r in _rows(uninterrupted / table) if int(r["seed"]) < n_seeds]
        assert _rows(out / table) == whole


def test_a_signal_stops_the_sanity_table_within_two_seconds() -> None:
    """CASE-STOP-1: `python -m soccer.teams` stops on SIGINT with exit 130 and says how many
    games of the printed table are finished.

    Property note: proofs_notes/case_study.md.
    """
    # Games of 3000 simulated seconds, about a second of CPU each: the table (16 games) is
    # still running long after its first row, on a fast machine too.
    process = _start("-m", "soccer.teams", "--max-time", "3000")
    assert process.stdout is not None
    header = process.stdout.readline()
    assert header.startswith("team A")
    first = process.stdout.readline()
    assert first.startswith("all-shoot"), first
    time.sleep(0.2)
    sent = time.monotonic()
    os.kill(process.pid, signal.SIGINT)
    stdout, stderr = process.communicate(timeout=60)
    assert time.monotonic() - sent < DEADLINE
    assert process.returncode == 130, stderr
    [line] = stderr.strip().splitlines()
    finished = 1 + len(stdout.strip().splitlines())
    assert line.endswith(f"{finished} of 16 games finished, their rows are above")
    assert finished < 16
