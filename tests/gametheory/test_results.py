"""The verification gate every solver's candidates pass through (gametheory/results.py)."""

import numpy as np
import pytest
from hypothesis import given

from gametheory import NormalFormGame, Status, nash_gap
from gametheory.results import verified_nash_result
from gametheory.testing import data, games, mixed_profiles
from gametheory.tolerances import scaled


@given(data())
def test_gate_keeps_exactly_the_candidates_within_tolerance(d):
    """VERIFY-1: a candidate is kept iff its Nash gap is within tolerance, and the gap and
    payoffs it carries are the core's ``nash_gap`` and ``expected_payoffs``."""
    game = d.draw(games(n_players=3, max_actions=3))
    candidates = [d.draw(mixed_profiles(game)) for _ in range(3)]
    result = verified_nash_result(game, candidates, method="test", solver="none", deduplicate=False)
    bound = scaled(None, game.payoffs)
    expected = [c for c in candidates if nash_gap(game, c) <= bound]
    assert len(result.equilibria) == len(expected)
    assert result.rejected == len(candidates) - len(expected)
    assert result.status is (Status.SUCCESS if expected else Status.NOT_FOUND)
    for eq, c in zip(result.equilibria, expected, strict=True):
        assert eq.gap == pytest.approx(nash_gap(game, c), abs=1e-12)
        np.testing.assert_allclose(eq.payoffs, game.expected_payoffs(c), atol=1e-12)
        assert not eq.payoffs.flags.writeable
        assert not any(s.flags.writeable for s in eq.strategies)


def test_gate_drops_duplicates_and_malformed_candidates():
    """VERIFY-1: duplicates are dropped; a candidate of the wrong shape counts as rejected."""
    pennies = NormalFormGame.zero_sum([[1, -1], [-1, 1]])
    half = [0.5, 0.5]
    result = verified_nash_result(
        pennies,
        [(half, half), (half, [0.5 + 1e-12, 0.5 - 1e-12]), ([1.0], half)],
        method="test",
        solver="none",
    )
    assert len(result.equilibria) == 1 and result.rejected == 1
    assert "1 candidate(s) failed verification" in result.message


def test_result_arrays_are_read_only_copies():
    """VERIFY-1: an equilibrium's strategies and payoffs are read-only copies: neither the
    caller's candidate arrays nor writes to the result can change a verified answer."""
    pennies = NormalFormGame.zero_sum([[1, -1], [-1, 1]])
    x, y = np.array([0.5, 0.5]), np.array([0.5, 0.5])
    (eq,) = verified_nash_result(pennies, [(x, y)], method="test", solver="none").equilibria
    x[0] = 1.0
    assert eq.strategies[0].tolist() == [0.5, 0.5]
    for array in (*eq.strategies, eq.payoffs):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 2.0


def test_results_built_from_their_fields_equal_those_of_their_constructors():
    """VERIFY-1: the two-player solvers build their results from a dict of every field at once
    (``results._instance``); the objects are those the dataclass constructors give: the same
    fields in the same order, equal, with the same repr, frozen, and pickled alike."""
    import dataclasses
    import pickle

    from gametheory.results import Equilibrium, NashResult, ZeroSumResult
    from gametheory.solvers import lemke_howson, solve_zero_sum

    game = NormalFormGame.from_bimatrix([[3.0, 0.0], [5.0, 1.0]], [[3.0, 5.0], [0.0, 1.0]])
    results = [lemke_howson(game), solve_zero_sum(NormalFormGame.zero_sum([[1.0, -1.0],
                                                                            [-1.0, 1.0]]))]
    results.append(results[0].equilibria[0])
    for result, cls in zip(results, (NashResult, ZeroSumResult, Equilibrium), strict=True):
        assert type(result) is cls
        assert list(vars(result)) == [f.name for f in dataclasses.fields(cls)]
        built = cls(**vars(result))
        assert built == result and repr(built) == repr(result)
        assert repr(pickle.loads(pickle.dumps(result))) == repr(built)
        with pytest.raises(dataclasses.FrozenInstanceError):
            result.gap = 1.0  # type: ignore[misc]
