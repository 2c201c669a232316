"""rlpipe's config: dataclass schemas checked by Hydra, composition, and one-line errors."""

from .base import ConfigError, RlpipeError, Schema, tracking_reads, untracked, validate
from .compose import Composed, check, compose_run, options
from .schemas import (
    ALGO_SCHEMAS,
    ENV_SCHEMAS,
    CheckpointConfig,
    CollectorConfig,
    DPConfig,
    DQNConfig,
    EvalConfig,
    FiniteEnvConfig,
    GymEnvConfig,
    LanderEnvConfig,
    LoggerConfig,
    RunConfig,
    SweepConfig,
    TabularConfig,
    WandbConfig,
)

__all__ = [
    "ALGO_SCHEMAS",
    "ENV_SCHEMAS",
    "CheckpointConfig",
    "CollectorConfig",
    "Composed",
    "ConfigError",
    "DPConfig",
    "DQNConfig",
    "EvalConfig",
    "FiniteEnvConfig",
    "GymEnvConfig",
    "LanderEnvConfig",
    "LoggerConfig",
    "RlpipeError",
    "RunConfig",
    "Schema",
    "SweepConfig",
    "TabularConfig",
    "WandbConfig",
    "check",
    "compose_run",
    "options",
    "tracking_reads",
    "untracked",
    "validate",
]
