"""Exceptions raised by fovgym for bad user input."""

from __future__ import annotations


class ScenarioError(ValueError):
    """A scenario file, dict or env config is invalid.

    The message names the source (file or ``<dict>``), the key path such as
    ``markers[1].normal`` and what is allowed there.
    """

    def __init__(self, source: str, key: str, problem: str):
        self.source = source
        self.key = key
        self.problem = problem
        where = f"{source}: {key}" if key else source
        super().__init__(f"{where}: {problem}")
