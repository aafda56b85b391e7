"""Progress of the waits a user meets: one line on stderr, with a bar, while layouts,
regions or evaluation episodes are being computed.

A :func:`task` shows nothing unless its work is still running after :data:`DELAY_S`
seconds, so cached work stays silent. Then, on stderr: a live line with a bar (rich) on a
terminal or in Jupyter; in a log or a pipe a start line ``fovgym: <what> ...`` and an end
line ``fovgym: <what>: done, 32/32 layouts in 25.1 s``. ``FOVGYM_PROGRESS=0`` (or ``off``,
``false``, ``no``) in the environment turns every task off. A task opened while another
is running in the same thread shows nothing of its own (an env reset inside an
evaluation): the outer line stands for it. Tasks wrap resets, pool builds and
evaluations, never an env step.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from contextlib import contextmanager
from typing import Any, Iterator

SWITCH = "FOVGYM_PROGRESS"
"""Environment variable: ``0``, ``off``, ``false`` or ``no`` turn progress output off."""
OFF_VALUES = frozenset({"0", "off", "false", "no"})
DELAY_S = 1.0
"""A task's line appears only when its work runs longer than this, s."""
PREFIX = "fovgym: "

_depth = threading.local()


def enabled() -> bool:
    """Whether progress is shown (the :data:`SWITCH` environment variable)."""
    return os.environ.get(SWITCH, "1").strip().lower() not in OFF_VALUES


class Task:
    """One piece of work of ``total`` items (None: unknown); :meth:`advance` after each."""

    def __init__(self, description: str, total: int | None, unit: str) -> None:
        self.description = PREFIX + description
        self.total = total
        self.unit = unit
        self.done = 0
        self.started = time.monotonic()
        self._lock = threading.Lock()
        self._live: Any = None          # rich Progress while a live line is shown
        self._task_id: Any = None
        self._shown = False
        self._finished = False

    def advance(self, n: int = 1) -> None:
        """``n`` more items are done."""
        self.done += n
        live = self._live
        if live is not None:
            live.update(self._task_id, completed=self.done)

    def show(self) -> None:
        """Start showing the line (the watcher calls this after :data:`DELAY_S`)."""
        with self._lock:
            if self._shown or self._finished:
                return
            self._shown = True
            from rich.console import Console
            console = Console(stderr=True)
            if console.is_terminal or console.is_jupyter:
                live = _live_progress(console, self.total is not None)
                self._task_id = live.add_task(self.description, total=self.total, completed=self.done)
                live.start()
                self._live = live
            else:
                _line(f"{self.description} ...")

    def finish(self) -> None:
        """End the line (if it was shown): the final bar, or the end line in a log."""
        with self._lock:
            self._finished = True
            if not self._shown:
                return
            if self._live is not None:
                self._live.update(self._task_id, completed=self.done)
                self._live.stop()
                return
            count = f"{self.done}/{self.total}" if self.total is not None else (f"{self.done}" if self.done else "")
            what = " ".join(part for part in (count, self.unit if count else "") if part)
            _line(f"{self.description}: done{', ' + what if what else ''} in {time.monotonic() - self.started:.1f} s")


class _Watcher:
    """One daemon thread for all tasks: shows each task still running after DELAY_S (a
    thread per task would cost ~0.1-0.5 ms per reset)."""

    def __init__(self) -> None:
        self.cond = threading.Condition()
        self.active: list[Task] = []
        self.thread: threading.Thread | None = None

    def add(self, t: Task) -> None:
        with self.cond:
            if self.thread is None:
                self.thread = threading.Thread(target=self._run, name="fovgym-progress", daemon=True)
                self.thread.start()
            self.active.append(t)
            self.cond.notify()

    def remove(self, t: Task) -> None:
        with self.cond:
            self.active.remove(t)

    def _run(self) -> None:
        while True:
            with self.cond:
                while not self.active:
                    self.cond.wait()
                now = time.monotonic()
                due = [t for t in self.active if not t._shown and now - t.started >= DELAY_S]
                waiting = [t.started + DELAY_S - now for t in self.active if not t._shown and t not in due]
                if not due:
                    self.cond.wait(min(waiting) if waiting else None)
                    continue
            for t in due:
                t.show()


_WATCHER = _Watcher()


def _after_fork() -> None:
    global _WATCHER
    _WATCHER = _Watcher()               # the parent's thread does not exist in the child


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork)


BAR_WIDTH = 16
"""Characters of the bar; the description takes what the terminal leaves and is cut first."""


def _live_progress(console: Any, bar: bool) -> Any:
    """The live line: spinner, description, bar, done/total, elapsed time. The description is
    the one column that shrinks (cut with an ellipsis), so the bar, the count and the time
    fit down to 60 columns."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
    from rich.table import Column

    text = TextColumn("{task.description}", table_column=Column(no_wrap=True, overflow="ellipsis", ratio=1))
    columns = [SpinnerColumn(), text]
    if bar:
        columns += [BarColumn(bar_width=BAR_WIDTH), MofNCompleteColumn(table_column=Column(no_wrap=True))]
    columns.append(TimeElapsedColumn(table_column=Column(no_wrap=True)))
    return Progress(*columns, console=console, transient=False, redirect_stdout=False, redirect_stderr=False,
                    expand=True)


def _line(text: str) -> None:
    try:
        print(text, file=sys.stderr, flush=True)
    except (OSError, ValueError):       # stderr closed: nothing to tell
        pass


@contextmanager
def task(description: str, total: int | None = None, unit: str = "", show: bool = True) -> Iterator[Task]:
    """Report the progress of the work in the ``with`` block (see the module doc).

    Args:
        description: what is being computed, shown after the prefix ``fovgym:``.
        total: items of work (a bar and ``done/total``), or None (a spinner).
        unit: the items' name in the end line, e.g. ``"layouts"``.
        show: False to show nothing (a caller's own switch, e.g. ``--no-progress``).
    """
    depth = getattr(_depth, "value", 0)
    current = Task(description, total, unit)
    live = show and depth == 0 and enabled()
    _depth.value = depth + 1
    watcher = _WATCHER
    if live:
        watcher.add(current)
    try:
        yield current
    finally:
        _depth.value = depth
        if live:
            watcher.remove(current)
            current.finish()


__all__ = ["DELAY_S", "SWITCH", "Task", "enabled", "task"]
