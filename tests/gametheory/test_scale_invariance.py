"""Scale invariance: the equilibria of ``c * G`` are those of ``G``, for every solver and check.

Property VERIFY-2 of proofs_notes/verification.md (and GAP-TOL-1 of equilibrium_gaps.md): with
tolerances relative to the payoff range, multiplying every payoff by ``c > 0`` changes no
verdict, no support and no profile, and multiplies every gap, payoff and value by ``c``, for
``c`` from ``1e-12`` to ``1e12``.
"""

from __future__ import annotations

import json
import logging
import warnings
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from gametheory import catalog
from gametheory.certify import certify_cce, certify_ce, certify_nash
from gametheory.cli import main
from gametheory.fast.correlated import CoarseCorrelatedStageSolver, CorrelatedStageSolver
from gametheory.fast.nash import WelfareNashStageSolver
from gametheory.fast.zero_sum import MinimaxStageSolver
from gametheory.game import NormalFormGame
from gametheory.gaps import (
    best_responses,
    cce_gap,
    ce_gap,
    is_cce,
    is_ce,
    is_nash,
    nash_gap,
    regrets,
)
from gametheory.nfg import write_nfg
from gametheory.results import NashResult
from gametheory.solvers.coarse_correlated import coarse_correlated_equilibrium
from gametheory.solvers.correlated import correlated_equilibrium
from gametheory.solvers.lemke_howson import lemke_howson, lemke_howson_all
from gametheory.solvers.pure import pure_nash_equilibria
from gametheory.solvers.support_enumeration import support_enumeration
from gametheory.solvers.support_search import max_welfare_equilibrium, support_search
from gametheory.solvers.vertex_enumeration import vertex_enumeration
from gametheory.solvers.welfare_milp import max_welfare_nash
from gametheory.solvers.zero_sum import solve_zero_sum
from gametheory.testing import games, generic_games, joint_distributions, mixed_profiles
from gametheory.tolerances import payoff_unit, scaled

#: Scales from 1e-12 to 1e12, not only powers of ten (their products with the payoffs are not
#: exact in binary).
SCALES = st.floats(-12.0, 12.0).map(lambda e: float(10.0**e))
#: Exponents of ten for the exact certificates.
DECIMAL_EXPONENTS = st.integers(-12, 12)

PROFILE_ATOL = 1e-6


def scaled_game(game: NormalFormGame, c: float) -> NormalFormGame:
    return NormalFormGame(c * game.payoffs)


def profiles(result: NashResult) -> list[tuple[np.ndarray, ...]]:
    return [e.strategies for e in result.equilibria]


def assert_same_profiles(a: NashResult, b: NashResult) -> None:
    """The two results hold the same profiles, in the same order, to PROFILE_ATOL."""
    assert a.status == b.status, (a.message, b.message)
    assert len(a.equilibria) == len(b.equilibria), (profiles(a), profiles(b))
    for x, y in zip(a.equilibria, b.equilibria, strict=True):
        for s, t in zip(x.strategies, y.strategies, strict=True):
            np.testing.assert_allclose(s, t, rtol=0, atol=PROFILE_ATOL)


def assert_scaled_payoffs(small: NashResult, scaled_result: NashResult, c: float,
                          game: NormalFormGame) -> None:
    unit = scaled(1e-6, game.payoffs)
    for e, f in zip(small.equilibria, scaled_result.equilibria, strict=True):
        np.testing.assert_allclose(f.payoffs / c, e.payoffs, rtol=0, atol=unit + 1e-12)
        assert f.gap / c <= scaled(None, game.payoffs)


