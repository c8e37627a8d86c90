"""Regret matching per state: the exploration rules of :mod:`marl.exploration` that play
Hart & Mas-Colell's regret matching on a learner's own joint-action Q estimates (their compiled
loops are :mod:`marl._exploration_kernels`).

Policies
--------
:class:`RegretMatchingSelection`
    regret matching per state (Hart & Mas-Colell 2000, used inside Nash-Q by the seed paper,
    its eq. 13-15). Agent ``i`` keeps, for every state ``s``, the *average regret*
    ``R_i(s, b) = (1/N(s)) sum_{k <= N(s)} [Q_i^k(s, b, a_-i^k) - Q_i^k(s, a^k)]`` over the
    ``N(s)`` visits of ``s``, where ``a^k`` is the joint action played at the ``k``-th visit
    and ``Q^k`` the agent's own joint-action estimate at that time. Counterfactual payoffs
    come from the Q table, not from immediate rewards, which are zero almost everywhere in
    soccer. The policy stores the sum over the visits and divides by ``N(s)`` on reading: the
    probabilities are ratios, so they use the sum directly, and a regret that is exactly zero
    stays exactly zero (an incremental mean ``R <- R + (d - R) / N`` leaves round-off such as
    ``1e-17`` where the matrix regret matcher has 0, and would then play differently). Actions
    are drawn with
    probability ``[R_i(s, b)]^+ / sum_c [R_i(s, c)]^+`` and uniformly when no regret is
    positive. The seed paper's eq. 15 divides the regrets themselves, without the positive
    part; negative "probabilities" would follow, so the positive part of Hart & Mas-Colell's
    rule is restored here (``proofs_notes/markov_learning.md``, RM-STATE-1).
:class:`RegretMatchingExplore`
    regret matching mixed with uniform play at the decaying rate ``delta / N(s)**gamma``
    (Hart & Mas-Colell 2001), so that it keeps trying every joint action.

Examples
--------
>>> import numpy as np
>>> rm = RegretMatchingSelection()
>>> rm.bind(1, (2, 2))
>>> rm.cumulative[0, 0] = [1.0, -2.0]
>>> rm.cumulative[1, 0] = [-1.0, 0.0]
>>> [p.tolist() for p in rm.probabilities(None, 0)]
[[1.0, 0.0], [0.5, 0.5]]
"""

from __future__ import annotations

import numpy as np

from gametheory.game import FloatArray
from marl._exploration_base import LearnerView, _Base, _draw
from marl._exploration_kernels import (
    draw_regret_matching,
    draw_regret_matching_python,
    observe_regrets,
    observe_regrets_numpy,
)
from marl.markov_game import InvalidConfigurationError

__all__ = ["RegretMatchingExplore", "RegretMatchingSelection"]


class RegretMatchingSelection(_Base):
    """Regret matching per state on the agents' own joint-action Q estimates (see module doc).

    Attributes
    ----------
    cumulative
        ``(n, S, max_i m_i)`` regrets summed over the visits (entries beyond ``m_i`` stay 0).
    visits
        ``(S,)`` number of visits ``N(s)`` observed so far.
    """

    def bind(self, n_states: int, action_counts: tuple[int, ...]) -> None:
        super().bind(n_states, action_counts)
        n, width = len(self.action_counts), max(self.action_counts)
        self.cumulative = np.zeros((n, self.n_states, width))
        self.visits = np.zeros(self.n_states, dtype=np.int64)
        # _deviations[a, i, b]: flat index of the joint action a with agent i's action set to b
        # (b < m_i; a itself beyond m_i, so those entries of the regret stay exactly zero)
        strides = [int(np.prod(self.action_counts[i + 1 :])) for i in range(n)]
        deviations = np.empty((len(self._joints), n, width), dtype=np.intp)
        for a, joint in enumerate(self._joints):
            for i, m in enumerate(self.action_counts):
                base = a - joint[i] * strides[i]
                deviations[a, i, :m] = base + strides[i] * np.arange(m)
                deviations[a, i, m:] = a
        self._deviations = deviations
        self._counts = np.array(self.action_counts, dtype=np.int64)
        self._strides = np.array(strides, dtype=np.int64)
        self._q_seen: FloatArray | None = None
        self._q_rows: FloatArray | None = None
        self._q_compiled = False

    @property
    def regrets(self) -> FloatArray:
        """``(n, S, max_i m_i)`` the average regrets ``R_i(s, b)`` (0 in unvisited states)."""
        return self.cumulative / np.maximum(self.visits, 1)[None, :, None]

    def probabilities(self, view: LearnerView | None, state: int) -> tuple[FloatArray, ...]:
        out = []
        for i, m in enumerate(self.action_counts):
            positive = np.maximum(self.cumulative[i, state, :m], 0.0)
            total = positive.sum()
            out.append(positive / total if total > 0.0 else self._uniform[i].copy())
        return tuple(out)

    def sample(self, view: LearnerView, state: int, rng: np.random.Generator) -> tuple[int, ...]:
        uniforms = rng.random(len(self.action_counts))
        # sample_with's compiled pass without its checks: these uniforms are float64 in [0, 1)
        flat = draw_regret_matching(self.cumulative, state, self._counts, self._strides, uniforms)
        return self._joints[flat] if flat >= 0 else self.sample_with(state, uniforms)

    def sample_with(self, state: int, uniforms: FloatArray) -> tuple[int, ...]:
        """The joint action drawn with one uniform number in ``[0, 1)`` per agent.

        Agent ``i`` plays the smallest ``b`` with ``sum_{c <= b} w(c) > u_i sum_c w(c)`` for the
        weights ``w = [R_i(s, .)]^+`` (all ones when none is positive), the rule of
        :func:`marl.matrix.base.sample_from_weights`.
        """
        # RM-STATE-5: one compiled pass; the plain-float twin (the former code) takes the rest
        # (other containers, uniforms outside [0, 1), a bad state, which it reports)
        if (type(uniforms) is np.ndarray and uniforms.dtype == np.float64
                and uniforms.ndim == 1 and uniforms.shape[0] >= len(self.action_counts)):
            flat = draw_regret_matching(self.cumulative, state, self._counts, self._strides,
                                        uniforms)
            if flat >= 0:
                return self._joints[flat]
        return draw_regret_matching_python(self.cumulative, state, self.action_counts, uniforms)

    def observe(self, view: LearnerView, state: int, joint_action: tuple[int, ...]) -> None:
        flat = self._flat[joint_action]
        q = view.q
        if q is not self._q_seen:
            # (n, S, A) once per table: the learner hands out one read-only view of its tables
            rows = q.reshape(len(self.action_counts), self.n_states, -1)
            viewed = q.dtype == np.float64 and np.may_share_memory(rows, q)
            self._q_seen, self._q_rows, self._q_compiled = q, rows, viewed
        # += Q_i(s, b, a_-i) - Q_i(s, a) and the visit, one compiled pass (RM-STATE-4); a copied
        # reshape or another dtype, or a bad state (which it reports), takes the numpy twin
        if not (self._q_compiled and observe_regrets(
                self._q_rows, self._deviations, self.cumulative, self.visits, state, flat)):
            observe_regrets_numpy(q.reshape(len(self.action_counts), self.n_states, -1),
                                  self._deviations, self.cumulative, self.visits, state, flat)

    def state_dict(self) -> dict[str, np.ndarray]:
        return {"cumulative": self.cumulative.copy(), "visits": self.visits.copy()}

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        for key, target in (("cumulative", self.cumulative), ("visits", self.visits)):
            if key not in state or np.shape(state[key]) != target.shape:
                raise InvalidConfigurationError(
                    f"`state['{key}']` must be an array of shape {target.shape}; got "
                    f"{np.shape(state[key]) if key in state else 'nothing'}"
                )
        self.cumulative[...] = state["cumulative"]
        self.visits[...] = state["visits"]


