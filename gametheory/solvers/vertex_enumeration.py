"""All extreme Nash equilibria of a two-player game by vertex enumeration.

With payoffs made positive, the best-response polytopes are ``P = {x >= 0 : B^T x <= 1}`` and
``Q = {y >= 0 : A y <= 1}``; a point's labels are its tight inequalities (``x_i = 0`` or
``(A y)_i = 1`` give label ``i``, ``(B^T x)_j = 1`` or ``y_j = 0`` give label ``m + j``). The
extreme equilibria are, after normalisation, exactly the pairs of vertices ``(x, y) != (0, 0)``
whose labels together cover all ``m + n`` labels (von Stengel 2007, "Equilibrium computation
for two-player games", on equilibria as completely labelled vertex pairs; Avis, Rosenberg,
Savani & von Stengel 2010, "Enumeration of Nash equilibria for two-player games", whose lrsnash
works this way).

Steps:

1. enumerate every vertex of ``P`` with its labels, by a breadth-first search over the
   lexicographic bases of ``P`` (Avis & Fukuda 1992's perturbation; see ``_polytope``), which
   handles degenerate polytopes (in the kernel and on games of more than 25 cells, the
   searches of ``P`` and ``Q`` advance in turn and the first to finish is used, with the roles
   below swapped if it is ``Q``; smaller games search ``P`` alone);
2. for each vertex ``x`` with exactly ``m`` labels, the missing labels fix ``n`` equations of
   ``Q``; when their ``k x k`` block is regular (1-norm condition number at most
   ``1 / SINGULAR_TOL``, from an LU factorisation with complete pivoting in the compiled
   kernel, from ``numpy.linalg.cond`` without numba) they have one solution ``y``, and
   ``(x, y)`` is an equilibrium iff ``y`` lies in ``Q``. An exactly singular block of the game
   stays far above that threshold after the payoffs are rescaled, whereas ``numpy.linalg.solve``
   accepts it and returns one point of a face of ``Q``;
3. only when some vertex of ``P`` is degenerate or a block of step 2 is not regular, enumerate
   the vertices of ``Q`` too and match those vertices by label sets (a vertex ``y`` whose
   labels contain every missing label of ``x``);
4. normalise ``x, y`` to probabilities and re-verify every pair with the Nash gap.

The method finds every extreme equilibrium of every game, degenerate or not (the equilibrium
set is the union of the convex hulls of compatible extreme equilibria, von Stengel 2007, on the
structure of the equilibrium set). Its cost is proportional to the number of vertices of the
polytope enumerated, which grows exponentially with the number of actions: about 1,000 for a
random 10 x 10 game and 25,000 to 100,000 for a random 15 x 15 one, enumerated in about a
second with numba; 20 x 20 games take minutes, 30 x 30 are out of reach.

Examples
--------
>>> from gametheory.game import NormalFormGame
>>> bos = NormalFormGame.from_bimatrix([[2, 0], [0, 1]], [[1, 0], [0, 2]])
>>> sorted(e.support() for e in vertex_enumeration(bos).equilibria)
[((0,), (0,)), ((0, 1), (0, 1)), ((1,), (1,))]
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from gametheory.game import FloatArray, NormalFormGame
from gametheory.results import NashResult, bimatrix_result, verify_bimatrix
from gametheory.solvers import _vertex_kernels
from gametheory.solvers._bimatrix import positive_bimatrix
from gametheory.solvers._polytope import (
    LABEL_TOL,
    enumerate_smaller,
    enumerate_vertices,
    label_keys,
)

__all__ = ["vertex_enumeration"]

_METHOD = "vertex-enumeration"

#: Feasibility slack for a solved ``y`` (coordinates of ``Q`` with ``A`` in ``[1, 2]``).
_FEASIBILITY_TOL = 1e-9

#: A block of step 2 whose 1-norm condition number exceeds ``1 / SINGULAR_TOL`` is treated as
#: singular. An exactly singular block of the game, rounded by the rescaling into ``[1, 2]``
#: (entry errors about ``eps``), has a condition number of ``1 / (k eps)`` or more, about
#: ``1e13``, while a solution is trusted only to about ``k * cond * eps`` (``1e-7`` at the
#: threshold). The random 15 x 15 benchmark games have no block above ``1e8``. Erring towards
#: "singular" costs time, never an answer: the label-matching route finds the solution of a
#: regular block too, as the vertex of ``Q`` carrying the same labels.
SINGULAR_TOL = 1e-8

#: Up to this many cells both polytopes have a few dozen vertices at most, and searching one of
#: them costs less than advancing two searches in turn to find the smaller.
_SMALL_CELLS = 25

def _true_indices(mask: NDArray[np.bool_], k: int) -> NDArray[np.intp]:
    """Per row of ``mask`` (each with exactly ``k`` true entries), their column indices."""
    return np.nonzero(mask)[1].reshape(-1, k)


def _solve_regular(
    blocks: FloatArray, *, compiled: bool = True
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """``y`` with ``M y = 1`` for each regular block ``M`` of ``blocks`` ``(V, k, k)``, and which
    blocks are regular (1-norm condition number at most ``1 / SINGULAR_TOL``).

    Whether ``M`` is singular must not be read from ``numpy.linalg.solve`` raising or from a
    determinant: rescaling the payoffs rounds an exactly singular block to a nearby one with a
    determinant of about ``1e-16``, which solves without complaint to an arbitrary point of the
    solution line. Its condition number stays near ``1 / eps``, far above the threshold.
    ``compiled=False`` runs the numpy twin of the kernel.
    """
    if compiled:
        solutions, regular = _vertex_kernels.solve_regular_blocks(blocks, SINGULAR_TOL)
        return solutions, regular
    regular = np.linalg.cond(blocks, 1) * SINGULAR_TOL <= 1.0
    square = blocks.copy()
    square[~regular] = np.eye(blocks.shape[1])
    solutions = np.linalg.solve(square, np.ones((*blocks.shape[:2], 1)))[..., 0]
    return np.where(regular[:, None], solutions, 0.0), regular


def _complements_by_solving(
    a: FloatArray, missing: NDArray[np.bool_], compiled: bool
) -> tuple[FloatArray, NDArray[np.bool_], NDArray[np.bool_]]:
    """Solve for the ``y`` carrying the ``n`` ``missing`` labels of each nondegenerate ``x``.

    Returns ``y`` ``(V, n)``, whether it lies in ``Q``, and whether its system was singular;
    compiled, in one pass over the vertices (``_vertex_kernels.complements_by_solving``).
    """
    if compiled:
        y, inside, singular = _vertex_kernels.complements_by_solving(
            a, np.ascontiguousarray(missing), SINGULAR_TOL, _FEASIBILITY_TOL
        )
        return y, inside, singular
    m, n = a.shape
    count = missing.shape[0]
    tight_rows = missing[:, :m]  # the support of x: rows that must be best responses
    free_columns = ~missing[:, m:]  # best responses to x: the only columns y may use
    sizes = tight_rows.sum(axis=1)
    y = np.zeros((count, n))
    inside = np.zeros(count, dtype=bool)
    singular = np.zeros(count, dtype=bool)
    for k in np.unique(sizes):
        group = np.flatnonzero(sizes == k)
        rows = _true_indices(tight_rows[group], int(k))
        columns = _true_indices(free_columns[group], int(k))
        blocks = a[rows[:, :, None], columns[:, None, :]]
        solution, ok = _solve_regular(blocks, compiled=compiled)
        full = np.zeros((group.size, n))
        np.put_along_axis(full, columns, np.where(ok[:, None], solution, 0.0), axis=1)
        feasible = (
            ok
            & (full >= -_FEASIBILITY_TOL).all(axis=1)
            & (full @ a.T <= 1.0 + _FEASIBILITY_TOL).all(axis=1)
        )
        y[group] = full
        inside[group] = feasible
        singular[group] = ~ok
    return y, inside, singular


def _complements_by_matching(
    a: FloatArray, missing: NDArray[np.bool_], compiled: bool
) -> list[tuple[int, FloatArray]]:
    """Vertices of ``Q`` carrying all ``missing`` labels, for each row of ``missing``."""
    m, n = a.shape
    # Variables y (labels m + j), then slacks (i).
    vertices, labels = enumerate_vertices(a, compiled=None if compiled else False)
    labels = np.concatenate([labels[:, n:], labels[:, :n]], axis=1)
    keep = vertices.sum(axis=1) > LABEL_TOL
    vertices, keys = vertices[keep], label_keys(labels[keep])
    wanted: NDArray[Any] = label_keys(missing)
    out: list[tuple[int, FloatArray]] = []
    for row, key in enumerate(wanted):
        for match in np.flatnonzero((keys & key) == key):
            out.append((row, vertices[match]))
    return out


def _equilibria_from(
    a: FloatArray, b: FloatArray, vertices: FloatArray, labels: NDArray[np.bool_], compiled: bool
) -> list[tuple[FloatArray, FloatArray]]:
    """The extreme equilibria (unnormalised) from the labelled vertices of ``P``."""
    m = a.shape[0]
    keep = vertices.sum(axis=1) > LABEL_TOL
    vertices, labels = vertices[keep], labels[keep]
    missing = ~labels
    simple = labels.sum(axis=1) == m
    candidates: list[tuple[FloatArray, FloatArray]] = []
    y, inside, singular = _complements_by_solving(a, missing[simple], compiled)
    simple_rows = np.flatnonzero(simple)
    candidates.extend((vertices[simple_rows[p]], y[p]) for p in np.flatnonzero(inside))
    hard = np.concatenate([np.flatnonzero(~simple), simple_rows[singular]])
    if hard.size:
        for row, match in _complements_by_matching(a, missing[hard], compiled):
            candidates.append((vertices[hard[row]], match))
    return candidates


def vertex_enumeration(game: NormalFormGame, *, tol: float | None = None) -> NashResult:
    """All extreme Nash equilibria of a two-player game (degenerate games included).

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
        Method ``"vertex-enumeration"``; its equilibria are the extreme equilibria, each once.

    Raises
    ------
    NotApplicableError
        If the game does not have two players.

    Examples
    --------
    A degenerate game of von Stengel (2007, Figure 3.3 variant): the row player's first action
    has two best responses, and the equilibria are a segment plus an isolated point; the
    segment's two ends are extreme equilibria.

    >>> from gametheory.game import NormalFormGame
    >>> g = NormalFormGame.from_bimatrix([[3, 3], [2, 5], [0, 6]], [[3, 3], [2, 6], [3, 1]])
    >>> for e in vertex_enumeration(g).equilibria:
    ...     print([s.round(4).tolist() for s in e.strategies])
    [[1.0, 0.0, 0.0], [1.0, 0.0]]
    [[1.0, 0.0, 0.0], [0.6667, 0.3333]]
    [[0.0, 0.3333, 0.6667], [0.3333, 0.6667]]
    """
    return _enumerate(game, tol=tol, compiled=None)


def _enumerate(game: NormalFormGame, *, tol: float | None, compiled: bool | None) -> NashResult:
    """:func:`vertex_enumeration` with the compiled kernels (``compiled=True``, the default
    ``None`` when the game is small enough for the kernels' bit masks) or their numpy twins."""
    xs, ys, use = _candidates(game, compiled)
    # Distinct vertex pairs are distinct profiles, so the pairwise duplicate check is skipped.
    verified = verify_bimatrix(game, xs, ys, tol=tol, deduplicate=False)
    return bimatrix_result(verified, method=_METHOD, solver="numba" if use else "numpy")


def _candidates(
    game: NormalFormGame, compiled: bool | None = None
) -> tuple[FloatArray, FloatArray, bool]:
    """Steps 1 to 3 and the normalisation: the candidate profiles, stacked in the order of the
    result, and whether the compiled kernels were used."""
    a, b, _ = positive_bimatrix(game, _METHOD)
    m, n = a.shape
    use = m + n <= 62 if compiled is None else compiled
    if use and m * n > _SMALL_CELLS:
        # Enumerate whichever polytope has fewer vertices (the roles of x and y then swap).
        which, vertices, labels = enumerate_smaller(b.T, a)
        if which == 0:
            candidates = _equilibria_from(a, b, vertices, labels, True)
        else:
            candidates = [(x, y) for y, x in _equilibria_from(b.T, a.T, vertices, labels, True)]
    else:
        vertices, labels = enumerate_vertices(b.T, compiled=None if use else False)
        candidates = _equilibria_from(a, b, vertices, labels, use)
    return (*_sorted_profiles(candidates, m, n), use)


def _sorted_profiles(
    candidates: list[tuple[FloatArray, FloatArray]], m: int, n: int
) -> tuple[FloatArray, FloatArray]:
    """The candidates normalised to probabilities, stacked, in decreasing lexicographic order
    of ``(x, y)`` (the order of the equilibria in the result)."""
    if not candidates:
        return np.empty((0, m)), np.empty((0, n))
    xs = np.array([x for x, _ in candidates])
    ys = np.array([y for _, y in candidates])
    xs /= xs.sum(axis=1, keepdims=True)
    ys /= ys.sum(axis=1, keepdims=True)
    # lexsort's last key is the primary one: x's first coordinate, then the rest, then y's.
    order = np.lexsort(np.concatenate([-xs, -ys], axis=1).T[::-1])
    return xs[order], ys[order]