def quiet(function: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # degenerate games warn; the property is about answers
        return function(*args, **kwargs)


# -- the gap and verdict functions ---------------------------------------------------------


@given(
    games(n_players=st.integers(1, 3), max_actions=3, values=st.floats(-10, 10)), SCALES,
    st.data(),
)
@example(catalog.matching_pennies(), 1e-12, None).via("the extremes of the range")
@example(catalog.matching_pennies(), 1e12, None).via("the extremes of the range")
def test_gaps_scale_and_verdicts_do_not_change(
    game: NormalFormGame, c: float, data: st.DataObject | None
) -> None:
    """VERIFY-2: every gap of ``c * G`` is ``c`` times that of ``G`` (to rounding), and
    ``is_nash``, ``is_ce``, ``is_cce`` and ``best_responses`` give the same verdicts.
    See proofs_notes/verification.md."""
    big = scaled_game(game, c)
    if data is None:
        profile: tuple[np.ndarray, ...] = tuple(np.eye(m)[0] for m in game.shape)
        distribution = np.full(game.shape, 1.0 / game.n_profiles)
    else:
        profile = data.draw(mixed_profiles(game))
        distribution = data.draw(joint_distributions(game))
    rounding = 1e-12 * game.payoff_scale
    np.testing.assert_allclose(regrets(big, profile) / c, regrets(game, profile), atol=rounding)
    checks = [
        (nash_gap, is_nash, profile),
        (ce_gap, is_ce, distribution),
        (cce_gap, is_cce, distribution),
    ]
    for gap, verdict, point in checks:
        g, g_big = gap(game, point), gap(big, point)
        assert abs(g_big / c - g) <= rounding
        bound = scaled(None, game.payoffs)
        assume(abs(g - bound) > 1e-9 * bound)  # exactly on the boundary rounding decides
        assert verdict(big, point) == verdict(game, point) == (g <= bound)
    for player in range(game.n_players):
        d = game.deviation_payoffs(profile, player)
        near = np.abs(d - (d.max() - scaled(None, game.payoffs)))
        assume(bool(np.all(near > 1e-9 * game.payoff_scale)))
        assert (
            best_responses(big, profile, player).tolist()
            == best_responses(game, profile, player).tolist()
        )


def decimal_scaled(game: NormalFormGame, exponent: int) -> NormalFormGame:
    """``10**exponent * G`` for integer payoffs, each entry the float read from ``"{u}e{k}"``,
    whose ``decimal`` rational is exactly ``10**k * u`` (a float product may round off it)."""
    text = np.vectorize(lambda u: float(f"{int(u)}e{exponent}"), otypes=[float])
    return NormalFormGame(text(game.payoffs))


@given(games(n_players=st.integers(2, 3), max_actions=3), DECIMAL_EXPONENTS, st.data())
@example(catalog.chicken(), -12, None).via("the extremes of the range")
@example(catalog.chicken(), 12, None).via("the extremes of the range")
def test_certificates_do_not_depend_on_the_scale(
    game: NormalFormGame, exponent: int, data: st.DataObject | None
) -> None:
    """VERIFY-2 and CERT-1: the exact verdicts on ``c * G`` (``c`` a power of ten, so the decimal
    rationals are exactly ``c`` times those of ``G``) are those on ``G``, with the same exact
    profile and payoffs and gains times ``c``.
    See proofs_notes/verification.md."""
    big = decimal_scaled(game, exponent)
    if data is None:
        profile: tuple[np.ndarray, ...] = ((1 / 3, 2 / 3), (1 / 3, 2 / 3))  # chicken's mixed NE
        distribution = np.array([[0, 1 / 3], [1 / 3, 1 / 3]])
    else:
        pure = data.draw(st.tuples(*(st.integers(0, m - 1) for m in game.shape)))
        profile = tuple(np.eye(m)[a] for m, a in zip(game.shape, pure, strict=True))
        distribution = data.draw(joint_distributions(game))
    exact_c = Fraction(10) ** exponent
    small_nash, big_nash = certify_nash(game, profile), certify_nash(big, profile)
    assert small_nash.is_equilibrium == big_nash.is_equilibrium
    assert small_nash.strategies == big_nash.strategies
    assert big_nash.payoffs == tuple(exact_c * u for u in small_nash.payoffs)
    for certify in (certify_ce, certify_cce):
        small, large = certify(game, distribution), certify(big, distribution)
        assert small.is_equilibrium == large.is_equilibrium
        assert large.worst_gain == exact_c * small.worst_gain


# -- the solvers ----------------------------------------------------------------------------


@given(games(n_players=st.integers(1, 3), max_actions=3), SCALES)
@example(catalog.matching_pennies(), 1e-7).via("matching pennies times 1e-7 had 4 pure NE")
@example(catalog.matching_pennies(), 1e-12).via("the extremes of the range")
@example(catalog.prisoners_dilemma(), 1e12).via("the extremes of the range")
def test_pure_equilibria_of_scaled_games(game: NormalFormGame, c: float) -> None:
    """VERIFY-2: ``pure_nash_equilibria`` finds exactly the same pure profiles in ``c * G``
    as in ``G``, which are those of a brute-force check in exact integer arithmetic.
    See proofs_notes/verification.md."""
    small, big = pure_nash_equilibria(game), pure_nash_equilibria(scaled_game(game, c))
    assert_same_profiles(small, big)
    assert_scaled_payoffs(small, big, c, game)
    u = game.payoffs.astype(np.int64)  # integer payoffs: the oracle is exact
    expected = [
        cell for cell in np.ndindex(*game.shape)
        if all(u[(i, *cell)] == u[i].max(axis=i)[cell[:i] + cell[i + 1:]]
               for i in range(game.n_players))
    ]
    found = [tuple(int(np.argmax(s)) for s in e.strategies) for e in big.equilibria]
    assert found == expected


def random_3x3_times(c: float) -> NormalFormGame:
    payoffs = np.random.default_rng(1).integers(-5, 6, size=(2, 3, 3)).astype(float)
    return NormalFormGame(c * payoffs)


def test_the_reported_scaled_games_keep_their_pure_equilibria() -> None:
    """VERIFY-2: the reported cases: matching pennies times 1e-7 has no pure equilibrium (it
    had 4), and a random 3x3 game times 1e-9 keeps its single one (all 9 cells were reported).
    See proofs_notes/verification.md."""
    pennies = NormalFormGame(1e-7 * catalog.matching_pennies().payoffs)
    assert pure_nash_equilibria(pennies).equilibria == ()
    assert len(pure_nash_equilibria(random_3x3_times(1.0)).equilibria) == 1
    assert len(pure_nash_equilibria(random_3x3_times(1e-9)).equilibria) == 1
    assert support_search(pennies).equilibrium.support() == ((0, 1), (0, 1))


@given(games(n_players=2, max_actions=3), SCALES)
@example(catalog.von_stengel_degenerate(), 1e-12).via("the extremes of the range")
@example(catalog.battle_of_the_sexes(), 1e12).via("the extremes of the range")
def test_support_enumeration_of_scaled_games(game: NormalFormGame, c: float) -> None:
    """VERIFY-2: support enumeration returns the same equilibria for ``c * G`` as for ``G``,
    integer games with ties and degeneracies included.
    See proofs_notes/verification.md."""
    small = quiet(support_enumeration, game)
    big = quiet(support_enumeration, scaled_game(game, c))
    assert_same_profiles(small, big)
    assert_scaled_payoffs(small, big, c, game)


@pytest.mark.parametrize(
    "solver",
    [vertex_enumeration, lemke_howson, lemke_howson_all],
    ids=["vertex_enumeration", "lemke_howson", "lemke_howson_all"],
)
@given(game=generic_games(n_players=2, min_actions=2, max_actions=4), c=SCALES)
@example(game=catalog.chicken(), c=1e-12).via("the extremes of the range")
@example(game=catalog.chicken(), c=1e12).via("the extremes of the range")
def test_bimatrix_solvers_on_scaled_games(
    solver: Callable[[NormalFormGame], NashResult], game: NormalFormGame, c: float
) -> None:
    """VERIFY-2: vertex enumeration and Lemke-Howson find the same equilibria for ``c * G`` as
    for ``G`` (generic games, where the answer is determined without ties).
    See proofs_notes/verification.md."""
    small, big = solver(game), solver(scaled_game(game, c))
    assert_same_profiles(small, big)
    assert_scaled_payoffs(small, big, c, game)


@given(generic_games(n_players=2, max_actions=3), SCALES)
@settings(max_examples=15)
@example(catalog.chicken(), 1e-12).via("the extremes of the range")
@example(catalog.chicken(), 1e12).via("the extremes of the range")
def test_welfare_milp_on_scaled_games(game: NormalFormGame, c: float) -> None:
    """VERIFY-2: the welfare-maximising equilibrium of ``c * G`` is that of ``G`` (generic
    payoffs: the optimum is unique) and its welfare is ``c`` times as large.
    See proofs_notes/verification.md."""
    small, big = max_welfare_nash(game), max_welfare_nash(scaled_game(game, c))
    assert_same_profiles(small, big)
    assert_scaled_payoffs(small, big, c, game)


@given(generic_games(n_players=st.integers(2, 3), max_actions=2), SCALES)
@settings(max_examples=15)
@example(catalog.volunteers_dilemma(), 1e-12).via("the extremes of the range")
@example(catalog.volunteers_dilemma(), 1e12).via("the extremes of the range")
def test_support_search_on_scaled_games(game: NormalFormGame, c: float) -> None:
    """VERIFY-2: the n-player support search returns the same equilibria, and the same
    welfare-maximising one, for ``c * G`` as for ``G``.
    See proofs_notes/verification.md."""
    big_game = scaled_game(game, c)
    small = support_search(game, max_equilibria=None)
    big = support_search(big_game, max_equilibria=None)
    assert_same_profiles(small, big)
    assert_scaled_payoffs(small, big, c, game)
    assert_same_profiles(max_welfare_equilibrium(game), max_welfare_equilibrium(big_game))


@given(generic_games(n_players=2, max_actions=4), SCALES)
@example(catalog.matching_pennies(), 1e-12).via("the extremes of the range")
@example(catalog.matching_pennies(), 1e12).via("the extremes of the range")
def test_zero_sum_solver_on_scaled_games(game: NormalFormGame, c: float) -> None:
    """VERIFY-2: the value of ``c * G`` is ``c`` times the value of ``G``, with the same
    optimal strategies (unique for generic payoffs).
    See proofs_notes/verification.md."""
    zero_sum = NormalFormGame.zero_sum(game.payoffs[0])
    small, big = solve_zero_sum(zero_sum), solve_zero_sum(scaled_game(zero_sum, c))
    assert small.success and big.success, (small.message, big.message)
    unit = payoff_unit(zero_sum.payoffs)
    # Dividing by c rounds relative to the value itself, which in a game with a tiny range
    # (a 1 x 1 game has none) is far larger than the range.
    assert abs(big.value / c - small.value) <= 1e-9 * unit + 1e-12 * abs(small.value)
    assert big.gap / c <= scaled(None, zero_sum.payoffs)
    for s, t in zip(small.strategies, big.strategies, strict=True):
        np.testing.assert_allclose(s, t, rtol=0, atol=PROFILE_ATOL)


CORRELATED = [
    (correlated_equilibrium, ce_gap),
    (coarse_correlated_equilibrium, cce_gap),
]


@pytest.mark.parametrize("solve,gap", CORRELATED, ids=["ce", "cce"])
@pytest.mark.parametrize("objective", ["utilitarian", "egalitarian", "republican"])
@given(game=generic_games(n_players=2, max_actions=3), c=SCALES)
@settings(max_examples=10)
@example(game=catalog.chicken(), c=1e-12).via("the extremes of the range")
@example(game=catalog.chicken(), c=1e12).via("the extremes of the range")
def test_correlated_programs_on_scaled_games(
    solve: Callable[..., Any], gap: Callable[..., float], objective: str,
    game: NormalFormGame, c: float,
) -> None:
    """VERIFY-2: the CE and CCE programs return the same distribution for ``c * G`` as for
    ``G`` (the optimum and its tie-break are unique), with objective value and gap times ``c``.
    See proofs_notes/verification.md."""
    big_game = scaled_game(game, c)
    small, big = solve(game, objective=objective), solve(big_game, objective=objective)
    assert small.success and big.success, (small.message, big.message)
    np.testing.assert_allclose(big.distribution, small.distribution, rtol=0, atol=1e-5)
    unit = payoff_unit(game.payoffs)
    assert abs(big.objective_value / c - small.objective_value) <= 1e-6 * unit
    assert big.gap == pytest.approx(gap(big_game, big.distribution), abs=0)
    assert big.gap <= scaled(None, big_game.payoffs)


FAST = [
    ("welfare-nash", lambda shape: WelfareNashStageSolver(shape)),
    ("ce", lambda shape: CorrelatedStageSolver(shape)),
    ("cce", lambda shape: CoarseCorrelatedStageSolver(shape)),
]


STAGE_GAMES = st.one_of(
    generic_games(n_players=2, min_actions=2, max_actions=3),
    generic_games(n_players=3, min_actions=2, max_actions=2),
)


@pytest.mark.parametrize("make", [f for _, f in FAST], ids=[name for name, _ in FAST])
@given(game=STAGE_GAMES, c=SCALES)
@example(game=catalog.chicken(), c=1e-12).via("the extremes of the range")
@example(game=catalog.chicken(), c=1e12).via("the extremes of the range")
def test_fast_stage_solvers_on_scaled_games(
    make: Callable[[tuple[int, ...]], Any], game: NormalFormGame, c: float
) -> None:
    """VERIFY-2: the fast stage solvers select the same equilibrium for ``c * G`` as for ``G``,
    with values and gap times ``c``, and fall back to the reference path for neither or both.
    See proofs_notes/verification.md."""
    small_solver, big_solver = make(game.shape), make(game.shape)
    logging.disable(logging.WARNING)  # fallbacks are logged; they are counted below
    try:
        small, big = small_solver(game.payoffs), big_solver(c * game.payoffs)
    finally:
        logging.disable(logging.NOTSET)
    # The compiled path solves the same normalised program, so it is kept (or lost) alike.
    assert big_solver.fallbacks == small_solver.fallbacks
    np.testing.assert_allclose(big.distribution, small.distribution, rtol=0, atol=1e-5)
    unit = payoff_unit(game.payoffs)
    np.testing.assert_allclose(big.values / c, small.values, rtol=0, atol=1e-6 * unit)
    assert big.gap / c <= scaled(None, game.payoffs)


@given(generic_games(n_players=2, min_actions=2, max_actions=4), SCALES)
@example(catalog.matching_pennies(), 1e-12).via("the extremes of the range")
@example(catalog.matching_pennies(), 1e12).via("the extremes of the range")
def test_fast_minimax_on_scaled_games(game: NormalFormGame, c: float) -> None:
    """VERIFY-2: the fast minimax solver gives the same strategies for ``c * G`` as for ``G``
    and the value times ``c``; its compiled simplex is kept (or lost) alike at every scale.
    See proofs_notes/verification.md."""
    a = game.payoffs[0]
    small_solver, big_solver = MinimaxStageSolver(a.shape), MinimaxStageSolver(a.shape)
    logging.disable(logging.WARNING)
    try:
        small, big = small_solver(np.stack([a, -a])), big_solver(c * np.stack([a, -a]))
    finally:
        logging.disable(logging.NOTSET)
    assert big_solver.fallbacks == small_solver.fallbacks
    unit = payoff_unit(np.stack([a, -a]))
    assert abs(big.values[0] / c - small.values[0]) <= 1e-9 * unit
    for s, t in zip(small.strategies, big.strategies, strict=True):
        np.testing.assert_allclose(s, t, rtol=0, atol=PROFILE_ATOL)


# -- the command line -----------------------------------------------------------------------


def test_cli_reports_no_pure_equilibrium_of_scaled_pennies(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """VERIFY-2: ``nash FILE --method pure`` on matching pennies times 1e-7 reports status
    ``not_found`` with no equilibrium and exit status 1 (it reported 4 with exit 0); the
    n-player method finds the mixed equilibrium with a gap of 0 in the game's units.
    See proofs_notes/verification.md."""
    path = tmp_path / "pennies.nfg"
    write_nfg(NormalFormGame(1e-7 * catalog.matching_pennies().payoffs), path)
    assert main(["nash", str(path), "--method", "pure"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["status"] == "not_found" and report["equilibria"] == []
    assert main(["nash", str(path), "--method", "n-player"]) == 0
    (equilibrium,) = json.loads(capsys.readouterr().out)["equilibria"]
    assert equilibrium["strategies"] == [[0.5, 0.5], [0.5, 0.5]]
    assert equilibrium["gap"] <= 1e-6 * 2e-7


def test_the_soccer_stage_game_of_tiny_payoffs_keeps_its_strict_equilibrium() -> None:
    """VERIFY-2 on the stage game where the default soccer study's Q tables first changed when
    the tolerances became relative to the payoff range (see proofs_notes/verification.md): team
    B's Nash-Q stage game at state 256 in match 2, every payoff 0 but those of the joint action
    ``(0, 0, 1)``, about 1.5e-7 for each robot. ``(0, 0, 1)`` is a strict pure equilibrium and
    the only one of positive welfare, so its payoffs are the values, as for the game times 1e7.
    Under the former absolute unit ``max(1, max |u|)`` every payoff looked tied with 0 and the
    solver returned ``(0, 0, 0)`` with values 0: a profile whose gap, 1.49e-7, is the game's
    whole range."""
    payoffs = np.zeros((3, 3, 3, 3))
    payoffs[:, 0, 0, 1] = [1.43029547e-07, 2.01836723e-07, 1.49432942e-07]
    solution = WelfareNashStageSolver((3, 3, 3))(payoffs)
    np.testing.assert_array_equal(solution.values, payoffs[:, 0, 0, 1])
    assert solution.distribution[0, 0, 1] == 1.0
    big = WelfareNashStageSolver((3, 3, 3))(1e7 * payoffs)
    np.testing.assert_allclose(big.values / 1e7, solution.values, rtol=1e-12, atol=0)
    assert nash_gap(NormalFormGame(payoffs), [np.eye(3)[0], np.eye(3)[0], np.eye(3)[0]]) >= (
        payoffs[2, 0, 0, 1])
