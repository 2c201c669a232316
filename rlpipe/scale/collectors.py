"""Collection: the Collector of a run, in the learner's process or spread over processes and Ray
actors (``collector.workers``, ``collector.backend``), and the learner's weights pushed to them.

With workers=1 and backend local, ``collector`` builds one Collector in the learner's process.
Otherwise ``remote_collector`` has TorchRL build it: ``Collector(...,
num_collectors=K, sync=...)`` dispatches to ``MultiSyncCollector`` / ``MultiAsyncCollector``
(backend local, K processes) or to ``RayCollector`` (backend ray, K Ray actors). Each worker
steps its own batched env (``env.num_envs`` worlds on stream (seed, "train", i), run.seeding)
with its own copy of the policy, which the learner's steps reach only when ``WeightSync``
pushes them (every ``collector.sync_every_batches`` batches).

The copy matters. For local processes TorchRL 0.15's default weight scheme shares the learner's
own parameters with the workers (``SharedMemWeightSyncScheme(atomic=False)``): every optimizer
step would reach them mid-rollout, whatever the sync interval, and a forward pass could read two
versions at once. ``atomic=True`` (0.16's default) keeps a private copy in each worker that only
a push replaces; tests/test_scaling.py shows an unpushed change does not leak. ``sync=True``
makes a push wait for every worker's acknowledgement: after it, no worker starts a rollout on
the old weights. Ray actors hold
a pickled copy anyway (``RayWeightSyncScheme`` pushes through the object store).
"""

from __future__ import annotations

import importlib.util
import math
import os

import torch
from torch import nn
from torchrl.collectors import BaseCollector, Collector
from torchrl.envs import EnvBase
from torchrl.weight_update import SharedMemWeightSyncScheme

from rlpipe.config import RlpipeError
from rlpipe.run.worlds import training_env
from rlpipe.scale import processes

LOCAL_RAY_OBJECT_STORE = 256 * 2**20
"""Object store of a Ray instance started for a run or a sweep: batches of a few thousand
frames and a policy of ~20k parameters need little; Ray's default takes 30% of the memory."""
RAY_ACTOR_RESOURCES = {"num_cpus": 1, "num_gpus": 0}
"""Each remote collector reserves one CPU (TorchRL's default also asks for 0.2 GPU, which a
CPU-only cluster never grants: the actors would wait for ever)."""
LOOPBACK = "127.0.0.1"
INSTALL_RAY = "pip install 'rlpipe[distributed]'"


def ray_installed() -> bool:
    return importlib.util.find_spec("ray") is not None


def require_ray(key: str) -> None:
    """One line (exit 2) when a ray backend is asked for and Ray is not installed."""
    if not ray_installed():
        raise RlpipeError(
            f"{key}='ray' needs Ray, which is not installed; allowed: local, or install the "
            f"extra ({INSTALL_RAY})"
        )


def ray_init_config(address: str | None, min_cpus: int = 1) -> dict:
    """``ray.init`` arguments: join ``address`` (or $RAY_ADDRESS); else a local instance on the
    loopback address with this machine's CPUs (at least ``min_cpus``), no dashboard and a small
    object store."""
    address = address or os.environ.get("RAY_ADDRESS")
    if address:
        return {"address": address, "log_to_driver": False}
    return {
        "num_cpus": max(os.cpu_count() or 1, min_cpus),
        "_node_ip_address": LOOPBACK,  # a one-machine instance: no traffic off this machine
        "include_dashboard": False,
        "object_store_memory": LOCAL_RAY_OBJECT_STORE,
        "log_to_driver": False,
    }


class WorkerEnv:
    """The training env of worker ``worker``, built inside it (a picklable env factory): stream
    (seed, "train", worker), or a fresh one after the run's ``resumes``-th resume."""

    def __init__(self, cfg, worker: int, resumes: int):
        self.cfg, self.worker, self.resumes = cfg, worker, resumes

    def __call__(self):
        return training_env(self.cfg, self.worker, self.resumes)


