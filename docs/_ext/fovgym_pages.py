"""Pages of the docs site made from the code (pure Python, no Sphinx: the tests import it).

- :func:`env_page`: the reference page of one env id, in reStructuredText, from the env
  classes' docstrings (Gymnasium's sections, ``fovgym/envs/fovnav.py``), the batched env's
  docstrings (``fovgym/envs/vector.py``), the id's registration and its default config
  (:func:`fovgym.envs.config.default_config`, one line of doc per key from
  :func:`fovgym.envs.config.config_docs` and, for ``layout``, the ``Attributes`` of
  :class:`fovgym.layouts.LayoutConfig`).
- :func:`layers_table`: the import layers of ``tests/packaging/test_import_graph.py`` (its
  ``LAYERS`` is the truth), bottom first, as a Markdown table.

A section of a class docstring is a line ``Name:`` at the docstring's own indentation
followed by an indented block; a subclass states only the sections it changes, and a page
takes each section from the first class of the id's MRO that has it.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import json
import re
import textwrap
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[2]

SECTIONS = ("Description", "Visibility", "Changes from v0", "Action Space", "Observation Space", "Rewards", "Info",
            "Starting State", "Episode End", "Rendering", "Arguments", "Version History")
"""The sections of an env page, in order: Gymnasium's, with fovgym's Visibility, Info and
Rendering (the page adds "Default config" under Arguments and "Vectorized environment" after it)."""
REQUIRED = ("Description", "Action Space", "Observation Space", "Rewards", "Starting State", "Episode End",
            "Arguments", "Version History")
"""Sections every env id's page must have (tests/packaging/test_docs_site.py checks them)."""
_ALIASES = {"Args": "Arguments"}
_KNOWN = set(SECTIONS) | set(_ALIASES) | {"Attributes", "Returns", "Raises", "Example", "Examples", "Note"}
_HEADER = re.compile(r"^([A-Z][A-Za-z0-9 ]*):\s*$")


def slug(env_id: str) -> str:
    """``"fovgym/FovNav-v1"`` -> ``"fovnav-v1"`` (the page's name under ``environments/``)."""
    return env_id.split("/", 1)[1].lower()


def docstring_sections(doc: str | None) -> tuple[str, dict[str, str]]:
    """(the text before the first section, {section name: its dedented block}) of a
    Google-style docstring; ``Args`` is named ``Arguments``."""
    lines = inspect.cleandoc(doc or "").splitlines()
    intro: list[str] = []
    sections: dict[str, list[str]] = {}
    current: list[str] = intro
    for line in lines:
        match = _HEADER.match(line)
        if match and match.group(1) in _KNOWN:
            name = _ALIASES.get(match.group(1), match.group(1))
            current = sections.setdefault(name, [])
            continue
        current.append(line)
    return ("\n".join(intro).strip(),
            {k: textwrap.dedent("\n".join(v)).strip("\n") for k, v in sections.items()})


def google_items(block: str) -> list[tuple[str, str]]:
    """The ``name: text`` items of a Google ``Args``/``Attributes`` block (continuation
    lines joined)."""
    groups: list[tuple[list[str], str]] = []
    for line in block.splitlines():
        if line and not line[0].isspace() and ":" in line:
            names, _, text = line.partition(":")
            names = re.sub(r"\s*\(.*\)", "", names)          # "name (type)" -> "name"
            groups.append(([n.strip() for n in names.split(",")], text.strip()))
        elif groups and line.strip():
            names, text = groups[-1]
            groups[-1] = (names, f"{text} {line.strip()}")
    return [(name, text) for names, text in groups for name in names]


def _entry(spec: str) -> type:
    module, _, name = spec.partition(":")
    return getattr(importlib.import_module(module), name)


def class_sections(cls: type) -> dict[str, str]:
    """Each section of ``cls``'s page from the first class of its MRO that states it
    (``Changes from v0`` only from ``cls`` itself)."""
    found: dict[str, str] = {}
    for index, klass in enumerate(cls.__mro__):
        _, sections = docstring_sections(klass.__dict__.get("__doc__"))
        for name, block in sections.items():
            if name == "Changes from v0" and index > 0:
                continue
            found.setdefault(name, block)
    return found


def _heading(text: str, mark: str) -> str:
    return f"{text}\n{mark * len(text)}\n"


def _value(value: Any) -> str:
    return json.dumps(value) if not isinstance(value, str) else value


def flat_config(config: dict[str, dict[str, Any]]) -> list[tuple[str, Any]]:
    """``(dotted key, default)`` rows of a nested default config (the layout's camera flattened)."""
    rows = []
    for section, keys in config.items():
        for key, value in keys.items():
            if isinstance(value, dict):
                rows.extend((f"{section}.{key}.{k}", v) for k, v in value.items())
            else:
                rows.append((f"{section}.{key}", value))
    return rows


