"""Offline datasets in Minari's format: ``fovgym dataset`` (needs the ``[minari]`` extra).

A dataset holds episodes of one policy (the RNA planner by default; any ``fovgym eval``
policy spec) in the PyBullet env of a training recipe: the recipe's env id, scenario and
env config (its layout pool and observation), so that a learner trained from it
(:mod:`fovgym.rl.imitation`) sees what a PPO run of the same recipe sees. Each step stores
the observation (the Dict observation, every key), the action (normalised, in [-1, 1]),
the reward, termination, truncation and the infos of :data:`INFO_KEYS` (the cost among
them); the dataset's env spec recreates the env (``dataset.recover_environment()``).

Episodes use training seeds only: a seed of the test range (10000-10099) or of the
validation range (:data:`fovgym.rl.validation.VALIDATION_SEEDS`) is an error, so a learner
that trains on a dataset never sees a held-out start.

The dataset is written into a temporary folder beside ``out`` and moved into place when it
is complete: a stopped ``fovgym dataset`` leaves no half-written dataset.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import time
import warnings
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterator, Sequence

import gymnasium as gym
import numpy as np

from fovgym.core.errors import ConfigError
from fovgym.rl.validation import VALIDATION_EPISODES, VALIDATION_FIRST_SEED

if TYPE_CHECKING:
    from fovgym.rl.recipe import RecipeConfig

TEST_SEEDS = range(10000, 10100)
"""The test seeds of docs/results.md: never in a dataset."""
VALIDATION_RANGE = range(VALIDATION_FIRST_SEED, VALIDATION_FIRST_SEED + VALIDATION_EPISODES)
INFO_KEYS: dict[str, tuple[type, tuple[int, ...]]] = {
    "cost": (np.float64, ()),
    "is_success": (np.bool_, ()),
    "collision": (np.bool_, ()),
    "lost_view": (np.bool_, ()),
    "in_rna": (np.bool_, ()),
    "visible_fraction": (np.float64, ()),
    "pose": (np.float64, (3,)),          # x m, y m, yaw rad (world frame)
    "pan_tilt": (np.float64, (2,)),      # rad
    "margins": (np.float64, (4,)),       # px
}
"""The infos a dataset stores per step (dtype, shape): the ones with a fixed shape across
layouts (``visible`` has one entry per feature point, so it is left out)."""


def _minari() -> Any:
    try:
        import minari
    except ImportError as exc:
        raise ImportError("fovgym dataset needs Minari: pip install 'fovgym[minari]'") from exc
    return minari


def check_training_seeds(seeds: Sequence[int]) -> None:
    """Raise :class:`ConfigError` (key ``seeds``) if a seed is a test or validation seed."""
    held = sorted({s for s in seeds if s in TEST_SEEDS or s in VALIDATION_RANGE})
    if held:
        raise ConfigError("dataset", "seeds", f"{len(held)} held-out seed(s) such as {held[:3]}: 10000-10099 "
                          f"are the test seeds and {VALIDATION_RANGE.start}-{VALIDATION_RANGE.stop - 1} the "
                          "validation seeds; a dataset takes training seeds only (e.g. 0-199)")


def step_infos(info: dict[str, Any]) -> dict[str, np.ndarray]:
    """The :data:`INFO_KEYS` subset of an env info, with fixed dtypes and shapes."""
    out = {}
    for key, (dtype, shape) in INFO_KEYS.items():
        value = np.asarray(info[key], dtype=dtype)
        if value.shape != shape:
            raise ValueError(f"info[{key!r}]: expected shape {shape}, got {value.shape}")
        out[key] = value
    return out


@contextlib.contextmanager
def _datasets_path(path: Path) -> Iterator[None]:
    """Point Minari (``MINARI_DATASETS_PATH``) at ``path`` for the duration."""
    old = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(path)
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = old


def default_datasets_path() -> Path:
    """Minari's datasets folder: ``$MINARI_DATASETS_PATH`` or ``~/.minari/datasets``."""
    env = os.environ.get("MINARI_DATASETS_PATH")
    return Path(env) if env else Path.home() / ".minari" / "datasets"


def default_dataset_id(cfg: "RecipeConfig", policy: str) -> str:
    """``fovgym/<recipe name>-<policy>-v0`` (Minari's ``namespace/name-vN``)."""
    clean = "".join(c if c.isalnum() or c == "_" else "_" for c in policy)
    return f"fovgym/{cfg.name}-{clean}-v0"


