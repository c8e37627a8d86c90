"""The joint-action Q learner: its update, the stage-value cache, saving, seeding, errors.

Properties are listed in proofs_notes/markov_learning.md.
"""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gametheory.errors import NotApplicableError
from gametheory.fast.solution import StageSolution
from gametheory.game import NormalFormGame
from gametheory.testing import seeds
from marl.envs import GridSoccer, RepeatedGame
from marl.exploration import RegretMatchingSelection
from marl.learners import (
    Constant,
    ExponentialDecay,
    InverseVisits,
    JointQLearner,
    QLearner,
    learner_operator,
)
from marl.learners.learning_rates import make_learning_rate
from marl.markov_game import InvalidConfigurationError, InvalidMarkovGameError
from marl.rollout import run
from marl.stage import FriendOperator


class CountingFriend:
    """The Friend operator, counting its calls and recording the states' tables it saw."""

    def __init__(self, shape):
        self.inner = FriendOperator(shape)
        self.shape = shape
        self.name = "counting-friend"
        self.calls = 0

    def __call__(self, q) -> StageSolution:
        self.calls += 1
        return self.inner(q)


def test_update_matches_a_direct_recomputation():
    """JQ-UPDATE-1: Q_i(s,a) <- (1-alpha) Q_i(s,a) + alpha [c r_i + gamma V_i(s')], V = max Q_i."""
    gamma = 0.8
    for scaling in (False, True):
        learner = JointQLearner(
            3, (2, 2), "friend", gamma=gamma, learning_rate=InverseVisits(), reward_scaling=scaling
        )
        direct = np.zeros((2, 3, 2, 2))
        visits = np.zeros((3, 2, 2), dtype=int)
        c = 1.0 - gamma if scaling else 1.0
        rng = np.random.default_rng(0)
        for _ in range(300):
            s, s2 = (int(x) for x in rng.integers(3, size=2))
            a = tuple(int(x) for x in rng.integers(2, size=2))
            r = rng.normal(size=2)
            done = bool(rng.random() < 0.2)
            future = np.zeros(2) if done else direct[:, s2].reshape(2, -1).max(axis=1)
            visits[(s, *a)] += 1
            alpha = 1.0 / visits[(s, *a)]
            index = (slice(None), s, *a)
            direct[index] = (1 - alpha) * direct[index] + alpha * (c * r + gamma * future)
            learner.observe(s, a, r, s2, done)
        np.testing.assert_allclose(learner.q, direct, atol=1e-12)
        np.testing.assert_array_equal(learner.visits, visits)


def test_stage_values_are_recomputed_only_for_changed_states():
    """JQ-CACHE-1: the cached stage value always equals the operator applied to the current
    tables, and a state is solved again only after its tables changed."""
    env = GridSoccer()
    op = CountingFriend(env.action_counts)
    learner = JointQLearner(env.n_states, env.action_counts, op, gamma=0.9)
    rng = np.random.default_rng(3)
    state = env.reset(rng)
    expected_calls = 0
    dirty = np.ones(env.n_states, dtype=bool)
    for _ in range(2000):
        joint = learner.act(state, rng)
        step = env.step(state, joint, rng)
        if not step.done and dirty[step.next_state]:
            expected_calls += 1
            dirty[step.next_state] = False
        learner.observe(state, joint, step.rewards, step.next_state, step.done)
        dirty[state] = True
        assert op.calls == expected_calls
        state = env.reset(rng) if step.done else step.next_state
    fresh = np.array([FriendOperator(env.action_counts)(learner.q[:, s]).values
                      for s in range(env.n_states)])
    np.testing.assert_allclose(learner.values(), fresh, atol=0)
    # the tables cannot be written behind the cache's back
    with pytest.raises(ValueError, match="read-only"):
        learner.q[0, state] = 1.0


def _soccer_learner(seed_exploration: bool = True) -> tuple[GridSoccer, JointQLearner]:
    env = GridSoccer()
    learner = JointQLearner(
        env.n_states, env.action_counts, "friend", gamma=0.9,
        learning_rate=ExponentialDecay(initial=0.5, decay=0.999, floor=0.01),
        exploration=RegretMatchingSelection(),
    )
    return env, learner


def test_learning_is_reproducible_with_a_seed():
    """JQ-SEED-1: two runs with one seed give identical tables and regrets; another seed differs."""
    tables = []
    for seed in (11, 11, 12):
        env, learner = _soccer_learner()
        run(env, learner, steps=3000, rng=np.random.default_rng(seed))
        tables.append(learner.state_dict())
    for key in tables[0]:
        np.testing.assert_array_equal(tables[0][key], tables[1][key])
    assert not np.array_equal(tables[0]["q"], tables[2]["q"])


