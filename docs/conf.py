"""Sphinx configuration of fovgym's documentation site (``docs/``).

Build it with ``pip install -e ".[docs]"`` and ``python -m sphinx -W -b html docs docs/_build/html``;
``.ci/run`` does the same with warnings as errors. Everything the site shows comes from this
repository: no intersphinx, no remote assets.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS / "_ext"))
os.environ.setdefault("FOVGYM_PROGRESS", "0")      # no progress lines in the build log

import fovgym  # noqa: E402

project = "fovgym"
author = "the fovgym authors"
release = version = fovgym.__version__
copyright = "fovgym authors, MIT licence"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.viewcode",
    "fovgym_docs",                 # docs/_ext/fovgym_docs.py: env pages, layer table
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]
myst_enable_extensions = ["colon_fence", "dollarmath", "deflist"]
myst_heading_anchors = 3

html_theme = "furo"
html_title = f"fovgym {release}"
html_static_path: list[str] = []
html_show_sourcelink = False

# The docstrings are Google style with RST inside; the env classes' Gymnasium sections are
# custom sections (docs/_ext/fovgym_docs.py turns them into the env pages' headings).
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_rtype = False
napoleon_custom_sections = ["Description", "Visibility", "Changes from v0", "Action Space", "Observation Space",
                            "Rewards", "Info", "Starting State", "Episode End", "Rendering", "Version History"]
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_typehints_format = "short"
autodoc_default_options = {"members": True, "show-inheritance": True}
# Ray is the [ray] extra; the modules that need it import it inside functions, and the
# reference must build in a venv without it.
autodoc_mock_imports = ["ray"]
