"""Config schemas: one dataclass per config group option, every field documented and checked.

Hydra checks the YAML files in ``configs/`` and every command-line override against these types
(unknown keys and wrong types are refused); ``validate`` then checks the ranges.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from omegaconf import MISSING

from .base import ConfigError, Schema, between, each, ge, gt, one_of, opt, optional

OBSERVATIONS = ("index", "one_hot")


# ---------------------------------------------------------------- environments
@dataclass
class FiniteEnvConfig(Schema):
    """A finite world (Mars rover, grid world, Cartoon Walker) as a batched TorchRL env."""

    name: str = opt(MISSING, one_of("mars_rover", "grid_world", "cartoon_walker"))
    """Which world (registry key in rlpipe.run.worlds.ENVS)."""
    num_envs: int = opt(1, ge(1))
    """Worlds stepped together in one batched env."""
    observation: str = opt("one_hot", one_of(*OBSERVATIONS))
    """State encoding: the state's index, or a one-hot vector."""
    max_steps: int = opt(100, ge(1))
    """Time limit of an episode (truncation)."""
    start: Any = None
    """Start state: an index (as the texts number it, see the world), or null for the default."""
    misstep_prob: float = opt(0.0, between(0.0, 1.0))
    """Mars rover only: probability that the rover moves the other way (the lecture uses 0.1)."""


@dataclass
class LanderEnvConfig(Schema):
    """The MuJoCo lunar lander (rlpipe.envs.LanderEnv)."""

    name: str = opt("lander", one_of("lander"))
    """Registry key in rlpipe.run.worlds.ENVS."""
    task: str = opt("land", one_of("land", "direct_landing", "stable_control"))
    """Which task: Gymnasium's landing, or the paper's direct landing / stable control."""
    num_envs: int = opt(16, ge(1))
    """Landers stepped together in one call into MuJoCo."""
    continuous: bool = False
    """Continuous throttle (Box(-1, 1, (2,))) instead of discrete engine actions."""
    max_steps: int | None = opt(None, optional(ge(1)))
    """Time limit of an episode in control steps; null: the task's default."""
    options: dict[str, Any] = opt(factory=dict)
    """Further task options passed to LanderEnv (gravity, enable_wind, wind_power, ...)."""


@dataclass
class WalkerEnvConfig(Schema):
    """The MuJoCo walker (rlpipe.envs.WalkerEnv): the lecture's Cartoon Walker as physics."""

    name: str = opt("walker", one_of("walker"))
    """Registry key in rlpipe.run.worlds.ENVS."""
    num_envs: int = opt(16, ge(1))
    """Walkers stepped together in one call into MuJoCo."""
    continuous: bool = False
    """The four joint targets (Box(-1, 1, (4,))) instead of the lecture's four leg toggles."""
    observation: str = opt("joints", one_of("index", "joints"))
    """What the policy sees: the legs' 16-state index (int64, the lecture's single input) or
    19 floats of joint angles, velocities, targets and foot contacts."""
    max_steps: int | None = opt(None, optional(ge(1)))
    """Time limit of an episode in actions (0.5 s each), kept by the env itself; null: its
    100."""
    model_frames: int = opt(12_800, ge(1))
    """Frames of uniformly random actions (over num_envs walkers) from which the 16-state
    model is estimated (envs.walker.abstraction.estimate_finite_mdp): what dynamic programming
    solves on the walker, and REINFORCE's policy-iteration reference (eval.goal_fraction)."""
    options: dict[str, Any] = opt(factory=dict)
    """Further options passed to WalkerEnv: start_state, vary_physics, num_threads."""


