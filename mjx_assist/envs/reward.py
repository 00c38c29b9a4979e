"""The shared reward of spec section 7: named raw terms times weights."""

from __future__ import annotations

import dataclasses

import jax.numpy as jnp


@dataclasses.dataclass(frozen=True)
class RewardWeights:
    distance: float = 1.0  # keeps the spoon origin close to the mouth target
    action: float = 0.01  # discourages large (raw, unclipped) actions of both agents
    food: float = 1.0  # +20 per particle eaten, -5 per particle spilled
    ee_velocity: float = 0.25  # human preference: slow end-effector
    force: float = 0.01  # human preference: little force of robot and spoon on the person
    high_force: float = 0.05  # human preference: never push the spoon with 10 N or more
    food_hit: float = 1.0  # human preference: food should not land on the person
    food_velocity: float = 1.0  # human preference: food enters the mouth slowly


EATEN_REWARD = 20.0
SPILL_PENALTY = 5.0
HIGH_FORCE_THRESHOLD = 10.0  # N, spoon on the person
TERMS = tuple(f.name for f in dataclasses.fields(RewardWeights))


def raw_terms(
    *, spoon_to_mouth, action, ee_speed, force_robot, force_spoon, n_eaten, n_spilled, n_hit, eaten_speed_sum
) -> dict:
    """Unweighted terms; each is a scalar whose sign already says reward (+) or penalty (-)."""
    return {
        "distance": -spoon_to_mouth,
        "action": -jnp.linalg.norm(action),
        "food": EATEN_REWARD * n_eaten - SPILL_PENALTY * n_spilled,
        "ee_velocity": -ee_speed,
        "force": -(force_robot + force_spoon),
        "high_force": jnp.where(force_spoon >= HIGH_FORCE_THRESHOLD, -force_spoon, 0.0),
        "food_hit": -n_hit,
        "food_velocity": -eaten_speed_sum,
    }


def weighted(terms: dict, weights: RewardWeights) -> dict:
    return {k: getattr(weights, k) * v for k, v in terms.items()}
