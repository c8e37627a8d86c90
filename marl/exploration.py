"""Exploration policies: how a joint-action Q learner picks the actions it plays.

Exploration is separate from the value operator: the operator says what the future is worth,
the exploration policy what to play now. Each policy is bound to one learner (it may keep
per-state statistics) and offers

* ``probabilities(view, s)``: every agent's marginal action probabilities in state ``s``;
* ``sample(view, s, rng)``: a joint action (agents independent, except when a correlated
  equilibrium is sampled as a whole);
* ``observe(view, s, a)``: called with the state and joint action just played, *before* the
  learner updates its Q tables;
* ``state_dict()`` / ``load_state_dict()``: its statistics as plain numpy arrays.

``view`` is the learner (:class:`LearnerView`): its Q tables ``q`` of shape
``(n, S, m_1, ..., m_n)`` and ``stage_solution(s)``, the cached value-operator solution.

Policies
--------
:class:`Uniform`
    every joint action equally likely (off-policy learning, team B of the paper);
:class:`EpsilonGreedy`
    with probability ``epsilon`` a uniform joint action, otherwise the most likely joint
    action of the stage equilibrium;
:class:`EquilibriumSampling`
    a joint action drawn from the stage equilibrium's distribution (mixed with ``epsilon``
    uniform play);
:class:`RegretMatchingSelection`
    regret matching per state (Hart & Mas-Colell 2000, used inside Nash-Q by the seed paper,
    its eq. 13-15), in :mod:`marl.regret_selection`;
:class:`RegretMatchingExplore`
    regret matching mixed with uniform play at the decaying rate ``delta / N(s)**gamma``
    (Hart & Mas-Colell 2001), in :mod:`marl.regret_selection`;
:class:`Greedy`
    each agent's most likely action of its marginal of the stage equilibrium;
:class:`Boltzmann`
    each agent's softmax, at a temperature, of its expected Q values against the others'
    stage-equilibrium marginals;
:class:`FixedRandomTable`
    one joint action per state, drawn from the team's generator at the state's first visit
    and never changed afterwards (a fixed, state-dependent, non-learning policy).

Examples
--------
Rules are built from their registry names (regret matching itself is shown in
:mod:`marl.regret_selection`):

>>> make_exploration("epsilon-greedy:0.2").epsilon
0.2
>>> type(make_exploration("regret-matching")).__name__
'RegretMatchingSelection'
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from gametheory.fast.solution import StageSolution
from gametheory.game import FloatArray
from marl._exploration_base import (
    TIE_TOL,
    Exploration,
    LearnerView,
    _Base,
    _draw,
    _marginals,
)
from marl.markov_game import InvalidConfigurationError
from marl.registry import Registry, UnknownNameError
from marl.regret_selection import RegretMatchingExplore, RegretMatchingSelection

__all__ = [
    "EXPLORATIONS",
    "TIE_TOL",
    "Boltzmann",
    "EpsilonGreedy",
    "EquilibriumSampling",
    "Exploration",
    "ExplorationSpec",
    "FixedRandomTable",
    "Greedy",
    "LearnerView",
    "RegretMatchingExplore",
    "RegretMatchingSelection",
    "Uniform",
    "exploration_parameters",
    "make_exploration",
]

class Uniform(_Base):
    """Every joint action with probability ``1 / (m_1 ... m_n)``."""

    def probabilities(self, view: LearnerView, state: int) -> tuple[FloatArray, ...]:
        return tuple(p.copy() for p in self._uniform)

    def sample(self, view: LearnerView, state: int, rng: np.random.Generator) -> tuple[int, ...]:
        return self._joints[self._uniform_flat(rng)]

    def sample_flat(self, view: LearnerView, state: int, rng: np.random.Generator) -> int:
        return self._uniform_flat(rng)


def _check_epsilon(epsilon: float) -> float:
    x = float(epsilon)
    if not 0.0 <= x <= 1.0:
        raise InvalidConfigurationError(f"`epsilon` must lie in [0, 1]; got {epsilon!r}")
    return x


def _greedy_joint(solution: StageSolution) -> tuple[int, ...]:
    d = solution.distribution
    return tuple(int(k) for k in np.unravel_index(int(np.argmax(d)), d.shape))


class EpsilonGreedy(_Base):
    """With probability ``epsilon`` uniform, else the equilibrium's most likely joint action."""

    def __init__(self, epsilon: float = 0.1) -> None:
        super().__init__()
        self.epsilon = _check_epsilon(epsilon)

    def probabilities(self, view: LearnerView, state: int) -> tuple[FloatArray, ...]:
        greedy = _greedy_joint(view.stage_solution(state))
        out = []
        for i, u in enumerate(self._uniform):
            p = self.epsilon * u
            p[greedy[i]] += 1.0 - self.epsilon
            out.append(p)
        return tuple(out)

    def sample(self, view: LearnerView, state: int, rng: np.random.Generator) -> tuple[int, ...]:
        if rng.random() < self.epsilon:
            return self._uniform_joint(rng)
        return _greedy_joint(view.stage_solution(state))