@dataclass
class DatasetResult:
    """What ``fovgym dataset`` wrote: its id, folder, episodes, steps and wall time (s)."""

    dataset_id: str
    path: Path
    episodes: int
    steps: int
    successes: int
    wall_time_s: float


def write_dataset(cfg: "RecipeConfig", seeds: Sequence[int], policy: str = "rna_planner",
                  dataset_id: str | None = None, out: str | Path | None = None,
                  progress: bool = True) -> DatasetResult:
    """Run ``policy`` for one episode per seed in the recipe's PyBullet env and write the
    episodes as a Minari dataset (see the module doc).

    Args:
        cfg: the training recipe whose env (id, scenario, env config) the episodes run in.
        seeds: episode seeds, training seeds only.
        policy: a policy spec of ``fovgym eval`` (``rna_planner``, a run directory, ...).
        dataset_id: Minari id (default :func:`default_dataset_id`).
        out: Minari's datasets folder to write into (default :func:`default_datasets_path`).

    Raises:
        ConfigError: a held-out seed, no seeds, or a malformed id.
        FileExistsError: the dataset already exists in ``out``.
    """
    _minari()
    from minari import DataCollector, StepDataCallback
    from minari.dataset.minari_dataset import parse_dataset_id

    from fovgym.core import progress as progress_lines
    from fovgym.rl.policy_specs import parse_policy

    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ConfigError("dataset", "seeds", "no episode seeds")
    check_training_seeds(seeds)
    dataset_id = dataset_id or default_dataset_id(cfg, policy)
    try:
        parse_dataset_id(dataset_id)
    except ValueError as exc:
        raise ConfigError("dataset", "id", f"{dataset_id!r}: {exc}") from None
    root = Path(out) if out is not None else default_datasets_path()
    target = root / dataset_id
    if target.exists():
        raise FileExistsError(f"{target}: the dataset {dataset_id} exists; pass another --id or remove it")

    class InfoSubset(StepDataCallback):
        def __call__(self, env: gym.Env, **kwargs: Any):
            data = super().__call__(env, **kwargs)
            data["info"] = step_infos(data["info"])
            return data

    spec = parse_policy(policy)
    kwargs = cfg.env.make_kwargs()
    kwargs["config"] = {**kwargs.get("config", {}), **spec.interface}
    root.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=".fovgym-dataset-", dir=root))
    t0 = time.perf_counter()
    steps = successes = 0
    try:
        with _datasets_path(staging):
            env = DataCollector(gym.make(spec.env_id or cfg.env.id, **kwargs), step_data_callback=InfoSubset,
                                record_infos=True)
            try:
                agent = spec.build(env)
                with progress_lines.task(f"dataset {dataset_id}: {len(seeds)} episodes of {spec.label}",
                                         total=len(seeds), unit="episodes", show=progress) as bar:
                    for seed in seeds:
                        obs, info = env.reset(seed=seed)
                        agent.reset()
                        done = False
                        while not done:
                            obs, _, terminated, truncated, info = env.step(agent.act(obs))
                            steps += 1
                            done = terminated or truncated
                        successes += bool(info["is_success"])
                        bar.advance()
                with warnings.catch_warnings():
                    warnings.filterwarnings("ignore", message=".*(author_email|code_permalink)", category=UserWarning)
                    env.create_dataset(
                        dataset_id=dataset_id, eval_env=env.spec, algorithm_name=spec.label, author="fovgym",
                        requirements=[f"fovgym=={version('fovgym')}"], description=(
                            f"{len(seeds)} episodes of {spec.label} in {cfg.env.id} (recipe {cfg.name}, scenario "
                            f"{cfg.env.scenario}), seeds {seeds[0]}..{seeds[-1]}; infos: {', '.join(INFO_KEYS)}"))
            finally:
                env.close()
        built = staging / dataset_id
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(built, target)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return DatasetResult(dataset_id, target, len(seeds), steps, successes, time.perf_counter() - t0)


def load_dataset(dataset_id: str, out: str | Path | None = None) -> Any:
    """``minari.load_dataset(dataset_id)`` from ``out`` (default :func:`default_datasets_path`)."""
    minari = _minari()
    root = Path(out) if out is not None else default_datasets_path()
    if not (root / dataset_id).is_dir():
        raise FileNotFoundError(f"no dataset {dataset_id} in {root} (fovgym dataset writes one)")
    with _datasets_path(root):
        return minari.load_dataset(dataset_id)
