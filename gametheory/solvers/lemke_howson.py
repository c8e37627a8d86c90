"""One Nash equilibrium of a two-player game by the Lemke-Howson algorithm.

Lemke & Howson (1964, "Equilibrium points of bimatrix games") follow a path of almost
completely labelled pairs of points of the best-response polytopes
``P = {x >= 0 : B^T x <= 1}`` and ``Q = {y >= 0 : A y <= 1}`` (payoffs made positive), from the
artificial equilibrium ``(0, 0)`` to an equilibrium. Labels ``0..m-1`` are the row player's
actions and ``m..m+n-1`` the column player's; ``x_i = 0`` or ``(A y)_i = 1`` carry label ``i``,
``(B^T x)_j = 1`` or ``y_j = 0`` carry label ``m + j``. Following von Stengel (2007,
"Equilibrium computation for two-player games", on the Lemke-Howson algorithm), as
complementary pivoting:

1. drop the ``initial_label`` ``k``: its variable (``x_k`` if ``k < m``, else ``y_{k-m}``)
   enters the basis of its tableau;
2. the leaving variable is chosen by the lexicographic minimum-ratio test; its label is now
   duplicated, so its complement (the variable of the other tableau with the same label)
   enters the other tableau;
3. repeat until the leaving variable has label ``k``: the pair is completely labelled and,
   normalised, it is a Nash equilibrium, re-verified before it is returned.

The lexicographic rule makes the path well defined on degenerate games as well (it follows the
path of a perturbed nondegenerate game), so it never cycles. The number of pivots is usually
small on random games but exponential in the worst case (Savani & von Stengel 2006); pivots
beyond ``max_pivots`` give status ``ITERATION_LIMIT``. The whole solve (payoffs moved into
``[1, 2]``, tableaux, pivots, end point) is one compiled call (``_kernels.lemke_howson_solve``)
and the answer is verified by the compiled two-player gate
(:func:`~gametheory.results.verify_bimatrix`); ``_run(..., compiled=False)`` is its numpy
twin, which the tests compare with it.

Examples
--------
>>> from gametheory.game import NormalFormGame
>>> bos = NormalFormGame.from_bimatrix([[2, 0], [0, 1]], [[1, 0], [0, 2]])
>>> lemke_howson(bos, initial_label=0).equilibrium.support()
((0,), (0,))
>>> len(lemke_howson_all(bos).equilibria)
2
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gametheory.errors import GameTheoryError
from gametheory.game import FloatArray, NormalFormGame
from gametheory.results import NashResult, Status, bimatrix_result, verify_bimatrix
from gametheory.solvers import _kernels
from gametheory.solvers._bimatrix import bimatrix, positive_matrices
from gametheory.solvers._pivot import lex_min_ratio_row, pivot

__all__ = ["InvalidLabelError", "lemke_howson", "lemke_howson_all"]

_METHOD = "lemke-howson"


class InvalidLabelError(GameTheoryError, ValueError):
    """An ``initial_label`` that is not one of the game's ``m + n`` labels."""