class EquilibriumSampling(_Base):
    """A joint action drawn from the stage equilibrium (uniform with probability ``epsilon``)."""

    def __init__(self, epsilon: float = 0.0) -> None:
        super().__init__()
        self.epsilon = _check_epsilon(epsilon)

    def probabilities(self, view: LearnerView, state: int) -> tuple[FloatArray, ...]:
        d = view.stage_solution(state).distribution
        n = d.ndim
        out = []
        for i, u in enumerate(self._uniform):
            marginal = d.sum(axis=tuple(j for j in range(n) if j != i))
            out.append(self.epsilon * u + (1.0 - self.epsilon) * marginal)
        return tuple(out)

    def sample(self, view: LearnerView, state: int, rng: np.random.Generator) -> tuple[int, ...]:
        if self.epsilon > 0.0 and rng.random() < self.epsilon:
            return self._uniform_joint(rng)
        d = view.stage_solution(state).distribution.ravel()
        cumulative = np.cumsum(d)
        k = int(np.searchsorted(cumulative, rng.random() * cumulative[-1], side="right"))
        return self._joints[min(k, len(self._joints) - 1)]


class Greedy(_Base):
    """Each agent plays the most likely action of its marginal of the stage equilibrium.

    Ties (within :data:`TIE_TOL`) go to the lowest index. This is the read-out of a learned
    joint-action table as a deterministic policy; it never explores.

    Examples
    --------
    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> d = np.zeros((2, 2)); d[1, 0] = 0.6; d[0, 1] = 0.4
    >>> view = SimpleNamespace(stage_solution=lambda s: SimpleNamespace(distribution=d))
    >>> g = Greedy(); g.bind(1, (2, 2))
    >>> g.sample(view, 0, np.random.default_rng(0))
    (1, 0)
    """

    def greedy(self, view: LearnerView, state: int) -> tuple[int, ...]:
        """The greedy joint action at ``state``."""
        out = []
        for marginal in _marginals(view.stage_solution(state).distribution):
            out.append(int(np.argmax(marginal >= marginal.max() - TIE_TOL)))
        return tuple(out)

    def probabilities(self, view: LearnerView, state: int) -> tuple[FloatArray, ...]:
        out = []
        for b, m in zip(self.greedy(view, state), self.action_counts, strict=True):
            p = np.zeros(m)
            p[b] = 1.0
            out.append(p)
        return tuple(out)

    def sample(self, view: LearnerView, state: int, rng: np.random.Generator) -> tuple[int, ...]:
        return self.greedy(view, state)


class Boltzmann(_Base):
    """Each agent's softmax of its expected Q values at temperature ``temperature``.

    Agent ``i`` plays ``b`` with probability proportional to ``exp(u_i(b) / temperature)``,
    where ``u_i(b) = sum_{a_-i} Q_i(s, b, a_-i) prod_{j != i} sigma_j(a_j)`` is its expected
    joint-action value when the others play their marginals ``sigma_j`` of the stage
    equilibrium (for independent learners, whose tables are ``Q_i(s, b)``, ``u_i(b)`` is the
    table itself). A high temperature approaches uniform play, a low one greedy play on ``u``.

    Examples
    --------
    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> view = SimpleNamespace(q=np.array([[[0.0, np.log(3.0)]]]))  # one agent, own-action Q
    >>> b = Boltzmann(1.0); b.bind(1, (2,))
    >>> [round(float(x), 6) for x in b.probabilities(view, 0)[0]]
    [0.25, 0.75]
    """

    def __init__(self, temperature: float = 0.5) -> None:
        super().__init__()
        t = float(temperature)
        if not (np.isfinite(t) and t > 0.0):
            raise InvalidConfigurationError(
                f"`temperature` must be a positive finite number; got {temperature!r}")
        self.temperature = t

    def expected_values(self, view: LearnerView, state: int) -> list[FloatArray]:
        """``u_i(.)`` of every agent at ``state`` (see the class docstring)."""
        q = np.asarray(view.q)
        n = len(self.action_counts)
        if q.ndim == 3:  # own-action tables (n, S, max m)
            return [np.asarray(q[i, state, :m], dtype=float)
                    for i, m in enumerate(self.action_counts)]
        marginals = _marginals(view.stage_solution(state).distribution)
        out = []
        for i in range(n):
            table = np.asarray(q[i, state], dtype=float)
            # contract the other agents' axes, last first, so axis numbers stay valid
            for j in reversed(range(n)):
                if j != i:
                    table = np.tensordot(table, marginals[j], axes=([j], [0]))
            out.append(table)
        return out

    def probabilities(self, view: LearnerView, state: int) -> tuple[FloatArray, ...]:
        out = []
        for u in self.expected_values(view, state):
            z = np.exp((u - u.max()) / self.temperature)
            out.append(z / z.sum())
        return tuple(out)

    def sample(self, view: LearnerView, state: int, rng: np.random.Generator) -> tuple[int, ...]:
        us = rng.random(len(self.action_counts))
        return tuple(_draw(p, float(u))
                     for p, u in zip(self.probabilities(view, state), us, strict=True))


