"""The registry of training methods: which learner each agent uses and how the receiver's style is drawn.

A method name is "<caregiver learner>-<receiver learner>[-adv]". Adding a learner (TD3, LTD3) means adding
it to LEARNERS and its pairings to METHODS; tests iterate over METHODS.
"""

from __future__ import annotations

from dataclasses import dataclass

from mjx_assist.agents.ppo import Learner


@dataclass(frozen=True)
class Method:
    robot: str
    """Learner of the caregiver, a key of LEARNERS."""
    human: str
    """Learner of the care-receiver, a key of LEARNERS."""
    adversarial: bool = False
    """Draw the receiver's style adversarially (latent learners only)."""


def _ppo(cfg, obs_dim, action_dim):
    return Learner(obs_dim, action_dim, cfg.ppo, cfg.ppo.hidden)


def _lppo(cfg, obs_dim, action_dim):
    z = cfg.latent
    return Learner(obs_dim, action_dim, cfg.ppo, z.hidden, latent_dim=z.latent_dim, latent=z)


# learner name -> factory(cfg, obs_dim, action_dim)
LEARNERS = {"ppo": _ppo, "lppo": _lppo}

METHODS = {
    "ppo-ppo": Method("ppo", "ppo"),
    "ppo-lppo": Method("ppo", "lppo"),
    "ppo-lppo-adv": Method("ppo", "lppo", adversarial=True),
}


def make_learners(cfg, obs_size: dict, action_size: dict) -> dict[str, Learner]:
    """{"robot": ..., "human": ...} learners of cfg.method for an env with these sizes."""
    method = METHODS[cfg.method]
    return {
        agent: LEARNERS[name](cfg, obs_size[agent], action_size[agent])
        for agent, name in (("robot", method.robot), ("human", method.human))
    }
