"""The docs site and the README: every page is reachable, each env id's page is complete and
made from the code, and the README stays a front door. (The build itself, with warnings as
errors, runs in .ci/run.)"""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path

import pytest
from support import REPO

from fovgym.envs import ENV_IDS
from fovgym.envs.config import default_config

DOCS = REPO / "docs"
README = REPO / "README.md"


def _load(name: str, path: Path):
    """A module from a file that is not on sys.path (docs/_ext, another test module)."""
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(name, module)
    spec.loader.exec_module(module)
    return module


pages = _load("fovgym_pages", DOCS / "_ext" / "fovgym_pages.py")


def doc_pages() -> set[str]:
    """Every page of the site: docs/**/*.md and *.rst outside _build and _ext, as docnames."""
    found = set()
    for path in list(DOCS.rglob("*.md")) + list(DOCS.rglob("*.rst")):
        rel = path.relative_to(DOCS)
        if rel.parts[0] in ("_build", "_ext"):
            continue
        found.add(rel.with_suffix("").as_posix())
    return found


def toctree_entries(docname: str) -> list[str]:
    """The docnames a page's toctrees list (MyST ```{toctree}``` blocks and RST directives)."""
    path = next(DOCS.glob(docname + ".*"))
    text = path.read_text()
    blocks = re.findall(r"```\{toctree\}\n(.*?)```", text, flags=re.S)
    blocks += re.findall(r"^\.\. toctree::\n((?:[ \t]+.*\n|\n)*)", text, flags=re.M)
    base = Path(docname).parent
    entries = []
    for block in blocks:
        for line in block.splitlines():
            line = line.strip()
            if line and not line.startswith(":"):
                entries.append((base / line).as_posix())
    return entries


def test_every_page_is_in_a_toctree_and_every_entry_is_a_page():
    all_pages = doc_pages()
    assert {"index", "environments/index", "api/index", "results", "development"} <= all_pages
    reached, todo = {"index"}, ["index"]
    while todo:
        for entry in toctree_entries(todo.pop()):
            assert entry in all_pages, f"a toctree lists {entry}, which is no page under docs/"
            if entry not in reached:
                reached.add(entry)
                todo.append(entry)
    assert all_pages == reached, f"pages in no toctree: {sorted(all_pages - reached)}"


@pytest.mark.parametrize("env_id", list(ENV_IDS))
def test_each_env_id_has_a_generated_page_with_gymnasiums_sections(env_id):
    stub = DOCS / "environments" / f"{pages.slug(env_id)}.rst"
    assert f".. fovgym-env: {env_id}" in stub.read_text(), stub
    page = pages.env_page(env_id)
    headings = set(re.findall(r"^(.+)\n[-~=]{3,}$", page, flags=re.M))
    missing = [s for s in (*pages.REQUIRED, "Default config", "Vectorized environment") if s not in headings]
    assert not missing, f"{env_id}: no {missing}"
    assert page.startswith(".. This page is generated") and f"{env_id}\n" in page
    if env_id.endswith("-v1"):
        assert "Changes from v0" in headings and "``visibility.model``" in page and "``camera``" in page
    else:
        assert "out of date" in page


@pytest.mark.parametrize("env_id", list(ENV_IDS))
def test_each_env_page_documents_every_key_of_its_default_config(env_id):
    rows = pages.config_rows(env_id)
    keys = {key for key, _, _ in rows}
    assert keys == {key for key, _ in pages.flat_config(default_config(env_id))}
    undocumented = [key for key, _, doc in rows if not doc]
    assert not undocumented, f"{env_id}: no doc for {undocumented} (config_docs() or LayoutConfig' Attributes)"
    page = pages.env_page(env_id)
    assert all(f"``{key}``" in page for key in keys)


def test_a_subclass_states_only_what_it_changes():
    from fovgym.envs.fovnav import FovNavEnv, FovNavPanTiltEnv, FovNavRandomV1Env

    base = pages.class_sections(FovNavEnv)
    assert set(pages.REQUIRED) <= set(base) and "Changes from v0" not in base
    pantilt = pages.class_sections(FovNavPanTiltEnv)
    assert pantilt["Action Space"] != base["Action Space"] and pantilt["Rewards"] == base["Rewards"]
    random_v1 = pages.class_sections(FovNavRandomV1Env)
    assert "n_obstacles" in random_v1["Changes from v0"] and random_v1["Version History"] == base["Version History"]


def test_the_layer_table_is_the_import_graph_tests():
    LAYERS = _load("_import_graph_tests", REPO / "tests" / "packaging" / "test_import_graph.py").LAYERS
    assert pages.layers() == [tuple(layer) for layer in LAYERS]
    table = pages.layers_table()
    assert all(f"`{module}`" in table for layer in LAYERS for module in layer)


def test_the_readme_is_a_front_door():
    from fovgym.cli import COMMANDS

    text = README.read_text()
    assert len(text.splitlines()) <= 200, f"README.md has {len(text.splitlines())} lines (at most 200)"
    for env_id in ENV_IDS:
        assert f"| `{env_id}` |" in text, f"the README's env table lacks {env_id}"
    for verb in COMMANDS:
        assert f"| `fovgym {verb}` |" in text, f"the README's command table lacks fovgym {verb}"
    links = re.findall(r"\]\((?!https?:)([^)#]+)", text)
    assert links and all((REPO / link).exists() for link in links), [
        link for link in links if not (REPO / link).exists()]
    assert 'pip install -e ".[train]" && fovgym demo' in text


def test_getting_started_includes_the_readmes_set_up_and_quick_start():
    text = README.read_text()
    page = (DOCS / "getting_started.md").read_text()
    for marker in ("set-up", "quick-start"):
        assert f"<!-- {marker} -->" in text and f"<!-- /{marker} -->" in text
        assert f":start-after: <!-- {marker} -->" in page


def test_ci_builds_the_docs_with_warnings_as_errors():
    ci = (REPO / ".ci" / "run").read_text()
    assert 'pip install -e ".[docs]"' in ci
    build = [line for line in ci.splitlines() if "sphinx" in line and not line.lstrip().startswith("#")]
    assert build and all(" -W " in line for line in build), build
