"""Evaluate policies on the same scenarios and seeds: ``fovgym eval rna_planner straight
runs/ppo/<run>`` (or ``python agents/evaluate.py ...``).

A policy is named by a spec (:mod:`fovgym.rl.policy_specs`: planners, SB3 and RLlib runs,
shipped policies, ``shielded:<spec>``, each optionally ``label=spec``). A shipped policy is
labelled ``<name>`` and shown with the display name of its YAML (``PPO, RNA channel
(ppo_random)``); a shielded one ``shielded:<label>``.

Every policy runs one episode per (scenario, seed). A PPO policy gets an env with its
training env id (``FovNav-v0`` for a fixed scenario when it was trained on
``FovNavRandom-v0``) and the observation and action settings it was trained with
(:data:`fovgym.rl.policy_specs.INTERFACE_SECTIONS`; the rest of the env config, rewards
included, is the evaluation's, so returns are comparable); the planners use the
evaluation's env.

Per policy (over all episodes, :mod:`fovgym.rl.summary`): success rate; collision rate (a
collision or leaving the workspace); mean path length (m, the driven trajectory); SPL =
mean of S_i l_i / max(p_i, l_i) with l_i the length of the RNA planner's planned path from
the same start; the rate of successes with every feature point in view at every step; the
fraction of steps with every feature point in the image (all four margins >= 0); the
smallest pixel margin seen (steps with a point behind the camera are counted apart); the
mean cost per episode (sum of ``info["cost"]``); the mean time to goal (s, successful
episodes); the mean return.

Outputs in ``out`` (each written atomically): ``summary.csv``, ``summary.json`` (with
every episode), ``summary.md`` (the Markdown table) and per scenario the figures
``trajectories_<scenario>.png`` and ``margins_<scenario>.png`` (:mod:`fovgym.rl.result_figures`);
with ``gif`` also ``camera_<scenario>_<policy>.gif`` per policy (the camera view beside the
top-down map, first seed).
"""

from __future__ import annotations

import contextlib
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import gymnasium as gym

import fovgym  # noqa: F401  (registers the envs)
from fovgym.core import progress
from fovgym.core.errors import ConfigError
from fovgym.envs import (
    DEFAULT_ENV_ID,
    FOVNAV_ID,
    FOVNAV_RANDOM_ID,
    FOVNAV_RANDOM_V1_ID,
    FOVNAV_RANDOM_V2_ID,
    FOVNAV_V1_ID,
    FOVNAV_V2_ID,
    env_version,
)
from fovgym.figures.video import write_gif
from fovgym.planners import RNAPlanner
from fovgym.rl.detector_view import DetectorView, check_visibility
from fovgym.rl.episode import Episode, reference_lengths, run_episode
from fovgym.rl.policy import shipped_policies
from fovgym.rl.policy_specs import PolicySpec, parse_policy
from fovgym.rl.result_figures import layouts_trajectory_figure, margins_figure, trajectory_figure
from fovgym.rl.summary import summarise, write_outputs

DEFAULT_ENV = DEFAULT_ENV_ID
RANDOM_SCENARIO = "random"
"""The scenario name of random layouts (``fovgym/FovNavRandom-v0``): a new layout per seed."""


@dataclass
class EvalResult:
    rows: list[dict[str, Any]]
    episodes: list[Episode]
    outputs: dict[str, Path]
    wall_time_s: float


def _file_part(text: str) -> str:
    """``text`` with every character other than letters, digits, ``-`` and ``_`` as ``_``."""
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in Path(text).name)


FIXED_LAYOUT_IDS = {FOVNAV_RANDOM_ID: FOVNAV_ID, FOVNAV_RANDOM_V1_ID: FOVNAV_V1_ID, FOVNAV_RANDOM_V2_ID: FOVNAV_V2_ID}
"""The id that runs one fixed scenario with the same model as each random-layout id."""


def env_id_for(env_id: str, scenario: str) -> str:
    """The env id to run ``scenario`` with: ``fovgym/FovNavRandom-v*`` is FovNav-v* on
    random layouts, so a policy trained there runs a fixed scenario in FovNav-v* of the same
    version (the other ids run random layouts themselves with ``scenario="random"``)."""
    if env_id in FIXED_LAYOUT_IDS and scenario != RANDOM_SCENARIO:
        return FIXED_LAYOUT_IDS[env_id]
    return env_id


def check_versions(specs: Sequence[PolicySpec], env_id: str) -> None:
    """Refuse a trained policy whose training env has another version than ``env_id``: the
    versions differ in what counts as in view (v0 the paper's model, v1 the camera model),
    so such a policy would be measured on an env it was not made for, or silently run on its
    own version beside planners on another (ConfigError naming the policy and the way out)."""
    want = env_version(env_id)
    for spec in specs:
        if spec.env_id is not None and env_version(spec.env_id) != want:
            same = [f"shipped:{n}" for n in shipped_policies(want)]
            raise ConfigError("policies", spec.label,
                              f"trained on {spec.env_id} (v{env_version(spec.env_id)}), but this evaluation runs "
                              f"{env_id} (v{want}); evaluate it with --env on a v{env_version(spec.env_id)} id"
                              + (f", or use a v{want} policy: {', '.join(same)}" if same else ""))


