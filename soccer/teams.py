"""Hand-coded teams, and a sanity table of them playing each other.

A team chooses the behaviours of its three robots (robot 0 of the team first) from its team
state. Every team here follows the ``Team`` protocol of :mod:`soccer.match`: ``act(state, world,
rng)`` returns three behaviour indices and ``observe(...)`` does nothing (they do not learn).

=================  =====================================================================
name               robots 0, 1, 2 of the team
=================  =====================================================================
``all-shoot``      shoot, shoot, shoot
``goalie-2-fwd``   goal keeping, shoot, shoot (a fixed goalie and two forwards)
``reactive``       goal keeping; the two others shoot when the ball is in their front
                   area and chase it otherwise (reads the team state)
``random``         a uniformly random behaviour for each robot at every decision
=================  =====================================================================

:func:`sanity_table` plays every ordered pair of teams (team A first) with the match protocol
of :func:`soccer.match.play_match` (a game ends at ``max_goals`` goals or at the first decision
that reaches ``max_time`` simulated seconds) and reports goals; ``python -m soccer.teams`` prints
it, one row as each game ends. Its options are checked before any game starts; SIGINT or SIGTERM
stops it within a decision with exit status 130 or 143 and one line saying how many games of the
table above it are finished.

Examples
--------
>>> import numpy as np
>>> from soccer.config import SoccerConfig
>>> cfg = SoccerConfig(decision_interval=10)
>>> rows = sanity_table(config=cfg, rng=np.random.default_rng(0), names=["all-shoot", "random"],
...                     max_time=20.0, max_goals=10)
>>> [(a, b) for a, b, _ in rows][:2]
[('all-shoot', 'all-shoot'), ('all-shoot', 'random')]
>>> all(m.sim_time < 20.0 + cfg.decision_dt and m.goals_a + m.goals_b <= 10 for _, _, m in rows)
True
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, NoReturn

import numpy as np

from gametheory._streams import guarded
from soccer.behaviours import CHASE, GOAL_KEEPING, SHOOT
from soccer.config import SoccerConfig
from soccer.env import SoccerSimulation
from soccer.match import MatchOutcome, play_match
from soccer.perception import FRONT, decode_team_state

__all__ = [
    "FixedRoles",
    "Reactive",
    "UniformRandom",
    "HAND_CODED_TEAMS",
    "hand_coded_team",
    "sanity_table",
    "format_sanity_table",
]


@dataclass(frozen=True)
class FixedRoles:
    """A team whose robots always run the same behaviours."""

    roles: tuple[int, int, int]

    def act(self, state: int, world: Any, rng: np.random.Generator) -> np.ndarray:
        """The fixed behaviours, whatever the state."""
        return np.array(self.roles, dtype=np.int64)

    def probabilities(self, state: int, world: Any) -> tuple[np.ndarray, ...]:
        """One-hot on each robot's fixed behaviour."""
        return _one_hot(self.act(state, world, np.random.default_rng(0)))

    def observe(self, state: int, actions: np.ndarray, rewards: np.ndarray,
                next_state: int) -> None:
        """Hand-coded teams do not learn."""


@dataclass(frozen=True)
class Reactive:
    """Goalie keeps; the others shoot when the ball is in front of them, else chase."""

    def act(self, state: int, world: Any, rng: np.random.Generator) -> np.ndarray:
        """Read the ball's area of each robot from the team state."""
        ball_area = decode_team_state(state, world.config)[:, 0]
        acts = np.where(ball_area == FRONT, SHOOT, CHASE).astype(np.int64)
        acts[0] = GOAL_KEEPING
        return acts

    def probabilities(self, state: int, world: Any) -> tuple[np.ndarray, ...]:
        """One-hot on each robot's behaviour in ``state`` (the team is deterministic)."""
        return _one_hot(self.act(state, world, np.random.default_rng(0)))

    def observe(self, state: int, actions: np.ndarray, rewards: np.ndarray,
                next_state: int) -> None:
        """Hand-coded teams do not learn."""


@dataclass(frozen=True)
class UniformRandom:
    """Each robot picks a behaviour uniformly at random at every decision."""

    def act(self, state: int, world: Any, rng: np.random.Generator) -> np.ndarray:
        """Three independent uniform draws from ``rng``."""
        return rng.integers(0, 3, size=3)

    def probabilities(self, state: int, world: Any) -> tuple[np.ndarray, ...]:
        """Uniform over the three behaviours for every robot."""
        return tuple(np.full(3, 1.0 / 3.0) for _ in range(3))

    def observe(self, state: int, actions: np.ndarray, rewards: np.ndarray,
                next_state: int) -> None:
        """Hand-coded teams do not learn."""


def _one_hot(actions: np.ndarray) -> tuple[np.ndarray, ...]:
    out = []
    for b in actions.tolist():
        p = np.zeros(3)
        p[b] = 1.0
        out.append(p)
    return tuple(out)


HAND_CODED_TEAMS: dict[str, Any] = {
    "all-shoot": FixedRoles((SHOOT, SHOOT, SHOOT)),
    "goalie-2-fwd": FixedRoles((GOAL_KEEPING, SHOOT, SHOOT)),
    "reactive": Reactive(),
    "random": UniformRandom(),
}


