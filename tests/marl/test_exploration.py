"""Exploration policies, above all regret matching per state (proofs_notes/markov_learning.md)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gametheory.game import NormalFormGame
from gametheory.testing import games, seeds
from marl.envs import GridSoccer
from marl.exploration import (
    EpsilonGreedy,
    EquilibriumSampling,
    RegretMatchingSelection,
    Uniform,
    make_exploration,
)
from marl.learners import JointQLearner, QLearner
from marl.markov_game import InvalidConfigurationError
from marl.matrix.base import Seats
from marl.matrix.regret_matching import RegretMatching as MatrixRegretMatching


@given(
    st.lists(st.floats(-10, 10, allow_nan=False), min_size=1, max_size=6),
    st.lists(st.floats(-10, 10, allow_nan=False), min_size=1, max_size=6),
)
def test_probabilities_proportional_to_positive_regrets(r0, r1):
    """RM-STATE-1 (proofs_notes/markov_learning.md): p(b) = R(b)^+ / sum R^+, uniform if none."""
    rm = RegretMatchingSelection()
    rm.bind(3, (len(r0), len(r1)))
    rm.cumulative[0, 2, : len(r0)] = r0
    rm.cumulative[1, 2, : len(r1)] = r1
    rm.visits[2] = 7
    for regrets, p in zip((r0, r1), rm.probabilities(None, 2), strict=True):
        r = np.array(regrets)
        positive = np.where(r > 0, r, 0.0)
        if positive.sum() > 0:
            np.testing.assert_allclose(p, positive / positive.sum())
            assert np.all(p[r <= 0] == 0.0)
        else:
            np.testing.assert_allclose(p, np.full(len(r), 1.0 / len(r)))
    # other states are untouched: uniform
    np.testing.assert_allclose(rm.probabilities(None, 0)[0], 1.0 / len(r0))


def test_sampling_follows_the_probabilities():
    """RM-STATE-1: sampled frequencies match R^+ / sum R^+ (proofs_notes/markov_learning.md)."""
    rm = RegretMatchingSelection()
    rm.bind(1, (3, 2))
    rm.cumulative[0, 0, :3] = [3.0, -1.0, 1.0]
    rng = np.random.default_rng(0)
    draws = np.array([rm.sample(None, 0, rng) for _ in range(4000)])  # type: ignore[arg-type]
    freq0 = np.bincount(draws[:, 0], minlength=3) / 4000
    np.testing.assert_allclose(freq0, [0.75, 0.0, 0.25], atol=0.03)
    freq1 = np.bincount(draws[:, 1], minlength=2) / 4000
    np.testing.assert_allclose(freq1, [0.5, 0.5], atol=0.03)


def test_average_regret_matches_direct_recomputation_from_history():
    """RM-STATE-2 (proofs_notes/markov_learning.md): R_i(s) is the average over the visits
    of s of Q_i^k(s, b, a_-i^k) - Q_i^k(s, a^k)."""
    env = GridSoccer()
    learner = JointQLearner(
        env.n_states, env.action_counts, "friend", gamma=0.9, exploration=RegretMatchingSelection()
    )
    rng = np.random.default_rng(5)
    history: dict[int, list[tuple[np.ndarray, tuple[int, ...]]]] = {}
    state = env.reset(rng)
    for _ in range(1500):
        joint = learner.act(state, rng)
        history.setdefault(state, []).append((learner.q[:, state].copy(), joint))
        step = env.step(state, joint, rng)
        learner.observe(state, joint, step.rewards, step.next_state, step.done)
        state = env.reset(rng) if step.done else step.next_state
    rm = learner.exploration
    assert isinstance(rm, RegretMatchingSelection)
    checked = 0
    for s, visits in history.items():
        assert rm.visits[s] == len(visits)
        direct = np.zeros((2, 5))
        for q, (a, b) in visits:
            direct[0] += q[0][:, b] - q[0][a, b]
            direct[1] += q[1][a, :] - q[1][a, b]
        direct /= len(visits)
        np.testing.assert_allclose(rm.regrets[:, s, :], direct, atol=1e-9)
        checked += int(np.abs(direct).max() > 0)
    assert checked > 5  # the history produced non-trivial regrets


@settings(max_examples=25)
@given(games(n_players=2, max_actions=4), seeds)
def test_one_state_game_reproduces_the_matrix_regret_matcher(game, seed):
    """RM-STATE-3: on a one-state game whose Q tables equal the payoffs, per-state regret
    matching plays exactly as the matrix regret matcher (realised-payoff regrets)."""
    learner = JointQLearner(
        1, game.shape, "friend", gamma=0.5, exploration=RegretMatchingSelection(),
        initial_q=game.payoffs[:, None],
    )
    rm = learner.exploration
    assert isinstance(rm, RegretMatchingSelection)
    matrix = MatrixRegretMatching(regret="realised")
    seats = Seats.of_game_payoffs(game.payoffs, replicates=1)
    matrix.reset(seats, feedback="full")
    rng = np.random.default_rng(seed)
    payoffs = game.payoffs
    for _ in range(40):
        uniforms = rng.random(2) * (1 - 2**-52)
        ours = rm.sample_with(0, uniforms)
        theirs = tuple(int(a) for a in matrix.act(uniforms[:, None]))
        assert ours == theirs
        realised = payoffs[(slice(None), *ours)]
        counterfactual = np.zeros((2, seats.width))
        counterfactual[0, : game.shape[0]] = payoffs[0][:, ours[1]]
        counterfactual[1, : game.shape[1]] = payoffs[1][ours[0], :]
        matrix.update(np.array(ours), realised, counterfactual)
        learner.observe(0, ours, realised, 0, True)
    # Q stayed equal to the payoffs (deterministic rewards, episodic), and the average regret
    # is the matrix learner's cumulative regret divided by the visits
    np.testing.assert_allclose(learner.q[:, 0], payoffs, atol=1e-12)
    for i, m in enumerate(game.shape):
        np.testing.assert_allclose(
            rm.regrets[i, 0, :m] * rm.visits[0], matrix.cumulative_regret[i, :m], atol=1e-9,
            rtol=1e-12
        )


def test_epsilon_greedy_and_equilibrium_sampling_marginals():
    game = NormalFormGame.from_bimatrix([[3, 0], [5, 1]], [[3, 5], [0, 1]])
    learner = JointQLearner(
        1, (2, 2), "friend", exploration=EpsilonGreedy(0.2), initial_q=game.payoffs[:, None]
    )
    # friend: each agent's own best joint action is (1, 0) for agent 0 and (0, 1) for agent 1
    p0, p1 = learner.action_probabilities(0)
    np.testing.assert_allclose(p0, [0.1, 0.9])
    np.testing.assert_allclose(p1, [0.1, 0.9])
    rng = np.random.default_rng(1)
    draws = np.array([learner.act(0, rng) for _ in range(3000)])
    np.testing.assert_allclose(draws.mean(axis=0), [0.9, 0.9], atol=0.03)
    sampler = JointQLearner(
        1, (2, 2), "friend", exploration=EquilibriumSampling(0.0), initial_q=game.payoffs[:, None]
    )
    assert {sampler.act(0, rng) for _ in range(50)} == {(1, 1)}
    uniform = JointQLearner(1, (2, 3), "friend", exploration=Uniform())
    draws = np.array([uniform.act(0, rng) for _ in range(3000)])
    np.testing.assert_allclose(np.bincount(draws[:, 1]) / 3000, [1 / 3] * 3, atol=0.03)


def test_invalid_exploration_configurations():
    with pytest.raises(InvalidConfigurationError, match="epsilon"):
        EpsilonGreedy(1.5)
    with pytest.raises(InvalidConfigurationError, match="regret-matching"):
        make_exploration("softmax")
    with pytest.raises(InvalidConfigurationError, match="joint-action Q"):
        QLearner(3, (2, 2), exploration=RegretMatchingSelection())
    rm = RegretMatchingSelection()
    JointQLearner(2, (2, 2), "friend", exploration=rm)
    with pytest.raises(InvalidConfigurationError, match="already bound"):
        JointQLearner(2, (2, 2), "friend", exploration=rm)
    with pytest.raises(InvalidConfigurationError, match="cumulative"):
        rm.load_state_dict({"cumulative": np.zeros(3), "visits": np.zeros(2)})


def _stage_values(rng, kind, shape):
    if kind == "normal":
        return rng.normal(size=shape)
    if kind == "integer":
        return rng.integers(-2, 3, size=shape).astype(float)
    if kind == "mixed-scales":
        return rng.normal(size=shape) * 10.0 ** rng.integers(-12, 13, size=shape)
    return rng.choice([0.0, -0.0, 1.0, -1e-300], size=shape)


@settings(max_examples=100)
@given(
    st.sampled_from([(3, 3, 3), (2, 3), (4,), (2, 2, 3)]),
    st.sampled_from(["normal", "integer", "mixed-scales", "signed-zeros"]),
    seeds,
)
def test_compiled_regret_update_is_the_numpy_twin_bit_for_bit(action_counts, kind, seed):
    """RM-STATE-4: the compiled per-step regret update adds the same bits to the cumulative
    regrets (and the same visit) as its numpy twin (the former code), for every joint action
    played, on tables read through a strided view as the learner hands them out."""
    from marl._exploration_kernels import observe_regrets, observe_regrets_numpy

    rng = np.random.default_rng(seed)
    policy = RegretMatchingSelection()
    policy.bind(3, action_counts)
    n, joints = len(action_counts), int(np.prod(action_counts))
    # stored (S, A, n) and read (n, S, A), as JointQLearner keeps its tables
    q = np.moveaxis(_stage_values(rng, kind, (3, joints, n)), -1, 0)
    start = rng.normal(size=(n, 3, max(action_counts))) * 10.0 ** rng.integers(-3, 4)
    visits = rng.integers(0, 5, size=3)
    for flat in range(joints):
        state = int(rng.integers(-3, 3))
        got, expected = start.copy(), start.copy()
        got_visits, expected_visits = visits.copy(), visits.copy()
        assert observe_regrets(q, policy._deviations, got, got_visits, state, flat)
        observe_regrets_numpy(q, policy._deviations, expected, expected_visits, state, flat)
        assert got.tobytes() == expected.tobytes()
        assert got_visits.tolist() == expected_visits.tolist()
    assert not observe_regrets(q, policy._deviations, start, visits, 3, 0)


@settings(max_examples=100)
@given(
    st.sampled_from([(3, 3, 3), (2, 3), (4,), (2, 2, 3)]),
    st.sampled_from(["normal", "integer", "mixed-scales", "signed-zeros"]),
    seeds,
)
def test_compiled_regret_draw_is_the_plain_float_twin(action_counts, kind, seed):
    """RM-STATE-5: the compiled draw of regret matching picks the joint action of its
    plain-float twin (the former code) for every state and uniform numbers, including
    uniforms on the cumulative weights' boundaries, and reports uniforms outside [0, 1)."""
    from marl._exploration_kernels import draw_regret_matching, draw_regret_matching_python

    rng = np.random.default_rng(seed)
    policy = RegretMatchingSelection()
    policy.bind(4, action_counts)
    n = len(action_counts)
    policy.cumulative[...] = _stage_values(rng, kind, policy.cumulative.shape)
    policy.cumulative[:, 0] = 0.0  # the uniform fallback
    counts = np.array(action_counts, dtype=np.int64)
    strides = np.array([int(np.prod(action_counts[i + 1:])) for i in range(n)], dtype=np.int64)
    for _ in range(50):
        state = int(rng.integers(-4, 4))
        us = rng.random(n)
        if rng.random() < 0.3:  # a uniform that lands on a cumulative weight's boundary
            m = action_counts[0]
            us[0] = float(rng.integers(m)) / m
        flat = draw_regret_matching(policy.cumulative, state, counts, strides, us)
        expected = draw_regret_matching_python(policy.cumulative, state, action_counts, us)
        assert policy._joints[flat] == expected
        assert policy.sample_with(state, us) == expected
        assert policy.sample_with(state, us.tolist()) == expected
    bad = np.full(n, 1.0)
    assert draw_regret_matching(policy.cumulative, 0, counts, strides, bad) == -1
    assert draw_regret_matching(policy.cumulative, 4, counts, strides, us) == -1
    assert policy.sample_with(0, bad) == draw_regret_matching_python(
        policy.cumulative, 0, action_counts, bad)
    with pytest.raises(IndexError):
        policy.sample_with(4, us)
