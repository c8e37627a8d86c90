"""The soccer case study: by default, Nash-Q with regret matching against Nash-Q with random
actions.

Two teams of three robots play ``matches`` ten-goal matches (:mod:`soccer.match`). Each team is a
3-player Markov game over its own team state and the three behaviours. Each team is a spec of
:mod:`soccer.teamspec`: a learner (a value operator, plain Q or none) with an action-selection
rule, or a hand-coded team. The default is the paper's pair: both learn with the same Nash-Q
(the welfare-maximising equilibrium of each 3 x 3 x 3 stage game gives the next-state values);
team A picks actions by regret matching per state, team B uniformly at random. What they learn
carries over from match to match. Every ``eval_every`` matches the learning teams can be frozen
and measured against fixed opponents (the learning curves, ``curves.csv``); after learning, the
learned greedy policies are evaluated against each other and against the hand-coded teams of
:mod:`soccer.teams`.

The study is a job of the experiment engine (:mod:`marl.experiment`), one task per seed, in
four modules: :mod:`~soccer.study.config` (the settings and the components),
:mod:`~soccer.study.run` (the seeds' matches, checkpoints and resume),
:mod:`~soccer.study.evaluation` (the learning-curve points and the final evaluation) and
:mod:`~soccer.study.report` (the tables, the summary and the figures).

The run folder of :func:`run_study`:

==========================  ======================================================================
``run.json``                the job: every :class:`StudyConfig` setting, the task keys, the
                            software versions (the engine's run record; ``--resume`` reads it)
``seed-<s>/checkpoint.npz`` learned tables, regrets, generator states and rows after the last match
``seed-<s>/matches.csv``    that seed's rows so far (rewritten atomically after every match)
``seed-<s>/result.json``    the seed's learning and evaluation rows, once it has finished
``seed-<s>/error.txt``      the traceback of a seed that failed (resume retries it)
``.started/``               which seeds were started (so a deleted seed folder is noticed)
``matches.csv``             every seed's rows (one per match, see :data:`ROW_FIELDS`)
``evaluation.csv``          the evaluation matches after learning
``summary.json``            configuration, seeds, versions, per-seed totals, the significance test
                            of team A's advantage over the last matches, capped matches
``score_difference.png``    D per match (mean and 95 % band over seeds); the paper's Fig. 6
``average_reward.png``      average reward per robot of both teams; the paper's Fig. 7
``policy_changes.png``      policy changes of team A; the paper's Fig. 8
==========================  ======================================================================

Resuming continues from the checkpoints and gives exactly the rows and tables of an
uninterrupted run (CASE-RESUME-1, ``proofs_notes/case_study.md``).

Examples
--------
>>> cfg = StudyConfig(matches=5, seeds=(0, 3), eval_matches=1)
>>> [(t.key, t.units) for t in study_tasks(cfg, default_components())]
[('seed-0', 12), ('seed-3', 12)]
>>> cfg = StudyConfig(matches=4, eval_every=2, curve_matches=3, eval_matches=0)
>>> study_tasks(cfg, default_components())[0].units  # 4 + 2 points x 2 teams x 2 x 2 x 3
52
"""

from soccer.checkpoint import CheckpointError
from soccer.study.config import (
    ALPHA_SCHEDULES,
    EVAL_OPPONENTS,
    Components,
    StudyConfig,
    StudyError,
    StudyInterrupted,
    check_components,
    default_components,
    evaluation_matches,
    handcoded_team,
    learning_rate,
    nash_q_team,
    pairings,
    study_team,
    team_specs,
)
from soccer.study.report import (
    CURVE_FIELDS,
    EVAL_FIELDS,
    FIGURES,
    ROW_FIELDS,
    csv_text,
    plot_study,
    significance,
    write_outputs,
)
from soccer.study.run import (
    SeedResult,
    curve_point,
    curve_units,
    load_run_config,
    run_seed,
    run_study,
    seed_task,
    study_tasks,
)

__all__ = [
    "ALPHA_SCHEDULES",
    "CURVE_FIELDS",
    "EVAL_FIELDS",
    "EVAL_OPPONENTS",
    "FIGURES",
    "ROW_FIELDS",
    "CheckpointError",
    "Components",
    "SeedResult",
    "StudyConfig",
    "StudyError",
    "StudyInterrupted",
    "check_components",
    "csv_text",
    "curve_point",
    "curve_units",
    "default_components",
    "evaluation_matches",
    "handcoded_team",
    "learning_rate",
    "load_run_config",
    "nash_q_team",
    "pairings",
    "plot_study",
    "run_seed",
    "run_study",
    "seed_task",
    "significance",
    "study_team",
    "study_tasks",
    "team_specs",
    "write_outputs",
]
