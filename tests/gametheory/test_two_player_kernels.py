"""The compiled two-player kernels against their numpy references, and the game's caches."""

import importlib
import itertools
import pickle
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, example, given
from hypothesis import strategies as st

from gametheory import NormalFormGame, nash_gap
from gametheory import _bimatrix_gap as gate
from gametheory.solvers import _kernels
from gametheory.solvers._bimatrix import positive_matrices
from gametheory.solvers._polytope import LABEL_TOL, enumerate_vertices
from gametheory.testing import data, degenerate_games, games, generic_games, mixed_profiles
from gametheory.tolerances import payoff_unit, scaled
from tests.gametheory.brute_force import solve_exactly

support_enumeration = importlib.import_module("gametheory.solvers.support_enumeration")
vertex_enumeration = importlib.import_module("gametheory.solvers.vertex_enumeration")
lemke_howson = importlib.import_module("gametheory.solvers.lemke_howson")


two_player_games = st.one_of(
    games(max_actions=4, values=st.integers(-2, 2).map(float)),
    generic_games(max_actions=5),
    degenerate_games(max_actions=4),
)


def _perturbed(d, game):
    """A candidate near a profile of ``game``: round-off, a zero total, nan or inf included."""
    x, y = d.draw(mixed_profiles(game))
    kind = d.draw(st.sampled_from(["exact", "noise", "zero", "nan", "inf", "scaled"]))
    if kind == "noise":
        x = x + d.draw(st.floats(-1e-12, 1e-12))
    elif kind == "zero":
        x = np.zeros_like(x)
    elif kind == "nan":
        x = x.copy()
        x[0] = np.nan
    elif kind == "inf":
        y = y.copy()
        y[-1] = np.inf
    elif kind == "scaled":
        y = 3.0 * y
    return np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)


@given(data(), two_player_games)
def test_compiled_gate_equals_its_numpy_reference_and_nash_gap(d, game):
    """VERIFY-3: the compiled two-player gate gives the numpy reference's normalised
    strategies, payoffs, gaps and verdicts, and its gaps are ``nash_gap``'s."""
    candidates = [_perturbed(d, game) for _ in range(d.draw(st.integers(1, 4)))]
    candidates.append(candidates[0])  # an exact duplicate
    xs = np.array([x for x, _ in candidates])
    ys = np.array([y for _, y in candidates])
    unit = payoff_unit(game.payoffs)
    compiled = gate.verify_bimatrix(game.payoffs, xs, ys, 1e-6, -1.0, True, 1e-9)
    reference = gate.verify_bimatrix_numpy(game.payoffs, xs, ys, 1e-6, -1.0, True, 1e-9)
    bound = scaled(None, game.payoffs)
    assert compiled[5] == pytest.approx(bound, rel=1e-15) and compiled[6] == unit
    assert reference[5] == pytest.approx(bound, rel=1e-15) and reference[6] == unit
    valid = np.isfinite(reference[3])
    np.testing.assert_array_equal(np.isfinite(compiled[3]), valid)
    # Off the bound itself, where one rounding could flip the verdict either way.
    assume(np.all(np.abs(reference[3][valid] - bound) > 1e-9 * max(unit, 1e-300)))
    np.testing.assert_array_equal(compiled[4], reference[4])
    for got, want in zip(compiled[:3], reference[:3], strict=True):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * max(unit, 1.0))
    np.testing.assert_allclose(
        compiled[3][valid], reference[3][valid], rtol=1e-9, atol=1e-12 * max(unit, 1.0)
    )
    for k in np.flatnonzero(valid):
        profile = (compiled[0][k], compiled[1][k])
        assert compiled[3][k] == pytest.approx(
            nash_gap(game, profile), rel=1e-9, abs=1e-12 * max(unit, 1.0)
        )
    assert compiled[4][-1] == gate.DUPLICATE or compiled[4][0] == gate.REJECTED


