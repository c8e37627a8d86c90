"""The match protocol of the case study: ten-goal matches between two teams of three robots.

A *match* is a run of decisions of one soccer world. At every decision each team looks at its own
discrete state (its 3-player Markov game over the team's state abstraction), picks one behaviour
per robot (0 shoot, 1 chase, 2 goal keeping), the world simulates ``decision_interval`` control
steps and returns both teams' next states, the six eq. 16 rewards and whether a goal was scored.
The protocol (CASE-MATCH-1 to CASE-MATCH-4 in ``proofs_notes/case_study.md``):

1. The world is reset once, at the start of the match; a goal does *not* reset it: the world puts
   the ball back on the centre spot at rest and leaves the robots where they are.
2. The match ends at the first decision after which ``goals_per_match`` goals (10 by default)
   have been scored in total, so exactly that many goals are scored in a finished match; or, as a
   guard against a match that never ends, at the first decision that brings the match's simulated
   time to ``max_match_time`` seconds or more (the outcome is then marked ``capped``).
3. Learning teams learn from every decision of the match, including the last; a goal is not
   terminal for learning (play goes on from the centre), and neither is the end of a match,
   because the values carry over to the next match, so every update bootstraps on the next state.
4. What a team has learned (Q-values, regrets) persists from match to match: the teams are
   passed in and updated in place.

Every decision starts with :func:`marl.experiment.interrupts.check`, the safe point where a
SIGINT or SIGTERM swallowed inside the physics engine's callbacks is raised again.

Teams follow the small :class:`Team` protocol; :class:`LearningTeam` adapts a joint-action
Q learner of :mod:`marl` (with its action-selection rule) to it.

Examples
--------
A world that scores for team A every third decision ends a 10-goal match after 30 decisions:

>>> import numpy as np
>>> class ToyResult:
...     def __init__(self, goal, t):
...         self.team_states, self.goal, self.time = (0, 0), goal, t
...         self.rewards = np.full(6, float(goal)) * np.repeat([1.0, -1.0], 3)
>>> class ToyWorld:
...     n_team_states = 1
...     def reset(self, *, rng):
...         self.k = 0
...         return (0, 0)
...     def step(self, actions):
...         self.k += 1
...         return ToyResult(1 if self.k % 3 == 0 else 0, 0.5 * self.k)
>>> class Idle:
...     def act(self, state, world, rng):
...         return np.zeros(3, dtype=np.int64)
...     def observe(self, state, actions, rewards, next_state):
...         pass
>>> rng = np.random.default_rng(0)
>>> out = play_match(ToyWorld(), Idle(), Idle(), rngs=(rng, rng, rng))
>>> out.goals_a, out.goals_b, out.decisions, out.capped, out.reward_a
(10, 0, 30, False, 10.0)
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any, Protocol

import numpy as np

from gametheory.arrays import FloatArray, IntArray
from gametheory.errors import GameTheoryError
from marl.experiment import interrupts

__all__ = [
    "GOALS_PER_MATCH", "MAX_MATCH_TIME", "N_BEHAVIOURS", "JointLearner", "LearningTeam",
    "MatchError", "MatchOutcome", "Team", "World", "greedy_actions", "joint_coverage",
    "most_likely_actions", "play_match", "policy_changes", "policy_entropy", "q_change"
]

#: Goals in total that end a match (the paper's ten-point matches).
GOALS_PER_MATCH = 10
#: Default guard on the simulated time of one match (s); see ``docs/case_study.md``.
MAX_MATCH_TIME = 7200.0
#: Behaviours per robot: 0 shoot, 1 chase, 2 goal keeping.
N_BEHAVIOURS = 3


class MatchError(GameTheoryError, ValueError):
    """Bad arguments to the match protocol, or a world or team that breaks it."""


class World(Protocol):
    """What the protocol needs of a soccer world (``soccer.env.SoccerSimulation`` follows it)."""

    @property
    def n_team_states(self) -> int: ...

    def reset(self, *, rng: np.random.Generator) -> Any: ...

    def step(self, actions: IntArray) -> Any: ...


class Team(Protocol):
    """A team of three robots choosing behaviours from its own team state."""

    def act(self, state: int, world: Any, rng: np.random.Generator) -> IntArray:
        """Behaviour indices ``(3,)`` of the team's robots in team state ``state``."""
        ...

    def observe(
        self, state: int, actions: IntArray, rewards: FloatArray, next_state: int
    ) -> None:
        """Learn from one decision (a no-op for teams that do not learn)."""
        ...


