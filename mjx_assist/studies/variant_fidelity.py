"""Does a cheaper scene keep the task? Whole episodes of the shipped scene and of each variant from the same
resets and the same action draws, compared episode by episode: return, food eaten, spilled, hits, success.

`python -m mjx_assist.studies.variant_fidelity --impl warp --variant iterations_3 iterations_2 --envs 64`

The first (impl, "faithful") is the reference; every other configuration, the shipped scene on another backend
included (`--impl warp jax`), is paired with it. Food is chaotic over 200 steps, so a variant is judged against
the spread that an accepted change of physics (the other backend) shows, not against zero. Speed is the
benchmark's (`bench --variant`), not this study's.
"""

from __future__ import annotations

import argparse

import jax
import numpy as np

from mjx_assist.envs import IMPLS, ROBOTS
from mjx_assist.studies.bench import VARIANTS, bench_env
from mjx_assist.studies.jsonl import emit
from mjx_assist.studies.rollout import make_episodes, scripted_policy

KEYS = ("return", "eaten", "spilled", "hit", "task_success", "overflow")
COUNTS = ("eaten", "spilled", "hit")  # per-episode counts: how many episodes end with the reference's


def episodes(robot: str, impl: str, variant: str, envs: int, policy: str, noise: float, seed: int) -> dict:
    """Per-episode sums (KEYS) of `envs` episodes of one configuration."""
    env = bench_env(robot, envs, variant, impl)
    run = make_episodes(env, envs, scripted_policy(policy, env, noise))  # only the feeder reads its noise
    sums = jax.device_get(run(jax.random.PRNGKey(seed)))
    return {k: np.asarray(sums[k], np.float64) for k in KEYS}


def compare(ref: dict, other: dict) -> dict:
    """Means of `other`, and its paired differences from `ref` (mean, standard error, largest) per key."""
    n = len(ref["return"])
    diff = {k: other[k] - ref[k] for k in KEYS}
    return {
        "mean": {k: float(other[k].mean()) for k in KEYS},
        "diff": {k: {"mean": float(d.mean()), "se": float(d.std(ddof=1) / np.sqrt(n)),
                     "max_abs": float(np.abs(d).max())} for k, d in diff.items()},
        "same_as_reference": {k: int((other[k] == ref[k]).sum()) for k in COUNTS},
    }


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="jaco", choices=list(ROBOTS))
    p.add_argument("--impl", nargs="+", default=["warp"], choices=list(IMPLS),
                   help="backends; the first one's shipped scene is the reference")
    p.add_argument("--variant", nargs="+", default=["iterations_3"], choices=list(VARIANTS),
                   help="scene variants (bench.VARIANTS) run on the first backend")
    p.add_argument("--envs", type=int, default=64, help="episodes per configuration and policy")
    p.add_argument("--policy", nargs="+", default=["feeder", "random"], choices=["feeder", "random", "zero"])
    p.add_argument("--noise", type=float, default=0.5, help="std of the noise on the scripted feeder's actions")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", help="append the JSON lines to this file")
    args = p.parse_args(argv)
    if args.envs < 2:
        p.error("--envs must be at least 2 (a standard error needs two episodes)")
    if args.noise < 0:
        p.error("--noise must be at least 0")
    first = args.impl[0]
    configs = [(first, v) for v in args.variant if v != "faithful"] + [(i, "faithful") for i in args.impl[1:]]
    for policy in args.policy:
        ref = episodes(args.robot, first, "faithful", args.envs, policy, args.noise, args.seed)
        head = {"robot": args.robot, "policy": policy, "noise": args.noise if policy == "feeder" else 0.0,
                "envs": args.envs, "seed": args.seed, "reference": {"impl": first, "variant": "faithful"}}
        emit({**head, "impl": first, "variant": "faithful", **compare(ref, ref)}, args.out)
        for impl, variant in configs:
            row = compare(ref, episodes(args.robot, impl, variant, args.envs, policy, args.noise, args.seed))
            emit({**head, "impl": impl, "variant": variant, **row}, args.out)


if __name__ == "__main__":
    main()
