"""Worker processes on this machine (a search's trial workers, a run's collector workers):
started by multiprocessing's forkserver, which imports rlpipe once and forks each worker from
that state.

A spawned worker is a new Python that imports torch, tensordict, TorchRL and rlpipe before its
first step: about 5 s of CPU a worker (bench.scaling's local workers, a search's ``tune.jobs``).
The forkserver pays that once per run, and it is not a fork of the run itself: it holds no
threads, no CUDA state, no open env, only rlpipe's imports (``PRELOAD``).
"""

from __future__ import annotations

import multiprocessing

PRELOAD = ["rlpipe.scale.collectors", "rlpipe.scale.tune"]
"""What every worker needs imported: the collectors' env factories and the trial workers (each
imports the algorithms, worlds and TorchRL)."""


def start_method() -> str:
    """The start method local workers get, set as multiprocessing's global one (TorchRL's
    collectors read that): forkserver in place of spawn, which TorchRL sets when it is imported
    (forkserver isolates a worker as spawn does: the worker shares nothing with the run); a fork
    or forkserver the program chose is kept."""
    chosen = multiprocessing.get_start_method(allow_none=True)
    if chosen in (None, "spawn"):
        multiprocessing.set_forkserver_preload(PRELOAD)
        multiprocessing.set_start_method("forkserver", force=True)
        chosen = "forkserver"
    return chosen


def context():
    """A multiprocessing context of ``start_method()``."""
    return multiprocessing.get_context(start_method())
