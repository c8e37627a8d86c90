"""The match protocol (proofs_notes/case_study.md, CASE-MATCH-1 to CASE-MATCH-4, CASE-POLICY-1).

The small random world defined here, with the study's real Nash-Q teams, is also what the
study tests of ``test_study.py`` play: a study of a few matches then runs in well under a
second while going through every line of the runner.
"""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from soccer.match import (
    LearningTeam,
    MatchError,
    most_likely_actions,
    play_match,
    policy_changes,
)
from soccer.study import StudyConfig, nash_q_team

# Fakes -------------------------------------------------------------------------------------------


class FakeWorld:
    """A random world: each decision lasts 0.5 s and scores with probability ``p``.

    Team A's chance to be the scorer grows with the number of its robots that shoot, so a
    learner has something to learn. Robots drift; a goal puts the ball back at the centre and
    leaves the robots alone. ``resets`` counts the calls of ``reset``.
    """

    def __init__(self, n_states: int = 6, p: float = 0.25) -> None:
        self.n_team_states = n_states
        self.p = p
        self.resets = 0
        self.time = 0.0

    def reset(self, *, rng: np.random.Generator) -> tuple[int, int]:
        self.resets += 1
        self.rng = rng
        self.time = 0.0
        self.robots = rng.uniform(-1.0, 1.0, size=(6, 2))
        self.ball = np.zeros(2)
        return (int(rng.integers(self.n_team_states)), int(rng.integers(self.n_team_states)))

    def step(self, actions: np.ndarray) -> SimpleNamespace:
        rng = self.rng
        self.time += 0.5
        self.robots = self.robots + rng.normal(0.0, 0.01, size=(6, 2))
        self.ball = self.ball + rng.normal(0.0, 0.05, size=2)
        goal = 0
        if rng.random() < self.p:
            share_a = 0.3 + 0.1 * int(np.sum(actions[:3] == 0))
            goal = 1 if rng.random() < share_a else -1
        rewards = np.zeros(6)
        if goal:
            magnitude = 1.0 + 1.0 / (1.0 + np.hypot(*(self.robots - self.ball).T))
            rewards = goal * np.repeat([1.0, -1.0], 3) * magnitude
            self.ball = np.zeros(2)
        states = (int(rng.integers(self.n_team_states)), int(rng.integers(self.n_team_states)))
        return SimpleNamespace(team_states=states, rewards=rewards, goal=goal, time=self.time)


class ShootTeam:
    """A hand-coded team: every robot shoots."""

    def act(self, state: int, world: Any, rng: np.random.Generator) -> np.ndarray:
        return np.zeros(3, dtype=np.int64)

    def observe(self, *args: Any) -> None:
        pass


def fake_world(config: Any) -> FakeWorld:
    return FakeWorld(n_states=6, p=0.25)


def fake_team(config: Any, team: str, n_states: int) -> LearningTeam:
    """The real Nash-Q teams of the study (on the fake world's few states)."""
    return nash_q_team(config, team, n_states)


def fake_handcoded(config: Any, team: str) -> ShootTeam:
    return ShootTeam()


CONFIG = StudyConfig()


def _rngs(seed: int) -> tuple[np.random.Generator, ...]:
    return tuple(np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(3))


# The protocol ------------------------------------------------------------------------------------


@pytest.mark.parametrize("goals", [1, 3, 10])
def test_match_ends_at_exactly_the_goal_count(goals: int) -> None:
    """CASE-MATCH-2: the match ends on the decision of its last goal.

    Property note: proofs_notes/case_study.md.
    """
    for seed in range(5):
        world = FakeWorld(p=0.3)
        seen: list[int] = []

        def record(result: Any, seen: list[int] = seen) -> None:
            seen.append(int(result.goal))

        out = play_match(
            world, fake_team(CONFIG, "A", 6),
            fake_team(CONFIG, "B", 6), rngs=_rngs(seed),  # type: ignore[arg-type]
            goals_per_match=goals, on_decision=record,
        )
        assert out.goals_a + out.goals_b == goals
        assert not out.capped
        assert len(seen) == out.decisions
        assert seen[-1] != 0
        assert sum(abs(g) for g in seen[:-1]) == goals - 1
        assert out.goals_a == seen.count(1) and out.goals_b == seen.count(-1)
        assert out.score_difference == out.goals_a - out.goals_b