def key_docs() -> dict[str, str]:
    """One line of doc per dotted config key: :func:`config_docs` and LayoutConfig' Attributes."""
    from fovgym.envs.config import config_docs
    from fovgym.layouts import LayoutConfig

    docs = {f"{section}.{key}": text for section, keys in config_docs().items() for key, text in keys.items()}
    _, sections = docstring_sections(LayoutConfig.__doc__)
    for key, text in google_items(sections.get("Attributes", "")):
        docs[f"layout.{key}"] = text
    from fovgym.core.schema import config_docs as field_docs
    from fovgym.envs.config import ScanConfig
    from fovgym.geometry.camera import CameraConfig
    from fovgym.layouts import CameraRangesConfig
    _, camera = docstring_sections(CameraConfig.__doc__)
    for key, text in google_items(camera.get("Attributes", "")):
        docs[f"layout.camera.{key}"] = text
    _, ranges = docstring_sections(CameraRangesConfig.__doc__)
    for key, text in google_items(ranges.get("Attributes", "")):
        docs[f"layout.cameras.{key}"] = text
    docs.update({f"observation.scan.{key}": text for key, text in field_docs(ScanConfig).items()})
    from fovgym.geometry.detection import DetectionConfig
    _, detection = docstring_sections(DetectionConfig.__doc__)
    for key, text in google_items(detection.get("Attributes", "")):
        docs[f"layout.detection.{key}"] = text
    return docs


def config_rows(env_id: str) -> list[tuple[str, str, str]]:
    """``(key, default, doc)`` of every key of ``env_id``'s default config."""
    from fovgym.envs.config import default_config

    docs = key_docs()
    return [(key, _value(value), docs.get(key, "")) for key, value in flat_config(default_config(env_id))]


def _list_table(head: tuple[str, ...] | None, rows: list[tuple[str, ...]], widths: str) -> str:
    out = [".. list-table::", f"   :header-rows: {0 if head is None else 1}", f"   :widths: {widths}", ""]
    for row in ([] if head is None else [head]) + list(rows):
        out.append(f"   * - {row[0]}")
        out.extend(f"     - {cell}" if cell else "     -" for cell in row[1:])
    return "\n".join(out) + "\n"


def _literal(text: str) -> str:
    """``text`` as an inline literal; an em dash for a key an older version lacks."""
    return f"``{text}``" if text != "" else "—"


def v0_of(env_id: str) -> str:
    return env_id.rsplit("-v", 1)[0] + "-v0"


def env_page(env_id: str) -> str:
    """The reference page of ``env_id`` (reStructuredText)."""
    from fovgym.envs import ENV_IDS, MAX_EPISODE_STEPS, VECTOR_ENTRY_POINTS, env_version
    from fovgym.envs.config import VERSIONS, default_config

    cls, vec = _entry(ENV_IDS[env_id]), _entry(VECTOR_ENTRY_POINTS[env_id])
    summary, _ = docstring_sections(cls.__dict__.get("__doc__"))
    sections = class_sections(cls)
    version = env_version(env_id)
    out = [f".. This page is generated by docs/_ext/fovgym_pages.py from the docstrings of "
           f"{cls.__module__}.{cls.__qualname__} and {vec.__module__}.{vec.__qualname__}.", "",
           _heading(env_id, "="), summary.split("\n\n")[0], ""]
    out.append(_list_table(None, [
        ("Python class", f":class:`{cls.__module__}.{cls.__qualname__}`"),
        ("batched env", f":class:`{vec.__module__}.{vec.__qualname__}`"),
        ("make", _literal(f'gym.make("{env_id}")')),
        ("make batched", _literal(f'gym.make_vec("{env_id}", num_envs=N, vectorization_mode="vector_entry_point")')),
        ("time limit", f"{MAX_EPISODE_STEPS} steps"),
        ("version", f"v{version}" + (f" (Gymnasium warns that it is out of date: use the v{max(VERSIONS)} id)"
                                      if version < max(VERSIONS) else "")),
    ], "20 80"))
    for name in SECTIONS:
        if name not in sections and name != "Changes from v0":
            continue
        if name == "Changes from v0":
            if version == 0:
                continue
            out.append(_heading("Changes from v0", "-"))
            out.append(sections.get(name, ""))
            out.append("")
            old, new = dict(flat_config(default_config(v0_of(env_id)))), flat_config(default_config(env_id))
            changed = [(k, _value(old.get(k, "")), _value(v)) for k, v in new if old.get(k) != v]
            out.append(f"Defaults that differ from :doc:`{v0_of(env_id)} <{slug(v0_of(env_id))}>`:")
            out.append("")
            out.append(_list_table(("key", "v0", f"v{version}"), [(_literal(k), _literal(a), _literal(b))
                                                                    for k, a, b in changed], "40 30 30"))
            continue
        if name == "Arguments":
            out.append(_heading("Arguments", "-"))
            out.append(f"``gym.make(\"{env_id}\", ...)`` takes:")
            out.append("")
            for arg, text in google_items(sections[name]):
                out.append(f"- ``{arg}``: {text}")
            out.append("")
            out.append(_config_section(env_id))
            out.append(_vector_section(env_id, vec))
            continue
        out.append(_heading(name, "-"))
        out.append(sections[name])
        out.append("")
        if name == "Visibility":
            model = default_config(env_id)["visibility"]["model"]
            out += [f"This id: ``visibility.model: {model}``.", ""]
    return "\n".join(out).rstrip() + "\n"


