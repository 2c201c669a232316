"""The registries and the schema agree, and the checks read what each algorithm declares: the
name lists of the config schemas are those of ALGOS, ENVS and LANDER_TASKS (a name added to one
and not the other fails here), every algorithm has its config group file and its family a
preset, and each capability (remote collection, a device other than the CPU, training returns)
is refused or accepted as the algorithm declares it. Parametrized over the registries."""

from __future__ import annotations

import dataclasses

import pytest

from conftest import REPO
from rlpipe.algos.registry import ALGOS, check_compatible
from rlpipe.config import ConfigError, compose_run
from rlpipe.config.schemas import ALGO_SCHEMAS, ENV_SCHEMAS, LanderEnvConfig
from rlpipe.envs import LANDER_TASKS
from rlpipe.run.worlds import ENVS

FAMILY_PRESET = {}
"""id(an ALGOS entry) -> an experiment preset of that family (the first in name order)."""
for _path in sorted((REPO / "configs" / "experiment").glob("*.yaml")):
    _cfg = compose_run([f"experiment={_path.stem}"]).cfg
    FAMILY_PRESET.setdefault(id(ALGOS[_cfg.algo.name]), _path.stem)


def _names(schemas) -> set[str]:
    """The values each schema's ``name`` field allows (its one_of check)."""
    names = set()
    for schema in schemas:
        field = {f.name: f for f in dataclasses.fields(schema)}["name"]
        names |= set(field.metadata["check"].choices)
    return names


def test_the_schemas_name_the_registered_algorithms_envs_and_tasks():
    assert _names(ALGO_SCHEMAS.values()) == set(ALGOS)
    assert _names(ENV_SCHEMAS.values()) == set(ENVS)
    task = {f.name: f for f in dataclasses.fields(LanderEnvConfig)}["task"]
    assert set(task.metadata["check"].choices) == set(LANDER_TASKS)


@pytest.mark.parametrize("name", sorted(ALGOS))
def test_every_algorithm_has_its_config_and_its_family_a_preset(name):
    assert (REPO / "configs" / "algo" / f"{name}.yaml").is_file()
    assert id(ALGOS[name]) in FAMILY_PRESET, f"no experiment preset runs the family of {name}"
    preset = FAMILY_PRESET[id(ALGOS[name])]
    assert compose_run([f"experiment={preset}", f"algo={name}"]).cfg.algo.name == name


def _check(name: str, *overrides: str):
    """check_compatible on a preset of the algorithm's family, with algo=NAME."""
    preset = FAMILY_PRESET[id(ALGOS[name])]
    check_compatible(compose_run([f"experiment={preset}", f"algo={name}", *overrides]).cfg)


@pytest.mark.parametrize("name", sorted(ALGOS))
def test_remote_collection_is_refused_unless_declared(name):
    if ALGOS[name].remote_collection:
        _check(name, "collector.workers=2", "collector.frames_per_batch=64")
        return
    with pytest.raises(ConfigError, match="collector.workers=2 serves algo dqn only") as err:
        _check(name, "collector.workers=2")
    assert err.value.key == "collector.workers"


@pytest.mark.parametrize("name", sorted(ALGOS))
def test_a_device_other_than_the_cpu_is_refused_unless_declared(name):
    if ALGOS[name].any_device:
        _check(name, "device=auto")  # no GPU here: auto is the CPU
        return
    with pytest.raises(ConfigError, match="device='auto' serves algo dqn only"):
        _check(name, "device=auto")


@pytest.mark.parametrize("name", sorted(ALGOS))
def test_a_goal_on_training_returns_needs_an_algorithm_that_keeps_them(name):
    if ALGOS[name].training_returns:
        _check(name, "eval.goal_on=train_last_100")
        return
    with pytest.raises(ConfigError, match="eval.goal_on='train_last_100'"):
        _check(name, "eval.goal_on=train_last_100")