def test_match_resets_the_world_once_and_never_after_a_goal() -> None:
    """CASE-MATCH-1: goals do not reset the world.

    Property note: proofs_notes/case_study.md.
    """
    world = FakeWorld(p=0.5)
    rngs = _rngs(1)
    team_a, team_b = fake_team(CONFIG, "A", 6), fake_handcoded(None, "B")
    for k in range(1, 4):
        play_match(world, team_a, team_b, rngs=rngs)  # type: ignore[arg-type]
        assert world.resets == k


def test_time_cap_ends_and_flags_a_goalless_match() -> None:
    """CASE-MATCH-2: the simulated-time guard triggers and is reported.

    Property note: proofs_notes/case_study.md.
    """
    world = FakeWorld(p=0.0)
    out = play_match(
        world, ShootTeam(), ShootTeam(), rngs=_rngs(2), max_match_time=7.2  # type: ignore[arg-type]
    )
    assert out.capped and out.goals_a == out.goals_b == 0
    assert out.sim_time >= 7.2 and out.sim_time - 0.5 < 7.2
    assert out.decisions == math.ceil(7.2 / 0.5)


def test_match_statistics_follow_their_definitions() -> None:
    """CASE-MATCH-3: rewards per robot and visited states of a match.

    Property note: proofs_notes/case_study.md.
    """
    world = FakeWorld(p=0.3)
    rewards: list[np.ndarray] = []
    visited_a = np.zeros(6, dtype=bool)
    team_a = fake_team(CONFIG, "A", 6)
    states: list[int] = []
    original = team_a.act

    def act(state: int, w: Any, rng: np.random.Generator) -> np.ndarray:
        states.append(state)
        return original(state, w, rng)

    team_a.act = act  # type: ignore[method-assign,assignment]
    out = play_match(
        world, team_a, ShootTeam(), rngs=_rngs(3), visited_a=visited_a,  # type: ignore[arg-type]
        on_decision=lambda r: rewards.append(np.asarray(r.rewards)),
    )
    total = np.sum(rewards, axis=0)
    assert out.reward_a == pytest.approx(total[:3].sum() / 3.0, rel=1e-12)
    assert out.reward_b == pytest.approx(total[3:].sum() / 3.0, rel=1e-12)
    assert out.states_visited_a == len(set(states))
    assert set(np.flatnonzero(visited_a).tolist()) == set(states)


def test_learning_persists_across_matches() -> None:
    """CASE-MATCH-4: a team's tables carry over to the next match.

    Property note: proofs_notes/case_study.md.
    """
    world = FakeWorld(p=0.3)
    team_a = fake_team(CONFIG, "A", 6)
    rngs = _rngs(4)
    counts = []
    for _ in range(3):
        play_match(world, team_a, ShootTeam(), rngs=rngs)  # type: ignore[arg-type]
        counts.append(int(team_a.learner.visits.sum()))  # type: ignore[attr-defined]
    assert counts[0] > 0 and counts[0] < counts[1] < counts[2]


def test_greedy_team_does_not_learn() -> None:
    """CASE-MATCH-4: evaluation with greedy policies leaves tables alone.

    Property note: proofs_notes/case_study.md.
    """
    team = fake_team(CONFIG, "A", 6)
    play_match(FakeWorld(p=0.3), team, ShootTeam(), rngs=_rngs(5))  # type: ignore[arg-type]
    before = team.state_dict()
    greedy = LearningTeam(team.learner, greedy=True)
    play_match(FakeWorld(p=0.3), greedy, ShootTeam(), rngs=_rngs(6))  # type: ignore[arg-type]
    after = team.state_dict()
    assert all(np.array_equal(before[k], after[k]) for k in before)


