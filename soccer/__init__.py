"""Robot soccer: a pymunk simulation of TeamBots-style 3-on-3 SoccerBots, and its case study.

Modules of the world (no module imports another's heavy dependencies at package import):

- :mod:`soccer.config`: :class:`~soccer.config.SoccerConfig`, every constant and setting;
- :mod:`soccer.physics`: the pymunk 7 world of one episode;
- :mod:`soccer.schemas`, :mod:`soccer.behaviours`: motor schemas and the three behaviours;
- :mod:`soccer.perception`: per-robot features and the team states;
- :mod:`soccer.reward`: the reward of the paper's eq. 16;
- :mod:`soccer.snapshot`: what the world reports (a decision's result, a moment's snapshot);
- :mod:`soccer.env`: :class:`~soccer.env.SoccerSimulation`;
- :mod:`soccer.parallel_env`: the PettingZoo ``ParallelEnv`` (the ``pettingzoo`` extra);
- :mod:`soccer.render`: PNG and GIF pictures (matplotlib);
- :mod:`soccer.teams`: hand-coded teams and their sanity table.

The match protocol is :mod:`soccer.match`; the study, :mod:`soccer.study`, is a job of the
experiment engine :mod:`marl.experiment` (settings, running and reporting in
:mod:`soccer.study.config`, :mod:`soccer.study.run`, :mod:`soccer.study.evaluation` and
:mod:`soccer.study.report`).
"""
