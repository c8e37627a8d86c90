"""Benchmark of the two-player Nash solvers against nashpy, QuantEcon and pygambit.

Random uniform n x n games (payoffs in [0, 1), one seeded generator) are solved by our solvers
in this process and by the reference libraries in a separate Python environment that has them
(``--reference-python``, default ``/tmp/refenv/bin/python``), one subprocess per library that
imports it once (QuantEcon compiles its kernels on import) and runs every (method, size) job
with a time budget (``--timeout``); a reference too slow for it is stopped and reported as a
lower bound. Both sides solve the very same games, in the same run. Every figure is the median
over the games of the CPU time (``time.process_time``: the machine may be shared) of one call
after a warm-up call (which also loads compiled kernels); a call shorter than 2 ms is repeated
and its mean taken. Ratios are ``reference time / our time``: above 1 means ours is faster;
the QuantEcon rows say whether the target is met (at least 1x, 2x for support enumeration at
n = 10). Each of our tasks also prints its split per call: validation (building and checking
the game), solve (up to the candidate profiles), verification (their Nash gaps, on a fresh
game) and result construction.

Rows:

* all extreme equilibria: ``vertex_enumeration`` vs nashpy and QuantEcon ``vertex_enumeration``
  and pygambit ``enummixed_solve``;
* all equilibria of nondegenerate games: ``support_enumeration`` vs nashpy and QuantEcon;
* one equilibrium: ``lemke_howson`` (label 0) vs nashpy, QuantEcon (``init_pivot=0``) and
  pygambit ``lcp_solve(stop_after=1)``; ``lemke-howson (path only)`` is our pivoting without
  the result verification, for a like-for-like comparison with QuantEcon;
* zero-sum: ``solve_zero_sum`` vs a naive ``scipy.optimize.linprog`` call on the same LP
  (in this process) and QuantEcon's ``minmax``.

Run ``python benchmarks/bench_nash.py`` (full) or ``--quick``.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

QUICK: dict[str, Any] = {
    "sizes": (3, 5, 10),
    "lh_sizes": (3, 5, 10, 20),
    "games": 3,
    "timeout": 30.0,
}
FULL: dict[str, Any] = {
    "sizes": (3, 5, 10, 15),
    "lh_sizes": (3, 5, 10, 15, 20),
    "games": 5,
    "timeout": 120.0,
}
#: Support enumeration examines C(2n, n) support pairs: 1.6e8 at n = 15, out of reach for all.
SUPPORT_MAX = 10

REFERENCES = {
    "vertex": [
        ("nashpy", "vertex_enumeration"),
        ("quantecon", "vertex_enumeration"),
        ("pygambit", "enummixed"),
    ],
    "support": [("nashpy", "support_enumeration"), ("quantecon", "support_enumeration")],
    "lemke-howson": [
        ("nashpy", "lemke_howson"),
        ("quantecon", "lemke_howson"),
        ("pygambit", "lcp"),
    ],
    "zero-sum": [("quantecon", "minmax")],
}


#: A call shorter than this (CPU seconds) is repeated until the repeats fill it, and their mean
#: is the game's time: single calls of a few microseconds are below the clock's noise.
_FILL = 2e-3
_MAX_REPEATS = 500

#: The targets against QuantEcon (its time / ours), per task; support enumeration at n = 10
#: has a stronger one.
TARGETS = {"vertex": 1.0, "support": 1.0, "lemke-howson": 1.0, "zero-sum": 1.0}
SUPPORT_TARGET_10 = 2.0


def timed(run: Callable[[np.ndarray, np.ndarray], int], a: np.ndarray, b: np.ndarray) -> tuple[
    float, int
]:
    """CPU seconds of one ``run(a, b)`` (a mean over repeats when it is short) and its count.

    CPU time (``time.process_time``), not wall time: the machine is shared, and a process
    waiting for a core would otherwise be charged for it. Both sides use this function.
    """
    start = time.process_time()
    count = run(a, b)
    elapsed = time.process_time() - start
    if elapsed >= _FILL:
        return elapsed, count
    repeats = int(min(_MAX_REPEATS, max(2, _FILL / max(elapsed, 1e-7))))
    start = time.process_time()
    for _ in range(repeats):
        run(a, b)
    return (time.process_time() - start) / repeats, count


# -- reference side (runs under --reference-python; imports only the reference libraries) ------


def _reference_call(library: str, method: str) -> Callable[[np.ndarray, np.ndarray], int]:
    """A function ``(A, B) -> number of equilibria found`` for one reference method."""
    if library == "nashpy":
        import nashpy

        def run_nashpy(a: np.ndarray, b: np.ndarray) -> int:
            game = nashpy.Game(a, b)
            if method == "lemke_howson":
                game.lemke_howson(initial_dropped_label=0)
                return 1
            return len(list(getattr(game, method)()))

        return run_nashpy
    if library == "quantecon":
        from quantecon import game_theory as gt

        if method == "minmax":
            from quantecon.optimize import minmax

            def run_minmax(a: np.ndarray, b: np.ndarray) -> int:
                minmax(a)
                return 1

            return run_minmax

        def run_quantecon(a: np.ndarray, b: np.ndarray) -> int:
            game = gt.NormalFormGame((gt.Player(a), gt.Player(b.T)))
            if method == "lemke_howson":
                gt.lemke_howson(game, init_pivot=0)
                return 1
            return len(getattr(gt, method)(game))

        return run_quantecon
    if library == "pygambit":
        import pygambit

        def run_gambit(a: np.ndarray, b: np.ndarray) -> int:
            game = pygambit.Game.from_arrays(a, b)
            if method == "lcp":
                result = pygambit.nash.lcp_solve(game, rational=False, stop_after=1)
            else:
                result = pygambit.nash.enummixed_solve(game, rational=False)
            return len(result.equilibria)

        return run_gambit
    raise ValueError(f"unknown reference library {library!r}")


class _Budget(Exception):
    """A reference job ran past its time budget."""


def _over_budget(signum: int, frame: Any) -> None:
    raise _Budget


def worker(library: str, jobs_file: str) -> None:
    """Time every job of ``jobs_file`` (method, games file, budget) with one import of
    ``library``; print one JSON line per job.

    One process per library: importing QuantEcon compiles its kernels, which takes up to a
    minute on a loaded machine, and must not be paid (or time out) once per job. A job that
    runs past its budget (wall seconds) is stopped and reported with the games it finished.
    """
    import signal

    signal.signal(signal.SIGALRM, _over_budget)
    with open(jobs_file) as handle:
        jobs = json.load(handle)
    for index, job in enumerate(jobs):
        games = np.load(job["games"])
        times: list[float] = []
        counts: list[int] = []
        note = ""
        try:
            # The warm-up compiles the reference's kernels: outside the job's budget.
            signal.setitimer(signal.ITIMER_REAL, 300.0)
            run = _reference_call(library, job["method"])
            first_a, first_b = games["a"][0], games["b"][0]
            run(first_a[:2, :2].copy(), first_b[:2, :2].copy())
            signal.setitimer(signal.ITIMER_REAL, float(job["budget"]))
            for a, b in zip(games["a"], games["b"], strict=True):
                elapsed, count = timed(run, a, b)
                times.append(elapsed)
                counts.append(count)
        except _Budget:
            note = f"timeout {job['budget']:g}s"
        except Exception as exc:  # a reference's own failure is reported, not fatal
            note = f"{type(exc).__name__}: {exc}"[:200]
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
        print(json.dumps({"index": index, "times": times, "counts": counts, "note": note}))
        sys.stdout.flush()


# -- our side --------------------------------------------------------------------------------


def _ours(task: str) -> Callable[[np.ndarray, np.ndarray], int]:
    import warnings

    from gametheory.errors import DegenerateGameWarning
    from gametheory.game import NormalFormGame
    lh = importlib.import_module("gametheory.solvers.lemke_howson")  # the module, for _run
    from gametheory.solvers.support_enumeration import support_enumeration
    from gametheory.solvers.vertex_enumeration import vertex_enumeration
    from gametheory.solvers.zero_sum import solve_zero_sum

    def vertex(a: np.ndarray, b: np.ndarray) -> int:
        return len(vertex_enumeration(NormalFormGame.from_bimatrix(a, b)).equilibria)

    def support(a: np.ndarray, b: np.ndarray) -> int:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DegenerateGameWarning)
            return len(support_enumeration(NormalFormGame.from_bimatrix(a, b)).equilibria)

    def lemke(a: np.ndarray, b: np.ndarray) -> int:
        return len(lh.lemke_howson(NormalFormGame.from_bimatrix(a, b)).equilibria)

    def lemke_path(a: np.ndarray, b: np.ndarray) -> int:
        game = NormalFormGame.from_bimatrix(a, b)
        return int(lh._run(game.payoffs[0], game.payoffs[1], 0, 1000 * sum(a.shape))[0] is not None)

    def zero_sum(a: np.ndarray, b: np.ndarray) -> int:
        return int(solve_zero_sum(NormalFormGame.zero_sum(a)).success)

    def naive_linprog(a: np.ndarray, b: np.ndarray) -> int:
        from scipy.optimize import linprog

        m, n = a.shape
        res = linprog(
            np.r_[np.zeros(m), -1.0],
            A_ub=np.c_[-a.T, np.ones(n)],
            b_ub=np.zeros(n),
            A_eq=np.r_[np.ones(m), 0.0][None],
            b_eq=[1.0],
            bounds=[(0, None)] * m + [(None, None)],
        )
        return int(res.status == 0)

    return {
        "vertex": vertex,
        "support": support,
        "lemke-howson": lemke,
        "lemke-howson (path only)": lemke_path,
        "zero-sum": zero_sum,
        "naive linprog": naive_linprog,
    }[task]


def _time_ours(
    task: str, games: list[tuple[np.ndarray, np.ndarray]]
) -> tuple[list[float], list[int]]:
    run = _ours(task)
    run(games[0][0][:2, :2].copy(), games[0][1][:2, :2].copy())  # warm-up
    run(*games[0])
    times, counts = [], []
    for a, b in games:
        elapsed, count = timed(run, a, b)
        times.append(elapsed)
        counts.append(count)
    return times, counts


def _split(task: str, games: list[tuple[np.ndarray, np.ndarray]]) -> dict[str, float]:
    """Median CPU time of each phase of one call: validation (building and checking the game),
    solve (the algorithm up to its candidate profiles), verification (the Nash gaps of the
    candidates on a fresh game, its tolerance unit included) and result construction.

    Each phase is timed on its own calls; the zero-sum solve and its verification are one
    compiled call, so its split is the validation and the rest of the call.
    """
    phases: dict[str, list[float]] = {}
    for a, b in games:
        for name, value in _split_one(task, a, b).items():
            phases.setdefault(name, []).append(value)
    return {name: statistics.median(values) for name, values in phases.items()}


def _split_one(task: str, a: np.ndarray, b: np.ndarray) -> dict[str, float]:
    from gametheory.game import NormalFormGame
    from gametheory.results import bimatrix_result, verify_bimatrix
    from gametheory.solvers.zero_sum import solve_zero_sum

    lh = importlib.import_module("gametheory.solvers.lemke_howson")
    se = importlib.import_module("gametheory.solvers.support_enumeration")
    ve = importlib.import_module("gametheory.solvers.vertex_enumeration")

    if task == "zero-sum":
        # The solve and its verification are one compiled call: only the validation splits off.
        validation = timed(lambda a, b: NormalFormGame.zero_sum(a) is not None, a, b)[0]
        game = NormalFormGame.zero_sum(a)
        whole = timed(lambda a, b: int(solve_zero_sum(game).success), a, b)[0]
        return {"validation": validation, "solve+verification+result": whole}

    def candidates(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        game = NormalFormGame.from_bimatrix(a, b)
        if task == "lemke-howson":
            found, _ = lh._run(game.payoffs[0], game.payoffs[1], 0, 1000 * sum(a.shape))
            assert found is not None
            return found[0][None], found[1][None]
        if task == "support":
            xs, ys, _ = se._candidates(game.payoffs[0], game.payoffs[1])
            return xs, ys
        return ve._candidates(game)[:2]

    xs, ys = candidates(a, b)
    validation = timed(lambda a, b: NormalFormGame.from_bimatrix(a, b) is not None, a, b)[0]
    solve = timed(lambda a, b: len(candidates(a, b)[0]), a, b)[0] - validation
    verified = verify_bimatrix(NormalFormGame.from_bimatrix(a, b), xs, ys)
    checked = timed(
        lambda a, b: len(verify_bimatrix(NormalFormGame.from_bimatrix(a, b), xs, ys)[3]), a, b
    )
    result = timed(
        lambda a, b: len(bimatrix_result(verified, method=task, solver="").equilibria), a, b
    )
    return {
        "validation": validation,
        "solve": solve,
        "verification": checked[0] - validation,
        "result": result[0],
    }


def _time_references(
    python: str, jobs: list[tuple[str, str, str]], budget: float, folder: str
) -> dict[tuple[str, str, str], tuple[list[float], list[int], str]]:
    """Times, counts and a note ('' when complete) of every ``(library, method, games file)``
    job, one worker process per library.

    A reference's compiled code cannot be interrupted from inside (pygambit's enumeration of a
    15 x 15 game runs for minutes in C++), so this side watches the clock: a job that has not
    reported within its budget plus a grace period (plus the import, for a worker's first job)
    has its worker killed, is reported as a timeout, and a new worker takes the jobs left.
    """
    import select

    results: dict[tuple[str, str, str], tuple[list[float], list[int], str]] = {}
    for library in dict.fromkeys(job[0] for job in jobs):
        remaining = [job for job in jobs if job[0] == library]
        while remaining:
            jobs_file = str(Path(folder) / f"jobs_{library}.json")
            with open(jobs_file, "w") as handle:
                json.dump(
                    [{"method": m, "games": g, "budget": budget} for _, m, g in remaining], handle
                )
            try:
                worker_process = subprocess.Popen(
                    [python, __file__, "--worker", library, jobs_file],
                    stdout=subprocess.PIPE,
                    stderr=subprocess.PIPE,
                    text=True,
                )
            except OSError as exc:
                for job in remaining:
                    results[job] = ([], [], f"reference unavailable ({exc})")
                break
            assert worker_process.stdout is not None
            # QuantEcon compiles on import; the first job's warm-up compiles its method too.
            deadline = time.monotonic() + 300.0 + budget + 30.0
            done = 0
            while done < len(remaining):
                wait = deadline - time.monotonic()
                ready = select.select([worker_process.stdout], [], [], max(wait, 0.0))[0]
                line = worker_process.stdout.readline() if ready else None
                if not line:
                    break
                if line.startswith("{"):
                    record = json.loads(line)
                    results[remaining[record["index"]]] = (
                        record["times"], record["counts"], record["note"]
                    )
                    done = record["index"] + 1
                    deadline = time.monotonic() + 120.0 + budget + 30.0
            if done < len(remaining):
                worker_process.kill()
                _, error = worker_process.communicate()
                error = error.strip()[-200:]
                if "No module named" in error:
                    for job in remaining:
                        results[job] = ([], [], "reference unavailable")
                    break
                results[remaining[done]] = ([], [], error or f"timeout {budget:g}s")
                remaining = remaining[done + 1 :]
            else:
                worker_process.wait()
                remaining = []
    return results


def _games(n: int, count: int, rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray]]:
    return [(rng.uniform(size=(n, n)), rng.uniform(size=(n, n))) for _ in range(count)]


def _fmt(seconds: float | None) -> str:
    if seconds is None or math.isnan(seconds):
        return "-"
    if seconds >= 1.0:
        return f"{seconds:.2f} s"
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds * 1e6:.0f} us"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes, few games")
    parser.add_argument(
        "--reference-python",
        default="/tmp/refenv/bin/python",
        help="a Python with quantecon, nashpy and pygambit installed",
    )
    parser.add_argument("--seed", type=int, default=2024)
    parser.add_argument("--games", type=int, default=None, help="games per size")
    parser.add_argument("--timeout", type=float, default=None, help="seconds per reference run")
    parser.add_argument(
        "--tasks",
        nargs="+",
        choices=["vertex", "support", "lemke-howson", "zero-sum"],
        default=["vertex", "support", "lemke-howson", "zero-sum"],
    )
    parser.add_argument("--sizes", nargs="+", type=int, default=None, help="only these n")
    parser.add_argument("--worker", nargs=2, metavar=("LIBRARY", "JOBS"))
    args = parser.parse_args(argv)
    if args.worker:
        worker(*args.worker)
        return 0
    config: dict[str, Any] = dict(QUICK if args.quick else FULL)
    if args.games is not None:
        config["games"] = args.games
    if args.timeout is not None:
        config["timeout"] = args.timeout
    if args.sizes is not None:
        config["sizes"] = tuple(n for n in args.sizes if n != 20)
        config["lh_sizes"] = tuple(args.sizes)
    reference_ok = Path(args.reference_python).exists()
    rng = np.random.default_rng(args.seed)
    sizes = sorted({*config["sizes"], *config["lh_sizes"]})
    games = {n: _games(n, int(config["games"]), rng) for n in sizes}
    plan: list[tuple[str, int]] = []
    for n in config["sizes"]:
        plan.append(("vertex", n))
        if n <= SUPPORT_MAX:
            plan.append(("support", n))
    for n in config["lh_sizes"]:
        plan += [("lemke-howson", n), ("zero-sum", n)]
    plan = [(task, n) for task, n in plan if task in args.tasks]
    header = f"{'task':<26}{'n':>4}  {'ours':>10}  {'reference':<32}{'time':>12}  {'ratio':<28}eq"
    print(
        f"# seed {args.seed}, {config['games']} games per size, reference timeout "
        f"{config['timeout']:g} s, reference python {args.reference_python}"
    )
    print(header)
    print("-" * len(header))
    with tempfile.TemporaryDirectory() as folder:
        files = {}
        for n in sizes:
            files[n] = str(Path(folder) / f"games_{n}.npz")
            np.savez(
                files[n], a=np.array([a for a, _ in games[n]]), b=np.array([b for _, b in games[n]])
            )
        jobs = [
            (library, method, files[n])
            for task, n in plan
            for library, method in REFERENCES[task]
        ]
        references = (
            _time_references(args.reference_python, jobs, config["timeout"], folder)
            if reference_ok
            else {}
        )
        for task, n in plan:
            these = games[n]
            ours_times, ours_counts = _time_ours(task, these)
            ours = statistics.median(ours_times)
            rows: list[tuple[str, list[float], list[int], str]] = []
            if task == "zero-sum":
                rows.append(("scipy linprog (naive)", *_time_ours("naive linprog", these), ""))
            for library, method in REFERENCES[task]:
                found = references.get((library, method, files[n]))
                if found is None:
                    rows.append((f"{library} {method}", [], [], "reference unavailable"))
                else:
                    rows.append((f"{library} {method}", *found))
            label = task
            target = TARGETS[task] if not (task == "support" and n == 10) else SUPPORT_TARGET_10
            for name, times, counts, note in rows:
                ref = statistics.median(times) if times else None
                ratio = f"{ref / ours:.1f}x" if ref is not None else "-"
                if name.startswith("quantecon") and ref is not None:
                    met = "met" if ref / ours >= target else "MISSED"
                    ratio = f"{ref / ours:.2f}x (target {target:g}x: {met})"
                if note and not times:
                    shown = note
                elif note:
                    shown = f"{_fmt(ref)} ({len(times)}/{len(these)} games, {note})"
                else:
                    shown = _fmt(ref)
                eq = f"{sum(ours_counts)}/{sum(counts)}" if counts else f"{sum(ours_counts)}/-"
                if note and not times and "timeout" in note:
                    ratio = f">{config['timeout'] / ours:.0f}x"
                print(
                    f"{label:<26}{n:>4}  {_fmt(ours):>10}  {name:<32}{shown:>12}  {ratio:<28}{eq}"
                )
                label = ""
            split = _split(task, these)
            print(
                f"{'  split per call':<26}{n:>4}  "
                + " / ".join(f"{phase} {_fmt(value)}" for phase, value in split.items())
            )
            if task == "lemke-howson":
                path_times, _ = _time_ours("lemke-howson (path only)", these)
                path = statistics.median(path_times)
                qe = next((r for r in rows if r[0].startswith("quantecon")), None)
                ratio = (
                    f"{statistics.median(qe[1]) / path:.1f}x" if qe is not None and qe[1] else "-"
                )
                print(
                    f"{'  (path only, no verify)':<26}{n:>4}  {_fmt(path):>10}  "
                    f"{'vs quantecon lemke_howson':<32}{'':>12}  {ratio}"
                )
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