def test_policy_changes_count_known_states_per_robot() -> None:
    """CASE-POLICY-1: changes of most likely actions on known states.

    Property note: proofs_notes/case_study.md.
    """
    rng = np.random.default_rng(7)
    prev = rng.integers(0, 3, size=(50, 3))
    cur = prev.copy()
    flips = [(0, 0), (0, 1), (4, 2), (9, 0), (30, 1)]
    for s, i in flips:
        cur[s, i] = (cur[s, i] + 1) % 3
    known = np.ones(50, dtype=bool)
    known[30] = False
    assert policy_changes(prev, cur, known) == pytest.approx(4 / 3)
    assert policy_changes(prev, prev, known) == 0.0
    with pytest.raises(MatchError, match="same states"):
        policy_changes(prev, cur[:10], known)


def test_most_likely_action_breaks_ties_to_the_lowest_index() -> None:
    """CASE-POLICY-1: uniform rows report action 0, rounding is a tie.

    Property note: proofs_notes/case_study.md.
    """
    p = np.array([[[1 / 3, 1 / 3, 1 / 3], [0.1, 0.45, 0.45], [0.0, 0.0, 1.0]]])
    p2 = p.copy()
    p2[0, 1, 2] += 1e-15
    assert most_likely_actions(p).tolist() == [[0, 1, 2]]
    assert most_likely_actions(p2).tolist() == [[0, 1, 2]]


def test_bad_protocol_arguments_are_refused() -> None:
    with pytest.raises(MatchError, match="goals_per_match"):
        play_match(FakeWorld(), ShootTeam(), ShootTeam(), rngs=_rngs(0), goals_per_match=0)  # type: ignore[arg-type]
    with pytest.raises(MatchError, match="max_match_time"):
        play_match(FakeWorld(), ShootTeam(), ShootTeam(), rngs=_rngs(0), max_match_time=0.0)  # type: ignore[arg-type]


# The real world and the real learners ----------------------------------------------------------


class PlacingScorer:
    """Team A in a real world: before every decision it puts the ball just short of a goal line,
    rolling in, alternately into team B's goal and into team A's own; all robots shoot."""

    def __init__(self) -> None:
        self.k = 0
        self.before: list[dict[str, Any]] = []

    def act(self, state: int, world: Any, rng: np.random.Generator) -> np.ndarray:
        half = world.config.half_length
        side = 1.0 if self.k % 2 == 0 else -1.0
        self.k += 1
        world.place(ball_position=(side * (half - 0.01), 0.0), ball_velocity=(side * 0.5, 0.0))
        self.before.append({
            "robots": world.robot_positions, "touch": world.touch_times, "side": side,
            "ball": world.ball_position,
        })
        return np.zeros(3, dtype=np.int64)

    def observe(self, *args: Any) -> None:
        pass