@dataclass
class GymEnvConfig(Schema):
    """Any Gymnasium env through TorchRL's GymEnv (e.g. LunarLander-v3, CartPole-v1)."""

    name: str = opt("gym", one_of("gym"))
    """Registry key in rlpipe.run.worlds.ENVS."""
    id: str = MISSING
    """The Gymnasium id, e.g. LunarLander-v3."""
    num_envs: int = opt(1, ge(1))
    """Copies stepped together (a Gymnasium vector env when > 1)."""
    max_steps: int | None = opt(None, optional(ge(1)))
    """Time limit in steps; null: the env's registered limit."""
    time_limit_terminates: bool = False
    """The time limit ends an episode as a termination, with no bootstrap past it (gym before
    0.26 reported it as done, and the lecture lab learnt so); false: a truncation, bootstrapped
    from the last observation (the correct target)."""
    kwargs: dict[str, Any] = opt(factory=dict)
    """Keyword arguments passed to gymnasium.make."""


# ---------------------------------------------------------------- algorithms
@dataclass
class DPConfig(Schema):
    """Dynamic programming on the world's own model (P, R, terminal)."""

    name: str = opt(
        MISSING,
        one_of("value_iteration", "q_value_iteration", "policy_iteration", "policy_evaluation"),
    )
    """Which solver (registry key in rlpipe.algos.registry.ALGOS)."""
    gamma: float = opt(0.9, between(0.0, 1.0, low_open=True))
    """Discount factor."""
    tol: float = opt(1e-10, gt(0.0))
    """Stop when the largest value change of a sweep is below this."""
    max_iterations: int = opt(100_000, ge(1))
    """Upper bound on sweeps."""
    policy: str = opt("random", one_of("random", "optimal"))
    """policy_evaluation only: evaluate the uniform random policy or the optimal one."""
    method: str = opt("sweep", one_of("sweep", "exact"))
    """policy_evaluation only: iterative sweeps or the exact linear solve."""


@dataclass
class TabularConfig(Schema):
    """Model-free tabular learners that act only through the env interface."""

    name: str = opt(MISSING, one_of("q_learning", "sarsa", "sarsa_lambda", "mc_control", "td0"))
    """Which learner (registry key in rlpipe.algos.registry.ALGOS)."""
    gamma: float = opt(0.9, between(0.0, 1.0, low_open=True))
    """Discount factor."""
    lr: float = opt(0.1, between(0.0, 1.0, low_open=True))
    """Step size alpha: lr / n(s, a)^lr_exponent after n visits of (s, a)."""
    lr_exponent: float = opt(0.0, between(0.0, 1.0))
    """0: a constant step size; 0.5..1: a decaying one (needed in stochastic worlds; with lr = 1
    and exponent 1, Monte Carlo averages its returns)."""
    epsilon_start: float = opt(1.0, between(0.0, 1.0))
    """Exploration rate at the start (epsilon-greedy / epsilon-soft)."""
    epsilon_end: float = opt(0.05, between(0.0, 1.0))
    """Exploration rate after epsilon_decay_frames."""
    epsilon_decay_frames: int = opt(20_000, ge(1))
    """Frames over which epsilon falls linearly from start to end."""
    lambda_: float = opt(0.9, between(0.0, 1.0))
    """sarsa_lambda only: trace decay lambda."""
    trace: str = opt("accumulating", one_of("accumulating", "replacing"))
    """sarsa_lambda only: eligibility trace kind."""
    policy: str = opt("random", one_of("random", "optimal"))
    """td0 only: the policy whose values TD(0) predicts."""


