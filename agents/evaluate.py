"""Evaluate policies on the same scenarios and seeds: ``python agents/evaluate.py rna_planner
straight runs/ppo/<run>`` (also ``fovgym eval``).

A policy is named by a spec:

- ``rna_planner`` or ``straight``: the planners of :mod:`fovgym.planners`;
- a PPO run directory (its ``final_model.zip`` + ``vecnormalize.pkl``, or its newest
  complete checkpoint, and its ``config.yaml``) or a model zip (stats and env config found
  next to it, see :func:`find_policy_files`);
- ``shipped`` (or ``shipped:<name>``): a policy shipped in ``fovgym/policies/``;
- any of these prefixed with ``label=`` to name the policy in the tables.

Every policy runs one episode per (scenario, seed). A PPO policy gets an env with its
training env id (``FovNav-v0`` for a fixed scenario when it was trained on
``FovNavRandom-v0``) and the observation settings it was trained with (the rest of the env config, rewards included,
is the evaluation's, so returns are comparable); the planners use the evaluation's env.

Per policy (over all episodes): success rate; collision rate (a collision or leaving the
workspace); mean path length (m, the driven trajectory); SPL = mean of S_i l_i /
max(p_i, l_i) with l_i the length of the RNA planner's planned path from the same start;
the rate of successes with every feature point in view at every step; the fraction of
steps with every feature point in the image (all four margins >= 0); the
smallest pixel margin seen; the mean cost per episode (sum of ``info["cost"]``); the mean
time to goal (s, successful episodes); the mean return.

Outputs in ``--out`` (each written atomically): ``summary.csv``, ``summary.json`` (with
every episode), ``summary.md`` (the Markdown table) and per scenario the figures
``trajectories_<scenario>.png`` (every policy's trajectories over the RNA map; for random
layouts one small map each for the first six seeds whose straight line crosses RNA) and
``margins_<scenario>.png`` (the four pixel margins over time per policy, first seed;
fixed scenarios only);
with ``--gif`` also ``camera_<scenario>_<policy>.gif`` per policy (the camera view beside
the top-down map, first seed).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import pickle
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Protocol, Sequence

import gymnasium as gym
import numpy as np
import yaml

if __package__ in (None, ""):                          # run as a script: make `agents` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import fovgym  # noqa: E402,F401  (registers the envs)
from fovgym.envs import FOVNAV_ID, FOVNAV_RANDOM_ID  # noqa: E402
from fovgym.errors import ScenarioError  # noqa: E402
from fovgym.planners import PLANNERS, NoPathError, RNAPlanner  # noqa: E402
from fovgym.video import write_gif  # noqa: E402

DEFAULT_ENV = "fovgym/FovNav-v0"
RANDOM_SCENARIO = "random"
"""The scenario name of random layouts (``fovgym/FovNavRandom-v0``): a new layout per seed."""
SHIPPED = Path(fovgym.__file__).resolve().parent / "policies"
"""Folder of the shipped policies: <name>.zip, <name>.vecnormalize.pkl, <name>.yaml."""


class Policy(Protocol):
    """What the evaluation needs from a policy bound to one env."""

    def act(self, obs: Any) -> np.ndarray: ...


# ================================================================================ PPO policies
@dataclass(frozen=True)
class PolicyFiles:
    """A trained PPO policy on disk: model zip, VecNormalize stats, env settings (may be {})."""

    model: Path
    stats: Path | None
    env: dict


def _read_env_settings(config_path: Path) -> dict:
    data = yaml.safe_load(config_path.read_text()) or {}
    return dict(data.get("env", {}))


def find_policy_files(spec: str | Path) -> PolicyFiles:
    """Locate model, stats and env settings for a run directory or a model zip.

    Run directory: ``final_model.zip`` + ``vecnormalize.pkl`` (else the newest complete
    checkpoint) and ``config.yaml``. Zip ``x.zip``: stats from ``x.vecnormalize.pkl``,
    ``best_vecnormalize.pkl`` (for ``best_model.zip``) or ``vecnormalize.pkl`` beside it;
    env settings from ``x.yaml`` or the ``config.yaml`` of its folder or the folder above.
    """
    path = Path(spec)
    if path.is_dir():
        model, stats = path / "final_model.zip", path / "vecnormalize.pkl"
        if not model.is_file():
            from agents.train_ppo import latest_checkpoint
            found = latest_checkpoint(path)
            if found is None:
                raise FileNotFoundError(f"{path}: no final_model.zip and no complete checkpoint")
            model, stats = found.model, found.stats
        config = path / "config.yaml"
        return PolicyFiles(model, stats if stats.is_file() else None,
                           _read_env_settings(config) if config.is_file() else {})
    if path.suffix != ".zip" or not path.is_file():
        raise FileNotFoundError(f"{spec}: expected a PPO run directory or a model .zip")
    candidates = [path.with_name(f"{path.stem}.vecnormalize.pkl"),
                  path.with_name(path.stem.replace("model", "vecnormalize") + ".pkl"),
                  path.with_name("vecnormalize.pkl")]
    stats = next((c for c in candidates if c.is_file()), None)
    env: dict = {}
    for config in (path.with_suffix(".yaml"), path.parent / "config.yaml", path.parent.parent / "config.yaml"):
        if config.is_file():
            env = _read_env_settings(config)
            break
    return PolicyFiles(path, stats, env)


class PPOPolicy:
    """A trained SB3 PPO policy: normalises the observation with the training stats and
    acts deterministically.

    Args:
        files: see :func:`find_policy_files`.
        device: torch device.
    """

    def __init__(self, files: PolicyFiles, device: str = "cpu"):
        from stable_baselines3 import PPO
        self.files = files
        self.model = PPO.load(str(files.model), device=device)
        self.stats = None
        if files.stats is not None:
            with open(files.stats, "rb") as fh:
                self.stats = pickle.load(fh)
            self.stats.training = False

    def check_env(self, env: gym.Env) -> None:
        """Raise ValueError when ``env``'s spaces differ from the ones the policy was trained on."""
        want, have = self.model.observation_space, env.observation_space
        if isinstance(want, gym.spaces.Dict) and isinstance(have, gym.spaces.Dict):
            mismatch = {k: (want[k].shape if k in want.spaces else None, have[k].shape if k in have.spaces else None)
                        for k in set(want.spaces) | set(have.spaces)
                        if k not in want.spaces or k not in have.spaces or want[k].shape != have[k].shape}
        else:
            mismatch = {} if want.shape == have.shape else {"obs": (want.shape, have.shape)}
        if mismatch or self.model.action_space.shape != env.action_space.shape:
            raise ValueError(f"{self.files.model}: trained on other spaces than the env's "
                             f"(observation key: (trained, env) shapes {mismatch}; actions "
                             f"{self.model.action_space.shape} vs {env.action_space.shape}); "
                             "evaluate it with the observation config it was trained with")

    def act(self, obs: Any) -> np.ndarray:
        if self.stats is not None:
            obs = self.stats.normalize_obs(obs)
        action, _ = self.model.predict(obs, deterministic=True)
        return np.asarray(action, dtype=np.float32)


