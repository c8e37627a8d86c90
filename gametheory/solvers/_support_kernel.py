"""The compiled pass of support enumeration: every support pair solved and checked in one call.

:func:`enumerate_supports` walks the support pairs ``(S, T)`` of equal size ``k`` in the order
of ``support_enumeration`` (by ``k``, then ``S`` and ``T`` lexicographically) and, per pair,
does what ``support_enumeration._strategy_checks`` does in batched numpy, with the same
floating-point operations in the same order (so the two make the same decision on every pair):

1. solve the indifference system ``A[S, T] y_T = v 1, 1^T y_T = 1`` by Gaussian elimination
   with partial pivoting, ``v`` eliminated first (a pivot at most :data:`SINGULAR_PIVOT` in
   absolute value, for payoffs in ``[1, 2]``, makes the system singular);
2. keep ``y`` if ``y >= -tol`` and ``A y <= v + tol``; for ``k > 1`` only then solve the row
   player's system ``B[S, T]^T x_S = u 1, 1^T x_S = 1`` and check ``x`` the same way against
   ``B^T x``;
3. count each qualifying strategy's pure best responses (``>= value - tol``): more than its
   support size is a witness of degeneracy; the first witness of the smallest ``k`` that has
   one is returned (a row strategy before a column strategy of the same ``k``).

Nothing is allocated per pair, and a pair whose ``y`` has a negative entry is dropped before
any best-response product. The surviving pairs ``(x, y)`` are returned for the verification
gate, which recomputes their Nash gaps on the game's own payoffs. The kernels are compiled by
:func:`gametheory._jit.njit` and cached on disk under its policy.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gametheory._jit import njit as _jit
from gametheory.solvers._kernels import positive_into

__all__ = ["SINGULAR_PIVOT", "enumerate_supports"]

#: A pivot of the indifference system at most this in absolute value (its entries are
#: differences of payoffs in ``[1, 2]``, and ones) means it is singular to working precision:
#: an exactly singular system rounded by the rescaling keeps a pivot of about ``1e-16``.
SINGULAR_PIVOT: float = 1e-13


@_jit
def _next_combination(indices: Any, size: int) -> int:
    """Advance ``indices`` to the next ``k``-subset of ``0..size-1`` in lexicographic order;
    return the first position that changed, or -1 after the last subset."""
    k = indices.shape[0]
    i = k - 1
    while i >= 0 and indices[i] == size - k + i:
        i -= 1
    if i < 0:
        return -1
    indices[i] += 1
    for j in range(i + 1, k):
        indices[j] = indices[j - 1] + 1
    return i


@_jit
def _pivot(work: Any, t: int, k: int) -> tuple[int, float]:
    """Partial pivoting on column ``t`` of rows ``t .. k-1``: the first row of largest
    ``|work[r, t]|`` and that magnitude."""
    best = abs(work[t, t])
    row = t
    for r in range(t + 1, k):
        if abs(work[r, t]) > best:
            best = abs(work[r, t])
            row = r
    return row, best


@_jit
def _factor_prefix(
    differences: Any, columns: Any, work: Any, swaps: Any, pivot_tol: float
) -> bool:
    """Eliminate the first ``k - 1`` columns of ``[differences[:, columns]; 1^T]`` (``k`` rows)
    with partial pivoting, in place in ``work`` ``(k, k)``: its column ``k - 1`` holds the
    transformed right-hand side ``e_{k-1}``, ``swaps`` the pivot rows and the entries below the
    diagonal the multipliers. False if a pivot vanishes (every extension is then singular).

    Partial pivoting chooses each pivot from its own column only, so these steps are those of
    the full ``k x k`` elimination for every last column that follows the prefix.
    """
    k = work.shape[0]
    for r in range(k - 1):
        for c in range(k - 1):
            work[r, c] = differences[r, columns[c]]
        work[r, k - 1] = 0.0
    for c in range(k - 1):
        work[k - 1, c] = 1.0
    work[k - 1, k - 1] = 1.0
    for t in range(k - 1):
        row, best = _pivot(work, t, k)
        if not best > pivot_tol:
            return False
        swaps[t] = row
        if row != t:  # the multipliers of earlier steps stay where they were computed
            for c in range(t, k):
                work[t, c], work[row, c] = work[row, c], work[t, c]
        inverse = 1.0 / work[t, t]
        for r in range(t + 1, k):
            factor = work[r, t] * inverse
            work[r, t] = factor
            if factor != 0.0:
                for c in range(t + 1, k):
                    work[r, c] -= factor * work[t, c]
    return True


@_jit
def _solve_last(
    differences: Any,
    first_row: Any,
    columns: Any,
    work: Any,
    swaps: Any,
    last: Any,
    z: Any,
    pivot_tol: float,
) -> float:
    """Finish the system of :func:`_factor_prefix` for the last column ``columns[k - 1]``.

    The prefix's row operations are applied to the new column, its pivot checked, and the
    triangular system solved into ``z``; returns ``v = first_row[columns] z`` (nan: singular).
    """
    k = work.shape[0]
    j = columns[k - 1]
    for r in range(k - 1):
        last[r] = differences[r, j]
    last[k - 1] = 1.0
    for t in range(k - 1):
        row = swaps[t]
        if row != t:
            last[t], last[row] = last[row], last[t]
        pivot_value = last[t]
        for r in range(t + 1, k):
            last[r] -= work[r, t] * pivot_value
    if not abs(last[k - 1]) > pivot_tol:
        return np.nan
    z[k - 1] = work[k - 1, k - 1] / last[k - 1]
    for t in range(k - 2, -1, -1):  # the order of _solve_indifference: the last column last
        total = work[t, k - 1]
        for c in range(t + 1, k - 1):
            total -= work[t, c] * z[c]
        total -= last[t] * z[k - 1]
        z[t] = total / work[t, t]
    value = 0.0
    for c in range(k):
        value += first_row[columns[c]] * z[c]
    return value


@_jit
def _solve_indifference(
    payoff: Any, own: Any, other: Any, work: Any, z: Any, pivot_tol: float
) -> float:
    """Solve ``payoff[own, other] z = v 1, sum z = 1`` into ``z``; return ``v`` (nan: singular).

    ``v`` is eliminated first: the equations ``(payoff[own[r]] - payoff[own[0]]) z = 0`` for
    ``r >= 1`` and ``sum z = 1`` form a ``k x k`` system, regular exactly when the bordered
    ``(k + 1) x (k + 1)`` one is (its determinant is minus theirs), solved by Gaussian
    elimination with partial pivoting; then ``v = payoff[own[0]] z``. ``work`` is a
    ``(k, k + 1)`` scratch array.
    """
    k = own.shape[0]
    first = own[0]
    for r in range(k - 1):
        row = own[r + 1]
        for c in range(k):
            work[r, c] = payoff[row, other[c]] - payoff[first, other[c]]
        work[r, k] = 0.0
    for c in range(k):
        work[k - 1, c] = 1.0
    work[k - 1, k] = 1.0
    for t in range(k):
        row, best = _pivot(work, t, k)
        if not best > pivot_tol:
            return np.nan
        if row != t:
            for c in range(t, k + 1):
                work[t, c], work[row, c] = work[row, c], work[t, c]
        inverse = 1.0 / work[t, t]
        for r in range(t + 1, k):
            factor = work[r, t] * inverse
            if factor != 0.0:
                for c in range(t + 1, k + 1):
                    work[r, c] -= factor * work[t, c]
    value = 0.0
    for t in range(k - 1, -1, -1):
        total = work[t, k]
        for c in range(t + 1, k):
            total -= work[t, c] * z[c]
        z[t] = total / work[t, t]
    for c in range(k):
        value += payoff[first, other[c]] * z[c]
    return value


@_jit
def _check(
    payoff: Any, other: Any, z: Any, value: float, values: Any, full: Any, tol: float
) -> int:
    """Best responses of the strategy ``z`` on ``other`` (into ``full``), or -1 if infeasible.

    Feasible: ``z >= -tol`` and no action pays more than ``value + tol``. Returns the number of
    actions paying at least ``value - tol`` (the pure best responses) when feasible.
    """
    k = other.shape[0]
    if not np.isfinite(value):
        return -1
    for c in range(k):
        if not z[c] >= -tol:  # false for nan too
            return -1
    for j in range(full.shape[0]):
        full[j] = 0.0
    for c in range(k):
        full[other[c]] = z[c]
    responses = 0
    for i in range(payoff.shape[0]):
        total = 0.0
        for c in range(k):
            total += payoff[i, other[c]] * z[c]
        if not total <= value + tol:
            return -1
        values[i] = total
        if total >= value - tol:
            responses += 1
    return responses


@_jit
def _support_size(z: Any, tol: float) -> int:
    count = 0
    for c in range(z.shape[0]):
        if z[c] > tol:
            count += 1
    return count


@_jit
def enumerate_supports(game_a: Any, game_b: Any, tol: float, pivot_tol: float) -> Any:
    """All support pairs of the game ``(game_a, game_b)`` passing the checks.

    The payoffs are first moved into ``[1, 2]`` (``_kernels.positive_into``, the operations of
    ``positive_bimatrix``), where ``tol`` applies. Returns ``(xs, ys, count, cause,
    cause_strategy)``: the first ``count`` rows of ``xs`` ``(C, m)`` and ``ys`` ``(C, n)`` are
    the candidates; ``cause`` is 0 (no witness of degeneracy), 1 (the row strategy
    ``cause_strategy[:m]`` is one) or 2 (the column strategy ``cause_strategy[:n]``).
    """
    m, n = game_a.shape
    a = np.empty((m, n))
    b = np.empty((m, n))
    positive_into(game_a, game_b, a, b)
    bt = np.ascontiguousarray(b.T)
    capacity = 16
    xs = np.zeros((capacity, m))
    ys = np.zeros((capacity, n))
    count = 0
    cause = 0
    cause_strategy = np.zeros(max(m, n))
    x_full = np.zeros(m)
    y_full = np.zeros(n)
    row_values = np.empty(m)
    column_values = np.empty(n)
    for k in range(1, min(m, n) + 1):
        work = np.empty((k, k + 1))
        prefix = np.empty((k, k))
        swaps = np.empty(max(k - 1, 1), dtype=np.int64)
        last = np.empty(k)
        differences = np.empty((max(k - 1, 1), n))
        rows = np.arange(k)
        y = np.empty(k)
        x = np.empty(k)
        row_witness = False
        column_witness = False
        row_strategy = np.zeros(m)
        column_strategy = np.zeros(n)
        more_rows = True
        while more_rows:
            # The row player's indifference between rows[0] and each other row of the support,
            # shared by every column support.
            for r in range(k - 1):
                for j in range(n):
                    differences[r, j] = a[rows[r + 1], j] - a[rows[0], j]
            columns = np.arange(k)
            changed = 0
            prefix_ok = True
            while changed >= 0:
                if changed < max(k - 1, 1):  # a new prefix (k = 1: an empty one)
                    prefix_ok = _factor_prefix(differences, columns, prefix, swaps, pivot_tol)
                v = np.nan
                if prefix_ok:
                    v = _solve_last(
                        differences, a[rows[0]], columns, prefix, swaps, last, y, pivot_tol
                    )
                y_responses = _check(a, columns, y, v, row_values, y_full, tol)
                y_ok = y_responses >= 0
                if y_ok and cause == 0 and not column_witness:
                    if y_responses > _support_size(y, tol):
                        column_witness = True
                        column_strategy[:] = y_full
                if y_ok or k == 1:
                    u = _solve_indifference(bt, columns, rows, work, x, pivot_tol)
                    x_responses = _check(bt, rows, x, u, column_values, x_full, tol)
                    if x_responses >= 0:
                        if cause == 0 and not row_witness:
                            if x_responses > _support_size(x, tol):
                                row_witness = True
                                row_strategy[:] = x_full
                        if y_ok:
                            if count == capacity:
                                capacity *= 2
                                grown_x = np.zeros((capacity, m))
                                grown_y = np.zeros((capacity, n))
                                grown_x[:count] = xs[:count]
                                grown_y[:count] = ys[:count]
                                xs = grown_x
                                ys = grown_y
                            xs[count] = x_full
                            ys[count] = y_full
                            count += 1
                changed = _next_combination(columns, n)
            more_rows = _next_combination(rows, m) >= 0
        if cause == 0:
            if row_witness:
                cause = 1
                cause_strategy[:m] = row_strategy
            elif column_witness:
                cause = 2
                cause_strategy[:n] = column_strategy
    return xs, ys, count, cause, cause_strategy