def test_state_dict_round_trip_through_npz_resumes_exactly():
    """JQ-SAVE-1: saving to npz and restoring continues the run bit for bit."""
    env, straight = _soccer_learner()
    rng = np.random.default_rng(5)
    first = run(env, straight, steps=1500, rng=rng)
    buffer = io.BytesIO()
    np.savez(buffer, **straight.state_dict())
    rng_state = rng.bit_generator.state
    run(env, straight, steps=1500, rng=rng, start=first.state)

    buffer.seek(0)
    _, restored = _soccer_learner()
    with np.load(buffer) as saved:
        restored.load_state_dict(dict(saved))
    rng2 = np.random.default_rng()
    rng2.bit_generator.state = rng_state
    run(env, restored, steps=1500, rng=rng2, start=first.state)
    for key, value in straight.state_dict().items():
        np.testing.assert_array_equal(restored.state_dict()[key], value)
    np.testing.assert_array_equal(restored.greedy_policy(), straight.greedy_policy())
    np.testing.assert_array_equal(restored.behaviour_policy(), straight.behaviour_policy())


def test_policies_expose_probabilities_and_greedy_actions():
    game = NormalFormGame.from_bimatrix([[3, 0], [5, 1]], [[3, 5], [0, 1]])
    learner = JointQLearner(1, (2, 2), "friend", initial_q=game.payoffs[:, None])
    np.testing.assert_array_equal(learner.greedy_policy(), [[1], [1]])
    np.testing.assert_array_equal(learner.greedy_policy(states=[0, 0]), [[1, 1], [1, 1]])
    behaviour = learner.behaviour_policy()
    np.testing.assert_allclose(behaviour, np.full((2, 1, 2), 0.5))


def test_q_learning_update_and_protocol():
    """QL-UPDATE-1: plain Q-learning on its own actions, V = max_b Q_i(s', b)."""
    learner = QLearner(2, (2, 3), gamma=0.5, learning_rate=Constant(0.5))
    learner.observe(0, (1, 2), np.array([2.0, 4.0]), 1, False)
    learner.observe(1, (0, 0), np.array([1.0, -1.0]), 0, False)
    # state 1: Q_0(1,0) = 0.5 * (1 + 0.5 * max Q_0(0)) = 0.5 * (1 + 0.5 * 1) = 0.75
    assert learner.q_value(1, (0, 0), 0) == pytest.approx(0.75)
    assert learner.q_value(1, (0, 0), 1) == pytest.approx(0.5 * (-1 + 0.5 * 2.0))
    env = RepeatedGame(NormalFormGame.from_bimatrix([[1, 0], [0, 1]], [[1, 0], [0, 1]]))
    ql = QLearner(1, (2, 2))
    run(env, ql, steps=200, rng=np.random.default_rng(0))
    assert ql.steps == 200
    copy = QLearner(1, (2, 2))
    copy.load_state_dict(ql.state_dict())
    np.testing.assert_array_equal(copy.tables, ql.tables)


def test_learning_rate_schedules():
    assert InverseVisits(0.5)(16, 0) == pytest.approx(0.25)
    decay = ExponentialDecay.reaching(0.001, 1000)
    assert decay(1, 0) == pytest.approx(1.0)
    assert decay(1, 1000) == pytest.approx(0.001)
    assert decay(1, 5000) == pytest.approx(0.001)
    assert make_learning_rate("decay:0.01", steps=10)(1, 10) == pytest.approx(0.01)
    assert make_learning_rate("inverse:0.7")(2, 0) == pytest.approx(2**-0.7)