@dataclass
class DQNConfig(Schema):
    """Deep Q-learning from TorchRL parts."""

    name: str = opt("dqn", one_of("dqn"))
    """Registry key in rlpipe.algos.registry.ALGOS."""
    hidden: list[int] = opt(factory=lambda: [256, 256], check=each(ge(1), nonempty=True))
    """Hidden layer widths of the Q-network MLP."""
    activation: str = opt("relu", one_of("relu", "tanh", "elu", "sigmoid"))
    """Activation between the hidden layers."""
    dueling: bool = False
    """Dueling head: V(s) + A(s, a) - mean A."""
    init: str = opt("torch", one_of("torch", "keras"))
    """Initial weights of the Q-network's layers: PyTorch's (weights and biases uniform within
    1/sqrt(fan_in)) or Keras' (Glorot-uniform weights, zero biases: the lecture lab's)."""
    gamma: float = opt(0.99, between(0.0, 1.0, low_open=True))
    """Discount factor."""
    loss: str = opt("huber", one_of("huber", "l2"))
    """TD-error loss."""
    double_dqn: bool = True
    """Double DQN: the online network picks the next action, the target network values it."""
    optimizer: str = opt("adam", one_of("adam", "adamw", "adadelta"))
    """Optimizer."""
    lr: float = opt(6.3e-4, gt(0.0))
    """Learning rate."""
    lr_end: float | None = opt(None, optional(gt(0.0)))
    """Learning rate at collector.total_frames, reached linearly from lr; null: constant lr."""
    weight_decay: float = opt(0.0, ge(0.0))
    """Weight decay (adamw, adadelta)."""
    adam_eps: float = opt(1e-8, gt(0.0))
    """Adam's and AdamW's epsilon (PyTorch's default; Keras': 1e-7)."""
    max_grad_norm: float | None = opt(10.0, optional(gt(0.0)))
    """Clip the gradient norm to this before each step; null: no clipping."""
    batch_size: int = opt(128, ge(1))
    """Mini-batch size of each update."""
    updates_per_batch: float = opt(1.0, gt(0.0))
    """Gradient updates per collected batch (fractions accumulate across batches)."""
    buffer_size: int = opt(50_000, ge(1))
    """Replay buffer capacity (the most recent transitions)."""
    prioritized: bool = False
    """Prioritized replay (TensorDictPrioritizedReplayBuffer) instead of uniform."""
    alpha: float = opt(0.6, ge(0.0))
    """Prioritized replay: priority exponent."""
    beta_start: float = opt(0.4, between(0.0, 1.0))
    """Prioritized replay: importance-weight exponent at the start, annealed to 1."""
    n_step: int = opt(1, ge(1))
    """n-step returns (1: the one-step Bellman target)."""
    target_update: str = opt("soft", one_of("soft", "hard"))
    """Target network update: soft (Polyak, tau) or hard (a copy every hard_update_period)."""
    tau: float = opt(0.01, between(0.0, 1.0, low_open=True))
    """Soft update: W_target = tau W + (1 - tau) W_target (the lecture: 0.01)."""
    hard_update_period: int = opt(250, ge(1))
    """Hard update: updates between copies."""
    epsilon_schedule: str = opt("linear", one_of("linear", "episode"))
    """Epsilon annealed linearly over frames, or multiplied by epsilon_decay each episode."""
    epsilon_start: float = opt(1.0, between(0.0, 1.0))
    """Exploration rate at the start."""
    epsilon_end: float = opt(0.01, between(0.0, 1.0))
    """Exploration rate at the end."""
    epsilon_anneal_frames: int = opt(50_000, ge(1))
    """Linear schedule: frames from start to end."""
    epsilon_decay: float = opt(0.995, between(0.0, 1.0, low_open=True))
    """Episode schedule: factor per finished episode."""
    train_on: str = opt("replay", one_of("replay", "episode_end"))
    """replay: mini-batches sampled from the replay buffer after every collected batch;
    episode_end: the paper's scheme, each finished episode's transitions are trained on once,
    newest first (popped from a stack), in mini-batches of batch_size, then dropped."""
    on_nonfinite: str = opt("stop", one_of("stop", "skip"))
    """A NaN or infinite loss or gradient: stop the run (the last checkpoint stays good) or skip
    the batch (counted in train/skipped_batches)."""
    compile: bool = False
    """torch.compile the loss (about 2.5x faster updates on this CPU; ~30 s to compile)."""

    def _cross_checks(self, prefix: str) -> None:
        if self.buffer_size < self.batch_size:
            raise ConfigError(
                f"{prefix}buffer_size",
                self.buffer_size,
                f"a capacity >= {prefix}batch_size ({self.batch_size})",
                "is too small",
            )


