"""Sphinx glue for the pages made from the code (the pages themselves: fovgym_pages.py).

- An ``.rst`` page whose source holds the comment ``.. fovgym-env: <env id>`` is replaced
  by that id's generated reference page (``docs/environments/*.rst``).
- In a Markdown page, the comment ``<!-- fovgym: layers -->`` becomes the import-layer
  table and ``<!-- fovgym: env-table -->`` the table of env ids.

Generated pages are rebuilt on every build, so they follow the docstrings.
"""

from __future__ import annotations

import re
from typing import Any

import fovgym_pages

_ENV = re.compile(r"^\.\. fovgym-env: (\S+)\s*$", re.M)
_MARKERS = {"<!-- fovgym: layers -->": fovgym_pages.layers_table,
            "<!-- fovgym: env-table -->": fovgym_pages.env_table}


def _source_read(app: Any, docname: str, source: list[str]) -> None:
    text = source[0]
    match = _ENV.search(text)
    if match:
        source[0] = fovgym_pages.env_page(match.group(1))
        app.env.fovgym_generated = getattr(app.env, "fovgym_generated", set()) | {docname}
        return
    for marker, make in _MARKERS.items():
        if marker in text:
            text = text.replace(marker, make())
            app.env.fovgym_generated = getattr(app.env, "fovgym_generated", set()) | {docname}
    source[0] = text


def _outdated(app: Any, env: Any, added: set, changed: set, removed: set) -> list[str]:
    return sorted(getattr(env, "fovgym_generated", set()) - removed)


def setup(app: Any) -> dict[str, Any]:
    app.connect("source-read", _source_read)
    app.connect("env-get-outdated", _outdated)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
