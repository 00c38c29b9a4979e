"""The on-policy loop (PPO, LPPO): an epoch is a rollout of both agents, then each agent's update on it.

Per epoch: the shared rollout (`training/rollout.py`) records each agent's log-probabilities and values;
GAE and rewards-to-go bootstrap from the value of the observation an episode's time limit cut, and from
the observation after the epoch's last step; the receiver updates first, then the caregiver, on the same
rollouts (the order of the paper's loop).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from mjx_assist.agents.advantages import gae, normalise, rewards_to_go
from mjx_assist.training.base import TrainCarry, TrainerBase
from mjx_assist.training.rollout import AGENTS, split_seeds


class GaussianActor:
    """Samples the Gaussian policy; records log π(a | s, z) and V(s, z), and V of the step's final observation."""

    def __init__(self, learner):
        self.learner = learner

    def act(self, params, obs, z, key, explore):
        action, logp = self.learner.sample(params, obs, z, key)
        return action, {"logp": logp, "value": self.learner.value(params, obs, z)}

    def after(self, params, final_obs, z):
        return {"final_value": self.learner.value(params, final_obs, z)}


class Trainer(TrainerBase):
    """PPO / LPPO for both agents."""

    def _actors(self):
        return {a: GaussianActor(self.learners[a]) for a in AGENTS}

    def _epoch(self, carry: TrainCarry):
        params = {a: carry.agents[a].params for a in AGENTS}
        with jax.named_scope("rollout"):  # the parts' names: studies/bench_train.py --profile sums per part
            rollout, traj, stats = self.rollout(carry.rollout, params)
        keys = jax.vmap(lambda k: jax.random.split(k, 4))(rollout.key)
        key_next, k_states, k_robot, k_human = (keys[:, i] for i in range(4))

        # the value of the observation after the last step bootstraps episodes cut by the epoch's end
        obs = {a: split_seeds(rollout.env.obs[a], self.num_seeds) for a in AGENTS}
        bootstrap = {
            "robot": jax.vmap(self.learners["robot"].value)(params["robot"], obs["robot"],
                                                              jnp.zeros(rollout.z.shape[:2] + (0,))),
            "human": jax.vmap(self.learners["human"].value)(params["human"], obs["human"], rollout.z),
        }
        seed_major = jax.tree.map(lambda x: jnp.swapaxes(x, 0, 1), traj)  # [S, T, B, ...]
        agents, metrics = {}, {}
        for agent, key in (("human", k_human), ("robot", k_robot)):
            learner = self.learners[agent]
            update = jax.vmap(lambda st, tr, boot, k, a=agent, lrn=learner: self._update_agent(lrn, a, st, tr, boot, k))
            with jax.named_scope("updates"):
                agents[agent], m = update(carry.agents[agent], seed_major, bootstrap[agent], key)
            metrics.update({f"train/{agent}/{k}": v for k, v in m.items()})
        agents, metrics, stopped = self._guard(carry, agents, metrics)
        states = self._pick_states(k_states, seed_major["obs"]["human"])
        rollout = rollout.replace(value_states=states, key=key_next)
        metrics.update(self._episode_metrics(stats))
        return TrainCarry(agents=agents, rollout=rollout, epoch=carry.epoch + 1, stopped=stopped), metrics

    def _update_agent(self, learner, agent, state, traj, bootstrap, key):
        """One seed: traj leaves [T, B, ...]."""
        p = self.cfg.ppo
        z = traj["z"] if agent == "human" else jnp.zeros(traj["z"].shape[:2] + (0,))
        adv = gae(traj["reward"], traj["value"][agent], traj["done"], traj["final_value"][agent], bootstrap,
                  p.gamma, p.lam)
        ret = rewards_to_go(traj["reward"], traj["done"], traj["final_value"][agent], bootstrap, p.gamma)
        # env-major order: an env axis sharded over devices stays sharded in blocks after the merge
        flat = lambda x: jnp.swapaxes(x, 0, 1).reshape((x.shape[0] * x.shape[1],) + x.shape[2:])
        batch = {
            "obs": flat(traj["obs"][agent]),
            "z": flat(z),
            "action": flat(traj["action"][agent]),
            "logp": flat(traj["logp"][agent]),
            "adv": normalise(flat(adv)),
            "ret": flat(ret),
        }
        return learner.update(state, batch, key)
