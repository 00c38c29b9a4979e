"""End-to-end training throughput: env steps per second of whole epochs (rollout of both agents, then
every agent's update: GAE and PPO's epochs, or TD3's replay insertion and gradient updates), against the
number of environments, per method.

    python -m mjx_assist.studies.bench_train --robot jaco --method ppo-ppo ppo-lppo ppo-lppo-adv --num-envs 1024 4096
    python -m mjx_assist.studies.bench_train --method td3-td3 td3-ltd3-adv --preset fast   # the preset's envs

    python -m mjx_assist.studies.bench_train --method td3-td3 --num-seeds 3 --batch-size 4096 --update-ratio 0.03125
    python -m mjx_assist.studies.bench_train --method td3-td3 --profile /tmp/trace   # where an epoch's time goes

Each configuration is compiled, then timed alone: one warm-up call, then `--repeats` calls of `--epochs`
epochs; the best call counts. Env steps/s count every seed's steps (`--num-seeds` vmapped in one run, as
train.py's). Prints a markdown table and, with `--out`, JSON lines.

Each JSON line names the XLA_FLAGS it ran under (XLA's GPU options, e.g. which ops become CUDA graphs:
`--xla_gpu_enable_command_buffer`) and JAX's float32 matmul precision (JAX_DEFAULT_MATMUL_PRECISION; null: the
default, which lets a GPU use TF32), so that runs under other settings can sit side by side in one file.

`--profile DIR` then traces one more call (`jax.profiler`, into DIR/<impl>-<method>-<envs>) and adds to its
JSON line the device time per epoch in each part the trainers name (rollout, replay insertion, updates),
the kernel count and the busy share of the wall time (`studies/trace_summary.py`).

Compiling several configurations at once in threads does not help (tracing holds the GIL). Separate
processes sharing a persistent cache (JAX_COMPILATION_CACHE_DIR) do: run every configuration once in
parallel to fill it, then time them one at a time, each now loading its program from the cache.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import jax
import jax.numpy as jnp

from mjx_assist.agents.methods import METHODS
from mjx_assist.config import PRESETS, EnvConfig, TrainConfig, kernel_args
from mjx_assist.envs import IMPLS, ROBOTS, mjx_patch
from mjx_assist.envs.physics import WARP_GRAPHS
from mjx_assist.studies.trace_summary import summarize
from mjx_assist.training import make_trainer

STARTS = ("staggered", "lockstep")


def prepare(robot, method, preset, num_envs, steps_per_env, epochs, starts=None, impl="jax", num_seeds=1, td3=None,
            env=None, warp_deterministic=False, warp_graph="", kernels=None):
    """`td3`: a dict of TD3 settings over the preset's (batch_size, update_ratio), for the off-policy methods;
    `env`: another env than the robot's (the tests' probe task); `warp_deterministic`, `warp_graph`:
    env.warp_deterministic and env.warp_graph for the Warp runs; `kernels`: run fields of KERNEL_FIELDS over the
    defaults (the deterministic ops)."""
    cfg = timed_config(robot, method, preset, num_envs, steps_per_env, epochs, starts, impl, num_seeds, td3,
                       warp_deterministic, warp_graph, kernels)
    trainer = make_trainer(cfg, env)
    carry = trainer.init(cfg.run.seed)
    t0 = time.perf_counter()
    compiled = trainer.compiled_run(carry)
    return cfg, compiled, carry, time.perf_counter() - t0


def timed_config(robot, method, preset, num_envs, steps_per_env, epochs, starts=None, impl="jax", num_seeds=1,
                 td3=None, warp_deterministic=False, warp_graph="", kernels=None):
    """The TrainConfig that `prepare` times (its arguments)."""
    run = {"log_every": epochs, "checkpoint_every": epochs, "num_seeds": num_seeds, **(kernels or {})}
    if num_envs:
        run["num_envs"] = num_envs
    if starts:
        run["stagger_starts"] = starts == "staggered"
    if steps_per_env:
        run["steps_per_env"] = steps_per_env
    extra = {"td3": td3} if td3 and METHODS[method].off_policy else {}
    warp = impl == "warp"
    env_cfg = EnvConfig(robot=robot, impl=impl, warp_deterministic=warp and warp_deterministic,
                        warp_graph=warp_graph if warp else "")
    return TrainConfig.preset(preset, method=method, env=env_cfg, **run, **extra)


def measure(cfg, compiled, carry, epochs, repeats, trace_dir=None):
    """(env steps/s of all seeds, s per epoch) of the best of `repeats` calls after a warm-up; with
    `trace_dir`, a third item: one more call traced there (`profile`)."""
    carry, m = compiled(carry, jnp.int32(epochs))  # warm-up
    jax.block_until_ready(m)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        carry, m = compiled(carry, jnp.int32(epochs))
        jax.block_until_ready(m)
        best = min(best, time.perf_counter() - t0)
        lost = m.get("perf/physics_overflow")
        if lost is not None and bool(jnp.any(lost > 0)):  # other physics than the task's: not a figure
            raise RuntimeError(f"{cfg.env.impl} lost contacts or constraint rows: no measurement")
    out = (epochs * cfg.steps_per_epoch * cfg.run.num_seeds / best, best / epochs)  # env steps of all seeds
    return out if trace_dir is None else out + (profile(compiled, carry, epochs, trace_dir),)


SCOPES = ("rollout", "replay", "updates")  # the parts of an epoch the trainers name (jax.named_scope)


def profile(compiled, carry, epochs, trace_dir) -> dict:
    """One traced call of `epochs` epochs from `carry` (which it consumes): per-epoch device milliseconds and
    kernel counts per part."""
    with jax.profiler.trace(str(trace_dir)):
        carry, m = compiled(carry, jnp.int32(epochs))
        jax.block_until_ready(m)
    try:
        text = compiled.as_text()
    except Exception:  # an executable loaded from the persistent cache may not keep its text: no attribution
        text = ""
    out = summarize(trace_dir, text or "", SCOPES)
    per_epoch = lambda v: round(v / epochs, 3)
    return {"epochs": epochs, "events_per_epoch": per_epoch(out["events"]),
            "busy_ms_per_epoch": per_epoch(out["busy_ms"]), "span_ms_per_epoch": per_epoch(out["span_ms"]),
            "scopes": {k: {"ms_per_epoch": per_epoch(v["ms"]), "events_per_epoch": per_epoch(v["events"]),
                           "idle_before_ms_per_epoch": per_epoch(v["idle_before_ms"])}
                       for k, v in out["scopes"].items()}, "top": out["top"]}


def parse(argv=None):
    """The command line: (args, the TD3 settings over the preset's)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="jaco")
    p.add_argument("--method", nargs="+", default=["ppo-lppo-adv"])
    p.add_argument("--preset", default="fast")
    p.add_argument("--num-envs", type=int, nargs="+", default=[None], help="default: the preset's")
    p.add_argument("--steps-per-env", type=int, help="default: the preset's")
    p.add_argument("--epochs", type=int, default=2, help="epochs per timed call")
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--starts", nargs="+", choices=STARTS, help="episode starts to measure; default: the preset's")
    p.add_argument("--impl", nargs="+", default=["jax"], choices=list(IMPLS), help="physics backends to time")
    p.add_argument("--num-seeds", type=int, default=1, help="seeds vmapped in one run, as train.py --num-seeds")
    p.add_argument("--batch-size", type=int, help="TD3 methods: transitions per update; default: the preset's")
    p.add_argument("--update-ratio", type=float, help="TD3 methods: updates per transition; default: the preset's")
    p.add_argument("--polyak", type=float, help="TD3 methods: td3.polyak (no cost of its own: for the same config as "
                   "the run it times); default: the preset's")
    p.add_argument("--average-polyak", type=float, help="TD3 methods: td3.average_polyak (a slow average of the "
                   "actor kept beside it: one more update per actor step); default: the preset's (none)")
    p.add_argument("--compute-dtype", help="TD3 methods: td3.compute_dtype (float32, bfloat16); default float32")
    p.add_argument("--matmul-precision", help="TD3 methods: td3.matmul_precision of the updates (float32, "
                   "tensorfloat32, bf16); default: JAX's setting")
    p.add_argument("--update-unroll", type=int, help="TD3 methods: td3.update_unroll (update-scan steps per loop "
                   "iteration); default 1")
    p.add_argument("--stacked-critics", action=argparse.BooleanOptionalAction,
                   help="TD3 methods: td3.stacked_critics (the twin critics as one network over stacked parameters)")
    p.add_argument("--fused-agents", action=argparse.BooleanOptionalAction,
                   help="TD3 methods: td3.fused_agents (both agents' updates as one program over zero-padded "
                   "networks); default: the preset's (unfused)")
    p.add_argument("--gemm-bias-grads", action=argparse.BooleanOptionalAction,
                   help="TD3 methods: td3.gemm_bias_grads (bias gradients as matrix products instead of reductions)")
    p.add_argument("--branch-delay", action="store_true", help="TD3 methods: td3.branchless_delay false (a "
                   "branch on the update count picks the actor's steps, to time against the default)")
    p.add_argument("--branch-info", action="store_true", help="TD3 methods: td3.branchless_info false (LTD3's "
                   "information step in a branch at every update, to time against its fixed places)")
    p.add_argument("--warp-deterministic", action="store_true", help="the Warp runs with env.warp_deterministic "
                   "(Warp's run-to-run deterministic kernels)")
    p.add_argument("--warp-graph", default="", choices=("", *WARP_GRAPHS), help="the Warp runs with env.warp_graph "
                   "(how MJX launches Warp's kernels); default MJX's choice")
    p.add_argument("--deterministic-ops", action=argparse.BooleanOptionalAction, default=True,
                   help="run.deterministic_ops: on a GPU, XLA's deterministic kernels (default, as train.py)")
    p.add_argument("--autotune-cache", metavar="DIR", default="", help="run.autotune_cache (with "
                   "--no-deterministic-ops): XLA's autotuner keeps its choices in DIR, and a later process reads them")
    p.add_argument("--autotune", action=argparse.BooleanOptionalAction, default=True, help="run.autotune "
                   "(--no-autotune with --no-deterministic-ops: XLA's default kernels, its autotuner off)")
    p.add_argument("--profile", metavar="DIR", help="trace one more call under DIR and add where its time went")
    p.add_argument("--out", help="append JSON lines here")
    args = p.parse_args(argv)
    for flag, values, valid in (("robot", [args.robot], ROBOTS), ("method", args.method, METHODS),
                                ("preset", [args.preset], PRESETS)):
        for v in values:
            if v not in valid:
                p.error(f"unknown {flag} {v!r}; valid: {', '.join(valid)}")
    if min(n or 1 for n in args.num_envs) < 1 or min(args.epochs, args.repeats, args.num_seeds) < 1:
        p.error("--num-envs, --epochs, --repeats and --num-seeds must be at least 1")
    try:  # the config's own check of the kernels, before any arm compiles (each arm makes its config later)
        TrainConfig().with_run(**kernel_args(args))
    except ValueError as e:
        p.error(str(e))
    td3 = {k: v for k, v in (("batch_size", args.batch_size), ("update_ratio", args.update_ratio),
                             ("polyak", args.polyak), ("average_polyak", args.average_polyak),
                             ("matmul_precision", args.matmul_precision), ("compute_dtype", args.compute_dtype),
                             ("branchless_delay", False if args.branch_delay else None),
                             ("branchless_info", False if args.branch_info else None),
                             ("update_unroll", args.update_unroll),
                             ("stacked_critics", args.stacked_critics),
                             ("fused_agents", args.fused_agents),
                             ("gemm_bias_grads", args.gemm_bias_grads))
           if v is not None}
    return args, td3


def main(argv=None):
    args, td3 = parse(argv)
    jobs = [(i, m, n, st) for i in args.impl for m in args.method for n in args.num_envs for st in (args.starts or [None])]
    device = jax.devices()[0].device_kind
    print(f"| impl | method | seeds | envs | starts | steps/epoch | compile (s) | s/epoch | env steps/s |  ({device})")
    print("|---|---|---|---|---|---|---|---|---|")
    for impl, method, n, starts in jobs:
        cfg, compiled, carry, compile_s = prepare(args.robot, method, args.preset, n, args.steps_per_env, args.epochs,
                                                  starts, impl, args.num_seeds, td3,
                                                  warp_deterministic=args.warp_deterministic,
                                                  warp_graph=args.warp_graph, kernels=kernel_args(args))
        starts = "staggered" if cfg.run.stagger_starts else "lockstep"
        n = cfg.run.num_envs
        trace = os.path.join(args.profile, f"{impl}-{method}-{n}") if args.profile else None
        sps, per_epoch, *prof = measure(cfg, compiled, carry, args.epochs, args.repeats, trace)
        prof = prof[0] if prof else None
        if prof:
            parts = ", ".join(f"{k} {v['ms_per_epoch']:.1f} ms / {v['events_per_epoch']:.0f} events (idle before "
                              f"{v['idle_before_ms_per_epoch']:.1f} ms)" for k, v in prof["scopes"].items())
            print(f"  per epoch: {parts}; busy {prof['busy_ms_per_epoch']:.1f} of {prof['span_ms_per_epoch']:.1f} ms")
        print(f"| {impl} | {method} | {cfg.run.num_seeds} | {n} | {starts} | {cfg.steps_per_epoch} | {compile_s:.1f} | {per_epoch:.3f} | {sps:,.0f} |",
              flush=True)
        if args.out:
            with open(args.out, "a") as f:
                f.write(json.dumps({"robot": args.robot, "impl": impl, "method": method, "preset": args.preset, "num_envs": n,
                                    "starts": starts, "num_seeds": cfg.run.num_seeds,
                                    "batch_size": cfg.td3.batch_size if METHODS[method].off_policy else None,
                                    "steps_per_epoch": cfg.steps_per_epoch, "compile_s": compile_s,
                                    "s_per_epoch": per_epoch, "env_steps_per_s": sps, "device": device,
                                    "updates_per_epoch": cfg.updates_per_epoch if METHODS[method].off_policy else None,
                                    "backend": jax.default_backend(), "profile": prof,
                                    "warp_deterministic": cfg.env.warp_deterministic,
                                    "warp_graph": cfg.env.warp_graph,
                                    "xla_flags": os.environ.get("XLA_FLAGS", ""),
                                    "scatter_free": mjx_patch.SCATTER_FREE,
                                    "deterministic_ops": cfg.run.deterministic_ops,
                                    "autotune_cache": cfg.run.autotune_cache, "autotune": cfg.run.autotune,
                                    "matmul_precision": jax.config.jax_default_matmul_precision,
                                    "td3_matmul_precision": cfg.td3.matmul_precision
                                    if METHODS[method].off_policy else None,
                                    "td3_compute_dtype": cfg.td3.compute_dtype
                                    if METHODS[method].off_policy else None,
                                    "td3_branchless_delay": cfg.td3.branchless_delay
                                    if METHODS[method].off_policy else None,
                                    "td3_update_unroll": cfg.td3.update_unroll
                                    if METHODS[method].off_policy else None,
                                    "td3_stacked_critics": cfg.td3.stacked_critics
                                    if METHODS[method].off_policy else None,
                                    "td3_fused_agents": cfg.td3.fused_agents
                                    if METHODS[method].off_policy else None,
                                    "td3_gemm_bias_grads": cfg.td3.gemm_bias_grads
                                    if METHODS[method].off_policy else None,
                                    "td3_branchless_info": cfg.td3.branchless_info
                                    if METHODS[method].off_policy else None}) + "\n")


if __name__ == "__main__":
    main()