class JointLearner(Protocol):
    """What a team needs of a joint-action Q learner (``marl.learners.JointQLearner``).

    The learner owns its action-selection rule (``marl.exploration``): ``act`` samples from it
    and ``behaviour_policy`` reports its probabilities; ``observe`` updates the selection
    statistics (regrets) and then the Q tables.
    """

    def act(self, state: int, rng: np.random.Generator) -> Sequence[int]: ...

    def observe(
        self, state: int, joint_action: Sequence[int], rewards: Any, next_state: int, done: bool
    ) -> None: ...

    def behaviour_policy(self) -> FloatArray:
        """``(n_agents, n_states, n_actions)`` action probabilities of the selection rule."""
        ...

    def action_probabilities(self, state: int) -> tuple[FloatArray, ...]:
        """Each agent's action probabilities of the selection rule at ``state``."""
        ...

    def stage_solution(self, state: int) -> Any:
        """The value operator's solution at ``state``; its ``distribution`` is the play."""
        ...

    def state_dict(self) -> dict[str, np.ndarray]: ...

    def load_state_dict(self, state: Mapping[str, np.ndarray]) -> None: ...


class LearningTeam:
    """A team of three robots that learns one 3-player joint-action Q function.

    All three robots see the same team state and each other's rewards and actions, so the
    Nash-Q estimates of the three (each keeps the tables of all three, as in Hu & Wellman) are
    the same tables; one :class:`JointLearner` holds them. Each robot draws its own behaviour
    from its marginal of the learner's selection rule (regret matching for the paper's team A,
    uniform for its team B; any rule of :mod:`soccer.teamspec`).

    With ``greedy=True`` the team plays, for each robot, the most likely action of its marginal
    of the stage equilibrium at the current state and learns nothing; with ``frozen=True`` it
    plays its selection rule and learns nothing. These are the two read-outs of what a team has
    learned (the evaluation plays them on copies, so the learner itself never changes).
    """

    def __init__(self, learner: JointLearner, *, greedy: bool = False,
                 frozen: bool = False) -> None:
        self.learner = learner
        self.greedy = greedy
        self.frozen = frozen or greedy

    def act(self, state: int, world: Any, rng: np.random.Generator) -> IntArray:
        if self.greedy:
            return greedy_actions(self.learner.stage_solution(state).distribution)
        return np.asarray(self.learner.act(state, rng), dtype=np.int64)

    def observe(
        self, state: int, actions: IntArray, rewards: FloatArray, next_state: int
    ) -> None:
        if not self.frozen:
            # A goal is not terminal: play resumes from the centre (CASE-MATCH-3). Integer
            # arrays convert in one call, anything else item by item.
            ints = isinstance(actions, np.ndarray) and actions.dtype.kind in "iu"
            joint = tuple(actions.tolist() if ints else (int(a) for a in actions))
            self.learner.observe(state, joint, rewards, next_state, False)

    def probabilities(self, state: int, world: Any = None) -> tuple[FloatArray, ...]:
        """Each robot's behaviour probabilities of the selection rule at ``state``."""
        return tuple(self.learner.action_probabilities(int(state)))

    def q_table(self) -> FloatArray | None:
        """A copy of the learner's Q tables (``None`` for a team without one)."""
        q = getattr(self.learner, "q", None)
        return None if q is None else np.array(q, dtype=float)

    def most_likely_actions(self, visited: np.ndarray | None = None) -> IntArray:
        """Each robot's most likely behaviour in every state, shape ``(n_states, 3)``.

        With a boolean mask ``visited`` only those states are evaluated and the others get
        behaviour 0. A state's selection statistics and Q values change only when it is visited,
        so an unvisited state keeps its initial policy, uniform for regret matching and for
        uniform play, whose most likely behaviour is 0: the result is the same, and computing
        a few hundred states instead of thousands keeps the per-match bookkeeping small.
        """
        if visited is None:
            return most_likely_actions(np.swapaxes(self.learner.behaviour_policy(), 0, 1))
        out = np.zeros((visited.shape[0], 3), dtype=np.int64)
        index = np.flatnonzero(visited)
        if index.size:
            probabilities = np.array(
                [np.stack(self.learner.action_probabilities(int(s))) for s in index]
            )
            out[index] = most_likely_actions(probabilities)
        return out

    def state_dict(self) -> dict[str, np.ndarray]:
        return self.learner.state_dict()

    def load_state_dict(self, state: Mapping[str, np.ndarray]) -> None:
        self.learner.load_state_dict(state)