def test_real_world_match_protocol_and_eq16_rewards() -> None:
    """CASE-MATCH-1, CASE-MATCH-2, CASE-REWARD-1 (proofs_notes/case_study.md) in the real world.

    Every decision is a constructed scoring situation, alternately for team A and team B. The
    match must end after exactly ten goals; after each goal the ball is at the centre at rest
    and the robots are where the goal left them (the next decision starts from there, and no
    robot moved further than its top speed allows); each robot's reward is eq. 16 with the sign
    of its team's goal, computed here from the positions before the decision.
    """
    from soccer.env import SoccerSimulation

    cfg = CONFIG.soccer_config()
    world = SoccerSimulation(cfg)
    scorer = PlacingScorer()
    after: list[dict[str, Any]] = []

    def record(result: Any) -> None:
        snap = world.snapshot()
        after.append({"robots": snap.robot_positions, "ball": snap.ball_position,
                      "ball_v": snap.ball_velocity, "goal": result.goal,
                      "rewards": np.asarray(result.rewards), "steps": result.control_steps})

    out = play_match(world, scorer, ShootTeam(), rngs=_rngs(11), on_decision=record)  # type: ignore[arg-type]
    assert (out.goals_a, out.goals_b, out.decisions) == (5, 5, 10)
    team = np.repeat([1.0, -1.0], 3)
    for k, (pre, post) in enumerate(zip(scorer.before, after, strict=True)):
        assert post["goal"] == pre["side"]
        assert np.allclose(post["ball"], 0.0, atol=1e-12)
        assert np.allclose(post["ball_v"], 0.0, atol=1e-12)
        moved = np.hypot(*(post["robots"] - pre["robots"]).T)
        travel = cfg.robot_max_speed * cfg.control_dt * post["steps"]
        assert np.all(moved <= travel + 1e-6)
        if k + 1 < len(scorer.before):
            assert np.array_equal(scorer.before[k + 1]["robots"], post["robots"])
        # Eq. 16 at the crossing: the ball is on the goal line, each robot within `travel` of
        # where it started; a robot's touch time grows by at most the decision's duration.
        goal_point = np.array([pre["side"] * cfg.half_length, 0.0])
        d = np.hypot(*(pre["robots"] - goal_point).T)
        slack = travel + 0.012
        expect_lo = 1.0 / (d + slack)
        expect_hi = 1.0 / np.maximum(d - slack, cfg.robot_radius + cfg.ball_radius)
        t0 = pre["touch"]
        dt = cfg.control_dt * post["steps"]
        eta_hi = np.where(np.isinf(t0), 0.0, cfg.eta ** (t0 / cfg.touch_unit))
        eta_lo = np.where(np.isinf(t0), 0.0, cfg.eta ** ((t0 + dt) / cfg.touch_unit))
        magnitude = post["rewards"] * team * pre["side"]
        assert np.all(magnitude >= expect_lo + eta_lo - 1e-9), (k, magnitude, expect_lo)
        assert np.all(magnitude <= expect_hi + eta_hi + 1e-9), (k, magnitude, expect_hi)
    assert out.reward_a == pytest.approx(sum(p["rewards"][:3].sum() for p in after) / 3.0)


def test_team_b_plays_uniformly_at_random() -> None:
    """CASE-EXPLORE-1: chi-square test of team B's behaviours.

    Property note: proofs_notes/case_study.md.
    """
    from scipy import stats

    team = nash_q_team(CONFIG, "B", 4)
    rng = np.random.default_rng(2024)
    draws = np.array([team.act(1, None, rng) for _ in range(2700)])
    for i in range(3):
        counts = np.bincount(draws[:, i], minlength=3)
        assert stats.chisquare(counts).pvalue > 1e-3, counts
    joint = np.bincount(np.ravel_multi_index(draws.T, (3, 3, 3)), minlength=27)
    assert stats.chisquare(joint).pvalue > 1e-3, joint


def test_team_a_plays_the_regret_matching_probabilities_of_its_state() -> None:
    """CASE-EXPLORE-2: frequencies match [R]^+ / sum [R]^+ per state.

    Property note: proofs_notes/case_study.md.

    The regrets are recomputed here from the Q tables before each update (eq. 13-14 with
    counterfactuals read from Q), independently of the learner's incremental bookkeeping.
    """
    from scipy import stats

    team = nash_q_team(CONFIG.replace(team_a="friend+regret-matching"), "A", 3)
    rng = np.random.default_rng(5)
    gains = np.zeros((3, 3))
    visits = 0
    for _ in range(40):
        joint = tuple(int(a) for a in rng.integers(0, 3, size=3))
        q = np.array(team.learner.q[:, 0])  # type: ignore[attr-defined]
        visits += 1
        for i in range(3):
            idx = list(joint)
            for b in range(3):
                idx[i] = b
                gains[i, b] += q[(i, *idx)] - q[(i, *joint)]
        team.observe(0, np.array(joint), rng.normal(size=3), int(rng.integers(1, 3)))
    regrets = gains / visits
    positive = np.maximum(regrets, 0.0)
    expected = np.where(positive.sum(1, keepdims=True) > 0,
                        positive / np.maximum(positive.sum(1, keepdims=True), 1e-300), 1 / 3)
    assert np.sum(np.count_nonzero(expected > 0.05, axis=1) >= 2) >= 2  # a non-trivial case
    assert np.allclose(team.learner.behaviour_policy()[:, 0], expected, atol=1e-12)  # type: ignore[attr-defined]
    draws = np.array([team.act(0, None, rng) for _ in range(3000)])
    for i in range(3):
        counts = np.bincount(draws[:, i], minlength=3)
        support = expected[i] > 0
        assert np.all(counts[~support] == 0)
        if support.sum() > 1:
            test = stats.chisquare(counts[support], 3000 * expected[i][support])
            assert test.pvalue > 1e-3, (i, counts, expected[i])


