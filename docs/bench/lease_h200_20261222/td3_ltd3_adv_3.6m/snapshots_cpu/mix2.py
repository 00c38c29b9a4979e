"""Caregiver seed 2: snapshots 130/400/440 and within-episode alternation (every 8 steps), on two key sets;
receiver = 440 seed 2, uniform z. Plus the seed-slot continuity check (param distance 440 slot i vs 400 slot j)."""
import json, sys, time
import jax, jax.numpy as jnp, numpy as np
from mjx_assist.evaluation import LoadedRun, episode_key
from mjx_assist.agents.adversary import uniform_latents
R = "runs/jaco-td3-ltd3-adv-s0x3-6000000"
r440 = LoadedRun("root/" + R); env = r440.env
runs = {"440": r440, "400": LoadedRun("root400/" + R, env=env), "130": LoadedRun("root130/" + R, env=env)}
lr, lh = r440.learners["robot"], r440.learners["human"]
E, SW = 16, 8
flat = lambda t: jnp.concatenate([x.ravel() for x in jax.tree.leaves(t)])
for a in ("400", "130"):
    d = [[float(jnp.linalg.norm(flat(jax.tree.map(lambda x: x[i], r440.params["robot"]["pi"])) -
                                 flat(jax.tree.map(lambda x: x[j], runs[a].params["robot"]["pi"])))) for j in range(3)] for i in range(3)]
    print(json.dumps({"param_dist_440_vs_" + a: np.round(d, 1).tolist()}), flush=True)
seed = lambda n, s=2: jax.tree.map(lambda x: x[s], runs[n].params["robot"])
variants = [("130", "130"), ("400", "400"), ("440", "440"), ("130", "440"), ("400", "440")]
jobs = [(b, v) for b in (0, 7) for v in variants]
stack = lambda xs: jax.tree.map(lambda *x: jnp.stack(x), *xs)
rob = stack([stack([seed(v[0]), seed(v[1])]) for b, v in jobs])
hum = stack([jax.tree.map(lambda x: x[2], r440.params["human"]) for _ in jobs])
keys, zs = [], []
for b, v in jobs:
    kr, kz, _ = jax.random.split(episode_key(b, 2), 3)
    keys.append(jax.random.split(kr, E)); zs.append(uniform_latents(kz, (E, 2)))
keys, zs = jnp.stack(keys), jnp.stack(zs)
@jax.jit
def play(rob, hum, keys, zs):
    st = jax.vmap(jax.vmap(env.reset))(keys)
    def body(c, t):
        st, ret, sp = c
        pr = jax.tree.map(lambda x: x[:, (t // SW) % 2], rob)
        ar = jax.vmap(lambda p, o: lr.mean_action(p, o, jnp.zeros((o.shape[0], 0))))(pr, st.obs["robot"])
        ah = jax.vmap(lh.mean_action)(hum, st.obs["human"], zs)
        st = jax.vmap(jax.vmap(env.step))(st, {"robot": ar, "human": ah})
        return (st, ret + st.reward, sp + st.metrics["spilled"]), None
    z0 = jnp.zeros(keys.shape[:2])
    return jax.lax.scan(body, (st, z0, z0), jnp.arange(200))[0][1:]
ret, sp = map(np.asarray, play(rob, hum, keys, zs))
for k, (b, v) in enumerate(jobs):
    print(json.dumps({"keys": b, "robot": "/".join(v) if v[0] != v[1] else v[0], "return": round(float(ret[k].mean()), 1),
                      "spilled": round(float(sp[k].mean()), 2)}), flush=True)