# Degenerate integer games on which the numpy twin, then a batched ``numpy.linalg.solve``, kept
# a pair whose system is exactly singular (its pivot rounded to about 1e-16) and the kernel did
# not: an equilibrium with supports of sizes 2 and 3, and a point inside a continuum (rows 0 and
# 2 of the row player's payoffs agree on the column support).
UNEQUAL_SUPPORTS = NormalFormGame(
    np.array(
        [
            [[6, 7, 9, 8, 3], [8, 1, 8, 3, 2], [4, 9, 1, 3, 1], [6, 5, 4, 4, 6], [3, 3, 6, 7, 2]],
            [[6, 8, 7, 3, 5], [8, 4, 7, 7, 9], [7, 10, 9, 10, 7], [5, 2, 9, 5, 1], [9, 0, 0, 1, 8]],
        ],
        dtype=float,
    )
)
CONTINUUM = NormalFormGame.from_bimatrix(
    [[0, 2, 7, 5, 4], [0, 6, 6, 2, 1], [5, 3, 9, 5, 4]],
    [[4, 0, 7, 8, 0], [5, 2, 9, 1, 1], [3, 8, 8, 8, 9]],
)


def _assert_same_pass(a, b):
    """Both passes return the same pairs, bit for bit, in the same order, and the same witness:
    they do the same floating-point operations, so any difference is a divergence."""
    xs, ys, cause = support_enumeration._candidates(a, b)
    want_x, want_y, want_cause = support_enumeration._candidates_numpy(a, b)
    np.testing.assert_array_equal(xs, want_x)
    np.testing.assert_array_equal(ys, want_y)
    assert cause == want_cause


@given(st.one_of(generic_games(min_actions=1, max_actions=5), degenerate_games(max_actions=5)))
@example(UNEQUAL_SUPPORTS).via("an exactly singular system kept by numpy.linalg.solve")
@example(CONTINUUM).via("an exactly singular system kept by numpy.linalg.solve")
def test_compiled_support_pass_equals_its_numpy_reference(game):
    """TPN-SUPK-1: the compiled support pass keeps the numpy pass's support pairs, with the
    same strategies, in the same order, and names the same witness of degeneracy."""
    _assert_same_pass(*game.payoffs)


def test_compiled_support_pass_on_integer_games_with_ties():
    """TPN-SUPK-1: exact ties and exactly singular blocks (payoffs in 0..2)."""
    rng = np.random.default_rng(7)
    for _ in range(60):
        m, n = rng.integers(1, 6, size=2)
        a = rng.integers(0, 3, (m, n)).astype(float)
        b = rng.integers(0, 3, (m, n)).astype(float)
        _assert_same_pass(a, b)


def _exactly_singular(payoff, own, other):
    """Whether the indifference system of ``own`` over ``other`` is singular in rationals."""
    rows = [
        [Fraction(payoff[r, c]) - Fraction(payoff[own[0], c]) for c in other] for r in own[1:]
    ]
    return solve_exactly([*rows, [Fraction(1)] * len(other)]) is None


@pytest.mark.parametrize("low, high", [(0, 3), (-3, 4), (0, 10)], ids=["0..2", "-3..3", "0..9"])
def test_support_systems_are_solved_exactly_when_regular(low, high):
    """TPN-SUPK-2: a support pair's indifference system is solved exactly when it is regular in
    exact arithmetic, for both players, on integer games whose rescaling into ``[1, 2]`` is
    inexact in binary (ranges 6 and 9) as well as exact (range 2); with the pinned games."""
    rng = np.random.default_rng(high)
    matrices = [tuple(np.array(p) for p in g.payoffs) for g in (UNEQUAL_SUPPORTS, CONTINUUM)]
    for _ in range(40):
        m, n = rng.integers(2, 6, size=2)
        matrices.append(tuple(rng.integers(low, high, (2, m, n)).astype(float)))
    for a, b in matrices:
        pa, pb, _ = positive_matrices(a, b)
        m, n = a.shape
        for k in range(2, min(m, n) + 1):
            pairs = list(itertools.product(itertools.combinations(range(m), k),
                                           itertools.combinations(range(n), k)))
            s = np.array([p[0] for p in pairs])
            t = np.array([p[1] for p in pairs])
            _, _, y_regular = support_enumeration._solve_indifference(pa, s, t)
            _, _, x_regular = support_enumeration._solve_indifference(pb.T, t, s)
            for p, (rows, columns) in enumerate(pairs):
                assert y_regular[p] != _exactly_singular(a, rows, columns), (a, rows, columns)
                assert x_regular[p] != _exactly_singular(b.T, columns, rows), (b, rows, columns)


