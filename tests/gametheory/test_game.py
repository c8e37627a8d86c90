"""The game type: validation, immutability, payoffs of strategies, transformations."""

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from gametheory import (
    InvalidGameError,
    InvalidStrategyError,
    NormalFormGame,
    affine_transform,
    permute_actions,
    permute_players,
)
from gametheory.testing import data, games, joint_distributions, mixed_profiles
from tests.gametheory import brute_force


def close(actual, desired):
    np.testing.assert_allclose(actual, desired, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(
    ("payoffs", "message"),
    [
        ([1.0, 2.0], "at least 2 dimensions; got shape (2,)"),
        ([[[1.0]]], "of 1 players must have 2 dimensions"),
        (np.zeros((2, 0, 3)), "at least one action each".replace(" each", "")),
        ([[0.0, np.inf]], "`payoffs` must be finite; got inf at index (0, 1)"),
        ([["a", "b"]], "`payoffs` must be a numeric array"),
    ],
)
def test_bad_payoffs_are_refused_with_their_cause(payoffs, message):
    with pytest.raises(InvalidGameError, match=None) as info:
        NormalFormGame(payoffs)
    assert message in str(info.value)


def test_bad_labels_are_refused():
    with pytest.raises(InvalidGameError, match=r"`player_labels` must be 2 strings"):
        NormalFormGame(np.zeros((2, 2, 2)), player_labels=["only one"])
    with pytest.raises(InvalidGameError, match=r"`action_labels\[1\]` must be 2 strings"):
        NormalFormGame(np.zeros((2, 2, 2)), action_labels=[["a", "b"], ["c"]])


def test_bimatrix_shapes_must_agree():
    with pytest.raises(InvalidGameError, match="same shape"):
        NormalFormGame.from_bimatrix(np.zeros((2, 2)), np.zeros((2, 3)))


def test_game_is_immutable_and_copies_its_input():
    source = np.zeros((2, 2, 2))
    game = NormalFormGame(source)
    source[0, 0, 0] = 5.0
    assert game.payoffs[0, 0, 0] == 0.0
    with pytest.raises(ValueError, match="read-only"):
        game.payoffs[0, 0, 0] = 1.0
    with pytest.raises(AttributeError, match="immutable"):
        game.extra = 1  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    ("profile", "message"),
    [
        ([[1, 0]], "must hold 2 strategies, one per player; got 1"),
        ([[1, 0], [0.5, 0.6]], "`profile[1]` must sum to 1; got sum 1.1"),
        ([[1, 0], [1.5, -0.5]], "`profile[1]` must be non-negative; got -0.5 at (1,)"),
        ([[1, 0], [1, 0, 0]], "`profile[1]` must have shape (2,); got (3,)"),
        ([[1, 0], [np.nan, 1]], "`profile[1]` must be finite"),
    ],
)
def test_bad_profiles_are_refused_with_their_cause(profile, message):
    game = NormalFormGame.zero_sum([[1, -1], [-1, 1]])
    with pytest.raises(InvalidStrategyError) as info:
        game.expected_payoffs(profile)
    assert message in str(info.value)


def test_flat_profile_is_refused():
    game = NormalFormGame.zero_sum([[1, -1], [-1, 1]])
    with pytest.raises(InvalidStrategyError, match="flat array"):
        game.validate_profile(np.array([0.5, 0.5]))


def test_bad_player_index_is_refused():
    game = NormalFormGame.zero_sum([[1, -1], [-1, 1]])
    with pytest.raises(InvalidStrategyError, match=r"`player` must be in 0..1; got 2"):
        game.deviation_payoffs([[1, 0], [1, 0]], 2)


@st.composite
def _games_and_profiles(draw):
    game = draw(games(n_players=st.integers(1, 3), max_actions=3))
    return game, draw(mixed_profiles(game))


@given(_games_and_profiles())
@example(
    (
        NormalFormGame.from_bimatrix([[1, 0], [-1, 1]], [[0, 0], [0, 0]]),
        (np.array([0.5, 0.5]), np.array([1.0, 2.2250738585072014e-308])),
    )
).via("a payoff that cancels to a subnormal number, 1.1e-308, in one summation order only")
def test_expected_and_deviation_payoffs_match_brute_force(game_and_profile):
    """The two sums group the same products differently, so they agree to rounding relative
    to the payoffs (a few ``eps * max |u|``), not relative to a result that cancels to zero."""
    game, x = game_and_profile
    atol = 1e-12 * game.payoff_scale
    np.testing.assert_allclose(
        game.expected_payoffs(x), brute_force.expected_payoffs(game, x), atol=atol
    )
    for i in range(game.n_players):
        np.testing.assert_allclose(
            game.deviation_payoffs(x, i), brute_force.deviation_payoffs(game, x, i), atol=atol
        )


@given(data())
def test_distribution_payoffs_of_a_product_equal_mixed_payoffs(d):
    game = d.draw(games(n_players=3, max_actions=3))
    x = d.draw(mixed_profiles(game))
    p = brute_force.product_distribution(x)
    np.testing.assert_allclose(
        game.expected_payoffs_of_distribution(p), game.expected_payoffs(x), atol=1e-12
    )


