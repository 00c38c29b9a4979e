"""Feeding environments: `make_env(robot, human="active" | "static")`."""

from mjx_assist.envs.feeding import EPISODE_STEPS, ROBOT_ANGLES, FeedingEnv, FeedingState
from mjx_assist.envs.robots import ROBOTS


def make_env(robot: str, human: str = "active", **kwargs) -> FeedingEnv:
    """The feeding env for `robot` (one of ROBOTS). human="static" ignores the person's action.
    Unknown names raise a one-line ValueError listing the valid ones (checked by FeedingEnv)."""
    return FeedingEnv(robot, human=human, **kwargs)


__all__ = ["EPISODE_STEPS", "ROBOTS", "ROBOT_ANGLES", "FeedingEnv", "FeedingState", "make_env"]
