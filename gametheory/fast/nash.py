"""The welfare-maximising Nash equilibrium of a small stage game, fast, for Nash-Q learners.

:class:`WelfareNashStageSolver` is built once per game shape. Construction lists the support
profiles it will try and precomputes, for each, the flat indices of the payoff entries its
indifference system needs and where its solutions go in the players' strategy vectors; a call
is then a few dozen batched numpy operations on all profiles at once, with the three-player
closed forms in compiled loops (numba; the numpy versions are the tests' references).

Which equilibria it considers (``NPN-FAST-2`` in ``proofs_notes/n_player_nash.md``):

* every pure equilibrium;
* every equilibrium in which exactly two players mix, over supports of the *same* size, and the
  others play pure (for two players: all equal-size supports), obtained from the square linear
  indifference systems (exactly singular systems are solved by the pseudo-inverse);
* for three players, every equilibrium with support sizes ``(2, 2, 2)`` and every one with sizes a
  permutation of ``(3, 2, 2)``, from the closed forms of
  :mod:`gametheory.solvers._support_closed_form` (a quadratic in one variable).

In a nondegenerate game these are *all* the equilibria with those support sizes (unequal
sizes between two mixers do not occur in nondegenerate games); for two players, every
equilibrium. For a 3x3x3 game the classes left out are the sizes ``(3, 3, 2)`` and ``(3, 3, 3)``
(and, in degenerate games, profiles whose systems are singular or vanish, whose equilibria form
continua of which the closed forms may see no point). Every candidate's Nash gap is computed in
numpy and only those within ``scaled(tol, payoffs)`` compete; the welfare-maximising one
wins, ties broken by ``NPN-SEL-1``: smallest total support (pure first), then the
lexicographically smallest support profile. When a pure equilibrium already attains the largest
welfare of any cell (up to the tolerance), as in constant games, no mixed candidate can beat it
and the call returns at once.

When no candidate survives, the solver falls back, explicitly and in this order, to
(1) the batched closed form for support sizes ``(k, k, 2)`` up to order, ``k >= 3`` (a polynomial
in one weight; too costly to run on every call); (2)
:func:`~gametheory.solvers.support_search.support_search` over the support sizes the main
classes leave out; (3) if that finds nothing, the full search
:func:`~gametheory.solvers.support_search.max_welfare_equilibrium`. Steps (2) and (3) use
``numpy.random.default_rng(0)``, so calls stay deterministic; each step selects by the rule
above. Such calls are counted in :attr:`WelfareNashStageSolver.fallbacks` (about one random
3x3x3 game in three hundred; step (1) takes about a millisecond) and
:attr:`WelfareNashStageSolver.searches` (steps (2)-(3), tens of milliseconds). If nothing is
found it raises :class:`~gametheory.errors.SolverError`; it never returns an unverified profile.

Examples
--------
>>> import numpy as np
>>> solver = WelfareNashStageSolver((3, 3, 3))
>>> solution = solver(np.zeros((3, 3, 3, 3)))
>>> [s.tolist() for s in solution.strategies], solution.values.tolist()
([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [0.0, 0.0, 0.0])
>>> chicken = np.array([[[0, 7], [2, 6]], [[0, 2], [7, 6]]], dtype=float)
>>> WelfareNashStageSolver((2, 2))(chicken).values.round(6).tolist()
[4.666667, 4.666667]
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from gametheory.arrays import IntArray
from gametheory.errors import InvalidGameError, SolverError
from gametheory.fast._nash_pure import PureTables, frozen_profile, pure_branch
from gametheory.fast.solution import StageSolution, stage_payoffs
from gametheory.game import FloatArray, NormalFormGame
from gametheory.solvers._support_closed_form import (
    compiled,
    gather,
    solve_kk2_batch,
    square_indifference,
    weights_222,
    weights_322,
)
from gametheory.solvers._support_profiles import size_profiles
from gametheory.solvers._support_select import select_max_welfare
from gametheory.solvers.support_search import max_welfare, max_welfare_equilibrium, support_search
from gametheory.tolerances import ROUNDING_TOL, magnitude, relative_tol

__all__ = ["WelfareNashStageSolver"]

#: Batched solve: canonical sub-games ``(n, P, k_0, ...)`` -> canonical weights ``(P, R, k_q)``.
Solve = Callable[[FloatArray, float], Sequence[FloatArray]]

#: Entries below this are round-off and are clipped; a candidate with a more negative entry is
#: not a profile.
_NEGATIVE_TOL = 1e-7


def _solve_two_mixers(sub: FloatArray, zero: float) -> list[FloatArray]:
    n, batch, k = sub.shape[0], sub.shape[1], sub.shape[2]
    # Player 0's block A (rows: its actions) fixes player 1's weights y; player 1's block B,
    # transposed, fixes player 0's weights x. One batched solve for both.
    a = sub[0].reshape(batch, k, k)
    b = sub[1].reshape(batch, k, k)
    both = square_indifference(np.concatenate([a, np.swapaxes(b, 1, 2)]))
    y, x = both[:batch], both[batch:]
    ones = np.ones((batch, 1, 1))
    return [x[:, None, :], y[:, None, :]] + [ones] * (n - 2)


def _solve_222(sub: FloatArray, zero: float) -> list[FloatArray]:
    return list(weights_222(sub, zero=zero))


def _solve_322(sub: FloatArray, zero: float) -> list[FloatArray]:
    return list(weights_322(sub, zero=zero))


def _solve_kk2(sub: FloatArray, zero: float) -> list[FloatArray]:
    return list(solve_kk2_batch(sub, zero=zero)[0])


@dataclass(frozen=True)
class _Plan:
    """One batch of support profiles that share a canonical sub-game shape and a solve."""

    solve: Solve
    flat: IntArray  # (n, P, k_0, ..., k_{n-1}) flat indices into the payoff tensor
    roots: int  # solutions per profile


#: A batch before indexing: its solve, roots per profile, and its parts (canonical order,
#: supports ``(P_part, k_q)`` per canonical player), all parts sharing the canonical shape.
_Batch = tuple[Solve, int, list[tuple[tuple[int, ...], list[IntArray]]]]


def _combinations(m: int, k: int) -> IntArray:
    return np.array(list(itertools.combinations(range(m), k)), dtype=np.intp).reshape(-1, k)


def _product(sets: Sequence[IntArray]) -> list[IntArray]:
    """Every combination of one row from each of ``sets``, as one array per set."""
    grid = np.array(list(itertools.product(*(range(len(s)) for s in sets))), dtype=np.intp)
    return [s[grid[:, q]] for q, s in enumerate(sets)]


def _batches(dims: tuple[int, ...]) -> list[_Batch]:
    n = len(dims)
    batches: list[_Batch] = []
    for k in range(2, max(dims) + 1):
        parts = []
        for i, j in itertools.combinations(range(n), 2):
            if min(dims[i], dims[j]) < k:
                continue
            others = [q for q in range(n) if q not in (i, j)]
            sets = [_combinations(dims[i], k), _combinations(dims[j], k)]
            sets += [_combinations(dims[q], 1) for q in others]
            parts.append(((i, j, *others), _product(sets)))
        if parts:
            batches.append((_solve_two_mixers, 1, parts))
    if n == 3 and min(dims) >= 2:
        sets = [_combinations(m, 2) for m in dims]
        batches.append((_solve_222, 2, [((0, 1, 2), _product(sets))]))
        parts = []
        for i in range(3):
            j, l_ = (q for q in range(3) if q != i)
            if dims[i] >= 3:
                sets = [_combinations(dims[i], 3), _combinations(dims[j], 2)]
                sets.append(_combinations(dims[l_], 2))
                parts.append(((i, j, l_), _product(sets)))
        if parts:
            batches.append((_solve_322, 2, parts))
        for k in range(3, max(dims) + 1):
            parts = []
            for pair in range(3):
                i, j = (q for q in range(3) if q != pair)
                if min(dims[i], dims[j]) >= k:
                    sets = [_combinations(dims[i], k), _combinations(dims[j], k)]
                    sets.append(_combinations(dims[pair], 2))
                    parts.append(((i, j, pair), _product(sets)))
            if parts:
                batches.append((_solve_kk2, 2 * k - 2, parts))
    return batches


@dataclass(frozen=True)
class _Stage:
    """Batches solved together, and where their weights go in the candidate strategies."""

    plans: tuple[_Plan, ...]
    count: int  # candidate rows
    scatter: tuple[tuple[IntArray, IntArray, IntArray], ...]  # per player: rows, cols, sources
    rows: IntArray  # the rows of all scatters, concatenated
    sources: IntArray


def _stage(dims: tuple[int, ...], batches: list[_Batch]) -> _Stage:
    n = len(dims)
    tensor = np.arange(n * int(np.prod(dims))).reshape(n, *dims)
    plans: list[_Plan] = []
    rows: list[list[IntArray]] = [[] for _ in dims]
    cols: list[list[IntArray]] = [[] for _ in dims]
    sources: list[list[IntArray]] = [[] for _ in dims]
    row_offset = weight_offset = 0
    for solve, roots, parts in batches:
        flat = np.concatenate([gather(tensor, o, s) for o, s in parts], axis=1)
        plans.append(_Plan(solve, flat, roots))
        total = flat.shape[1]
        sizes = [s.shape[1] for s in parts[0][1]]
        first = 0
        for order, supports in parts:
            count = supports[0].shape[0]
            profile = first + np.arange(count)[:, None, None]
            root = np.arange(roots)[None, :, None]
            block = weight_offset
            for q, (player, support) in enumerate(zip(order, supports, strict=True)):
                slot = np.arange(sizes[q])[None, None, :]
                shape3 = (count, roots, sizes[q])
                rows[player].append(
                    np.broadcast_to(row_offset + profile * roots + root, shape3).reshape(-1)
                )
                cols[player].append(np.broadcast_to(support[:, None, :], shape3).reshape(-1))
                sources[player].append(
                    (block + ((profile * roots + root) * sizes[q] + slot)).reshape(-1)
                )
                block += total * roots * sizes[q]
            first += count
        weight_offset += total * roots * sum(sizes)
        row_offset += total * roots
    empty = np.empty(0, dtype=np.intp)
    scatter = tuple(
        (
            np.concatenate(r) if r else empty,
            np.concatenate(c) if c else empty,
            np.concatenate(w) if w else empty,
        )
        for r, c, w in zip(rows, cols, sources, strict=True)
    )
    return _Stage(
        tuple(plans),
        row_offset,
        scatter,
        np.concatenate([r for r, _, _ in scatter]),
        np.concatenate([w for _, _, w in scatter]),
    )


def _covered(sizes: tuple[int, ...]) -> bool:
    """Whether the closed-form candidates include every generic equilibrium of these sizes."""
    mixed = sorted(k for k in sizes if k > 1)
    if len(mixed) <= 1:
        return not mixed
    if len(mixed) == 2:
        return mixed[0] == mixed[1]
    return len(sizes) == 3 and mixed in ([2, 2, 2], [2, 2, 3])


class WelfareNashStageSolver:
    """Welfare-maximising Nash equilibrium of stage games of one shape.

    Parameters
    ----------
    shape
        Action counts ``(m_1, ..., m_n)``; any shape, tuned for ``(m, m)`` and ``(3, 3, 3)``.
    tol
        Relative tolerance of the Nash gap (default
        :data:`~gametheory.tolerances.EQUILIBRIUM_TOL`), also the welfare tie tolerance.

    Attributes
    ----------
    fallbacks
        How many calls found no verified candidate among the main closed-form classes.
    searches
        How many of those went on to support search (the (k, k, 2) batch found nothing).

    Notes
    -----
    Calls on payoffs ``(n, m_1, ..., m_n)`` return a :class:`~gametheory.fast.StageSolution`:
    values, product distribution, strategies and measured gap of the selected equilibrium. The
    module docstring defines the equilibria considered and the selection rule.
    """

    def __init__(self, shape: Sequence[int], *, tol: float | None = None) -> None:
        try:
            dims = tuple(int(m) for m in shape)
        except (TypeError, ValueError):
            dims = ()
        if not dims or min(dims) < 1 or list(dims) != list(shape):
            raise InvalidGameError(
                f"`shape` must be positive action counts, one per player; got {shape!r}"
            )
        self._rtol = relative_tol(tol)  # rejects a bad tol now rather than at a call
        self._shape = dims
        self._tol = tol
        self._n = len(dims)
        self.fallbacks = 0
        self.searches = 0
        grid = np.array(list(itertools.product(*(range(m) for m in dims))), dtype=np.intp)
        self._pure = [np.eye(m)[grid[:, i]] for i, m in enumerate(dims)]
        self._tables, self._branch = PureTables.of(dims), pure_branch  # tests swap in the twin
        # Per pure cell, its frozen strategies and distribution (they do not depend on payoffs).
        self._pure_parts: dict[int, tuple[tuple[FloatArray, ...], FloatArray]] = {}
        batches = _batches(dims)
        self._main = _stage(dims, [b for b in batches if b[0] is not _solve_kk2])
        self._late = _stage(dims, [b for b in batches if b[0] is _solve_kk2])
        self._uncovered = [x for x in size_profiles(dims) if not _covered(x)]

    @property
    def shape(self) -> tuple[int, ...]:
        """The action counts this solver was built for."""
        return self._shape

    # -- call ---------------------------------------------------------------------------------

    def __call__(self, payoffs: FloatArray) -> StageSolution:
        """The selected equilibrium of the stage game with payoffs ``(n, m_1, ..., m_n)``."""
        u = stage_payoffs(payoffs, (self._n, *self._shape))
        # Finiteness, bound, regrets and the early exit of NPN-FAST-2 (a pure equilibrium of the
        # largest cell welfare; the first of them, NPN-SEL-1) in one compiled pass, NPN-FAST-5.
        index, bound, regret = self._branch(u, self._tables, self._rtol)
        if index >= 0:
            return self._pure_solution(u, index, float(regret[index]))
        pure = np.flatnonzero(regret <= bound)
        zero = ROUNDING_TOL * magnitude(u)
        strategies = self._mixed_candidates(u, zero, self._main)
        values, gaps = _values_and_gaps(u, strategies)
        ok = np.flatnonzero(gaps <= bound)
        pure_values = u.reshape(self._n, -1)[:, pure].T
        all_values = np.concatenate([pure_values, values[ok]])
        if not all_values.shape[0]:
            return self._fallback(u, bound, zero)
        all_strategies = [
            np.concatenate([p[pure], s[ok]]) for p, s in zip(self._pure, strategies, strict=True)
        ]
        pick = select_max_welfare(all_values.sum(axis=1), all_strategies, tie=bound)
        if pick < pure.size:
            return self._pure_solution(u, int(pure[pick]), float(regret[pure[pick]]))
        index = int(ok[pick - pure.size])
        return _solution(tuple(s[index] for s in strategies), values[index], float(gaps[index]))

    def _pure_solution(self, u: FloatArray, index: int, gap: float) -> StageSolution:
        parts = self._pure_parts.get(index)
        if parts is None:
            parts = self._pure_parts[index] = frozen_profile(tuple(p[index] for p in self._pure))
        values = u.reshape(self._n, -1)[:, index].copy()
        values.setflags(write=False)
        # The read-only strategies and distribution are shared by every answer at this cell.
        return StageSolution(values, parts[1], parts[0], gap)

    def _mixed_candidates(self, u: FloatArray, zero: float, stage: _Stage) -> list[FloatArray]:
        """The mixed candidates that are probability vectors (finite, not negative), clipped."""
        flat = u.reshape(-1)
        weights = []
        for plan in stage.plans:
            for w in plan.solve(flat[plan.flat], zero):
                weights.append(w.reshape(-1))
        if not weights:
            return [np.zeros((0, m)) for m in self._shape]
        every = np.concatenate(weights)
        # A candidate is out if any of its weights is NaN or clearly negative.
        bad_weight = ~(every >= -_NEGATIVE_TOL)
        bad = np.bincount(stage.rows, weights=bad_weight[stage.sources], minlength=stage.count)
        keep = np.flatnonzero(bad == 0)
        out = []
        for m, (rows, cols, sources) in zip(self._shape, stage.scatter, strict=True):
            s = np.zeros((stage.count, m))
            s[rows, cols] = every[sources]
            s = np.clip(s[keep], 0.0, None)
            # A least-norm point of a singular system may not sum to 1, or to anything: its
            # row turns NaN here and fails verification.
            with np.errstate(invalid="ignore", divide="ignore"):
                out.append(s / s.sum(axis=1, keepdims=True))
        return out

    def _fallback(self, u: FloatArray, bound: float, zero: float) -> StageSolution:
        # The explicit fallback chain: (1) the (k, k, 2) closed forms, batched; (2) support
        # search over the support sizes the batched closed forms do not cover; (3) if that
        # finds nothing, the full support search.
        self.fallbacks += 1
        if self._late.plans:
            strategies = self._mixed_candidates(u, zero, self._late)
            values, gaps = _values_and_gaps(u, strategies)
            ok = np.flatnonzero(gaps <= bound)
            if ok.size:
                pick = int(
                    ok[
                        select_max_welfare(
                            values[ok].sum(axis=1), [s[ok] for s in strategies], tie=bound
                        )
                    ]
                )
                return _solution(
                    tuple(s[pick] for s in strategies), values[pick], float(gaps[pick])
                )
        self.searches += 1
        game = NormalFormGame(u)
        first = support_search(
            game, max_equilibria=None, tol=self._tol, rng=np.random.default_rng(0),
            sizes=self._uncovered,
        )  # fmt: skip
        if first.success:
            e = max_welfare(first, tol=self._tol)
            return _solution(e.strategies, e.payoffs, e.gap)
        result = max_welfare_equilibrium(game, tol=self._tol, rng=np.random.default_rng(0))
        if not result.success:
            raise SolverError(
                f"WelfareNashStageSolver{self._shape}: no verified Nash equilibrium among the "
                f"closed-form candidates, and the full support search found none either "
                f"({result.message}); try a larger `tol` or "
                f"gametheory.solvers.support_search.support_search with more `starts`"
            )
        e = result.equilibrium
        return _solution(e.strategies, e.payoffs, e.gap)


def _values_and_gaps(u: FloatArray, strategies: list[FloatArray]) -> tuple[FloatArray, FloatArray]:
    """Expected payoffs ``(N, n)`` and Nash gaps ``(N,)`` of a batch of profiles (NaN-safe).

    A row with a non-finite entry gets the gap ``inf``. Compiled (one pass over the cells per
    candidate); :func:`_values_and_gaps_numpy` is the batched numpy twin the tests compare.
    """
    count = strategies[0].shape[0]
    if not count:
        return np.empty((0, len(strategies))), np.zeros(0)
    offsets = np.cumsum([0, *(s.shape[1] for s in strategies)])
    stacked = np.ascontiguousarray(np.concatenate(strategies, axis=1))
    flat = np.ascontiguousarray(u.reshape(u.shape[0], -1))
    return _values_and_gaps_loop(flat, _cells(u.shape[1:]), stacked, offsets)  # type: ignore[no-any-return]


@functools.cache
def _cells(shape: tuple[int, ...]) -> IntArray:
    """The action profile of each flat cell index, ``(prod(shape), n)``."""
    cells = np.indices(shape).reshape(len(shape), -1).T
    return np.ascontiguousarray(cells, dtype=np.intp)


@compiled
def _values_and_gaps_loop(u: Any, cells: Any, s: Any, offsets: Any) -> Any:
    n, n_cells = u.shape
    count = s.shape[0]
    values = np.empty((count, n))
    gaps = np.zeros(count)
    deviation = np.empty(offsets[n])
    for k in range(count):
        deviation[:] = 0.0
        for c in range(n_cells):
            for i in range(n):
                weight = u[i, c]
                for j in range(n):
                    if j != i:
                        weight *= s[k, offsets[j] + cells[c, j]]
                deviation[offsets[i] + cells[c, i]] += weight
        gap = 0.0
        finite = True
        for i in range(n):
            value = 0.0
            best = -np.inf
            for a in range(offsets[i], offsets[i + 1]):
                value += deviation[a] * s[k, a]
                best = max(best, deviation[a])
                finite = finite and math.isfinite(deviation[a]) and math.isfinite(s[k, a])
            values[k, i] = value
            gap = max(gap, best - value)
        gaps[k] = gap if finite and math.isfinite(gap) else np.inf
    return values, gaps


def _values_and_gaps_numpy(
    u: FloatArray, strategies: list[FloatArray]
) -> tuple[FloatArray, FloatArray]:
    n = len(strategies)
    count = strategies[0].shape[0]
    values = np.empty((count, n))
    gaps = np.zeros(count)
    with np.errstate(invalid="ignore"):
        for i in range(n):
            others = np.ones((count, 1))
            for j in range(n):
                if j != i:
                    others = (others[:, :, None] * strategies[j][:, None, :]).reshape(count, -1)
            axes = (i, *(j for j in range(n) if j != i))
            block = u[i].transpose(axes).reshape(u.shape[i + 1], -1)
            deviation = others @ block.T
            values[:, i] = np.einsum("na,na->n", deviation, strategies[i])
            gaps = np.maximum(gaps, deviation.max(axis=1) - values[:, i])
    gaps = np.where(np.isfinite(gaps), np.maximum(gaps, 0.0), np.inf)
    return values, gaps


def _solution(strategies: tuple[FloatArray, ...], values: FloatArray, gap: float) -> StageSolution:
    frozen, distribution = frozen_profile(strategies)
    out_values = np.array(values, dtype=np.float64)
    out_values.setflags(write=False)
    return StageSolution(out_values, distribution, frozen, gap)