class RegretMatchingExplore(RegretMatchingSelection):
    """Regret matching per state mixed with uniform play at a rate decaying in the visits.

    Agent ``i`` plays ``p_i = (1 - e) RM_i(s) + e / m_i`` with ``e = min(1, delta /
    N(s)**gamma)``, ``RM_i(s)`` the regret-matching probabilities of
    :class:`RegretMatchingSelection` and ``N(s)`` the visits of ``s`` so far. This is the
    exploration term of Hart & Mas-Colell's reinforcement procedure ("A reinforcement
    procedure leading to correlated equilibrium", in *Economics Essays*, Springer 2001,
    pp. 181-200), whose rate ``delta / t**gamma`` with ``0 < gamma < 1/4`` keeps every action
    played while vanishing in the limit.

    Why this variant. Plain regret matching on Q tables collapses: once one behaviour has
    positive regret and the others none, the robot plays it with probability 1 and the other
    joint actions of the state are never tried again, so their Q entries never move and
    Nash-Q's condition that every state and joint action be updated infinitely often (Hu &
    Wellman 2003) fails. With the mixing, each joint action of an ``n``-robot team has
    probability at least ``(e / m)**n`` per visit; with ``n = 3`` and ``gamma <= 1/3`` the sum
    of ``N**(-3 gamma)`` over the visits diverges, so by Lévy's conditional Borel-Cantelli
    lemma every joint action of a state visited infinitely often is tried infinitely often,
    while ``e -> 0`` makes the play approach regret matching. Discounted regrets would keep
    the rule responsive but not guarantee coverage; optimistic initial values would change
    the learned values themselves. The default ``gamma = 0.2`` meets both Hart & Mas-Colell's
    bound and the coverage bound; ``delta = 1`` plays uniformly at a state's first visit.

    Examples
    --------
    >>> rm = RegretMatchingExplore(delta=0.5, gamma=0.25)
    >>> rm.bind(1, (2,))
    >>> rm.cumulative[0, 0] = [4.0, -1.0]
    >>> rm.visits[0] = 16  # e = 0.5 / 16**0.25 = 0.25
    >>> [float(x) for x in rm.probabilities(None, 0)[0]]
    [0.875, 0.125]
    """

    def __init__(self, delta: float = 1.0, gamma: float = 0.2) -> None:
        super().__init__()
        d, g = float(delta), float(gamma)
        if not 0.0 < d <= 1.0:
            raise InvalidConfigurationError(f"`delta` must lie in (0, 1]; got {delta!r}")
        if not 0.0 < g < 1.0:
            raise InvalidConfigurationError(f"`gamma` must lie in (0, 1); got {gamma!r}")
        self.delta, self.gamma = d, g

    def rate(self, state: int) -> float:
        """The mixing weight ``e = min(1, delta / N(s)**gamma)`` at ``state``."""
        return min(1.0, self.delta / max(1, int(self.visits[state])) ** self.gamma)

    def probabilities(self, view: LearnerView | None, state: int) -> tuple[FloatArray, ...]:
        e = self.rate(state)
        return tuple((1.0 - e) * p + e * u
                     for p, u in zip(super().probabilities(view, state), self._uniform,
                                     strict=True))

    def sample(self, view: LearnerView, state: int, rng: np.random.Generator) -> tuple[int, ...]:
        us = rng.random(len(self.action_counts))
        return tuple(_draw(p, float(u))
                     for p, u in zip(self.probabilities(view, state), us, strict=True))
