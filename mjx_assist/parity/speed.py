"""Env steps per second of the PyBullet twin: one process, one core, uniform random actions of both agents,
the reference reward after every step and a reset (a fresh entry of the initial-state bank) every 200
steps, as one upstream rollout worker would run the task."""

from __future__ import annotations

import math
import os
import time

import numpy as np

from mjx_assist.envs.feeding import EPISODE_STEPS
from mjx_assist.envs.init_bank import load_bank
from mjx_assist.parity.reward_ref import ReferenceReward
from mjx_assist.parity.twin import Twin


def _bank_state(twin: Twin, bank, i: int, rng):
    qpos, qvel = twin.m.qpos0.copy(), np.zeros(twin.m.nv)
    qpos[twin.r_qadr] = bank["arm_q"][i]
    qpos[twin.h_qadr] = np.clip(np.r_[0.0, rng.uniform(-math.pi / 6, math.pi / 6, 3)], twin.h_lo, twin.h_hi)
    for k, a in enumerate(twin.food_qadr):
        qpos[a : a + 7] = bank["food_qpos"][i][k]
    yaw = float(bank["base_yaw"][i])
    twin.set_state(qpos, qvel, bank["base_pos"][i], [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def pybullet_steps_per_s(robot: str, steps: int, seed: int = 0, core: int | None = 0) -> dict:
    """Time `steps` env steps of the twin (pinned to CPU `core` where the OS allows it)."""
    if core is not None and hasattr(os, "sched_setaffinity"):
        before = os.sched_getaffinity(0)
        os.sched_setaffinity(0, {sorted(before)[core % len(before)]})
    else:
        before = None
    try:
        rng = np.random.default_rng(seed)
        bank = load_bank(robot)
        twins = {g: Twin(robot, g) for g in ("male", "female")}
        t0 = time.perf_counter()
        done = EPISODE_STEPS
        for _ in range(steps):
            if done == EPISODE_STEPS:  # reset: a new bank entry, as the MJX env's reset draws one
                i = int(rng.integers(len(bank["female"])))
                twin = twins["female" if bank["female"][i] else "male"]
                _bank_state(twin, bank, i, rng)
                ref, done = ReferenceReward(twin, seed), 0
            a_r, a_h = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 4)
            twin.step(a_r, a_h)
            ref.after_step([a_r, a_h])
            done += 1
        elapsed = time.perf_counter() - t0
        for t in twins.values():
            t.close()
    finally:
        if before is not None:
            os.sched_setaffinity(0, before)
    return {"robot": robot, "engine": "pybullet", "steps": steps, "env_steps_per_s": round(steps / elapsed, 1)}