def test_policy_of_visited_states_equals_the_full_policy() -> None:
    """CASE-POLICY-1: evaluating only visited states gives the policy of every state.

    Property note: proofs_notes/case_study.md.
    """
    world = FakeWorld(n_states=40, p=0.3)
    team = fake_team(CONFIG, "A", 40)
    visited = np.zeros(40, dtype=bool)
    for seed in range(3):
        play_match(world, team, ShootTeam(), rngs=_rngs(20 + seed), visited_a=visited)  # type: ignore[arg-type]
    assert 0 < visited.sum() < 40
    full = team.most_likely_actions()
    assert np.array_equal(team.most_likely_actions(visited), full)
    assert len({tuple(r) for r in full[visited]}) > 1


class SwallowingTeam(ShootTeam):
    """Sends itself SIGINT on its ``stop_at``-th decision from inside a callback that native
    code calls through cffi, as the physics engine's are: cffi hands the exception to
    ``sys.unraisablehook`` ("Exception ignored") and returns 0."""

    def __init__(self, stop_at: int) -> None:
        import cffi

        self.stop_at = stop_at
        self.decisions = 0
        self._ffi = cffi.FFI()

        def signal_inside() -> int:
            import os
            import signal
            import time

            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)  # the handler runs here, and cffi drops its exception
            return 1

        self._callback = self._ffi.callback("int(void)", signal_inside)

    def act(self, state: int, world: Any, rng: np.random.Generator) -> np.ndarray:
        self.decisions += 1
        if self.decisions == self.stop_at:
            assert self._callback() == 0  # cffi's value after an exception: it was dropped
        return super().act(state, world, rng)


def test_a_swallowed_interrupt_stops_the_match_at_the_next_decision() -> None:
    """CASE-STOP-1: a signal whose exception native code swallowed is raised again at the start
    of the next decision.

    Property note: proofs_notes/case_study.md.
    """
    from marl.experiment import interrupts

    team = SwallowingTeam(stop_at=5)
    with interrupts.handling(), pytest.raises(interrupts.Interrupted) as stopped:
        play_match(FakeWorld(p=0.0), team, ShootTeam(), rngs=_rngs(0), goals_per_match=1,
                   max_match_time=50.0)
    assert stopped.value.signum == 2 and team.decisions == 5


@settings(max_examples=50)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["normal", "signed-zeros", "mixed-scales"]))
def test_reward_sums_are_numpys_sums_bit_for_bit(seed, kind):
    """The match adds each decision's team rewards in plain floats; the totals are the bits of
    the former ``float(rewards[:3].sum())`` accumulation, signed zeros included."""
    rng = np.random.default_rng(seed)
    draws = []

    class RandomRewards(FakeWorld):
        def step(self, actions: np.ndarray) -> SimpleNamespace:
            result = super().step(actions)
            if kind == "normal":
                rewards = rng.normal(size=6)
            elif kind == "signed-zeros":
                rewards = rng.choice([0.0, -0.0, 1.0, -1.0, 0.1, -1e-300], size=6)
            else:
                rewards = rng.normal(size=6) * 10.0 ** rng.integers(-15, 16, size=6)
            draws.append(rewards)
            return SimpleNamespace(team_states=result.team_states, rewards=rewards,
                                   goal=result.goal, time=result.time)

    world = RandomRewards(p=0.2)
    g = np.random.default_rng(seed)
    out = play_match(world, ShootTeam(), ShootTeam(), rngs=(g, g, g), goals_per_match=3)
    total_a = total_b = 0.0
    for rewards in draws:
        total_a += float(rewards[:3].sum())
        total_b += float(rewards[3:].sum())
    assert math.copysign(1.0, out.reward_a) == math.copysign(1.0, total_a / 3.0)
    assert (out.reward_a, out.reward_b) == (total_a / 3.0, total_b / 3.0)