# ================================================================================ specs
@dataclass
class PolicySpec:
    """One policy to evaluate: its label, the env settings it needs, and how to build it."""

    label: str
    spec: str
    env_id: str | None = None                    # None: the evaluation's env id
    observation: dict | None = None              # observation config the policy needs
    build: Callable[[gym.Env], Policy] | None = None


def _planner_spec(label: str, name: str, planner_kwargs: Mapping[str, Any]) -> PolicySpec:
    kwargs = dict(planner_kwargs) if name == RNAPlanner.name else {}
    return PolicySpec(label, name, build=lambda env: PLANNERS[name](env.unwrapped, **kwargs))


def _ppo_spec(label: str, spec: str, files: PolicyFiles) -> PolicySpec:
    env = files.env
    observation = dict(env.get("config", {}).get("observation", {})) if env else None
    policy = PPOPolicy(files)

    def build(e: gym.Env) -> Policy:
        policy.check_env(e)
        return policy
    return PolicySpec(label, spec, env_id=env.get("id") if env else None, observation=observation, build=build)


def shipped_policies() -> list[str]:
    """Names of the policies in ``fovgym/policies/`` (``<name>.zip``)."""
    return sorted(p.stem for p in SHIPPED.glob("*.zip")) if SHIPPED.is_dir() else []


