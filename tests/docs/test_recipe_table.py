"""The recipe table of docs/training.md lists every shipped recipe with the env id it trains
on, and fovgym train --help lists the same."""

from __future__ import annotations

import re
from pathlib import Path

from fovgym.cli import main
from fovgym.rl.recipe import shipped_recipes

TRAINING_PAGE = Path(__file__).resolve().parents[2] / "docs" / "training.md"


def _table_rows() -> dict[str, str]:
    rows = {}
    for line in TRAINING_PAGE.read_text(encoding="utf-8").splitlines():
        found = re.match(r"\| `configs/(\w+)\.yaml`[^|]*\| `([^`]+)` \|", line)
        if found:
            rows[found.group(1)] = found.group(2)
    return rows


def test_the_docs_table_lists_every_recipe_with_its_env_id():
    assert _table_rows() == shipped_recipes()


def test_train_help_lists_the_recipes(capsys):
    try:
        main(["train", "--help"])
    except SystemExit:
        pass
    out = capsys.readouterr().out
    for name, env_id in shipped_recipes().items():
        assert re.search(rf"^  {name} +{re.escape(env_id)}", out, re.M), name
    assert max(map(len, out.splitlines())) <= 80
