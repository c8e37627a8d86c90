"""Tasks on a real Dask ``LocalCluster``: the same results as every other executor, resume after
an interrupt, retries after a worker's death, failures reported, bad input refused (RUN-DASK-1 to
RUN-DASK-6 in ``proofs_notes/experiments.md``)."""

from __future__ import annotations

import argparse
import ast
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import cloudpickle
import numpy as np
import pytest
from distributed import Client, LocalCluster

from marl.compare_matrix import load_game
from marl.compare_matrix import run_task as matrix_task
from marl.experiment import (
    InProcess,
    Interrupted,
    LocalProcesses,
    RunDirectory,
    Task,
    run_experiment,
)
from marl.experiment.dask import DaskExecutor, _probe, compatibility, compatibility_problem
from marl.experiment.options import (
    JobError,
    add_run_options,
    cluster_workers,
    executor_from,
    scheduler_address,
)
from marl.matrix import MATRIX_LEARNERS as LEARNERS

# -- task functions (module level, so workers import them by name) ------------------------------


def noisy_sum(task, workdir, resume, report):
    """A little numpy work whose value depends on the task's seed alone."""
    rng = np.random.default_rng(task.seed)
    matrix = rng.standard_normal((40, 40))
    report(1, "solving")
    solution = np.linalg.solve(matrix @ matrix.T + np.eye(40), rng.standard_normal(40))
    return {"seed": task.seed, "value": float(solution.sum()), "draws": rng.random(3).tolist()}


def compare_batch(task, workdir, resume, report):
    """The matrix compare job's own batch function on two replicates of one seed."""
    _, game = load_game(task.config["game"])
    batch = Task(key=task.key, seed=task.seed, config={
        "learner": task.config["learner"], "payoffs": np.asarray(game.payoffs).tolist(),
        "steps": 300, "seed": task.seed, "replicates": [0, 1], "checkpoints": 3,
        "engine": "numpy",
    })
    out = matrix_task(batch, workdir, resume, report)
    return {name: np.asarray(value).tolist() for name, value in out.items() if name != "seconds"}


def slow_noisy_sum(task, workdir, resume, report):
    for step in range(4):
        report(step)
        time.sleep(0.1)
    return noisy_sum(task, workdir, resume, report)


def reports_for_a_minute(task, workdir, resume, report):
    """Reports every 50 ms for a minute, far longer than any test waits."""
    for step in range(1200):
        report(step)
        time.sleep(0.05)
    return {"seed": task.seed}


def threads_running_tasks(dask_worker):
    """Tasks whose thread still runs on this worker, cancelled ones included (the scheduler
    forgets a cancelled task at once; its thread runs on until the task returns)."""
    return len(dask_worker.state.executing)


def dies_once(task, workdir, resume, report):
    """Kill the worker process on the first attempt of seed 0 (the marker is on the shared
    filesystem of this machine)."""
    marker = Path(task.config["marker"])
    if task.seed == 0 and not marker.exists():
        marker.write_text(str(os.getpid()))
        os._exit(1)
    return noisy_sum(task, workdir, resume, report)


def checkpoints_then_dies(task, workdir, resume, report):
    """Seed 0 writes a checkpoint and kills its worker; a later attempt says whether it was
    told it may resume, and from what."""
    checkpoint = workdir / "checkpoint.json"
    if checkpoint.exists():
        return {"seed": task.seed, "resumed_from": json.loads(checkpoint.read_text()) if resume
                else "a checkpoint it was not told to resume"}
    checkpoint.write_text(json.dumps({"half": 10 * task.seed}))
    if task.seed == 0:
        os._exit(1)
    return {"seed": task.seed, "resumed_from": None}


def raises_for_seed_one(task, workdir, resume, report):
    with open(workdir / "attempts.txt", "a") as attempts:
        attempts.write(f"{os.getpid()}\n")
    if task.seed == 1:
        raise ValueError("seed 1 is not allowed")
    return noisy_sum(task, workdir, resume, report)


