"""Shipped data files (scenarios, training recipes) found through ``importlib.resources``.

The repository's top-level ``configs/`` is installed as the package ``fovgym.configs``
(``pyproject.toml`` maps it), so an editable install and a wheel read the same files and
git holds one copy. Names resolve like this: a shipped name (``paper_sim``, ``ppo``) or a
path to a YAML file.
"""

from __future__ import annotations

from enum import Enum
from importlib import resources
from pathlib import Path

from fovgym.core.errors import ConfigError


class DataKind(str, Enum):
    """A kind of shipped YAML file and the folder of ``fovgym.configs`` that holds it."""

    SCENARIO = "scenarios"
    RECIPE = ""

    @property
    def noun(self) -> str:
        return "scenario" if self is DataKind.SCENARIO else "training recipe"


def _folder(kind: DataKind):
    root = resources.files("fovgym.configs")
    return root / kind.value if kind.value else root


def shipped_names(kind: DataKind) -> list[str]:
    """Names (file stems) of the shipped YAML files of ``kind``, sorted."""
    folder = _folder(kind)
    if not folder.is_dir():
        return []
    return sorted(entry.name[:-5] for entry in folder.iterdir() if entry.name.endswith(".yaml"))


def resolve_yaml(name_or_path: "str | Path", kind: DataKind, error: type[ConfigError] = ConfigError) -> Path:
    """The file of a shipped name or a YAML path.

    Raises:
        error (a ConfigError): neither a file nor a shipped name; the message lists the
            shipped names.
    """
    path = Path(name_or_path)
    if path.is_file():
        return path
    text = str(name_or_path)
    if not path.suffix and "/" not in text:
        entry = _folder(kind) / f"{text}.yaml"
        if entry.is_file():
            return Path(str(entry))          # fovgym.configs is a regular folder in both installs
    shipped = ", ".join(shipped_names(kind)) or "(none found)"
    if path.suffix in (".yaml", ".yml"):
        raise error(text, "", f"file not found (expected a YAML {kind.noun} file; shipped names: {shipped})")
    raise error(text, "", f"no such shipped {kind.noun} or YAML file; shipped: {shipped}")
