"""The README and docs as a newcomer meets them: short, with the two commands up front, every
relative link resolving inside the repository, and no user-facing text naming an issue number
or a path outside the repository (README, docs/, bench/results.md, notebooks, configs, and the
strings of rlpipe/, envs/ and bench/, where CLI messages and --help texts live)."""

from __future__ import annotations

import json
import re

import pytest

from conftest import REPO

PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
ISSUE = re.compile(r"\bissues? #?\d+|\(#\d+\)", re.I)
OUTSIDE = re.compile(r"\.\./shared|/work/")
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def test_the_readme_reads_in_a_minute():
    text = (REPO / "README.md").read_text()
    lines = text.splitlines()
    assert len(lines) <= 200 and len(text) <= 16_000, (len(lines), len(text))
    head = "\n".join(lines[:40])
    assert "make train" in head and "make test" in head


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_relative_link_resolves_inside_the_repository(page):
    for target in LINK.findall(page.read_text()):
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue
        path = (page.parent / target.split("#")[0]).resolve()
        assert path.is_relative_to(REPO), f"{page.name}: {target} leaves the repository"
        assert path.exists(), f"{page.name}: {target} does not exist"


def _user_text() -> dict[str, str]:
    """File -> its user-facing text (for Python sources: their string literals)."""
    import ast

    texts = {}
    for path in [*PAGES, REPO / "bench" / "results.md", *(REPO / "configs").rglob("*.yaml")]:
        texts[str(path.relative_to(REPO))] = path.read_text()
    for path in sorted((REPO / "notebooks").glob("*.ipynb")):
        cells = json.loads(path.read_text())["cells"]
        texts[str(path.relative_to(REPO))] = "\n".join("".join(c["source"]) for c in cells)
    for folder in ("rlpipe", "envs", "bench"):
        for path in sorted((REPO / folder).rglob("*.py")):
            strings = [
                node.value
                for node in ast.walk(ast.parse(path.read_text()))
                if isinstance(node, ast.Constant) and isinstance(node.value, str)
            ]
            texts[str(path.relative_to(REPO))] = "\n".join(strings)
    return texts


def test_no_user_text_names_an_issue_or_a_path_outside_the_repository():
    found = [
        f"{name}: {match.group(0)!r}"
        for name, text in _user_text().items()
        for pattern in (ISSUE, OUTSIDE)
        for match in pattern.finditer(text)
    ]
    assert not found, "\n".join(found)


def test_the_check_can_fail():
    assert ISSUE.search("as before issue 19") and OUTSIDE.search("see ../shared/seeds/000")
    assert not ISSUE.search("the issues this fixes") and not OUTSIDE.search("docs/design.md")
