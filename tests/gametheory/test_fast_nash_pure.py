"""The compiled early exit of the welfare Nash stage solver against its numpy twin, bit for bit
(property NPN-FAST-5 in proofs_notes/n_player_nash.md)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from gametheory.errors import InvalidGameError, SolverError
from gametheory.fast._nash_pure import (
    _SIGNED_ZERO,
    PureTables,
    _pure_branch_loop,
    pure_branch,
    pure_branch_numpy,
)
from gametheory.fast.nash import WelfareNashStageSolver, _solution
from gametheory.testing import seeds
from gametheory.tolerances import PAYOFF_RESOLUTION

SHAPES = [(3, 3, 3), (2, 2), (3, 3), (1, 3), (2, 3, 2), (2, 2, 2, 2)]
KINDS = ["uniform", "integer", "binary", "constant", "mixed-scales", "signed-zeros", "q-like"]
SCALES = [1.0, 1e-7, 1e-12, 1e12, 3.0e-300]


def payoffs_of(shape: tuple[int, ...], kind: str, scale: float, seed: int) -> np.ndarray:
    """A game of ``shape`` of one of the generated kinds (ties, constants, tiny or huge)."""
    rng = np.random.default_rng(seed)
    size = (len(shape), *shape)
    if kind == "uniform":
        u = rng.uniform(-1, 1, size=size)
    elif kind == "integer":
        u = rng.integers(-2, 3, size=size).astype(float)
    elif kind == "binary":
        u = rng.integers(0, 2, size=size).astype(float)
    elif kind == "constant":
        u = np.full(size, float(rng.integers(-2, 3)))
    elif kind == "mixed-scales":
        u = rng.normal(size=size) * 10.0 ** rng.integers(-9, 10, size=size)
    elif kind == "signed-zeros":
        u = rng.choice([0.0, -0.0, 1.0, -1.0], size=size)
    else:  # the soccer learners' tables: mostly one value, a few visited joint actions apart
        u = np.where(rng.random(size) < 0.2, rng.normal(size=size), 0.0)
    return np.ascontiguousarray(u * scale)


@st.composite
def stage_games(draw):
    shape = draw(st.sampled_from(SHAPES))
    kind = draw(st.sampled_from(KINDS))
    return payoffs_of(shape, kind, draw(st.sampled_from(SCALES)), draw(seeds))


def bits(x) -> bytes:
    return np.asarray(x, dtype=np.float64).tobytes()


def assert_same_solution(got, expected) -> None:
    assert np.float64(got.gap).tobytes() == np.float64(expected.gap).tobytes()
    pairs = [(got.values, expected.values), (got.distribution, expected.distribution)]
    pairs += list(zip(got.strategies, expected.strategies, strict=True))
    for g, e in pairs:
        assert g.shape == e.shape and g.dtype == e.dtype == np.float64
        assert g.tobytes() == e.tobytes()
        assert not g.flags.writeable


def previous_solver(shape) -> WelfareNashStageSolver:
    """The solver as it was before the compiled early exit: the numpy twin decides, and every
    pure answer is built afresh by ``_solution``."""
    solver = WelfareNashStageSolver(shape)
    solver._branch = lambda u, tables, rtol: pure_branch_numpy(u, rtol)  # type: ignore[method-assign]

    def pure_solution(u, index, gap):
        values = u.reshape(u.shape[0], -1)[:, index]
        return _solution(tuple(p[index] for p in solver._pure), values, gap)

    solver._pure_solution = pure_solution  # type: ignore[method-assign]
    return solver


_NEW: dict[tuple[int, ...], WelfareNashStageSolver] = {}
_OLD: dict[tuple[int, ...], WelfareNashStageSolver] = {}


@settings(max_examples=300)
@given(stage_games())
@example(np.zeros((3, 3, 3, 3)))
@example(np.full((3, 3, 3, 3), 1e-7))
@example(payoffs_of((3, 3, 3), "q-like", 1e-7, 0))
@example(payoffs_of((3, 3, 3), "uniform", 1e12, 1))
@example(payoffs_of((3, 3, 3), "signed-zeros", 1.0, 2))
def test_compiled_early_exit_is_the_numpy_twin_bit_for_bit(u):
    """NPN-FAST-5: the compiled pass gives the numpy twin's decision, chosen cell, bound and
    regrets, bit for bit (a game with a -0.0 payoff is handed to the twin; the loop itself is
    checked on the others)."""
    tables = PureTables.of(u.shape[1:])
    for rtol in (1e-6, 0.0, 0.3):
        index, bound, regret = pure_branch(u, tables, rtol)
        ref_index, ref_bound, ref_regret = pure_branch_numpy(u, rtol)
        assert index == ref_index
        assert bits(bound) == bits(ref_bound)
        assert regret.shape == ref_regret.shape and bits(regret) == bits(ref_regret)
        flat = u.reshape(u.shape[0], -1)
        loop = _pure_branch_loop(flat, tables.lines, tables.offsets, rtol, PAYOFF_RESOLUTION)
        assert (loop[0] == _SIGNED_ZERO) == bool(np.any(np.signbit(u) & (u == 0.0)))


@settings(max_examples=200)
@given(stage_games())
@example(np.zeros((3, 3, 3, 3)))
@example(payoffs_of((3, 3, 3), "q-like", 1e-7, 3))
@example(payoffs_of((3, 3, 3), "uniform", 1.0, 4))
def test_solver_answers_are_those_of_the_previous_implementation(u):
    """NPN-FAST-5: WelfareNashStageSolver returns bit-identical StageSolutions (values,
    distribution, strategies, gap, all read-only) to its numpy early exit with every answer
    built afresh, on the first call at a cell and on later ones (shared frozen parts), or the
    same SolverError."""
    shape = u.shape[1:]
    new = _NEW.setdefault(shape, WelfareNashStageSolver(shape))
    old = _OLD.setdefault(shape, previous_solver(shape))
    try:
        expected = old(u)
    except SolverError as error:  # e.g. mixed games near 1e-300, whose closed forms underflow
        with pytest.raises(SolverError) as raised:
            new(u)
        assert str(raised.value) == str(error)
        return
    for _ in range(2):
        assert_same_solution(new(u), expected)


def test_non_finite_payoffs_are_refused_by_both():
    """NPN-FAST-5: a NaN or an infinity is refused by the compiled pass and by its twin."""
    tables = PureTables.of((2, 2))
    for bad in (np.nan, np.inf, -np.inf):
        u = np.zeros((2, 2, 2))
        u[1, 1, 0] = bad
        with pytest.raises(InvalidGameError, match="finite"):
            pure_branch(u, tables, 1e-6)
        with pytest.raises(InvalidGameError, match="finite"):
            pure_branch_numpy(u, 1e-6)
