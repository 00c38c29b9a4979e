"""What a run's checkpoints take on disk, per kind: the policies alone, and the full training state.

    python -m mjx_assist.studies.checkpoint_sizes --robot jaco --method td3-ltd3-adv

Builds the preset's initial training state for one seed on this machine (no training), fills the TD3
methods' replay buffers with random floats as if full (the size of a buffer late in a run: float32 noise
compresses about as little as real transitions do, while the empty slots of a fresh buffer compress to
nothing), writes a policies-only and a full checkpoint to a temporary directory and prints the bytes in
memory and on disk of each part. A seed's share scales linearly with --num-seeds.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import tempfile

import jax
import numpy as np

from mjx_assist.agents.methods import METHODS
from mjx_assist.config import PRESETS, EnvConfig, TrainConfig
from mjx_assist.training import make_trainer
from mjx_assist.training.checkpoint import Checkpoints


def nbytes(tree) -> int:
    return sum(x.size * x.dtype.itemsize for x in jax.tree.leaves(tree))


def disk(path) -> int:
    return sum(f.stat().st_size for f in pathlib.Path(path).rglob("*") if f.is_file())


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="jaco")
    p.add_argument("--method", default="td3-ltd3-adv", help=", ".join(METHODS))
    p.add_argument("--preset", default="fast", help=", ".join(PRESETS))
    args = p.parse_args(argv)
    cfg = TrainConfig.preset(args.preset, method=args.method, env=EnvConfig(robot=args.robot), num_seeds=1)
    trainer = make_trainer(cfg)
    carry = trainer.init(cfg.run.seed)
    if carry.extra is not None:  # full buffers of noise
        rng = np.random.default_rng(0)
        buffers = {a: b.replace(data=jax.tree.map(lambda x: rng.standard_normal(x.shape, np.float32), b.data),
                                size=np.full_like(b.size, b.capacity))
                   for a, b in carry.extra.items()}
        carry = carry.replace(extra=buffers)
    parts = {"policies": trainer.policies(carry.agents),
             "agents (params, targets, Adam)": carry.agents, "envs and rollout": carry.rollout,
             "replay buffers": carry.extra}
    out = {k: nbytes(v) for k, v in parts.items()}
    with tempfile.TemporaryDirectory() as d:
        store = Checkpoints(d)
        store.save(1, carry, cfg, full=False, policies=trainer.policies(carry.agents))
        store.save(2, carry, cfg, full=True, policies=trainer.policies(carry.agents))
        store.close()
        out["disk: policies-only checkpoint"] = disk(store.path(1))
        out["disk: full checkpoint"] = disk(store.path(2))
        out["disk: full, carry item"] = disk(store.path(2) / "carry")
    print(json.dumps({"robot": args.robot, "method": args.method, "preset": args.preset,
                      "num_envs": cfg.run.num_envs, "replay_size": cfg.td3.replay_size,
                      **{k: f"{v / 1e6:.1f} MB" for k, v in out.items()}}, indent=1))


if __name__ == "__main__":
    main()