@dataclass
class PQNConfig(Schema):
    """Parallel Q-learning (Gallici et al. 2025): no replay buffer, no target network; Q(lambda)
    targets over each rollout of many worlds, then epochs of mini-batches on it."""

    name: str = opt("pqn", one_of("pqn"))
    """Registry key in rlpipe.algos.registry.ALGOS."""
    hidden: list[int] = opt(factory=lambda: [128, 128], check=each(ge(1), nonempty=True))
    """Hidden layer widths of the Q-network MLP."""
    activation: str = opt("relu", one_of("relu", "tanh", "elu", "sigmoid"))
    """Activation after each hidden layer (after its LayerNorm)."""
    layer_norm: bool = True
    """LayerNorm after each hidden layer's linear map (what lets PQN drop the target network)."""
    gamma: float = opt(0.99, between(0.0, 1.0, low_open=True))
    """Discount factor."""
    q_lambda: float = opt(0.65, between(0.0, 1.0))
    """lambda of the Q(lambda) target: 0 the one-step max target, 1 the rollout's discounted
    return bootstrapped with max_a Q at its end (and at time limits)."""
    optimizer: str = opt("radam", one_of("radam", "adam"))
    """Optimizer: RAdam (the paper's) or Adam."""
    lr: float = opt(2.5e-4, gt(0.0))
    """Learning rate at the start."""
    lr_end: float | None = opt(0.0, optional(ge(0.0)))
    """Learning rate at collector.total_frames, reached linearly from lr; null: constant lr."""
    max_grad_norm: float | None = opt(10.0, optional(gt(0.0)))
    """Clip the gradient norm to this before each step; null: no clipping."""
    epochs: int = opt(2, ge(1))
    """Passes over each collected rollout."""
    minibatch_size: int = opt(1024, ge(1))
    """Transitions per gradient step (a rollout of collector.frames_per_batch frames gives
    frames_per_batch // minibatch_size steps per epoch)."""
    epsilon_start: float = opt(1.0, between(0.0, 1.0))
    """Exploration rate at the start."""
    epsilon_end: float = opt(0.05, between(0.0, 1.0))
    """Exploration rate after epsilon_anneal_frames."""
    epsilon_anneal_frames: int = opt(100_000, ge(1))
    """Frames over which epsilon falls linearly from epsilon_start to epsilon_end."""
    epsilon_per_world: bool = False
    """Each world its own exploration rate: world i of N acts with epsilon ** (1 + 7 i / (N - 1))
    (Ape-X's spread, Horgan et al. 2018), so some worlds explore at epsilon while others play
    almost greedily; false: one epsilon for all."""
    policy_average: float | None = opt(None, optional(between(0.0, 1.0, high_open=True)))
    """Decay of an exponential moving average of the Q-network's weights, updated after every
    gradient step: the greedy policy that is validated, confirmed, tested and delivered is the
    averaged network (the worlds still collect with the online one). null: the online network."""
    on_nonfinite: str = opt("stop", one_of("stop", "skip"))
    """A NaN or infinite loss or gradient: stop the run (the last checkpoint stays good) or skip
    the mini-batch (counted in train/skipped_batches)."""

    def _cross_checks(self, prefix: str) -> None:
        if self.epsilon_end > self.epsilon_start:
            raise ConfigError(
                f"{prefix}epsilon_end",
                self.epsilon_end,
                f"at most {prefix}epsilon_start ({self.epsilon_start})",
                "is too large",
            )


