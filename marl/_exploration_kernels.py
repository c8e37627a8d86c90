"""Compiled loops of :mod:`marl.exploration` (policy: :mod:`gametheory._jit`).

:func:`observe_regrets` is the per-step regret update of
:class:`~marl.exploration.RegretMatchingSelection` and :func:`draw_regret_matching` its draw of
a joint action; :func:`observe_regrets_numpy` and :func:`draw_regret_matching_python` are their
twins (the former code), and the tests hold each pair to the same bits: each regret entry is one
subtraction and one addition on the same operands in both, and a draw adds the same positive
parts left to right and compares the same products.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gametheory._jit import njit
from gametheory.arrays import FloatArray, IntArray

__all__ = [
    "draw_regret_matching",
    "draw_regret_matching_python",
    "observe_regrets",
    "observe_regrets_numpy",
]


@njit
def observe_regrets(
    q: Any, deviations: Any, cumulative: Any, visits: Any, state: int, flat: int
) -> bool:
    """``visits[state] += 1`` and ``cumulative[i, state, b] += q[i, state, deviations[flat, i,
    b]] - q[i, state, flat]``, in place; false (nothing written) if ``state`` is out of range.

    ``q`` is ``(n, S, A)``: each agent's Q values of every state's joint actions.
    """
    n_states = visits.shape[0]
    if state < 0:
        state += n_states
    if not 0 <= state < n_states:
        return False
    visits[state] += 1
    n, width = deviations.shape[1], deviations.shape[2]
    for i in range(n):
        played = q[i, state, flat]
        for b in range(width):
            cumulative[i, state, b] += q[i, state, deviations[flat, i, b]] - played
    return True


def observe_regrets_numpy(
    q: FloatArray, deviations: IntArray, cumulative: FloatArray, visits: IntArray, state: int,
    flat: int,
) -> bool:
    """The numpy twin of :func:`observe_regrets` (an out-of-range ``state`` raises)."""
    visits[state] += 1
    stage = q[:, state]
    rows = np.arange(stage.shape[0])[:, None]
    cumulative[:, state] += stage[rows, deviations[flat]] - stage[:, flat, None]
    return True


@njit
def draw_regret_matching(
    cumulative: Any, state: int, counts: Any, strides: Any, uniforms: Any
) -> int:
    """The flat joint action regret matching draws at ``state`` with ``uniforms[i]`` for agent
    ``i``; ``-1`` (nothing drawn) if ``state`` is out of range or a uniform is not in
    ``[0, 1)``."""
    n_states = cumulative.shape[1]
    if state < 0:
        state += n_states
    if not 0 <= state < n_states:
        return -1
    flat = 0
    for i in range(counts.shape[0]):
        m = counts[i]
        u = uniforms[i]
        if not (u >= 0.0 and u < 1.0):
            return -1
        total = 0.0
        for b in range(m):
            r = cumulative[i, state, b]
            total += r if r > 0.0 else 0.0
        k = m - 1
        if not total > 0.0:
            k = min(int(u * m), m - 1)
        else:
            threshold = u * total
            running = 0.0
            for b in range(m):
                r = cumulative[i, state, b]
                running += r if r > 0.0 else 0.0
                if running > threshold:
                    k = b
                    break
        flat += k * strides[i]
    return flat


def draw_regret_matching_python(
    cumulative: FloatArray, state: int, counts: tuple[int, ...], uniforms: Any
) -> tuple[int, ...]:
    """The twin of :func:`draw_regret_matching`, in plain floats, as a joint action."""
    rows = cumulative[:, state].tolist()
    us = uniforms.tolist() if isinstance(uniforms, np.ndarray) else list(uniforms)
    actions = []
    for i, m in enumerate(counts):
        weights = [r if r > 0.0 else 0.0 for r in rows[i][:m]]
        total = 0.0
        for w in weights:
            total += w
        if not total > 0.0:
            actions.append(min(int(us[i] * m), m - 1))
            continue
        threshold = us[i] * total
        running, k = 0.0, m - 1
        for b, w in enumerate(weights):
            running += w
            if running > threshold:
                k = b
                break
        actions.append(k)
    return tuple(actions)
