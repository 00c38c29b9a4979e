"""Throughput of the feeding env: env steps per second (one env step = 0.1 s simulated, both agents acting)
against the batch size. `python -m mjx_assist.studies.bench --robot jaco --batch 1024 4096 16384`.

Each measurement jits one `lax.scan` of `--steps` batched steps with uniform random actions and automatic
resets, runs it once to compile, then times `--repeats` runs. Results print as a markdown table and, with
`--out`, as JSON lines.

`--impl jax warp` times both MJX implementations side by side (MuJoCo Warp's contact buffer sized for the
batch), each JSON line naming its `impl`.

`--compile-only` compiles each configuration's rollout and runs nothing: with JAX's persistent compilation
cache on (JAX_COMPILATION_CACHE_DIR), several such processes fill the cache at once, so that one process can
then time every configuration side by side without compiling (a GPU lease's minutes).

`--engine pybullet` times the PyBullet twin instead (mjx_assist/parity: one process pinned to one core,
the same random actions, the reference reward every step); `--engine both` runs both on this machine and
prints the ratio of MJX env steps/s to one PyBullet process's.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import jax
import mujoco

from mjx_assist.envs import IMPLS, ROBOTS, make_env, mjx_patch
from mjx_assist.envs.control import SUBSTEPS
from mjx_assist.envs.wrappers import BatchedAutoReset
from mjx_assist.studies.rollout import scripted_policy


def _food_geoms(m):
    return [m.geom(f"food_{i}").id for i in range(8)]


def _no_food_food(m):
    # food keeps colliding with the scoop and face (conaffinity 1 there) but not with other food
    m.geom_conaffinity[_food_geoms(m)] = 0


# Physics settings whose cost the benchmark can measure (`--variant`); "faithful" is the shipped scene.
VARIANTS = {
    "faithful": None,
    "iterations_1": lambda m: setattr(m.opt, "iterations", 1),
    # 2 and 3 of the scene's 4 Newton iterations: the candidates that might keep the task (variant_fidelity.py)
    "iterations_2": lambda m: setattr(m.opt, "iterations", 2),
    "iterations_3": lambda m: setattr(m.opt, "iterations", 3),
    "ls_iterations_1": lambda m: setattr(m.opt, "ls_iterations", 1),
    "elliptic": lambda m: setattr(m.opt, "cone", mujoco.mjtCone.mjCONE_ELLIPTIC),
    "no_food_food": _no_food_food,
    "no_contacts": lambda m: setattr(m.opt, "disableflags", m.opt.disableflags | mujoco.mjtDisableBit.mjDSBL_CONTACT),
}


def make_rollout(env, batch: int, steps: int):
    wrapped = BatchedAutoReset(env)
    policy = scripted_policy("random")

    def rollout(key):
        key_reset, key_act = jax.random.split(key)
        state = wrapped.reset(jax.random.split(key_reset, batch))

        def body(state, key):
            action = policy(state.obs, key)
            state = wrapped.step(state, action)
            return state, (state.reward.mean(), state.metrics["overflow"].max())

        state, (rewards, lost) = jax.lax.scan(body, state, jax.random.split(key_act, steps))
        return rewards.mean(), lost.max()

    return jax.jit(rollout)


def bench_env(robot: str, batch: int, variant: str = "faithful", impl: str = "jax", warp_deterministic=False):
    """The env a configuration steps: the variant's scene; under Warp, a contact buffer sized for the batch (and
    with `warp_deterministic`, Warp's deterministic kernels: one setting per process)."""
    warp = impl == "warp"
    return make_env(robot, model_edit=VARIANTS[variant], impl=impl, worlds=batch if warp else None,
                    warp_deterministic=warp and warp_deterministic)


def measure(robot: str, batch: int, steps: int, repeats: int, variant: str = "faithful", impl: str = "jax",
            warp_deterministic: bool = False) -> dict:
    fn = make_rollout(bench_env(robot, batch, variant, impl, warp_deterministic), batch, steps)
    t0 = time.perf_counter()
    lost = [jax.block_until_ready(fn(jax.random.PRNGKey(0)))[1]]
    compile_s = time.perf_counter() - t0
    times = []
    for r in range(repeats):
        t0 = time.perf_counter()
        lost.append(jax.block_until_ready(fn(jax.random.PRNGKey(r + 1)))[1])
        times.append(time.perf_counter() - t0)
    if max(float(x) for x in lost) > 0:  # a backend that dropped contacts would time other physics
        raise RuntimeError(f"{impl} lost contacts or constraint rows at batch {batch}: no measurement")
    best = min(times)
    return {
        "robot": robot,
        "impl": impl,
        "variant": variant,
        "fusion_barrier": mjx_patch.APPLIED,
        "scatter_free": mjx_patch.SCATTER_FREE,
        "warp_deterministic": impl == "warp" and warp_deterministic,
        "batch": batch,
        "steps": steps,
        "device": jax.devices()[0].device_kind,
        "compile_s": round(compile_s, 1),
        "env_steps_per_s": round(batch * steps / best),
        "physics_steps_per_s": round(SUBSTEPS * batch * steps / best),
    }