@dataclass
class ReinforceConfig(Schema):
    """REINFORCE, the lecture's policy gradient: a softmax policy trained on whole episodes."""

    name: str = opt("reinforce", one_of("reinforce"))
    """Registry key in rlpipe.algos.registry.ALGOS."""
    hidden: list[int] = opt(factory=lambda: [16], check=each(ge(1), nonempty=True))
    """Hidden layer widths of the policy MLP (and of the baseline's; the lecture: "not too many
    hidden neurons")."""
    activation: str = opt("tanh", one_of("relu", "tanh", "elu", "sigmoid"))
    """Activation between the hidden layers."""
    gamma: float = opt(0.99, between(0.0, 1.0, low_open=True))
    """Discount factor of the reward-to-go G_t."""
    lr: float = opt(1e-2, gt(0.0))
    """Adam learning rate (policy and baseline)."""
    episodes_per_update: int = opt(10, ge(1))
    """Whole episodes in each gradient step (the lecture lab plays 10 between updates)."""
    normalize: bool = True
    """Standardize the advantages G_t - b(s_t) over each update's episodes (mean 0, std 1)."""
    baseline: bool = False
    """Subtract a learned state value b(s_t) = V(s_t) from G_t (a value network fitted to G_t);
    false: b = 0."""
    critic_coeff: float = opt(0.5, ge(0.0))
    """Weight of the baseline's loss (smooth L1 to G_t) in the total loss; read with baseline."""
    entropy_coeff: float = opt(0.0, ge(0.0))
    """Entropy bonus: the loss subtracts this times the policy's mean entropy."""
    entropy_coeff_end: float | None = opt(None, optional(ge(0.0)))
    """The entropy bonus falls linearly from entropy_coeff to this over collector.total_frames
    (an update after f frames weighs it entropy_coeff + (f / total_frames) (entropy_coeff_end -
    entropy_coeff)), so that the policy can sharpen as it learns; null: constant."""
    max_grad_norm: float | None = opt(None, optional(gt(0.0)))
    """Clip the gradient norm to this before each step; null: no clipping."""
    on_nonfinite: str = opt("stop", one_of("stop", "skip"))
    """A NaN or infinite loss or gradient: stop the run (the last checkpoint stays good) or skip
    the update (counted in train/skipped_batches)."""


@dataclass
class ActorCriticConfig(Schema):
    """Actor-critic with GAE: A2C (one step per batch) or PPO (clipped, epochs of mini-batches)."""

    name: str = opt("ppo", one_of("a2c", "ppo"))
    """Which loss (key in rlpipe.algos.registry.ALGOS): TorchRL's A2CLoss or ClipPPOLoss."""
    hidden: list[int] = opt(factory=lambda: [64, 64], check=each(ge(1), nonempty=True))
    """Hidden layer widths of the policy MLP and of the (separate) value MLP."""
    activation: str = opt("tanh", one_of("relu", "tanh", "elu", "sigmoid"))
    """Activation between the hidden layers."""
    gamma: float = opt(0.99, between(0.0, 1.0, low_open=True))
    """Discount factor."""
    gae_lambda: float = opt(0.95, between(0.0, 1.0))
    """GAE's lambda: 0 the one-step TD advantage, 1 the Monte Carlo return minus V."""
    lr: float = opt(3e-4, gt(0.0))
    """Adam learning rate."""
    anneal_lr: bool = False
    """Decay the learning rate linearly to 0 over collector.total_frames (the batch collected
    after b batches trains at lr (1 - b frames_per_batch / total_frames), as CleanRL's PPO)."""
    max_grad_norm: float | None = opt(0.5, optional(gt(0.0)))
    """Clip the gradient norm to this before each step; null: no clipping."""
    on_nonfinite: str = opt("stop", one_of("stop", "skip"))
    """A NaN or infinite loss or gradient: stop the run (the last checkpoint stays good) or skip
    the update (counted in train/skipped_batches)."""
    normalize_advantage: bool = True
    """Standardize the advantages of each batch (A2C) or mini-batch (PPO)."""
    entropy_coeff: float = opt(0.01, ge(0.0))
    """Weight of the entropy bonus."""
    critic_coeff: float = opt(0.5, ge(0.0))
    """Weight of the value loss."""
    critic_loss: str = opt("l2", one_of("l2", "smooth_l1"))
    """Value loss: squared error or smooth L1 (Huber) to the GAE value target."""
    init_log_std: float = opt(0.0, between(-5.0, 2.0))
    """Continuous actions only: the initial log standard deviation of the Gaussian policy (a
    state-independent parameter, squashed by tanh into the action bounds)."""
    epochs: int = opt(10, ge(1))
    """ppo only: passes over each collected batch."""
    minibatch_size: int = opt(64, ge(1))
    """ppo only: transitions per gradient step."""
    clip_epsilon: float = opt(0.2, between(0.0, 1.0, low_open=True))
    """ppo only: the probability ratio is clipped to [1 - eps, 1 + eps]."""


