"""A run's machinery, shared by every algorithm family: the session (run folder, tracker,
checkpoints, timing, signals; ``session.train`` runs an ``Algorithm``), the bookkeeping between
two collected batches (evaluate, log, checkpoint, stop), the run folder's contract (``folder``
writes it, ``reading`` reads it), atomic file I/O, checkpoints, tracking (metrics.csv, W&B),
seeding, the worlds a run builds (``worlds.ENVS``: env.name -> factory), greedy evaluation,
videos, statistics with their intervals, and the lines a run ends with.

May import: rlpipe.config, rlpipe.envs. Nothing here knows an algorithm.
"""