def _config_section(env_id: str) -> str:
    rows = [(_literal(k), _literal(v), doc) for k, v, doc in config_rows(env_id)]
    return "\n".join([
        _heading("Default config", "~"),
        f"``gym.make(\"{env_id}\", config={{...}})`` merges into these defaults "
        f"(``fovgym.envs.config.default_config(\"{env_id}\")``); every key is checked.", "",
        _list_table(("key", "default", "meaning"), rows, "30 20 50")])


def _vector_section(env_id: str, vec: type) -> str:
    module_doc = inspect.getdoc(importlib.import_module(vec.__module__)) or ""
    summary, _ = docstring_sections(vec.__dict__.get("__doc__"))
    _, base_sections = docstring_sections(inspect.getdoc(vec))
    out = [_heading("Vectorized environment", "-"), summary.split("\n\n")[0], "", ".. code-block:: python", "",
           f"   venv = gym.make_vec(\"{env_id}\", num_envs=256, vectorization_mode=\"vector_entry_point\")",
           "   obs, info = venv.reset(seed=0)   # sub-env i starts where gym.make(id).reset(seed=0 + i) does",
           "   obs, reward, terminated, truncated, info = venv.step(venv.action_space.sample())", "",
           module_doc.split("\n\n", 1)[1] if "\n\n" in module_doc else "", ""]
    items = google_items(base_sections.get("Arguments", ""))
    if items:
        out += ["Its arguments:", ""] + [f"- ``{arg}``: {text}" for arg, text in items] + [""]
    return "\n".join(out)


# ---------------------------------------------------------------------------- layers
def layers() -> list[tuple[str, ...]]:
    """``LAYERS`` of ``tests/packaging/test_import_graph.py``, bottom first (read, not imported)."""
    tree = ast.parse((REPO / "tests" / "packaging" / "test_import_graph.py").read_text())
    for node in tree.body:
        target = node.target if isinstance(node, ast.AnnAssign) else (
            node.targets[0] if isinstance(node, ast.Assign) else None)
        if isinstance(target, ast.Name) and target.id == "LAYERS":
            return [tuple(entry) for entry in ast.literal_eval(node.value)]
    raise LookupError("tests/packaging/test_import_graph.py has no LAYERS")


def module_file(module: str) -> Path:
    """The source file of a fovgym module (a package's ``__init__.py``)."""
    path = REPO / Path(*module.split("."))
    return path / "__init__.py" if path.is_dir() else path.with_suffix(".py")


def _first_line(module: str) -> str:
    """The first paragraph of a module's docstring, read from its file (nothing is imported)."""
    if not module_file(module).exists():
        return "(no such module yet)"
    doc = ast.get_docstring(ast.parse(module_file(module).read_text())) or ""
    return doc.split("\n\n")[0].replace("\n", " ").replace("|", "\\|")


def layers_table() -> str:
    """The layers as a Markdown table, bottom first, with each package's first docstring line."""
    rows = ["| layer | package | what it holds |", "|---|---|---|"]
    for index, modules in enumerate(layers()):
        for module in modules:
            rows.append(f"| {index} | `{module}` | {_first_line(module)} |")
    return "\n".join(rows) + "\n"


def env_table() -> str:
    """The registered env ids as a Markdown table: id, action, layout, visibility model, page."""
    from fovgym.envs import ENV_IDS
    from fovgym.envs.config import default_config

    rows = ["| id | actions (float32, all in [-1, 1]) | layout | in view when a point ... |", "|---|---|---|---|"]
    for env_id in ENV_IDS:
        config = default_config(env_id)
        actions = "`(v, omega, pan rate, tilt rate)`, the agent drives the head" if "action" in config else \
            "`(v, omega)`, the best-view tracker drives the head"
        if "layout" not in config:
            layout = "one scenario (`scenario=`, default `paper_sim`)"
        elif config["layout"]["n_obstacles"] != [0, 0]:
            layout = "a random layout each reset, with box obstacles and plates inside the workspace"
        else:
            layout = "a random layout each reset"
        model = ("projects inside the image (the paper's model)" if config["visibility"]["model"] == "fov"
                 else "projects inside the image and is detectable (the camera model)")
        rows.append(f"| [`{env_id}`]({slug(env_id)}.rst) | {actions} | {layout} | {model} |")
    return "\n".join(rows) + "\n"