# -- fixtures -----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def cluster():
    """One real cluster of 2 worker processes for the tests that connect to a scheduler."""
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as local:
        yield local


def seeds(n, **config):
    return [Task(key=f"seed-{s}", seed=s, config=config) for s in range(n)]


def run(tmp_path, name, tasks, function, executor, **kwargs):
    return run_experiment(tasks, function, RunDirectory(tmp_path / name), job={"job": name},
                          executor=executor, **kwargs)


# -- RUN-DASK-1: the same values on every executor ----------------------------------------------


def test_same_results_in_process_local_processes_and_local_cluster(tmp_path):
    """RUN-DASK-1: the same tasks give equal results (bit for bit: the claim is identity, so
    no tolerance) in this process, on 2 local processes and on a real 2-worker LocalCluster
    started as ``--cluster local:2`` does; for a numpy task and for the matrix compare job's
    batch function; progress events reach the client and the dashboard's address is printed."""
    tasks = seeds(5) + [
        Task(key=f"{learner}/seed-{s}", seed=s, config={"game": "shapley", "learner": learner})
        for learner in list(LEARNERS)[:2] for s in range(2)
    ]
    reference = run(tmp_path, "in-process", tasks, numpy_or_compare, InProcess())
    on_processes = run(tmp_path, "processes", tasks, numpy_or_compare, LocalProcesses(2))
    stream = io.StringIO()
    executor = RecordingDask(local_workers=2, dashboard=":0", stream=stream)
    on_cluster = run(tmp_path, "cluster", tasks, numpy_or_compare, executor)

    assert not reference.failures and not on_processes.failures and not on_cluster.failures
    assert sorted(reference.values) == sorted(t.key for t in tasks)
    assert on_processes.values == reference.values
    assert on_cluster.values == reference.values
    # Distinct tasks must give distinct values, or the equalities above would prove little.
    assert len({json.dumps(v) for v in reference.values.values()}) == len(tasks)
    assert "Dask dashboard: http" in stream.getvalue()
    assert ("seed-0", 1, "solving") in executor.events


def numpy_or_compare(task, workdir, resume, report):
    if "game" in task.config:
        return compare_batch(task, workdir, resume, report)
    return noisy_sum(task, workdir, resume, report)


class RecordingDask(DaskExecutor):
    """A DaskExecutor that keeps the progress events it passes on."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.events = []

    def run(self, calls, on_event):
        def record(key, units, note):
            self.events.append((key, units, note))
            on_event(key, units, note)

        return super().run(calls, record)


def scheduler_keys(cluster) -> set[str]:
    """Every key the cluster's scheduler has seen."""
    with Client(cluster, set_as_default=False) as client:
        return set(client.run_on_scheduler(
            lambda dask_scheduler: sorted({str(e[0]) for e in dask_scheduler.transition_log})))


def _grid(path: Path) -> list[dict[str, str]]:
    import csv

    with path.open(newline="") as stream:
        return [{k: v for k, v in row.items() if not k.startswith(("seconds", "steps_per"))}
                for row in csv.DictReader(stream)]


def test_compare_over_an_option_runs_on_the_scheduler_it_is_given(tmp_path, cluster, capsys):
    """RUN-DASK-1: ``marl compare --vary gamma=0.8,0.9 --scheduler ADDRESS`` sends every task
    to that cluster (the scheduler saw each key) and writes the grid a one-process run writes
    (times aside); the values differ across the varied option, so equality is not vacuous."""
    from marl.__main__ import main

    argv = ["compare", "--game", "grid-game-1", "--learners", "friend-q,q-learning",
            "--steps", "300", "--seeds", "2", "--vary", "gamma=0.8,0.9", "--no-plots",
            "--no-progress"]
    assert main([*argv, "--jobs", "1", "--out", str(tmp_path / "here")]) == 0
    assert main([*argv, "--scheduler", cluster.scheduler_address,
                 "--out", str(tmp_path / "there")]) == 0
    keys = scheduler_keys(cluster)
    for task in (f"gamma={g}/{learner}/seed-{s}" for g in (0.8, 0.9)
                 for learner in ("friend-q", "q-learning") for s in (0, 1)):
        assert any(k.startswith(f"{task}-") for k in keys), task
    here, there = _grid(tmp_path / "here" / "grid.csv"), _grid(tmp_path / "there" / "grid.csv")
    assert there == here and [r["gamma"] for r in here] == ["0.8", "0.8", "0.9", "0.9"]
    assert here[0]["exact_value_A"] != here[2]["exact_value_A"]
    assert "Dask dashboard" in capsys.readouterr().err


