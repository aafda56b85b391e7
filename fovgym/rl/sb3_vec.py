"""The native batched env as a Stable-Baselines3 ``VecEnv``.

SB3 (2.9) takes no ``gymnasium.vector.VectorEnv`` (SB3 issues #1608, #1568), so
:class:`NativeVecEnv` adapts :class:`fovgym.envs.vector.FovNavVectorEnv` run with
``SAME_STEP`` autoreset to SB3's conventions: on ``done`` the returned observation is the
new episode's first and ``infos[i]["terminal_observation"]`` holds the last one;
``infos[i]["TimeLimit.truncated"]`` marks a time-limit end; ``infos`` is a list of per-env
dicts (with ``is_success`` and ``cost``). Seeds given to :meth:`seed` reach the next reset
like SB3's own vec envs (sub-env i gets ``seed + i``). SB3 asks for a list of per-env info
dicts: they hold only the keys above, built from Python lists in one comprehension (the
terminal observation only for the finished sub-envs).
"""

from __future__ import annotations

from typing import Any, Iterable, Sequence

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env import VecEnv

from fovgym.envs.vector import FovNavVectorEnv


class NativeVecEnv(VecEnv):
    """SB3 ``VecEnv`` over a batched FovNav env (see the module doc).

    Args:
        venv: a :class:`FovNavVectorEnv` made with ``autoreset_mode=AutoresetMode.SAME_STEP``
            (``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point",
            autoreset_mode="SameStep", ...)``).
    """

    def __init__(self, venv: FovNavVectorEnv) -> None:
        inner = getattr(venv, "unwrapped", venv)
        if not isinstance(inner, FovNavVectorEnv):
            raise TypeError(f"venv: expected a fovgym batched env (FovNavVectorEnv), got {type(inner).__name__}")
        if inner.autoreset_mode is not AutoresetMode.SAME_STEP:
            raise ValueError(f"venv: SB3 needs same-step autoreset; make it with autoreset_mode='SameStep' "
                             f"(got {inner.autoreset_mode.value})")
        self.venv = inner
        self._actions: np.ndarray | None = None
        super().__init__(inner.num_envs, inner.single_observation_space, inner.single_action_space)

    # ------------------------------------------------------------------ VecEnv API
    def reset(self) -> dict[str, np.ndarray]:
        seeds = self._seeds
        obs, _ = self.venv.reset(seed=None if all(s is None for s in seeds) else list(seeds))
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float32).reshape(self.num_envs, -1)

    def step_wait(self):
        obs, reward, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        success, cost = info["is_success"], info["cost"]
        if dones.any():                     # finished sub-envs report their final step
            success = np.where(dones, info["final_info"]["is_success"], success)
            cost = np.where(dones, info["final_info"]["cost"], cost)
        infos = [{"is_success": s, "cost": c} for s, c in zip(success.tolist(), cost.tolist())]
        time_limit = (truncated & ~terminated).tolist()
        for i in np.flatnonzero(dones).tolist():
            infos[i]["terminal_observation"] = {k: v[i] for k, v in info["final_obs"].items()}
            infos[i]["TimeLimit.truncated"] = time_limit[i]
        return obs, reward.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """``scenario`` per sub-env (its current layout); any other attribute is the batched
        env's, the same for every sub-env."""
        idx = list(self._get_indices(indices))
        if attr_name == "scenario":
            return [self.venv.scenarios[i] for i in idx]
        value = getattr(self.venv, attr_name)
        return [value for _ in idx]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        """Set an attribute of the batched env (shared by all sub-envs: only for all of them)."""
        if list(self._get_indices(indices)) != list(range(self.num_envs)):
            raise ValueError(f"set_attr({attr_name!r}): the sub-envs of the batched env share their attributes; "
                             "set it for all of them (indices=None)")
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list[Any]:
        """Call a method of the batched env once; every requested sub-env gets its result."""
        idx = list(self._get_indices(indices))
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in idx]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: Any = None) -> list[bool]:
        """No gymnasium wrappers sit inside the batched env."""
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None for _ in range(self.num_envs)]

    def _get_indices(self, indices: Any) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, (int, np.integer)):
            return [int(indices)]
        return [int(i) for i in indices]
