"""What running on a Dask cluster costs: overhead per task, and scaling from 1 to 2 workers.

Usage::

    .venv/bin/python benchmarks/bench_distributed.py
    .venv/bin/python benchmarks/bench_distributed.py --tiny 100 --seeds 8 --matches 3 --repeats 3

Part 1 runs ``--tiny`` tiny tasks (a 20 x 20 solve each) through the experiment engine on 2
local processes and on a 2-worker Dask ``LocalCluster`` (started before the clock starts; its
start-up time is printed apart) and prints the wall time per task of each and their difference,
the Dask executor's overhead per task (target: under 50 ms). Both include the engine's atomic
result writes.

Part 2 runs the soccer study of ``--seeds`` seeds of ``--matches`` matches (the default
teams, no evaluation) on a 1-worker and on a 2-worker ``LocalCluster`` in the same run, checks
that both write the same rows, and prints the speed-up (target: at least 1.8x) of the whole
study and of its seeds alone. The whole study ends with its tables and figures, drawn once in
the client after the last seed (the same serial seconds whatever the executor); matplotlib is
imported before either run, so neither pays its import. The machine may be shared, so it also
prints the CPU time the workers used and the cores they had on average (CPU time / wall time of
the seeds): a speed-up below target with fewer than 2 cores in use means the machine was busy,
not that the scheduler was slow. Seeds differ in length, so it also prints the best speed-up
any schedule of these seeds on 2 workers allows: their match times in the 1-worker run, summed,
over the larger of half that sum and the longest seed.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from marl.experiment import LocalProcesses, RunDirectory, Task, run_experiment
from marl.experiment.dask import DaskExecutor

OVERHEAD_TARGET = 0.050
SPEEDUP_TARGET = 1.8


def tiny(task: Task, workdir: Path, resume: bool, report: Any) -> dict[str, float]:
    rng = np.random.default_rng(task.seed)
    matrix = rng.standard_normal((20, 20)) + 20 * np.eye(20)
    return {"value": float(np.linalg.solve(matrix, rng.standard_normal(20)).sum())}


def timed_run(tasks: list[Task], function: Any, executor: Any, root: Path, name: str
              ) -> tuple[float, dict[str, Any]]:
    started = time.perf_counter()
    result = run_experiment(tasks, function, RunDirectory(root / name), job={"job": name},
                            executor=executor)
    wall = time.perf_counter() - started
    if result.failures:
        raise SystemExit(f"{name}: tasks failed: {sorted(result.failures)}")
    return wall, result.values


def open_cluster(workers: int) -> tuple[DaskExecutor, float]:
    started = time.perf_counter()
    executor = DaskExecutor(local_workers=workers, dashboard=None).open()
    return executor, time.perf_counter() - started


def overhead(root: Path, count: int) -> None:
    tasks = [Task(key=f"tiny-{s}", seed=s) for s in range(count)]
    local_wall, local_values = timed_run(tasks, tiny, LocalProcesses(2), root, "tiny-processes")
    executor, startup = open_cluster(2)
    dask_wall, dask_values = timed_run(tasks, tiny, executor, root, "tiny-dask")
    assert dask_values == local_values, "the executors disagree"
    per_local, per_dask = local_wall / count, dask_wall / count
    extra = per_dask - per_local
    print(f"part 1: {count} tiny tasks, 2 workers (LocalCluster start-up {startup:.2f} s)")
    print(f"  local processes  {1e3 * per_local:7.2f} ms per task ({local_wall:.2f} s)")
    print(f"  Dask LocalCluster{1e3 * per_dask:7.2f} ms per task ({dask_wall:.2f} s)")
    print(f"  Dask overhead    {1e3 * extra:7.2f} ms per task   target < "
          f"{1e3 * OVERHEAD_TARGET:.0f} ms: {'met' if extra < OVERHEAD_TARGET else 'MISSED'}")


def _children_cpu() -> float:
    """User + system CPU seconds of the finished (reaped) child processes: the cluster's
    nannies and, through them, its workers, once the run has closed the cluster."""
    import resource

    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def scaling(root: Path, seeds: int, matches: int) -> float:
    """Run part 2 once in ``root``; print its figures and return the whole study's speed-up."""
    import matplotlib.pyplot  # noqa: F401  (imported once, before both clocks)

    import soccer.study.run as study_run
    from soccer.study import StudyConfig, run_study

    config = StudyConfig(seeds=tuple(range(seeds)), matches=matches, eval_matches=0)
    walls, cpus, rows = {}, {}, {}
    outputs: dict[int, float] = {}
    write_outputs = study_run.write_outputs

    def timed_outputs(*args: Any, **kwargs: Any) -> Any:
        started = time.perf_counter()
        try:
            return write_outputs(*args, **kwargs)
        finally:
            outputs[workers] = time.perf_counter() - started

    study_run.write_outputs = timed_outputs  # type: ignore[assignment]
    for workers in (1, 2):
        executor, _ = open_cluster(workers)
        before = _children_cpu()
        started = time.perf_counter()
        run_study(config, root / f"scale-{workers}", executor=executor)
        walls[workers] = time.perf_counter() - started
        folder = root / f"scale-{workers}"
        text = (folder / "matches.csv").read_text().splitlines()
        wall_column = text[0].split(",").index("wall_time")
        if workers == 1:  # each seed's time alone, for the best speed-up these tasks allow
            seconds: dict[str, float] = {}
            for line in text[1:]:
                cells = line.split(",")
                seconds[cells[0]] = seconds.get(cells[0], 0.0) + float(cells[wall_column])
            total, longest = sum(seconds.values()), max(seconds.values())
            best = total / max(total / 2, longest)
            in_order = total / _list_schedule(list(seconds.values()), 2)
        rows[workers] = [",".join(c for k, c in enumerate(line.split(",")) if k != wall_column)
                         for line in text]
        cpus[workers] = _children_cpu() - before  # the run closed the cluster
    study_run.write_outputs = write_outputs  # type: ignore[assignment]
    assert rows[1] == rows[2], "1 and 2 workers wrote different rows"
    seeds_wall = {w: walls[w] - outputs[w] for w in (1, 2)}
    print(f"part 2: the soccer study, {seeds} seeds of {matches} matches")
    for workers in (1, 2):
        print(f"  {workers} worker{'s' if workers > 1 else ' '}  wall {walls[workers]:6.2f} s "
              f"(seeds {seeds_wall[workers]:6.2f} s, tables and figures {outputs[workers]:.2f} s),"
              f" CPU {cpus[workers]:6.2f} s, cores in use "
              f"{cpus[workers] / seeds_wall[workers]:.2f}")
    for what, times in (("the whole study", walls), ("its seeds", seeds_wall)):
        speedup = times[1] / times[2]
        print(f"  speed-up of {what:15} {speedup:.2f}x   target >= {SPEEDUP_TARGET}x: "
              f"{'met' if speedup >= SPEEDUP_TARGET else 'MISSED'}")
    print(f"  the seeds' own match times (1 worker) sum to {total:.1f} s, the longest "
          f"{longest:.1f} s: no schedule on 2 workers does better than {best:.2f}x, and "
          f"one that starts them in seed order as workers free up (not knowing their "
          f"lengths) not better than {in_order:.2f}x")
    return walls[1] / walls[2]


def _list_schedule(durations: list[float], workers: int) -> float:
    """The makespan of starting ``durations`` in order, each on the first worker free."""
    free = [0.0] * workers
    for duration in durations:
        k = free.index(min(free))
        free[k] += duration
    return max(free)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tiny", type=int, default=100, help="tiny tasks in part 1")
    parser.add_argument("--seeds", type=int, default=8, help="study seeds in part 2")
    parser.add_argument("--matches", type=int, default=3, help="matches per seed in part 2")
    parser.add_argument("--repeats", type=int, default=1,
                        help="runs of part 2 (a shared machine's speed drifts between runs)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        overhead(root, args.tiny)
        speedups = [scaling(root / f"repeat-{k}", args.seeds, args.matches)
                    for k in range(args.repeats)]
    if args.repeats > 1:
        median = float(np.median(speedups))
        print(f"part 2 over {args.repeats} runs: speed-ups "
              f"{', '.join(f'{s:.2f}x' for s in speedups)}; median {median:.2f}x   target >= "
              f"{SPEEDUP_TARGET}x: {'met' if median >= SPEEDUP_TARGET else 'MISSED'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