class FixedRandomTable(_Base):
    """One fixed joint action per state: drawn at the state's first visit, then kept.

    The action of agent ``i`` in state ``s`` is drawn uniformly from the generator the team
    acts with, the first time ``s`` is played, and stored; every later visit, in the same match
    or any later one, plays it again. Unvisited states report uniform probabilities (the law
    of the draw to come). The table is part of :meth:`state_dict`, so a resumed run plays the
    same table. A control: consistent, state-dependent play without any learning.

    Examples
    --------
    >>> import numpy as np
    >>> f = FixedRandomTable(); f.bind(2, (3, 3))
    >>> rng = np.random.default_rng(1)
    >>> first = f.sample(None, 1, rng)
    >>> all(f.sample(None, 1, rng) == first for _ in range(20)), bool(f.drawn[0])
    (True, False)
    """

    def bind(self, n_states: int, action_counts: tuple[int, ...]) -> None:
        super().bind(n_states, action_counts)
        self.table = np.zeros((self.n_states, len(self.action_counts)), dtype=np.int64)
        self.drawn = np.zeros(self.n_states, dtype=bool)

    def probabilities(self, view: LearnerView | None, state: int) -> tuple[FloatArray, ...]:
        if not self.drawn[state]:
            return tuple(p.copy() for p in self._uniform)
        out = []
        for b, m in zip(self.table[state].tolist(), self.action_counts, strict=True):
            p = np.zeros(m)
            p[b] = 1.0
            out.append(p)
        return tuple(out)

    def sample(self, view: LearnerView | None, state: int,
               rng: np.random.Generator) -> tuple[int, ...]:
        if not self.drawn[state]:
            self.table[state] = [min(int(rng.random() * m), m - 1) for m in self.action_counts]
            self.drawn[state] = True
        return tuple(int(b) for b in self.table[state])

    def state_dict(self) -> dict[str, np.ndarray]:
        return {"table": self.table.copy(), "drawn": self.drawn.copy()}

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        for key, target in (("table", self.table), ("drawn", self.drawn)):
            if key not in state or np.shape(state[key]) != target.shape:
                raise InvalidConfigurationError(
                    f"`state['{key}']` must be an array of shape {target.shape}; got "
                    f"{np.shape(state[key]) if key in state else 'nothing'}"
                )
        self.table[...] = state["table"]
        self.drawn[...] = state["drawn"]


@dataclass(frozen=True)
class ExplorationSpec:
    """An exploration rule of :data:`EXPLORATIONS`: ``build(epsilon)`` makes a fresh, unbound
    policy; ``epsilon`` is the number after ``:`` (``default_epsilon`` when none is given, and
    ``None`` for rules that take none).

    A rule with several numbers (or one that is not an exploration rate) names them in
    ``parameters`` with their ``defaults`` and is built by ``build_with(values)`` from
    ``name:x[,y...]``; trailing values may be left out.
    """

    build: Callable[[float | None], Exploration]
    description: str
    takes_epsilon: bool = False
    default_epsilon: float | None = None
    parameters: tuple[str, ...] = ()
    defaults: tuple[float, ...] = ()
    build_with: Callable[[tuple[float, ...]], Exploration] | None = None


