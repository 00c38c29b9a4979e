"""Which part of one step depends on the batch width on the CPU: the policy network or the physics?"""
import json, sys
import jax, jax.numpy as jnp
import numpy as np
from mjx_assist.evaluation import LoadedRun, seed_params

run = LoadedRun(sys.argv[1])
env = run.env  # the batched env (wrappers): reset(keys), step(state, action)
keys = jax.random.split(jax.random.PRNGKey(3), 6)
reset, step = jax.jit(jax.vmap(env.reset)), jax.jit(jax.vmap(env.step))
s2, s6 = reset(keys[:2]), reset(keys)
out = {"reset_dq": float(jnp.abs(s2.data.qpos - s6.data.qpos[:2]).max())}
rob, hum = run.learners["robot"], run.learners["human"]
pr, ph = seed_params(run, "robot", 0), seed_params(run, "human", 0)
z6 = jnp.zeros((6, hum.latent_dim))
act = jax.jit(lambda p, o, z: rob.distribution(p, o, z)[0])
zr = jnp.zeros((6, rob.latent_dim))
a2, a6 = act(pr, s2.obs["robot"], zr[:2]), act(pr, s6.obs["robot"], zr)
out["policy_da"] = float(jnp.abs(a2 - a6[:2]).max())
ah6 = jax.jit(lambda p, o, z: hum.distribution(p, o, z)[0])(ph, s6.obs["human"], z6)
# the same actions for both batches: the physics alone
acts6 = {"robot": a6, "human": ah6}
acts2 = jax.tree.map(lambda x: x[:2], acts6)
n2, n6 = step(s2, acts2), step(s6, acts6)
out["physics_dq_step1"] = float(jnp.abs(n2.data.qpos - n6.data.qpos[:2]).max())
for t in range(20):
    n2, n6 = step(n2, acts2), step(n6, acts6)
out["physics_dq_step21"] = float(jnp.abs(n2.data.qpos - n6.data.qpos[:2]).max())
print(json.dumps(out, indent=1))