def remote_collector(
    cfg, policy: nn.Module, total_frames: int, init_random_frames: int, resumes: int
):
    """K workers' collector (local processes or Ray actors) for ``total_frames`` more frames,
    started with the learner's current weights."""
    c = cfg.collector
    envs = [WorkerEnv(cfg, k, resumes) for k in range(c.workers)]
    common = {
        "frames_per_batch": c.frames_per_batch,
        "total_frames": total_frames,
        "num_collectors": c.workers,
        "sync": c.sync,
    }
    if c.backend == "ray":
        # RayCollector gives each worker init_random_frames / K itself.
        built = Collector(
            envs,
            policy,
            backend="ray",
            init_random_frames=init_random_frames,
            backend_options={
                "ray_init_config": ray_init_config(c.ray_address, c.workers),
                "remote_configs": dict(RAY_ACTOR_RESOURCES),
                "collector_kwargs": {"auto_register_policy_transforms": False},
            },
            **common,
        )
    else:
        processes.start_method()  # forkserver: the workers do not import rlpipe each
        # Each local worker counts its own random frames: give it its share of the total.
        built = Collector(
            envs,
            policy,
            init_random_frames=math.ceil(init_random_frames / c.workers),
            weight_sync_schemes={"policy": SharedMemWeightSyncScheme(atomic=True, sync=True)},
            cat_results=0 if c.sync else None,  # sync: [K * num_envs, time], rows stay put
            auto_register_policy_transforms=False,
            **common,
        )
    built.update_policy_weights_(policy)
    return built


class WeightSync:
    """Pushes the learner's policy weights (epsilon included: it is a buffer of the policy) to
    the collector's workers after every ``collector.sync_every_batches`` batches. A collector in
    the learner's process steps the learner's own policy: nothing to push."""

    def __init__(self, collector_cfg, collector: BaseCollector, policy: nn.Module):
        self.every = collector_cfg.sync_every_batches if collector_cfg.remote else None
        self.collector, self.policy = collector, policy
        self.batches = 0
        self.pushes = 0

    def after_batch(self) -> None:
        if self.every is None:
            return
        self.batches += 1
        if self.batches % self.every == 0:
            self.collector.update_policy_weights_(self.policy)
            self.pushes += 1


IN_PROCESS_COLLECTOR_OPTIONS = {"track_traj_ids": False}
"""Options of the Collector in the learner's process: no ("collector", "traj_ids") (nothing in
rlpipe splits or samples by trajectory, and updating them costs a pass over the batch's done
flags every step; bench.bench_lander_env measures the Collector with these options)."""


def collector(
    cfg, env: EnvBase, policy: nn.Module, progress, device: torch.device | None = None
) -> BaseCollector:
    """A Collector for the frames still to collect (``progress.frames``, a run.progress.Progress:
    a resumed run
    continues the count): in this process on ``env`` (collector.workers=1, backend local), else
    on K workers' own envs (remote_collector: local processes or Ray actors). ``device``: where
    the policy runs and the batches are stored, the env stepping on the CPU (in process only)."""
    c, start_frames = cfg.collector, progress.frames
    remaining = max(c.total_frames - start_frames, c.frames_per_batch)
    init_random_frames = max(c.init_random_frames - start_frames, 0)
    if c.remote:
        resumes = progress.resumes
        return remote_collector(cfg, policy, remaining, init_random_frames, resumes)
    devices = {}
    if device is not None and device.type != "cpu":
        devices = {"policy_device": device, "env_device": "cpu", "storing_device": device}
    return Collector(
        env,
        policy,
        frames_per_batch=c.frames_per_batch,
        total_frames=remaining,
        init_random_frames=init_random_frames,
        auto_register_policy_transforms=False,
        **devices,
        **IN_PROCESS_COLLECTOR_OPTIONS,
    )