def compile_only(robot: str, batch: int, steps: int, variant: str = "faithful", impl: str = "jax",
                 warp_deterministic: bool = False) -> float:
    """Seconds to compile (or load from the persistent cache) the rollout `measure` would time; runs nothing."""
    env = bench_env(robot, batch, variant, impl, warp_deterministic)
    t0 = time.perf_counter()
    make_rollout(env, batch, steps).lower(jax.random.PRNGKey(0)).compile()
    return round(time.perf_counter() - t0, 1)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", nargs="+", default=["jaco"], help=f"robots, or 'all' ({', '.join(ROBOTS)})")
    p.add_argument("--batch", nargs="+", type=int, default=[1024, 2048, 4096, 8192, 16384])
    p.add_argument("--steps", type=int, default=100, help="env steps per timed rollout")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--variant", nargs="+", default=["faithful"], choices=list(VARIANTS))
    p.add_argument("--impl", nargs="+", default=["jax"], choices=list(IMPLS),
                   help="MJX implementations to time side by side (warp needs warp-lang)")
    p.add_argument("--warp-deterministic", action="store_true",
                   help="the Warp envs with Warp's run-to-run deterministic kernels (envs/physics.py)")
    p.add_argument("--out", help="append results as JSON lines to this file")
    p.add_argument("--compile-only", action="store_true",
                   help="compile each configuration (into JAX's persistent cache, where set) and time nothing")
    p.add_argument("--engine", default="mjx", choices=["mjx", "pybullet", "both"])
    p.add_argument("--pybullet-steps", type=int, default=1000, help="env steps of the timed PyBullet run")
    args = p.parse_args(argv)
    robots = list(ROBOTS) if args.robot == ["all"] else args.robot
    for r in robots:
        if r not in ROBOTS:
            p.error(f"unknown robot {r!r}; valid robots: {', '.join(ROBOTS)}")
    if args.engine != "mjx":
        try:
            from mjx_assist.parity.speed import pybullet_steps_per_s
        except ImportError as e:
            p.error(f"--engine {args.engine} needs pybullet (pip install pybullet, or the test extra): {e}")
    if args.compile_only:
        if args.engine != "mjx":
            p.error("--compile-only compiles MJX rollouts: it takes --engine mjx")
        for robot in robots:
            for variant in args.variant:
                for batch in args.batch:
                    for impl in args.impl:
                        seconds = compile_only(robot, batch, args.steps, variant, impl, args.warp_deterministic)
                        print(f"compiled {robot} {impl} {variant} batch {batch} steps {args.steps}: {seconds} s",
                              flush=True)
        return
    # engine "mjx" is MJX's JAX implementation, "mjx-warp" MuJoCo Warp through MJX
    print("| robot | engine | variant | barrier | batch | device | compile (s) | env steps/s |")
    print("|---|---|---|---|---|---|---|---|")
    failed = []
    for robot in robots:
        results = []
        if args.engine != "pybullet":
            for variant in args.variant:
                for batch in args.batch:
                    for impl in args.impl:
                        try:
                            res = measure(robot, batch, args.steps, args.repeats, variant, impl,
                                          args.warp_deterministic)
                        except Exception as e:  # noqa: BLE001  one failing configuration (a missing warp-lang,
                            # a buffer overflow) must not cost the lease the others' figures
                            failed.append(f"{robot} {impl} {variant} batch {batch}: {type(e).__name__}: "
                                          f"{(str(e).splitlines() or [''])[0][:200]}")
                            print(f"bench: failed: {failed[-1]}", file=sys.stderr, flush=True)
                            continue
                        results.append(res)
                        print(
                            f"| {robot} | {'mjx' if impl == 'jax' else 'mjx-' + impl} | {variant} | "
                            f"{res['fusion_barrier']} | {batch} | "
                            f"{res['device']} | {res['compile_s']} | {res['env_steps_per_s']:,} |",
                            flush=True,
                        )
                        if args.out and args.engine == "mjx":  # at once: a lease cut short keeps what ran
                            with open(args.out, "a") as f:
                                f.write(json.dumps(res) + "\n")
        if args.engine != "mjx":
            pb_res = pybullet_steps_per_s(robot, args.pybullet_steps)
            results.append(pb_res)
            print(f"| {robot} | pybullet | twin | - | 1 | cpu (1 core) | - | {pb_res['env_steps_per_s']:,} |", flush=True)
            for res in results[:-1]:
                ratio = res["env_steps_per_s"] / pb_res["env_steps_per_s"]
                res["pybullet_ratio"] = round(ratio, 2)
                print(f"ratio {robot}: MJX ({res['impl']}) {res['device']} batch {res['batch']} / one PyBullet process "
                      f"= {ratio:,.2f}")
        if args.out and args.engine != "mjx":  # with the PyBullet ratios, once they are known
            with open(args.out, "a") as f:
                for res in results:
                    f.write(json.dumps(res) + "\n")
    if failed:
        sys.exit(f"bench: {len(failed)} configuration(s) failed: " + "; ".join(failed))


if __name__ == "__main__":
    main()
