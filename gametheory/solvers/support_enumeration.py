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
player's system is solved). Its numpy twin, ``_candidates_numpy``, solves all pairs of one
size in a batched ``numpy.linalg.solve``; the tests compare the two. There are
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


def _solve_indifference(blocks: FloatArray) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Solve ``M z = v 1, 1^T z = 1`` for each ``M`` of ``blocks`` ``(P, k, k)``.

    Returns ``z`` ``(P, k)``, ``v`` ``(P,)`` and which systems were solvable.
    """
    count, k, _ = blocks.shape
    bordered = np.zeros((count, k + 1, k + 1))
    bordered[:, :k, :k] = blocks
    bordered[:, :k, k] = -1.0
    bordered[:, k, :k] = 1.0
    rhs = np.zeros((count, k + 1, 1))
    rhs[:, k, 0] = 1.0
    solvable = np.ones(count, dtype=bool)
    try:
        solution = np.linalg.solve(bordered, rhs)[..., 0]
    except np.linalg.LinAlgError:
        dets = np.linalg.det(bordered)
        solvable = np.abs(dets) > 1e-13
        bordered[~solvable] = np.eye(k + 1)
        solution = np.linalg.solve(bordered, rhs)[..., 0]
    solvable &= np.isfinite(solution).all(axis=1)
    return solution[:, :k], solution[:, k], solvable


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
    blocks = payoff[own[:, :, None], other[:, None, :]]
    z, value, solvable = _solve_indifference(blocks)
    strategies = np.zeros((count, n_actions))
    np.put_along_axis(strategies, other, z, axis=1)
    values = strategies @ payoff.T
    feasible = (
        solvable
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
    """:func:`_candidates` in batched numpy, ``_BATCH`` support pairs per solve."""
    a, b, _ = positive_matrices(a, b)
    m, n = a.shape
    found_x: list[FloatArray] = [np.empty((0, m))]
    found_y: list[FloatArray] = [np.empty((0, n))]
    cause: str | None = None
    for k in range(1, min(m, n) + 1):
        rows, columns = _combinations(m, k), _combinations(n, k)
        total = rows.shape[0] * columns.shape[0]
        for start in range(0, total, _BATCH):
            flat = np.arange(start, min(total, start + _BATCH))
            s, t = rows[flat // columns.shape[0]], columns[flat % columns.shape[0]]
            y, y_ok, y_witness, _ = _strategy_checks(a, s, t, n)
            if k > 1:  # the row strategies only of pairs whose column strategy qualifies
                keep = np.flatnonzero(y_ok)
                s, t, y, y_ok, y_witness = s[keep], t[keep], y[keep], y_ok[keep], y_witness[keep]
            x, x_ok, x_witness, _ = _strategy_checks(b.T, t, s, m)
            if cause is None and (x_witness.any() or y_witness.any()):
                if x_witness.any():
                    cause = _witness_message("row", "column", x[np.argmax(x_witness)], b.T)
                else:
                    cause = _witness_message("column", "row", y[np.argmax(y_witness)], a)
            both = np.flatnonzero(x_ok & y_ok)
            found_x.append(x[both])
            found_y.append(y[both])
    return np.concatenate(found_x), np.concatenate(found_y), cause


def support_pair_count(m: int, n: int) -> int:
    """The number of support pairs of equal size examined for an ``m`` x ``n`` game.

    Examples
    --------
    >>> support_pair_count(10, 10)
    184755
    """
    return sum(math.comb(m, k) * math.comb(n, k) for k in range(1, min(m, n) + 1))
