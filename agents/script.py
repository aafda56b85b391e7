"""The shared command-line entry of the agents' scripts: parse, run, report errors."""

from __future__ import annotations

import argparse
import sys
from typing import Any, Callable


def script_main(prog: str, doc: str | None, add_arguments: Callable[[argparse.ArgumentParser], None],
                run_from_args: Callable[[argparse.Namespace], Any], errors: tuple[type[BaseException], ...],
                argv: list[str] | None = None) -> int:
    """Run ``run_from_args`` on parsed ``argv``; exit status 0, or 2 with a one-line
    ``prog: message`` on stderr for the expected ``errors`` (bad config, missing files)."""
    parser = argparse.ArgumentParser(prog=prog, description=(doc or prog).splitlines()[0])
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        run_from_args(args)
    except errors as exc:
        print(f"{prog}: {exc}", file=sys.stderr)
        return 2
    return 0
