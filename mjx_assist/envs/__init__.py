"""Feeding environments: `make_env(robot, human="active" | "static")`, or by an Assistive Gym id."""

from mjx_assist.envs.feeding import EPISODE_STEPS, ROBOT_ANGLES, FeedingEnv, FeedingState
from mjx_assist.envs.physics import IMPLS
from mjx_assist.envs.robots import ROBOTS

# Assistive Gym's feeding ids: FeedingJaco-v1 is the robot-only task with a still person, FeedingJacoHuman-v1
# the cooperative one where the person acts too. Each id maps to (robot, human mode).
_UPSTREAM_NAMES = {"pr2": "PR2", "jaco": "Jaco", "baxter": "Baxter", "sawyer": "Sawyer"}
ENV_IDS: dict[str, tuple[str, str]] = {
    f"Feeding{name}{suffix}-v1": (robot, human)
    for suffix, human in (("", "static"), ("Human", "active"))
    for robot, name in _UPSTREAM_NAMES.items()
}


def resolve_env(name: str, human: str | None = None) -> tuple[str, str]:
    """(robot, human mode) for a robot name ("jaco", human defaults to "active") or an Assistive Gym id
    (which fixes the human mode; a conflicting `human` is an error). One-line ValueError otherwise."""
    if name in ENV_IDS:
        robot, mode = ENV_IDS[name]
        if human is not None and human != mode:
            other = [i for i, rm in ENV_IDS.items() if rm == (robot, human)]
            hint = f"; use {other[0]}" if other else ""
            raise ValueError(f"{name} has human={mode!r}, not {human!r}{hint}")
        return robot, mode
    if name in ROBOTS:
        return name, "active" if human is None else human
    raise ValueError(
        f"unknown env {name!r}; valid robots: {', '.join(ROBOTS)}; valid Assistive Gym ids: {', '.join(ENV_IDS)}"
    )


def make_env(name: str, human: str | None = None, **kwargs) -> FeedingEnv:
    """The feeding env for a robot (one of ROBOTS; human="static" ignores the person's action, default
    "active") or an Assistive Gym id (ENV_IDS: "FeedingJaco-v1" robot-only with a still person,
    "FeedingJacoHuman-v1" both agents). Unknown names raise a one-line ValueError listing the valid ones.
    impl="warp" (with worlds=, the most envs stepped together) runs the same env on MuJoCo Warp."""
    robot, human = resolve_env(name, human)
    return FeedingEnv(robot, human=human, **kwargs)


def env_for(cfg, worlds: int | None = None) -> FeedingEnv:
    """The feeding env an EnvConfig describes (robot, person mode, angle form, backend, precision, Warp's
    determinism and graph mode: a run trained on Warp and played on MJX-JAX drops them); `worlds`: under
    MuJoCo Warp the most envs stepped together (TrainConfig.env_worlds for a run's own batch)."""
    return make_env(cfg.robot, human=cfg.human, robot_angles=cfg.robot_angles, impl=cfg.impl, worlds=worlds,
                    matmul_precision=cfg.matmul_precision,
                    warp_deterministic=cfg.impl == "warp" and cfg.warp_deterministic,
                    warp_graph=(cfg.warp_graph or None) if cfg.impl == "warp" else None)


__all__ = [
    "ENV_IDS", "EPISODE_STEPS", "IMPLS", "ROBOTS", "ROBOT_ANGLES", "FeedingEnv", "FeedingState", "env_for", "make_env", "resolve_env",
]