def test_invalid_configurations_fail_with_clear_errors():
    with pytest.raises(InvalidConfigurationError, match="gamma"):
        JointQLearner(2, (2, 2), "friend", gamma=1.0)
    with pytest.raises(InvalidConfigurationError, match="n_states"):
        JointQLearner(0, (2, 2), "friend")
    with pytest.raises(InvalidConfigurationError, match="action_counts"):
        JointQLearner(2, (2, 0), "friend")
    with pytest.raises(InvalidConfigurationError, match=r"action counts \(2, 2\)"):
        JointQLearner(2, (2, 2), FriendOperator((3, 3)))
    with pytest.raises(NotApplicableError, match="spec"):
        JointQLearner(2, (2, 2), "nash-q")
    with pytest.raises(NotApplicableError, match="2-player"):
        JointQLearner(2, (2, 2, 2), "minimax")
    with pytest.raises(InvalidConfigurationError, match="initial_q"):
        JointQLearner(2, (2, 2), "friend", initial_q=np.zeros(3))
    with pytest.raises(InvalidConfigurationError, match="unknown Markov-game learner"):
        learner_operator("sarsa")
    with pytest.raises(InvalidConfigurationError, match="alpha"):
        Constant(0.0)
    with pytest.raises(InvalidConfigurationError, match="spec"):
        make_learning_rate("cosine")
    learner = JointQLearner(2, (2, 2), "friend")
    with pytest.raises(InvalidConfigurationError, match="q"):
        learner.load_state_dict({"q": np.zeros((2, 2)), "visits": np.zeros((2, 2, 2))})
    with pytest.raises(InvalidConfigurationError, match="rewards"):
        learner.check_step(0, (0, 1), [1.0], 1)
    with pytest.raises(InvalidConfigurationError, match="next_state"):
        learner.check_step(0, (0, 1), [1.0, 2.0], 7)
    with pytest.raises(InvalidConfigurationError, match="every agent"):
        run(GridSoccer(), [(learner, [0])], steps=1, rng=np.random.default_rng(0))
    # a scalar reward would be broadcast to both agents; an out-of-range action names itself
    with pytest.raises(InvalidConfigurationError, match="one reward per agent"):
        learner.observe(0, (0, 1), 1.0, 1, False)
    with pytest.raises(InvalidMarkovGameError, match=r"joint_action\[1\]"):
        learner.observe(0, (0, 2), [1.0, 2.0], 1, False)
    assert learner.steps == 0
    with pytest.raises(InvalidConfigurationError, match="make_learning_rate"):
        JointQLearner(2, (2, 2), "friend", learning_rate="inverse")  # type: ignore[arg-type]
    with pytest.raises(InvalidConfigurationError, match="make_exploration"):
        JointQLearner(2, (2, 2), "friend", exploration="uniform")  # type: ignore[arg-type]


def test_three_agent_team_learner_with_regret_matching():
    """A three-robot team (the soccer case study's shape): Nash-Q with welfare-maximising stage
    equilibria and regret matching per state; saved and restored exactly."""
    rng = np.random.default_rng(4)
    game = NormalFormGame(rng.integers(-3, 4, size=(3, 3, 3, 3)).astype(float))
    env = RepeatedGame(game)
    learner = JointQLearner(1, (3, 3, 3), "nash", gamma=0.5, exploration=RegretMatchingSelection())
    run(env, learner, steps=60, rng=np.random.default_rng(0))
    probabilities = learner.action_probabilities(0)
    assert [p.shape for p in probabilities] == [(3,), (3,), (3,)]
    assert all(abs(p.sum() - 1.0) < 1e-12 for p in probabilities)
    assert learner.greedy_policy().shape == (3, 1)
    restored = JointQLearner(1, (3, 3, 3), "nash", gamma=0.5, exploration=RegretMatchingSelection())
    restored.load_state_dict(learner.state_dict())
    for key, value in learner.state_dict().items():
        np.testing.assert_array_equal(restored.state_dict()[key], value)


@settings(max_examples=100)
@given(
    st.integers(1, 4),
    st.sampled_from(["normal", "integer", "mixed-scales", "signed-zeros"]),
    st.booleans(),
    seeds,
)
def test_compiled_q_update_is_the_numpy_twin_bit_for_bit(n, kind, bootstrap, seed):
    """JQ-UPDATE-2: the compiled table update writes the same bits as its numpy twin (the
    former code), with and without the bootstrap term."""
    from marl.learners._joint_q_kernels import q_update, q_update_numpy

    rng = np.random.default_rng(seed)

    def draw(shape):
        if kind == "normal":
            return rng.normal(size=shape)
        if kind == "integer":
            return rng.integers(-2, 3, size=shape).astype(float)
        if kind == "mixed-scales":
            return rng.normal(size=shape) * 10.0 ** rng.integers(-12, 13, size=shape)
        return rng.choice([0.0, -0.0, 1.0, -1e-300, 1e300], size=shape)

    q, values = draw((3, 5, n)), draw((3, n))
    for _ in range(20):
        state, next_state, flat = int(rng.integers(3)), int(rng.integers(3)), int(rng.integers(5))
        # six rewards, two teams' views: the kernel also reads a slice
        rewards = draw(2 * n)[:n]
        alpha = float(rng.choice([1.0, 0.5, 1.0 / 3.0, rng.random()]))
        scale, gamma = float(rng.choice([1.0, 0.1])), float(rng.choice([0.0, 0.9, 0.99]))
        expected = q.copy()
        q_update_numpy(expected, values, state, flat, rewards, next_state, bootstrap, alpha,
                       scale, gamma)
        q_update(q, values, state, flat, rewards, next_state, bootstrap, alpha, scale, gamma)
        assert q.tobytes() == expected.tobytes()