def parse_policy(text: str, planner_kwargs: Mapping[str, Any] | None = None) -> PolicySpec:
    """A :class:`PolicySpec` from ``[label=]spec`` (see the module doc)."""
    label, sep, spec = text.partition("=")
    if not sep:
        label, spec = "", text
    if spec in PLANNERS:
        return _planner_spec(label or spec, spec, planner_kwargs or {})
    if spec == "shipped" or spec.startswith("shipped:"):
        names = shipped_policies()
        name = spec.partition(":")[2] or (names[0] if names else "")
        if name not in names:
            raise FileNotFoundError(f"{spec}: no such shipped policy in {SHIPPED} (have: {names or 'none'})")
        return _ppo_spec(label or f"ppo:{name}", spec, find_policy_files(SHIPPED / f"{name}.zip"))
    path = Path(spec)
    if path.exists():
        files = find_policy_files(path)
        default = f"ppo:{path.name if path.is_dir() else path.stem}"
        return _ppo_spec(label or default, spec, files)
    raise ScenarioError("policies", spec, f"unknown policy: expected one of {sorted(PLANNERS)}, 'shipped', "
                        "a PPO run directory or a model .zip (optionally label=spec)")


# ================================================================================ episodes
@dataclass
class Episode:
    """One episode of one policy. Lengths in m, times in s, margins in px."""

    policy: str
    scenario: str
    seed: int
    success: bool
    collision: bool
    steps: int
    path_length: float
    reference_length: float            # RNA planner's planned path length (nan: no path)
    spl: float
    in_view_fraction: float
    min_margin: float
    cost: float
    time_to_goal: float                # nan unless success
    ret: float
    error: str = ""
    trajectory: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)), repr=False)
    margins: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)), repr=False)
    times: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)

    def record(self) -> dict[str, Any]:
        """The scalar fields (for JSON/CSV)."""
        out = asdict(self)
        for key in ("trajectory", "margins", "times"):
            out.pop(key)
        return out


def run_episode(env: gym.Env, policy: Policy, seed: int, label: str, scenario: str,
                reference_length: float, frames: list[np.ndarray] | None = None) -> Episode:
    """Run one episode (reset with ``seed``) and measure it; a NoPathError ends it as a failure.
    With a ``frames`` list, ``env.render()`` (an ``rgb_array`` env) is appended after the
    reset and after every step."""
    obs, info = env.reset(seed=seed)
    record = (lambda: frames.append(env.render())) if frames is not None else (lambda: None)
    record()
    dt = 1.0 / env.unwrapped.config.world.control_hz
    traj, margins, costs = [info["pose"][:2]], [info["margins"]], []
    ret, steps, error = 0.0, 0, ""
    info_last = info
    try:
        while True:
            obs, reward, terminated, truncated, info_last = env.step(policy.act(obs))
            ret += float(reward)
            steps += 1
            traj.append(info_last["pose"][:2])
            margins.append(info_last["margins"])
            costs.append(float(info_last["cost"]))
            record()
            if terminated or truncated:
                break
    except NoPathError as exc:
        error = f"NoPathError: {exc}"
    traj_a, margins_a = np.array(traj), np.array(margins)
    success = bool(info_last.get("is_success", False)) and not error
    length = float(np.hypot(*np.diff(traj_a, axis=0).T).sum()) if len(traj_a) > 1 else 0.0
    step_margins = margins_a[1:] if steps else margins_a
    in_view = float(np.mean(np.array(costs) == 0.0)) if costs else float("nan")
    spl = (float(success) * reference_length / max(length, reference_length)
           if math.isfinite(reference_length) and reference_length > 0 else float("nan"))
    return Episode(policy=label, scenario=scenario, seed=seed, success=success,
                   collision=bool(info_last.get("collision", False) or info_last.get("out_of_workspace", False)),
                   steps=steps, path_length=length, reference_length=reference_length, spl=spl,
                   in_view_fraction=in_view, min_margin=float(step_margins.min()) if step_margins.size else float("nan"),
                   cost=float(sum(costs)), time_to_goal=steps * dt if success else float("nan"), ret=ret,
                   error=error, trajectory=traj_a, margins=margins_a, times=np.arange(len(traj_a)) * dt)


