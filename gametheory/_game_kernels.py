"""The compiled pass of :meth:`~gametheory.game.NormalFormGame.zero_sum` over a float matrix.

Imported on the first zero-sum game built from a float64 array (``import gametheory`` loads no
compiled code). :func:`zero_sum_tensor` writes ``(A, -A)`` into the game's tensor and checks
every entry in the same pass, computing along the way the two numbers a solver asks of the game
first: the largest absolute payoff ``M`` (``payoff_scale``, the ``abs().max()`` of the tensor,
since ``|-a| = |a|``) and the payoff unit ``max(Delta, PAYOFF_RESOLUTION * M)`` of
:func:`~gametheory.tolerances.payoff_unit` (``Delta`` is the range of ``A``, which is also the
range of ``-A``: ``(-min) - (-max)`` rounds as ``max - min``). Both are exact maxima and
differences, so they equal the numpy reductions bit for bit.

Examples
--------
>>> import numpy as np
>>> out = np.empty((2, 1, 2))
>>> zero_sum_tensor(np.array([[1.0, -3.0]]), out), out[1].tolist()
((3.0, 4.0), [[-1.0, 3.0]])
>>> zero_sum_tensor(np.array([[1.0, np.nan]]), out)[0]  # refused: the caller names the entry
-1.0
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gametheory._jit import njit
from gametheory.tolerances import MAX_PAYOFF, PAYOFF_RESOLUTION

__all__ = ["zero_sum_tensor"]


@njit
def zero_sum_tensor(a: Any, out: Any) -> tuple[float, float]:
    """Write ``(a, -a)`` into ``out`` ``(2, m, n)``; return ``(M, payoff unit)``, or
    ``(-1.0, -1.0)`` if an entry is not finite or exceeds ``MAX_PAYOFF`` in absolute value."""
    m, n = a.shape
    largest = 0.0
    high = -np.inf
    low = np.inf
    valid = True
    for i in range(m):
        for j in range(n):
            v = a[i, j]
            out[0, i, j] = v
            out[1, i, j] = -v
            size = abs(v)
            if not size <= MAX_PAYOFF:  # nan fails the comparison, inf exceeds the bound
                valid = False
            if size > largest:
                largest = size
            if v > high:
                high = v
            if v < low:
                low = v
    if not valid:
        return -1.0, -1.0
    return largest, max(high - low, PAYOFF_RESOLUTION * largest)
