"""Compiled kernels of vertex enumeration's complement step (numba): regular blocks and their
solutions.

For each vertex ``x`` of ``P`` with exactly ``m`` labels, its support's rows and its best
responses' columns give a square block of ``A``; when the block is regular (1-norm condition
number at most ``1 / tol``, from an LU factorisation with complete pivoting) its solution of
``block @ y = 1`` is the unique point of ``Q`` carrying the labels ``x`` lacks.
:func:`solve_regular_blocks` decides regularity and solves for a stack of blocks (the same
decision as ``numpy.linalg.cond(blocks, 1)``); :func:`complements_by_solving` forms the blocks
itself and checks the solutions lie in ``Q``, in one pass over the vertices. The numpy twins
are ``vertex_enumeration._solve_regular`` and ``_complements_by_solving`` with
``compiled=False``, which the tests compare with these.

The kernels are compiled by :func:`gametheory._jit.njit` on first use and cached on disk.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gametheory._jit import njit as _jit

__all__ = ["complements_by_solving", "solve_regular_blocks"]


@_jit
def _solve_regular(
    block: Any, tol: float, lu: Any, row_of: Any, column_of: Any, work: Any, solution: Any
) -> bool:
    """Solve ``block @ y = 1`` into ``solution`` if ``block`` ``(k, k)`` is regular.

    Regular: 1-norm condition number ``||M||_1 ||M^-1||_1`` at most ``1 / tol``. ``M^-1`` is
    formed column by column from an LU factorisation with complete pivoting, so a
    rank-deficient block (a zero Schur complement, or pivots so small that the inverse
    overflows) is never regular. ``lu``, ``row_of``, ``column_of`` and ``work`` are scratch
    arrays of at least ``k x k``, ``k``, ``k`` and ``k`` entries.
    """
    k = block.shape[0]
    norm = 0.0
    for j in range(k):
        total = 0.0
        for i in range(k):
            total += abs(block[i, j])
        norm = max(norm, total)
    for i in range(k):
        row_of[i] = i
        column_of[i] = i
        for j in range(k):
            lu[i, j] = block[i, j]
    for t in range(k):
        best = -1.0
        pivot_row = t
        pivot_column = t
        for i in range(t, k):
            for j in range(t, k):
                if abs(lu[i, j]) > best:
                    best = abs(lu[i, j])
                    pivot_row = i
                    pivot_column = j
        if not best > 0.0:  # the Schur complement vanishes: rank t < k
            return False
        for j in range(k):
            lu[t, j], lu[pivot_row, j] = lu[pivot_row, j], lu[t, j]
        row_of[t], row_of[pivot_row] = row_of[pivot_row], row_of[t]
        for i in range(k):
            lu[i, t], lu[i, pivot_column] = lu[i, pivot_column], lu[i, t]
        column_of[t], column_of[pivot_column] = column_of[pivot_column], column_of[t]
        for i in range(t + 1, k):
            factor = lu[i, t] / lu[t, t]
            lu[i, t] = factor
            for j in range(t + 1, k):
                lu[i, j] -= factor * lu[t, j]
    # Column c of M^-1 (up to the column order), then the solution itself (c == k).
    inverse_norm = 0.0
    for c in range(k + 1):
        for i in range(k):
            work[i] = 1.0 if c == k or row_of[i] == c else 0.0
        for i in range(k):
            for j in range(i):
                work[i] -= lu[i, j] * work[j]
        for i in range(k - 1, -1, -1):
            for j in range(i + 1, k):
                work[i] -= lu[i, j] * work[j]
            work[i] /= lu[i, i]
        if c < k:
            total = 0.0
            for i in range(k):
                total += abs(work[i])
            inverse_norm = max(inverse_norm, total)
        elif norm * inverse_norm * tol <= 1.0:  # false for inf and nan too
            for i in range(k):
                solution[column_of[i]] = work[i]
            return True
    return False


@_jit
def solve_regular_blocks(blocks: Any, tol: float) -> Any:
    """Solve ``block @ y = 1`` for each regular ``k x k`` block of ``blocks`` ``(V, k, k)``.

    Returns the solutions ``(V, k)`` (zero for irregular blocks) and the regularity flags
    ``(V,)`` (see :func:`_solve_regular`); ``numpy.linalg.cond(blocks, 1)`` decides the same.
    """
    count = blocks.shape[0]
    k = blocks.shape[1]
    solutions = np.zeros((count, k))
    regular = np.zeros(count, dtype=np.bool_)
    lu = np.empty((k, k))
    row_of = np.empty(k, dtype=np.int64)
    column_of = np.empty(k, dtype=np.int64)
    work = np.empty(k)
    solution = np.empty(k)
    for b in range(count):
        if _solve_regular(blocks[b], tol, lu, row_of, column_of, work, solution):
            regular[b] = True
            solutions[b] = solution
    return solutions, regular


@_jit
def complements_by_solving(a: Any, missing: Any, tol: float, feasibility_tol: float) -> Any:
    """``vertex_enumeration._complements_by_solving`` in one compiled pass.

    For each row of ``missing`` ``(V, m + n)`` (the labels a vertex ``x`` of ``P`` with exactly
    ``m`` labels lacks), the ``k`` tight rows (the support of ``x``) and the ``k`` free columns
    (its best responses) give the block ``A[rows, columns]``; when it is regular
    (:func:`_solve_regular`) its solution ``y`` of ``block @ y = 1`` is the unique point of
    ``Q`` carrying the missing labels, and it is kept if it lies in ``Q``
    (``y >= -feasibility_tol``, ``A y <= 1 + feasibility_tol``). Returns ``y`` ``(V, n)``,
    whether it lies in ``Q`` and whether its block was singular.
    """
    count = missing.shape[0]
    m, n = a.shape
    y = np.zeros((count, n))
    inside = np.zeros(count, dtype=np.bool_)
    singular = np.zeros(count, dtype=np.bool_)
    size = min(m, n)
    rows = np.empty(m, dtype=np.int64)
    columns = np.empty(n, dtype=np.int64)
    block = np.empty((size, size))
    lu = np.empty((size, size))
    row_of = np.empty(size, dtype=np.int64)
    column_of = np.empty(size, dtype=np.int64)
    work = np.empty(size)
    solution = np.empty(size)
    for v in range(count):
        k = 0
        for i in range(m):
            if missing[v, i]:
                rows[k] = i
                k += 1
        free = 0
        for j in range(n):
            if not missing[v, m + j]:
                columns[free] = j
                free += 1
        if free != k or k == 0 or k > size:
            singular[v] = True
            continue
        for r in range(k):
            for c in range(k):
                block[r, c] = a[rows[r], columns[c]]
        if not _solve_regular(
            block[:k, :k], tol, lu, row_of, column_of, work, solution
        ):
            singular[v] = True
            continue
        feasible = True
        for c in range(k):
            y[v, columns[c]] = solution[c]
            if not solution[c] >= -feasibility_tol:
                feasible = False
        if feasible:
            for i in range(m):
                total = 0.0
                for c in range(k):
                    total += a[i, columns[c]] * solution[c]
                if not total <= 1.0 + feasibility_tol:
                    feasible = False
                    break
        inside[v] = feasible
    return y, inside, singular
