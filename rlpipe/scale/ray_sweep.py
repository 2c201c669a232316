"""A sweep's jobs as Ray tasks (``rlpipe train -m ... sweep.backend=ray``): each job a normal
rlpipe run in a Ray worker process, writing its own run folder; as many at once as the cluster
has CPUs for (``sweep.cpus_per_job`` each). Ray's own scheduler is the queue: nothing here
retries or reorders (a failed job is reported and the others go on)."""

from __future__ import annotations

from collections.abc import Callable

from rlpipe.config import Composed, RlpipeError, compose_run

from .collectors import ray_init_config


def train_job(overrides: list[str], train: Callable[[Composed], int]) -> int:
    """One sweep job, inside a Ray worker: the run's exit code (2 and the error's line for an
    error the user can act on, as the CLI gives)."""
    try:
        return train(compose_run(overrides))
    except RlpipeError as err:
        print(f"rlpipe: error: {err}", flush=True)
        return getattr(err, "exit_code", 2)


def run_jobs(
    runs: list[list[str]], options, labels: list[str], train: Callable[[Composed], int]
) -> list[int]:
    """Run every job (``labels``: what each one sweeps) as a Ray task; the exit codes in job
    order. Joins ``sweep.ray_address``
    (or $RAY_ADDRESS), else starts a local Ray instance and stops it at the end; a Ray already
    started in this process is used as it is."""
    import ray

    started = not ray.is_initialized()
    if started:
        ray.init(**ray_init_config(options.ray_address))
    try:
        task = ray.remote(num_cpus=options.cpus_per_job, max_retries=0)(train_job)
        pending = {task.remote(run, train): i for i, run in enumerate(runs)}
        codes = [1] * len(runs)
        while pending:
            (ready,), _ = ray.wait(list(pending))
            i = pending.pop(ready)
            try:
                codes[i] = ray.get(ready)
            except ray.exceptions.RayError as err:
                print(f"[sweep] job {i} failed: {str(err).strip().splitlines()[-1]}", flush=True)
            done = len(runs) - len(pending)
            print(f"[sweep {done}/{len(runs)}] job {i} exit {codes[i]}: {labels[i]}", flush=True)
        return codes
    finally:
        if started:
            ray.shutdown()
