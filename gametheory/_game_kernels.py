"""The compiled passes of :meth:`~gametheory.game.NormalFormGame.zero_sum` and
:meth:`~gametheory.game.NormalFormGame.from_bimatrix` over float matrices.

Imported on the first two-player game built from float64 arrays (``import gametheory`` loads
no compiled code). :func:`zero_sum_tensor` writes ``(A, -A)`` and :func:`bimatrix_tensor`
``(A, B)`` into the game's tensor and check every entry in the same pass, computing along the
way the two numbers a solver asks of the game first: the largest absolute payoff ``M``
(``payoff_scale``, the ``abs().max()`` of the tensor) and the payoff unit
``max(Delta, PAYOFF_RESOLUTION * M)`` of :func:`~gametheory.tolerances.payoff_unit` (``Delta``
is the larger of the two players' payoff ranges; for ``(A, -A)`` both are the range of ``A``,
since ``(-min) - (-max)`` rounds as ``max - min``). All are exact maxima and differences, so
they equal the numpy reductions bit for bit.

Examples
--------
>>> import numpy as np
>>> out = np.empty((2, 1, 2))
>>> zero_sum_tensor(np.array([[1.0, -3.0]]), out), out[1].tolist()
((3.0, 4.0), [[-1.0, 3.0]])
>>> zero_sum_tensor(np.array([[1.0, np.nan]]), out)[0]  # refused: the caller names the entry
-1.0
>>> bimatrix_tensor(np.array([[1.0, -3.0]]), np.array([[0.5, 2.0]]), out), out[1].tolist()
((3.0, 4.0), [[0.5, 2.0]])
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gametheory._jit import njit
from gametheory.tolerances import MAX_PAYOFF, PAYOFF_RESOLUTION

__all__ = ["bimatrix_tensor", "zero_sum_tensor"]


@njit
def zero_sum_tensor(a: Any, out: Any) -> tuple[float, float]:
    """Write ``(a, -a)`` into ``out`` ``(2, m, n)``; return ``(M, payoff unit)``, or
    ``(-1.0, -1.0)`` if an entry is not finite or exceeds ``MAX_PAYOFF`` in absolute value."""
    return _two_player_pass(a, a, True, out)


@njit
def bimatrix_tensor(a: Any, b: Any, out: Any) -> tuple[float, float]:
    """Write ``(a, b)`` into ``out`` ``(2, m, n)``; return ``(M, payoff unit)``, or
    ``(-1.0, -1.0)`` if an entry is not finite or exceeds ``MAX_PAYOFF`` in absolute value."""
    return _two_player_pass(a, b, False, out)


@njit
def _two_player_pass(a: Any, b: Any, negate: bool, out: Any) -> tuple[float, float]:
    """The pass of both kernels: the column player's payoff is ``-a`` if ``negate``, else
    ``b``."""
    m, n = a.shape
    largest = 0.0
    a_high = -np.inf
    a_low = np.inf
    b_high = -np.inf
    b_low = np.inf
    valid = True
    for i in range(m):
        for j in range(n):
            v = a[i, j]
            w = -v if negate else b[i, j]
            out[0, i, j] = v
            out[1, i, j] = w
            size_v = abs(v)
            size_w = abs(w)
            if not (size_v <= MAX_PAYOFF and size_w <= MAX_PAYOFF):  # nan fails, inf exceeds
                valid = False
            largest = max(largest, size_v, size_w)
            a_high = max(a_high, v)
            a_low = min(a_low, v)
            b_high = max(b_high, w)
            b_low = min(b_low, w)
    if not valid:
        return -1.0, -1.0
    return largest, max(a_high - a_low, b_high - b_low, PAYOFF_RESOLUTION * largest)
