"""The envs of a training run: SB3 vec envs of the recipe's env id, and the held-out
evaluation env that cycles through fixed seeds.

``vec_env: subproc`` runs one process per env (start method ``spawn``: PyBullet clients must
not be forked), ``dummy`` all envs in this process; one env always runs in a DummyVecEnv.
"""

from __future__ import annotations

from typing import Callable, Sequence

import gymnasium as gym

from fovgym.rl.recipe import EnvSettings, TrainConfig, VecEnvKind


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
    subproc = n > 1 and cfg.vec_env is VecEnvKind.SUBPROC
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

