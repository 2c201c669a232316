"""Scale-out on existing engines: the Collector of a run, in the learner's process or spread over
local processes and Ray actors, with the learner's weights pushed to them (``collectors``),
sweeps (``sweep``: one normal run per job; ``ray_sweep``: the jobs as Ray tasks), and
hyperparameter searches on Optuna (``tune``, ``tune_trials``, ``tune_results``: one normal run
per trial). The training itself is handed in by the caller (the command line passes
``rlpipe.algos.registry.train_run``).

May import: rlpipe.run, rlpipe.config, rlpipe.envs.
"""
