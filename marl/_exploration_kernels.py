"""Compiled loops of :mod:`marl.exploration` (policy: :mod:`gametheory._jit`).

:func:`accumulate_regrets` is the per-step regret update of
:class:`~marl.exploration.RegretMatchingSelection`; :func:`accumulate_regrets_numpy` is its
numpy twin (the former code), and the tests hold the two to the same bits (each entry is one
subtraction and one addition on the same operands in both).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gametheory._jit import njit
from gametheory.arrays import FloatArray, IntArray

__all__ = ["accumulate_regrets", "accumulate_regrets_numpy"]


@njit
def accumulate_regrets(stage: Any, deviations: Any, cumulative: Any, flat: int) -> None:
    """``cumulative[i, b] += stage[i, deviations[i, b]] - stage[i, flat]``, in place.

    ``stage`` is ``(n, A)``: each agent's Q values of the joint actions of one state.
    """
    n, width = deviations.shape
    for i in range(n):
        played = stage[i, flat]
        for b in range(width):
            cumulative[i, b] += stage[i, deviations[i, b]] - played


def accumulate_regrets_numpy(
    stage: FloatArray, deviations: IntArray, cumulative: FloatArray, flat: int
) -> None:
    """The numpy twin of :func:`accumulate_regrets`."""
    rows = np.arange(stage.shape[0])[:, None]
    cumulative += stage[rows, deviations] - stage[:, flat, None]
