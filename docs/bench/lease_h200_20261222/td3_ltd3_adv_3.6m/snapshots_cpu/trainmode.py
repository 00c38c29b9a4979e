"""Training-code rollout (OffPolicyTrainer.rollout, ExploringActor, BatchedAutoReset, trainer.init's env reset)
with frozen loaded params; per-episode returns per seed. Optionally the eval Engine on the same count."""
import dataclasses, json, sys, time
import jax, jax.numpy as jnp, numpy as np
from mjx_assist.evaluation import Engine, LoadedRun, Pairing, episode_key
from mjx_assist.training.off_policy import OffPolicyTrainer, ExploringActor

RUN = sys.argv[1]
B = int(sys.argv[2]) if len(sys.argv) > 2 else 16
BASE = int(sys.argv[3]) if len(sys.argv) > 3 else 0
MODE = sys.argv[4] if len(sys.argv) > 4 else "noise"   # noise | det
DO_EVAL = "eval" in sys.argv[5:]
run = LoadedRun(RUN)
cfg = run.cfg
cfg = dataclasses.replace(cfg, method="td3-ltd3",
                          run=dataclasses.replace(cfg.run, num_envs=B, steps_per_env=200, stagger_starts=False, seed=BASE),
                          td3=dataclasses.replace(cfg.td3, replay_size=max(4000, B * 200)))

class DetActor(ExploringActor):
    def act(self, params, obs, z, key, explore):
        return self.learner.mean_action(params, obs, z), {}

class T(OffPolicyTrainer):
    def _actors(self):
        if MODE == "det":
            return {a: DetActor(self.learners[a]) for a in ("robot", "human")}
        return super()._actors()

t0 = time.time()
tr = T(cfg, env=run.env)
carry = tr.init(BASE)
ro = jax.jit(tr.rollout)
c, traj, stats = ro(carry.rollout, run.params, jnp.bool_(False))
ret = np.asarray(traj["reward"]).sum(0)  # [S, B]
out = {"mode": MODE, "B": B, "base": BASE, "stats_return": (np.asarray(stats["return"]) / np.asarray(stats["episodes"])).tolist(),
       "episodes": np.asarray(stats["episodes"]).tolist(),
       "spilled": (np.asarray(stats["spilled"]) / np.asarray(stats["episodes"])).tolist(),
       "per_seed_mean": ret.mean(1).tolist(), "per_ep": np.round(ret, 1).tolist(),
       "time": time.time() - t0}
print(json.dumps(out), flush=True)
if DO_EVAL:
    t0 = time.time()
    for det in (True, False):
        res = Engine(run.env, B, det).run([Pairing(run, s, run, s, episode_key(BASE, s)) for s in range(3)])
        print(json.dumps({"engine_det": det, "per_seed_mean": [float(r["return"].mean()) for r in res],
                          "spilled": [float(r["spilled"].mean()) for r in res],
                          "per_ep": [np.round(r["return"], 1).tolist() for r in res], "time": time.time() - t0}), flush=True)
