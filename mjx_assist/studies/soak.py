"""Soak test: many random-action env steps, counting what must never happen in a healthy simulation.

    python -m mjx_assist.studies.soak --robot all --steps 10000000 --batch 8192 --out docs/bench/soak.jsonl
    python -m mjx_assist.studies.soak --impl warp ...   # the same on MuJoCo Warp (needs warp-lang)

Per robot, a batch of envs steps under uniform random actions for both agents (auto-reset at the time
limit) and every step counts, per env: non-finite values (positions, velocities, observations, reward),
food particles in play outside the world (beyond the 6 m × 6 m floor or below it; eaten and spilled
ones leave by design), and contacts that penetrate
deeper than `--penetration` (default 1 cm; MuJoCo's soft contacts allow some millimetres), and which geom
pairs those deep contacts were (`deep_pairs`). Prints one JSON line per robot; a healthy scene has zero of
all three.
"""

from __future__ import annotations

import argparse
import time

import jax
import jax.numpy as jnp
import numpy as np

from mjx_assist.envs import ROBOTS, make_env
from mjx_assist.envs.feeding import IN_PLAY
from mjx_assist.envs.physics import IMPLS
from mjx_assist.envs.wrappers import BatchedAutoReset
from mjx_assist.studies.jsonl import emit

FLOOR_HALF_SIZE = 3.0  # the floor plane of assets/furniture.xml is 6 m × 6 m, at z = 0
BELOW_FLOOR = -0.05  # a particle this far under the floor has fallen through it


def faults(env, state, penetration: float = 0.01) -> dict:
    """Per-env counts of one (batched) state's faults: {"nonfinite", "outside", "penetrating"} ([B]), and
    the deepest contact penetration in metres ([B], ≥ 0)."""
    d = state.data
    values = [d.qpos, d.qvel, state.reward[:, None], *[state.obs[a] for a in sorted(state.obs)]]
    nonfinite = sum(jnp.sum(~jnp.isfinite(v.reshape(v.shape[0], -1)), axis=1) for v in values)
    food = jnp.stack([d.qpos[:, a:a + 3] for a in env.food_qadr], axis=1)  # [B, particles, 3]
    away = (jnp.abs(food[..., :2]) > FLOOR_HALF_SIZE).any(-1) | (food[..., 2] < BELOW_FLOOR)
    # only particles in play count: eaten ones are moved 1 km away (as upstream), and spilled ones fall
    # through the floor, with which food does not collide here (docs/fidelity.md)
    outside = jnp.sum(away & (state.info["food_status"] == IN_PLAY), axis=1)
    deep, depth = penetrations(env, d, penetration)
    return {"nonfinite": nonfinite, "outside": outside, "penetrating": deep, "max_penetration": depth}


def penetrations(env, d, bound: float):
    """Per env of a batched Data: (contacts deeper than `bound` metres, the deepest one, ≥ 0); [B] each."""
    dist, _, world, live = env.physics.contact_slots(d)
    batch = d.qpos.shape[0]
    world = jnp.where(live, world, batch)  # dead slots go to an extra segment, dropped
    deep = live & (dist < -bound)
    count = jax.ops.segment_sum(deep.astype(jnp.int32), world, num_segments=batch + 1)[:batch]
    depth = jax.ops.segment_max(jnp.where(live, -dist, 0.0), world, num_segments=batch + 1)[:batch]
    return count, jnp.maximum(depth, 0.0)  # an env without contacts: segment_max's -inf


def deep_pairs(env, d, bound: float):
    """[ngeom, ngeom] counts, over the whole batch, of contacts deeper than `bound` by (geom 1, geom 2):
    which bodies a fault involves."""
    dist, geom, _, live = env.physics.contact_slots(d)
    ngeom = env.mj_model["male"].ngeom
    g = jnp.clip(geom, 0, ngeom - 1)
    return jnp.zeros((ngeom, ngeom), jnp.int32).at[g[:, 0], g[:, 1]].add((live & (dist < -bound)).astype(jnp.int32))