def reference_lengths(env: gym.Env, seeds: Sequence[int]) -> dict[int, float]:
    """Length (m) of the RNA planner's planned path from each seed's start (nan: no path)."""
    planner = RNAPlanner(env.unwrapped)
    out = {}
    for seed in seeds:
        env.reset(seed=seed)
        try:
            planner.reset()
            planner.act()
            out[seed] = float(planner.plan.length)
        except NoPathError:
            out[seed] = float("nan")
    return out


# ================================================================================ summary
SUMMARY_COLUMNS = ("policy", "episodes", "success_rate", "success_in_view_rate", "collision_rate",
                   "mean_path_length_m", "spl", "in_view_fraction", "min_margin_px", "mean_cost", "mean_time_to_goal_s", "mean_return")


def _mean(values: Sequence[float]) -> float:
    vals = [v for v in values if math.isfinite(v)]
    return float(np.mean(vals)) if vals else float("nan")


def summarise(episodes: Sequence[Episode]) -> list[dict[str, Any]]:
    """One row per policy (in the order first seen), see :data:`SUMMARY_COLUMNS`."""
    rows = []
    for label in dict.fromkeys(e.policy for e in episodes):
        eps = [e for e in episodes if e.policy == label]
        total_steps = sum(e.steps for e in eps)
        in_view = sum(e.in_view_fraction * e.steps for e in eps if e.steps) / total_steps if total_steps else math.nan
        rows.append({
            "policy": label, "episodes": len(eps),
            "success_rate": _mean([float(e.success) for e in eps]),
            "success_in_view_rate": _mean([float(e.success and e.cost == 0) for e in eps]),
            "collision_rate": _mean([float(e.collision) for e in eps]),
            "mean_path_length_m": _mean([e.path_length for e in eps]),
            "spl": _mean([e.spl if math.isfinite(e.spl) else 0.0 for e in eps]
                         if any(math.isfinite(e.reference_length) for e in eps) else []),
            "in_view_fraction": in_view,
            "min_margin_px": min((e.min_margin for e in eps if math.isfinite(e.min_margin)), default=math.nan),
            "mean_cost": _mean([e.cost for e in eps]),
            "mean_time_to_goal_s": _mean([e.time_to_goal for e in eps]),
            "mean_return": _mean([e.ret for e in eps]),
        })
    return rows


def markdown_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """The summary as a Markdown table."""
    head = ("| policy | episodes | success | success, all in view | collision | path m | SPL | all in view | min margin px "
            "| cost/ep | time to goal s | return |")
    lines = [head, "|" + "---|" * 12]
    for r in rows:
        def f(key: str, fmt: str) -> str:
            value = r[key]
            return "n/a" if isinstance(value, float) and not math.isfinite(value) else format(value, fmt)
        lines.append(f"| {r['policy']} | {r['episodes']} | {f('success_rate', '.0%')} "
                     f"| {f('success_in_view_rate', '.0%')} "
                     f"| {f('collision_rate', '.0%')} "
                     f"| {f('mean_path_length_m', '.2f')} | {f('spl', '.2f')} | {f('in_view_fraction', '.1%')} "
                     f"| {f('min_margin_px', '.1f')} | {f('mean_cost', '.1f')} | {f('mean_time_to_goal_s', '.1f')} "
                     f"| {f('mean_return', '.1f')} |")
    return "\n".join(lines) + "\n"


def _write_text_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)         # only left over when the write failed


