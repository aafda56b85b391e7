"""Ray for the commands that need it (the ``[ray]`` extra): ``fovgym study`` and
``fovgym train --engine rllib``.

:func:`require_ray` imports Ray or says how to install it; :func:`ray_session` joins the
instance already running in this process, or connects to a cluster (``--address``), or
starts a local instance, and on leaving shuts down only what it started.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Iterator

from fovgym.core.errors import ConfigError


def require_ray(what: str) -> Any:
    """``import ray``, or a ConfigError saying that ``what`` needs the ``[ray]`` extra."""
    try:
        import ray  # optional: only the Ray commands need it
    except ImportError:
        raise ConfigError(what, "", "needs Ray: pip install 'fovgym[ray]' (in a venv of its own: ray[rllib] "
                          "pins gymnasium)") from None
    return ray


@dataclass(frozen=True)
class RaySession:
    """The Ray module in use, whether this session started it, and how long starting or
    connecting took, s."""

    ray: Any
    started_here: bool
    init_s: float


@contextmanager
def ray_session(what: str, address: str | None = None, num_cpus: int | None = None,
                log_to_driver: bool = False) -> Iterator[RaySession]:
    """Ray for ``what`` for the ``with`` block: the instance this process already runs, else
    the cluster at ``address`` (``HEAD:6379`` or ``auto``), else a new local instance of
    ``num_cpus`` CPUs (None: all). Shuts down on leaving only an instance or connection it
    made. ``log_to_driver``: print the workers' output here.

    Raises:
        ConfigError: Ray is not installed.
    """
    ray = require_ray(what)
    t0 = time.perf_counter()
    started_here = not ray.is_initialized()
    if started_here:
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": log_to_driver}
        if address:
            kwargs["address"] = address
        elif num_cpus is not None:
            kwargs["num_cpus"] = num_cpus
        ray.init(**kwargs)
    try:
        yield RaySession(ray, started_here, time.perf_counter() - t0)
    finally:
        if started_here:
            ray.shutdown()