@given(two_player_games, st.data())
def test_compiled_lemke_howson_equals_the_numpy_path(game, d):
    """TPN-LHK-1: the single-call compiled solve ends where the numpy pivots end."""
    a, b = game.payoffs
    m, n = a.shape
    label = d.draw(st.integers(0, m + n - 1))
    x, y, pivots = _kernels.lemke_howson_solve(a, b, label, 1000 * (m + n))
    pa, pb, _ = positive_matrices(a, b)
    row, column = lemke_howson._tableaux(pa, pb)
    row_basis, column_basis, want_pivots = lemke_howson._path_numpy(
        row, column, label, 1000 * (m + n)
    )
    assert pivots == want_pivots
    assume(pivots > 0)
    want_x, want_y = np.zeros(m), np.zeros(n)
    want_x[row_basis[row_basis < m]] = row[row_basis < m, -1]
    want_y[column_basis[column_basis >= m] - m] = column[column_basis >= m, -1]
    want_x, want_y = np.clip(want_x, 0, None), np.clip(want_y, 0, None)
    np.testing.assert_allclose(x, want_x / want_x.sum(), atol=1e-12)
    np.testing.assert_allclose(y, want_y / want_y.sum(), atol=1e-12)


@given(two_player_games)
def test_compiled_complements_equal_the_numpy_solve(game):
    """TPN-VEK-1: the compiled complement step solves, accepts and flags as singular the same
    vertices as the batched numpy step."""
    a, b, _ = positive_matrices(*game.payoffs)
    m = a.shape[0]
    vertices, labels = enumerate_vertices(b.T, compiled=False)
    keep = vertices.sum(axis=1) > LABEL_TOL
    simple = labels[keep].sum(axis=1) == m
    missing = ~labels[keep][simple]
    y, inside, singular = vertex_enumeration._complements_by_solving(a, missing, True)
    want_y, want_inside, want_singular = vertex_enumeration._complements_by_solving(
        a, missing, False
    )
    np.testing.assert_array_equal(singular, want_singular)
    np.testing.assert_array_equal(inside, want_inside)
    np.testing.assert_allclose(y, want_y, atol=1e-9)


@given(data(), games(n_players=st.integers(1, 3), max_actions=3))
def test_the_cached_payoff_unit_is_the_unit_and_the_game_stays_immutable(d, game):
    """GAME-CACHE-1: the unit kept on a game is ``payoff_unit`` of its payoffs, whoever computed
    it first; the cache changes neither equality, hash nor pickling, and nothing outside the
    game can set it or write the payoffs."""
    twin = NormalFormGame(np.array(game.payoffs))
    assert game == twin and hash(game) == hash(twin)
    if game.n_players == 2 and d.draw(st.booleans()):
        x, y = d.draw(mixed_profiles(game))
        verified = verified_pair(game, x, y)  # the kernel computes and keeps the unit
        assert verified[5] == pytest.approx(scaled(None, game.payoffs), rel=1e-15)
    assert game._payoff_unit() == payoff_unit(game.payoffs)
    game._remember_unit(123.0)  # a later value never replaces the first
    assert game._payoff_unit() == payoff_unit(game.payoffs)
    assert game == twin and hash(game) == hash(twin)
    assert pickle.loads(pickle.dumps(game)) == game
    assert game.payoff_scale == float(np.max(np.abs(game.payoffs)))
    with pytest.raises(AttributeError):
        game._unit = 1.0
    with pytest.raises(ValueError):
        game.payoffs[(0,) * game.payoffs.ndim] = 1.0


def verified_pair(game, x, y):
    from gametheory.results import verify_bimatrix

    return verify_bimatrix(game, np.asarray(x)[None], np.asarray(y)[None])


