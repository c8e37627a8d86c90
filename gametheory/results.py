"""Frozen result objects returned by every solver, and the verification that builds them.

A solver never returns a profile it has not re-checked: :func:`verified_nash_result` recomputes
the Nash gap of every candidate in numpy and keeps only those within tolerance; candidates that
fail are counted in the message, and a result with no surviving equilibrium has status
``NOT_FOUND`` (or the status the solver reported), never ``SUCCESS``. The two-player solvers
verify their stacked candidates in one compiled pass instead (:func:`verify_bimatrix`, the same
checks; proofs_notes/verification.md, VERIFY-3) and wrap them with :func:`bimatrix_result`.

Examples
--------
>>> from gametheory.game import NormalFormGame
>>> pennies = NormalFormGame.zero_sum([[1, -1], [-1, 1]])
>>> r = verified_nash_result(pennies, [([0.5, 0.5], [0.5, 0.5]), ([1, 0], [1, 0])],
...                          method="example", solver="none")
>>> r.status, len(r.equilibria), r.rejected
(<Status.SUCCESS: 'success'>, 1, 1)
>>> r.equilibrium.payoffs
array([0., 0.])
"""

from __future__ import annotations

import enum
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gametheory.errors import GameTheoryError
from gametheory.game import FloatArray, NormalFormGame, Profile
from gametheory.tolerances import EQUILIBRIUM_TOL, relative_tol

__all__ = [
    "CorrelatedResult",
    "Equilibrium",
    "NashResult",
    "Status",
    "ZeroSumResult",
    "bimatrix_result",
    "verified_nash_result",
    "verify_bimatrix",
    "zero_sum_result",
]


_Frozen = TypeVar("_Frozen")


class Status(enum.StrEnum):
    """Outcome of a solve. Only ``SUCCESS`` carries verified answers."""

    SUCCESS = "success"
    INFEASIBLE = "infeasible"
    NOT_FOUND = "not_found"
    INACCURATE = "inaccurate"
    ITERATION_LIMIT = "iteration_limit"


def _frozen(array: ArrayLike) -> FloatArray:
    out = np.array(array, dtype=np.float64)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Equilibrium:
    """One verified mixed-strategy profile with its payoffs and measured Nash gap."""

    strategies: Profile
    payoffs: FloatArray
    gap: float

    @property
    def welfare(self) -> float:
        """Total expected payoff of all players."""
        return float(self.payoffs.sum())

    def support(self, *, tol: float = 1e-9) -> tuple[tuple[int, ...], ...]:
        """Indices of the actions each player plays with probability above ``tol``."""
        return tuple(tuple(int(k) for k in np.flatnonzero(s > tol)) for s in self.strategies)


@dataclass(frozen=True)
class NashResult:
    """What a Nash solver returns: status, verified equilibria, and how they were found."""

    status: Status
    method: str
    solver: str
    equilibria: tuple[Equilibrium, ...]
    message: str = ""
    rejected: int = 0

    @property
    def success(self) -> bool:
        return self.status is Status.SUCCESS

    @property
    def equilibrium(self) -> Equilibrium:
        """The first equilibrium; raises if there is none."""
        if not self.equilibria:
            raise GameTheoryError(
                f"{self.method} found no verified equilibrium (status {self.status.value}): "
                f"{self.message}"
            )
        return self.equilibria[0]


@dataclass(frozen=True)
class ZeroSumResult:
    """Value and optimal strategies of a two-player zero-sum game."""

    status: Status
    method: str
    solver: str
    value: float
    strategies: Profile
    gap: float
    dual_value: float
    message: str = ""

    @property
    def success(self) -> bool:
        return self.status is Status.SUCCESS


def zero_sum_result(
    status: Status,
    method: str,
    solver: str,
    value: float,
    strategies: Profile,
    gap: float,
    dual_value: float,
    message: str,
) -> ZeroSumResult:
    """``ZeroSumResult(status, method, ..., message)``, built without the dataclass's
    ``__init__``.

    A frozen dataclass sets each of its fields by ``object.__setattr__``; for the eight fields
    of a zero-sum result that costs as much as solving a 3 x 3 game. The fields are stored
    in the instance's ``__dict__`` at once instead: equality, ``repr``, pickling and
    ``dataclasses.replace`` see the same object as the constructor would give.

    Examples
    --------
    >>> r = zero_sum_result(Status.SUCCESS, "m", "s", 0.5, (), 0.0, 0.5, "")
    >>> r == ZeroSumResult(Status.SUCCESS, "m", "s", 0.5, (), 0.0, 0.5, "")
    True
    """
    return _instance(ZeroSumResult, {
        "status": status,
        "method": method,
        "solver": solver,
        "value": value,
        "strategies": strategies,
        "gap": gap,
        "dual_value": dual_value,
        "message": message,
    })


def _instance(cls: type[_Frozen], fields: dict[str, object]) -> _Frozen:
    """The frozen dataclass ``cls`` with every one of its ``fields`` (a new dict, in field
    order) stored in its ``__dict__`` at once: the object its constructor would give, without
    an ``object.__setattr__`` per field (see :func:`zero_sum_result`)."""
    result = object.__new__(cls)
    object.__setattr__(result, "__dict__", fields)
    return result


@dataclass(frozen=True)
class CorrelatedResult:
    """A correlated or coarse correlated equilibrium (``concept`` says which)."""

    status: Status
    concept: str
    objective: str
    solver: str
    distribution: FloatArray
    payoffs: FloatArray
    gap: float
    objective_value: float
    dual_objective_value: float | None = None
    message: str = ""
    extra: dict[str, float] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status is Status.SUCCESS