def _env_key(env_id: str, scenario: str, config: Mapping[str, Any]) -> str:
    return json.dumps([env_id, scenario, config], sort_keys=True, default=str)


def evaluate(policies: Sequence[str | PolicySpec], scenarios: Sequence[str] = ("paper_sim",),
             seeds: Sequence[int] = tuple(range(10)), out: str | Path = "runs/eval",
             env_id: str = DEFAULT_ENV, env_config: Mapping[str, Any] | None = None,
             planner_kwargs: Mapping[str, Any] | None = None, figures: bool = True,
             resolution: float = 0.05, verbose: bool = True, gif: bool = False,
             visibility: str = "env") -> EvalResult:
    """Run every policy on every (scenario, seed) and write the outputs (see the module doc);
    with ``gif``, also ``camera_<scenario>_<policy>.gif`` (the camera view beside the map,
    first seed, every second step). ``visibility="detector"`` (v2 ids, the ``[vision]``
    extra) scores "in view" by OpenCV's detection of the AprilTags in the camera image
    instead of the env's model (:class:`fovgym.rl.detector_view.DetectorView`)."""
    t0 = time.perf_counter()
    check_visibility(visibility, env_id)
    out = Path(out)
    specs = [p if isinstance(p, PolicySpec) else parse_policy(p, planner_kwargs) for p in policies]
    check_versions(specs, env_id)
    labels = [s.label for s in specs]
    names = {s.label: s.display_name for s in specs if s.display_name}
    if len(set(labels)) != len(labels):
        raise ConfigError("policies", "", f"policy labels must be unique, got {labels}; name them "
                            "with label=spec")
    base = dict(env_config or {})
    envs: dict[str, gym.Env] = {}
    episodes: list[Episode] = []
    outputs: dict[str, Path] = {}
    with contextlib.ExitStack() as stack:
        stack.callback(lambda: [env.close() for env in envs.values()])
        bar = stack.enter_context(progress.task(
            f"evaluating {len(specs)} policies, {len(scenarios) * len(seeds)} episodes each",
            total=len(scenarios) * len(seeds) * len(specs), unit="episodes", show=verbose))

        def env_for(spec: PolicySpec, scenario: str) -> gym.Env:
            config = dict(base)
            config.update(spec.interface)
            eid = env_id_for(spec.env_id or env_id, scenario)
            key = _env_key(eid, scenario, config)
            if key not in envs:
                envs[key] = gym.make(eid, scenario=scenario, config=config, render_mode="rgb_array")
                if visibility == "detector":
                    envs[key] = DetectorView(envs[key])
            return envs[key]

        for scenario in scenarios:
            ref_env = env_for(PolicySpec("reference", RNAPlanner.name), scenario)
            refs = reference_lengths(ref_env, seeds)
            scenario_eps = []
            for spec in specs:
                env = env_for(spec, scenario)
                policy = spec.build(env)
                for i, seed in enumerate(seeds):
                    frames = [] if gif and i == 0 else None
                    ep = run_episode(env, policy, seed, spec.label, scenario, refs[seed], frames)
                    bar.advance()
                    scenario_eps.append(ep)
                    if frames:
                        name = f"camera_{_file_part(scenario)}_{_file_part(spec.label)}"
                        outputs[name] = write_gif(frames, out / f"{name}.gif", env.metadata["render_fps"], every=2)
                    if verbose and ep.error:
                        print(f"{spec.label} {scenario} seed {seed}: {ep.error}", file=sys.stderr)
            episodes.extend(scenario_eps)
            if figures and scenario == RANDOM_SCENARIO:
                outputs["trajectories_random"] = layouts_trajectory_figure(
                    ref_env, scenario_eps, seeds, out / "trajectories_random.png", names)
            elif figures:
                sc = ref_env.unwrapped.scenario
                name = sc.name
                outputs[f"trajectories_{name}"] = trajectory_figure(ref_env, scenario_eps,
                                                                    out / f"trajectories_{name}.png", resolution, names)
                outputs[f"margins_{name}"] = margins_figure(scenario_eps, out / f"margins_{name}.png",
                                                            sc.camera.width, sc.camera.height, names)
    rows = summarise(episodes, names)
    meta = {"policies": [{"label": s.label, "spec": s.spec, "display_name": s.display_name} for s in specs],
            "scenarios": list(scenarios), "seeds": list(seeds), "env_id": env_id, "env_config": base,
            "visibility": visibility,
            "wall_time_s": round(time.perf_counter() - t0, 2)}
    outputs.update(write_outputs(out, rows, episodes, meta))
    return EvalResult(rows, episodes, outputs, time.perf_counter() - t0)