def hand_coded_team(name: str) -> Any:
    """The hand-coded team called ``name`` (a key of :data:`HAND_CODED_TEAMS`)."""
    try:
        return HAND_CODED_TEAMS[name]
    except KeyError:
        raise ValueError(
            f"`name` must be one of {sorted(HAND_CODED_TEAMS)}; got {name!r}"
        ) from None


def sanity_table(
    *,
    config: SoccerConfig | None = None,
    rng: np.random.Generator,
    names: Sequence[str] | None = None,
    max_time: float = 300.0,
    max_goals: int = 10,
    on_game: Callable[[str, str, MatchOutcome], None] | None = None,
) -> list[tuple[str, str, MatchOutcome]]:
    """Play every ordered pair of the named hand-coded teams; ``(name A, name B, outcome)``.

    Each game is one :func:`soccer.match.play_match` in a fresh world, with the one generator
    ``rng`` driving the world and both teams; ``on_game`` is called as each game ends.
    """
    cfg = config if config is not None else SoccerConfig(decision_interval=10)
    chosen = list(names) if names is not None else list(HAND_CODED_TEAMS)
    teams = {name: hand_coded_team(name) for name in chosen}
    rows = []
    for a in chosen:
        for b in chosen:
            outcome = play_match(SoccerSimulation(cfg), teams[a], teams[b], rngs=(rng, rng, rng),
                                 goals_per_match=max_goals, max_match_time=max_time)
            rows.append((a, b, outcome))
            if on_game is not None:
                on_game(a, b, outcome)
    return rows


_HEADER = f"{'team A':<14}{'team B':<14}{'A':>3}{'B':>4}{'time (s)':>10}{'s per goal':>12}"


def format_game(a: str, b: str, outcome: MatchOutcome) -> str:
    """One line of the sanity table."""
    goals = outcome.goals_a + outcome.goals_b
    per_goal = f"{outcome.sim_time / goals:.1f}" if goals else "-"
    return (f"{a:<14}{b:<14}{outcome.goals_a:>3}{outcome.goals_b:>4}{outcome.sim_time:>10.1f}"
            f"{per_goal:>12}")


def format_sanity_table(rows: Sequence[tuple[str, str, MatchOutcome]]) -> str:
    """A plain-text table of :func:`sanity_table` rows.

    Examples
    --------
    >>> outcome = MatchOutcome(goals_a=3, goals_b=1, score_difference=2, reward_a=0.0,
    ...     reward_b=0.0, decisions=600, sim_time=300.0, wall_time=1.0, states_visited_a=1,
    ...     states_visited_b=1, capped=True)
    >>> print(format_sanity_table([("all-shoot", "random", outcome)]))
    team A        team B          A   B  time (s)  s per goal
    all-shoot     random          3   1     300.0        75.0
    """
    return "\n".join([_HEADER, *(format_game(a, b, m) for a, b, m in rows)])


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        from marl.experiment.options import fail

        fail(f"{self.prog}: {message}")


def _parser() -> argparse.ArgumentParser:
    from marl.experiment.options import integer, number, option_type, positive_int

    parser = _Parser(prog="python -m soccer.teams",
                     description="Sanity table of the hand-coded soccer teams.")
    seed = option_type(lambda n, v: integer(n, v, minimum=0), "--seed")
    max_time = option_type(lambda n, v: number(n, v, low=0.0, closed="neither"), "--max-time")
    interval = option_type(positive_int, "--decision-interval")
    parser.add_argument("--seed", type=seed, default=0,
                        help="seed of the one generator of all games (default 0)")
    parser.add_argument("--max-time", type=max_time, default=300.0,
                        help="simulated seconds per game, a finite number > 0 (default 300)")
    parser.add_argument("--decision-interval", type=interval, default=10,
                        help="control steps of 50 ms per decision (default 10)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Print the sanity table, one row as each game ends; return the exit status."""
    return guarded(lambda: _command(argv))


def _command(argv: Sequence[str] | None) -> int:
    from gametheory._streams import closed_output
    from marl.experiment import interrupts

    args = _parser().parse_args(argv)
    cfg = SoccerConfig(decision_interval=args.decision_interval)
    games = len(HAND_CODED_TEAMS) ** 2
    done = 0

    def show(a: str, b: str, outcome: MatchOutcome) -> None:
        nonlocal done
        done += 1
        print(format_game(a, b, outcome), flush=True)

    try:
        print(_HEADER, flush=True)
        with interrupts.handling():
            sanity_table(config=cfg, rng=np.random.default_rng(args.seed),
                         max_time=args.max_time, on_game=show)
    except interrupts.Interrupted as stop:
        name = signal.Signals(stop.signum).name
        print(f"interrupted by {name}: {done} of {games} games finished, their rows are above",
              file=sys.stderr)
        return interrupts.exit_code(stop.signum)
    except BrokenPipeError:
        return closed_output()
    return 0


if __name__ == "__main__":
    from marl.experiment.interrupts import exit_process

    exit_process(main())
