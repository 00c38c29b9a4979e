"""Training: the on-policy (PPO, LPPO) and off-policy (TD3, LTD3) loops over the shared rollout, and the
driver, checkpoints, logs and sharding they share. `train(cfg)` runs either."""

from mjx_assist.training.driver import make_trainer, seed_means, train
from mjx_assist.training.on_policy import Trainer
from mjx_assist.training.rollout import EPISODE_TERMS

__all__ = ["EPISODE_TERMS", "Trainer", "make_trainer", "seed_means", "train"]