@given(games(max_actions=5, values=st.floats(-1e300, 1e300)), st.booleans())
def test_a_zero_sum_game_from_a_float_matrix_keeps_numpys_scale_and_unit(game, fortran):
    """GAME-CACHE-1: the compiled pass that builds ``(A, -A)`` from a float64 matrix gives the
    tensor, the largest absolute payoff and the payoff unit that the list path and numpy's
    reductions give, bit for bit, and refuses what the list path refuses, with its message."""
    a = np.array(game.payoffs[0])
    fast = NormalFormGame.zero_sum(np.asfortranarray(a) if fortran else a)
    slow = NormalFormGame.from_bimatrix(a.tolist(), (-a).tolist())  # the general path
    assert fast.payoffs.tobytes() == slow.payoffs.tobytes() and fast.payoffs.flags.c_contiguous
    assert fast._unit is not None and slow._unit is None
    assert fast.payoff_scale == slow.payoff_scale == float(np.max(np.abs(fast.payoffs)))
    assert fast._payoff_unit() == slow._payoff_unit() == payoff_unit(fast.payoffs)
    from gametheory.errors import InvalidGameError

    for bad in (np.nan, np.inf, -np.inf, 2e300):
        broken = a.copy()
        broken.flat[-1] = bad
        with pytest.raises(InvalidGameError) as fast_error:
            NormalFormGame.zero_sum(broken)
        with pytest.raises(InvalidGameError) as slow_error:
            NormalFormGame.from_bimatrix(broken.tolist(), (-broken).tolist())
        assert str(fast_error.value) == str(slow_error.value)


@given(games(max_actions=5, values=st.floats(-1e300, 1e300)), st.booleans())
def test_a_bimatrix_game_from_float_matrices_keeps_numpys_scale_and_unit(game, fortran):
    """GAME-CACHE-1: the compiled pass that builds ``(A, B)`` from float64 matrices gives the
    tensor, the largest absolute payoff and the payoff unit that the list path and numpy's
    reductions give, bit for bit, and refuses what the list path refuses, with its message."""
    a, b = np.array(game.payoffs[0]), np.array(game.payoffs[1])
    fast = NormalFormGame.from_bimatrix(np.asfortranarray(a) if fortran else a, b)
    slow = NormalFormGame.from_bimatrix(a.tolist(), b.tolist())
    assert fast.payoffs.tobytes() == slow.payoffs.tobytes() and fast.payoffs.flags.c_contiguous
    assert fast._unit is not None and slow._unit is None
    assert fast.payoff_scale == slow.payoff_scale == float(np.max(np.abs(fast.payoffs)))
    assert fast._payoff_unit() == slow._payoff_unit() == payoff_unit(fast.payoffs)
    from gametheory.errors import InvalidGameError

    for bad in (np.nan, np.inf, -np.inf, 2e300):
        for player in (0, 1):
            broken = [a.copy(), b.copy()]
            broken[player].flat[-1] = bad
            with pytest.raises(InvalidGameError) as fast_error:
                NormalFormGame.from_bimatrix(*broken)
            with pytest.raises(InvalidGameError) as slow_error:
                NormalFormGame.from_bimatrix(*(x.tolist() for x in broken))
            assert str(fast_error.value) == str(slow_error.value)


def test_default_labels_are_spelled_out_on_access():
    """GAME-CACHE-1: a game built without labels has the default ones, equal to explicit ones."""
    plain = NormalFormGame.from_bimatrix([[1, 2]], [[3, 4]])
    named = NormalFormGame.from_bimatrix(
        [[1, 2]], [[3, 4]], player_labels=["0", "1"], action_labels=[["0"], ["0", "1"]]
    )
    assert plain.player_labels == ("0", "1")
    assert plain.action_labels == (("0",), ("0", "1"))
    assert plain == named and hash(plain) == hash(named)


@pytest.mark.parametrize(
    "row, column",
    [
        (np.zeros((0, 3)), np.zeros((0, 3))),
        ([[]], [[]]),
        (np.array([[np.nan]]), np.zeros((1, 1))),
        (np.array([[2e300]]), np.zeros((1, 1))),
    ],
    ids=["empty array", "empty list", "nan", "huge"],
)
def test_from_bimatrix_refuses_bad_matrices_on_the_fast_path_too(row, column):
    """Matrices copied straight into the tensor are checked like any others, by name."""
    from gametheory.errors import InvalidGameError

    with pytest.raises(InvalidGameError, match="at least one action|finite|at most"):
        NormalFormGame.from_bimatrix(row, column)
