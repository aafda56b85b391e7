"""Exceptions raised by fovgym for bad user input."""

from __future__ import annotations


class ConfigError(ValueError):
    """A config file, dict or argument is invalid (scenario, env config, layout settings,
    planner settings, training recipe).

    The message names the source (file, ``<dict>`` or what was being read), the key path
    such as ``markers[1].normal`` and what is allowed there.
    """

    def __init__(self, source: str, key: str, problem: str):
        self.source = source
        self.key = key
        self.problem = problem
        where = f"{source}: {key}" if key else source
        super().__init__(f"{where}: {problem}")

    def __reduce__(self):
        """Rebuild from the three arguments: ``copy.copy`` and pickling (Ray copies and
        pickles a trial's exception) would otherwise call ``__init__`` with the message only."""
        return type(self), (self.source, self.key, self.problem)


class ScenarioError(ConfigError):
    """A scenario (a YAML file, a dict of the schema) is invalid."""


class EnvConfigError(ScenarioError):
    """An env config (``gym.make(..., config=...)``, ``reset(options=...)``) is invalid: the
    message names the env id's config and the key. A subclass of :class:`ScenarioError` for
    one release, for code that caught that for config mistakes too (fovgym 0.1 raised it)."""
