"""Reading finished runs: `rlpipe report` (``report``, its per-run ``sections``), `rlpipe eval`
(``evaluation``), the drawing functions the notebooks use too (``plots``, ``plots_finite``,
``plots_lander``, ``plots_walker``), a lander run's greedy landings (``landings``), how fast a
walker policy walks (``walking``), the policy a run folder holds (``policies``), runs grouped by
seed (``groups``), a search's report (``tuning``), and the policy taken out of rlpipe:
`rlpipe export` (``export``), `rlpipe record` and `rlpipe play` (``record``).

May import: rlpipe.algos (its registry rebuilds a run's policy), rlpipe.tabular, rlpipe.parts,
rlpipe.scale, rlpipe.run, rlpipe.config, rlpipe.envs.
"""
