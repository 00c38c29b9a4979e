"""The evaluation as it was before the fused engine, kept as a reference: one pairing at a time, a host loop
over the env's steps, each step one jitted batched env step of that pairing's episodes. The tests check the
engine against it (same start states, same styles) and the evaluation benchmark times both."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from mjx_assist.agents.adversary import uniform_latents
from mjx_assist.evaluation.engine import policy_action
from mjx_assist.evaluation.runs import seed_params
from mjx_assist.training import EPISODE_TERMS


class Stepwise:
    """`play(pairing)` -> the same dict as Engine.run gives for it (without states); `by_step=True` adds
    "by_step": the return and each term at every step, [steps, episodes] (what studies/episode_phases reads)."""

    def __init__(self, env, episodes: int, deterministic: bool = True, behaviour=None):
        self.env, self.episodes, self.behaviour = env, episodes, behaviour
        self.reset, self.step = jax.jit(jax.vmap(env.reset)), jax.jit(jax.vmap(env.step))
        self.behaviour_step = None if behaviour is None else jax.jit(behaviour)
        self.deterministic = deterministic
        self._acts = {}

    def _act(self, learners):
        if learners not in self._acts:
            robot, human = learners

            @jax.jit
            def act(params_r, params_h, obs, z, keys):
                no_z = jnp.zeros((obs["robot"].shape[0], 0))
                return {"robot": policy_action(robot, params_r, obs["robot"], no_z, keys[0], self.deterministic),
                        "human": policy_action(human, params_h, obs["human"], z, keys[1], self.deterministic)}

            self._acts[learners] = act
        return self._acts[learners]

    def play(self, p, by_step: bool = False) -> dict:
        learners = (p.caregiver.learners["robot"], p.receiver.learners["human"])
        act = self._act(learners)
        key_reset, key_z, key_act = jax.random.split(p.key, 3)
        d = learners[1].latent_dim
        z = uniform_latents(key_z, (self.episodes, d)) if p.z is None else jnp.broadcast_to(
            jnp.asarray(p.z, jnp.float32), (self.episodes, d))
        state = self.reset(jax.random.split(key_reset, self.episodes))
        params_r, params_h = seed_params(p.caregiver, "robot", p.i), seed_params(p.receiver, "human", p.j)
        sums = {"return": 0.0, **{k: 0.0 for k in EPISODE_TERMS if k in state.metrics}}
        steps = []
        for t in range(self.env.episode_steps):
            keys = jax.random.split(jax.random.fold_in(key_act, t))
            action = act(params_r, params_h, state.obs, z, keys)
            state = self.step(state, action)
            new = {"return": state.reward, **state.metrics}
            if self.behaviour_step is not None:
                new.update(self.behaviour_step(state, action))
                sums.setdefault("behaviour", 0.0)
            sums = {k: v + new[k] for k, v in sums.items()}
            if by_step:
                steps.append({k: new[k] for k in sums if k != "behaviour"})
        sums["task_success"] = state.info["task_success"].astype(jnp.float32)
        out = {k: np.asarray(v) for k, v in sums.items()}
        if by_step:
            out["by_step"] = {k: np.stack([np.asarray(s[k]) for s in steps]) for k in steps[0]}
        return out
