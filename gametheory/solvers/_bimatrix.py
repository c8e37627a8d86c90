"""Shared pieces of the two-player solvers: input checks, positive payoffs, degeneracy checks."""

from __future__ import annotations

import numpy as np

from gametheory.errors import InvalidGameError, NotApplicableError
from gametheory.game import FloatArray, NormalFormGame
from gametheory.tolerances import SUPPORT_TOL

__all__ = [
    "bimatrix",
    "degeneracy_cause",
    "positive_bimatrix",
    "positive_matrices",
    "two_player_payoffs",
]


def two_player_payoffs(game: NormalFormGame, method: str) -> FloatArray:
    """The payoff tensor ``(2, m, n)`` of a two-player game.

    Raises
    ------
    NotApplicableError
        If ``game`` does not have exactly two players; the message names ``method`` and the count.
    """
    if not isinstance(game, NormalFormGame):
        raise InvalidGameError(f"`game` must be a NormalFormGame; got {type(game).__name__}")
    payoffs = game.payoffs
    if payoffs.shape[0] != 2:
        raise NotApplicableError(
            f"{method} needs a two-player game; got a game of {game.n_players} player(s)"
        )
    return payoffs


def bimatrix(game: NormalFormGame, method: str) -> tuple[FloatArray, FloatArray]:
    """The row and column players' payoff matrices of a two-player game (the checks of
    :func:`two_player_payoffs`)."""
    payoffs = two_player_payoffs(game, method)
    return payoffs[0], payoffs[1]


def positive_bimatrix(game: NormalFormGame, method: str) -> tuple[FloatArray, FloatArray, float]:
    """``(A, B)`` shifted and scaled together so every entry lies in ``[1, 2]``.

    The best-response polytopes of von Stengel (2007) need positive payoffs; a common positive
    scale keeps pivoting well conditioned and leaves the equilibria unchanged (a positive affine
    change of each player's payoffs). Returns the matrices and the scale used.
    """
    return positive_matrices(*bimatrix(game, method))


def positive_matrices(a: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray, float]:
    """:func:`positive_bimatrix` of the matrices themselves (``_kernels.positive_into`` does
    the same operations in the compiled solvers)."""
    span = max(float(a.max() - a.min()), float(b.max() - b.min()))
    scale = 1.0 / span if span > 0.0 else 1.0
    return (a - a.min()) * scale + 1.0, (b - b.min()) * scale + 1.0, scale


def degeneracy_cause(
    a: FloatArray, b: FloatArray, x: FloatArray, y: FloatArray, *, tol: float
) -> str | None:
    """Why the equilibrium ``(x, y)`` shows the game is degenerate, or ``None``.

    A bimatrix game is nondegenerate when no mixed strategy with support of size ``k`` has more
    than ``k`` pure best responses (von Stengel 2007, definition of nondegeneracy); an
    equilibrium breaking this at either player is a witness.
    """
    for name, other, strategy, payoff in (
        ("row", "column", x, b.T),
        ("column", "row", y, a),
    ):
        support = np.flatnonzero(strategy > SUPPORT_TOL)
        values = payoff @ strategy
        responses = np.flatnonzero(values >= values.max() - tol)
        if responses.size > support.size:
            return (
                f"the {name} strategy with support {tuple(int(k) for k in support)} has "
                f"{responses.size} pure best responses ({other} actions "
                f"{tuple(int(k) for k in responses)})"
            )
    return None
