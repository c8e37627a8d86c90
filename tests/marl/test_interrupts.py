"""Signals are never lost and never leave a worker behind (RUN-STOP-1 in
proofs_notes/experiments.md): a signal Python would drop (inside a fork hook, inside a callback)
is raised later, a nested block keeps the outer block's pending signal, and worker processes
end with their parent even when the parent is killed with SIGKILL."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from marl.experiment import interrupts

ROOT = Path(__file__).resolve().parents[2]

#: A parent that runs two sleeping tasks on two worker processes. Every forked child writes
#: its pid into the folder given as the first argument, before the pool knows of it.
PARENT = textwrap.dedent("""
    import os, signal, sys, time
    from pathlib import Path
    from marl.experiment import interrupts
    from marl.experiment.executors import Call, LocalProcesses

    pids = Path(sys.argv[1])
    os.register_at_fork(after_in_child=lambda: (pids / str(os.getpid())).touch())
    if sys.argv[2] == "signal-in-fork-hook":
        fired = []

        def hook():
            # The handler runs on one of the next bytecodes, here, in a hook whose exceptions
            # Python prints and drops ("Exception ignored in ...").
            if not fired:
                fired.append(True)
                os.kill(os.getpid(), signal.SIGINT)
                for _ in range(100_000):
                    pass

        os.register_at_fork(after_in_parent=hook)
    calls = [Call(key=str(k), function=time.sleep, args=(60,)) for k in range(2)]
    try:
        with interrupts.handling(), LocalProcesses(2) as executor:
            print("running", flush=True)
            for _ in executor.run(calls, lambda *event: None):
                pass
    except interrupts.Interrupted as stop:
        print(f"interrupted by {signal.Signals(stop.signum).name}", file=sys.stderr)
        sys.exit(interrupts.exit_code(stop.signum))
""")


def _parent(tmp_path: Path, mode: str) -> tuple[subprocess.Popen[str], Path]:
    pids = tmp_path / "pids"
    pids.mkdir()
    script = tmp_path / "parent.py"
    script.write_text(PARENT)
    child = subprocess.Popen([sys.executable, str(script), str(pids), mode], cwd=ROOT,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    return child, pids


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _survivors(pids: Path, within: float = 2.0) -> list[int]:
    end = time.monotonic() + within
    while True:
        alive = [int(p.name) for p in pids.iterdir() if _alive(int(p.name))]
        if not alive or time.monotonic() > end:
            return alive
        time.sleep(0.05)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_signal_landing_in_a_fork_hook_still_stops_the_run(tmp_path) -> None:
    """RUN-STOP-1: SIGINT arriving while the pool forks its workers (here inside an
    ``os.register_at_fork`` hook, where Python drops exceptions) stops the run with 130, and
    every forked worker ends, including one forked after the signal."""
    child, pids = _parent(tmp_path, "signal-in-fork-hook")
    try:
        _, err = child.communicate(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == 130, err
    assert "Exception ignored" not in err and err.strip() == "interrupted by SIGINT", err
    # Both workers were forked, but either may be killed before its child-side hook writes its
    # pid; a worker the pool did not know of would live on, and would have written it by now.
    time.sleep(0.5)
    assert len(list(pids.iterdir())) <= 2
    assert _survivors(pids) == []


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_workers_end_when_their_parent_is_killed(tmp_path) -> None:
    """RUN-STOP-1: a parent killed with SIGKILL cannot end its workers; the kernel does."""
    child, pids = _parent(tmp_path, "plain")
    assert child.stdout is not None and child.stdout.readline() == "running\n"
    end = time.monotonic() + 60
    while len(list(pids.iterdir())) < 2:
        assert time.monotonic() < end, "the workers never started"
        time.sleep(0.02)
    time.sleep(0.3)  # past the workers' initializer
    child.kill()
    child.communicate(timeout=30)
    assert _survivors(pids) == []


def test_a_swallowed_signal_is_raised_when_the_block_ends() -> None:
    """RUN-STOP-1: a signal recorded but never raised (Python dropped the exception) is raised
    when the outermost ``handling`` block ends, and a nested block neither drops it nor raises
    it early."""
    def callback() -> None:
        os.kill(os.getpid(), signal.SIGTERM)
        for _ in range(1000):  # the handler runs in here, and only records the signal
            pass

    interrupts.defer_inside(callback)
    before = signal.getsignal(signal.SIGTERM)
    finished = []
    with pytest.raises(interrupts.Interrupted) as stop:
        with interrupts.handling():
            callback()
            with interrupts.handling():
                assert interrupts.pending() == signal.SIGTERM
            assert interrupts.pending() == signal.SIGTERM
            finished.append(True)
    assert finished and stop.value.signum == signal.SIGTERM
    assert interrupts.pending() == 0
    assert signal.getsignal(signal.SIGTERM) is before


def test_a_signal_inside_deferred_is_raised_as_the_block_ends() -> None:
    """RUN-STOP-1: inside ``deferred`` a signal is only recorded; the block finishes its work
    and raises the signal at its end."""
    steps = []
    with interrupts.handling():
        with pytest.raises(interrupts.Interrupted):
            with interrupts.deferred():
                os.kill(os.getpid(), signal.SIGINT)
                for _ in range(1000):
                    pass
                steps.append("after the signal")
        assert steps == ["after the signal"] and interrupts.pending() == 0


def test_a_signal_python_drops_in_a_finaliser_is_raised_when_the_block_ends(capsys) -> None:
    """RUN-STOP-1: an ``Interrupted`` raised inside ``__del__`` (Python prints it as "Exception
    ignored" and goes on) is recorded by the block's ``sys.unraisablehook``, not printed, and
    raised when the block ends."""
    class Finaliser:
        def __del__(self) -> None:
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(1000):  # the handler raises in here, where Python drops it
                pass

    hook = sys.unraisablehook
    finished = []
    with pytest.raises(interrupts.Interrupted) as stop:
        with interrupts.handling():
            Finaliser()  # collected at once
            assert interrupts.pending() == signal.SIGINT
            finished.append(True)
    assert finished and stop.value.signum == signal.SIGINT
    assert "Exception ignored" not in capsys.readouterr().err
    assert sys.unraisablehook is hook


def test_a_signal_raised_and_caught_is_not_raised_again() -> None:
    """RUN-STOP-1: a signal raised where it landed and caught there is over: neither the end of
    a ``deferred`` block (as when an executor closes) nor the end of the ``handling`` block
    raises it a second time."""
    with interrupts.handling():
        with pytest.raises(interrupts.Interrupted):
            os.kill(os.getpid(), signal.SIGTERM)
            for _ in range(1000):
                pass
        assert interrupts.pending() == 0
        with interrupts.deferred():
            pass
