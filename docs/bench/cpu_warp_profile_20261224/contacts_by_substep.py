"""Contacts and constraint rows of warp_profile's layers 1 and 2 at each substep from the env's resets (Jaco,
8 envs, zero controls, CPU): what layer 1 timed before 2026-12-24, when its timed calls stepped on from its
warm-up (substeps 51-100 in the first call, 101-150 in the next, ...) instead of from the resets.
    JAX_PLATFORMS=cpu python docs/bench/cpu_warp_profile_20261224/contacts_by_substep.py"""
import jax
import numpy as np
from mujoco import mjx

from mjx_assist.envs import make_env
from mjx_assist.studies.warp_profile import WarpLayer, start_states

B = 8
env = make_env("jaco", impl="warp", worlds=B)
data = start_states(env, B)
step = jax.jit(jax.vmap(mjx.step, (None, 0)))
layer2, layer1, d, raw = [], [], data, WarpLayer(env, data)
for _ in range(150):
    d = step(env.physics.models["male"], d)
    layer2.append((int(np.asarray(d._impl.nacon).ravel()[0]), int(np.asarray(d._impl.nefc).sum())))
    raw.step()
    layer1.append((int(raw.d.nacon.numpy()[0]), int(raw.d.nefc.numpy().sum())))
print("substep, (contacts, rows) of all 8 envs: layer 2, layer 1")
for t in (0, 1, 4, 9, 24, 49, 74, 99, 124, 149):
    print(t + 1, layer2[t], layer1[t])
for name, rows in (("layer 2, substeps 1-50", layer2[:50]), ("layer 1, substeps 51-100", layer1[50:100]),
                   ("layer 1, substeps 101-150", layer1[100:150])):
    print(f"{name}: mean contacts {np.mean([r[0] for r in rows]):.1f}, rows {np.mean([r[1] for r in rows]):.1f}")
