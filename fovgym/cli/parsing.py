"""The plumbing every ``fovgym`` verb shares: the help formatter, the parser whose mistakes are
one line, the :class:`Command` record, the errors reported as one line, and the reading of
``--env-config`` text. Nothing heavy is imported here (no PyBullet, torch, SB3, Ray), so
arguments are checked before any of them load."""

from __future__ import annotations

import argparse
import shlex
import sys
from dataclasses import dataclass
from typing import Any, Callable

from fovgym.core.errors import ConfigError


def expected_errors() -> tuple[type[BaseException], ...]:
    """Errors reported as one line (exit status 2) instead of a traceback (Gymnasium's own
    errors are added when Gymnasium is loaded: an unknown env id is one)."""
    found: tuple[type[BaseException], ...] = (ConfigError, FileNotFoundError, FileExistsError, ValueError)
    gym = sys.modules.get("gymnasium")
    return found + ((gym.error.Error,) if gym is not None else ())


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Each option's default after its help, unless the help already speaks of it or there is
    nothing to show (None, False, "", []); in descriptions and epilogs, paragraphs are
    wrapped and blocks with indented lines (lists, examples) kept as written."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if ("default" in text or default is None or default is False or default is argparse.SUPPRESS
                or (isinstance(default, (str, list)) and not default)):
            return text
        return super()._get_help_string(action)

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        blocks = []
        for block in text.split("\n\n"):
            if any(line.startswith(" ") for line in block.splitlines()):
                blocks.append(indent + block.replace("\n", "\n" + indent))
            else:
                blocks.append(super()._fill_text(block, width, indent))
        return "\n\n".join(blocks)


class ArgumentParser(argparse.ArgumentParser):
    """argparse with :class:`HelpFormatter` and one-line errors, ``prog: message (usage:
    prog verb --help)`` with exit status 2, as every other mistake is reported."""

    def __init__(self, *args: Any, epilog_factory: Callable[[], str] | None = None, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)
        self._epilog_factory = epilog_factory

    def format_help(self) -> str:
        """The help, with the epilog of ``epilog_factory`` (if any) made now: only ``--help``
        pays for it."""
        if self._epilog_factory is not None:
            self.epilog = self._epilog_factory()
        return super().format_help()

    def error(self, message: str):
        self.exit(2, f"{self.prog.split()[0]}: {message} (usage: {self.prog} --help)\n")


@dataclass(frozen=True)
class Command:
    """One command: the one-line help of the command list, the description its own
    ``--help`` starts with, argument adder and runner of the parsed arguments (which also
    gets the program name the command was started as, for provenance)."""

    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace, str], Any]
    description: str = ""
    epilog: str = ""
    epilog_factory: Callable[[], str] | None = None
    """Makes the epilog when ``--help`` is printed (for one read from files)."""

    def add_to(self, sub: "argparse._SubParsersAction", name: str) -> argparse.ArgumentParser:
        """Add this command as sub-command ``name`` of a parser's ``sub``-parsers."""
        parser = sub.add_parser(name, help=self.help, description=self.description or self.help,
                                epilog=self.epilog or None, epilog_factory=self.epilog_factory)
        self.add_arguments(parser)
        return parser


def parse_env_config(text: str | None, flag: str = "--env-config") -> dict | None:
    """A config mapping given as YAML/JSON text on the command line (None when empty)."""
    import yaml

    if not text:
        return None
    value = yaml.safe_load(text)
    if not isinstance(value, dict):
        raise ConfigError(flag, "", f"expected a mapping of config sections as YAML/JSON text, got {text!r}")
    return value


def command_line(prog: str) -> str:
    """The command line that started this process, as ``prog args...`` (for provenance):
    ``prog`` names the program (``fovgym``, ``python agents/train_ppo.py``), the arguments
    (the sub-command included) are this process's."""
    return " ".join([prog, *(shlex.quote(a) for a in sys.argv[1:])])


