"""Train PPO on a FovNav env: ``python agents/train_ppo.py --config configs/ppo.yaml``
(also ``fovgym train --config configs/ppo.yaml``).

Stable-Baselines3 PPO with ``MultiInputPolicy`` on the env's Dict observation, inside
``VecNormalize`` (observations and rewards), with ``n_envs`` envs in a ``SubprocVecEnv``
(``vec_env: subproc``, start method ``spawn``: PyBullet clients must not be forked) or a
``DummyVecEnv`` (``vec_env: dummy``: all envs in this process, stepped in turn; one env
always runs in a DummyVecEnv).

Run directory (``--run-dir``, default ``runs/ppo/<name>``)::

    config.yaml            the full config used (after command-line overrides)
    checkpoints/           step_<N>.zip, step_<N>.vecnormalize.pkl, step_<N>.json (manifest)
    eval/evaluations.npz   EvalCallback log: timesteps, returns, lengths, successes
    eval/best_model.zip    best evaluation so far, with eval/best_vecnormalize.pkl
    tb/                    TensorBoard logs (``tensorboard --logdir <run>/tb``)
    final_model.zip        the final model, with vecnormalize.pkl (the normalisation stats)
    summary.json           steps, wall time, steps/s, last evaluation

Checkpoints are written atomically: each file goes to a temporary name first and is moved
into place with ``os.replace``; the manifest (file names, sizes, SHA-256) comes last. On
``--resume RUN_DIR`` the newest checkpoint whose manifest matches its files is loaded
(model, stats, step count) and training continues for the remaining steps of the run's
``total_timesteps``; a half-written checkpoint (no manifest, or files that do not match
it) is skipped.

Evaluation uses held-out seeds: ``eval.seed``, ``eval.seed + 1``, ... (training episodes
draw their start noise from seeds ``seed + i`` of the training envs), the same seeds at
every evaluation.
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import io
import json
import os
import shlex
import sys
import time
import zipfile
from dataclasses import asdict, dataclass, field, fields
from enum import Enum
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import gymnasium as gym
import numpy as np
import yaml

if __package__ in (None, ""):                          # run as a script: make `agents` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import fovgym  # noqa: E402,F401  (registers the envs)
from fovgym.errors import ScenarioError  # noqa: E402
from fovgym.schema import Section  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
DEFAULT_CONFIG = REPO / "configs" / "ppo.yaml"
SOURCE = "PPO config"
CHECKPOINTS = "checkpoints"
MODEL_FILE = "final_model.zip"
STATS_FILE = "vecnormalize.pkl"
CONFIG_FILE = "config.yaml"


# ================================================================================ config
class VecEnvKind(str, Enum):
    """How ``n_envs > 1`` training envs run."""

    SUBPROC = "subproc"
    """one process per env (SB3 SubprocVecEnv, spawn): scales with free cores."""
    DUMMY = "dummy"
    """all envs in the training process, stepped in turn (SB3 DummyVecEnv): no
    inter-process traffic, and one policy call serves all envs; faster on 2 cores."""


@dataclass(frozen=True)
class EnvSettings:
    """Which env to train on.

    Attributes:
        id: Gymnasium id (``fovgym/FovNav-v0``, ``fovgym/FovNavPanTilt-v0``, ...).
        scenario: scenario name or YAML path passed to ``gym.make`` (None: the env's default).
        config: env config overrides (see :mod:`fovgym.envs.config`).
        max_episode_steps: time limit override, steps (None: the registered one).
    """

    id: str = "fovgym/FovNav-v0"
    scenario: str | None = "paper_sim"
    config: dict = field(default_factory=dict)
    max_episode_steps: int | None = None

    def make_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of ``gym.make`` (without the id)."""
        kwargs: dict[str, Any] = {"config": copy.deepcopy(self.config)}
        if self.scenario is not None:
            kwargs["scenario"] = self.scenario
        if self.max_episode_steps is not None:
            kwargs["max_episode_steps"] = self.max_episode_steps
        return kwargs


@dataclass(frozen=True)
class PPOSettings:
    """PPO hyperparameters (SB3 names; steps are per env unless said otherwise)."""

    learning_rate: float = 3e-4
    n_steps: int = 512
    batch_size: int = 128
    n_epochs: int = 10
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    net_arch: tuple[int, ...] = (64, 64)
    log_std_init: float = 0.0


@dataclass(frozen=True)
class NormalizeSettings:
    """VecNormalize settings."""

    norm_obs: bool = True
    norm_reward: bool = True
    clip_obs: float = 10.0
    clip_reward: float = 10.0


@dataclass(frozen=True)
class EvalSettings:
    """EvalCallback on held-out seeds ``seed, seed + 1, ..., seed + episodes - 1``.

    Attributes:
        freq: evaluate every this many total env steps (0: never).
        episodes: episodes per evaluation.
        seed: first held-out seed (keep it far from the training seeds).
    """

    freq: int = 10_000
    episodes: int = 10
    seed: int = 10_000


@dataclass(frozen=True)
class TrainConfig:
    """The whole training config (``configs/ppo.yaml``).

    Attributes:
        name: run name (default run directory ``runs/ppo/<name>``).
        seed: seed of the model and of the training envs (env i gets ``seed + i``).
        total_timesteps: step budget, total env steps over all envs.
        n_envs: parallel training envs.
        checkpoint_freq: checkpoint every this many total env steps.
        device: torch device (``cpu``: small MLPs gain nothing from a GPU).
        torch_threads: torch intra-op threads (0: torch's default). 1 is best for these
            small MLPs on a shared machine: more threads only contend with the env.
        progress_bar: show SB3's progress bar (tqdm + rich).
        vec_env: how more than one env runs: ``subproc`` or ``dummy`` (:class:`VecEnvKind`).
    """

    name: str = "ppo"
    seed: int = 0
    total_timesteps: int = 200_000
    n_envs: int = 2
    checkpoint_freq: int = 20_000
    device: str = "cpu"
    torch_threads: int = 1
    progress_bar: bool = True
    vec_env: str = VecEnvKind.SUBPROC.value
    env: EnvSettings = field(default_factory=EnvSettings)
    ppo: PPOSettings = field(default_factory=PPOSettings)
    normalize: NormalizeSettings = field(default_factory=NormalizeSettings)
    eval: EvalSettings = field(default_factory=EvalSettings)

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict (tuples as lists); :func:`parse_train_config` reads it back."""
        def plain(value: Any) -> Any:
            if isinstance(value, dict):
                return {k: plain(v) for k, v in value.items()}
            if isinstance(value, (list, tuple)):
                return [plain(v) for v in value]
            return value
        return plain(asdict(self))


def _read_dataclass(sec: Section, base: Any, custom: Mapping[str, Callable[[Section, str, Any], Any]] = {}) -> Any:
    """A copy of dataclass ``base`` with the keys of ``sec`` read with checks by field type."""
    values = {}
    for f in fields(base):
        default = getattr(base, f.name)
        if f.name in custom:
            values[f.name] = custom[f.name](sec, f.name, default)
        elif isinstance(default, bool):
            values[f.name] = sec.boolean(f.name, default)
        elif isinstance(default, int):
            values[f.name] = sec.integer(f.name, default, lo=0)
        elif isinstance(default, float):
            values[f.name] = sec.number(f.name, default)
        elif isinstance(default, str):
            values[f.name] = sec.string(f.name, default)
        else:
            raise TypeError(f"no reader for {type(base).__name__}.{f.name}")
    sec.done()
    return type(base)(**values)


def _optional_string(sec: Section, key: str, default: Any) -> str | None:
    value = sec.raw(key, default)
    if value is not None and not isinstance(value, str):
        raise sec.fail(key, f"expected a string or null, got {value!r}")
    return value


def _optional_positive_int(sec: Section, key: str, default: Any) -> int | None:
    value = sec.raw(key, default)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise sec.fail(key, f"expected an integer >= 1 or null, got {value!r}")
    return value


def _mapping(sec: Section, key: str, default: Any) -> dict:
    value = sec.raw(key, default)
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise sec.fail(key, f"expected a mapping (the env config), got {type(value).__name__}")
    return copy.deepcopy(dict(value))


def _net_arch(sec: Section, key: str, default: Any) -> tuple[int, ...]:
    value = sec.raw(key, list(default))
    if not isinstance(value, (list, tuple)) or not value or \
            not all(isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in value):
        raise sec.fail(key, f"expected a non-empty list of layer widths >= 1, got {value!r}")
    return tuple(int(v) for v in value)


def _positive(sec: Section, key: str, default: Any) -> int:
    return sec.integer(key, default, lo=1)


def parse_train_config(data: Mapping[str, Any] | None = None, source: str = SOURCE) -> TrainConfig:
    """A :class:`TrainConfig` from a nested dict; unknown keys and bad values raise
    :class:`fovgym.ScenarioError` naming the key path."""
    root = Section({} if data is None else data, source)
    base = TrainConfig()
    parts = {
        "env": _read_dataclass(root.section("env", {}), base.env,
                               {"scenario": _optional_string, "config": _mapping,
                                "max_episode_steps": _optional_positive_int}),
        "ppo": _read_dataclass(root.section("ppo", {}), base.ppo,
                               {"net_arch": _net_arch, "n_steps": _positive, "batch_size": _positive,
                                "n_epochs": _positive}),
        "normalize": _read_dataclass(root.section("normalize", {}), base.normalize),
        "eval": _read_dataclass(root.section("eval", {}), base.eval, {"episodes": _positive}),
    }
    top = {}
    for f in fields(base):
        if f.name in parts:
            continue
        default = getattr(base, f.name)
        if f.name in ("total_timesteps", "n_envs", "checkpoint_freq"):
            top[f.name] = root.integer(f.name, default, lo=1)
        elif isinstance(default, bool):
            top[f.name] = root.boolean(f.name, default)
        elif isinstance(default, int):
            top[f.name] = root.integer(f.name, default, lo=0)
        elif f.name == "vec_env":
            top[f.name] = root.string(f.name, default, choices=[k.value for k in VecEnvKind])
        else:
            top[f.name] = root.string(f.name, default)
    root.done()
    return TrainConfig(**top, **parts)


def load_train_config(path: str | Path | None = None, overrides: Sequence[str] = ()) -> TrainConfig:
    """Read a YAML training config (default ``configs/ppo.yaml``) and apply ``key.path=value``
    overrides (values parsed as YAML, e.g. ``env.config.observation.rna=none``)."""
    path = Path(path) if path is not None else DEFAULT_CONFIG
    if not path.is_file():
        raise ScenarioError(str(path), "", "no such training config file")
    data = yaml.safe_load(path.read_text()) or {}
    return parse_train_config(apply_overrides(data, overrides, str(path)), source=str(path))


def apply_overrides(data: Mapping[str, Any], overrides: Sequence[str], source: str = SOURCE) -> dict:
    """A copy of ``data`` with ``dotted.key=value`` overrides set (value parsed as YAML)."""
    out = copy.deepcopy(dict(data))
    for item in overrides:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise ScenarioError(source, item, "expected an override of the form key.path=value")
        node = out
        parts = key.split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ScenarioError(source, key, f"{part!r} is not a section")
        node[parts[-1]] = yaml.safe_load(text)
    return out


# ================================================================================ envs
class SeedCycle(gym.Wrapper):
    """Resets with the seeds ``seeds[0], seeds[1], ...`` in turn (ignoring the caller's seed),
    so every evaluation sees the same held-out episodes; :meth:`restart` starts over."""

    def __init__(self, env: gym.Env, seeds: Sequence[int]):
        super().__init__(env)
        self.seeds = [int(s) for s in seeds]
        self._next = 0

    def restart(self) -> None:
        self._next = 0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        seed = self.seeds[self._next % len(self.seeds)]
        self._next += 1
        return self.env.reset(seed=seed, options=options)


def make_env_fn(settings: EnvSettings, rank: int = 0, seeds: Sequence[int] | None = None) -> Callable[[], gym.Env]:
    """A picklable factory of one monitored env (for the vec envs)."""
    def build() -> gym.Env:
        import fovgym  # noqa: F401  (registers the envs in a spawned process)
        from stable_baselines3.common.monitor import Monitor
        env = gym.make(settings.id, **settings.make_kwargs())
        env = Monitor(env, info_keywords=("is_success",))
        return SeedCycle(env, seeds) if seeds is not None else env
    return build


def make_vec_env(cfg: TrainConfig, n_envs: int | None = None):
    """Training vec env: ``cfg.vec_env`` for more than one env (SubprocVecEnv with spawn,
    or DummyVecEnv), a DummyVecEnv for one; env i is seeded with ``cfg.seed + i``."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv
    n = cfg.n_envs if n_envs is None else n_envs
    fns = [make_env_fn(cfg.env, i) for i in range(n)]
    subproc = n > 1 and VecEnvKind(cfg.vec_env) is VecEnvKind.SUBPROC
    venv = SubprocVecEnv(fns, start_method="spawn") if subproc else DummyVecEnv(fns)
    venv.seed(cfg.seed)
    return venv


def make_eval_env(cfg: TrainConfig):
    """One env cycling through the held-out seeds, wrapped like the training env."""
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
    seeds = list(range(cfg.eval.seed, cfg.eval.seed + cfg.eval.episodes))
    venv = DummyVecEnv([make_env_fn(cfg.env, 0, seeds)])
    return VecNormalize(venv, training=False, norm_obs=cfg.normalize.norm_obs, norm_reward=False,
                        clip_obs=cfg.normalize.clip_obs)


# ================================================================================ files
def read_eval_log(path: Path) -> dict[str, np.ndarray] | None:
    """The EvalCallback log at ``path``, or None when it is missing or unreadable.

    SB3's EvalCallback writes the log in place with ``np.savez``, so a kill during that
    write leaves a torn file: it is ignored (the history is lost, the run goes on)."""
    try:
        with np.load(path) as data:
            log = {name: data[name] for name in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile):
        return None
    needed = ("timesteps", "results", "ep_lengths")
    return log if all(k in log for k in needed) else None


def write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and ``os.replace``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def model_bytes(model) -> bytes:
    buffer = io.BytesIO()
    model.save(buffer)
    return buffer.getvalue()


def stats_bytes(vec_normalize) -> bytes:
    import pickle
    return pickle.dumps(vec_normalize)


def save_model_and_stats(model, vec_normalize, model_path: Path, stats_path: Path) -> dict[str, dict]:
    """Save both atomically; returns {file name: {bytes, sha256}}."""
    files = {}
    for path, data in ((model_path, model_bytes(model)), (stats_path, stats_bytes(vec_normalize))):
        write_atomic(path, data)
        files[path.name] = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
    return files


def save_checkpoint(run_dir: Path, model, vec_normalize) -> Path:
    """Checkpoint at ``model.num_timesteps``: model, stats, then the manifest (atomic each)."""
    folder = Path(run_dir) / CHECKPOINTS
    stem = f"step_{model.num_timesteps:010d}"
    files = save_model_and_stats(model, vec_normalize, folder / f"{stem}.zip", folder / f"{stem}.vecnormalize.pkl")
    manifest = {"num_timesteps": int(model.num_timesteps), "files": files, "time": time.time()}
    write_atomic(folder / f"{stem}.json", json.dumps(manifest, indent=2).encode())
    return folder / f"{stem}.zip"


@dataclass(frozen=True)
class Checkpoint:
    """A complete checkpoint: model zip, VecNormalize stats and its step count."""

    model: Path
    stats: Path
    num_timesteps: int


def _manifest_ok(manifest_path: Path) -> Checkpoint | None:
    try:
        manifest = json.loads(manifest_path.read_text())
        files = manifest["files"]
        stem = manifest_path.stem
        model, stats = manifest_path.with_name(f"{stem}.zip"), manifest_path.with_name(f"{stem}.vecnormalize.pkl")
        for path in (model, stats):
            data = path.read_bytes()
            entry = files[path.name]
            if len(data) != entry["bytes"] or hashlib.sha256(data).hexdigest() != entry["sha256"]:
                return None
        return Checkpoint(model, stats, int(manifest["num_timesteps"]))
    except (OSError, ValueError, KeyError, TypeError):
        return None


def checkpoint_at(run_dir: Path, num_timesteps: int) -> Checkpoint | None:
    """The complete checkpoint of ``run_dir`` at ``num_timesteps`` steps, or None."""
    return _manifest_ok(Path(run_dir) / CHECKPOINTS / f"step_{num_timesteps:010d}.json")


def complete_checkpoints(run_dir: Path) -> list[Checkpoint]:
    """The complete checkpoints of ``run_dir`` (half-written ones are skipped), oldest first."""
    found = (_manifest_ok(m) for m in sorted((Path(run_dir) / CHECKPOINTS).glob("step_*.json")))
    return [c for c in found if c is not None]


def latest_checkpoint(run_dir: Path) -> Checkpoint | None:
    """The newest complete checkpoint of ``run_dir`` (half-written ones are skipped), or None."""
    complete = complete_checkpoints(run_dir)
    return complete[-1] if complete else None


# ================================================================================ callbacks
def _passed(num_timesteps: int, n_envs: int, freq: int) -> bool:
    """Whether the last vec step (``n_envs`` env steps ending at ``num_timesteps``) passed a
    multiple of ``freq`` env steps."""
    return freq > 0 and num_timesteps // freq > (num_timesteps - n_envs) // freq


def _callbacks(cfg: TrainConfig, run_dir: Path, eval_env):
    from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback

    class AtomicCheckpointCallback(CheckpointCallback):
        """CheckpointCallback that saves model + VecNormalize stats atomically with a manifest,
        each time the total step count passes a multiple of ``checkpoint_freq`` (so a resumed
        run keeps the same schedule)."""

        def _on_step(self) -> bool:
            if _passed(self.num_timesteps, self.model.n_envs, cfg.checkpoint_freq):
                path = save_checkpoint(run_dir, self.model, self.model.get_vec_normalize_env())
                if self.verbose >= 1:
                    print(f"checkpoint {path}")
            return True

    class SaveBestCallback(BaseCallback):
        """callback_on_new_best: the best model and its stats, atomically."""

        def _on_step(self) -> bool:
            save_model_and_stats(self.model, self.model.get_vec_normalize_env(), run_dir / "eval" / "best_model.zip",
                                 run_dir / "eval" / "best_vecnormalize.pkl")
            return True

    class HeldOutEvalCallback(EvalCallback):
        """EvalCallback on the same held-out seeds each time; keeps the log across resumes."""

        def _init_callback(self) -> None:
            super()._init_callback()
            log = Path(f"{self.log_path}.npz") if self.log_path else None    # np.savez adds .npz
            old = read_eval_log(log) if log is not None else None
            if old is not None:
                # keep the evaluations up to the checkpoint we resumed from: later ones
                # happened after it and are lost with the rest of that progress
                keep = old["timesteps"] <= self.model.num_timesteps
                self.evaluations_timesteps = list(old["timesteps"][keep])
                self.evaluations_results = [list(r) for r in old["results"][keep]]
                self.evaluations_length = [list(r) for r in old["ep_lengths"][keep]]
                if "successes" in old:
                    self.evaluations_successes = [list(r) for r in old["successes"][keep]]

        def _on_step(self) -> bool:
            # evaluate when the total step count passes a multiple of eval.freq (eval_freq=1
            # below makes the parent evaluate whenever it is called)
            if not _passed(self.num_timesteps, self.model.n_envs, cfg.eval.freq):
                return True
            self.eval_env.env_method("restart")
            return super()._on_step()

    callbacks = [AtomicCheckpointCallback(cfg.checkpoint_freq, str(run_dir / CHECKPOINTS))]
    if cfg.eval.freq > 0:
        callbacks.append(HeldOutEvalCallback(
            eval_env, n_eval_episodes=cfg.eval.episodes, eval_freq=1,
            log_path=str(run_dir / "eval"), best_model_save_path=None, deterministic=True,
            callback_on_new_best=SaveBestCallback(), verbose=0))
    return callbacks


# ================================================================================ training
@dataclass
class TrainResult:
    """What :func:`train` did: run directory, steps, wall time and throughput."""

    run_dir: Path
    num_timesteps: int
    steps_this_run: int
    wall_time_s: float
    resumed_from: int | None

    @property
    def steps_per_s(self) -> float:
        return self.steps_this_run / self.wall_time_s if self.wall_time_s > 0 else float("nan")


def _build_model(cfg: TrainConfig, venv, run_dir: Path):
    from stable_baselines3 import PPO
    p = cfg.ppo
    if p.batch_size > p.n_steps * cfg.n_envs:
        raise ScenarioError(SOURCE, "ppo.batch_size", f"expected at most n_steps * n_envs = "
                            f"{p.n_steps * cfg.n_envs}, got {p.batch_size}")
    return PPO("MultiInputPolicy", venv, learning_rate=p.learning_rate, n_steps=p.n_steps,
               batch_size=p.batch_size, n_epochs=p.n_epochs, gamma=p.gamma, gae_lambda=p.gae_lambda,
               clip_range=p.clip_range, ent_coef=p.ent_coef, vf_coef=p.vf_coef, max_grad_norm=p.max_grad_norm,
               policy_kwargs={"net_arch": list(p.net_arch), "log_std_init": p.log_std_init},
               tensorboard_log=str(run_dir / "tb"), seed=cfg.seed, device=cfg.device, verbose=0)


def train(cfg: TrainConfig, run_dir: str | Path | None = None, resume: bool = False,
          command: str | None = None) -> TrainResult:
    """Train (or, with ``resume``, continue) the run in ``run_dir``; see the module doc.
    ``command`` (the command line, if any) goes into ``summary.json`` (``commands``: one
    entry per run or resume) as the run's provenance.

    Raises:
        FileExistsError: a fresh run into a directory that already holds a run.
        FileNotFoundError: ``resume`` without a complete checkpoint in ``run_dir``.
    """
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    run_dir = Path(run_dir) if run_dir is not None else REPO / "runs" / "ppo" / cfg.name
    checkpoint = None
    if resume:
        checkpoint = latest_checkpoint(run_dir)
        if checkpoint is None:
            raise FileNotFoundError(f"--resume {run_dir}: no complete checkpoint in {run_dir / CHECKPOINTS}")
    elif (run_dir / CONFIG_FILE).exists():
        raise FileExistsError(f"{run_dir} already holds a run; pass --resume {run_dir} or another --run-dir")
    run_dir.mkdir(parents=True, exist_ok=True)
    write_atomic(run_dir / CONFIG_FILE, yaml.safe_dump(cfg.to_dict(), sort_keys=False).encode())

    if cfg.torch_threads > 0:
        import torch
        torch.set_num_threads(cfg.torch_threads)
    venv = make_vec_env(cfg)
    eval_env = make_eval_env(cfg) if cfg.eval.freq > 0 else None
    try:
        if checkpoint is not None:
            venv = VecNormalize.load(str(checkpoint.stats), venv)
            venv.training = True
            model = PPO.load(str(checkpoint.model), env=venv, device=cfg.device,
                             tensorboard_log=str(run_dir / "tb"))
        else:
            n = cfg.normalize
            venv = VecNormalize(venv, norm_obs=n.norm_obs, norm_reward=n.norm_reward, clip_obs=n.clip_obs,
                                clip_reward=n.clip_reward, gamma=cfg.ppo.gamma)
            model = _build_model(cfg, venv, run_dir)
        start_steps = int(model.num_timesteps)
        remaining = cfg.total_timesteps - start_steps
        t0 = time.perf_counter()
        if remaining > 0:
            model.learn(remaining, callback=_callbacks(cfg, run_dir, eval_env), progress_bar=cfg.progress_bar,
                        reset_num_timesteps=checkpoint is None, tb_log_name="PPO")
        wall = time.perf_counter() - t0
        save_checkpoint(run_dir, model, venv)
        save_model_and_stats(model, venv, run_dir / MODEL_FILE, run_dir / STATS_FILE)
        result = TrainResult(run_dir, int(model.num_timesteps), int(model.num_timesteps) - start_steps, wall,
                             start_steps if checkpoint is not None else None)
        summary = {"num_timesteps": result.num_timesteps, "steps_this_run": result.steps_this_run,
                   "wall_time_s": round(wall, 2), "steps_per_s": round(result.steps_per_s, 1),
                   "resumed_from": result.resumed_from, "n_envs": cfg.n_envs, "seed": cfg.seed}
        ev = read_eval_log(run_dir / "eval" / "evaluations.npz")
        if ev is not None and len(ev["timesteps"]):
            summary["last_eval"] = {"timesteps": int(ev["timesteps"][-1]),
                                    "mean_return": float(np.mean(ev["results"][-1])),
                                    **({"success_rate": float(np.mean(ev["successes"][-1]))}
                                       if "successes" in ev else {})}
        previous = run_dir / "summary.json"
        if previous.is_file():
            try:
                old = json.loads(previous.read_text())
                summary["wall_time_total_s"] = round(old.get("wall_time_total_s", old.get("wall_time_s", 0)) + wall, 2)
                summary["commands"] = list(old.get("commands", []))
            except ValueError:
                pass
        summary.setdefault("wall_time_total_s", round(wall, 2))
        summary["commands"] = summary.get("commands", []) + ([command] if command else [])
        write_atomic(previous, json.dumps(summary, indent=2).encode())
        return result
    finally:
        venv.close()
        if eval_env is not None:
            eval_env.close()


# ================================================================================ command line
def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The command-line options (shared by this script and ``fovgym train``)."""
    parser.add_argument("--config", default=str(DEFAULT_CONFIG), help="training config YAML")
    parser.add_argument("--run-dir", default=None, help="run directory (default runs/ppo/<name>)")
    parser.add_argument("--resume", metavar="RUN_DIR", default=None,
                        help="continue the run in RUN_DIR from its last complete checkpoint")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a config key, e.g. env.config.observation.rna=none (repeatable)")
    parser.add_argument("--steps", type=int, default=None, help="override total_timesteps")
    parser.add_argument("--seed", type=int, default=None, help="override seed")
    parser.add_argument("--n-envs", type=int, default=None, help="override n_envs")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run_from_args(args: argparse.Namespace) -> TrainResult:
    """Train as the command line says (``--resume`` reads the run's own config.yaml)."""
    command = "python agents/train_ppo.py " + " ".join(shlex.quote(a) for a in sys.argv[1:]) \
        if Path(sys.argv[0]).name == "train_ppo.py" else "fovgym " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    overrides = list(args.overrides)
    for key, value in (("total_timesteps", args.steps), ("seed", args.seed), ("n_envs", args.n_envs)):
        if value is not None:
            overrides.append(f"{key}={value}")
    if args.no_progress:
        overrides.append("progress_bar=false")
    if args.resume is not None:
        run_dir = Path(args.resume)
        cfg = load_train_config(run_dir / CONFIG_FILE, overrides)
        result = train(cfg, run_dir, resume=True, command=command)
    else:
        cfg = load_train_config(args.config, overrides)
        result = train(cfg, args.run_dir, command=command)
    print(f"{result.run_dir}: {result.num_timesteps} steps ({result.steps_this_run} in this run, "
          f"{result.wall_time_s:.1f} s, {result.steps_per_s:.0f} steps/s)"
          + (f", resumed from {result.resumed_from}" if result.resumed_from is not None else ""))
    return result


def main(argv: list[str] | None = None) -> int:
    from agents.script import script_main

    return script_main("train_ppo", __doc__, add_arguments, run_from_args,
                       (ScenarioError, FileExistsError, FileNotFoundError), argv)


if __name__ == "__main__":
    sys.exit(main())
