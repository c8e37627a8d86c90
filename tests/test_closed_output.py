"""Every command line ends silently with status 141 when the reader of its standard output has
gone away, as in ``python -m gametheory catalog | head -1`` (RUN-PIPE-1 in
proofs_notes/experiments.md): no traceback, no "Exception ignored", no "error: Broken pipe"."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

COMMANDS = {
    "gametheory": ["-m", "gametheory", "catalog"],
    "marl": ["-m", "marl", "compare", "--game", "matching-pennies", "--learners", "q-learning",
             "--steps", "200", "--seeds", "2", "--no-progress", "--no-plots"],
    "soccer.teams": ["-m", "soccer.teams", "--max-time", "20"],
    "soccer": ["-m", "soccer", "study", "--matches", "1", "--goals-per-match", "1",
               "--max-match-time", "20", "--eval-matches", "1", "--eval-max-match-time", "20",
               "--no-progress"],
    # argparse prints the help and exits from inside parse_args
    "gametheory --help": ["-m", "gametheory", "--help"],
    "marl --help": ["-m", "marl", "--help"],
    "soccer --help": ["-m", "soccer", "--help"],
}


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_a_closed_standard_output_ends_the_command_silently(tmp_path, name) -> None:
    """RUN-PIPE-1."""
    argv = [sys.executable, *COMMANDS[name]]
    if name in ("marl", "soccer"):
        argv += ["--out", str(tmp_path / "run")]
    # Buffered, as in a terminal's pipeline: the failed write may then be the last flush.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    child = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=env)
    assert child.stdout is not None
    child.stdout.close()  # before the command writes anything: its first write fails
    try:
        err = child.stderr.read() if child.stderr is not None else ""
        child.wait(timeout=300)
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == 141, err
    assert err == ""
