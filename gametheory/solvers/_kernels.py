"""Compiled pivoting kernels (numba) for vertex enumeration and Lemke-Howson.

The solvers also keep numpy implementations, which compute the same pivots in batched array
operations (slower by a factor of 5 to 50 on the benchmark games); the tests compare the two.
The kernels are compiled on first use and cached on disk (:func:`gametheory._jit.njit`), so the
compile cost (about 10 to 30 seconds for all kernels on a busy two-core machine) is paid once
per checkout; later processes load them in about a second. The simplex of the minimax LP lives
in :mod:`gametheory.solvers._dense_simplex`, the block solves of vertex enumeration in
:mod:`gametheory.solvers._vertex_kernels`. :func:`lemke_howson_solve` is a whole Lemke-Howson
solve in one call (payoffs moved into ``[1, 2]`` by :func:`positive_into`, the tableaux, the
path and the normalised end point), so a solve crosses into compiled code once.

All kernels work on dense tableaux whose last column is the right-hand side and use the
lexicographic ratio test with the columns of the initial slack basis as the tie-breaking
perturbation (see ``_pivot``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gametheory._jit import njit as _jit

__all__ = [
    "expand_compact",
    "hash_slot",
    "lemke_howson_path",
    "lemke_howson_solve",
    "positive_into",
    "rehashed",
]


@_jit
def _min_ratio(tableau: Any, n_rows: int, column: int, tol: float) -> tuple[int, float, int]:
    """The minimum-ratio scan of both lexicographic rules: the first row attaining the minimum
    ratio of the right-hand side to ``column`` over rows ``0..n_rows-1`` (entries above
    ``tol``), that ratio, and how many rows attain it within the tolerance (-1, 0.0, 0 if none).
    """
    best_row = -1
    best = 0.0
    ties = 0
    last = tableau.shape[1] - 1
    for i in range(n_rows):
        entry = tableau[i, column]
        if entry > tol:
            ratio = tableau[i, last] / entry
            if best_row < 0 or ratio < best - tol * (1.0 + abs(best)):
                best_row = i
                best = ratio
                ties = 1
            elif ratio <= best + tol * (1.0 + abs(best)):
                ties += 1
    return best_row, best, ties


@_jit
def _lex_row(tableau: Any, n_rows: int, column: int, tie_start: int, tie_stop: int) -> int:
    """Leaving row of ``column`` by the lexicographic ratio test over rows ``0..n_rows-1``."""
    tol = 1e-11
    last = tableau.shape[1] - 1
    best_row, best, ties = _min_ratio(tableau, n_rows, column, tol)
    if ties <= 1:
        return best_row
    # Lexicographic tie-break among the rows attaining the minimum ratio.
    chosen = -1
    for i in range(n_rows):
        entry = tableau[i, column]
        if entry <= tol:
            continue
        ratio = tableau[i, last] / entry
        if ratio > best + tol * (1.0 + abs(best)):
            continue
        if chosen < 0:
            chosen = i
            continue
        for j in range(tie_start, tie_stop):
            mine = tableau[i, j] / entry
            theirs = tableau[chosen, j] / tableau[chosen, column]
            if mine < theirs - tol * (1.0 + abs(theirs)):
                chosen = i
                break
            if mine > theirs + tol * (1.0 + abs(theirs)):
                break
    return chosen


@_jit
def _pivot(tableau: Any, n_rows_total: int, row: int, column: int) -> None:
    width = tableau.shape[1]
    inverse = 1.0 / tableau[row, column]
    for j in range(width):
        tableau[row, j] *= inverse
    for i in range(n_rows_total):
        if i == row:
            continue
        factor = tableau[i, column]
        if factor != 0.0:
            for j in range(width):
                tableau[i, j] -= factor * tableau[row, j]


@_jit
def hash_slot(table: Any, key: int) -> int:
    """Slot of ``key`` in the open-addressing table (-1 marks an empty slot)."""
    mask = table.shape[0] - 1
    # Fold the high bits down (shifts and xors only: no integer overflow in either mode); the
    # same hash is inlined in expand_compact.
    slot = (key ^ (key >> 7) ^ (key >> 19) ^ (key >> 37)) & mask
    while table[slot] != -1 and table[slot] != key:
        slot = (slot + 1) & mask
    return slot


@_jit
def _lex_row_compact(tableau: Any, basis: Any, nonbasic: Any, column: int) -> int:
    """Leaving row for entering position ``column`` of a compact tableau (lexicographic rule).

    The compact tableau ``[B^-1 A_N | B^-1 1]`` has one column per nonbasic variable; the
    column of a basic variable would be a unit vector. The tie-breaking columns are those of
    the slack variables ``d..d+r-1`` (``B^-1``), read from ``tableau`` or as unit vectors.
    """
    tol = 1e-11
    r = tableau.shape[0]
    d = tableau.shape[1] - 1
    best_row, best, ties = _min_ratio(tableau, r, column, tol)
    if ties <= 1:
        return best_row
    candidates = np.empty(ties, dtype=np.int64)
    count = 0
    for i in range(r):
        entry = tableau[i, column]
        if entry > tol and tableau[i, d] / entry <= best + tol * (1.0 + abs(best)):
            candidates[count] = i
            count += 1
    values = np.empty(count)
    for slack in range(d, d + r):
        if count == 1:
            break
        position = -1
        for c in range(d):
            if nonbasic[c] == slack:
                position = c
        for k in range(count):
            i = candidates[k]
            if position >= 0:
                values[k] = tableau[i, position] / tableau[i, column]
            else:
                values[k] = (1.0 if basis[i] == slack else 0.0) / tableau[i, column]
        low = values[:count].min()
        kept = 0
        for k in range(count):
            if values[k] <= low + tol * (1.0 + abs(low)):
                candidates[kept] = candidates[k]
                values[kept] = values[k]
                kept += 1
        count = kept
    return candidates[0]


@_jit
def expand_compact(
    tableaux: Any,
    bases: Any,
    nonbasics: Any,
    keys: Any,
    start: int,
    stop: int,
    seen: Any,
    out: Any,
    out_bases: Any,
    out_nonbasics: Any,
    out_keys: Any,
    count: int,
) -> Any:
    """Expand nodes ``start..stop-1`` of a breadth-first layer of the lexicographic basis graph
    of ``{z >= 0 : M z <= 1}``, in compact tableaux ``(K, r, d + 1)``.

    ``bases`` ``(K, r)`` and ``nonbasics`` ``(K, d)`` list the variables (``z`` are ``0..d-1``,
    slacks ``d..d+r-1``); ``keys`` are the bit sets of the bases; ``seen`` is an
    open-addressing set of keys (``-1`` empty) with room for every new key. The unseen
    neighbours are appended to the ``out*`` arrays from position ``count``; the expansion
    stops before a node whose ``d`` possible neighbours might not fit. Returns the new count
    and the next node to expand.
    """
    r = tableaux.shape[1]
    width = tableaux.shape[2]
    d = width - 1
    capacity = out.shape[0]
    mask = seen.shape[0] - 1
    tol = 1e-11
    for k in range(start, stop):
        if count + d > capacity:
            return count, k
        for column in range(d):
            # Ordinary ratio test inline; the lexicographic rule only when it ties.
            row = -1
            best = 0.0
            ties = 0
            for i in range(r):
                entry = tableaux[k, i, column]
                if entry > tol:
                    ratio = tableaux[k, i, d] / entry
                    if row < 0 or ratio < best - tol * (1.0 + best):
                        row = i
                        best = ratio
                        ties = 1
                    elif ratio <= best + tol * (1.0 + best):
                        ties += 1
            if row < 0:
                continue
            if ties > 1:
                row = _lex_row_compact(tableaux[k], bases[k], nonbasics[k], column)
            entering = nonbasics[k, column]
            leaving = bases[k, row]
            key = keys[k] ^ (np.int64(1) << leaving) ^ (np.int64(1) << entering)
            slot = (key ^ (key >> 7) ^ (key >> 19) ^ (key >> 37)) & mask
            while seen[slot] != -1 and seen[slot] != key:
                slot = (slot + 1) & mask
            if seen[slot] == key:
                continue
            seen[slot] = key
            # The exchange step: the entering and leaving variables swap roles.
            inverse = 1.0 / tableaux[k, row, column]
            for i in range(r):
                if i == row:
                    continue
                factor = tableaux[k, i, column] * inverse
                for j in range(width):
                    out[count, i, j] = tableaux[k, i, j] - factor * tableaux[k, row, j]
                out[count, i, column] = -factor
            for j in range(width):
                out[count, row, j] = tableaux[k, row, j] * inverse
            out[count, row, column] = inverse
            for i in range(r):
                out_bases[count, i] = bases[k, i]
            out_bases[count, row] = entering
            for j in range(d):
                out_nonbasics[count, j] = nonbasics[k, j]
            out_nonbasics[count, column] = leaving
            out_keys[count] = key
            count += 1
    return count, stop


@_jit
def rehashed(table: Any, size: int) -> Any:
    """The keys of ``table`` in a new open-addressing table of ``size`` (a power of two)."""
    bigger = np.full(size, -1, dtype=np.int64)
    for key in table:
        if key != -1:
            bigger[hash_slot(bigger, key)] = key
    return bigger


@_jit
def positive_into(a: Any, b: Any, shifted_a: Any, shifted_b: Any) -> None:
    """``_bimatrix.positive_bimatrix`` into preallocated arrays: ``A, B`` moved into ``[1, 2]``
    by a common scale (the same floating-point operations, so the same matrices)."""
    m, n = a.shape
    a_low = a[0, 0]
    a_high = a[0, 0]
    b_low = b[0, 0]
    b_high = b[0, 0]
    for i in range(m):
        for j in range(n):
            a_low = min(a_low, a[i, j])
            a_high = max(a_high, a[i, j])
            b_low = min(b_low, b[i, j])
            b_high = max(b_high, b[i, j])
    span = max(a_high - a_low, b_high - b_low)
    scale = 1.0 / span if span > 0.0 else 1.0
    for i in range(m):
        for j in range(n):
            shifted_a[i, j] = (a[i, j] - a_low) * scale + 1.0
            shifted_b[i, j] = (b[i, j] - b_low) * scale + 1.0


@_jit
def lemke_howson_solve(a: Any, b: Any, initial_label: int, max_pivots: int) -> Any:
    """The whole Lemke-Howson solve of the game ``(a, b)`` (any finite payoffs) in one call.

    Moves the payoffs into ``[1, 2]``, builds the tableaux of ``lemke_howson._tableaux``, runs
    :func:`lemke_howson_path` and reads the normalised strategies off the final bases. Returns
    ``(x, y, pivots)``; ``pivots`` is ``-1`` for an unbounded ray, ``-2`` at the pivot limit and
    ``-3`` when the end point has a zero strategy (numerical failure).
    """
    m, n = a.shape
    shifted_a = np.empty((m, n))
    shifted_b = np.empty((m, n))
    positive_into(a, b, shifted_a, shifted_b)
    width = m + n + 1
    row_tableau = np.zeros((n, width))
    column_tableau = np.zeros((m, width))
    for j in range(n):
        for i in range(m):
            row_tableau[j, i] = shifted_b[i, j]
        row_tableau[j, m + j] = 1.0
        row_tableau[j, width - 1] = 1.0
    for i in range(m):
        column_tableau[i, i] = 1.0
        for j in range(n):
            column_tableau[i, m + j] = shifted_a[i, j]
        column_tableau[i, width - 1] = 1.0
    row_basis, column_basis, pivots = lemke_howson_path(
        row_tableau, column_tableau, initial_label, max_pivots
    )
    x = np.zeros(m)
    y = np.zeros(n)
    if pivots < 0:
        return x, y, pivots
    for r in range(n):
        if row_basis[r] < m:
            x[row_basis[r]] = max(row_tableau[r, width - 1], 0.0)
    for r in range(m):
        if column_basis[r] >= m:
            y[column_basis[r] - m] = max(column_tableau[r, width - 1], 0.0)
    x_total = x.sum()
    y_total = y.sum()
    if not (x_total > 0.0 and y_total > 0.0):
        return x, y, -3
    for i in range(m):
        x[i] /= x_total
    for j in range(n):
        y[j] /= y_total
    return x, y, pivots


@_jit
def lemke_howson_path(
    row_tableau: Any,
    column_tableau: Any,
    initial_label: int,
    max_pivots: int,
) -> Any:
    """Run the Lemke-Howson path on the two tableaux in place; return the bases and pivots.

    ``row_tableau`` is ``[B^T | I | 1]`` over variables ``x`` (labels ``0..m-1``) then slacks
    ``s`` (labels ``m..m+n-1``); ``column_tableau`` is ``[I | A | 1]`` over slacks ``r``
    (labels ``0..m-1``) then ``y`` (labels ``m..m+n-1``). Variables are numbered by label, so
    the complement of a leaving variable in one tableau is the entering one in the other.
    """
    n = row_tableau.shape[0]
    m = column_tableau.shape[0]
    total = m + n
    row_basis = np.empty(n, dtype=np.int64)
    for j in range(n):
        row_basis[j] = m + j
    column_basis = np.empty(m, dtype=np.int64)
    for i in range(m):
        column_basis[i] = i
    entering = initial_label
    pivots = 0
    # Label k < m is x_k in the row tableau; label m + j is y_j in the column tableau.
    in_row = initial_label < m
    while pivots < max_pivots:
        if in_row:
            row = _lex_row(row_tableau, n, entering, m, total)
            if row < 0:
                return row_basis, column_basis, -1
            _pivot(row_tableau, n, row, entering)
            leaving = row_basis[row]
            row_basis[row] = entering
        else:
            row = _lex_row(column_tableau, m, entering, 0, m)
            if row < 0:
                return row_basis, column_basis, -1
            _pivot(column_tableau, m, row, entering)
            leaving = column_basis[row]
            column_basis[row] = entering
        pivots += 1
        if leaving == initial_label:
            return row_basis, column_basis, pivots
        entering = leaving
        in_row = not in_row
    return row_basis, column_basis, -2
