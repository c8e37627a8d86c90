"""The dense-simplex solve of :func:`~gametheory.solvers.zero_sum.solve_zero_sum` in one
compiled call.

:func:`minimax_solve` allocates the tableau, writes the minimax program of the payoff matrix
(:func:`~gametheory.solvers._dense_simplex.minimax_setup`: payoffs moved into ``[1, 2]``; von
Stengel 2007, zero-sum games), pivots with the toolkit's one simplex
(:func:`~gametheory.solvers._dense_simplex.simplex_max`, unchanged) and reads the optimal
strategies and both optima off the final tableau::

    maximise   1^T z        subject to  A' z <= 1,   z >= 0      (column player)
    minimise   1^T u        subject to  A'^T u >= 1, u >= 0      (row player)

The column strategy is ``z / 1^T z``, the row strategy ``u / 1^T u`` (``u`` is the objective
row under the slack columns), and both optima equal ``1 / v'``. The read-out is that of the
numpy twin (``zero_sum._dense_simplex(a, twin=True)``; only the order of the additions of the
sums differs), so crossing into compiled code once replaces a tableau allocation, a kernel
call and a dozen small numpy operations per solve. :func:`minimax_solve` does not trust its
answer: :func:`zero_sum_solve`, the default path of ``solve_zero_sum``, adds the constant-sum
check before it and the two-player verification gate after it, in the same compiled call.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gametheory._bimatrix_gap import candidate_gap, normalise, payoff_unit
from gametheory._jit import njit
from gametheory.solvers._dense_simplex import OPTIMAL, minimax_setup, simplex_max
from gametheory.tolerances import PROBABILITY_TOL

__all__ = ["BAD_SOLUTION", "NOT_CONSTANT_SUM", "minimax_into", "minimax_solve", "zero_sum_solve"]

#: Status when the simplex reached an optimal basis whose primal or dual sum is not positive.
BAD_SOLUTION = -1
#: Status when ``A + B`` is not constant: the game is not zero-sum (nothing was solved).
NOT_CONSTANT_SUM = -2


@njit
def minimax_solve(a: Any) -> tuple[int, Any, Any, float, float]:
    """``(status, x, y, primal value, dual value)`` of the normalised game of ``a`` ``(m, n)``.

    ``status`` is the simplex's (``OPTIMAL`` when the rest is meaningful) or
    :data:`BAD_SOLUTION`; the values are ``1 / 1^T z`` and ``1 / 1^T u``, the value of the
    game ``A'`` from the primal and from the dual.
    """
    m, n = a.shape
    x = np.zeros(m)
    y = np.zeros(n)
    status, primal_value, dual_value = minimax_into(a, x, y)
    return status, x, y, primal_value, dual_value


@njit
def minimax_into(a: Any, x: Any, y: Any) -> tuple[int, float, float]:
    """:func:`minimax_solve` writing the strategies into ``x`` and ``y`` (zeros on entry)."""
    m, n = a.shape
    flat = np.ascontiguousarray(a).ravel()
    tableau = np.zeros((m + 1, n + m + 1))
    basis = np.zeros(m, dtype=np.int64)
    minimax_setup(flat, m, n, tableau, basis)
    status = simplex_max(tableau, basis, m, n + m, 50 * (m + n) + 50, False)
    if status != OPTIMAL:
        return status, np.nan, np.nan
    primal = 0.0
    for i in range(m):
        if basis[i] < n:
            y[basis[i]] = tableau[i, n + m]
    for j in range(n):
        primal += y[j]
    dual = 0.0
    for i in range(m):
        x[i] = max(tableau[m, n + i], 0.0)
        dual += x[i]
    if not (primal > 0.0 and dual > 0.0):
        return BAD_SOLUTION, np.nan, np.nan
    for i in range(m):
        x[i] /= dual
    for j in range(n):
        y[j] = max(y[j], 0.0) / primal
    return status, 1.0 / primal, 1.0 / dual


@njit
def zero_sum_solve(
    payoffs: Any, out: Any, rounding_tol: float, relative: float, unit: float
) -> tuple[int, float, float, float, bool, float, float, float, float]:
    """The whole dense-simplex path of ``solve_zero_sum`` on the tensor ``(A, B) = payoffs``.

    1. ``A + B`` must be constant to ``rounding_tol`` times the largest absolute payoff, else
       the status is :data:`NOT_CONSTANT_SUM` (and ``low`` and ``high`` are the range of
       ``A + B``, for the message);
    2. :func:`minimax_into` on ``A``;
    3. the values mapped back to ``A``'s scale, ``(v' - 1) * span + min A``;
    4. the answer verified by the two-player gate of
       :func:`gametheory._bimatrix_gap.verify_bimatrix` (bound ``relative * unit``; a negative
       ``unit`` is computed here), its normalisation and its gap computation called on this
       one candidate in place.

    The checked strategies ``x`` and ``y`` are written into ``out[:m]`` and ``out[m:m + n]``
    (``out`` has at least ``m + n`` entries; zeros unless the status is ``OPTIMAL``): a caller
    that allocates one buffer and returns views of it pays for no boxed array. Returns
    ``(status, value, dual value, gap, kept, bound, unit, low, high)``.
    """
    a = payoffs[0]
    b = payoffs[1]
    m, n = a.shape
    scale = 0.0
    low = np.inf
    high = -np.inf
    a_low = np.inf
    a_high = -np.inf
    for i in range(m):
        for j in range(n):
            scale = max(scale, abs(a[i, j]), abs(b[i, j]))
            total = a[i, j] + b[i, j]
            low = min(low, total)
            high = max(high, total)
            a_low = min(a_low, a[i, j])
            a_high = max(a_high, a[i, j])
    out[: m + n] = 0.0
    if high - low > rounding_tol * scale:
        return NOT_CONSTANT_SUM, np.nan, np.nan, np.inf, False, np.nan, unit, low, high
    x = out[:m]
    y = out[m : m + n]
    status, primal_value, dual_value = minimax_into(a, x, y)
    if status != OPTIMAL:
        x[:] = 0.0
        y[:] = 0.0
        return status, np.nan, np.nan, np.inf, False, np.nan, unit, low, high
    span = a_high - a_low
    span = span if span > 0.0 else 1.0
    # The two-player gate (verify_bimatrix) on this one candidate, in place: the same
    # normalisation and the same gap computation, without its per-call arrays.
    if unit < 0.0:
        unit = payoff_unit(a, b)
    bound = relative * unit
    value = (primal_value - 1.0) * span + a_low
    dual = (dual_value - 1.0) * span + a_low
    if not (normalise(x, x, PROBABILITY_TOL) and normalise(y, y, PROBABILITY_TOL)):
        x[:] = 0.0
        y[:] = 0.0
        return status, value, dual, np.inf, False, bound, unit, low, high
    scratch = np.empty(m + n)
    _, _, gap = candidate_gap(a, b, x, y, scratch[:m], scratch[m:])
    return status, value, dual, gap, gap <= bound, bound, unit, low, high