def json_safe(value: Any) -> Any:
    """``value`` with numpy scalars as Python numbers and non-finite floats as None (strict JSON)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return json_safe(value.item())
    return value


def write_outputs(out: Path, rows: Sequence[Mapping[str, Any]], episodes: Sequence[Episode],
                  meta: Mapping[str, Any]) -> dict[str, Path]:
    """summary.csv, summary.json and summary.md in ``out`` (atomically)."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(SUMMARY_COLUMNS))
    writer.writeheader()
    writer.writerows(rows)
    paths = {"csv": out / "summary.csv", "json": out / "summary.json", "md": out / "summary.md"}
    _write_text_atomic(paths["csv"], buffer.getvalue())
    payload = {"meta": dict(meta), "summary": list(rows), "episodes": [e.record() for e in episodes]}
    _write_text_atomic(paths["json"], json.dumps(json_safe(payload), indent=2))
    _write_text_atomic(paths["md"], markdown_table(rows))
    return paths


# ================================================================================ figures
MARGIN_NAMES = ("left", "right", "top", "bottom")


def trajectory_figure(scenario, episodes: Sequence[Episode], path: Path, resolution: float = 0.05) -> Path:
    """Every policy's trajectories (all seeds, one colour per policy) over the RNA map."""
    from fovgym.plots import rna_map
    from fovgym.rna import analytic_rna, exact_rna
    paths: dict[str, np.ndarray] = {}
    for label in dict.fromkeys(e.policy for e in episodes):
        parts = []
        for e in episodes:
            if e.policy == label and len(e.trajectory):
                parts.extend([e.trajectory, np.full((1, 2), np.nan)])   # NaN breaks the line
        if parts:
            paths[label] = np.vstack(parts)
    return rna_map(scenario, exact_rna(scenario, resolution=resolution), analytic_rna(scenario), path, paths=paths)


LAYOUT_PANELS = 6
"""Random layouts in ``trajectories_random.png``."""


def layouts_trajectory_figure(env: gym.Env, episodes: Sequence[Episode], seeds: Sequence[int], path: Path) -> Path:
    """Every policy's trajectory on random layouts, one small map each: the first
    :data:`LAYOUT_PANELS` seeds whose straight start-goal segment crosses RNA (the layouts
    where policies differ), then the other seeds in order if there are too few."""
    from fovgym.layouts import crosses
    from fovgym.plots import layouts_figure
    crossing, clear = [], []
    for seed in seeds:
        env.reset(seed=seed)                      # the seed's layout (start, goal, markers)
        sc, region = env.unwrapped.scenario, env.unwrapped.region
        meets = bool(crosses(region, np.array([sc.start[:2]]), np.array([sc.goal]))[0])
        (crossing if meets else clear).append((seed, sc, region))
        if len(crossing) == LAYOUT_PANELS:
            break
    chosen = (crossing + clear)[:LAYOUT_PANELS]
    panels = [(sc, region, {e.policy: e.trajectory for e in episodes if e.seed == seed and len(e.trajectory)})
              for seed, sc, region in chosen]
    names = ", ".join(str(seed) for seed, _, _ in chosen)
    return layouts_figure(panels, path, title=f"random layouts whose straight start-goal line crosses RNA "
                                                 f"(seeds {names}): trajectories")


