"""One vocabulary: the columns of the command line's tables, summary.json, the study report
and the docs' tables are the same words, and each shipped policy has one display name."""

from __future__ import annotations

import re

import pytest
import yaml
from support import REPO

from fovgym.rl.policy import SHIPPED, shipped_display_name, shipped_policies
from fovgym.rl.study.report import METRICS
from fovgym.rl.summary import HEADINGS, markdown_table, policy_cell

DOCS = [REPO / "README.md", REPO / "fovgym" / "policies" / "README.md", REPO / "docs" / "results.md"]
"""The documents whose tables of policies must use the CLI's column names (the README's headline
table; the results pages of the docs site)."""
CONTEXT_COLUMNS = {"set", "policy", "episodes", "training", "agent", "runs", "seed"}
"""Columns of the docs' tables that name what a row is rather than a measurement."""


def _policy_tables(text: str) -> list[list[str]]:
    """The header cells of every Markdown table with a ``policy`` column."""
    heads = []
    for line in text.splitlines():
        if line.startswith("| ") and "| policy |" in line + " ":
            heads.append([c.strip() for c in line.strip().strip("|").split("|")])
    return heads


def test_the_cli_table_uses_the_headings():
    row = {"policy": "p", "display_name": "P", "episodes": 1,
           **{k: 0.5 for k in HEADINGS if k not in ("policy", "episodes")}, "behind_camera_steps": 0}
    head, rule, body = markdown_table([row]).splitlines()
    assert [c.strip() for c in head.strip("|").split("|")] == list(HEADINGS.values())
    assert body.startswith("| P (p) | 1 |")
    assert "steps all in view" in HEADINGS.values() and "all in view" not in HEADINGS.values()


def test_the_report_uses_the_same_headings():
    assert all(METRICS[k] == HEADINGS[k] for k in METRICS)


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.relative_to(REPO).as_posix())
def test_the_docs_tables_use_the_headings(doc):
    tables = _policy_tables(doc.read_text())
    assert tables, doc
    allowed = set(HEADINGS.values()) | CONTEXT_COLUMNS
    for head in tables:
        unknown = [c for c in head if c not in allowed]
        assert not unknown, f"{doc.name}: columns {unknown} are not the CLI's ({sorted(allowed)})"


def test_each_shipped_policy_has_one_display_name_used_in_the_docs():
    names = shipped_policies()
    assert names
    readme = (REPO / "README.md").read_text() + (REPO / "docs" / "results.md").read_text()
    for name in names:
        display = shipped_display_name(name)
        assert display, f"{name}.yaml: no display_name"
        assert yaml.safe_load((SHIPPED / f"{name}.yaml").read_text())["display_name"] == display
        assert policy_cell(name, display) in readme, policy_cell(name, display)
    assert not re.search(r"\bppo:ppo_random", readme)
