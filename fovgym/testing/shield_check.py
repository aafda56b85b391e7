"""The shield's claim checked on the native batched env (the motion model the shield
predicts with): N sub-envs driven by an action stream (:mod:`fovgym.testing.action_streams`), with
or without the shield, every step out of view counted, split by whether its episode
started in the safe set (at rest, the view of the backup plan safe; see :mod:`fovgym.shield`).
Used by ``tests/shield/`` and ``scripts/shield_measure.py``."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Mapping, Sequence

import gymnasium as gym
import numpy as np

from fovgym.shield.settings import ShieldConfig
from fovgym.shield.wrappers import RNAShieldVector, Shield
from fovgym.testing.action_streams import STREAMS, Aims, towards_nearest


@dataclass
class CheckCounts:
    """Counts of one run: ``steps`` (all sub-envs), ``out_of_view`` (steps with cost 1),
    ``out_of_view_safe_start`` (of those, in episodes that started in the safe set; the
    claim is 0), ``episodes`` started, ``unsafe_starts`` (episodes that did not start in the
    safe set), ``interventions`` (actions replaced), ``collisions`` (episodes that ended in a
collision or by leaving the workspace, as ``fovgym eval``'s collision column) and
``collisions_safe_start`` (of those, started in the safe set; the shield's rollouts test
both, so in the motion model the claim is 0), ``left_safe_set`` (below)."""

    steps: int = 0
    out_of_view: int = 0
    out_of_view_safe_start: int = 0
    episodes: int = 0
    unsafe_starts: int = 0
    interventions: int = 0
    collisions: int = 0
    collisions_safe_start: int = 0
    left_safe_set: int = 0
    """Steps after which a sub-env of a safe-start episode had no safe backup plan (the
    induction's claim in the motion model: 0; counted on shielded runs only)."""

    def as_dict(self) -> dict[str, int]:
        return asdict(self)


def run_batched(env_id: str, streams: "str | Sequence[str]", *, num_envs: int = 32, steps: int = 200, seed: int = 0,
                scenario: str | None = None, config: Mapping[str, Any] | None = None,
                shielded: "bool | Sequence[bool]" = True, settings: "ShieldConfig | Mapping | None" = None,
                max_episode_steps: int | None = None) -> "CheckCounts | dict[tuple[str, bool], CheckCounts]":
    """Drive ``num_envs`` sub-envs of the batched ``env_id`` for ``steps`` steps with the
    named stream (``uniform``, ``forward``, ``at_boundary``, ``at_obstacle``), shielded or not, from a reset
    with ``seed``: the counts (:class:`CheckCounts`). With several streams or shield modes
    (one env built for all), a dict by (stream, shielded)."""
    names = [streams] if isinstance(streams, str) else list(streams)
    modes = [shielded] if isinstance(shielded, bool) else list(shielded)
    for name in names:
        if name not in STREAMS:
            raise ValueError(f"streams: expected names among {sorted(STREAMS)}, got {name!r}")
    kwargs: dict[str, Any] = {"config": dict(config or {}), "autoreset_mode": "SameStep"}
    if scenario is not None:
        kwargs["scenario"] = scenario
    if max_episode_steps is not None:
        kwargs["max_episode_steps"] = max_episode_steps
    venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    wrapped = RNAShieldVector(venv, settings)
    out: dict[tuple[str, bool], CheckCounts] = {}
    try:
        for name in names:
            for mode in modes:
                before = wrapped.interventions
                counts = _drive(wrapped if mode else venv, wrapped.shield, STREAMS[name], steps, seed)
                counts.interventions = wrapped.interventions - before if mode else 0
                out[(name, mode)] = counts
    finally:
        wrapped.close()
    if isinstance(streams, str) and isinstance(shielded, bool):
        return out[(streams, shielded)]
    return out


def _drive(env: Any, probe: Shield, act: Any, steps: int, seed: int) -> CheckCounts:
    shielded = isinstance(env, RNAShieldVector)
    inner = env.unwrapped
    num_envs = inner.num_envs
    rng = np.random.default_rng(seed)
    counts = CheckCounts()
    env.reset(seed=seed)
    safe = probe.backup_safe(inner)
    counts.episodes, counts.unsafe_starts = num_envs, int(np.sum(~safe))
    dims = inner.single_action_space.shape[0]
    for _ in range(steps):
        poses = np.stack([inner._x, inner._y, inner._yaw], axis=1)
        bank = inner._bank
        _, _, dx, dy = bank.region_at(inner._slot, inner._x, inner._y)
        aims = Aims(np.stack([dx, dy], axis=1),
                    towards_nearest(poses, bank.rects[inner._slot, :, :2], bank.rect_valid[inner._slot]))
        actions = act(rng, poses, aims, dims).astype(np.float32)
        _, _, term, trunc, info = env.step(actions)
        cost = np.asarray(info["cost"], dtype=np.float64).copy()
        done = term | trunc
        if done.any():
            cost[done] = info["final_info"]["cost"][done]
        counts.steps += num_envs
        counts.out_of_view += int(cost.sum())
        counts.out_of_view_safe_start += int(cost[safe].sum())
        if done.any():
            final = info["final_info"]
            hit = done & (np.asarray(final["collision"], dtype=bool)
                          | np.asarray(final["out_of_workspace"], dtype=bool))
            counts.collisions += int(hit.sum())
            counts.collisions_safe_start += int(np.sum(hit & safe))
        if shielded or done.any():                # the invariant is the shield's claim: checked when shielded
            now = probe.backup_safe(inner)
        if shielded:
            counts.left_safe_set += int(np.sum(safe & ~done & ~now))
        if done.any():
            safe = np.where(done, now, safe)
            counts.episodes += int(done.sum())
            counts.unsafe_starts += int(np.sum(done & ~now))
    return counts