# -- RUN-DASK-2: resume after an interrupted client ---------------------------------------------


def test_resume_after_interrupt_recomputes_only_unfinished_tasks(tmp_path, cluster):
    """RUN-DASK-2: SIGINT in the client after 3 of 8 results stops the run within seconds; the
    resumed run recomputes exactly the tasks without a result file, and every value equals an
    uninterrupted run's."""
    tasks = seeds(8)
    reference = run(tmp_path, "reference", tasks, noisy_sum, InProcess()).values
    directory = RunDirectory(tmp_path / "run")
    saved = []

    def interrupt_after_three(task, value):
        saved.append(task.key)
        if len(saved) == 3:
            signal.raise_signal(signal.SIGINT)

    started = time.perf_counter()
    with pytest.raises(Interrupted):
        run_experiment(tasks, slow_noisy_sum, directory, job={"job": "resume"},
                       executor=DaskExecutor(scheduler=cluster.scheduler_address),
                       on_result=interrupt_after_three)
    stopped = time.perf_counter() - started
    finished = {t.key for t in tasks if directory.finished(t.key)}
    assert finished == set(saved) and len(finished) == 3
    assert stopped < 20.0

    again = run_experiment(tasks, slow_noisy_sum, directory, job={"job": "resume"}, resume=True,
                           executor=DaskExecutor(scheduler=cluster.scheduler_address))
    assert set(again.skipped) == finished
    assert sorted(again.computed) == sorted({t.key for t in tasks} - finished)
    assert len(again.computed) == 5
    assert again.values == reference


def test_interrupt_stops_the_client_fast_and_the_running_tasks_at_their_next_report(
        tmp_path, cluster):
    """RUN-DASK-6: SIGINT during a run of minute-long tasks on an existing cluster ends the
    client's run within seconds, and the cancelled tasks stop running on the workers at their
    next progress report instead of running on for their minute."""
    tasks = seeds(2)
    executor = InterruptWhenAllRun(scheduler=cluster.scheduler_address)
    with pytest.raises(Interrupted):
        run(tmp_path, "interrupted", tasks, reports_for_a_minute, executor)
    assert executor.stopped_after() < 10.0
    with Client(cluster, set_as_default=False) as observer:
        deadline = time.monotonic() + 15.0
        while time.monotonic() < deadline and any(observer.run(threads_running_tasks).values()):
            time.sleep(0.2)
        assert not any(observer.run(threads_running_tasks).values())
    assert not any((tmp_path / "interrupted" / t.key / "result.json").exists() for t in tasks)


class InterruptWhenAllRun(DaskExecutor):
    """Sends SIGINT to this process once every task has reported progress (so all of them are
    running on the workers), and measures how long the executor then takes to close."""

    signalled = None

    def run(self, calls, on_event):
        running = set()

        def watch(key, units, note):
            running.add(key)
            on_event(key, units, note)
            if len(running) == len(calls) and self.signalled is None:
                self.signalled = time.perf_counter()
                signal.raise_signal(signal.SIGINT)

        return super().run(calls, watch)

    def close(self, *, kill):
        super().close(kill=kill)
        self.closed = time.perf_counter()

    def stopped_after(self):
        return self.closed - self.signalled


