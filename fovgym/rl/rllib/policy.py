"""A trained RLlib PPO policy for ``fovgym eval`` (:mod:`fovgym.rl.evaluate`): the run's
RLModule and its connector pipelines from a checkpoint (the ``[ray]`` extra; Ray and torch
are imported when a policy is loaded)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

from fovgym.rl.rllib.checkpoints import ENV_TO_MODULE_PATH, MODULE_PATH, MODULE_TO_ENV_PATH, latest_rllib_checkpoint
from fovgym.rl.runs import CONFIG_FILE


class RLlibPolicy:
    """A trained RLlib PPO policy for :mod:`fovgym.rl.evaluate`: the run's RLModule and its
    env-to-module connectors (flattening, and the observation filter with its training
    statistics, frozen), acting deterministically (the mean action), actions normalised and
    clipped as in training (the module-to-env connectors).

    Args:
        run_dir: an RLlib run directory (newest complete checkpoint) or a checkpoint folder.
    """

    def __init__(self, run_dir: "str | Path"):
        # Ray (the optional [ray] extra) only when an RLlib policy is loaded
        from ray.rllib.connectors.connector_pipeline_v2 import ConnectorPipelineV2
        from ray.rllib.connectors.env_to_module.env_to_module_pipeline import EnvToModulePipeline
        from ray.rllib.connectors.env_to_module.mean_std_filter import MeanStdFilter
        from ray.rllib.core.rl_module.rl_module import RLModule

        path = Path(run_dir)
        if (path / MODULE_PATH).is_dir():
            folder, config = path, path.parent.parent / CONFIG_FILE
        else:
            found = latest_rllib_checkpoint(path)
            if found is None:
                raise FileNotFoundError(f"{path}: no complete RLlib checkpoint")
            folder, config = found.path, path / CONFIG_FILE
        self.checkpoint = folder
        self.env = dict((yaml.safe_load(config.read_text()) or {}).get("env", {})) if config.is_file() else {}
        self.module = RLModule.from_checkpoint(str((folder / MODULE_PATH).resolve()))
        self.env_to_module = EnvToModulePipeline.from_checkpoint(str((folder / ENV_TO_MODULE_PATH).resolve()))
        for piece in self.env_to_module.connectors:
            if isinstance(piece, MeanStdFilter):
                piece._update_stats = False      # evaluation must not move the training statistics
        self.module_to_env = ConnectorPipelineV2.from_checkpoint(str((folder / MODULE_TO_ENV_PATH).resolve()))
        self._spaces: tuple | None = None

    def check_env(self, env: gym.Env) -> None:
        """Raise ValueError when the env's flattened observation or actions differ from training."""
        want = int(np.prod(self.module.observation_space.shape))
        have = gym.spaces.flatdim(env.observation_space)
        if want != have or self.module.action_space.shape != env.action_space.shape:
            raise ValueError(f"{self.checkpoint}: trained on a {want}-number observation and actions "
                             f"{self.module.action_space.shape}, the env has {have} and {env.action_space.shape}; "
                             "evaluate it with the observation config it was trained with")
        self._spaces = (env.observation_space, env.action_space)

    def reset(self) -> None:
        """Nothing to forget between episodes (an MLP policy)."""

    def act(self, obs: Any) -> np.ndarray:
        import torch  # with Ray's episode type: loaded with the policy, see __init__
        from ray.rllib.env.single_agent_episode import SingleAgentEpisode

        if self._spaces is None:
            raise RuntimeError("RLlibPolicy.act before check_env(env)")
        episode = SingleAgentEpisode(observations=[obs], observation_space=self._spaces[0],
                                     action_space=self._spaces[1])
        shared: dict = {}
        batch = self.env_to_module(rl_module=self.module, episodes=[episode], explore=False, shared_data=shared,
                                   batch={})
        with torch.no_grad():
            out = self.module.forward_inference(batch)
        out = self.module_to_env(rl_module=self.module, batch=dict(out), episodes=[episode], explore=False,
                                 shared_data=shared)
        return np.asarray(out["actions_for_env"][0], dtype=np.float32)
