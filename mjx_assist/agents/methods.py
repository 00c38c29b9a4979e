"""The registry of training methods: which learner each agent uses and how the receiver's style is drawn.

A method name is "<caregiver learner>-<receiver learner>[-adv]". The PPO methods train in the on-policy
loop, the TD3 methods in the off-policy loop; a method's two learners are of one family. Adding a learner
means adding it to LEARNERS (and FAMILY) and its pairings to METHODS; tests iterate over METHODS.
"""

from __future__ import annotations

from dataclasses import dataclass

from mjx_assist.agents.ppo import Learner
from mjx_assist.agents.td3 import TD3Learner

# learner name -> family ("on" for the on-policy loop, "off" for the off-policy loop)
FAMILY = {"ppo": "on", "lppo": "on", "td3": "off", "ltd3": "off"}


@dataclass(frozen=True)
class Method:
    robot: str
    """Learner of the caregiver, a key of LEARNERS."""
    human: str
    """Learner of the care-receiver, a key of LEARNERS."""
    adversarial: bool = False
    """Draw the receiver's style adversarially (latent learners only)."""
    paper_steps: int = 6_000_000
    """Env steps at which the paper evaluates the method (its presets' default budget)."""

    @property
    def off_policy(self) -> bool:
        return FAMILY[self.robot] == "off"


def _ppo(cfg, obs_dim, action_dim):
    return Learner(obs_dim, action_dim, cfg.ppo, cfg.ppo.hidden)


def _lppo(cfg, obs_dim, action_dim):
    z = cfg.latent
    return Learner(obs_dim, action_dim, cfg.ppo, z.hidden, latent_dim=z.latent_dim, latent=z)


def _td3(cfg, obs_dim, action_dim):
    return TD3Learner(obs_dim, action_dim, cfg.td3)


def _ltd3(cfg, obs_dim, action_dim):
    return TD3Learner(obs_dim, action_dim, cfg.td3, latent_dim=cfg.latent.latent_dim)


# learner name -> factory(cfg, obs_dim, action_dim)
LEARNERS = {"ppo": _ppo, "lppo": _lppo, "td3": _td3, "ltd3": _ltd3}

METHODS = {
    "ppo-ppo": Method("ppo", "ppo"),
    "ppo-lppo": Method("ppo", "lppo"),
    "ppo-lppo-adv": Method("ppo", "lppo", adversarial=True),
    "td3-td3": Method("td3", "td3", paper_steps=2_000_000),
    "td3-ltd3": Method("td3", "ltd3", paper_steps=2_000_000),
    "td3-ltd3-adv": Method("td3", "ltd3", adversarial=True),
}


def make_learners(cfg, obs_size: dict, action_size: dict) -> dict:
    """{"robot": ..., "human": ...} learners of cfg.method for an env with these sizes."""
    method = METHODS[cfg.method]
    return {
        agent: LEARNERS[name](cfg, obs_size[agent], action_size[agent])
        for agent, name in (("robot", method.robot), ("human", method.human))
    }
