"""Value and optimal strategies of a two-player zero-sum (or constant-sum) game by an LP.

Von Neumann's minimax theorem makes the value of the game ``A`` (row player maximises ``x^T A y``,
column player minimises it) the common optimum of a primal-dual pair of linear programs; the
row player's optimal strategy solves one and the column player's the other. Two backends solve
the same pair:

* ``"simplex"`` (the default for games with at most 10,000 cells): a dense tableau simplex on the
  normalised program of von Stengel (2007, "Equilibrium computation for two-player games",
  on zero-sum games). Payoffs are moved into ``[1, 2]`` so the origin is a feasible basis (no
  phase one), and the toolkit's one dense simplex
  (:func:`gametheory.solvers._dense_simplex.simplex_max`, compiled, the same engine as the
  stage solvers of :mod:`gametheory.fast`) pivots with Dantzig's entering rule and the
  lexicographic ratio test. The column strategy is the primal solution; the row strategy is
  read from the reduced costs of the slacks (the duals). The constant-sum check, the set-up,
  the pivots, the read-out and the verification of the answer (the two-player gate of
  :func:`~gametheory.results.verify_bimatrix`) are one compiled call
  (:func:`~gametheory.solvers._minimax_kernel.zero_sum_solve`), so a small game costs a few
  microseconds more than its pivots.
* ``"highs"``: HiGHS's dual simplex through :func:`scipy.optimize.linprog`; the row strategy is
  the primal solution and the column strategy the constraint marginals.

``solver="auto"`` uses the dense simplex for small games and HiGHS for larger ones. If the
simplex stops without an optimal basis, or its answer fails verification (never seen on finite
payoffs, but checked), ``auto`` solves again with HiGHS, sets the result's ``solver`` to
``"highs"`` and says why in its ``message``: the fallback is explicit, not silent. With
``solver="simplex"`` the first case raises :class:`~gametheory.errors.SolverError` (naming
``solver='highs'`` as the next step) and the second returns status ``INACCURATE``. The dense
simplex avoids linprog's per-call set-up, which dominates on the small stage games of learning
loops; HiGHS scales to games with millions of cells.

Constant-sum games (``A + B`` the same at every profile) have the equilibria of the zero-sum
game ``(A, -A)``; they are accepted and their value is the row player's payoff.

Examples
--------
>>> from gametheory.game import NormalFormGame
>>> pennies = NormalFormGame.zero_sum([[1, -1], [-1, 1]])
>>> r = solve_zero_sum(pennies)
>>> r.status.value, round(r.value, 12), [s.round(12).tolist() for s in r.strategies]
('success', 0.0, [[0.5, 0.5], [0.5, 0.5]])
>>> solve_zero_sum(pennies, solver="highs").value
0.0
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from scipy.optimize import linprog

from gametheory.errors import NotApplicableError, SolverError
from gametheory.game import FloatArray, NormalFormGame
from gametheory.results import Status, ZeroSumResult, verify_bimatrix, zero_sum_result
from gametheory.solvers._bimatrix import two_player_payoffs
from gametheory.solvers._dense_simplex import OPTIMAL, minimax_setup, simplex_max_numpy
from gametheory.solvers._minimax_kernel import NOT_CONSTANT_SUM, minimax_solve, zero_sum_solve
from gametheory.tolerances import EQUILIBRIUM_TOL, LP_TOL, ROUNDING_TOL, relative_tol

__all__ = ["SIMPLEX_MAX_CELLS", "solve_zero_sum"]

#: ``solver="auto"`` uses the dense simplex for games with at most this many cells.
SIMPLEX_MAX_CELLS: int = 10_000

_METHOD = "zero-sum"


def _normalised(a: FloatArray) -> tuple[FloatArray, float, float]:
    """``(A - min) / span + 1`` (entries in ``[1, 2]``), with the shift and span used (the
    normalisation :func:`~gametheory.solvers._dense_simplex.minimax_setup` applies too)."""
    low = float(a.min())
    span = float(a.max()) - low
    span = span if span > 0.0 else 1.0
    return (a - low) / span + 1.0, low, span


def _dense_simplex(
    a: FloatArray, *, twin: bool = False
) -> tuple[FloatArray, FloatArray, float, float] | None:
    """Optimal ``(x, y, primal value, dual value)`` of the normalised game of ``a``, or ``None``.

    Builds the program of :func:`~gametheory.solvers._dense_simplex.minimax_setup` (payoffs
    moved into ``[1, 2]``; von Stengel 2007, zero-sum games)::

        maximise   1^T y        subject to  A' y <= 1,   y >= 0      (column player)
        minimise   1^T u        subject to  A'^T u >= 1, u >= 0      (row player)

    and solves it with the toolkit's one simplex,
    :func:`~gametheory.solvers._dense_simplex.simplex_max`, set-up, pivots and read-out in one
    compiled call (:func:`~gametheory.solvers._minimax_kernel.minimax_solve`; ``twin=True``:
    the same steps in numpy with the simplex's numpy twin, for the tests). Both optima equal
    ``1 / v'``; ``y / sum(y)`` and ``u / sum(u)`` are optimal strategies, and the objective
    row's slack entries are ``u``.
    """
    if not twin:
        status, x, y, primal_value, dual_value = minimax_solve(a)
        return (x, y, primal_value, dual_value) if status == OPTIMAL else None
    m, n = a.shape
    tableau = np.zeros((m + 1, n + m + 1))
    basis = np.zeros(m, dtype=np.int64)
    minimax_setup(np.ascontiguousarray(a, dtype=np.float64).reshape(-1), m, n, tableau, basis)
    if simplex_max_numpy(tableau, basis, m, n + m, 50 * (m + n) + 50, False) != OPTIMAL:
        return None
    y = np.zeros(n)
    in_y = basis < n
    y[basis[in_y]] = tableau[:m, -1][in_y]
    u = np.clip(tableau[m, n : n + m], 0.0, None)
    primal, dual = float(y.sum()), float(u.sum())
    if not (primal > 0.0 and dual > 0.0):
        return None
    return u / dual, np.clip(y, 0.0, None) / primal, 1.0 / primal, 1.0 / dual


def _highs(a: FloatArray) -> tuple[FloatArray, FloatArray, float, float]:
    """Optimal ``(x, y, primal value, dual value)`` by HiGHS through ``linprog``.

    The program, over ``(x, v)`` with ``v`` free::

        maximise  v   subject to  (A^T x)_j >= v for every column j,  sum_i x_i = 1,  x >= 0

    linprog minimises ``-v`` with ``A_ub = [-A^T, 1]``, ``b_ub = 0``; the marginals of those
    rows are ``-y`` (the column strategy) and the marginal of ``sum x = 1`` is ``-v``.
    """
    m, n = a.shape
    cost = np.zeros(m + 1)
    cost[-1] = -1.0
    a_ub = np.hstack([-a.T, np.ones((n, 1))])
    a_eq = np.ones((1, m + 1))
    a_eq[0, -1] = 0.0
    bounds = [(0.0, None)] * m + [(None, None)]
    res = linprog(
        cost,
        A_ub=a_ub,
        b_ub=np.zeros(n),
        A_eq=a_eq,
        b_eq=[1.0],
        bounds=bounds,
        method="highs",
        options={"primal_feasibility_tolerance": LP_TOL, "dual_feasibility_tolerance": LP_TOL},
    )
    if res.status != 0 or res.x is None:
        raise SolverError(
            f"HiGHS (scipy.optimize.linprog) failed on the minimax LP: {res.message}; "
            f"try solver='simplex'"
        )
    x = np.clip(res.x[:m], 0.0, None)
    y = np.clip(-np.asarray(res.ineqlin.marginals), 0.0, None)
    return x / x.sum(), y / y.sum(), float(res.x[-1]), float(-res.eqlin.marginals[0])


def solve_zero_sum(
    game: NormalFormGame,
    *,
    tol: float | None = None,
    solver: Literal["auto", "simplex", "highs"] = "auto",
) -> ZeroSumResult:
    """The value and a pair of optimal (minimax) strategies of a two-player zero-sum game.

    Steps: (1) check the game has two players and constant-sum payoffs; (2) move the row
    player's payoffs into ``[1, 2]`` (a positive affine change, undone on the value); (3) solve
    the minimax program and its dual (see the module docstring for the two backends); (4)
    re-verify the pair of strategies: their Nash gap on the game's own payoffs, by the
    two-player gate (:func:`~gametheory.results.verify_bimatrix`, whose numpy twin and
    agreement with :func:`~gametheory.gaps.nash_gap` the tests check).

    Parameters
    ----------
    game
        A two-player game with ``A + B`` constant (zero-sum when the constant is 0).
    tol
        Relative tolerance of the verification (default
        :data:`~gametheory.tolerances.EQUILIBRIUM_TOL`).
    solver
        ``"auto"`` (dense simplex up to :data:`SIMPLEX_MAX_CELLS` cells, else HiGHS), ``"simplex"``
        or ``"highs"``.

    Returns
    -------
    ZeroSumResult
        ``value`` is the row player's payoff from the primal program, ``dual_value`` the same
        from the dual; status ``INACCURATE`` if the strategies fail verification.

    Raises
    ------
    NotApplicableError
        If the game does not have two players or is not constant-sum.

    Examples
    --------
    >>> from gametheory.game import NormalFormGame
    >>> rps = NormalFormGame.zero_sum([[0, -1, 1], [1, 0, -1], [-1, 1, 0]])
    >>> r = solve_zero_sum(rps)
    >>> abs(r.value) < 1e-12, bool(abs(r.dual_value - r.value) < 1e-12)
    (True, True)
    >>> solve_zero_sum(NormalFormGame.from_bimatrix([[1, 0]], [[1, 0]]))
    Traceback (most recent call last):
    ...
    gametheory.errors.NotApplicableError: zero-sum needs a constant-sum game (A + B the same at
    every profile); A + B ranges over [0, 2]
    """
    payoffs = two_player_payoffs(game, _METHOD)
    if solver not in ("auto", "simplex", "highs"):
        raise ValueError(f"`solver` must be 'auto', 'simplex' or 'highs'; got {solver!r}")
    relative = EQUILIBRIUM_TOL if tol is None else relative_tol(tol)
    notes: list[str] = []
    _, m, n = payoffs.shape
    dense = solver == "simplex" or (solver == "auto" and m * n <= SIMPLEX_MAX_CELLS)
    if dense:
        # One buffer for both strategies: the compiled call fills it and returns only numbers
        # (a boxed array costs it more than the pivots of a small game).
        out = np.empty(m + n)
        known = game._unit
        code, value, dual, gap, kept, bound, unit, low, high = _compiled(
            payoffs, out, ROUNDING_TOL, relative, -1.0 if known is None else known
        )
        if known is None and unit >= 0.0:
            game._remember_unit(unit)
        if code == NOT_CONSTANT_SUM:
            raise _not_constant_sum(low, high)
        if code == OPTIMAL and (kept or solver == "simplex"):
            if not kept:
                notes.append(f"the optimal strategies have Nash gap {gap:.3g} above {bound:.3g}")
            out.setflags(write=False)
            return _result(kept, "dense-simplex", value, (out[:m], out[m:]), gap, dual, notes)
        if code == OPTIMAL:
            notes.append("the dense simplex's answer failed verification; solved again by HiGHS")
        elif solver == "simplex":
            raise SolverError(
                "the dense simplex stopped without an optimal basis on the minimax LP; "
                "try solver='highs'"
            )
        else:
            notes.append("the dense simplex stopped without an optimal basis; solved by HiGHS")
    a = payoffs[0]
    if not dense:
        total = a + payoffs[1]
        low, high = float(total.min()), float(total.max())
        if high - low > ROUNDING_TOL * game.payoff_scale:
            raise _not_constant_sum(low, high)
    normalised, shift, span = _normalised(a)
    solution = _highs(normalised)
    strategies, gap, kept, bound = _verify(game, solution, tol)
    if not kept:
        notes.append(f"the optimal strategies have Nash gap {gap:.3g} above {bound:.3g}")
    value, dual = ((v - 1.0) * span + shift for v in solution[2:])
    return _result(kept, "highs", value, strategies, gap, dual, notes)


#: The compiled dense-simplex path (a module attribute, so the tests can make it fail).
_compiled = zero_sum_solve


def _not_constant_sum(low: float, high: float) -> NotApplicableError:
    return NotApplicableError(
        f"{_METHOD} needs a constant-sum game (A + B the same at every profile); "
        f"A + B ranges over [{low:g}, {high:g}]"
    )


def _result(
    kept: bool,
    used: str,
    value: float,
    strategies: tuple[FloatArray, FloatArray],
    gap: float,
    dual: float,
    notes: list[str],
) -> ZeroSumResult:
    """The result of read-only ``strategies`` and the Python floats ``value``, ``gap``, ``dual``."""
    return zero_sum_result(
        Status.SUCCESS if kept else Status.INACCURATE,
        _METHOD,
        used,
        value,
        strategies,
        gap,
        dual,
        "; ".join(notes),
    )


def _verify(
    game: NormalFormGame, solution: tuple[FloatArray, FloatArray, float, float], tol: float | None
) -> tuple[tuple[FloatArray, FloatArray], float, bool, float]:
    """The solution's strategies as verified (normalised, read-only), their Nash gap on the
    game's own payoffs, whether it is within ``scaled(tol, game.payoffs)``, and that bound:
    the two-player gate, :func:`~gametheory.results.verify_bimatrix`."""
    x, y = solution[0], solution[1]
    xs, ys, _, gaps, verdict, bound = verify_bimatrix(
        game, x[None], y[None], tol=tol, deduplicate=False
    )
    xs.setflags(write=False)
    ys.setflags(write=False)
    return (xs[0], ys[0]), float(gaps[0]), bool(verdict[0] == 0), bound