#: Every exploration rule: ``name[:epsilon]`` -> how to build it (``docs/extending.md``).
EXPLORATIONS: Registry[ExplorationSpec] = Registry("exploration rule")
EXPLORATIONS.add("uniform", ExplorationSpec(lambda eps: Uniform(), "every joint action alike"))
EXPLORATIONS.add("epsilon-greedy", ExplorationSpec(
    lambda eps: EpsilonGreedy(0.1 if eps is None else eps),
    "uniform with probability epsilon, else the stage equilibrium's likeliest joint action",
    takes_epsilon=True, default_epsilon=0.1,
))
EXPLORATIONS.add("equilibrium", ExplorationSpec(
    lambda eps: EquilibriumSampling(0.0 if eps is None else eps),
    "a joint action drawn from the stage equilibrium (epsilon uniform)",
    takes_epsilon=True, default_epsilon=0.0,
))
EXPLORATIONS.add("regret-matching", ExplorationSpec(
    lambda eps: RegretMatchingSelection(), "regret matching per state (Hart & Mas-Colell)",
))
EXPLORATIONS.add("greedy", ExplorationSpec(
    lambda eps: Greedy(), "each agent's likeliest action of the stage equilibrium's marginal",
))
EXPLORATIONS.add("boltzmann", ExplorationSpec(
    lambda eps: Boltzmann(), "softmax of the expected Q values at ':<temperature>' (0.5)",
    parameters=("temperature",), defaults=(0.5,),
    build_with=lambda v: Boltzmann(v[0]),
))
EXPLORATIONS.add("fixed-random", ExplorationSpec(
    lambda eps: FixedRandomTable(), "one joint action per state, drawn once, never changed",
))
EXPLORATIONS.add("regret-matching-explore", ExplorationSpec(
    lambda eps: RegretMatchingExplore(),
    "regret matching mixed with uniform at delta / N(s)**gamma (':<delta>,<gamma>', 1, 0.2)",
    parameters=("delta", "gamma"), defaults=(1.0, 0.2),
    build_with=lambda v: RegretMatchingExplore(v[0], v[1]),
))


def exploration_parameters(spec: str) -> tuple[str, ExplorationSpec, tuple[float, ...]]:
    """``(name, entry, numbers)`` of a rule spec such as ``"regret-matching-explore:0.5,0.2"``;
    ``numbers`` is empty for a rule that takes none, the epsilon alone for an epsilon rule,
    and every parameter (defaults filled in) for a rule with ``parameters``.

    Raises
    ------
    InvalidConfigurationError
        For an unknown rule, numbers it does not take, or text that is not a number.
    """
    head, sep, tail = str(spec).partition(":")
    try:
        entry = EXPLORATIONS[head]
    except UnknownNameError as exc:
        raise InvalidConfigurationError(f"`spec`: {exc}") from None
    if entry.parameters:
        texts = tail.split(",") if sep else []
        if len(texts) > len(entry.parameters):
            raise InvalidConfigurationError(
                f"the {head!r} rule takes ':{','.join('<' + p + '>' for p in entry.parameters)}'"
                f"; got {spec!r}")
        try:
            given = [float(t) for t in texts]
        except ValueError:
            raise InvalidConfigurationError(f"could not read the numbers in {spec!r}") from None
        return head, entry, tuple(given) + entry.defaults[len(given):]
    if sep and not entry.takes_epsilon:
        raise InvalidConfigurationError(f"the {head!r} rule takes no ':<epsilon>'; got {spec!r}")
    try:
        value = float(tail) if sep else entry.default_epsilon
    except ValueError:
        raise InvalidConfigurationError(f"could not read the number in {spec!r}") from None
    return head, entry, () if value is None else (value,)


def make_exploration(spec: str) -> Exploration:
    """Build the rule named by ``spec``: a name of :data:`EXPLORATIONS`, with ``:<epsilon>``
    for the rules that take one (``uniform``, ``epsilon-greedy[:eps]``, ``equilibrium[:eps]``,
    ``regret-matching``, ``greedy``, ``fixed-random``) and ``:<x>[,<y>]`` for the rules with
    named parameters (``boltzmann[:temperature]``, ``regret-matching-explore[:delta[,gamma]]``).

    Examples
    --------
    >>> make_exploration("epsilon-greedy:0.2").epsilon
    0.2
    >>> make_exploration("regret-matching-explore:0.5").gamma
    0.2
    >>> make_exploration("softmax")
    Traceback (most recent call last):
    ...
    marl.markov_game.InvalidConfigurationError: `spec`: unknown exploration rule 'softmax'; ...
    """
    _, entry, numbers = exploration_parameters(spec)
    if entry.build_with is not None:
        return entry.build_with(numbers)
    return entry.build(numbers[0] if numbers else None)
