"""How deep a food particle sinks into the head when it hits it, against the physics step and the food
contacts' time constant (C MuJoCo, the Jaco scene, 2-core CPU; the soak's deep contacts are food on the head).

    python docs/bench/h100_soak_baxter_jax_warp_20261222/food_impact_probe.py

Food particle 0 is placed just above the top of the head (a sphere) at a random height within one step's
travel, thrown straight down at v, and stepped for 0.2 s; the deepest food-head contact is kept, over 40
random phases. The scene: dt 0.02 s, food and food-contact solref 0.04 (the least MuJoCo's refsafe allows at
that dt, 2·dt). The variants scale both together.
"""

import mujoco
import numpy as np

rng = np.random.default_rng(0)
for dt, timeconst in ((0.02, 0.04), (0.01, 0.02), (0.004, 0.008)):
    m = mujoco.MjModel.from_xml_path("assets/feeding_jaco.xml")
    m.opt.timestep = dt
    m.geom_solref[m.geom_solref[:, 0] == 0.04, 0] = timeconst  # food and the surfaces it touches
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    head = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "human_head")
    food = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "food_0")
    joint = m.body_jntadr[m.geom_bodyid[food]]
    qadr, vadr = m.jnt_qposadr[joint], m.jnt_dofadr[joint]
    top = d.geom_xpos[head].copy()
    surface = top[2] + m.geom_size[head][0]
    for v in (0.5, 1.0, 2.0):
        deepest = []
        for _ in range(40):
            mujoco.mj_resetData(m, d)
            mujoco.mj_forward(m, d)
            d.qpos[qadr:qadr + 3] = [top[0], top[1], surface + 0.006 + rng.uniform(0, v * 0.02)]
            d.qvel[vadr:vadr + 6] = 0
            d.qvel[vadr + 2] = -v
            best = 0.0
            for _ in range(int(0.2 / dt)):
                mujoco.mj_step(m, d)
                for c in d.contact[:d.ncon]:
                    if {c.geom1, c.geom2} == {food, head}:
                        best = max(best, -c.dist)
            deepest.append(best)
        print(f"dt {dt} s, food solref {timeconst} s, hit at {v} m/s: deepest {100 * max(deepest):.2f} cm, "
              f"mean {100 * np.mean(deepest):.2f} cm over 40 phases")
