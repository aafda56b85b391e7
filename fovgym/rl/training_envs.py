"""The envs of a training run: SB3 vec envs of the recipe's env id, and the held-out
evaluation env that cycles through fixed seeds.

``vec_env: subproc`` runs one process per env (start method ``spawn``: PyBullet clients must
not be forked), ``dummy`` all envs in this process; one env always runs in a DummyVecEnv.
"""

from __future__ import annotations

from typing import Callable, Sequence

import gymnasium as gym
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecMonitor, VecNormalize

import fovgym  # noqa: F401  (registers the env ids, also in a spawned env process)
from fovgym.rl.recipe import RecipeConfig, RecipeEnvConfig, VecEnvKind
from fovgym.rl.sb3_vec import NativeVecEnv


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


def make_env_fn(settings: RecipeEnvConfig, rank: int = 0, seeds: Sequence[int] | None = None,
                monitor: bool = True) -> Callable[[], gym.Env]:
    """A picklable factory of one env (for the vec envs), with SB3's Monitor unless the vec
    env has its own (``monitor=False``: VecMonitor)."""
    def build() -> gym.Env:
        env = gym.make(settings.id, **settings.make_kwargs())
        if monitor:
            env = Monitor(env, info_keywords=("is_success",))
        return SeedCycle(env, seeds) if seeds is not None else env
    return build


def _pybullet_vec_env(cfg: RecipeConfig, n: int):
    fns = [make_env_fn(cfg.env, i) for i in range(n)]
    subproc = n > 1 and cfg.vec_env is VecEnvKind.SUBPROC
    return SubprocVecEnv(fns, start_method="spawn") if subproc else DummyVecEnv(fns)


def _native_vec_env(cfg: RecipeConfig, n: int):
    """The batched env (same-step autoreset) as an SB3 VecEnv, with episode statistics."""
    venv = gym.make_vec(cfg.env.id, num_envs=n, vectorization_mode="vector_entry_point",
                        autoreset_mode="SameStep", **cfg.env.make_kwargs())
    return VecMonitor(NativeVecEnv(venv), info_keywords=("is_success",))


VEC_ENV_BUILDERS: dict[VecEnvKind, Callable[[RecipeConfig, int], object]] = {
    VecEnvKind.SUBPROC: _pybullet_vec_env,
    VecEnvKind.DUMMY: _pybullet_vec_env,
    VecEnvKind.NATIVE: _native_vec_env,
}
"""How each ``vec_env`` kind builds the training envs."""


def make_vec_env(cfg: RecipeConfig, n_envs: int | None = None):
    """Training vec env of ``cfg.vec_env`` (SubprocVecEnv with spawn, DummyVecEnv, or the
    native batched env; one PyBullet env always runs in a DummyVecEnv); env i is seeded
    with ``cfg.seed + i``."""
    n = cfg.n_envs if n_envs is None else n_envs
    venv = VEC_ENV_BUILDERS[cfg.vec_env](cfg, n)
    venv.seed(cfg.seed)
    return venv


def make_eval_env(cfg: RecipeConfig):
    """One PyBullet env cycling through the held-out seeds (also for native training: the
    evaluation is sim-to-sim), wrapped at least as deep as the training env, which SB3's
    normalisation sync walks in step (VecNormalize, VecMonitor, the envs)."""
    seeds = list(range(cfg.eval.seed, cfg.eval.seed + cfg.eval.episodes))
    venv = VecMonitor(DummyVecEnv([make_env_fn(cfg.env, 0, seeds, monitor=False)]), info_keywords=("is_success",))
    return VecNormalize(venv, training=False, norm_obs=cfg.normalize.norm_obs, norm_reward=False,
                        clip_obs=cfg.normalize.clip_obs)

