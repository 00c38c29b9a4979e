"""End-to-end training throughput: env steps per second of whole epochs (rollout of both agents, GAE, and
every agent's update), against the number of environments, per method.

    python -m mjx_assist.bench_train --robot jaco --method ppo-ppo ppo-lppo ppo-lppo-adv --num-envs 1024 4096

Each configuration is compiled, then timed alone: one warm-up call, then `--repeats` calls of `--epochs`
epochs; the best call counts. Prints a markdown table and, with `--out`, JSON lines.

`--parallel` compiles every configuration at once, one child process each (threads would not help: tracing
holds the GIL); the children start timing only when all have compiled, and one at a time (a lock file), so
each figure is that of a run alone on an otherwise idle host and device. Compile times then overlap.
"""

from __future__ import annotations

import argparse
import fcntl
import json
import os
import subprocess
import sys
import tempfile
import time

import jax
import jax.numpy as jnp

from mjx_assist.agents.methods import METHODS
from mjx_assist.config import PRESETS, EnvConfig, TrainConfig
from mjx_assist.envs import ROBOTS
from mjx_assist.training import Trainer


def prepare(robot, method, preset, num_envs, steps_per_env, epochs):
    run = {"num_envs": num_envs, "log_every": epochs, "checkpoint_every": epochs}
    if steps_per_env:
        run["steps_per_env"] = steps_per_env
    cfg = TrainConfig.preset(preset, method=method, env=EnvConfig(robot=robot), **run)
    trainer = Trainer(cfg)
    carry = trainer.init(cfg.run.seed)
    t0 = time.perf_counter()
    compiled = trainer.run.lower(carry, jnp.int32(epochs)).compile()
    return cfg, compiled, carry, time.perf_counter() - t0


def measure(cfg, compiled, carry, epochs, repeats):
    carry, m = compiled(carry, jnp.int32(epochs))  # warm-up
    jax.block_until_ready(m)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        carry, m = compiled(carry, jnp.int32(epochs))
        jax.block_until_ready(m)
        best = min(best, time.perf_counter() - t0)
    return epochs * cfg.steps_per_epoch / best, best / epochs


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="jaco")
    p.add_argument("--method", nargs="+", default=["ppo-lppo-adv"])
    p.add_argument("--preset", default="fast")
    p.add_argument("--num-envs", type=int, nargs="+", default=[2048])
    p.add_argument("--steps-per-env", type=int, help="default: the preset's")
    p.add_argument("--epochs", type=int, default=2, help="epochs per timed call")
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--out", help="append JSON lines here")
    p.add_argument("--parallel", action="store_true", help="compile all configurations at once, then time them in turn")
    p.add_argument("--sync", help=argparse.SUPPRESS)  # set by the parent of --parallel children: DIR:COUNT
    args = p.parse_args(argv)
    for flag, values, valid in (("robot", [args.robot], ROBOTS), ("method", args.method, METHODS),
                                ("preset", [args.preset], PRESETS)):
        for v in values:
            if v not in valid:
                p.error(f"unknown {flag} {v!r}; valid: {', '.join(valid)}")
    if min(args.num_envs) < 1 or min(args.epochs, args.repeats) < 1:
        p.error("--num-envs, --epochs and --repeats must be at least 1")
    jobs = [(m, n) for m in args.method for n in args.num_envs]
    if args.parallel and len(jobs) > 1:
        return run_children(args, jobs)
    device = jax.devices()[0].device_kind
    if not args.sync:
        print(f"| method | envs | steps/epoch | compile (s) | s/epoch | env steps/s |  ({device})")
        print("|---|---|---|---|---|---|")
    for method, n in jobs:
        cfg, compiled, carry, compile_s = prepare(args.robot, method, args.preset, n, args.steps_per_env, args.epochs)
        with timing_turn(args.sync):
            sps, per_epoch = measure(cfg, compiled, carry, args.epochs, args.repeats)
        print(f"| {method} | {n} | {cfg.steps_per_epoch} | {compile_s:.1f} | {per_epoch:.3f} | {sps:,.0f} |", flush=True)
        if args.out:
            with open(args.out, "a") as f:
                f.write(json.dumps({"robot": args.robot, "method": method, "preset": args.preset, "num_envs": n,
                                    "steps_per_epoch": cfg.steps_per_epoch, "compile_s": compile_s,
                                    "s_per_epoch": per_epoch, "env_steps_per_s": sps, "device": device,
                                    "backend": jax.default_backend(), "compiled_alongside_others": bool(args.sync)}) + "\n")


class timing_turn:
    """For a --parallel child: wait until every child has compiled, then hold the lock while timing."""

    def __init__(self, sync):
        self.sync, self.f = sync, None

    def __enter__(self):
        if self.sync:
            folder, count = self.sync.rsplit(":", 1)
            open(os.path.join(folder, f"compiled.{os.getpid()}"), "w").close()
            while sum(n.startswith("compiled.") for n in os.listdir(folder)) < int(count):
                if os.path.exists(os.path.join(folder, "abort")):
                    sys.exit("bench_train: another configuration failed; not timing")
                time.sleep(0.2)
            self.f = open(os.path.join(folder, "lock"), "w")
            fcntl.flock(self.f, fcntl.LOCK_EX)

    def __exit__(self, *exc):
        if self.f:
            fcntl.flock(self.f, fcntl.LOCK_UN)
            self.f.close()


def run_children(args, jobs):
    """One child process per configuration; each prints its own table row."""
    env = dict(os.environ, XLA_PYTHON_CLIENT_PREALLOCATE="false")  # the children share the device's memory
    common = ["--robot", args.robot, "--preset", args.preset, "--epochs", str(args.epochs),
              "--repeats", str(args.repeats)]
    common += ["--steps-per-env", str(args.steps_per_env)] if args.steps_per_env else []
    common += ["--out", args.out] if args.out else []
    print(f"| method | envs | steps/epoch | compile (s) | s/epoch | env steps/s |  ({len(jobs)} compiled at once)")
    print("|---|---|---|---|---|---|", flush=True)
    with tempfile.TemporaryDirectory() as folder:
        sync = f"{folder}:{len(jobs)}"
        children = [subprocess.Popen([sys.executable, "-m", "mjx_assist.bench_train", "--method", m, "--num-envs",
                                      str(n), "--sync", sync, *common], env=env) for m, n in jobs]
        failed = 0
        while any(c.returncode is None for c in children):
            time.sleep(0.5)
            for c in children:
                if c.poll() is not None and c.returncode != 0 and not os.path.exists(os.path.join(folder, "abort")):
                    open(os.path.join(folder, "abort"), "w").close()  # the others would wait for it forever
        failed = sum(c.returncode != 0 for c in children)
    if failed:
        sys.exit(f"bench_train: {failed} of {len(jobs)} configurations failed")


if __name__ == "__main__":
    main()