def policy_entropy(probabilities: Sequence[Sequence[FloatArray]]) -> float:
    """Mean over states of the mean over robots of the Shannon entropy (bits) of each robot's
    action probabilities (CASE-MEASURE-1).

    ``probabilities[k][i]`` is robot ``i``'s distribution in the ``k``-th state; ``0 log 0 =
    0``. Uniform play over three behaviours gives ``log2 3 = 1.585``, a one-hot policy 0; no
    state gives 0.

    Examples
    --------
    >>> u, one = np.full(3, 1 / 3), np.array([0.0, 1.0, 0.0])
    >>> round(policy_entropy([[u, u, u], [one, one, one]]), 6), round(float(np.log2(3)) / 2, 6)
    (0.792481, 0.792481)
    """
    if len(probabilities) == 0:
        return 0.0
    per_state = []
    for robots in probabilities:
        h = []
        for p in robots:
            q = np.asarray(p, dtype=float)
            q = q[q > 0.0]
            h.append(float(-(q * np.log2(q)).sum()))
        per_state.append(float(np.mean(h)))
    return float(np.mean(per_state))


def joint_coverage(tried: np.ndarray, states: np.ndarray) -> float:
    """Mean over ``states`` of the share of joint actions ever tried there (CASE-MEASURE-1).

    ``tried`` is the ``(n_states, n_joint)`` boolean table of joint actions played so far and
    ``states`` the indices (or boolean mask) of the states to average over; no state gives 0.

    Examples
    --------
    >>> tried = np.zeros((3, 27), dtype=bool); tried[0, :27] = True; tried[2, :9] = True
    >>> joint_coverage(tried, np.array([0, 2]))
    0.6666666666666666
    """
    rows = tried[states]
    if rows.shape[0] == 0:
        return 0.0
    return float(rows.mean(axis=1).mean())


def q_change(before: FloatArray | None, after: FloatArray | None) -> float:
    """``max |Q_after - Q_before|`` over every entry (the sup norm of the match's change);
    0 for a team without tables (CASE-MEASURE-1).

    Examples
    --------
    >>> q_change(np.zeros((2, 2)), np.array([[0.0, -0.5], [0.25, 0.0]]))
    0.5
    """
    if before is None or after is None:
        return 0.0
    finite = np.isfinite(before) & np.isfinite(after)
    return float(np.abs(after - before)[finite].max(initial=0.0))


def greedy_actions(distribution: FloatArray) -> IntArray:
    """Each player's most likely action of its marginal of a joint ``distribution``.

    Examples
    --------
    >>> d = np.zeros((3, 3, 3))
    >>> d[2, 0, 1] = 0.6
    >>> d[1, 0, 1] = 0.4
    >>> greedy_actions(d).tolist()
    [2, 0, 1]
    """
    d = np.asarray(distribution, dtype=float)
    axes = tuple(range(d.ndim))
    marginals = np.stack([d.sum(axis=tuple(j for j in axes if j != i)) for i in axes])
    return most_likely_actions(marginals[None])[0]


