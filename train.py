"""Train a caregiver and a care-receiver on the feeding task.

    python train.py --robot jaco --method ppo-lppo-adv            # defaults: fast preset, 6M steps
    python train.py --robot jaco --method td3-ltd3                # TD3 + LTD3, 2M steps (the paper's)
    python train.py --robot jaco --preset paper --total-steps 8000 # a small run (CPU)
    python train.py --resume runs/jaco-ppo-lppo-adv-s0            # continue an interrupted run

Several hosts: run the same command on each, with --distributed (JAX detects Slurm, Open MPI, ...) or
with --coordinator HOST:PORT --num-processes N --process-id I, and --devices 0 to use every host's devices.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys

from mjx_assist.agents.methods import METHODS
from mjx_assist.agents.networks import INITS
from mjx_assist.config import PRESETS, EnvConfig, PPOConfig, TrainConfig, kernel_args
from mjx_assist.envs import ROBOT_ANGLES, ROBOTS
from mjx_assist.envs.physics import IMPLS, WARP_GRAPHS
from mjx_assist.training.checkpoint import read_config
from mjx_assist.training.run_log import ProgressBar

STARTS = ("staggered", "lockstep")
TD3_FLAGS = ("batch_size", "update_ratio", "polyak", "average_polyak", "start_steps", "update_after", "replay_size",
             "pi_lr", "q_lr", "info_every", "info_lr", "matmul_precision",
             "compute_dtype", "update_unroll", "stacked_critics", "fused_agents", "gemm_bias_grads")
LTD3_FLAGS = ("info_every", "info_lr")


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="jaco", help=f"one of: {', '.join(ROBOTS)}")
    p.add_argument("--method", default="ppo-lppo-adv", help=f"one of: {', '.join(METHODS)}")
    p.add_argument("--preset", default="fast", help=f"one of: {', '.join(PRESETS)}")
    p.add_argument("--robot-angles", default="wrapped",
                   help="caregiver's arm angles in its observation: wrapped (as upstream) or sincos (a deviation)")
    p.add_argument("--impl", default="jax", help=f"physics backend: {', '.join(IMPLS)} (MuJoCo Warp; needs warp-lang)")
    p.add_argument("--physics-precision", default="", choices=("", "float32"),
                   help="float32: the env's dot products in full float32 (on a GPU JAX's default may run them in TF32)")
    p.add_argument("--warp-deterministic", action="store_true",
                   help="with --impl warp: MuJoCo Warp's kernels in Warp's run-to-run deterministic mode; on a GPU "
                   "(warp-lang 1.18) it gives non-finite states and does not repeat a seed (docs/benchmarks.md)")
    p.add_argument("--warp-graph", default="", help="with --impl warp: how MJX launches MuJoCo Warp's kernels, one of "
                   f"{', '.join(WARP_GRAPHS)} (default: MJX's choice; docs/benchmarks.md times them)")
    p.add_argument("--init", default="spinning_up", help=f"network initialisation: {', '.join(INITS)}")
    p.add_argument("--pi-out-scale", type=float, help="factor on the policy output layer's initial weights; "
                   "default 0.01")
    p.add_argument("--starts", help="staggered: the first episodes' lengths spread over [1, 200]; lockstep: every "
                   "env starts at step 0 (default: staggered for the fast preset, lockstep for the paper's)")
    td3 = p.add_argument_group("TD3 methods (defaults: the preset's)")
    td3.add_argument("--batch-size", type=int, help="transitions per gradient update")
    td3.add_argument("--update-ratio", type=float, help="gradient updates per transition collected")
    td3.add_argument("--polyak", type=float, help="target ← polyak · target + (1 − polyak) · online per actor step "
                     "(τ = 1 − polyak); Spinning Up's 0.995")
    td3.add_argument("--average-polyak", type=float, help="also keep a slow average of the actor (this factor per "
                     "actor step; 0: none), saved beside it for eval.py --actor average")
    td3.add_argument("--start-steps", type=int, help="env steps per seed with uniform random actions first")
    td3.add_argument("--update-after", type=int, help="transitions in the buffer before the first update")
    td3.add_argument("--replay-size", type=int, help="replay capacity per agent and seed")
    td3.add_argument("--pi-lr", type=float, help="Adam learning rate of the actors (Spinning Up's 1e-3)")
    td3.add_argument("--q-lr", type=float, help="Adam learning rate of the twin critics (Spinning Up's 1e-3)")
    td3.add_argument("--info-every", type=int, help="LTD3: gradient updates between information steps (the paper's 5)")
    td3.add_argument("--info-lr", type=float, help="LTD3: Adam learning rate of the information step (3e-4)")
    td3.add_argument("--compute-dtype", help="the networks' compute dtype: float32 or bfloat16 (mixed precision; "
                     "parameters and losses stay float32); default float32")
    td3.add_argument("--update-unroll", type=int, help="update-scan steps per loop iteration (fewer host round "
                     "trips on a GPU; the same updates to float rounding); default 1")
    td3.add_argument("--fused-agents", action=argparse.BooleanOptionalAction, help="both agents' updates as "
                     "one program over zero-padded networks (fewer kernels on a GPU; the same updates to rounding)")
    td3.add_argument("--stacked-critics", action=argparse.BooleanOptionalAction, help="the twin critics as one network "
                     "over stacked parameters (fewer kernels on a GPU; the same updates to float rounding)")
    td3.add_argument("--gemm-bias-grads", action=argparse.BooleanOptionalAction, help="bias gradients as matrix "
                     "products instead of reductions (faster on a GPU?; the same updates to float rounding)")
    td3.add_argument("--matmul-precision", help="float32 matrix products of the gradient updates: float32, "
                     "tensorfloat32 or bf16 (bfloat16 operands, float32 sums); default: JAX's setting")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--num-seeds", type=int, help="seeds trained together (vmapped); default 1")
    p.add_argument("--total-steps", type=int, help="env steps per seed; default 6,000,000")
    p.add_argument("--num-envs", type=int, help="parallel envs per seed; default from the preset")
    p.add_argument("--steps-per-env", type=int, help="steps per env per epoch; default from the preset")
    p.add_argument("--log-every", type=int, help="epochs per jitted call, after which metrics.csv and the progress "
                   "line are written; default from the preset")
    p.add_argument("--checkpoint-every", type=int, help="epochs between checkpoints of the policies (what eval.py "
                   "reads), a multiple of --log-every; default from the preset")
    p.add_argument("--full-checkpoint-every", type=int,
                   help="epochs between full checkpoints (the whole training state, replay buffers included, what "
                   "--resume needs; the final one is always full), a multiple of --checkpoint-every (also with "
                   "--resume); default: every checkpoint, every 10th for the TD3 methods")
    p.add_argument("--keep-checkpoints", type=int,
                   help="newest checkpoints kept, the final one among them (also with --resume); default 3")
    p.add_argument("--devices", type=int, help="devices to shard the envs over (0: all visible); default 1")
    p.add_argument("--deterministic-ops", action=argparse.BooleanOptionalAction,
                   help="on a GPU, XLA's deterministic kernels, so that a seed repeats in another process (default; "
                   "--no-deterministic-ops: the autotuner's fastest, and a seed does not repeat; also with --resume)")
    p.add_argument("--autotune", action=argparse.BooleanOptionalAction,
                   help="with --no-deterministic-ops, --no-autotune: on a GPU, XLA's default kernels with its "
                   "autotuner off, so that a seed repeats in another process at a few per cent of the speed "
                   "(default: autotuned; also with --resume)")
    p.add_argument("--autotune-cache", metavar="DIR", help="with --no-deterministic-ops: on a GPU, XLA's "
                   "autotuner keeps its choices in DIR and later runs on this machine read them, so a seed repeats "
                   "with the autotuned kernels (also with --resume; '' for none)")
    p.add_argument("--run-dir", help="default runs/<robot>-<method>-s<seed>")
    p.add_argument("--resume", metavar="RUN_DIR", help="continue the run in RUN_DIR from its newest readable checkpoint")
    multi = p.add_argument_group("several hosts (jax.distributed.initialize)")
    multi.add_argument("--distributed", action="store_true", help="join a multi-host run; JAX detects the cluster")
    multi.add_argument("--coordinator", metavar="HOST:PORT", help="process 0's address (implies --distributed)")
    multi.add_argument("--num-processes", type=int, help="processes in the run, with --coordinator")
    multi.add_argument("--process-id", type=int, help="this process's index, with --coordinator")
    args = p.parse_args(argv)
    if args.coordinator and (args.num_processes is None or args.process_id is None):
        p.error("--coordinator needs --num-processes and --process-id")
    if args.num_processes is not None and not 0 <= (args.process_id or 0) < args.num_processes:
        p.error(f"--process-id must be in [0, {args.num_processes})")
    args.distributed = args.distributed or bool(args.coordinator)
    try:
        if args.resume:
            cfg = read_config(args.resume)
            if args.total_steps is not None:
                cfg = cfg.with_run(total_steps=args.total_steps)
            if args.devices is not None:
                cfg = cfg.with_run(devices=args.devices)
            if args.keep_checkpoints is not None:
                cfg = cfg.with_run(keep_checkpoints=args.keep_checkpoints)
            if args.full_checkpoint_every is not None:
                cfg = cfg.with_run(full_checkpoint_every=args.full_checkpoint_every)
            if kernels := kernel_args(args):
                cfg = cfg.with_run(**kernels)
            return cfg, True, args
        for flag, value, valid in (("robot", args.robot, ROBOTS), ("method", args.method, METHODS),
                                   ("preset", args.preset, PRESETS), ("robot-angles", args.robot_angles, ROBOT_ANGLES),
                                   ("init", args.init, INITS), ("impl", args.impl, IMPLS)):
            if value not in valid:
                p.error(f"unknown {flag} {value!r}; valid: {', '.join(valid)}")
        run = {k: v for k, v in (("seed", args.seed), ("num_seeds", args.num_seeds), ("total_steps", args.total_steps),
                                 ("num_envs", args.num_envs), ("steps_per_env", args.steps_per_env),
                                 ("log_every", args.log_every), ("checkpoint_every", args.checkpoint_every),
                                 ("full_checkpoint_every", args.full_checkpoint_every), ("devices", args.devices),
                                 ("keep_checkpoints", args.keep_checkpoints))
               if v is not None} | kernel_args(args)
        run["run_dir"] = args.run_dir or f"runs/{args.robot}-{args.method}-s{args.seed}"
        if args.starts is not None:
            if args.starts not in STARTS:
                p.error(f"unknown starts {args.starts!r}; valid: {', '.join(STARTS)}")
            run["stagger_starts"] = args.starts == "staggered"
        for flag in ("warp_deterministic", "warp_graph"):
            if getattr(args, flag) and args.impl != "warp":
                p.error(f"--{flag.replace('_', '-')} is MuJoCo Warp's setting: it needs --impl warp")
        env = EnvConfig(robot=args.robot, robot_angles=args.robot_angles, impl=args.impl,
                        matmul_precision=args.physics_precision, warp_deterministic=args.warp_deterministic,
                        warp_graph=args.warp_graph)
        ppo = {"init": args.init, **({} if args.pi_out_scale is None else {"pi_out_scale": args.pi_out_scale})}
        cfg = TrainConfig.preset(args.preset, method=args.method, env=env, ppo=PPOConfig(**ppo), **run)
        td3 = {k: v for k in TD3_FLAGS if (v := getattr(args, k)) is not None}
        if td3:
            if not METHODS[args.method].off_policy:
                p.error(f"--{next(iter(td3)).replace('_', '-')} applies to the TD3 methods, not {args.method}")
            if METHODS[args.method].human != "ltd3" and (info := [k for k in LTD3_FLAGS if k in td3]):
                p.error(f"--{info[0].replace('_', '-')} applies to an LTD3 receiver, not {args.method}")
            cfg = dataclasses.replace(cfg, td3=dataclasses.replace(cfg.td3, **td3))
        return cfg, False, args
    except ValueError as e:
        p.error(str(e))


def main(argv=None):
    cfg, resume, args = parse(argv)
    from mjx_assist.training import sharding, train

    if args.distributed:
        try:
            sharding.initialize_distributed(args.coordinator, args.num_processes, args.process_id)
        except Exception as e:  # noqa: BLE001  JAX raises ValueError or RuntimeError, often multi-line
            sys.exit(f"train.py: error: cannot join a multi-host run: {str(e).strip().splitlines()[0][:300]}")

    print(f"{cfg.env.robot} {cfg.method}: {cfg.num_epochs} epochs of {cfg.steps_per_epoch:,} env steps x "
          f"{cfg.run.num_seeds} seeds -> {cfg.run.run_dir}", file=sys.stderr)
    try:
        out = train(cfg, progress_fn=ProgressBar(cfg.num_epochs * cfg.steps_per_epoch), resume=resume)
    except ValueError as e:
        sys.exit(f"train.py: error: {e}")
    print(json.dumps({k: out[k] for k in ("run_dir", "checkpoint", "epochs")}))
    m = out["metrics"] or {}
    print(f"return {m.get('train/episode_return', float('nan')):.2f}, task success "
          f"{m.get('train/episode_task_success', float('nan')):.2f}, {m.get('perf/sps', float('nan')):,.0f} steps/s "
          f"(compile {m.get('perf/compile_s', float('nan')):.0f} s)")


if __name__ == "__main__":
    main()
