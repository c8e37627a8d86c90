"""The first step of :class:`~gametheory.fast.nash.WelfareNashStageSolver`, in one compiled pass.

Every call of the solver starts the same way: check that the payoffs are finite, compute the
bound ``scaled(tol, u)``, the regret of every cell (a pure profile) and its welfare, and decide
whether a pure equilibrium already attains the largest welfare of any cell up to the bound (the
early exit of ``NPN-FAST-2`` in ``proofs_notes/n_player_nash.md``). In learning loops this exit
is taken on nearly every call, and the dozen numpy operations it took cost about a hundred
microseconds on a 3x3x3 game; :func:`pure_branch` does them in one compiled loop over the cells.

It is bit-for-bit the numpy computation, :func:`pure_branch_numpy` (the solver's former code,
kept as the reference the tests compare with, ``NPN-FAST-5``): maxima and minima are exact; the
only roundings are the subtractions ``max - u`` and ``high - low``, the single product
``tol * unit``, the welfare sums (numpy's axis-0 reduction of a C array adds the players' rows in
order, as the loop does) and the two subtractions of the bound, each done once in the same way.
The one thing the order of a maximum can change is the sign of a zero (numpy's reductions and
``numpy.maximum`` do not say which of ``0.0`` and ``-0.0`` they return); a game with a ``-0.0``
payoff is therefore handed to the numpy twin, so the regrets it returns carry numpy's signs.

Examples
--------
>>> tables = PureTables.of((2, 2))
>>> coordination = np.array([[[1.0, 0.0], [0.0, 2.0]], [[1.0, 0.0], [0.0, 2.0]]])
>>> index, bound, regret = pure_branch(coordination, tables, 1e-6)
>>> index, bound, regret.tolist()
(3, 2e-06, [0.0, 2.0, 2.0, 0.0])
>>> pure_branch_numpy(coordination, 1e-6)[0]
3
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from gametheory.arrays import FloatArray, IntArray
from gametheory.errors import InvalidGameError
from gametheory.solvers._support_closed_form import compiled
from gametheory.tolerances import PAYOFF_RESOLUTION, payoff_unit

__all__ = ["NOT_PURE", "PureTables", "frozen_profile", "pure_branch", "pure_branch_numpy"]

#: The index :func:`pure_branch` returns when the early exit does not apply.
NOT_PURE = -1

#: Codes of the compiled loop besides a cell index.
_NOT_FINITE = -2
_SIGNED_ZERO = -3


@dataclass(frozen=True)
class PureTables:
    """Index tables of one game shape: for each flat cell, the cells of each player's line.

    ``lines[c, offsets[i] + a]`` is the flat index of the cell that differs from ``c`` only in
    player ``i``'s action, which is ``a``.
    """

    lines: IntArray  # (cells, sum(shape))
    offsets: IntArray  # (n + 1,)

    @classmethod
    def of(cls, shape: tuple[int, ...]) -> PureTables:
        strides = [int(np.prod(shape[i + 1 :])) for i in range(len(shape))]
        offsets = np.cumsum([0, *shape]).astype(np.intp)
        lines = np.empty((int(np.prod(shape)), int(offsets[-1])), dtype=np.intp)
        for c, cell in enumerate(itertools.product(*(range(m) for m in shape))):
            for i, m in enumerate(shape):
                base = c - cell[i] * strides[i]
                lines[c, offsets[i] : offsets[i + 1]] = base + np.arange(m) * strides[i]
        return cls(lines, offsets)


def pure_branch(u: FloatArray, tables: PureTables, rtol: float) -> tuple[int, float, FloatArray]:
    """``(index, bound, regret)`` of the payoffs ``u`` (C-contiguous ``(n, m_1, ..., m_n)``).

    ``bound`` is ``rtol * payoff_unit(u)``, ``regret`` the flat ``(cells,)`` regrets, and
    ``index`` the pure equilibrium the early exit returns, or :data:`NOT_PURE`. Raises
    :class:`~gametheory.errors.InvalidGameError` on a NaN or infinite payoff.
    """
    flat = u.reshape(u.shape[0], -1)
    index, bound, regret = _pure_branch_loop(
        flat, tables.lines, tables.offsets, rtol, PAYOFF_RESOLUTION
    )
    if index == _NOT_FINITE:
        raise InvalidGameError("`payoffs` must be finite; got NaN or infinity")
    if index == _SIGNED_ZERO:
        return pure_branch_numpy(u, rtol)
    return index, bound, regret


def frozen_profile(strategies: tuple[FloatArray, ...]) -> tuple[tuple[FloatArray, ...], FloatArray]:
    """Read-only copies of ``strategies`` and their read-only product distribution."""
    frozen = []
    for s in strategies:
        s = np.array(s, dtype=np.float64)
        s.setflags(write=False)
        frozen.append(s)
    distribution = frozen[0]
    for s in frozen[1:]:
        distribution = np.multiply.outer(distribution, s)
    distribution = np.array(distribution)
    distribution.setflags(write=False)
    return tuple(frozen), distribution


def pure_branch_numpy(u: FloatArray, rtol: float) -> tuple[int, float, FloatArray]:
    """The numpy twin of :func:`pure_branch` (the solver's original code)."""
    if not np.isfinite(u).all():
        raise InvalidGameError("`payoffs` must be finite; got NaN or infinity")
    n, shape = u.shape[0], u.shape[1:]
    bound = rtol * payoff_unit(u)
    # Pure equilibria: cells where every player is within `bound` of its best response.
    regret: FloatArray = np.zeros(shape)
    for i in range(n):
        regret = np.maximum(regret, u[i].max(axis=i, keepdims=True) - u[i])
    regret = regret.reshape(-1)
    pure = np.flatnonzero(regret <= bound)
    welfare = u.reshape(n, -1).sum(axis=0)
    if pure.size:
        best = welfare[pure].max()
        if best >= welfare.max() - bound:
            index = int(pure[np.flatnonzero(welfare[pure] >= best - bound)[0]])
            return index, bound, regret
    return NOT_PURE, bound, regret


@compiled
def _pure_branch_loop(
    u: Any, lines: Any, offsets: Any, rtol: float, resolution: float
) -> Any:
    n, cells = u.shape
    regret = np.zeros(cells)
    # Finiteness and -0.0 first: the other results are then exactly numpy's.
    for i in range(n):
        for c in range(cells):
            x = u[i, c]
            if not math.isfinite(x):
                return _NOT_FINITE, 0.0, regret
            if x == 0.0 and math.copysign(1.0, x) < 0.0:
                return _SIGNED_ZERO, 0.0, regret
    # payoff_unit: max(max_i (high_i - low_i), resolution * max(max high, -min low)), with
    # Python's max (the first argument unless a later one is larger).
    delta = 0.0
    top = 0.0
    bottom = 0.0
    for i in range(n):
        high = u[i, 0]
        low = u[i, 0]
        for c in range(1, cells):
            x = u[i, c]
            if x > high:
                high = x
            if x < low:
                low = x
        span = high - low
        if i == 0 or span > delta:
            delta = span
        if i == 0 or high > top:
            top = high
        if i == 0 or low < bottom:
            bottom = low
    largest = top
    if -bottom > largest:
        largest = -bottom
    unit = delta
    floor = resolution * largest
    if floor > unit:
        unit = floor
    bound = rtol * unit
    # Regrets (numpy.maximum from 0.0, player by player) and welfare ((u_0 + u_1) + ...).
    any_pure = False
    best = 0.0
    top_welfare = 0.0
    welfare = np.empty(cells)
    for c in range(cells):
        r = 0.0
        w = u[0, c]
        for i in range(n):
            if i:
                w = w + u[i, c]
            line_max = u[i, lines[c, offsets[i]]]
            for k in range(offsets[i] + 1, offsets[i + 1]):
                x = u[i, lines[c, k]]
                if x > line_max:
                    line_max = x
            d = line_max - u[i, c]
            if not r > d:
                r = d
        regret[c] = r
        welfare[c] = w
        if c == 0 or w > top_welfare:
            top_welfare = w
        if r <= bound and (not any_pure or w > best):
            best = w
            any_pure = True
    if not any_pure or not best >= top_welfare - bound:
        return NOT_PURE, bound, regret
    for c in range(cells):
        if regret[c] <= bound and welfare[c] >= best - bound:
            return c, bound, regret
    return NOT_PURE, bound, regret  # pragma: no cover - the best pure cell qualifies
