"""Properties of the minimax LP; see proofs_notes/two_player_nash.md."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis.strategies import booleans, integers, lists

from gametheory.errors import SolverError
from gametheory.game import NormalFormGame
from gametheory.gaps import nash_gap
from gametheory.results import Status
from gametheory.solvers import zero_sum
from gametheory.solvers._dense_simplex import ITERATION_LIMIT, OPTIMAL
from gametheory.solvers._minimax_kernel import NOT_CONSTANT_SUM, zero_sum_solve
from gametheory.solvers.lemke_howson import lemke_howson_all
from gametheory.solvers.support_enumeration import support_enumeration
from gametheory.solvers.vertex_enumeration import vertex_enumeration
from gametheory.solvers.zero_sum import solve_zero_sum
from gametheory.testing import data, games, seeds, zero_sum_games
from gametheory.tolerances import EQUILIBRIUM_TOL, scaled

BACKENDS = ["auto", "simplex", "highs"]


def bound(game: NormalFormGame) -> float:
    return EQUILIBRIUM_TOL * max(1.0, game.payoff_scale)


@pytest.mark.parametrize("solver", BACKENDS)
@given(game=zero_sum_games(max_actions=6))
def test_value_equals_payoff_of_every_equilibrium_of_other_methods(solver, game) -> None:
    """TPN-ZS-1 (proofs_notes/two_player_nash.md)."""
    result = solve_zero_sum(game, solver=solver)
    assert result.status is Status.SUCCESS
    assert nash_gap(game, result.strategies) <= bound(game)
    assert abs(result.value - result.dual_value) <= bound(game)
    others = [*vertex_enumeration(game).equilibria, *lemke_howson_all(game).equilibria]
    if max(game.shape) <= 4:
        others += support_enumeration(game).equilibria
    for equilibrium in others:
        assert abs(equilibrium.payoffs[0] - result.value) <= 2 * bound(game)
        assert abs(equilibrium.payoffs[1] + result.value) <= 2 * bound(game)


@pytest.mark.parametrize("solver", BACKENDS)
@given(d=data())
def test_value_on_integer_games_with_ties(solver, d) -> None:
    """TPN-ZS-1 (proofs_notes/two_player_nash.md): degenerate zero-sum games (integer payoffs)."""
    game = NormalFormGame.zero_sum(d.draw(games(n_players=2, max_actions=4)).payoffs[0])
    result = solve_zero_sum(game, solver=solver)
    assert result.status is Status.SUCCESS
    for equilibrium in vertex_enumeration(game).equilibria:
        assert abs(equilibrium.payoffs[0] - result.value) <= 2 * bound(game)


@settings(max_examples=20)
@given(game=zero_sum_games(max_actions=8), seed=seeds)
def test_constant_sum_games_are_solved_by_the_shifted_zero_sum_game(game, seed) -> None:
    """TPN-ZS-2 (proofs_notes/two_player_nash.md): A + B = c has the equilibria of (A, -A)."""
    c = float(np.random.default_rng(seed).uniform(-5, 5))
    a = game.payoffs[0]
    shifted = NormalFormGame.from_bimatrix(a, c - a)
    result = solve_zero_sum(shifted)
    assert abs(result.value - solve_zero_sum(game).value) <= bound(game)
    assert nash_gap(shifted, result.strategies) <= bound(shifted)


def test_known_values() -> None:
    """TPN-ZS-1 (proofs_notes/two_player_nash.md): published values.

    Matching pennies and rock-paper-scissors have value 0 with uniform play; the game
    [[2, -1], [-1, 1]] has value 1/5 with x = y = (2/5, 3/5) (solve the 2 x 2 indifference
    equations by hand: 2y - (1 - y) = -y + (1 - y)).
    """
    rps = solve_zero_sum(NormalFormGame.zero_sum([[0, -1, 1], [1, 0, -1], [-1, 1, 0]]))
    assert abs(rps.value) <= 1e-9
    assert np.allclose(rps.strategies[0], 1 / 3) and np.allclose(rps.strategies[1], 1 / 3)
    small = solve_zero_sum(NormalFormGame.zero_sum([[2, -1], [-1, 1]]))
    assert abs(small.value - 0.2) <= 1e-9
    assert np.allclose(small.strategies[0], [0.4, 0.6]) and np.allclose(
        small.strategies[1], [0.4, 0.6]
    )


def _degenerate_zero_sum(d) -> NormalFormGame:
    """Integer payoffs in -2..2 with one row and one column duplicated: ties everywhere."""
    m, n = d.draw(integers(2, 6)), d.draw(integers(2, 6))
    a = np.array(d.draw(lists(integers(-2, 2), min_size=m * n, max_size=m * n)), float)
    a = a.reshape(m, n)
    a[d.draw(integers(0, m - 1))] = a[0]
    a[:, d.draw(integers(0, n - 1))] = a[:, 0]
    return NormalFormGame.zero_sum(a)


@settings(max_examples=30)
@given(d=data(), degenerate=booleans())
def test_numpy_and_compiled_simplex_agree(d, degenerate) -> None:
    """TPN-ZS-1 (proofs_notes/two_player_nash.md): the numpy twin pivots as the compiled
    simplex does, on nondegenerate and on degenerate games (duplicated rows and columns,
    integer ties): the same strategies and values."""
    game = _degenerate_zero_sum(d) if degenerate else d.draw(zero_sum_games(max_actions=6))
    compiled = zero_sum._dense_simplex(game.payoffs[0])
    twin = zero_sum._dense_simplex(game.payoffs[0], twin=True)
    assert compiled is not None and twin is not None
    for first, second in zip(compiled, twin, strict=True):
        assert np.allclose(first, second, rtol=0.0, atol=1e-9)
    assert nash_gap(game, compiled[:2]) <= bound(game)


@settings(max_examples=30)
@given(d=data(), degenerate=booleans())
def test_the_one_compiled_call_is_the_numpy_path_and_verifies(d, degenerate) -> None:
    """TPN-ZS-3 (proofs_notes/two_player_nash.md): the single compiled call of the default
    path gives the numpy twin's strategies and values, its gap is ``nash_gap``'s, its bound
    ``scaled(tol, payoffs)``, and it refuses a game that is not constant-sum."""
    game = _degenerate_zero_sum(d) if degenerate else d.draw(zero_sum_games(max_actions=6))
    m = game.shape[0]
    out = np.full(sum(game.shape), np.nan)
    code, value, dual, gap, kept, limit, unit, _, _ = zero_sum_solve(
        game.payoffs, out, 1e-12, EQUILIBRIUM_TOL, -1.0
    )
    x, y = out[:m], out[m:]
    twin = zero_sum._dense_simplex(game.payoffs[0], twin=True)
    assert code == OPTIMAL and twin is not None and kept
    a = game.payoffs[0]
    span = max(float(a.max() - a.min()), 0.0) or 1.0
    np.testing.assert_allclose(x, twin[0], atol=1e-9)
    np.testing.assert_allclose(y, twin[1], atol=1e-9)
    scale = max(1.0, game.payoff_scale)
    assert value == pytest.approx((twin[2] - 1.0) * span + a.min(), abs=1e-9 * scale)
    assert dual == pytest.approx((twin[3] - 1.0) * span + a.min(), abs=1e-9 * scale)
    assert gap == pytest.approx(nash_gap(game, (x, y)), rel=1e-9, abs=1e-12 * scale)
    assert limit == pytest.approx(scaled(None, game.payoffs), rel=1e-15)
    if a.size > 1:  # A + B = 1 + k I is not constant
        b = 1.0 - a + d.draw(integers(1, 3)) * np.eye(*a.shape)
        shifted = NormalFormGame.from_bimatrix(a, b)
        code = zero_sum_solve(shifted.payoffs, out, 1e-12, EQUILIBRIUM_TOL, -1.0)[0]
        assert code == NOT_CONSTANT_SUM


PENNIES = NormalFormGame.zero_sum([[1.0, -1.0], [-1.0, 1.0]])


def test_the_answering_solver_is_named() -> None:
    """TPN-ZS-1 (proofs_notes/two_player_nash.md): ``auto`` answers small games by the dense
    simplex and large ones by HiGHS, and the result says which."""
    assert solve_zero_sum(PENNIES).solver == "dense-simplex"
    assert solve_zero_sum(PENNIES, solver="simplex").solver == "dense-simplex"
    assert solve_zero_sum(PENNIES, solver="highs").solver == "highs"
    rng = np.random.default_rng(5)
    large = NormalFormGame.zero_sum(rng.uniform(-1, 1, size=(101, 100)))
    assert large.payoffs[0].size > zero_sum.SIMPLEX_MAX_CELLS
    result = solve_zero_sum(large)
    assert result.solver == "highs" and result.status is Status.SUCCESS


def test_a_failed_simplex_raises_or_is_retried_by_highs(monkeypatch) -> None:
    """TPN-ZS-1 (proofs_notes/two_player_nash.md): when the dense simplex stops without an
    optimal basis, ``solver="simplex"`` raises ``SolverError`` naming the next step, and
    ``auto`` solves again with HiGHS, says so and names HiGHS as the solver."""
    game = NormalFormGame.zero_sum([[2.0, -1.0], [-1.0, 1.0]])
    stopped = (ITERATION_LIMIT, 0.0, 0.0, 0.0, False, 0.0, -1.0, 0.0, 0.0)
    monkeypatch.setattr(zero_sum, "_compiled", lambda *args: stopped)
    with pytest.raises(SolverError, match="dense simplex stopped.*try solver='highs'"):
        solve_zero_sum(game, solver="simplex")
    result = solve_zero_sum(game)
    assert result.solver == "highs" and result.status is Status.SUCCESS
    assert "stopped without an optimal basis; solved by HiGHS" in result.message
    assert abs(result.value - 0.2) <= 1e-9


def test_a_wrong_simplex_answer_is_caught(monkeypatch) -> None:
    """TPN-ZS-1 (proofs_notes/two_player_nash.md): a dense-simplex answer that fails
    verification is never a success: ``auto`` solves again with HiGHS and says so;
    ``solver="simplex"`` returns it as ``INACCURATE`` with its gap."""
    game = NormalFormGame.zero_sum([[2.0, -1.0], [-1.0, 1.0]])
    wrong = (np.array([1.0, 0.0]), np.array([1.0, 0.0]), 1.5, 1.5)  # pure (0, 0): not optimal

    def answers_wrong(payoffs, out, rounding_tol, relative, unit):
        # The compiled path with its simplex answering ``wrong``: the gate still checks it.
        (x, y), gap, kept, bound = zero_sum._verify(game, wrong, relative)
        out[:2], out[2:4] = x, y
        return OPTIMAL, 2.0, 2.0, gap, kept, bound, unit, 1.0, 1.0

    monkeypatch.setattr(zero_sum, "_compiled", answers_wrong)
    result = solve_zero_sum(game)
    assert result.solver == "highs" and result.status is Status.SUCCESS
    assert "failed verification; solved again by HiGHS" in result.message
    assert abs(result.value - 0.2) <= 1e-9
    strict = solve_zero_sum(game, solver="simplex")
    assert strict.solver == "dense-simplex" and strict.status is Status.INACCURATE
    assert strict.gap == pytest.approx(nash_gap(game, (wrong[0], wrong[1])))
    assert "Nash gap" in strict.message