# -- RUN-DASK-3: a dead worker's task is retried; a failing task is reported ---------------------


def test_task_of_a_killed_worker_is_retried_elsewhere(tmp_path, cluster):
    """RUN-DASK-3: the worker process running seed 0 exits mid-task; the scheduler runs the task
    again and the run completes with the values of a run where nothing died."""
    marker = tmp_path / "killed-once"
    tasks = seeds(4, marker=str(marker))
    result = run(tmp_path, "killed", tasks, dies_once,
                 DaskExecutor(scheduler=cluster.scheduler_address))
    assert marker.exists(), "the first attempt did not kill its worker"
    assert not result.failures
    reference = run(tmp_path, "reference", seeds(4), noisy_sum, InProcess()).values
    assert result.values == reference


def test_a_retried_task_resumes_from_the_checkpoint_of_its_first_attempt(tmp_path, cluster):
    """RUN-DASK-3: with the run folder shared by the client and the workers (one machine
    here), a task whose worker died after a checkpoint is called again with ``resume=True`` and
    continues from that checkpoint; fresh tasks are not told to resume."""
    result = run(tmp_path, "checkpointed", seeds(3), checkpoints_then_dies,
                 DaskExecutor(scheduler=cluster.scheduler_address))
    assert not result.failures
    assert result.values["seed-0"] == {"seed": 0, "resumed_from": {"half": 0}}
    assert result.values["seed-1"] == {"seed": 1, "resumed_from": None}
    assert result.values["seed-2"] == {"seed": 2, "resumed_from": None}


def test_task_that_raises_twice_is_reported_and_the_others_finish(tmp_path, cluster):
    """RUN-DASK-4: a task whose function raises is tried twice, then reported with its
    exception's text (in the result and in its error file); the other tasks finish with their
    right values."""
    tasks = seeds(4)
    result = run(tmp_path, "raises", tasks, raises_for_seed_one,
                 DaskExecutor(scheduler=cluster.scheduler_address))
    assert set(result.failures) == {"seed-1"}
    assert "ValueError: seed 1 is not allowed" in result.failures["seed-1"]
    error_file = tmp_path / "raises" / "seed-1" / "error.txt"
    assert "ValueError: seed 1 is not allowed" in error_file.read_text()
    attempts = (tmp_path / "raises" / "seed-1" / "attempts.txt").read_text().split()
    assert len(attempts) == 2
    reference = run(tmp_path, "reference", [t for t in tasks if t.seed != 1], noisy_sum,
                    InProcess()).values
    assert result.values == reference


# -- RUN-DASK-5: bad input is one line before any task runs -------------------------------------


def test_unreachable_scheduler_is_one_line_fast(tmp_path):
    """RUN-DASK-5: a scheduler that does not answer gives one JobError line naming
    ``--scheduler`` within the connect timeout (plus a little), and no run folder."""
    started = time.perf_counter()
    with pytest.raises(JobError) as caught:
        DaskExecutor(scheduler="tcp://127.0.0.1:9", connect_timeout=1.0).open()
    assert time.perf_counter() - started < 6.0
    message = str(caught.value)
    assert "\n" not in message
    assert message.startswith("`--scheduler`: cannot reach the Dask scheduler")
    assert "tcp://127.0.0.1:9" in message


def test_worker_checks_name_the_missing_project_and_the_mismatched_version():
    """RUN-DASK-5: workers that cannot import the project, or that run another numpy or another
    version of the project, are refused with a line saying which worker and what differs; equal
    versions pass."""
    here = compatibility()
    assert compatibility_problem(here, {"tcp://a:1": here, "tcp://b:2": here}) is None
    missing = compatibility_problem(
        here, {"tcp://a:1": here, "tcp://b:2": {"error": "ModuleNotFoundError: No module named "
                                                          "'marl'"}})
    assert missing is not None and "tcp://b:2 cannot import the project" in missing
    older = {**here, "numpy": "1.0.0"}
    mismatch = compatibility_problem(here, {"tcp://a:1": here, "tcp://b:2": older})
    assert mismatch == (f"the workers run other versions than this client: numpy 1.0.0 on "
                        f"tcp://b:2, {here['numpy']} here")
    project = {**here, "gametheory-marl-soccer": "0.0.1"}
    assert "gametheory-marl-soccer 0.0.1" in compatibility_problem(here, {"tcp://a:1": project})


