"""Does a seed repeat? The same rollout (same resets, same random actions) run twice on one device, compared
bit for bit, per backend.

    python -m mjx_assist.studies.repeat --robot jaco --impl jax warp --batch 8192 --steps 50 --out repeat.jsonl

MuJoCo Warp hands out contact slots and constraint rows through atomic counters, so on a GPU their order can
change between two runs of the same program; sums over them then round differently, and the dynamics can
amplify that. MJX-JAX gives every contact a static slot. This study measures what that means for the env:
for each backend one JSON line with whether the two runs agree exactly, the fraction of envs whose
trajectories differ anywhere, the largest differences in joint positions and per-step rewards, the first
step at which they part, how far apart they are after 1, 2, 5, 10, 20, 50, ... steps (the largest |Δ qpos| over
the batch) and the mean |Δ| of an env's summed reward: a part at rounding level grows as any perturbation does
in this scene (studies/precision.py measures TF32's), while a mean |Δ return| far above that would say more.
On a GPU XLA's scatters may add with atomics too; `XLA_FLAGS=--xla_gpu_deterministic_ops=true` asks for
deterministic ones, and each line records its XLA_FLAGS. `--warp-deterministic` runs the Warp env with Warp's
run-to-run deterministic kernels (envs/physics.py set_warp_determinism; one setting per process).
"""

from __future__ import annotations

import argparse
import os

import jax
import numpy as np

from mjx_assist.envs import IMPLS, ROBOTS, make_env
from mjx_assist.studies.jsonl import emit
from mjx_assist.studies.precision import compiled_trajectory, divergence


def compare(first, second) -> dict:
    """Two runs' (qpos [T, B, nq], reward [T, B]) against each other: exact agreement, the fraction of envs
    that differ at any step, the largest |Δ| of each, the first step (1-based) where any env differs (None when
    none does), and precision.divergence's |Δ qpos| by step and mean |Δ return|."""
    (q1, r1), (q2, r2) = (tuple(np.asarray(x) for x in run) for run in (first, second))
    if q1.shape != q2.shape or r1.shape != r2.shape:
        raise ValueError(f"runs of different shapes: {q1.shape}/{r1.shape} against {q2.shape}/{r2.shape}")
    # bitwise, so that a NaN in both runs at the same place counts as the same
    q_diff = (q1.view(np.uint32) != q2.view(np.uint32)).any(axis=-1)  # [T, B]
    r_diff = r1.view(np.uint32) != r2.view(np.uint32)
    differs = q_diff | r_diff
    steps = np.flatnonzero(differs.any(axis=1))
    return {
        "identical": not differs.any(),
        "envs_differing": float(differs.any(axis=0).mean()),
        "max_abs_dqpos": float(np.nanmax(np.abs(q1 - q2))) if q1.size else 0.0,
        "max_abs_dreward": float(np.nanmax(np.abs(r1 - r2))) if r1.size else 0.0,
        "first_step_differing": int(steps[0]) + 1 if steps.size else None,
        **divergence(q2, r2, q1, r1),
    }


def measure(robot: str, impl: str, batch: int, steps: int, seed: int = 0, warp_deterministic: bool = False) -> dict:
    warp = impl == "warp"
    env = make_env(robot, impl=impl, worlds=batch if warp else None, warp_deterministic=warp and warp_deterministic)
    fn = compiled_trajectory(env, batch, steps)  # random actions for both agents, auto-reset
    key = jax.random.PRNGKey(seed)
    runs = [jax.tree.map(np.asarray, jax.block_until_ready(fn(key))) for _ in range(2)]
    return {"robot": robot, "impl": impl, "batch": batch, "steps": steps, "seed": seed,
            "device": jax.devices()[0].device_kind, "backend": jax.default_backend(),
            "xla_flags": os.environ.get("XLA_FLAGS", ""), "warp_deterministic": env.warp_deterministic,
            **compare(*runs)}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="jaco", choices=ROBOTS)
    p.add_argument("--impl", nargs="+", default=list(IMPLS))
    p.add_argument("--batch", type=int, default=8192)
    p.add_argument("--steps", type=int, default=50)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--warp-deterministic", action="store_true",
                   help="the Warp env with Warp's run-to-run deterministic kernels")
    p.add_argument("--out", help="append JSON lines here")
    args = p.parse_args(argv)
    bad = [i for i in args.impl if i not in IMPLS]
    if bad:
        p.error(f"unknown impl {bad[0]!r}; valid: {', '.join(IMPLS)}")
    if args.batch < 1 or args.steps < 1:
        p.error("--batch and --steps must be at least 1")
    for impl in args.impl:
        emit(measure(args.robot, impl, args.batch, args.steps, args.seed, args.warp_deterministic), args.out)


if __name__ == "__main__":
    main()
