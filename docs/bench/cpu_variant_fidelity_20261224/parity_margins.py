"""Margins of the PyBullet parity checks (tests/parity: rollout tracking, spoon pressed on face) on the Warp env
with opt.iterations set to N (4 is the shipped scene)."""
import os, sys, json
os.environ["XLA_FLAGS"] = "--xla_backend_optimization_level=1 --xla_cpu_use_fusion_emitters=false"
sys.path[:0] = ["./tests", "./tests/parity"]
import conftest  # the suite's cache and flags
import jax, numpy as np
import parity_cases as cases
from conftest import BATCH
from mjx_assist.envs import make_env
from mjx_assist.parity.sync import unbatch

it = int(sys.argv[1])
class C(conftest.Compiled):
    def __init__(self):
        edit = (lambda m: setattr(m.opt, "iterations", it)) if it != 4 else None
        self.env = make_env("jaco", impl="warp", worlds=BATCH, model_edit=edit)
        self.reset = jax.jit(jax.vmap(self.env.reset)); self.step = jax.jit(jax.vmap(self.env.step))
c = C(); env = c.env; twins = cases.twins_for("jaco")
worst = {"distance": 0, "ee_velocity": 0, "q_robot": 0, "q_human": 0}
for seed in (1, 2, 3):
    state = cases.start(c, seed=seed)
    rng = np.random.default_rng(4 + seed)
    actions = [{"robot": rng.uniform(-1, 1, (BATCH, 7)), "human": rng.uniform(-1, 1, (BATCH, 4))} for _ in range(20)]
    s, states = state, []
    for a in actions:
        s = c.step(s, cases.batched(a)); states.append(s)
    for b in range(BATCH):
        ref = cases.twin_rollout(twins, state, b, actions)
        for s, r in zip(states, ref):
            u = unbatch(s, b)
            worst["distance"] = max(worst["distance"], abs(r["distance"] - float(u.metrics["distance"])))
            worst["ee_velocity"] = max(worst["ee_velocity"], abs(r["ee_velocity"] - float(u.metrics["ee_velocity"])) / 0.25)
            worst["q_robot"] = max(worst["q_robot"], float(np.abs(r["q_robot"] - np.asarray(u.data.qpos[env.r_qadr])).max()))
            worst["q_human"] = max(worst["q_human"], float(np.abs(r["q_human"] - np.asarray(u.data.qpos[env.h_qadr])).max()))
# spoon pressed on the face, five steps (the suite's seed 13 and two more)
ratios = []
for seed in (13, 14, 15):
    state, push = cases.press_on_face(c, cases.start(c, seed=seed), speed=0.0)
    action = {"robot": push, "human": np.zeros((BATCH, 4), np.float32)}
    s, states = state, []
    for _ in range(5):
        s = c.step(s, cases.batched(action)); states.append(s)
    for b in range(BATCH):
        ref = cases.twin_rollout(twins, state, b, [action] * 5)
        f_mjx = sum(float(unbatch(s, b).obs["human"][22]) for s in states)
        f_pb = sum(r["force_spoon"] for r in ref)
        ratios.append(round(f_pb / max(f_mjx, 1e-9), 3))
print(json.dumps({"iterations": it, "impl": "warp", "rollout_worst": {k: round(v, 5) for k, v in worst.items()},
                  "tolerance": {"distance": 6e-3, "ee_velocity": 0.015, "q_robot": 0.02, "q_human": 2e-3},
                  "spoon_force_pb_over_env": ratios, "force_band": [0.5, 2.0]}))
