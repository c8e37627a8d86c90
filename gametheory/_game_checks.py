"""The input checks of :class:`~gametheory.game.NormalFormGame`, as free functions.

They live apart from the class so that the game module stays small; each raises the error the
game documents, with a message naming the argument, what was expected and what was got. The
two-player constructors first try :func:`compiled_two_player_game`, which copies and checks
float64 matrices in one compiled pass (:mod:`gametheory._game_kernels`) and leaves whatever it
refuses to these checks, which name the offending entry.

Examples
--------
>>> import numpy as np
>>> check_payoff_values(np.array([[[1.0, -3.0]]]))
3.0
>>> check_payoff_values(np.array([[[1.0, np.nan]]]))
Traceback (most recent call last):
...
gametheory.errors.InvalidGameError: `payoffs` must be finite; got nan at index (0, 0, 1)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, TypeGuard, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gametheory.arrays import FloatArray
from gametheory.errors import InvalidGameError, InvalidStrategyError
from gametheory.tolerances import MAX_PAYOFF, PROBABILITY_TOL

if TYPE_CHECKING:
    from gametheory.game import NormalFormGame

_FLOAT = np.dtype(np.float64)
_Game = TypeVar("_Game", bound="NormalFormGame")

__all__ = [
    "check_action_labels",
    "check_distribution",
    "check_payoff_values",
    "check_player_labels",
    "compiled_two_player_game",
    "first_bad_index",
    "float_matrix",
    "readonly",
    "real_array",
]


def readonly(array: NDArray[Any]) -> NDArray[Any]:
    array.setflags(write=False)
    return array


def first_bad_index(mask: NDArray[np.bool_]) -> tuple[int, ...]:
    return tuple(int(k) for k in np.argwhere(mask)[0])


def real_array(values: ArrayLike, name: str, error: type[Exception]) -> FloatArray:
    """``values`` as a new float64 array; complex input is refused, never truncated."""
    try:
        raw = np.asarray(values)
    except (TypeError, ValueError):
        raw = np.empty(0)  # ragged input: the float conversion below gives the message
    if raw.dtype.kind == "c":
        imaginary = raw.imag != 0
        where = f" at index {first_bad_index(imaginary)}" if imaginary.any() else ""
        raise error(f"`{name}` must be real numbers; got complex dtype {raw.dtype}{where}")
    if raw.dtype.kind == "O" and any(isinstance(v, complex | np.complexfloating) for v in raw.flat):
        raise error(f"`{name}` must be real numbers; got a complex entry")
    return np.array(values, dtype=np.float64)


def check_payoff_values(array: FloatArray) -> float:
    """The largest absolute payoff of ``array``, after checking every entry is finite and at
    most :data:`~gametheory.tolerances.MAX_PAYOFF` in absolute value.

    One reduction decides the common case (``nan`` fails the comparison, ``inf`` exceeds the
    bound); the entry-by-entry search runs only to name the offending index.
    """
    largest = float(np.abs(array).max())
    if largest <= MAX_PAYOFF:
        return largest
    finite = np.isfinite(array)
    if not finite.all():
        index = first_bad_index(~finite)
        raise InvalidGameError(f"`payoffs` must be finite; got {array[index]} at index {index}")
    index = first_bad_index(np.abs(array) > MAX_PAYOFF)
    raise InvalidGameError(
        f"`payoffs` must be at most {MAX_PAYOFF:g} in absolute value (larger ones overflow "
        f"in payoff differences and sums); got {array[index]:g} at index {index}; divide "
        f"all payoffs by a common factor, which changes no equilibrium"
    )


def check_distribution(values: ArrayLike, shape: tuple[int, ...], name: str) -> FloatArray:
    """``values`` as a new float64 probability array of ``shape``, or an
    :class:`~gametheory.errors.InvalidStrategyError` naming ``name``."""
    if isinstance(values, np.ndarray) and values.dtype.kind in "fiu" and values.shape == shape:
        # The common case in two reductions: a finite sum means every entry is finite.
        array = np.array(values, dtype=np.float64)
        total = float(array.sum())
        if (
            abs(total - 1.0) <= PROBABILITY_TOL * max(1, array.size)
            and float(array.min()) >= -PROBABILITY_TOL
        ):
            return array
    try:
        array = real_array(values, name, InvalidStrategyError)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, InvalidStrategyError):
            raise
        raise InvalidStrategyError(
            f"`{name}` must be numeric with shape {shape}; got {values!r}"
        ) from None
    if array.shape != shape:
        raise InvalidStrategyError(f"`{name}` must have shape {shape}; got {array.shape}")
    finite = np.isfinite(array)
    if not finite.all():
        index = first_bad_index(~finite)
        raise InvalidStrategyError(f"`{name}` must be finite; got {array[index]} at {index}")
    if array.min() < -PROBABILITY_TOL:
        index = first_bad_index(array < -PROBABILITY_TOL)
        raise InvalidStrategyError(
            f"`{name}` must be non-negative; got {array[index]:g} at {index}"
        )
    total = float(array.sum())
    if abs(total - 1.0) > PROBABILITY_TOL * max(1, array.size):
        raise InvalidStrategyError(f"`{name}` must sum to 1; got sum {total:.12g}")
    return array


def check_player_labels(labels: Sequence[str] | None, n_players: int) -> tuple[str, ...]:
    if labels is None:
        return tuple(str(i) for i in range(n_players))
    result = tuple(labels)
    if len(result) != n_players or not all(isinstance(s, str) for s in result):
        raise InvalidGameError(f"`player_labels` must be {n_players} strings; got {labels!r}")
    return result


def check_action_labels(
    labels: Sequence[Sequence[str]] | None, shape: tuple[int, ...]
) -> tuple[tuple[str, ...], ...]:
    if labels is None:
        return tuple(tuple(str(a) for a in range(m)) for m in shape)
    result = tuple(tuple(names) for names in labels)
    if len(result) != len(shape):
        raise InvalidGameError(
            f"`action_labels` must hold one sequence per player ({len(shape)}); "
            f"got {len(result)}"
        )
    for i, (names, m) in enumerate(zip(result, shape, strict=True)):
        if len(names) != m or not all(isinstance(s, str) for s in names):
            raise InvalidGameError(
                f"`action_labels[{i}]` must be {m} strings; got {list(names)!r}"
            )
    return result


#: :mod:`gametheory._game_kernels`, once the first game built from float64 matrices loads it.
_kernels: Any = None


def float_matrix(value: object) -> TypeGuard[FloatArray]:
    """Whether ``value`` is a non-empty float64 matrix (a plain ndarray)."""
    return (type(value) is np.ndarray and value.dtype is _FLOAT and value.ndim == 2
            and value.size > 0)


def compiled_two_player_game(cls: type[_Game], a: FloatArray, b: FloatArray | None,
                   player_labels: Sequence[str] | None,
                   action_labels: Sequence[Sequence[str]] | None) -> _Game | None:
    """The two-player game ``(a, b)`` (``b`` None: ``(a, -a)``) of float64 matrices of one
    shape, built by one compiled pass that copies and checks every entry and gives ``M`` and
    the payoff unit; ``None`` if an entry is refused (the general path then names it)."""
    global _kernels
    if _kernels is None:  # compiled code is loaded on first use only
        from gametheory import _game_kernels as _kernels
    payoffs = np.empty((2, *a.shape))
    if b is None:
        largest, unit = _kernels.zero_sum_tensor(np.ascontiguousarray(a), payoffs)
    else:
        largest, unit = _kernels.bimatrix_tensor(np.ascontiguousarray(a),
                                                 np.ascontiguousarray(b), payoffs)
    if largest < 0.0:
        return None
    game = cls.__new__(cls)
    game._set(payoffs, largest, player_labels, action_labels, unit)
    return game