def _same_profile(a: Profile, b: Profile, atol: float) -> bool:
    return all(float(np.max(np.abs(x - y))) <= atol for x, y in zip(a, b, strict=True))


#: Two kept candidates closer than this in every coordinate are one equilibrium.
_SAME_TOL = 1e-9

Verified = tuple[FloatArray, FloatArray, FloatArray, FloatArray, NDArray[np.int8], float]


def verify_bimatrix(
    game: NormalFormGame,
    xs: FloatArray,
    ys: FloatArray,
    *,
    tol: float | None = None,
    deduplicate: bool = True,
) -> Verified:
    """The verification of :func:`verified_nash_result` for a two-player game, in arrays.

    ``xs`` ``(K, m)`` and ``ys`` ``(K, n)`` hold the candidates' strategies. Returns the
    normalised strategies, the payoffs ``(K, 2)``, the Nash gaps, the verdicts
    (``_bimatrix_gap.KEPT``, ``REJECTED`` or ``DUPLICATE``) and the bound
    ``scaled(tol, game.payoffs)``, from one compiled call
    (:func:`gametheory._bimatrix_gap.verify_bimatrix`), which also computes the game's payoff
    unit the first time; the game keeps it for later verifications.
    """
    from gametheory import _bimatrix_gap as gate  # loads numba only when first needed

    known = game._unit
    out_x, out_y, values, gaps, verdict, bound, unit = gate.verify_bimatrix(
        game.payoffs,
        np.ascontiguousarray(xs, dtype=np.float64),
        np.ascontiguousarray(ys, dtype=np.float64),
        EQUILIBRIUM_TOL if tol is None else relative_tol(tol),
        -1.0 if known is None else known,
        deduplicate,
        _SAME_TOL,
    )
    if known is None:
        game._remember_unit(unit)
    return out_x, out_y, values, gaps, verdict, bound


def bimatrix_result(
    verified: Verified,
    *,
    method: str,
    solver: str,
    status_if_empty: Status = Status.NOT_FOUND,
    message: str = "",
    rejected: int = 0,
) -> NashResult:
    """The :class:`NashResult` of the output of :func:`verify_bimatrix`.

    The kept strategies and payoffs are read-only rows of one read-only array each, so an
    equilibrium costs no copy. ``rejected`` adds candidates refused before verification.
    """
    out_x, out_y, payoffs, gaps, verdict, bound = verified
    for array in (out_x, out_y, payoffs):
        array.setflags(write=False)
    codes = verdict.tolist()
    gap_list = gaps.tolist()
    equilibria = tuple(
        _instance(Equilibrium, {
            "strategies": (out_x[k], out_y[k]), "payoffs": payoffs[k], "gap": gap_list[k],
        })
        for k, code in enumerate(codes)
        if code == 0
    )
    rejected += codes.count(1)
    return _result(equilibria, rejected, bound, method, solver, status_if_empty, message)


def _result(
    equilibria: tuple[Equilibrium, ...],
    rejected: int,
    bound: float,
    method: str,
    solver: str,
    status_if_empty: Status,
    message: str,
) -> NashResult:
    notes = [message] if message else []
    if rejected:
        notes.append(f"{rejected} candidate(s) failed verification (gap above {bound:.3g})")
    return _instance(NashResult, {
        "status": Status.SUCCESS if equilibria else status_if_empty,
        "method": method,
        "solver": solver,
        "equilibria": equilibria,
        "message": "; ".join(notes),
        "rejected": rejected,
    })


def verified_nash_result(
    game: NormalFormGame,
    candidates: Iterable[Sequence[ArrayLike]],
    *,
    method: str,
    solver: str,
    tol: float | None = None,
    status_if_empty: Status = Status.NOT_FOUND,
    message: str = "",
    deduplicate: bool = True,
) -> NashResult:
    """Verify candidate profiles and wrap the survivors in a :class:`NashResult`.

    Each candidate is clipped to the simplex (tiny negative round-off set to zero and
    renormalised), its Nash gap recomputed, and it is kept only if the gap is at most
    :func:`~gametheory.tolerances.scaled` ``(tol, game.payoffs)``, relative to the payoff range.
    Duplicates (equal to within ``1e-9``) are dropped.
    """
    bound = relative_tol(tol) * game._payoff_unit()  # scaled(tol, game.payoffs), kept
    kept: list[Equilibrium] = []
    rejected = 0
    for candidate in candidates:
        strategies = tuple(np.clip(np.asarray(s, dtype=np.float64), 0.0, None) for s in candidate)
        strategies = tuple(s / s.sum() if s.sum() > 0 else s for s in strategies)
        try:
            profile = game.validate_profile(strategies, name="candidate")
        except GameTheoryError:
            rejected += 1
            continue
        # One contraction per player gives both the payoffs and the regrets (nash_gap's
        # definition, computed here without validating the profile three times).
        deviations = [game._deviation_payoffs(profile, i) for i in range(game.n_players)]
        payoffs = np.array([d @ x for d, x in zip(deviations, profile, strict=True)])
        gap = max(0.0, max(
            float((d.max() - d) @ x) for d, x in zip(deviations, profile, strict=True)
        ))
        if gap > bound:
            rejected += 1
            continue
        profile = tuple(_frozen(s) for s in profile)
        if deduplicate and any(_same_profile(profile, e.strategies, _SAME_TOL) for e in kept):
            continue
        kept.append(Equilibrium(profile, _frozen(payoffs), gap))
    return _result(tuple(kept), rejected, bound, method, solver, status_if_empty, message)
