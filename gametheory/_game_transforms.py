"""Relabelling and rescaling of normal-form games: new games, never changed ones.

:func:`permute_actions` and :func:`permute_players` relabel actions and players; equilibria
follow the labels. :func:`affine_transform` applies ``u -> scale * u + shift`` (``scale > 0``)
to one player's payoffs, which changes no Nash, correlated or coarse correlated equilibrium.
They are re-exported by :mod:`gametheory.game`, whose interface they are part of.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from gametheory.errors import InvalidGameError
from gametheory.game import NormalFormGame

__all__ = ["affine_transform", "permute_actions", "permute_players"]


def permute_actions(
    game: NormalFormGame, player: int, permutation: Sequence[int]
) -> NormalFormGame:
    """Relabel ``player``'s actions: new action ``k`` is old action ``permutation[k]``.

    Examples
    --------
    >>> from gametheory.game import NormalFormGame
    >>> g = NormalFormGame.zero_sum([[1, 2], [3, 4]])
    >>> permute_actions(g, 0, [1, 0]).payoffs[0].tolist()
    [[3.0, 4.0], [1.0, 2.0]]
    """
    p = game._check_player(player)
    perm = np.asarray(permutation)
    if sorted(perm.tolist()) != list(range(game.shape[p])):
        raise InvalidGameError(
            f"`permutation` must be a permutation of 0..{game.shape[p] - 1}; got {list(perm)}"
        )
    payoffs = np.take(game.payoffs, perm, axis=p + 1)
    labels = list(game.action_labels)
    labels[p] = tuple(labels[p][k] for k in perm)
    return NormalFormGame(payoffs, player_labels=game.player_labels, action_labels=labels)


def permute_players(game: NormalFormGame, permutation: Sequence[int]) -> NormalFormGame:
    """Relabel players: new player ``k`` is old player ``permutation[k]``.

    Examples
    --------
    >>> from gametheory.game import NormalFormGame
    >>> g = NormalFormGame.from_bimatrix([[1, 2]], [[3, 4]])
    >>> h = permute_players(g, [1, 0])
    >>> h.shape, h.payoffs[0].tolist()
    ((2, 1), [[3.0], [4.0]])
    """
    perm = [int(k) for k in permutation]
    if sorted(perm) != list(range(game.n_players)):
        raise InvalidGameError(
            f"`permutation` must be a permutation of 0..{game.n_players - 1}; got {perm}"
        )
    payoffs = game.payoffs[perm].transpose([0, *(k + 1 for k in perm)])
    return NormalFormGame(
        payoffs,
        player_labels=[game.player_labels[k] for k in perm],
        action_labels=[game.action_labels[k] for k in perm],
    )


def affine_transform(
    game: NormalFormGame, player: int, *, scale: float, shift: float = 0.0
) -> NormalFormGame:
    """Replace ``player``'s payoffs ``u`` by ``scale * u + shift`` (``scale > 0``).

    Nash, correlated and coarse correlated equilibria are unchanged by such a change.

    Examples
    --------
    >>> from gametheory.game import NormalFormGame
    >>> g = NormalFormGame.zero_sum([[1, -1]])
    >>> affine_transform(g, 0, scale=2, shift=1).payoffs[0].tolist()
    [[3.0, -1.0]]
    """
    p = game._check_player(player)
    if not (np.isfinite(scale) and scale > 0):
        raise InvalidGameError(f"`scale` must be a positive finite number; got {scale!r}")
    payoffs = np.array(game.payoffs)
    payoffs[p] = scale * payoffs[p] + shift
    return NormalFormGame(
        payoffs, player_labels=game.player_labels, action_labels=game.action_labels
    )
