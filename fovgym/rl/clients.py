"""What other RL libraries need from fovgym (docs/clients.md, "Use with other libraries").

rl-zoo3 reads its hyperparameters from a YAML file keyed by env id; fovgym ships one for its
v1 and v2 ids (``configs/rl_zoo3.yml``: PPO with ``MultiInputPolicy``, which fovgym's Dict
observation needs, and ``normalize: true``). :data:`RL_ZOO3_CONF` is its path, in editable
and wheel installs alike, for rl-zoo3's ``-conf``::

    python -m rl_zoo3.train --algo ppo --env fovgym/FovNav-v2 --gym-packages fovgym \\
        -conf "$(python -c 'import fovgym.rl.clients as c; print(c.RL_ZOO3_CONF)')"

This module imports neither rl-zoo3 nor SB3.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

import yaml

RL_ZOO3_FILE = "rl_zoo3.yml"
"""The file's name in :mod:`fovgym.configs` (``.yml``: the recipe loader lists ``*.yaml`` only)."""


def rl_zoo3_conf() -> Path:
    """The path of the shipped rl-zoo3 hyperparameter file (``configs/rl_zoo3.yml``)."""
    return Path(str(resources.files("fovgym.configs") / RL_ZOO3_FILE))   # a regular folder in both installs


RL_ZOO3_CONF: str = str(rl_zoo3_conf())
""":func:`rl_zoo3_conf` as a string, for ``-conf``."""


def rl_zoo3_hyperparams(env_id: str) -> dict[str, Any]:
    """The hyperparameters the file holds for ``env_id`` (as rl-zoo3 reads them: YAML, the
    strings such as ``policy_kwargs`` not evaluated).

    Raises:
        KeyError: ``env_id`` has no entry; the message lists the ids that have one.
    """
    entries = yaml.safe_load(rl_zoo3_conf().read_text(encoding="utf-8"))
    if env_id not in entries:
        raise KeyError(f"{env_id}: not in {RL_ZOO3_CONF}; its env ids: {', '.join(entries)}")
    return dict(entries[env_id])
