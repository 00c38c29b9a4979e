"""Feeding environments: `make_env(robot, human="active" | "static")`."""

from mjx_assist.envs.feeding import EPISODE_STEPS, FeedingEnv, FeedingState
from mjx_assist.envs.robots import ROBOTS

HUMAN_MODES = ("active", "static")


def make_env(robot: str, human: str = "active", **kwargs) -> FeedingEnv:
    """The feeding env for `robot` (one of ROBOTS). human="static" ignores the person's action."""
    if robot not in ROBOTS:
        raise ValueError(f"unknown robot {robot!r}; valid robots: {', '.join(ROBOTS)}")
    if human not in HUMAN_MODES:
        raise ValueError(f"unknown human mode {human!r}; valid: {', '.join(HUMAN_MODES)}")
    return FeedingEnv(robot, human=human, **kwargs)


__all__ = ["EPISODE_STEPS", "FeedingEnv", "FeedingState", "ROBOTS", "make_env"]