# ---------------------------------------------------------------- run-wide groups
@dataclass
class CollectorConfig(Schema):
    """How frames are collected (TorchRL collectors) and how many."""

    total_frames: int = opt(100_000, ge(1))
    """Environment frames to collect in the whole run (the step axis of every metric)."""
    frames_per_batch: int = opt(128, ge(1))
    """Frames per collected batch (across all envs of the batch)."""
    init_random_frames: int = opt(0, ge(0))
    """Frames collected with uniformly random actions before learning starts."""
    workers: int = opt(1, ge(1))
    """Collection processes (or Ray actors), each stepping its own batched env of env.num_envs
    worlds on its own seed stream (SeedSequence(seed, "train", i)); 1: one Collector inside the
    learner's process (deterministic for a seed). DQN only."""
    sync: bool = True
    """workers > 1: true, each batch holds frames_per_batch / workers frames of every worker
    (TorchRL's MultiSyncCollector); false, each batch is one worker's frames_per_batch, first
    come first served (MultiAsyncCollector: the workers never wait for the learner)."""
    sync_every_batches: int = opt(1, ge(1))
    """workers > 1 or backend ray: push the learner's policy weights (and epsilon) to the
    workers after every this many collected batches; in between they act on older weights."""
    backend: str = opt("local", one_of("local", "ray"))
    """local: the workers are processes on this machine; ray: Ray actors (TorchRL's
    RayCollector) on a Ray cluster; needs the extra rlpipe[distributed]."""
    ray_address: str | None = None
    """backend ray: the cluster to join (e.g. ray://head:10001 or auto); null: $RAY_ADDRESS,
    or a local Ray instance started for the run (and stopped at its end)."""

    @property
    def remote(self) -> bool:
        """Collection outside the learner's process (workers > 1 or backend ray)."""
        return self.workers > 1 or self.backend == "ray"


@dataclass
class EvalConfig(Schema):
    """Greedy evaluations on held-out worlds (rlpipe/run/protocol.py): validation episodes
    during the run, confirmation episodes for a goal, test episodes at the end."""

    episodes: int = opt(100, ge(1))
    """Validation episodes of each periodic evaluation (the same episodes every time); they
    select the best checkpoint and say when a goal is worth confirming."""
    every_frames: int = opt(25_000, ge(1))
    """Validate every this many collected frames."""
    num_envs: int = opt(100, ge(1))
    """Evaluation worlds stepped together (each plays whole episodes, one after another)."""
    test_episodes: int = opt(100, ge(1))
    """Test episodes of the final evaluation of the delivered policy (summary.json's eval/*)
    and of `rlpipe eval`: a held-out stream used for no decision."""
    confirm_episodes: int = opt(100, ge(1))
    """Fresh held-out episodes that confirm a goal a validation met (new ones at each try)."""
    video_episodes: int = opt(1, ge(0))
    """Test episodes rendered to mp4 in videos/ at the final evaluation (where the env renders)."""
    goal_return: float | None = None
    """The goal: mean return (null: none). It counts only when confirmed on
    confirm_episodes held-out episodes; summary.json records when (goal/*)."""
    goal_success_rate: float | None = opt(None, optional(between(0.0, 1.0)))
    """The goal's success rate, where the task defines success (null: none)."""
    goal_on: str = opt("eval", one_of("eval", "train_last_100"))
    """What calls for a confirmation: a validation meeting the goal, or the mean return of
    the last 100 training episodes reaching goal_return (the lecture lab's "solved", recorded
    as solved/*; after a failed confirmation, each validation at which that average still
    meets it calls for a new one)."""
    stop_at_goal: bool = False
    """End the run when the goal is confirmed."""
    goal_fraction: float | None = opt(None, optional(between(0.0, 1.0, low_open=True)))
    """Finite worlds and the discrete MuJoCo walker, policy-gradient runs: the goal return is
    this fraction of the return of policy iteration's policy (on the walker: on its estimated
    16-state model, env.model_frames) on the validation episodes
    (reference/policy_iteration_return in summary.json) instead of goal_return; null:
    goal_return."""


