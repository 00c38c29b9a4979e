"""Registers the feeding ids with Gymnasium: string entry points only, so nothing is built (or imported beyond
gymnasium) until `gymnasium.make` asks for an env."""

from __future__ import annotations

from mjx_assist.envs import ENV_IDS, EPISODE_STEPS

NAMESPACE = "mjx_assist"


def register_envs() -> list[str]:
    """Register `mjx_assist/<Assistive Gym id>` for every id in ENV_IDS (skipping those already registered,
    so a reload does not warn). Returns the Gymnasium ids."""
    import gymnasium

    ids = []
    for env_id in ENV_IDS:
        gym_id = f"{NAMESPACE}/{env_id}"
        ids.append(gym_id)
        if gym_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=gym_id,
            entry_point="mjx_assist.integrations.gym_env:FeedingGymEnv",
            vector_entry_point="mjx_assist.integrations.gym_env:FeedingVectorEnv",
            # upstream registers its ids with a 200-step TimeLimit; our env also truncates itself at 200
            max_episode_steps=EPISODE_STEPS,
            kwargs={"env_id": env_id},
        )
    return ids
