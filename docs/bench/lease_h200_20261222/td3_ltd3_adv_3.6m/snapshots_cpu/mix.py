"""Snapshot mixing + churn + z grid. Deterministic actions; receiver = 440 seed s; uniform z from the key."""
import json, sys, time
import jax, jax.numpy as jnp, numpy as np
from mjx_assist.evaluation import Engine, LoadedRun, Pairing, episode_key
from mjx_assist.agents.adversary import uniform_latents

R = "runs/jaco-td3-ltd3-adv-s0x3-6000000"
r440, r400 = LoadedRun("root/" + R), None
r400 = LoadedRun("root400/" + R, env=r440.env)
r130 = LoadedRun("root130/" + R, env=r440.env)
env = r440.env
lr, lh = r440.learners["robot"], r440.learners["human"]
E = int(sys.argv[1]) if len(sys.argv) > 1 else 16
SW = 8
t0 = time.time()

def seed(run, s):
    return jax.tree.map(lambda x: x[s], run.params["robot"])

# variants: 0 = 440 only, 1 = 400 only, 2 = alternate 400/440 every 8 steps
variants = [(0, 0), (1, 1), (1, 0)]  # (snapshot for even block, odd block); 0 -> 440, 1 -> 400
jobs = [(s, v) for s in range(3) for v in range(len(variants))]
P = len(jobs)
stackR = lambda runs: jax.tree.map(lambda *x: jnp.stack(x), *runs)
rob = {  # [P, 2, ...]: the two snapshots each pairing alternates over
    "p": stackR([stackR([seed(r440 if variants[v][b] == 0 else r400, s) for b in range(2)]) for s, v in jobs])}
hum = stackR([jax.tree.map(lambda x: x[s], r440.params["human"]) for s, v in jobs])
keys, zs = [], []
for s, v in jobs:
    kr, kz, _ = jax.random.split(episode_key(0, s), 3)
    keys.append(jax.random.split(kr, E)); zs.append(uniform_latents(kz, (E, 2)))
keys, zs = jnp.stack(keys), jnp.stack(zs)

@jax.jit
def play(rob, hum, keys, zs):
    st = jax.vmap(jax.vmap(env.reset))(keys)
    def body(carry, t):
        st, ret, sp = carry
        blk = (t // SW) % 2
        pr = jax.tree.map(lambda x: x[:, blk], rob["p"])
        ar = jax.vmap(lambda p, o: lr.mean_action(p, o, jnp.zeros((o.shape[0], 0))))(pr, st.obs["robot"])
        ah = jax.vmap(lambda p, o, z: lh.mean_action(p, o, z))(hum, st.obs["human"], zs)
        obs_r = st.obs["robot"]
        st = jax.vmap(jax.vmap(env.step))(st, {"robot": ar, "human": ah})
        return (st, ret + st.reward, sp + st.metrics["spilled"]), obs_r
    z0 = jnp.zeros(keys.shape[:2])
    (st, ret, sp), obs = jax.lax.scan(body, (st, z0, z0), jnp.arange(200))
    return ret, sp, obs

ret, sp, obs = play(rob, hum, keys, zs)
ret, sp = np.asarray(ret), np.asarray(sp)
names = ["440", "400", "alt400/440"]
for k, (s, v) in enumerate(jobs):
    print(json.dumps({"seed": s, "robot": names[v], "return": float(ret[k].mean()), "spilled": float(sp[k].mean()),
                      "per_ep": np.round(ret[k], 0).tolist()}), flush=True)
print("play time", time.time() - t0, flush=True)
# churn: mean |mu_a - mu_b| on the robot states the 440-only pairings visited
obs = np.asarray(obs)  # [T, P, E, o]
for s in range(3):
    k = jobs.index((s, 0))
    o = jnp.asarray(obs[:, k].reshape(-1, obs.shape[-1]))
    nz = jnp.zeros((o.shape[0], 0))
    a = {n: lr.mean_action(seed(r, s), o, nz) for n, r in (("440", r440), ("400", r400), ("130", r130))}
    print(json.dumps({"seed": s, "churn_400_440": float(jnp.abs(a["400"] - a["440"]).mean()),
                      "churn_130_440": float(jnp.abs(a["130"] - a["440"]).mean()),
                      "sat_440": float((jnp.abs(a["440"]) > 0.99).mean()),
                      "mean_abs_440": float(jnp.abs(a["440"]).mean())}), flush=True)
if "zgrid" in sys.argv:
    grid = [(a, b) for a in (-0.9, 0.0, 0.9) for b in (-0.9, 0.0, 0.9)]
    res = Engine(env, 8, True).run([Pairing(r440, 2, r440, 2, episode_key(0, 2), np.array(z, np.float32)) for z in grid])
    for z, r in zip(grid, res):
        print(json.dumps({"z": z, "return": float(r["return"].mean()), "spilled": float(r["spilled"].mean())}), flush=True)
print("total", time.time() - t0)
