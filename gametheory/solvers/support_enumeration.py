"""All Nash equilibria of a nondegenerate two-player game by support enumeration.

In a nondegenerate bimatrix game every equilibrium has supports of equal size ``k`` and is the
unique solution of the indifference equations on its supports (von Stengel 2007, "Equilibrium
computation for two-player games", on support enumeration; the algorithm of Nashpy's
``support_enumeration``). For every pair of supports ``S`` (rows) and ``T`` (columns) with
``|S| = |T| = k``:

1. solve ``A[S, T] y_T = v 1, 1^T y_T = 1`` for the column strategy and
   ``B[S, T]^T x_S = u 1, 1^T x_S = 1`` for the row strategy;
2. keep the pair if ``x, y >= 0`` and no action outside the supports pays more
   (``A y <= v``, ``B^T x <= u``);
3. re-verify every kept pair's Nash gap on the game's own payoffs (the compiled two-player
   gate, :func:`~gametheory.results.verify_bimatrix`).

Steps 1 and 2 run in one compiled pass over the support pairs (``_support_kernel``; no
allocation per pair, and a pair whose column strategy fails is dropped before the row
player's system is solved). Its numpy twin, ``_candidates_numpy``, does the same elimination
on all pairs of one size at once, so the two decide alike on every pair; the tests compare
them. A pair whose system is singular (a pivot of at most ``_support_kernel.SINGULAR_PIVOT``,
which the rounding of an exactly singular system stays far below) is skipped: its solutions
are a line or more, and any one of them picked by rounding is no answer. There are
``sum_k C(m, k) C(n, k) = C(m + n, m)`` pairs: about ``2 * 10**5`` for 10 x 10 games and
``1.6 * 10**8`` for 15 x 15, so the method is practical up to about 12 actions each;
:func:`~gametheory.solvers.vertex_enumeration.vertex_enumeration` goes further.

Degeneracy. The same pass checks the definition of nondegeneracy (no mixed strategy
with support size ``k`` has more than ``k`` pure best responses, von Stengel 2007, Definition
3.2) on every pure strategy of both players, on every column strategy it solves for and on
the row strategies of the pairs whose column strategy qualifies; a witness raises a
:class:`~gametheory.errors.DegenerateGameWarning` naming it, since equilibria with unequal
supports or continua of equilibria may then be missed (vertex enumeration finds all extreme
equilibria of degenerate games).

Examples
--------
>>> from gametheory.game import NormalFormGame
>>> bos = NormalFormGame.from_bimatrix([[2, 0], [0, 1]], [[1, 0], [0, 2]])
>>> result = support_enumeration(bos)
>>> [[s.round(6).tolist() for s in e.strategies] for e in result.equilibria]
[[[1.0, 0.0], [1.0, 0.0]], [[0.0, 1.0], [0.0, 1.0]], [[0.666667, 0.333333], [0.333333, 0.666667]]]
"""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np
from numpy.typing import NDArray

from gametheory.errors import DegenerateGameWarning
from gametheory.game import FloatArray, NormalFormGame
from gametheory.results import NashResult, bimatrix_result, verify_bimatrix
from gametheory.solvers import _support_kernel
from gametheory.solvers._bimatrix import bimatrix, positive_matrices

__all__ = ["support_enumeration", "support_pair_count"]

_METHOD = "support-enumeration"

#: Support pairs solved per batch (bounds the memory of one batched solve).
_BATCH = 40_000

#: Feasibility slack of the candidate checks, for payoffs scaled into ``[1, 2]``.
_FEASIBILITY_TOL = 1e-10


def _combinations(size: int, k: int) -> NDArray[np.intp]:
    return np.array(list(itertools.combinations(range(size), k)), dtype=np.intp).reshape(-1, k)