def most_likely_actions(probabilities: FloatArray) -> IntArray:
    """The most likely action of each state and player, lowest index among ties.

    ``probabilities`` has shape ``(n_states, n_players, n_actions)``. Probabilities within
    ``1e-12`` of the largest count as ties, so rounding in the regret-matching normalisation
    never flips the reported policy.

    Examples
    --------
    >>> p = np.array([[[0.2, 0.5, 0.3], [1 / 3, 1 / 3, 1 / 3]]])
    >>> most_likely_actions(p).tolist()
    [[1, 0]]
    """
    p = np.asarray(probabilities, dtype=float)
    if p.ndim != 3:
        raise MatchError(
            f"`probabilities` must have shape (n_states, n_players, n_actions); got {p.shape}"
        )
    top = p.max(axis=-1, keepdims=True)
    return np.argmax(p >= top - 1e-12, axis=-1).astype(np.int64)


def policy_changes(previous: IntArray, current: IntArray, known: np.ndarray) -> float:
    """Policy changes between two matches, averaged over the team's robots (CASE-POLICY-1).

    ``previous`` and ``current`` are the ``(n_states, 3)`` most likely actions at the end of two
    consecutive matches and ``known`` the ``(n_states,)`` mask of the states visited before the
    later match began. The count is ``(1/3) sum_i #{s known : current[s, i] != previous[s, i]}``:
    states first visited in the later match had no policy to change and do not count.

    Examples
    --------
    >>> prev = np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2]])
    >>> cur = np.array([[0, 1, 0], [1, 1, 1], [0, 0, 0]])
    >>> policy_changes(prev, cur, np.array([True, True, False]))
    0.3333333333333333
    """
    if previous.shape != current.shape or known.shape != previous.shape[:1]:
        raise MatchError(
            f"`previous` {previous.shape}, `current` {current.shape} and `known` {known.shape} "
            "must describe the same states"
        )
    changed = (previous != current) & known[:, None]
    return float(changed.sum()) / previous.shape[1]


@dataclass(frozen=True)
class MatchOutcome:
    """What one match produced (see ``docs/case_study.md`` for the definitions).

    Attributes
    ----------
    goals_a, goals_b
        Goals scored by team A (attacking ``+x``) and by team B.
    score_difference
        ``D = goals_a - goals_b`` (the paper's eq. 17).
    reward_a, reward_b
        Average reward per robot: the sum over the match of the team's three robots' rewards,
        divided by three.
    decisions
        Decisions played.
    sim_time
        Simulated time of the match (s).
    wall_time
        Wall-clock time of the match (s); the only field that differs between identical runs.
    states_visited_a, states_visited_b
        Distinct team states each team acted in during the match.
    capped
        True if the match ended on ``max_match_time`` before reaching its goals.
    """

    goals_a: int
    goals_b: int
    score_difference: int
    reward_a: float
    reward_b: float
    decisions: int
    sim_time: float
    wall_time: float
    states_visited_a: int
    states_visited_b: int
    capped: bool

    def as_row(self) -> dict[str, Any]:
        return asdict(self)


def _team_states(result: Any) -> tuple[int, int]:
    states = result if isinstance(result, tuple) else result.team_states
    return int(states[0]), int(states[1])