def test_the_worker_probe_runs_where_the_project_cannot_be_imported():
    """RUN-DASK-5: the check sent to the workers travels by value, so on a Python that cannot
    import the project it still runs and says so, and the client refuses that worker."""
    code = ("import pickle, sys; sys.modules['marl'] = None; "
            "print(repr(pickle.loads(sys.stdin.buffer.read())()))")
    answer = subprocess.run([sys.executable, "-c", code], input=cloudpickle.dumps(_probe()),
                            capture_output=True, check=True, timeout=60).stdout.decode()
    report = ast.literal_eval(answer)
    assert report.keys() == {"error"} and "ModuleNotFoundError" in report["error"]
    problem = compatibility_problem(compatibility(), {"tcp://w:1": report})
    assert problem.startswith("the worker tcp://w:1 cannot import the project (ModuleNotFound")


def test_a_cluster_option_without_dask_installed_says_what_to_install(monkeypatch):
    """RUN-DASK-5: without ``distributed``, a cluster option is one line naming the option and
    the extra to install, not an ImportError."""
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(JobError) as caught:
        DaskExecutor(local_workers=2).open()
    assert str(caught.value) == ("`--cluster` needs Dask: pip install "
                                 "'gametheory-marl-soccer[dask]'")


def test_cluster_options_are_checked_up_front():
    """RUN-DASK-5: ``--cluster`` takes ``local`` or ``local:N`` with N >= 1, ``--scheduler`` a
    scheduler address; anything else is refused naming the option."""
    assert cluster_workers("--cluster", "local:2") == 2
    for bad in ("local:0", "local:x", "local:-1", "remote:2", "local:2.5", ""):
        with pytest.raises(JobError, match=r"^`--cluster` must be local or local:N"):
            cluster_workers("--cluster", bad)
    assert scheduler_address("--scheduler", "tcp://node7:8786") == "tcp://node7:8786"
    assert scheduler_address("--scheduler", "node7:8786") == "tcp://node7:8786"
    for bad in ("http://node7:8787/status", "node7:99999", "tcp://", "two words"):
        with pytest.raises(JobError, match=r"^`--scheduler` must be a Dask scheduler address"):
            scheduler_address("--scheduler", bad)


def test_cluster_options_exclude_each_other_and_local_processes(capsys):
    """RUN-DASK-5: the command line refuses two cluster options at once, a bad ``--cluster``
    value naming the option (exit 2), and ``--jobs`` with a cluster, before connecting."""
    parser = argparse.ArgumentParser(prog="job")
    add_run_options(parser, seeds=2, seeds_help="seeds")
    for argv in (["--cluster", "local:2", "--scheduler", "tcp://node:8786"],
                 ["--cluster", "local:0"], ["--scheduler-file", "/no/such/scheduler.json"]):
        with pytest.raises(SystemExit) as stopped:
            parser.parse_args(argv)
        assert stopped.value.code == 2
    errors = capsys.readouterr().err
    assert "not allowed with argument --cluster" in errors
    assert "`--cluster` must be local or local:N" in errors
    assert "`--scheduler-file` must be an existing file; got '/no/such/scheduler.json'" in errors
    args = parser.parse_args(["--cluster", "local:2", "--jobs", "2"])
    with pytest.raises(JobError, match=r"^`--jobs` counts local processes"):
        executor_from(args, tasks=4)
    assert isinstance(executor_from(parser.parse_args(["--jobs", "2"]), tasks=4), LocalProcesses)
