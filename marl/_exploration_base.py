"""What every exploration policy of :mod:`marl.exploration` shares: the protocols, the binding
base class and the draw helpers (a private module, so that the rule modules and the registry of
:mod:`marl.exploration` import it without importing each other)."""

from __future__ import annotations

from typing import Protocol

import numpy as np

from gametheory.fast.solution import StageSolution
from gametheory.game import FloatArray
from marl.markov_game import InvalidConfigurationError

#: Probabilities within this of the largest count as ties (broken to the lowest index), so
#: round-off in a marginal never flips a greedy action.
TIE_TOL = 1e-12


class LearnerView(Protocol):
    """What an exploration policy may read of its learner."""

    @property
    def q(self) -> FloatArray: ...

    def stage_solution(self, state: int) -> StageSolution: ...


class Exploration(Protocol):
    """The interface of every exploration policy (see the module docstring)."""

    def bind(self, n_states: int, action_counts: tuple[int, ...]) -> None: ...

    def probabilities(self, view: LearnerView, state: int) -> tuple[FloatArray, ...]: ...

    def sample(
        self, view: LearnerView, state: int, rng: np.random.Generator
    ) -> tuple[int, ...]: ...

    def sample_flat(self, view: LearnerView, state: int, rng: np.random.Generator) -> int: ...

    def observe(self, view: LearnerView, state: int, joint_action: tuple[int, ...]) -> None: ...

    def state_dict(self) -> dict[str, np.ndarray]: ...

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None: ...


class _Base:
    """Binding and the stateless parts shared by the policies."""

    def __init__(self) -> None:
        self.n_states = 0
        self.action_counts: tuple[int, ...] = ()
        self._joints: list[tuple[int, ...]] = []

    def bind(self, n_states: int, action_counts: tuple[int, ...]) -> None:
        """Size the policy for a learner with ``n_states`` states and these action counts."""
        if self._joints:
            raise InvalidConfigurationError(
                f"this {type(self).__name__} is already bound to a learner; build one per learner"
            )
        self.n_states = int(n_states)
        self.action_counts = tuple(int(m) for m in action_counts)
        self._joints = [tuple(int(x) for x in a) for a in np.ndindex(*self.action_counts)]
        self._flat = {joint: k for k, joint in enumerate(self._joints)}
        self._uniform = tuple(np.full(m, 1.0 / m) for m in self.action_counts)

    def _uniform_joint(self, rng: np.random.Generator) -> tuple[int, ...]:
        return self._joints[self._uniform_flat(rng)]

    def _uniform_flat(self, rng: np.random.Generator) -> int:
        # floor(u * A) for one uniform u: as uniform as u, and faster than Generator.integers
        return min(int(rng.random() * len(self._joints)), len(self._joints) - 1)

    def sample_flat(self, view: LearnerView, state: int, rng: np.random.Generator) -> int:
        """:meth:`sample` as a flat (C-order) joint-action index."""
        joint = self.sample(view, state, rng)  # type: ignore[attr-defined]
        return self._flat[joint]

    def observe(self, view: LearnerView, state: int, joint_action: tuple[int, ...]) -> None:
        return None

    def state_dict(self) -> dict[str, np.ndarray]:
        return {}

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        return None



def _marginals(distribution: FloatArray) -> list[FloatArray]:
    d = np.asarray(distribution, dtype=float)
    axes = range(d.ndim)
    return [d.sum(axis=tuple(j for j in axes if j != i)) for i in axes]


def _draw(p: FloatArray, u: float) -> int:
    # the smallest b with cumsum(p)[b] > u * sum(p), the rule of sample_from_weights
    cumulative = np.cumsum(p)
    k = int(np.searchsorted(cumulative, u * cumulative[-1], side="right"))
    return min(k, p.shape[0] - 1)