def margins_figure(episodes: Sequence[Episode], path: Path, width: int, height: int, title: str = "") -> Path:
    """The four pixel margins over time, one panel per policy (like the paper's Fig. 8(c, d))."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    firsts = {}
    for e in episodes:
        firsts.setdefault(e.policy, e)
    n = max(len(firsts), 1)
    fig, axes = plt.subplots(n, 1, figsize=(7.5, 2.4 * n + 0.6), dpi=110, squeeze=False)
    for ax, (label, e) in zip(axes[:, 0], firsts.items()):
        for k, name in enumerate(MARGIN_NAMES):
            ax.plot(e.times, e.margins[:, k], lw=1.5, label=name)
        ax.axhline(0.0, color="black", lw=0.8)
        low = min(float(np.nanmin(e.margins)) if e.margins.size else 0.0, 0.0)
        ax.set_ylim(max(low, -max(width, height)) - 20, max(width, height) / 2 + 20)
        ax.set_ylabel("margin (px)")
        outcome = "reached the goal" if e.success else ("collided" if e.collision else "did not reach the goal")
        ax.set_title(f"{label} (seed {e.seed}): smallest {e.min_margin:.0f} px, "
                     f"{e.in_view_fraction:.0%} of steps all in view, {outcome}", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=7, ncol=4)
    axes[-1, 0].set_xlabel("time (s)")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp)
    plt.close(fig)
    os.replace(tmp, path)
    return path


# ================================================================================ evaluation
@dataclass
class EvalResult:
    rows: list[dict[str, Any]]
    episodes: list[Episode]
    outputs: dict[str, Path]
    wall_time_s: float


def _file_part(text: str) -> str:
    """``text`` with every character other than letters, digits, ``-`` and ``_`` as ``_``."""
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in Path(text).name)


def env_id_for(env_id: str, scenario: str) -> str:
    """The env id to run ``scenario`` with: ``fovgym/FovNavRandom-v0`` is FovNav-v0 on
    random layouts, so a policy trained there runs a fixed scenario in FovNav-v0 (the other
    ids run random layouts themselves with ``scenario="random"``)."""
    if env_id == FOVNAV_RANDOM_ID and scenario != RANDOM_SCENARIO:
        return FOVNAV_ID
    return env_id


def _env_key(env_id: str, scenario: str, config: Mapping[str, Any]) -> str:
    return json.dumps([env_id, scenario, config], sort_keys=True, default=str)


def evaluate(policies: Sequence[str | PolicySpec], scenarios: Sequence[str] = ("paper_sim",),
             seeds: Sequence[int] = tuple(range(10)), out: str | Path = "runs/eval",
             env_id: str = DEFAULT_ENV, env_config: Mapping[str, Any] | None = None,
             planner_kwargs: Mapping[str, Any] | None = None, figures: bool = True,
             resolution: float = 0.05, verbose: bool = True, gif: bool = False) -> EvalResult:
    """Run every policy on every (scenario, seed) and write the outputs (see the module doc);
    with ``gif``, also ``camera_<scenario>_<policy>.gif`` (the camera view beside the map,
    first seed, every second step)."""
    t0 = time.perf_counter()
    out = Path(out)
    specs = [p if isinstance(p, PolicySpec) else parse_policy(p, planner_kwargs) for p in policies]
    labels = [s.label for s in specs]
    if len(set(labels)) != len(labels):
        raise ScenarioError("policies", "", f"policy labels must be unique, got {labels}; name them "
                            "with label=spec")
    base = dict(env_config or {})
    envs: dict[str, gym.Env] = {}
    episodes: list[Episode] = []
    outputs: dict[str, Path] = {}
    try:
        def env_for(spec: PolicySpec, scenario: str) -> gym.Env:
            config = dict(base)
            if spec.observation is not None:
                config["observation"] = spec.observation
            eid = env_id_for(spec.env_id or env_id, scenario)
            key = _env_key(eid, scenario, config)
            if key not in envs:
                envs[key] = gym.make(eid, scenario=scenario, config=config, render_mode="rgb_array")
            return envs[key]

        for scenario in scenarios:
            ref_env = env_for(PolicySpec("reference", "rna_planner"), scenario)
            refs = reference_lengths(ref_env, seeds)
            scenario_eps = []
            for spec in specs:
                env = env_for(spec, scenario)
                policy = spec.build(env)
                for i, seed in enumerate(seeds):
                    frames = [] if gif and i == 0 else None
                    ep = run_episode(env, policy, seed, spec.label, scenario, refs[seed], frames)
                    scenario_eps.append(ep)
                    if frames:
                        name = f"camera_{_file_part(scenario)}_{_file_part(spec.label)}"
                        outputs[name] = write_gif(frames, out / f"{name}.gif", env.metadata["render_fps"], every=2)
                    if verbose and ep.error:
                        print(f"{spec.label} {scenario} seed {seed}: {ep.error}", file=sys.stderr)
            episodes.extend(scenario_eps)
            if figures and scenario == RANDOM_SCENARIO:
                outputs["trajectories_random"] = layouts_trajectory_figure(
                    ref_env, scenario_eps, seeds, out / "trajectories_random.png")
            elif figures:
                sc = ref_env.unwrapped.scenario
                name = sc.name
                outputs[f"trajectories_{name}"] = trajectory_figure(sc, scenario_eps, out / f"trajectories_{name}.png",
                                                                    resolution)
                outputs[f"margins_{name}"] = margins_figure(scenario_eps, out / f"margins_{name}.png",
                                                            sc.camera.width, sc.camera.height,
                                                            title=f"{name}: pixel margins over time")
    finally:
        for env in envs.values():
            env.close()
    rows = summarise(episodes)
    meta = {"policies": [{"label": s.label, "spec": s.spec} for s in specs], "scenarios": list(scenarios),
            "seeds": list(seeds), "env_id": env_id, "env_config": base,
            "wall_time_s": round(time.perf_counter() - t0, 2)}
    outputs.update(write_outputs(out, rows, episodes, meta))
    return EvalResult(rows, episodes, outputs, time.perf_counter() - t0)


# ================================================================================ command line
def parse_seeds(text: str) -> list[int]:
    """``0-9``, ``0,3,5`` or ``10000-10099``."""
    out: list[int] = []
    for part in text.split(","):
        lo, sep, hi = part.partition("-")
        out.extend(range(int(lo), int(hi) + 1) if sep else [int(lo)])
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The command-line options (shared by this script and ``fovgym eval``)."""
    parser.add_argument("policies", nargs="*", default=None,
                        help="policy specs: rna_planner, straight, shipped[:name], a PPO run dir or .zip, "
                             "each optionally label=spec (default: rna_planner straight and the shipped policies)")
    parser.add_argument("--scenario", action="append", default=None, help="scenario (repeatable; default paper_sim)")
    parser.add_argument("--seeds", default="10000-10019", help="seeds, e.g. 0-9 or 1,2,3 (default: held-out 10000-10019)")
    parser.add_argument("--env", default=DEFAULT_ENV, help="env id")
    parser.add_argument("--env-config", default=None, help="env config overrides as YAML/JSON text")
    parser.add_argument("--safety-margin", type=float, default=None, help="RNA planner safety margin, m")
    parser.add_argument("--out", default="runs/eval", help="output folder")
    parser.add_argument("--no-figures", action="store_true", help="skip the figures")
    parser.add_argument("--gif", action="store_true",
                        help="also write camera_<scenario>_<policy>.gif (camera view and map, first seed)")


def default_policies() -> list[str]:
    return ["rna_planner", "straight"] + [f"shipped:{n}" for n in shipped_policies()]


def run_from_args(args: argparse.Namespace) -> EvalResult:
    env_config = yaml.safe_load(args.env_config) if args.env_config else None
    if env_config is not None and not isinstance(env_config, dict):
        raise ScenarioError("--env-config", "", "expected a mapping of config sections")
    planner_kwargs = {} if args.safety_margin is None else {"safety_margin": args.safety_margin}
    result = evaluate(args.policies or default_policies(), scenarios=args.scenario or ["paper_sim"],
                      seeds=parse_seeds(args.seeds), out=args.out, env_id=args.env, env_config=env_config,
                      planner_kwargs=planner_kwargs, figures=not args.no_figures, gif=args.gif)
    print(markdown_table(result.rows), end="")
    print(f"wrote {', '.join(str(p) for p in result.outputs.values())} ({result.wall_time_s:.1f} s)")
    return result


def main(argv: list[str] | None = None) -> int:
    from agents.script import script_main

    return script_main("evaluate", __doc__, add_arguments, run_from_args,
                       (ScenarioError, FileNotFoundError, ValueError), argv)


if __name__ == "__main__":
    sys.exit(main())
