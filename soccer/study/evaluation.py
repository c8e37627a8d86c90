"""The read-outs of a study seed: its learning-curve points and its final evaluation.

:func:`curve_point` plays frozen copies of the learning teams, greedy and sampled, against the
curve opponents after every ``eval_every`` learning matches (CASE-CURVE-1); :func:`_evaluate`
plays the learned greedy policies against each other and the hand-coded teams after the last
learning match. Both play copies loaded from the teams' state in a fresh world with their own
generator, so the learning run is untouched and a resumed run computes the same rows
(CASE-RESUME-1, ``proofs_notes/case_study.md``). :func:`~soccer.study.run.run_seed` calls them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from soccer.match import LearningTeam, World, play_match
from soccer.study.config import (
    Components,
    StudyConfig,
    evaluation_matches,
    pairings,
    team_specs,
)
from soccer.study.report import EVAL_FIELDS

__all__ = ["curve_point", "curve_units", "spec_learns"]


#: ``report(units_done, note="")``: progress of one seed (see the engine's task functions).
Report = Callable[..., None]


def curve_units(config: StudyConfig, components: Components) -> int:
    """Matches one seed plays for its learning curves."""
    if config.eval_every == 0 or components.make_handcoded is None:
        return 0
    learning = sum(spec.learns for spec in team_specs(config).values())
    points = config.matches // config.eval_every
    return points * learning * 2 * len(config.curve_opponents) * config.curve_matches


def _readout(config: StudyConfig, side: str, team: Any, comps: Components, n_states: int,
             policy: str) -> Any:
    """A copy of ``team`` that plays its greedy or its sampled policy and never learns; the
    team itself is not touched (CASE-CURVE-1). Hand-coded teams play as they are."""
    if not isinstance(team, LearningTeam):
        return team
    copy = comps.make_team(config, side, n_states)
    copy.load_state_dict(team.state_dict())
    learned = spec_learns(config, side)
    greedy = policy == "greedy" and learned
    return LearningTeam(copy.learner, greedy=greedy, frozen=True)


def spec_learns(config: StudyConfig, side: str) -> bool:
    """Whether team ``side``'s spec has a learner (so a greedy read-out)."""
    return bool(team_specs(config)[side].learns)


def curve_point(
    config: StudyConfig,
    seed: int,
    after: int,
    teams: Mapping[str, Any],
    comps: Components,
    report: Callable[[str], None] = lambda note: None,
) -> list[dict[str, Any]]:
    """One point of the learning curves: each learning team, frozen, plays its greedy and its
    sampled policy against every curve opponent (CASE-CURVE-1).

    Copies play (:func:`_readout`), in a fresh world, with a generator of their own spawned
    from ``(seed, after)``, so the learning teams, the learning generators and the learning
    world are untouched and a resumed run computes the same points. A row's
    ``score_difference`` is the learning team's goals minus the opponent's per match (team B
    plays from its own side), ``se`` its standard error over the ``curve_matches`` matches.
    """
    if comps.make_handcoded is None:
        return []
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(4, after)))
    world = comps.make_world(config)
    n_states = int(world.n_team_states)
    specs = team_specs(config)
    rows: list[dict[str, Any]] = []
    for side in ("A", "B"):
        if not specs[side].learns:
            continue
        for policy in ("greedy", "sampled"):
            player = _readout(config, side, teams[side], comps, n_states, policy)
            for opponent in config.curve_opponents:
                other = comps.make_handcoded(config, opponent)
                d, own_goals, their_goals, sim = [], 0, 0, 0.0
                for _ in range(config.curve_matches):
                    a, b = (player, other) if side == "A" else (other, player)
                    out = play_match(world, a, b, rngs=(rng, rng, rng),
                                     goals_per_match=config.goals_per_match,
                                     max_match_time=config.curve_match_time)
                    mine, theirs = ((out.goals_a, out.goals_b) if side == "A"
                                    else (out.goals_b, out.goals_a))
                    d.append(float(mine - theirs))
                    own_goals += mine
                    their_goals += theirs
                    sim += out.sim_time
                    report(f"seed {seed} curve after match {after}: {side} {policy} vs "
                           f"{opponent}")
                values = np.array(d)
                se = float(values.std(ddof=1) / np.sqrt(values.size)) if values.size > 1 else 0.0
                rows.append({
                    "seed": seed, "after_match": after, "team": side, "policy": policy,
                    "opponent": opponent, "matches": int(values.size),
                    "score_difference": float(values.mean()), "se": se,
                    "goals_for": own_goals, "goals_against": their_goals, "sim_time": sim,
                })
    return rows




def _evaluate(
    config: StudyConfig,
    seed: int,
    world: World,
    team_a: Any,
    team_b: Any,
    comps: Components,
    rng: np.random.Generator,
    report: Report,
) -> list[dict[str, Any]]:
    """Matches of the learned greedy policies against each other and the hand-coded teams.

    A team without a learner (``none+...``) plays its own fixed rule, a hand-coded team itself.
    """
    if config.eval_matches == 0:
        return []
    # A fresh world and fresh learners loaded from the final tables: the evaluation is then a
    # function of what the checkpoint holds, not of state cached while learning (CASE-RESUME-1).
    world = comps.make_world(config)
    n_states = int(world.n_team_states)
    greedy_a = _readout(config, "A", team_a, comps, n_states, "greedy")
    greedy_b = _readout(config, "B", team_b, comps, n_states, "greedy")
    rows: list[dict[str, Any]] = []
    make = comps.make_handcoded
    total = evaluation_matches(config, comps)
    for name, side_a, side_b in pairings(config):
        if make is None and (side_a, side_b) != ("learned", "learned"):
            continue
        a = greedy_a if side_a == "learned" else make(config, side_a)  # type: ignore[misc]
        b = greedy_b if side_b == "learned" else make(config, side_b)  # type: ignore[misc]
        for m in range(config.eval_matches):
            report(len(rows), f"seed {seed} evaluation {len(rows) + 1}/{total}: {name}")
            outcome = play_match(
                world, a, b, rngs=(rng, rng, rng), goals_per_match=config.goals_per_match,
                max_match_time=config.eval_max_match_time,
            )
            row = {"seed": seed, "pairing": name, "match": m + 1, **outcome.as_row()}
            rows.append({c: row[c] for c in EVAL_FIELDS})
    report(len(rows), f"seed {seed} evaluated")
    return rows