def _tableaux(a: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``[B^T | I | 1]`` over ``(x, s)`` and ``[I | A | 1]`` over ``(r, y)``, by label order."""
    m, n = a.shape
    row = np.zeros((n, m + n + 1))
    row[:, :m] = b.T
    row[:, m : m + n] = np.eye(n)
    row[:, -1] = 1.0
    column = np.zeros((m, m + n + 1))
    column[:, :m] = np.eye(m)
    column[:, m : m + n] = a
    column[:, -1] = 1.0
    return row, column


def _path_numpy(
    row_tableau: FloatArray, column_tableau: FloatArray, label: int, max_pivots: int
) -> tuple[NDArray[np.int64], NDArray[np.int64], int]:
    n, m = row_tableau.shape[0], column_tableau.shape[0]
    row_basis = np.arange(m, m + n, dtype=np.int64)
    column_basis = np.arange(m, dtype=np.int64)
    row_ties, column_ties = np.arange(m, m + n), np.arange(m)
    entering, in_row = label, label < m
    for pivots in range(1, max_pivots + 1):
        tableau, basis = (row_tableau, row_basis) if in_row else (column_tableau, column_basis)
        leaving_row = lex_min_ratio_row(tableau, entering, row_ties if in_row else column_ties)
        if leaving_row < 0:
            return row_basis, column_basis, -1
        pivot(tableau, leaving_row, entering)
        leaving = int(basis[leaving_row])
        basis[leaving_row] = entering
        if leaving == label:
            return row_basis, column_basis, pivots
        entering, in_row = leaving, not in_row
    return row_basis, column_basis, -2


def _run(
    a: FloatArray, b: FloatArray, label: int, max_pivots: int, *, compiled: bool = True
) -> tuple[tuple[FloatArray, FloatArray] | None, int]:
    """The normalised equilibrium reached from ``label`` (or ``None``) and the pivot count.

    ``a`` and ``b`` are the game's own payoffs (any finite values); they are moved into
    ``[1, 2]`` here, inside the one compiled call ``_kernels.lemke_howson_solve``
    (``compiled=False``: the numpy twin, for the tests). The count is ``-1`` for an unbounded
    ray, ``-2`` at the pivot limit, ``-3`` for a zero strategy at the end.
    """
    if compiled:
        x, y, pivots = _kernels.lemke_howson_solve(a, b, label, max_pivots)
        return (None if pivots < 0 else (x, y)), int(pivots)
    m, n = a.shape
    shifted_a, shifted_b, _ = positive_matrices(a, b)
    row_tableau, column_tableau = _tableaux(shifted_a, shifted_b)
    row_basis, column_basis, pivots = _path_numpy(row_tableau, column_tableau, label, max_pivots)
    if pivots < 0:
        return None, int(pivots)
    x, y = np.zeros(m), np.zeros(n)
    in_x = row_basis < m
    x[row_basis[in_x]] = row_tableau[in_x, -1]
    in_y = column_basis >= m
    y[column_basis[in_y] - m] = column_tableau[in_y, -1]
    x, y = np.clip(x, 0.0, None), np.clip(y, 0.0, None)
    if x.sum() <= 0.0 or y.sum() <= 0.0:
        return None, -3
    return (x / x.sum(), y / y.sum()), int(pivots)


_FAILURES = {
    -1: "the path ended on an unbounded ray (numerical failure)",
    -3: "the path ended at a zero strategy (numerical failure)",
}


def _check_label(label: object, total: int) -> int:
    if isinstance(label, bool) or not isinstance(label, int | np.integer):
        raise InvalidLabelError(f"`initial_label` must be an integer; got {label!r}")
    if not 0 <= int(label) < total:
        raise InvalidLabelError(
            f"`initial_label` must be in 0..{total - 1} (the row player's actions, then the "
            f"column player's); got {label}"
        )
    return int(label)


def _max_pivots(m: int, n: int, max_pivots: int | None) -> int:
    if max_pivots is None:
        return 1000 * (m + n)
    if isinstance(max_pivots, bool) or not isinstance(max_pivots, int) or max_pivots < 1:
        raise ValueError(f"`max_pivots` must be a positive integer; got {max_pivots!r}")
    return max_pivots


def lemke_howson(
    game: NormalFormGame,
    *,
    initial_label: int = 0,
    tol: float | None = None,
    max_pivots: int | None = None,
) -> NashResult:
    """The Nash equilibrium at the end of the Lemke-Howson path that drops ``initial_label``.

    Parameters
    ----------
    game
        A two-player game with ``m`` x ``n`` actions.
    initial_label
        The dropped label, in ``0..m+n-1``: ``k < m`` is the row player's action ``k``,
        ``m + j`` the column player's action ``j``.
    tol
        Relative tolerance of the verification (default
        :data:`~gametheory.tolerances.EQUILIBRIUM_TOL`).
    max_pivots
        Pivot limit (default ``1000 * (m + n)``).

    Returns
    -------
    NashResult
        Method ``"lemke-howson"`` with one equilibrium, or status ``ITERATION_LIMIT``.

    Raises
    ------
    NotApplicableError
        If the game does not have two players.
    InvalidLabelError
        If ``initial_label`` is not an integer in ``0..m+n-1``.

    Examples
    --------
    >>> from gametheory.game import NormalFormGame
    >>> g = NormalFormGame.from_bimatrix([[3, 3], [2, 5], [0, 6]], [[3, 2], [2, 6], [3, 1]])
    >>> [s.round(4).tolist() for s in lemke_howson(g, initial_label=1).equilibrium.strategies]
    [[0.0, 0.3333, 0.6667], [0.3333, 0.6667]]
    >>> lemke_howson(g, initial_label=5)
    Traceback (most recent call last):
    ...
    gametheory.solvers.lemke_howson.InvalidLabelError: `initial_label` must be in 0..4 (the row
    player's actions, then the column player's); got 5
    """
    a, b = bimatrix(game, _METHOD)
    m, n = a.shape
    label = _check_label(initial_label, m + n)
    limit = _max_pivots(m, n, max_pivots)
    found, pivots = _run(a, b, label, limit)
    status = Status.NOT_FOUND
    if found is None:
        if pivots == -2:
            status = Status.ITERATION_LIMIT
        message = f"no equilibrium within {limit} pivots" if pivots == -2 else _FAILURES[pivots]
        xs, ys = np.empty((0, m)), np.empty((0, n))
    else:
        message = f"label {label}, {pivots} pivots"
        xs, ys = found[0][None], found[1][None]
    verified = verify_bimatrix(game, xs, ys, tol=tol, deduplicate=False)
    return bimatrix_result(
        verified, method=_METHOD, solver=_solver(), status_if_empty=status, message=message
    )


def lemke_howson_all(
    game: NormalFormGame, *, tol: float | None = None, max_pivots: int | None = None
) -> NashResult:
    """The distinct equilibria reached by the Lemke-Howson paths from every initial label.

    Steps: run :func:`lemke_howson` from each of the ``m + n`` labels and keep each verified
    equilibrium once, in order of the first label that reaches it. The set may miss
    equilibria (those not at the end of any path from ``(0, 0)``); every equilibrium it holds
    is verified.

    Examples
    --------
    >>> from gametheory.game import NormalFormGame
    >>> pennies = NormalFormGame.zero_sum([[1, -1], [-1, 1]])
    >>> [s.tolist() for s in lemke_howson_all(pennies).equilibrium.strategies]
    [[0.5, 0.5], [0.5, 0.5]]
    """
    a, b = bimatrix(game, _METHOD)
    m, n = a.shape
    limit = _max_pivots(m, n, max_pivots)
    xs, ys = [np.empty((0, m))], [np.empty((0, n))]
    failures = 0
    for label in range(m + n):
        found, _ = _run(a, b, label, limit)
        if found is None:
            failures += 1
        else:
            xs.append(found[0][None])
            ys.append(found[1][None])
    note = f"{failures} of {m + n} paths failed" if failures else f"{m + n} paths"
    verified = verify_bimatrix(game, np.concatenate(xs), np.concatenate(ys), tol=tol)
    return bimatrix_result(verified, method=_METHOD, solver=_solver(), message=note)


def _solver() -> str:
    return "numba"
