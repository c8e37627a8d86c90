"""Compiled loops of :mod:`marl.learners.joint_q` (policy: :mod:`gametheory._jit`).

:func:`q_update` is the per-step table update of :meth:`JointQLearner.observe_flat
<marl.learners.joint_q.JointQLearner.observe_flat>`; :func:`q_update_numpy` is its numpy twin
(the former code), and the tests hold the two to the same bits: each entry is computed by the
same IEEE operations on the same operands in the same order (no reduction is involved, and
Numba does not contract a product and a sum into one fused multiply-add unless told to).
"""

from __future__ import annotations

from typing import Any

from gametheory._jit import njit
from gametheory.arrays import FloatArray

__all__ = ["q_update", "q_update_numpy"]


@njit
def q_update(
    q: Any, values: Any, state: int, flat: int, rewards: Any, next_state: int, bootstrap: bool,
    alpha: float, scale: float, gamma: float,
) -> None:
    """``q[state, flat] += alpha (scale r + gamma values[next_state] - q[state, flat])``.

    ``q`` is ``(S, A, n)``; the ``gamma`` term is left out when ``bootstrap`` is false.
    """
    for i in range(q.shape[2]):
        target = scale * rewards[i]
        if bootstrap:
            target = target + gamma * values[next_state, i]
        old = q[state, flat, i]
        q[state, flat, i] = old + alpha * (target - old)


def q_update_numpy(
    q: FloatArray, values: FloatArray, state: int, flat: int, rewards: FloatArray,
    next_state: int, bootstrap: bool, alpha: float, scale: float, gamma: float,
) -> None:
    """The numpy twin of :func:`q_update` (it also broadcasts a reward array of another
    shape, and keeps the dtype of a ``float32`` reward array in the target)."""
    target = scale * rewards
    if bootstrap:
        target = target + gamma * values[next_state]
    row = q[state, flat]
    row += alpha * (target - row)