@given(data())
def test_transformations_move_payoffs_consistently(d):
    game = d.draw(games(n_players=3, max_actions=3))
    x = d.draw(mixed_profiles(game))
    p = d.draw(joint_distributions(game))
    # Relabel player 1's actions: the same play, relabelled, earns the same payoffs.
    perm = list(reversed(range(game.shape[1])))
    relabelled = permute_actions(game, 1, perm)
    y = list(x)
    y[1] = x[1][perm]
    close(relabelled.expected_payoffs(y), game.expected_payoffs(x))
    # Relabel players: payoffs are permuted the same way.
    order = [2, 0, 1]
    swapped = permute_players(game, order)
    close(swapped.expected_payoffs([x[k] for k in order]), game.expected_payoffs(x)[order])
    close(
        swapped.expected_payoffs_of_distribution(p.transpose(order)),
        game.expected_payoffs_of_distribution(p)[order],
    )
    # Affine change of one player's payoffs.
    shifted = affine_transform(game, 0, scale=3.0, shift=-2.0)
    close(shifted.expected_payoffs(x)[0], 3.0 * game.expected_payoffs(x)[0] - 2.0)


def test_transformations_reject_bad_arguments():
    game = NormalFormGame.zero_sum([[1, -1], [-1, 1]])
    with pytest.raises(InvalidGameError, match="permutation of 0..1"):
        permute_actions(game, 0, [0, 0])
    with pytest.raises(InvalidGameError, match="permutation of 0..1"):
        permute_players(game, [1, 1])
    with pytest.raises(InvalidGameError, match="`scale` must be a positive"):
        affine_transform(game, 0, scale=0.0)


def test_zero_sum_and_range():
    game = NormalFormGame.zero_sum([[1, -3], [2, 0]])
    assert game.is_zero_sum()
    assert not NormalFormGame.from_bimatrix([[1, 0]], [[1, 0]]).is_zero_sum()
    assert game.payoff_range() == 5.0
    assert game.payoff_range(1) == 5.0
    assert game.payoff_scale == 3.0


def test_games_survive_pickling_for_parallel_jobs():
    import pickle

    game = NormalFormGame.from_bimatrix(
        [[1, 2]], [[3, 4]], player_labels=["row", "col"], action_labels=[["a"], ["x", "y"]]
    )
    copy = pickle.loads(pickle.dumps(game))
    assert copy == game and copy.action_labels == (("a",), ("x", "y"))
    assert not copy.payoffs.flags.writeable


@pytest.mark.parametrize(
    "build",
    [
        lambda: NormalFormGame([[[1.0, 2.0 + 1e-3j]], [[0.0, 0.0]]]),
        lambda: NormalFormGame(np.ones((2, 2, 2), dtype=complex)),
        lambda: NormalFormGame.from_bimatrix([[1j, 0]], [[0, 0]]),
        lambda: NormalFormGame.zero_sum([[1, 2 + 0j]]),
        lambda: NormalFormGame([[complex(1, 1), 0.0]]),
    ],
)
def test_complex_payoffs_are_refused_not_truncated(build):
    with pytest.raises(InvalidGameError, match="must be real numbers; got complex"):
        build()


def test_complex_strategies_are_refused():
    game = NormalFormGame.zero_sum([[1, -1], [-1, 1]])
    with pytest.raises(InvalidStrategyError, match=r"`profile\[0\]` must be real numbers"):
        game.expected_payoffs([[0.5 + 1j, 0.5], [1, 0]])


def test_payoffs_that_would_overflow_are_refused_by_name():
    """Differences and sums of payoffs near the largest float overflow into inf and NaN
    (1e308 gave overflow warnings and a silent `not_found`): such games are refused when built,
    naming the entry; the limit itself is accepted and solved."""
    for value in (1e308, -1.0000001e300):
        payoffs = np.zeros((2, 2, 2))
        payoffs[1, 1, 0] = value
        with pytest.raises(InvalidGameError, match=r"at most 1e\+300 in absolute value") as info:
            NormalFormGame(payoffs)
        assert "at index (1, 1, 0)" in str(info.value)
    from gametheory.solvers.pure import pure_nash_equilibria

    pennies = NormalFormGame.zero_sum(1e300 * np.array([[1.0, -1.0], [-1.0, 1.0]]))
    coordination = NormalFormGame.from_bimatrix(-1e300 * np.eye(2), -1e300 * np.eye(2))
    with np.errstate(all="raise"):
        assert pure_nash_equilibria(pennies).equilibria == ()
        assert len(pure_nash_equilibria(coordination).equilibria) == 2


def test_sum_to_one_tolerance_grows_with_the_size():
    """A distribution over N profiles may miss a sum of 1 by PROBABILITY_TOL * N (rounding
    accumulates over the N entries), not more; a single strategy by PROBABILITY_TOL."""
    from gametheory.tolerances import PROBABILITY_TOL

    game = NormalFormGame(np.zeros((2, 100, 100)))
    n = game.n_profiles
    uniform = np.full(game.shape, 1.0 / n)
    assert game.validate_distribution(uniform * (1 + 0.9 * PROBABILITY_TOL * n)).shape == (100, 100)
    with pytest.raises(InvalidStrategyError, match="must sum to 1"):
        game.validate_distribution(uniform * (1 + 1.1 * PROBABILITY_TOL * n))
    single = NormalFormGame(np.zeros((1, 1)))
    assert single.validate_profile([[1 + 0.9 * PROBABILITY_TOL]])[0].shape == (1,)
    with pytest.raises(InvalidStrategyError, match="must sum to 1"):
        single.validate_profile([[1 + 1.1 * PROBABILITY_TOL]])


def test_affine_transform_without_shift_only_scales():
    game = NormalFormGame.from_bimatrix([[1.0, -2.0], [0.5, 3.0]], [[4.0, 0.0], [1.0, -1.0]])
    changed = affine_transform(game, 1, scale=2.5)
    np.testing.assert_array_equal(changed.payoffs[1], 2.5 * game.payoffs[1])
    np.testing.assert_array_equal(changed.payoffs[0], game.payoffs[0])