def make_soak(env, batch: int, chunk: int, penetration: float):
    """soak(state, key) -> (state, totals): `chunk` random-action steps of the batch in one scan; totals
    are the summed fault counts and the deepest penetration seen."""
    wrapped = BatchedAutoReset(env)
    ngeom = env.mj_model["male"].ngeom

    def step(carry, key):
        state, totals = carry
        k_r, k_h = jax.random.split(key)
        action = {"robot": jax.random.uniform(k_r, (batch, env.action_size["robot"]), minval=-1, maxval=1),
                  "human": jax.random.uniform(k_h, (batch, env.action_size["human"]), minval=-1, maxval=1)}
        state = wrapped.step(state, action)
        f = faults(env, state, penetration)
        totals = {k: totals[k] + jnp.sum(f[k]) for k in ("nonfinite", "outside", "penetrating")} | {
            "max_penetration": jnp.maximum(totals["max_penetration"], jnp.max(f["max_penetration"])),
            "deep_pairs": totals["deep_pairs"] + deep_pairs(env, state.data, penetration)}
        return (state, totals), None

    @jax.jit
    def soak(state, key):
        totals = {"nonfinite": jnp.int32(0), "outside": jnp.int32(0), "penetrating": jnp.int32(0),
                  "max_penetration": jnp.float32(0), "deep_pairs": jnp.zeros((ngeom, ngeom), jnp.int32)}
        (state, totals), _ = jax.lax.scan(step, (state, totals), jax.random.split(key, chunk))
        return state, totals

    return wrapped, soak


def run(robot: str, steps: int, batch: int, chunk: int, seed: int, penetration: float, impl: str = "jax") -> dict:
    env = make_env(robot, impl=impl, worlds=batch if impl == "warp" else None)
    wrapped, soak = make_soak(env, batch, chunk, penetration)
    key = jax.random.PRNGKey(seed)
    state = jax.jit(wrapped.reset)(jax.random.split(key, batch))
    calls = max(1, -(-steps // (batch * chunk)))
    totals = {"nonfinite": 0, "outside": 0, "penetrating": 0, "max_penetration": 0.0}
    pairs = 0
    t0 = time.perf_counter()
    for i in range(calls):
        state, t = soak(state, jax.random.fold_in(key, i))
        t = jax.device_get(t)
        for k in ("nonfinite", "outside", "penetrating"):
            totals[k] += int(t[k])
        totals["max_penetration"] = max(totals["max_penetration"], float(t["max_penetration"]))
        pairs = pairs + t["deep_pairs"]
    seconds = time.perf_counter() - t0
    return {"robot": robot, "impl": impl, "env_steps": calls * batch * chunk, "batch": batch, "seed": seed,
            "penetration_bound_m": penetration, **totals, "deep_pairs": name_pairs(env.mj_model["male"], pairs),
            "seconds": seconds, "device": jax.devices()[0].device_kind, "backend": jax.default_backend()}


def name_pairs(mj, counts) -> dict:
    """{"geom / geom": count} of the nonzero cells of a [ngeom, ngeom] count matrix, most frequent first
    (geoms without a name go by their body's name and index)."""
    def name(g):
        return mj.geom(g).name or f"{mj.body(mj.geom_bodyid[g]).name}#{g}"
    cells = [(int(counts[a, b]), a, b) for a, b in zip(*np.nonzero(counts))]
    return {f"{name(a)} / {name(b)}": n for n, a, b in sorted(cells, key=lambda c: (-c[0], c[1], c[2]))}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", nargs="+", default=["all"])
    p.add_argument("--steps", type=int, default=10_000_000, help="env steps per robot (rounded up to whole chunks)")
    p.add_argument("--batch", type=int, default=8192)
    p.add_argument("--chunk", type=int, default=100, help="steps per jitted call")
    p.add_argument("--penetration", type=float, default=0.01, help="contact depth counted as a fault, in m")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--impl", default="jax", choices=list(IMPLS), help="physics backend (MuJoCo Warp: warp)")
    p.add_argument("--out", help="append JSON lines here")
    args = p.parse_args(argv)
    robots = list(ROBOTS) if args.robot == ["all"] else args.robot
    for r in robots:
        if r not in ROBOTS:
            p.error(f"unknown robot {r!r}; valid: {', '.join(ROBOTS)}")
    if min(args.steps, args.batch, args.chunk) < 1 or args.penetration <= 0:
        p.error("--steps, --batch and --chunk must be at least 1 and --penetration positive")
    for robot in robots:
        emit(run(robot, args.steps, args.batch, args.chunk, args.seed, args.penetration, args.impl), args.out)


if __name__ == "__main__":
    main()