def _solve_indifference(
    payoff: FloatArray, own: NDArray[np.intp], other: NDArray[np.intp]
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Solve ``payoff[own, other] z = v 1, 1^T z = 1`` for each pair of supports ``(P, k)``.

    The elimination of ``_support_kernel`` done on all pairs at once, with its floating-point
    operations in its order: ``v`` eliminated first (rows ``payoff[own[r]] - payoff[own[0]]``
    and ``1^T``), Gaussian elimination with partial pivoting (the first largest entry of the
    column), a system singular when a pivot is at most ``SINGULAR_PIVOT`` in absolute value,
    then back substitution and ``v = payoff[own[0]] z``. The two therefore decide alike which
    systems are singular, and solve the others to the same numbers: a rounded exactly singular
    system, whose pivot is of the order of ``1e-16``, is never solved by one and kept by the
    other. Returns ``z`` ``(P, k)``, ``v`` ``(P,)`` and which systems were regular.
    """
    count, k = own.shape
    rows = np.arange(count)
    work = np.empty((count, k, k + 1))
    work[:, : k - 1, :k] = (
        payoff[own[:, 1:, None], other[:, None, :]] - payoff[own[:, :1, None], other[:, None, :]]
    )
    work[:, : k - 1, k] = 0.0
    work[:, k - 1, :] = 1.0
    regular = np.ones(count, dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for t in range(k):
            pivot_row = t + np.argmax(np.abs(work[:, t:, t]), axis=1)
            regular &= np.abs(work[rows, pivot_row, t]) > _support_kernel.SINGULAR_PIVOT
            pivot = work[rows, pivot_row, t:].copy()
            work[rows, pivot_row, t:] = work[:, t, t:]
            work[:, t, t:] = pivot
            factors = work[:, t + 1 :, t] * (1.0 / work[:, t, t])[:, None]
            work[:, t + 1 :, t + 1 :] -= factors[:, :, None] * work[:, None, t, t + 1 :]
        z = np.empty((count, k))
        for t in range(k - 1, -1, -1):
            total = work[:, t, k].copy()
            for c in range(t + 1, k):
                total -= work[:, t, c] * z[:, c]
            z[:, t] = total / work[:, t, t]
        value = np.zeros(count)
        first = payoff[own[:, 0]]
        for c in range(k):
            value += first[rows, other[:, c]] * z[:, c]
    return z, value, regular


def _strategy_checks(
    payoff: FloatArray,
    own: NDArray[np.intp],
    other: NDArray[np.intp],
    n_actions: int,
) -> tuple[FloatArray, NDArray[np.bool_], NDArray[np.bool_], NDArray[np.intp]]:
    """For the strategy on support ``other`` making actions ``own`` indifferent, per pair.

    ``payoff[i, j]`` is the indifferent player's payoff of its action ``i`` against the mixing
    player's action ``j``. Returns the full strategies ``(P, n_actions)``, whether each is a
    feasible candidate (non-negative, ``own`` are best responses), whether it witnesses
    degeneracy (more best responses than support size), and its number of best responses.
    """
    count, k = own.shape
    z, value, solvable = _solve_indifference(payoff, own, other)
    strategies = np.zeros((count, n_actions))
    np.put_along_axis(strategies, other, z, axis=1)
    # The payoffs of every action summed over the support in the kernel's order.
    values = np.zeros((count, payoff.shape[0]))
    with np.errstate(invalid="ignore", over="ignore"):
        for c in range(k):
            values += payoff[:, other[:, c]].T * z[:, c, None]
    feasible = (
        solvable
        & np.isfinite(value)
        & (z >= -_FEASIBILITY_TOL).all(axis=1)
        & (values <= value[:, None] + _FEASIBILITY_TOL).all(axis=1)
    )
    responses = np.count_nonzero(values >= value[:, None] - _FEASIBILITY_TOL, axis=1)
    support_sizes = np.count_nonzero(z > _FEASIBILITY_TOL, axis=1)
    witness = feasible & (responses > support_sizes)
    return strategies, feasible, witness, responses


def _witness_message(name: str, other: str, strategy: FloatArray, payoff: FloatArray) -> str:
    support = tuple(int(j) for j in np.flatnonzero(strategy > _FEASIBILITY_TOL))
    values = payoff @ strategy
    responses = tuple(int(i) for i in np.flatnonzero(values >= values.max() - _FEASIBILITY_TOL))
    return (
        f"the game is degenerate: the {name} strategy with support {support} has "
        f"{len(responses)} pure best responses ({other} actions {responses})"
    )


def support_enumeration(game: NormalFormGame, *, tol: float | None = None) -> NashResult:
    """All equilibria with equal-size supports (all equilibria of a nondegenerate game).

    Parameters
    ----------
    game
        A two-player game.
    tol
        Relative tolerance of the verification (default
        :data:`~gametheory.tolerances.EQUILIBRIUM_TOL`).

    Returns
    -------
    NashResult
        Method ``"support-enumeration"``, equilibria in order of support size, then of
        supports in lexicographic order.

    Raises
    ------
    NotApplicableError
        If the game does not have two players.

    Warns
    -----
    DegenerateGameWarning
        If a strategy with more pure best responses than its support size is met; the warning
        names it.

    Examples
    --------
    >>> import warnings
    >>> from gametheory.game import NormalFormGame
    >>> g = NormalFormGame.from_bimatrix([[1, 1], [0, 2]], [[1, 1], [0, 2]])
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     result = support_enumeration(g)
    >>> print(caught[0].message)  # doctest: +ELLIPSIS
    the game is degenerate: the row strategy with support (0,) has 2 pure best responses ...
    """
    xs, ys, cause = _candidates(*bimatrix(game, _METHOD))
    message = ""
    if cause is not None:
        message = (
            f"{cause}; support enumeration may miss equilibria with unequal supports or in "
            f"continua (vertex_enumeration finds all extreme equilibria)"
        )
        warnings.warn(message, DegenerateGameWarning, stacklevel=2)
    verified = verify_bimatrix(game, xs, ys, tol=tol)
    return bimatrix_result(verified, method=_METHOD, solver=_solver(), message=message)


def _solver() -> str:
    return "numba"


def _candidates(a: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray, str | None]:
    """The support pairs of the game ``(a, b)`` passing the checks (on its payoffs moved into
    ``[1, 2]``), stacked as ``(C, m)`` and ``(C, n)``, and the first witness of degeneracy met
    (``None`` if none), from one compiled pass (``_support_kernel.enumerate_supports``;
    :func:`_candidates_numpy` is its twin)."""
    xs, ys, count, kind, strategy = _support_kernel.enumerate_supports(
        a, b, _FEASIBILITY_TOL, _support_kernel.SINGULAR_PIVOT
    )
    cause = None
    if kind:
        pa, pb, _ = positive_matrices(a, b)
        m, n = a.shape
        if kind == 1:
            cause = _witness_message("row", "column", strategy[:m], pb.T)
        else:
            cause = _witness_message("column", "row", strategy[:n], pa)
    return xs[:count], ys[:count], cause


def _candidates_numpy(
    a: FloatArray, b: FloatArray
) -> tuple[FloatArray, FloatArray, str | None]:
    """:func:`_candidates` in batched numpy, ``_BATCH`` support pairs per solve: the same
    elimination and tests (:func:`_solve_indifference`), over all combinations of one size at
    once instead of the kernel's walk that reuses eliminations and drops pairs early."""
    a, b, _ = positive_matrices(a, b)
    m, n = a.shape
    found_x: list[FloatArray] = [np.empty((0, m))]
    found_y: list[FloatArray] = [np.empty((0, n))]
    cause: str | None = None
    for k in range(1, min(m, n) + 1):
        rows, columns = _combinations(m, k), _combinations(n, k)
        total = rows.shape[0] * columns.shape[0]
        # The first witness of each player in walk order over all batches of this size.
        row_witness: FloatArray | None = None
        column_witness: FloatArray | None = None
        for start in range(0, total, _BATCH):
            flat = np.arange(start, min(total, start + _BATCH))
            s, t = rows[flat // columns.shape[0]], columns[flat % columns.shape[0]]
            y, y_ok, y_witness, _ = _strategy_checks(a, s, t, n)
            if column_witness is None and y_witness.any():
                column_witness = y[np.argmax(y_witness)]
            if k > 1:  # the row strategies only of pairs whose column strategy qualifies
                keep = np.flatnonzero(y_ok)
                s, t, y, y_ok = s[keep], t[keep], y[keep], y_ok[keep]
            x, x_ok, x_witness, _ = _strategy_checks(b.T, t, s, m)
            if row_witness is None and x_witness.any():
                row_witness = x[np.argmax(x_witness)]
            both = np.flatnonzero(x_ok & y_ok)
            found_x.append(x[both])
            found_y.append(y[both])
        if cause is None and row_witness is not None:
            cause = _witness_message("row", "column", row_witness, b.T)
        elif cause is None and column_witness is not None:
            cause = _witness_message("column", "row", column_witness, a)
    return np.concatenate(found_x), np.concatenate(found_y), cause


def support_pair_count(m: int, n: int) -> int:
    """The number of support pairs of equal size examined for an ``m`` x ``n`` game.

    Examples
    --------
    >>> support_pair_count(10, 10)
    184755
    """
    return sum(math.comb(m, k) * math.comb(n, k) for k in range(1, min(m, n) + 1))