@dataclass
class CheckpointConfig(Schema):
    """Checkpoints in the run folder's checkpoints/."""

    every_frames: int = opt(50_000, ge(1))
    """Save every this many collected frames (and at the end)."""
    keep: int = opt(3, ge(1))
    """Keep the most recent this many checkpoints."""
    replay_buffer: bool = False
    """Also save the replay buffer, so a resumed run continues with the same memory."""


@dataclass
class WandbConfig(Schema):
    """Weights & Biases tracking (offline files by default: nothing leaves the machine)."""

    mode: str = opt("offline", one_of("offline", "online", "disabled"))
    """offline: write run files to sync later; online: stream to the server; disabled: none."""
    project: str = "rlpipe"
    """W&B project."""
    entity: str | None = None
    """W&B entity (team or user); null: your default."""
    group: str | None = None
    """W&B group (a sweep's runs share one); null: the experiment name."""
    tags: list[str] = opt(factory=list, check=each(kind=str))
    """W&B tags."""


@dataclass
class LoggerConfig(Schema):
    """Metrics: metrics.csv (always), W&B, and the progress bar."""

    wandb: WandbConfig = opt(factory=WandbConfig)
    """Weights & Biases settings."""
    every_frames: int = opt(5_000, ge(1))
    """Write a row of training metrics every this many frames."""
    progress: str = opt("auto", one_of("auto", "always", "never"))
    """Progress bar: auto shows it only on a terminal."""


@dataclass
class RunConfig(Schema):
    """One run: an env, an algorithm, and how to collect, evaluate, checkpoint and log."""

    seed: int = 0
    """Seeds Python, NumPy, torch and the envs."""
    run_dir: str | None = None
    """Run folder; null: runs/<experiment>-<timestamp>."""
    resume: str | None = None
    """A run folder to continue from its latest checkpoint."""
    threads: int = opt(1, ge(1))
    """torch intra-op threads of the learner."""
    device: str = opt("cpu", one_of("cpu", "cuda", "auto"))
    """Where DQN's learner runs (networks, replay buffer, updates; the worlds always step on the
    CPU): cpu, cuda, or auto (cuda where PyTorch finds a GPU, else cpu)."""
    env: Any = MISSING
    """The environment (configs/env/)."""
    algo: Any = MISSING
    """The algorithm (configs/algo/)."""
    collector: CollectorConfig = opt(factory=CollectorConfig)
    """Frame collection."""
    eval: EvalConfig = opt(factory=EvalConfig)
    """Evaluation."""
    checkpoint: CheckpointConfig = opt(factory=CheckpointConfig)
    """Checkpoints."""
    logger: LoggerConfig = opt(factory=LoggerConfig)
    """Tracking."""


@dataclass
class SweepConfig(Schema):
    """How `rlpipe train -m` runs a sweep's jobs (given as sweep.KEY=VALUE; not a run's key)."""

    backend: str = opt("local", one_of("local", "ray"))
    """local: the jobs one after the other in this process; ray: each job a Ray task (needs
    rlpipe[distributed]), as many at once as the cluster has CPUs for."""
    ray_address: str | None = None
    """backend ray: the cluster to join; null: $RAY_ADDRESS, or a local Ray instance for the
    sweep. On a cluster the sweep folder must be on a filesystem every node shares."""
    cpus_per_job: float = opt(1.0, gt(0.0))
    """backend ray: CPUs Ray reserves for each job (what limits how many run at once)."""


ENV_SCHEMAS = {
    "finite": FiniteEnvConfig,
    "lander": LanderEnvConfig,
    "walker": WalkerEnvConfig,
    "gym": GymEnvConfig,
}
ALGO_SCHEMAS = {
    "dp": DPConfig,
    "tabular": TabularConfig,
    "dqn": DQNConfig,
    "pqn": PQNConfig,
    "reinforce": ReinforceConfig,
    "actor_critic": ActorCriticConfig,
}
