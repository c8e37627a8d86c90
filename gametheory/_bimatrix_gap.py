"""The two-player verification of :func:`~gametheory.results.verified_nash_result` in one pass.

For a bimatrix game ``(A, B)`` (its payoff tensor ``(2, m, n)``) and candidate profiles
``(x_k, y_k)``, each candidate is clipped to the simplex (negative round-off set to zero,
then renormalised), the deviation payoffs ``A y`` and ``B^T x`` are formed once, and from
them both players' expected payoffs and the Nash gap
``max(0, sum_i x_i (max A y - (A y)_i), sum_j y_j (max B^T x - (B^T x)_j))``, the definition
of :func:`~gametheory.gaps.nash_gap`. A candidate is kept when it is a valid profile (finite,
positive total before normalisation) and its gap is at most ``bound``; with ``deduplicate`` a
kept candidate equal to an earlier kept one (every coordinate within
``same_tol``) is marked a duplicate.

:func:`verify_bimatrix` is a compiled kernel (:func:`gametheory._jit.njit`, cached on disk
under the toolkit's one compiled-code policy) doing all of this in one call, without a numpy
temporary per candidate; :func:`verify_bimatrix_numpy` computes the same in batched numpy,
written separately as the twin the tests compare the kernel against.

Both return the normalised strategies ``(K, m)`` and ``(K, n)``, the payoffs ``(K, 2)``, the
gaps ``(K,)`` (``inf`` for an invalid candidate), a verdict per candidate (:data:`KEPT`,
:data:`REJECTED` or :data:`DUPLICATE`), the bound ``relative * unit`` and the payoff unit, which
they compute (:func:`~gametheory.tolerances.payoff_unit`) when given a negative one.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from gametheory._jit import njit
from gametheory.arrays import FloatArray
from gametheory.tolerances import PAYOFF_RESOLUTION, PROBABILITY_TOL
from gametheory.tolerances import payoff_unit as tolerance_unit

__all__ = [
    "DUPLICATE",
    "KEPT",
    "REJECTED",
    "candidate_gap",
    "normalise",
    "payoff_unit",
    "verify_bimatrix",
    "verify_bimatrix_numpy",
]

KEPT, REJECTED, DUPLICATE = 0, 1, 2

Verified = tuple[FloatArray, FloatArray, FloatArray, FloatArray, NDArray[np.int8], float, float]


@njit
def normalise(source: Any, target: Any, tol: float) -> bool:
    """Clip ``source`` at 0 into ``target`` and divide by the total; whether it is a strategy.

    ``nan`` survives the clipping (``nan < 0`` is false) and makes the total fail the test, so
    does an infinite entry; an all-zero vector has no normalisation and is refused too.
    """
    total = 0.0
    for i in range(source.shape[0]):
        value = source[i]
        if value < 0.0:
            value = 0.0
        target[i] = value
        total += value
    if not (total > 0.0 and total < np.inf):
        return False
    check = 0.0
    for i in range(source.shape[0]):
        target[i] /= total
        check += target[i]
    return abs(check - 1.0) <= tol * max(1, source.shape[0])


@njit
def payoff_unit(a: Any, b: Any) -> float:
    """:func:`~gametheory.tolerances.payoff_unit` of the game ``(a, b)``, the same operations."""
    a_high = a.max()
    a_low = a.min()
    b_high = b.max()
    b_low = b.min()
    delta = max(a_high - a_low, b_high - b_low)
    largest = max(max(a_high, b_high), -min(a_low, b_low))
    return max(delta, PAYOFF_RESOLUTION * largest)


@njit
def candidate_gap(a: Any, b: Any, x: Any, y: Any, row: Any, column: Any) -> tuple[
    float, float, float
]:
    """Both players' payoffs and the Nash gap of the normalised profile ``(x, y)`` in
    ``(a, b)``; ``row`` (``m``) and ``column`` (``n``) are scratch for ``A y`` and ``B^T x``.
    The one computation of the gate, shared by :func:`verify_bimatrix` and the zero-sum
    kernel (:func:`gametheory.solvers._minimax_kernel.zero_sum_solve`)."""
    m, n = a.shape
    best_row = -np.inf
    for i in range(m):
        total = 0.0
        for j in range(n):
            total += a[i, j] * y[j]
        row[i] = total
        if total > best_row:
            best_row = total
    for j in range(n):
        column[j] = 0.0
    for i in range(m):
        weight = x[i]
        for j in range(n):
            column[j] += weight * b[i, j]
    best_column = -np.inf
    for j in range(n):
        if column[j] > best_column:
            best_column = column[j]
    row_payoff = 0.0
    row_regret = 0.0
    for i in range(m):
        row_payoff += row[i] * x[i]
        row_regret += (best_row - row[i]) * x[i]
    column_payoff = 0.0
    column_regret = 0.0
    for j in range(n):
        column_payoff += column[j] * y[j]
        column_regret += (best_column - column[j]) * y[j]
    return row_payoff, column_payoff, max(0.0, max(row_regret, column_regret))


@njit
def verify_bimatrix(
    payoffs: Any,
    xs: Any,
    ys: Any,
    relative: float,
    unit: float,
    deduplicate: bool,
    same_tol: float,
) -> Any:
    """Normalised candidates, payoffs, Nash gaps, verdicts, bound and payoff unit for the game
    ``(a, b) = payoffs``; the bound is ``relative * unit``, and a negative ``unit`` is
    computed here."""
    a = payoffs[0]
    b = payoffs[1]
    if unit < 0.0:
        unit = payoff_unit(a, b)
    bound = relative * unit
    count, m = xs.shape
    n = ys.shape[1]
    out_x = np.zeros((count, m))
    out_y = np.zeros((count, n))
    values = np.zeros((count, 2))
    gaps = np.full(count, np.inf)
    verdict = np.full(count, 1, dtype=np.int8)
    kept = np.empty(count, dtype=np.int64)
    n_kept = 0
    row = np.empty(m)
    column = np.empty(n)
    for k in range(count):
        x = out_x[k]
        y = out_y[k]
        if not (
            normalise(xs[k], x, PROBABILITY_TOL) and normalise(ys[k], y, PROBABILITY_TOL)
        ):
            x[:] = 0.0
            y[:] = 0.0
            continue
        row_payoff, column_payoff, gap = candidate_gap(a, b, x, y, row, column)
        values[k, 0] = row_payoff
        values[k, 1] = column_payoff
        gaps[k] = gap
        if not gap <= bound:
            continue
        verdict[k] = 0
        if deduplicate:
            for p in range(n_kept):
                other = kept[p]
                same = True
                for i in range(m):
                    if abs(x[i] - out_x[other, i]) > same_tol:
                        same = False
                        break
                if same:
                    for j in range(n):
                        if abs(y[j] - out_y[other, j]) > same_tol:
                            same = False
                            break
                if same:
                    verdict[k] = 2
                    break
        if verdict[k] == 0:
            kept[n_kept] = k
            n_kept += 1
    return out_x, out_y, values, gaps, verdict, bound, unit


def verify_bimatrix_numpy(
    payoffs: FloatArray,
    xs: FloatArray,
    ys: FloatArray,
    relative: float,
    unit: float,
    deduplicate: bool,
    same_tol: float,
) -> Verified:
    """:func:`verify_bimatrix` in batched numpy (the duplicate check in a Python loop)."""
    a, b = payoffs
    if unit < 0.0:
        unit = tolerance_unit(payoffs)
    bound = relative * unit
    count = xs.shape[0]
    valid = np.ones(count, dtype=bool)
    normalised = []
    for block in (xs, ys):
        clipped = np.where(block < 0.0, 0.0, block)  # keeps nan, as the kernel does
        totals = clipped.sum(axis=1)
        ok = (totals > 0.0) & (totals < np.inf)
        out = np.where(ok[:, None], clipped / np.where(ok, totals, 1.0)[:, None], 0.0)
        size = block.shape[1]
        ok &= np.abs(out.sum(axis=1) - 1.0) <= PROBABILITY_TOL * max(1, size)
        out[~ok] = 0.0
        valid &= ok
        normalised.append(out)
    out_x, out_y = normalised
    out_x[~valid] = 0.0
    out_y[~valid] = 0.0
    rows = out_y @ a.T  # (K, m): A y per candidate
    columns = out_x @ b  # (K, n): B^T x per candidate
    values = np.stack([(rows * out_x).sum(axis=1), (columns * out_y).sum(axis=1)], axis=1)
    regrets = np.stack(
        [
            ((rows.max(axis=1)[:, None] - rows) * out_x).sum(axis=1),
            ((columns.max(axis=1)[:, None] - columns) * out_y).sum(axis=1),
        ],
        axis=1,
    )
    gaps = np.where(valid, np.maximum(0.0, regrets.max(axis=1)), np.inf)
    values[~valid] = 0.0
    verdict = np.where(valid & (gaps <= bound), KEPT, REJECTED).astype(np.int8)
    if deduplicate:
        kept: list[int] = []
        for k in np.flatnonzero(verdict == KEPT).tolist():
            if any(
                np.max(np.abs(out_x[k] - out_x[p])) <= same_tol
                and np.max(np.abs(out_y[k] - out_y[p])) <= same_tol
                for p in kept
            ):
                verdict[k] = DUPLICATE
            else:
                kept.append(k)
    return out_x, out_y, values, gaps, verdict, bound, unit