def play_match(
    world: World,
    team_a: Team,
    team_b: Team,
    *,
    rngs: tuple[np.random.Generator, np.random.Generator, np.random.Generator],
    goals_per_match: int = GOALS_PER_MATCH,
    max_match_time: float = MAX_MATCH_TIME,
    visited_a: np.ndarray | None = None,
    visited_b: np.ndarray | None = None,
    tried_a: np.ndarray | None = None,
    tried_b: np.ndarray | None = None,
    on_decision: Callable[[Any], None] | None = None,
) -> MatchOutcome:
    """Play one match of ``world`` between ``team_a`` (robots 0-2) and ``team_b`` (robots 3-5).

    Parameters
    ----------
    world
        Reset once here with ``rngs[0]``; its ``step`` receives the six behaviour indices.
    team_a, team_b
        Act on their own team states with ``rngs[1]`` and ``rngs[2]`` and learn in place.
    rngs
        Generators of the world, team A and team B. Separate streams keep each one's draws
        independent of how often the others draw.
    goals_per_match
        The match ends once this many goals have been scored in total.
    max_match_time
        The match also ends at the first decision that brings its simulated time to this many
        seconds or more; the outcome is then ``capped``.
    visited_a, visited_b
        Optional boolean masks ``(n_team_states,)`` marked with the states each team acts in.
    tried_a, tried_b
        Optional boolean tables ``(n_team_states, 27)`` marked with the joint actions (C-order
        index of the three behaviours) each team plays in each state.
    on_decision
        Called with every step result (for progress bars and tests).
    """
    if isinstance(goals_per_match, bool) or not isinstance(goals_per_match, int) or (
        goals_per_match < 1
    ):
        raise MatchError(f"`goals_per_match` must be a positive int; got {goals_per_match!r}")
    if not max_match_time > 0.0:
        raise MatchError(f"`max_match_time` must be positive (s); got {max_match_time!r}")
    n_states = int(world.n_team_states)
    seen_a = np.zeros(n_states, dtype=bool)
    seen_b = np.zeros(n_states, dtype=bool)
    start = time.perf_counter()
    s_a, s_b = _team_states(world.reset(rng=rngs[0]))
    # The world's clock need not start at zero on reset.
    t0 = float(getattr(world, "time", 0.0))
    goals_a = goals_b = decisions = 0
    reward_a = reward_b = 0.0
    sim_time = 0.0
    actions = np.empty(6, dtype=np.int64)
    while True:
        # A signal that landed in the ball callback (native code calling Python) is swallowed
        # there; it is raised here, so a match stops within one decision of SIGINT or SIGTERM.
        interrupts.check()
        seen_a[s_a] = True
        seen_b[s_b] = True
        actions[:3] = team_a.act(s_a, world, rngs[1])
        actions[3:] = team_b.act(s_b, world, rngs[2])
        a = actions.tolist()  # Python ints: cheaper than numpy scalars, the same indices
        if tried_a is not None:
            tried_a[s_a, (a[0] * 3 + a[1]) * 3 + a[2]] = True
        if tried_b is not None:
            tried_b[s_b, (a[3] * 3 + a[4]) * 3 + a[5]] = True
        result = world.step(actions.copy())
        decisions += 1
        n_a, n_b = _team_states(result)
        rewards = np.asarray(result.rewards, dtype=float)
        team_a.observe(s_a, actions[:3].copy(), rewards[:3], n_a)
        team_b.observe(s_b, actions[3:].copy(), rewards[3:], n_b)
        if rewards.shape == (6,):  # numpy's sum of three floats, ((0 + r0) + r1) + r2
            r = rewards.tolist()
            reward_a += ((0.0 + r[0]) + r[1]) + r[2]
            reward_b += ((0.0 + r[3]) + r[4]) + r[5]
        else:
            reward_a += float(rewards[:3].sum())
            reward_b += float(rewards[3:].sum())
        goal = int(result.goal)
        if goal > 0:
            goals_a += 1
        elif goal < 0:
            goals_b += 1
        sim_time = float(result.time) - t0
        if on_decision is not None:
            on_decision(result)
        s_a, s_b = n_a, n_b
        if goals_a + goals_b >= goals_per_match or sim_time >= max_match_time:
            break
    if visited_a is not None:
        visited_a |= seen_a
    if visited_b is not None:
        visited_b |= seen_b
    return MatchOutcome(
        goals_a=goals_a,
        goals_b=goals_b,
        score_difference=goals_a - goals_b,
        reward_a=reward_a / 3.0,
        reward_b=reward_b / 3.0,
        decisions=decisions,
        sim_time=sim_time,
        wall_time=time.perf_counter() - start,
        states_visited_a=int(seen_a.sum()),
        states_visited_b=int(seen_b.sum()),
        capped=goals_a + goals_b < goals_per_match,
    )
