"""The joint-action Q learner: Nash-Q, CE-Q, CCE-Q, Friend-Q, Foe-Q and Minimax-Q in one class.

Multiagent Q-learning in the form of Greenwald & Hall (2003): the learner keeps, for every
agent ``i``, a table ``Q_i(s, a)`` over states and *joint* actions, and after the joint action
``a`` in state ``s`` yields rewards ``r`` and next state ``s'`` it updates, for every agent,

.. code-block:: text

    Q_i(s, a) <- (1 - alpha) Q_i(s, a) + alpha [ c r_i + gamma V_i(s') ]

with ``V_i(s') = 0`` when the step ended the episode, ``c = 1 - gamma`` when ``reward_scaling``
is on (Greenwald & Hall's normalisation, which keeps ``Q`` on the scale of the rewards) and
``c = 1`` otherwise, and ``alpha`` from a learning-rate schedule. ``V(s')`` is the value of the
stage game ``(Q_1(s'), ..., Q_n(s'))`` under a value operator (:mod:`marl.stage`): Nash for
Nash-Q (Hu & Wellman 2003; the seed paper's eq. 10-12), a correlated equilibrium for CE-Q,
``max`` of one's own table for Friend-Q, maximin for Foe-Q, the minimax value for Minimax-Q
(Littman 1994).

Caching. A stage value depends only on the Q tables of its state, and one update changes one
state. The learner keeps the operator's solution of every state with a dirty flag; an update
of ``Q(s, .)`` dirties ``s`` only, and a solution is recomputed when it is needed and dirty.
Steps whose next state has not changed since it was last solved (and every step that ends
the episode) need no solve.

Action selection is delegated to an exploration policy (:mod:`marl.exploration`): uniform,
epsilon-greedy or sampling on the stage equilibrium, or regret matching per state.

Scaling: tables of ``n * S * m_1 ... m_n`` floats; a few thousand states of 27 joint actions
(the soccer case study) take a few megabytes. The cost per step is one stage solve when the
next state is dirty, plus a few microseconds of bookkeeping.

Examples
--------
>>> import numpy as np
>>> from gametheory.game import NormalFormGame
>>> from marl.envs import RepeatedGame
>>> pd = NormalFormGame.from_bimatrix([[3, 0], [5, 1]], [[3, 5], [0, 1]])
>>> env = RepeatedGame(pd, episodic=True)
>>> learner = JointQLearner(env.n_states, env.action_counts, "friend", gamma=0.9)
>>> learner.observe(0, (1, 0), np.array([5.0, 0.0]), 0, True)
>>> learner.q[:, 0].tolist()
[[[0.0, 0.0], [5.0, 0.0]], [[0.0, 0.0], [0.0, 0.0]]]
>>> learner.state_values(0)
array([5., 0.])
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

from gametheory.fast.solution import StageSolution
from gametheory.game import FloatArray
from marl.exploration import Exploration, Uniform
from marl.learners._joint_q_kernels import q_update, q_update_numpy
from marl.learners._state import check_state_arrays
from marl.learners.learning_rates import InverseVisits, LearningRate
from marl.markov_game import DEFAULT_GAMMA, InvalidConfigurationError, check_joint_action
from marl.operators import make_operator
from marl.stage import ValueOperator

__all__ = ["JointQLearner"]

_FLOAT64 = np.dtype(np.float64)


def _check_sizes(n_states: int, action_counts: Sequence[int]) -> tuple[int, tuple[int, ...]]:
    if int(n_states) < 1:
        raise InvalidConfigurationError(f"`n_states` must be at least 1; got {n_states!r}")
    counts = tuple(int(m) for m in action_counts)
    if not counts or min(counts) < 1:
        raise InvalidConfigurationError(
            f"`action_counts` must be positive action counts, one per agent; got {action_counts!r}"
        )
    return int(n_states), counts


def _check_gamma(gamma: float) -> float:
    g = float(gamma)
    if not 0.0 <= g < 1.0:
        raise InvalidConfigurationError(f"`gamma` must lie in [0, 1); got {gamma!r}")
    return g


class JointQLearner:
    """Joint-action Q-learning with a value operator (see the module docstring).

    Parameters
    ----------
    n_states
        Number of states ``S``.
    action_counts
        ``(m_1, ..., m_n)`` of the agents the learner controls.
    operator
        A :class:`~marl.stage.ValueOperator` built for ``action_counts``, or its spec for
        :func:`~marl.stage.make_operator` (``"nash"``, ``"ce:utilitarian"``, ``"foe"``, ...).
    gamma
        Discount factor in ``[0, 1)``.
    learning_rate
        A schedule ``alpha(visits, step)``; default ``1 / n(s, a)``.
    exploration
        An unbound exploration policy (bound here); default :class:`~marl.exploration.Uniform`.
    reward_scaling
        Multiply rewards by ``1 - gamma`` (Greenwald & Hall).
    initial_q
        A number, or an array ``(n, S, m_1, ..., m_n)``, for the initial tables.

    Attributes
    ----------
    q
        ``(n, S, m_1, ..., m_n)`` the Q tables (a read-only view; :meth:`load_state_dict`
        sets them).
    visits
        ``(S, m_1, ..., m_n)`` how often each state and joint action was updated.
    steps
        Number of updates so far.
    solves
        Number of stage solves so far.
    """

    def __init__(
        self,
        n_states: int,
        action_counts: Sequence[int],
        operator: ValueOperator | str,
        *,
        gamma: float = DEFAULT_GAMMA,
        learning_rate: LearningRate | None = None,
        exploration: Exploration | None = None,
        reward_scaling: bool = False,
        initial_q: float | ArrayLike = 0.0,
    ) -> None:
        self.n_states, self.action_counts = _check_sizes(n_states, action_counts)
        self.n_agents = len(self.action_counts)
        self._reward_shape = (self.n_agents,)
        if isinstance(operator, str):
            operator = make_operator(operator, self.action_counts)
        if tuple(operator.shape) != self.action_counts:
            raise InvalidConfigurationError(
                f"`operator` must be built for action counts {self.action_counts}; got one for "
                f"{tuple(operator.shape)}"
            )
        self.operator = operator
        self.gamma = _check_gamma(gamma)
        if learning_rate is not None and not callable(learning_rate):
            raise InvalidConfigurationError(
                f"`learning_rate` must be a schedule alpha(visits, step) such as InverseVisits() "
                f"(make_learning_rate parses 'inverse', 'constant:<alpha>', 'decay:<floor>'); "
                f"got {learning_rate!r}"
            )
        self.learning_rate: LearningRate = learning_rate or InverseVisits()
        if exploration is not None and not hasattr(exploration, "bind"):
            raise InvalidConfigurationError(
                f"`exploration` must be an exploration policy such as Uniform() or "
                f"RegretMatchingSelection() (make_exploration parses their names); got "
                f"{exploration!r}"
            )
        self.exploration: Exploration = exploration if exploration is not None else Uniform()
        self.exploration.bind(self.n_states, self.action_counts)
        self.reward_scaling = bool(reward_scaling)
        self._scale = 1.0 - self.gamma if self.reward_scaling else 1.0
        n_joint = int(np.prod(self.action_counts))
        full = (self.n_agents, self.n_states, *self.action_counts)
        # stored (S, A, n) so that one update touches one contiguous row
        self._q = np.zeros((self.n_states, n_joint, self.n_agents))
        # one writable and one read-only view, built once: a write through `q` would bypass
        # the dirty flags and leave stale stage values, and the hot path reads `q` every step
        self._q_writable = np.moveaxis(
            self._q.reshape((self.n_states, *self.action_counts, self.n_agents)), -1, 0
        )
        self._q_view = self._q_writable.view()
        self._q_view.flags.writeable = False
        self._q_writable[...] = self._initial(initial_q, full)
        self._joints = [tuple(int(x) for x in a) for a in np.ndindex(*self.action_counts)]
        self._flat_of = {joint: k for k, joint in enumerate(self._joints)}
        self._visits = np.zeros((self.n_states, n_joint), dtype=np.int64)
        self._values = np.zeros((self.n_states, self.n_agents))
        self._dirty = np.ones(self.n_states, dtype=bool)
        self._solutions: list[StageSolution | None] = [None] * self.n_states
        self._stage_shape = (self.n_agents, *self.action_counts)
        self._strides = tuple(
            int(np.prod(self.action_counts[i + 1 :])) for i in range(self.n_agents)
        )
        self.steps = 0
        self.solves = 0

    @staticmethod
    def _initial(initial_q: float | ArrayLike, full: tuple[int, ...]) -> FloatArray:
        array = np.asarray(initial_q, dtype=float)
        if array.ndim != 0 and array.shape != full:
            raise InvalidConfigurationError(
                f"`initial_q` must be a number or an array of shape {full}; got {array.shape}"
            )
        if not np.isfinite(array).all():
            raise InvalidConfigurationError("`initial_q` must be finite")
        return np.broadcast_to(array, full)

    # -- reading the tables ------------------------------------------------------------------

    @property
    def q(self) -> FloatArray:
        return self._q_view

    @property
    def visits(self) -> np.ndarray:
        return self._visits.reshape((self.n_states, *self.action_counts))

    def flat_action(self, joint_action: Sequence[int]) -> int:
        """The C-order index of a joint action."""
        return sum(a * s for a, s in zip(joint_action, self._strides, strict=True))

    def q_value(self, state: int, joint_action: Sequence[int], agent: int) -> float:
        """``Q_agent(state, joint_action)``."""
        return float(self._q[state, self.flat_action(joint_action), agent])

    def stage_solution(self, state: int) -> StageSolution:
        """The value operator's solution of the stage game at ``state`` (cached)."""
        if self._dirty[state]:
            self._solve(state)
        solution = self._solutions[state]
        if solution is None:  # pragma: no cover - _solve always stores one
            raise RuntimeError(f"no stage solution stored for state {state}")
        return solution

    def state_values(self, state: int) -> FloatArray:
        """``V_i(state)`` for every agent (a copy)."""
        if self._dirty[state]:
            self._solve(state)
        return self._values[state].copy()

    def values(self) -> FloatArray:
        """``(S, n)``: every state's stage value (solving the dirty states)."""
        for s in np.flatnonzero(self._dirty):
            self._solve(int(s))
        return self._values.copy()

    def _solve(self, state: int) -> None:
        stage = self._q[state].T.reshape(self._stage_shape)
        solution = self.operator(np.ascontiguousarray(stage))
        self._solutions[state] = solution
        self._values[state] = solution.values
        self._dirty[state] = False
        self.solves += 1

    # -- policies ----------------------------------------------------------------------------

    def action_probabilities(self, state: int) -> tuple[FloatArray, ...]:
        """Every agent's probabilities of its actions under the exploration policy."""
        return self.exploration.probabilities(self, state)

    def greedy_policy(self, states: Sequence[int] | None = None) -> np.ndarray:
        """``(n, len(states))``: each agent's most likely action in the stage solutions.

        The most likely action of an agent's marginal of the solution's distribution (first
        index on ties), for ``states`` (default all, which solves every dirty state; pass the
        visited states to keep it cheap on large state spaces).
        """
        chosen = range(self.n_states) if states is None else [int(s) for s in states]
        out = np.zeros((self.n_agents, len(chosen)), dtype=np.intp)
        axes = range(self.n_agents)
        for k, s in enumerate(chosen):
            d = self.stage_solution(s).distribution
            for i in axes:
                marginal = d.sum(axis=tuple(j for j in axes if j != i))
                out[i, k] = int(np.argmax(marginal))
        return out

    def behaviour_policy(self, states: Sequence[int] | None = None) -> FloatArray:
        """``(n, len(states), max m)``: the exploration policy's probabilities (default all)."""
        chosen = range(self.n_states) if states is None else [int(s) for s in states]
        out = np.zeros((self.n_agents, len(chosen), max(self.action_counts)))
        for k, s in enumerate(chosen):
            for i, p in enumerate(self.action_probabilities(s)):
                out[i, k, : p.shape[0]] = p
        return out

    # -- acting and learning -----------------------------------------------------------------

    def act(self, state: int, rng: np.random.Generator) -> tuple[int, ...]:
        """The joint action the exploration policy picks in ``state``."""
        return self.exploration.sample(self, state, rng)

    def act_flat(self, state: int, rng: np.random.Generator) -> int:
        """:meth:`act` as a flat (C-order) joint-action index."""
        return self.exploration.sample_flat(self, state, rng)

    def observe(
        self,
        state: int,
        joint_action: Sequence[int],
        rewards: ArrayLike,
        next_state: int,
        done: bool,
    ) -> None:
        """Learn from ``joint_action`` in ``state`` giving ``rewards`` and ``next_state``."""
        flat = self._flat_of.get(tuple(joint_action))
        if flat is None:  # not a joint action of this learner: say which part is wrong
            check_joint_action(joint_action, self.action_counts)
            flat = self.flat_action(joint_action)
        r = np.asarray(rewards, dtype=float)
        if r.shape != self._reward_shape:  # numpy would broadcast a scalar to every agent
            raise InvalidConfigurationError(
                f"`rewards` must hold one reward per agent ({self.n_agents}); got {rewards!r}"
            )
        self.observe_flat(state, flat, r, next_state, done)

    def observe_flat(
        self, state: int, flat_action: int, rewards: FloatArray, next_state: int, done: bool
    ) -> None:
        """:meth:`observe` with a flat joint action and ``rewards`` already a float array."""
        self.exploration.observe(self, state, self._joints[flat_action])
        visits = self._visits.item(state, flat_action) + 1
        self._visits[state, flat_action] = visits
        alpha = self.learning_rate(visits, self.steps)
        if not done and self._dirty[next_state]:
            self._solve(next_state)
        # JQ-UPDATE-2: one compiled pass, the same bits as the numpy twin (the former code),
        # which still takes rewards the kernel would read wrongly (another shape or dtype)
        update = q_update if (
            type(rewards) is np.ndarray and rewards.dtype is _FLOAT64
            and rewards.shape == self._reward_shape
        ) else q_update_numpy
        update(self._q, self._values, state, flat_action, rewards, next_state, not done, alpha,
               self._scale, self.gamma)
        self._dirty[state] = True
        self.steps += 1

    def check_step(
        self, state: int, joint_action: Sequence[int], rewards: ArrayLike, next_state: int
    ) -> None:
        """Validate the arguments of :meth:`observe` (which does not, for speed)."""
        for name, s in (("state", state), ("next_state", next_state)):
            if not 0 <= int(s) < self.n_states:
                raise InvalidConfigurationError(
                    f"`{name}` must be a state 0..{self.n_states - 1}; got {s}"
                )
        check_joint_action(joint_action, self.action_counts)
        r = np.asarray(rewards, dtype=float)
        if r.shape != (self.n_agents,) or not np.isfinite(r).all():
            raise InvalidConfigurationError(
                f"`rewards` must be {self.n_agents} finite numbers; got {rewards!r}"
            )

    # -- saving and restoring ----------------------------------------------------------------

    def state_dict(self) -> dict[str, np.ndarray]:
        """Everything learned, as plain numpy arrays (``numpy.savez`` can store it)."""
        out = {
            "q": self.q.copy(),
            "visits": self.visits.copy(),
            "steps": np.array(self.steps, dtype=np.int64),
        }
        for key, value in self.exploration.state_dict().items():
            out[f"exploration.{key}"] = value
        return out

    def load_state_dict(self, state: Mapping[str, ArrayLike]) -> None:
        """Restore what :meth:`state_dict` saved (stage solutions are recomputed on demand)."""
        check_state_arrays(state, {"q": self.q, "visits": self.visits})
        self._q_writable[...] = np.asarray(state["q"], dtype=float)
        self.visits[...] = np.asarray(state["visits"])
        self.steps = int(np.asarray(state.get("steps", 0)))
        prefix = "exploration."
        self.exploration.load_state_dict(
            {k[len(prefix) :]: np.asarray(v) for k, v in state.items() if k.startswith(prefix)}
        )
        self._dirty[:] = True
        self._solutions = [None] * self.n_states
