"""The normal-form game: one immutable payoff tensor.

A game of ``n`` players in which player ``i`` has ``m_i`` actions is stored as a single float64
array of shape ``(n, m_1, ..., m_n)``: ``payoffs[i, a_1, ..., a_n]`` is player ``i``'s payoff at
the pure profile ``(a_1, ..., a_n)`` (the layout of OpenSpiel's matrix games). Games are
immutable values; algorithms are free functions of them.

Examples
--------
>>> import numpy as np
>>> from gametheory.game import NormalFormGame
>>> pennies = NormalFormGame.zero_sum([[1, -1], [-1, 1]])
>>> pennies.shape
(2, 2)
>>> x = (np.array([0.5, 0.5]), np.array([0.5, 0.5]))
>>> pennies.expected_payoffs(x)
array([0., 0.])
>>> pennies.deviation_payoffs(x, 0)
array([0., 0.])
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from gametheory._game_checks import (
    check_action_labels,
    check_distribution,
    check_payoff_values,
    check_player_labels,
    compiled_two_player_game,
    float_matrix,
    readonly,
    real_array,
)
from gametheory.arrays import FloatArray as FloatArray
from gametheory.errors import InvalidGameError, InvalidStrategyError
from gametheory.tolerances import payoff_unit

__all__ = [
    "NormalFormGame",
    "Profile",
    "affine_transform",
    "permute_actions",
    "permute_players",
]

Profile = tuple[FloatArray, ...]


class NormalFormGame:
    """A finite game in normal form with payoffs ``payoffs[i, a_1, ..., a_n]``.

    Parameters
    ----------
    payoffs
        Array-like of shape ``(n_players, m_1, ..., m_n)`` with finite entries, ``n_players >= 1``
        and ``m_i >= 1``. It is copied; the game never changes.
    player_labels
        Optional names of the players, one string each.
    action_labels
        Optional names of the actions, one sequence of strings per player.

    Raises
    ------
    InvalidGameError
        If the shape is inconsistent, an entry is not finite, or the labels do not fit.

    Examples
    --------
    >>> g = NormalFormGame([[[3, 0], [5, 1]], [[3, 5], [0, 1]]])
    >>> g.n_players, g.shape
    (2, (2, 2))
    >>> NormalFormGame([[0, float("nan")]])
    Traceback (most recent call last):
    ...
    gametheory.errors.InvalidGameError: `payoffs` must be finite; got nan at index (0, 1)
    >>> NormalFormGame([[0, 1 + 2j]])
    Traceback (most recent call last):
    ...
    gametheory.errors.InvalidGameError: `payoffs` must be real numbers; got complex dtype ...
    """

    __slots__ = ("_payoffs", "_scale", "_unit", "_player_labels", "_action_labels")

    _payoffs: FloatArray
    _scale: float
    _unit: float | None
    _player_labels: tuple[str, ...] | None
    _action_labels: tuple[tuple[str, ...], ...] | None

    def __init__(
        self,
        payoffs: ArrayLike,
        *,
        player_labels: Sequence[str] | None = None,
        action_labels: Sequence[Sequence[str]] | None = None,
    ) -> None:
        try:
            array = real_array(payoffs, "payoffs", InvalidGameError)
        except (TypeError, ValueError) as exc:
            if isinstance(exc, InvalidGameError):
                raise
            raise InvalidGameError(
                f"`payoffs` must be a numeric array of shape (n_players, m_1, ..., m_n); "
                f"could not convert it: {exc}"
            ) from None
        if array.ndim < 2:
            raise InvalidGameError(
                f"`payoffs` must have shape (n_players, m_1, ..., m_n) with at least 2 "
                f"dimensions; got shape {array.shape}"
            )
        n_players = array.shape[0]
        if array.ndim != n_players + 1:
            raise InvalidGameError(
                f"`payoffs` of {n_players} players must have {n_players + 1} dimensions "
                f"(n_players, m_1, ..., m_n); got shape {array.shape}"
            )
        if min(array.shape[1:]) < 1:
            raise InvalidGameError(
                f"every player needs at least one action; got action counts {array.shape[1:]}"
            )
        self._set(array, check_payoff_values(array), player_labels, action_labels)

    def _set(
        self,
        array: FloatArray,
        largest: float,
        player_labels: Sequence[str] | None,
        action_labels: Sequence[Sequence[str]] | None,
        unit: float | None = None,
    ) -> None:
        """Store a payoff tensor already checked (shape, finite, bounded), its labels and, if
        known, its :func:`~gametheory.tolerances.payoff_unit`."""
        # The slots' own setters (the class's __setattr__ refuses every write): cheaper than
        # five object.__setattr__ calls, on games built once per solve in learning loops.
        _SET_PAYOFFS(self, readonly(array))
        _SET_SCALE(self, largest)
        _SET_UNIT(self, unit)
        # Default labels (None) are spelled out on access: most games never need them.
        if player_labels is not None:
            player_labels = check_player_labels(player_labels, array.shape[0])
        if action_labels is not None:
            action_labels = check_action_labels(action_labels, array.shape[1:])
        _SET_PLAYER_LABELS(self, player_labels)
        _SET_ACTION_LABELS(self, action_labels)

    # -- constructors -------------------------------------------------------------------------

    @classmethod
    def from_bimatrix(
        cls,
        row_payoffs: ArrayLike,
        column_payoffs: ArrayLike,
        *,
        player_labels: Sequence[str] | None = None,
        action_labels: Sequence[Sequence[str]] | None = None,
    ) -> NormalFormGame:
        """A two-player game from the row player's matrix ``A`` and the column player's ``B``.

        Examples
        --------
        >>> g = NormalFormGame.from_bimatrix([[2, 0], [0, 1]], [[1, 0], [0, 2]])
        >>> g.payoffs[1].tolist()
        [[1.0, 0.0], [0.0, 2.0]]
        """
        a, b = row_payoffs, column_payoffs
        if float_matrix(a) and float_matrix(b) and a.shape == b.shape:
            game = compiled_two_player_game(cls, a, b, player_labels, action_labels)
            if game is not None:
                return game
        if (
            isinstance(row_payoffs, np.ndarray)
            and isinstance(column_payoffs, np.ndarray)
            and row_payoffs.ndim == 2
            and row_payoffs.shape == column_payoffs.shape
            and row_payoffs.dtype.kind in "fiu"
            and column_payoffs.dtype.kind in "fiu"
        ):  # real matrices of one shape: copied straight into the tensor
            a, b = row_payoffs, column_payoffs
        else:
            a = real_array(row_payoffs, "row_payoffs", InvalidGameError)
            b = real_array(column_payoffs, "column_payoffs", InvalidGameError)
        if a.ndim != 2 or b.ndim != 2:
            raise InvalidGameError(
                f"`row_payoffs` and `column_payoffs` must be matrices; got shapes {a.shape} "
                f"and {b.shape}"
            )
        if a.shape != b.shape:
            raise InvalidGameError(
                f"`row_payoffs` and `column_payoffs` must have the same shape; got {a.shape} "
                f"and {b.shape}"
            )
        if a.size == 0:
            raise InvalidGameError(
                f"every player needs at least one action; got action counts {a.shape}"
            )
        payoffs = np.empty((2, *a.shape))
        payoffs[0], payoffs[1] = a, b
        # The tensor is new and its shape right by construction: only its entries are checked.
        game = cls.__new__(cls)
        game._set(payoffs, check_payoff_values(payoffs), player_labels, action_labels)
        return game

    @classmethod
    def zero_sum(
        cls,
        row_payoffs: ArrayLike,
        *,
        player_labels: Sequence[str] | None = None,
        action_labels: Sequence[Sequence[str]] | None = None,
    ) -> NormalFormGame:
        """The two-player zero-sum game in which the row player gets ``A`` and the column ``-A``.

        Examples
        --------
        >>> NormalFormGame.zero_sum([[0, 1]]).payoffs[1].tolist()
        [[-0.0, -1.0]]
        """
        if float_matrix(row_payoffs):
            game = compiled_two_player_game(cls, row_payoffs, None, player_labels, action_labels)
            if game is not None:
                return game
        a = real_array(row_payoffs, "row_payoffs", InvalidGameError)
        return cls.from_bimatrix(a, -a, player_labels=player_labels, action_labels=action_labels)

    # -- basic properties ---------------------------------------------------------------------

    @property
    def payoffs(self) -> FloatArray:
        """The read-only payoff tensor of shape ``(n_players, m_1, ..., m_n)``."""
        return self._payoffs

    @property
    def n_players(self) -> int:
        """The number of players."""
        return int(self._payoffs.shape[0])

    @property
    def shape(self) -> tuple[int, ...]:
        """The number of actions of each player, ``(m_1, ..., m_n)``."""
        return tuple(int(m) for m in self._payoffs.shape[1:])

    @property
    def n_profiles(self) -> int:
        """The number of pure profiles, ``m_1 * ... * m_n``."""
        return int(np.prod(self.shape))

    @property
    def player_labels(self) -> tuple[str, ...]:
        """Names of the players (``"0"``, ``"1"``, ... unless given)."""
        if self._player_labels is None:
            return check_player_labels(None, self.n_players)
        return self._player_labels

    @property
    def action_labels(self) -> tuple[tuple[str, ...], ...]:
        """Names of each player's actions (``"0"``, ``"1"``, ... unless given)."""
        if self._action_labels is None:
            return check_action_labels(None, self.shape)
        return self._action_labels

    @property
    def payoff_scale(self) -> float:
        """The largest absolute payoff ``M``; tolerances: :func:`~gametheory.tolerances.scaled`."""
        return self._scale

    def _payoff_unit(self) -> float:
        """:func:`~gametheory.tolerances.payoff_unit` of the payoffs, kept after the first call
        (the game is immutable); every two-player verification scales its bound by it."""
        if self._unit is None:
            object.__setattr__(self, "_unit", payoff_unit(self._payoffs))
        return self._unit  # type: ignore[return-value]

    def _remember_unit(self, unit: float) -> None:
        """Keep ``unit``, computed elsewhere as :func:`~gametheory.tolerances.payoff_unit` of
        these payoffs (the two-player verification kernel does), for later calls."""
        if self._unit is None:
            object.__setattr__(self, "_unit", float(unit))

    def payoff_range(self, player: int | None = None) -> float:
        """``max - min`` of one player's payoffs, or the largest over players (``Delta``).

        Examples
        --------
        >>> NormalFormGame.zero_sum([[1, -3]]).payoff_range()
        4.0
        """
        if player is None:
            flat = self._payoffs.reshape(self.n_players, -1)
            return float(np.max(flat.max(axis=1) - flat.min(axis=1)))
        p = self._check_player(player)
        return float(self._payoffs[p].max() - self._payoffs[p].min())

    def is_zero_sum(self, *, tol: float = 1e-12) -> bool:
        """Whether the payoffs of all players add up to zero at every profile.

        The sums must be at most ``tol`` times the largest absolute payoff, so the answer is the
        same for ``c * G`` as for ``G``.

        Examples
        --------
        >>> NormalFormGame.zero_sum([[1, 2], [3, 4]]).is_zero_sum()
        True
        """
        total = self._payoffs.sum(axis=0)
        return bool(np.all(np.abs(total) <= tol * self.payoff_scale))

    # -- payoffs of strategies ----------------------------------------------------------------

    def validate_profile(self, profile: Sequence[ArrayLike], *, name: str = "profile") -> Profile:
        """Return ``profile`` as a tuple of float arrays after checking it is a mixed profile.

        Each strategy must have one finite, non-negative entry per action summing to one (within
        :data:`~gametheory.tolerances.PROBABILITY_TOL`).

        Raises
        ------
        InvalidStrategyError
            Naming the player and what is wrong.

        Examples
        --------
        >>> g = NormalFormGame.zero_sum([[1, -1], [-1, 1]])
        >>> g.validate_profile([[1, 0], [0.5, 0.6]])
        Traceback (most recent call last):
        ...
        gametheory.errors.InvalidStrategyError: `profile[1]` must sum to 1; got sum 1.1
        """
        if isinstance(profile, np.ndarray) and profile.ndim == 1:
            raise InvalidStrategyError(
                f"`{name}` must be a sequence of {self.n_players} strategies, one per player; "
                f"got a flat array of shape {profile.shape}"
            )
        strategies = tuple(profile)
        if len(strategies) != self.n_players:
            raise InvalidStrategyError(
                f"`{name}` must hold {self.n_players} strategies, one per player; "
                f"got {len(strategies)}"
            )
        return tuple(
            self._check_distribution(s, (m,), f"{name}[{i}]")
            for i, (s, m) in enumerate(zip(strategies, self.shape, strict=True))
        )

    def validate_distribution(
        self, distribution: ArrayLike, *, name: str = "distribution"
    ) -> FloatArray:
        """Return ``distribution`` as a float array after checking it is a joint distribution.

        Examples
        --------
        >>> g = NormalFormGame.zero_sum([[1, -1], [-1, 1]])
        >>> g.validate_distribution([[0.5, 0.5], [0, 0]]).sum()
        np.float64(1.0)
        """
        return self._check_distribution(distribution, self.shape, name)

    def expected_payoffs(self, profile: Sequence[ArrayLike]) -> FloatArray:
        """Each player's expected payoff when the players mix independently by ``profile``.

        Examples
        --------
        >>> g = NormalFormGame.from_bimatrix([[3, 0], [5, 1]], [[3, 5], [0, 1]])
        >>> g.expected_payoffs([[0, 1], [0, 1]])
        array([1., 1.])
        """
        strategies = self.validate_profile(profile)
        values = self._payoffs
        for strategy in reversed(strategies):
            values = values @ strategy
        return np.asarray(values, dtype=np.float64)

    def expected_payoffs_of_distribution(self, distribution: ArrayLike) -> FloatArray:
        """Each player's expected payoff under a joint distribution over pure profiles.

        Examples
        --------
        >>> g = NormalFormGame.from_bimatrix([[0, 7], [2, 6]], [[0, 2], [7, 6]])
        >>> g.expected_payoffs_of_distribution([[0, 1/3], [1/3, 1/3]])
        array([5., 5.])
        """
        p = self.validate_distribution(distribution)
        flat = self._payoffs.reshape(self.n_players, -1)
        return np.asarray(flat @ p.reshape(-1), dtype=np.float64)

    def deviation_payoffs(self, profile: Sequence[ArrayLike], player: int) -> FloatArray:
        """Payoff to ``player`` of each of its pure actions against the others' mixed play.

        Entry ``a`` is ``u_i(a, x_{-i})``; the others' strategies are contracted in one pass.

        Examples
        --------
        >>> g = NormalFormGame.from_bimatrix([[3, 0], [5, 1]], [[3, 5], [0, 1]])
        >>> g.deviation_payoffs([[0.5, 0.5], [1, 0]], 0)
        array([3., 5.])
        """
        p = self._check_player(player)
        strategies = self.validate_profile(profile)
        return self._deviation_payoffs(strategies, p)

    def all_deviation_payoffs(self, profile: Sequence[ArrayLike]) -> tuple[FloatArray, ...]:
        """:meth:`deviation_payoffs` of every player, validating the profile once."""
        strategies = self.validate_profile(profile)
        return tuple(self._deviation_payoffs(strategies, p) for p in range(self.n_players))

    def _deviation_payoffs(self, strategies: Profile, player: int) -> FloatArray:
        values = self._payoffs[player]
        # Contract the last axes first so the remaining axis numbers stay valid.
        for other in reversed(range(self.n_players)):
            if other == player:
                continue
            values = np.tensordot(values, strategies[other], axes=([other], [0]))
        return np.asarray(values, dtype=np.float64)

    # -- dunder -------------------------------------------------------------------------------

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError("NormalFormGame is immutable")

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        # Pickling goes through the validating constructor (games cross process boundaries in
        # parallel jobs); the default protocol would need __setattr__.
        return (_rebuild, (np.array(self._payoffs), self.player_labels, self.action_labels))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, NormalFormGame):
            return NotImplemented
        return (
            self._payoffs.shape == other._payoffs.shape
            and bool(np.array_equal(self._payoffs, other._payoffs))
            and self.player_labels == other.player_labels
            and self.action_labels == other.action_labels
        )

    def __hash__(self) -> int:
        return hash((self._payoffs.shape, self._payoffs.tobytes(), self.player_labels))

    def __repr__(self) -> str:
        shape = "x".join(str(m) for m in self.shape)
        return f"NormalFormGame({self.n_players} players, {shape} actions)"

    # -- checks -------------------------------------------------------------------------------

    def _check_player(self, player: int) -> int:
        if isinstance(player, bool) or not isinstance(player, int | np.integer):
            raise InvalidStrategyError(f"`player` must be an integer; got {player!r}")
        if not 0 <= int(player) < self.n_players:
            raise InvalidStrategyError(f"`player` must be in 0..{self.n_players - 1}; got {player}")
        return int(player)

    @staticmethod
    def _check_distribution(values: ArrayLike, shape: tuple[int, ...], name: str) -> FloatArray:
        return check_distribution(values, shape, name)


# The setters of the slots, bound once (looking them up on every call would cost more than
# object.__setattr__ saves).
_SET_PAYOFFS = NormalFormGame.__dict__["_payoffs"].__set__
_SET_SCALE = NormalFormGame.__dict__["_scale"].__set__
_SET_UNIT = NormalFormGame.__dict__["_unit"].__set__
_SET_PLAYER_LABELS = NormalFormGame.__dict__["_player_labels"].__set__
_SET_ACTION_LABELS = NormalFormGame.__dict__["_action_labels"].__set__


def _rebuild(
    payoffs: FloatArray,
    player_labels: tuple[str, ...],
    action_labels: tuple[tuple[str, ...], ...],
) -> NormalFormGame:
    return NormalFormGame(payoffs, player_labels=player_labels, action_labels=action_labels)


# The relabelling and rescaling of games live in their own module, which keeps this one small;
# they are part of this module's interface (imported last: they build games of this class).
from gametheory._game_transforms import (  # noqa: E402
    affine_transform,
    permute_actions,
    permute_players,
)
