"""The layout's rules (docs/design.md, "Layout as built"): rlpipe/ is in wings, each with a
docstring; dependencies point one way, cli -> analysis -> algos -> parts, scale, tabular -> run
-> config, with rlpipe.envs below all of them; and no import cycle, imports inside functions
included (a deferred import that only dodges a cycle is a cycle)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from conftest import REPO

RANKS = {"config": 0, "run": 1, "parts": 2, "scale": 2, "tabular": 2, "algos": 3, "analysis": 4}
RANKS["cli"] = 5
TOP_LEVEL_LIMIT = 6


def _module_name(path: Path) -> str:
    parts = path.relative_to(REPO / "rlpipe").with_suffix("").parts
    parts = parts[:-1] if parts[-1] == "__init__" else parts
    return ".".join(("rlpipe", *parts))


def _imports(path: Path) -> set[str]:
    """Every rlpipe module ``path`` imports, anywhere in it (functions included), resolved to
    module names (``from a import b`` counts as a.b when a.b is a module, else as a)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("rlpipe")}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            if base.startswith("rlpipe"):
                for alias in node.names:  # a submodule, else a name of the package itself
                    sub = f"{base}.{alias.name}"
                    found.add(sub if sub in MODULES else base)
    return {m for m in found if m in MODULES or m.startswith("rlpipe.envs")}


MODULES = {_module_name(p): p for p in sorted((REPO / "rlpipe").rglob("*.py"))}
GRAPH = {name: _imports(path) - {name} for name, path in MODULES.items()}


def _wing(module: str) -> str | None:
    parts = module.split(".")
    if len(parts) == 1:
        return None  # the package itself: the version, MuJoCo's renderer, the Gymnasium ids
    return parts[1]


def test_at_most_six_modules_at_the_top_and_every_wing_says_what_lives_there():
    top = sorted(p.name for p in (REPO / "rlpipe").glob("*.py"))
    assert len(top) <= TOP_LEVEL_LIMIT, top
    for folder in sorted(p for p in (REPO / "rlpipe").iterdir() if p.is_dir()):
        if folder.name == "__pycache__":
            continue
        init = folder / "__init__.py"
        assert init.is_file(), folder
        doc = ast.get_docstring(ast.parse(init.read_text()))
        assert doc and len(doc) > 80, f"{folder.name}/__init__.py needs a docstring"
        if folder.name in RANKS:
            assert "May import" in doc or folder.name == "config", folder.name


def test_every_wing_has_a_rank():
    wings = {_wing(m) for m in MODULES} - {None}
    assert wings <= set(RANKS), wings - set(RANKS)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_point_down_the_layers(module):
    wing = _wing(module)
    for target in sorted(GRAPH[module]):
        if target.startswith("rlpipe.envs") or target == "rlpipe":
            continue  # the worlds are below everything; the package root imports only them
        other = _wing(target)
        if other == wing:
            continue
        assert wing is not None and RANKS[other] < RANKS[wing], (
            f"{module} ({wing}) imports {target} ({other}): against "
            "cli -> analysis -> algos -> parts, scale, tabular -> run -> config"
        )


def test_the_worlds_know_nothing_of_rlpipe():
    for path in sorted((REPO / "envs").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and not node.level:
                assert not node.module.startswith("rlpipe"), (path, node.module)
            if isinstance(node, ast.Import):
                assert not any(a.name.startswith("rlpipe") for a in node.names), path


def test_no_import_cycle_deferred_imports_included():
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(module: str) -> None:
        state[module] = 1
        stack.append(module)
        for target in sorted(GRAPH.get(module, ())):
            if target not in GRAPH:
                continue
            if state.get(target) == 1:
                cycle = stack[stack.index(target) :] + [target]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if target not in state:
                visit(target)
        stack.pop()
        state[module] = 2

    for module in sorted(GRAPH):
        if module not in state:
            visit(module)


def test_the_cycle_check_can_fail():
    """The two checks above on a made-up graph with a deferred cycle and an upward arrow."""
    global GRAPH
    saved = GRAPH
    try:
        GRAPH = {**saved, "rlpipe.run.worlds": saved["rlpipe.run.worlds"] | {"rlpipe.run.session"}}
        GRAPH["rlpipe.run.session"] = GRAPH["rlpipe.run.session"] | {"rlpipe.run.worlds"}
        with pytest.raises(AssertionError, match="import cycle"):
            test_no_import_cycle_deferred_imports_included()
        GRAPH["rlpipe.run.worlds"] = saved["rlpipe.run.worlds"] | {"rlpipe.algos.registry"}
        with pytest.raises(AssertionError, match="against"):
            test_imports_point_down_the_layers("rlpipe.run.worlds")
    finally:
        GRAPH = saved


def test_every_package_is_installed():
    """A package missing from pyproject.toml works in the editable venv and is absent from a
    wheel: list them all."""
    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    mapping = config["package-dir"]
    for name, folder in mapping.items():
        for init in (REPO / folder).rglob("__init__.py"):
            relative = init.parent.relative_to(REPO / folder).parts
            package = ".".join((name, *relative))
            if "__pycache__" not in relative:
                assert package in listed, package
