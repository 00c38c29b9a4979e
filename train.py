"""Train a caregiver and a care-receiver on the feeding task.

    python train.py --robot jaco --method ppo-lppo-adv            # defaults: fast preset, 6M steps
    python train.py --robot jaco --preset paper --total-steps 8000 # a small run (CPU)
    python train.py --resume runs/jaco-ppo-lppo-adv-s0            # continue an interrupted run
"""

from __future__ import annotations

import argparse
import json
import sys

from mjx_assist.agents.methods import METHODS
from mjx_assist.checkpoint import read_config
from mjx_assist.config import PRESETS, EnvConfig, TrainConfig
from mjx_assist.envs import ROBOTS
from mjx_assist.run_log import ProgressBar


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="jaco", help=f"one of: {', '.join(ROBOTS)}")
    p.add_argument("--method", default="ppo-lppo-adv", help=f"one of: {', '.join(METHODS)}")
    p.add_argument("--preset", default="fast", help=f"one of: {', '.join(PRESETS)}")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--num-seeds", type=int, help="seeds trained together (vmapped); default 1")
    p.add_argument("--total-steps", type=int, help="env steps per seed; default 6,000,000")
    p.add_argument("--num-envs", type=int, help="parallel envs per seed; default from the preset")
    p.add_argument("--steps-per-env", type=int, help="steps per env per epoch; default from the preset")
    p.add_argument("--checkpoint-every", type=int, help="epochs between checkpoints; default from the preset")
    p.add_argument("--devices", type=int, help="devices to shard the envs over (0: all visible); default 1")
    p.add_argument("--run-dir", help="default runs/<robot>-<method>-s<seed>")
    p.add_argument("--resume", metavar="RUN_DIR", help="continue the run in RUN_DIR from its last checkpoint")
    args = p.parse_args(argv)
    try:
        if args.resume:
            cfg = read_config(args.resume)
            if args.total_steps is not None:
                cfg = cfg.with_run(total_steps=args.total_steps)
            if args.devices is not None:
                cfg = cfg.with_run(devices=args.devices)
            return cfg, True
        for flag, value, valid in (("robot", args.robot, ROBOTS), ("method", args.method, METHODS),
                                   ("preset", args.preset, PRESETS)):
            if value not in valid:
                p.error(f"unknown {flag} {value!r}; valid: {', '.join(valid)}")
        run = {k: v for k, v in (("seed", args.seed), ("num_seeds", args.num_seeds), ("total_steps", args.total_steps),
                                 ("num_envs", args.num_envs), ("steps_per_env", args.steps_per_env),
                                 ("checkpoint_every", args.checkpoint_every), ("devices", args.devices))
               if v is not None}
        run["run_dir"] = args.run_dir or f"runs/{args.robot}-{args.method}-s{args.seed}"
        return TrainConfig.preset(args.preset, method=args.method, env=EnvConfig(robot=args.robot), **run), False
    except ValueError as e:
        p.error(str(e))


def main(argv=None):
    cfg, resume = parse(argv)
    from mjx_assist.training import train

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
