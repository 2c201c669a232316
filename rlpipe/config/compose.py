"""Compose a run's config with Hydra, check it against the schemas, and explain what is wrong.

Every failure becomes one ``ConfigError``/``RlpipeError`` line naming the key, the value and what
is allowed; nothing is written anywhere until the config is valid.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from typing import Any

from hydra import compose, initialize_config_module
from hydra.core.config_store import ConfigStore
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import HydraException, MissingConfigException, OverrideParseException
from omegaconf import DictConfig, OmegaConf, open_dict
from omegaconf.errors import OmegaConfBaseException

from . import schemas as _schemas
from .base import NO_VALUE, ConfigError, RlpipeError, untracked, validate
from .schemas import ALGO_SCHEMAS, ENV_SCHEMAS, RunConfig

CONFIG_MODULE = "rlpipe.configs"
GROUPS = ("env", "algo", "experiment")


def _register_schemas() -> None:
    store = ConfigStore.instance()
    store.store(name="run_schema", node=RunConfig)
    for kind, schema in ENV_SCHEMAS.items():
        store.store(group="env", name=f"{kind}_schema", node=schema)
    for kind, schema in ALGO_SCHEMAS.items():
        store.store(group="algo", name=f"{kind}_schema", node=schema)


_register_schemas()
_SCHEMAS_BY_NAME = {
    name: obj
    for name, obj in vars(_schemas).items()
    if isinstance(obj, type) and dataclasses.is_dataclass(obj)
}


@dataclass
class Composed:
    """A checked config: the typed objects, the resolved DictConfig, and how it was chosen."""

    cfg: RunConfig
    resolved: DictConfig
    choices: dict[str, str]
    overrides: list[str]

    @property
    def experiment(self) -> str:
        return self.choices.get("experiment") or "default"


def options(group: str) -> list[str]:
    """The YAML options of a config group (configs/<group>/*.yaml), schemas excluded."""
    folder = resources.files(CONFIG_MODULE).joinpath(group)
    return sorted(p.name[: -len(".yaml")] for p in folder.iterdir() if p.name.endswith(".yaml"))


def compose_run(overrides: list[str]) -> Composed:
    """Compose configs/config.yaml with ``overrides``; raise RlpipeError with one clear line."""
    _check_groups(overrides)
    GlobalHydra.instance().clear()
    try:
        with initialize_config_module(config_module=CONFIG_MODULE, version_base="1.3"):
            cfg = compose("config", overrides=overrides, return_hydra_config=True)
    except OverrideParseException as err:
        first = str(err).splitlines()[0]
        raise RlpipeError(f"{first}; allowed: key=value (Hydra override syntax)") from None
    except MissingConfigException as err:
        raise RlpipeError(_missing_message(err)) from None
    except HydraException as err:
        raise _explain(err.__cause__, err, overrides) from None
    finally:
        GlobalHydra.instance().clear()
    choices = {g: cfg.hydra.runtime.choices.get(g) for g in GROUPS}
    with open_dict(cfg):
        del cfg["hydra"]
    return check(cfg, choices, overrides)


def check(cfg: DictConfig, choices: dict[str, str], overrides: list[str]) -> Composed:
    """Refuse unknown keys, build the typed objects, and run the range checks."""
    _refuse_unknown_keys(cfg, RunConfig, "")
    try:
        obj = OmegaConf.to_object(cfg)
    except OmegaConfBaseException as err:
        raise _explain(err, err) from None
    with untracked():
        validate(obj)
    resolved = OmegaConf.create(OmegaConf.to_container(cfg, resolve=True))
    return Composed(cfg=obj, resolved=resolved, choices=choices, overrides=list(overrides))


def _check_groups(overrides: list[str]) -> None:
    for item in overrides:
        key, sep, value = item.partition("=")
        if sep and key.lstrip("+~") in GROUPS and value not in options(key.lstrip("+~")):
            group = key.lstrip("+~")
            raise ConfigError(group, value, "one of " + ", ".join(options(group)), "is unknown")


def _missing_message(err: MissingConfigException) -> str:
    match = re.search(r"Could not find '([^/']+)/([^']+)'", str(err))
    if match:
        group, value = match.groups()
        return str(ConfigError(group, value, "one of " + ", ".join(options(group)), "is unknown"))
    return str(err).splitlines()[0]


def _schema_fields(schema: type) -> dict[str, dataclasses.Field]:
    return {f.name: f for f in dataclasses.fields(schema)}


def _refuse_unknown_keys(node: DictConfig, schema: type, prefix: str) -> None:
    fields = _schema_fields(schema)
    for key in node:
        if key not in fields:
            where = prefix.rstrip(".") or "the top level"
            raise ConfigError(
                f"{prefix}{key}",
                node[key] if not OmegaConf.is_config(node[key]) else "{...}",
                f"the keys of {where} ({schema.__name__}): " + ", ".join(fields),
                "is not a known key",
            )
        child = node._get_node(key)
        child_type = OmegaConf.get_type(child) if OmegaConf.is_dict(child) else None
        if child_type is not None and dataclasses.is_dataclass(child_type):
            _refuse_unknown_keys(child, child_type, f"{prefix}{key}.")


def _given(key: str, overrides: Sequence[str]) -> Any:
    """The value an override gave ``key`` (as written), or None."""
    for item in reversed(overrides):
        name, sep, value = item.partition("=")
        if sep and name.lstrip("+~") == key:
            return value
    return None


def _explain(
    cause: BaseException | None, err: BaseException, overrides: Sequence[str] = ()
) -> RlpipeError:
    """Turn an OmegaConf/Hydra error into one line naming the key, the value and what is allowed."""
    key = getattr(cause, "full_key", None)
    schema = getattr(cause, "object_type", None)
    text = str(err)
    where = re.match(r"In '([^']+)'", text)
    if not key:  # Hydra reports some composition errors only as text
        found_key = re.search(r"full_key: (\S+)", text)
        found_type = re.search(r"object_type=(\w+)", text)
        if not found_key:
            return RlpipeError(text.splitlines()[0])
        key = found_key.group(1)
        schema = _SCHEMAS_BY_NAME.get(found_type.group(1)) if found_type else None
        cause = err
    if where and "not in" in text:
        allowed = ", ".join(_schema_fields(schema)) if dataclasses.is_dataclass(schema) else "?"
        return ConfigError(
            key,
            NO_VALUE,
            f"the keys of {getattr(schema, '__name__', '?')}: "
            f"{allowed} (the key is set by {where.group(1)}; pick a fitting "
            "experiment or group)",
            "is not a known key",
        )
    field_name = key.rsplit(".", 1)[-1]
    msg = str(cause).splitlines()[0]
    value = getattr(cause, "value", None)
    if "Cannot merge DictConfig with ListConfig" in msg:
        return ConfigError(
            key, NO_VALUE, f"a mapping, e.g. +{key}={{name:value}}", "is a list, not a mapping"
        )
    unknown = "not in" in msg or "Key '" in msg and "not" in msg or "Could not override" in str(err)
    if unknown and not dataclasses.is_dataclass(schema):  # a key of a free-form dict field
        parent = key.rsplit(".", 1)[0]
        return ConfigError(
            key,
            NO_VALUE,
            f"+{key}=VALUE adds it (Hydra's + prefix adds a key to the mapping {parent})",
            "is not in the config yet",
        )
    if unknown:
        allowed = ", ".join(_schema_fields(schema)) if dataclasses.is_dataclass(schema) else "?"
        given = value if value is not None else _given(key, overrides)
        return ConfigError(
            key,
            NO_VALUE if given is None else given,
            f"the keys of {schema.__name__}: {allowed}",
            "is not a known key",
        )
    if dataclasses.is_dataclass(schema) and field_name in _schema_fields(schema):
        with untracked():
            expected = _schema_fields(schema)[field_name].type
        found = re.search(r"Value '(.*)' of type", msg) or re.search(r"Value '(.*)'", msg)
        shown = found.group(1) if found else value
        if "is not Optional" in msg:
            return ConfigError(key, None, f"a value of type {expected} (not null)", "is missing")
        return ConfigError(key, shown, f"a value of type {expected}", "has the wrong type")
    return RlpipeError(f"{key}: {msg}")


def to_yaml(composed: Composed) -> str:
    return OmegaConf.to_yaml(composed.resolved)


def load_resolved(path: str) -> dict[str, Any]:
    with untracked():
        return OmegaConf.to_container(OmegaConf.load(path), resolve=True)
