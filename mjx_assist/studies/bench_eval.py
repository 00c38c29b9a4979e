"""Cost of the protocol's evaluation stage: the fused engine against the per-pairing loop it replaced, on
the same pairings. `python -m mjx_assist.studies.bench_eval --robot jaco --out docs/bench/eval.jsonl`.

The population has the shape of one robot's protocol (the methods' caregiver seeds, their own receivers,
the partner seeds; the z grid and corner styles of every latent receiver) with freshly initialised
policies: the cost of an episode does not depend on the weights. Lines measured:
- fused_all: every pairing of the robot's evaluation (table cells, z audit, diversity) in one engine run,
  the first call (compile included) and a second one;
- fused_subset / stepwise_subset: the first `--subset` table pairings, fused and one at a time (a host loop
  of 200 jitted batched env steps per pairing, the old protocol's evaluation); the stepwise time of the
  whole evaluation is extrapolated from it (stated as such)."""

from __future__ import annotations

import argparse
import json
import time
import types

import jax

from mjx_assist.agents.methods import METHODS, make_learners
from mjx_assist.config import TrainConfig
from mjx_assist.envs import ROBOTS, make_env
from mjx_assist.evaluation import Engine
from mjx_assist.evaluation.behaviour import behaviour_fn
from mjx_assist.protocol import audit, crossplay, diversity
from mjx_assist.studies.stepwise_eval import Stepwise


def init_run(env, method: str, seeds: int, seed: int, name: str):
    cfg = TrainConfig.preset("fast", method=method, num_seeds=seeds, seed=seed, run_dir=name,
                             env=TrainConfig().env.__class__(robot=env.robot))
    learners = make_learners(cfg, env.obs_size, env.action_size)
    keys = jax.random.split(jax.random.PRNGKey(seed), seeds)
    params = {a: jax.vmap(lrn.init)(keys).params for a, lrn in learners.items()}
    return types.SimpleNamespace(cfg=cfg, dir=name, meta={"epoch": 0, "env_steps": 0}, env=env, num_seeds=seeds,
                                 learners=learners, params=params)


def population_requests(env, methods, seeds, partners, partner_method, episodes, z_points, matrix):
    runs = {m: init_run(env, m, seeds, 0, m) for m in methods}
    pop = crossplay.Population(env.robot, runs, init_run(env, partner_method, partners, 1000, "partners"),
                               f"partners: {partner_method}")
    name, _ = behaviour_fn(env)
    reqs = crossplay.requests(pop, episodes, 0, matrix)
    table = [p for r in reqs for p in r.pairings]
    for run in runs.values():
        if run.learners["human"].latent_dim:
            reqs += audit.requests(run, z_points, episodes, 0) + diversity.requests(run, 0.9, episodes, 0, name)
    return table, [p for r in reqs for p in r.pairings]


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    jax.block_until_ready(out) if not isinstance(out, list) else None
    return out, time.perf_counter() - t0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="jaco", choices=sorted(ROBOTS))
    p.add_argument("--methods", nargs="+", default=list(METHODS))
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--partners", type=int, default=5)
    p.add_argument("--partner-method", default="td3-td3")
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--z-grid", type=int, default=9)
    p.add_argument("--matrix", default="table", choices=crossplay.MATRICES)
    p.add_argument("--subset", type=int, default=20, help="table pairings timed both ways")
    p.add_argument("--chunk-envs", type=int, default=16_384)
    p.add_argument("--no-all", action="store_true", help="skip fused_all (a protocol run logs that time itself)")
    p.add_argument("--out", help="append JSON lines here")
    args = p.parse_args(argv)
    for m in (*args.methods, args.partner_method):
        if m not in METHODS:
            p.error(f"unknown method {m!r}; valid: {', '.join(METHODS)}")
    env = make_env(args.robot)
    table, everything = population_requests(env, args.methods, args.seeds, args.partners, args.partner_method,
                                            args.episodes, args.z_grid, args.matrix)
    device = jax.devices()[0].device_kind
    steps = env.episode_steps * args.episodes
    base = {"robot": args.robot, "episodes": args.episodes, "device": device, "methods": args.methods,
            "seeds": args.seeds, "partners": args.partners, "matrix": args.matrix, "z_grid": args.z_grid}
    lines = []

    def record(mode, pairings, wall, **kw):
        line = {**base, "mode": mode, "pairings": len(pairings), "env_steps": len(pairings) * steps,
                "wall_s": round(wall, 3), "env_steps_per_s": round(len(pairings) * steps / wall), **kw}
        lines.append(line)
        print(json.dumps(line), flush=True)

    _, behaviour = behaviour_fn(env)
    if not args.no_all:
        engine = Engine(env, args.episodes, behaviour=behaviour, chunk_envs=args.chunk_envs)
        _, wall = timed(lambda: engine.run(everything))
        record("fused_all", everything, wall, compile_included=True, table_pairings=len(table))
        _, wall = timed(lambda: engine.run(everything))
        record("fused_all", everything, wall, compile_included=False, table_pairings=len(table))

    subset = table[:args.subset]
    small = Engine(env, args.episodes, behaviour=behaviour)
    _, first = timed(lambda: small.run(subset))
    _, wall = timed(lambda: small.run(subset))
    record("fused_subset", subset, wall, compile_included=False, first_call_s=round(first, 3))
    loop = Stepwise(env, args.episodes, behaviour=behaviour)
    _, first = timed(lambda: [loop.play(pp) for pp in subset[:1]])
    _, wall = timed(lambda: [loop.play(pp) for pp in subset])
    record("stepwise_subset", subset, wall, compile_included=False, first_pairing_s=round(first, 3),
           extrapolated_all_s=round(wall / len(subset) * len(everything), 1))
    if args.out:
        with open(args.out, "a") as f:
            f.writelines(json.dumps(line) + "\n" for line in lines)


if __name__ == "__main__":
    main()
