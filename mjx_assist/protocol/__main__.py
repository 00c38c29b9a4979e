"""python -m mjx_assist.protocol: train what is missing, evaluate the cross-play matrix, write the table.

    python -m mjx_assist.protocol --robots jaco --steps 6000000           # 3 methods x 5 seeds + 5 partners
    python -m mjx_assist.protocol --robots jaco pr2 --figures              # also the corner-style videos
    python -m mjx_assist.protocol --dry-run                                # only say what it would do
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import sys


def parse(argv=None):
    from mjx_assist.protocol.api import CHUNK_ENVS, IMPLS, METHODS, PRESETS, ROBOTS, TrainConfig, kernel_args
    from mjx_assist.protocol.spec import ProtocolSpec

    p = argparse.ArgumentParser(prog="python -m mjx_assist.protocol", description=__doc__.splitlines()[0])
    p.add_argument("--robots", nargs="+", default=list(ROBOTS), help=f"caregiver robots ({', '.join(ROBOTS)})")
    p.add_argument("--methods", nargs="+", default=list(METHODS), help=f"methods ({', '.join(METHODS)})")
    p.add_argument("--seeds", type=int, default=5, help="seeds per method, vmapped in one run (default 5)")
    p.add_argument("--seed", type=int, default=0, help="base seed of the methods' runs")
    p.add_argument("--partner-method", default="td3-td3",
                   help="method of the separately trained test partners (default td3-td3, the paper's)")
    p.add_argument("--partners", type=int, default=5, help="seeds of the partner population (default 5)")
    p.add_argument("--partner-seed", type=int, default=1000, help="base seed of the partners (not --seed)")
    p.add_argument("--steps", type=int, help="env steps per seed of each method's run (default: the paper's "
                   "evaluation point, 6M, or 2M for td3-td3 and td3-ltd3)")
    p.add_argument("--partner-steps", type=int, help="env steps per seed of the partners (default --steps, else 2M "
                   "for td3-td3)")
    p.add_argument("--preset", default="fast", help="training preset: fast or paper")
    p.add_argument("--impl", default="jax", help=f"physics backend of every run and of the evaluation: "
                   f"{', '.join(IMPLS)} (MuJoCo Warp; needs warp-lang); runs of another backend are not reused")
    p.add_argument("--devices", type=int, help="devices to shard each run's envs over (0: all)")
    p.add_argument("--num-envs", type=int, help="envs per run (default: the preset's)")
    p.add_argument("--steps-per-env", type=int, help="steps per env and epoch (default: the preset's)")
    p.add_argument("--deterministic-ops", action=argparse.BooleanOptionalAction,
                   help="the runs it trains: on a GPU, XLA's deterministic kernels (default; as train.py's flag; the "
                   "evaluation keeps them either way, so that the table repeats)")
    p.add_argument("--autotune", action=argparse.BooleanOptionalAction,
                   help="with --no-deterministic-ops, --no-autotune: the runs it trains with XLA's autotuner off")
    p.add_argument("--autotune-cache", metavar="DIR",
                   help="with --no-deterministic-ops: the runs it trains keep their autotuning in DIR")
    p.add_argument("--run-root", default="runs", help="where the runs are trained and looked for (default runs)")
    p.add_argument("--out", help="output dir (default RUN_ROOT/protocol)")
    p.add_argument("--episodes", type=int, default=10, help="deterministic episodes per pairing (default 10)")
    p.add_argument("--eval-seed", type=int, default=0, help="seed of the evaluation episodes")
    p.add_argument("--z-grid", type=int, default=9, help="points per latent dimension of the z audit (default 9; "
                   "0: no z audit and no diversity, only the table's columns)")
    p.add_argument("--matrix", default="table", help="cross-play cells: table (own receiver and partners, what the "
                   "table reads; default) or full (also every method's receivers: the population heatmap)")
    p.add_argument("--chunk-envs", type=int, default=CHUNK_ENVS,
                   help=f"most envs the evaluation program steps at once (default {CHUNK_ENVS})")
    p.add_argument("--actor", default="online", help="what the TD3 methods play: online (their actors, the paper's; "
                   "default) or average (the slow average of each actor's iterates: their runs keep one, ...-avg-...)")
    p.add_argument("--average-polyak", type=float, default=0.9998,
                   help="td3.average_polyak of the TD3 methods' runs under --actor average (default 0.9998: "
                   "about the fast preset's last 10 epochs)")
    p.add_argument("--figures", action="store_true", help="also render stills and an MP4 of the corner styles")
    p.add_argument("--dry-run", action="store_true", help="print the plan and stop")
    p.add_argument("--only-run", type=int, metavar="K",
                   help="train only run K of the plan (0-based, as --dry-run lists them) and stop: spreads the "
                   "runs over processes or machines; the full command then finds them done")
    args = p.parse_args(argv)
    try:
        spec = ProtocolSpec(robots=tuple(args.robots), methods=tuple(args.methods), seeds=args.seeds, seed=args.seed,
                            partner_method=args.partner_method, partners=args.partners, partner_seed=args.partner_seed,
                            steps=args.steps, partner_steps=args.partner_steps, run_root=args.run_root,
                            out_dir=args.out, episodes=args.episodes, eval_seed=args.eval_seed, z_grid=args.z_grid,
                            matrix=args.matrix, chunk_envs=args.chunk_envs, actor=args.actor,
                            average_polyak=args.average_polyak)
        for name, value, valid in (("preset", args.preset, PRESETS), ("impl", args.impl, IMPLS)):
            if value not in valid:
                raise ValueError(f"unknown {name} {value!r}; valid: {', '.join(valid)}")
        run = {k: v for k, v in (("devices", args.devices), ("num_envs", args.num_envs),
                                 ("steps_per_env", args.steps_per_env)) if v is not None} | kernel_args(args)

        def base(method, preset=args.preset, run=run, impl=args.impl):  # the preset of the method's family
            cfg = TrainConfig.preset(preset, method=method, **run)
            return dataclasses.replace(cfg, env=dataclasses.replace(cfg.env, impl=impl))

        base("ppo-ppo")  # bad run values fail here, with one line
    except ValueError as e:
        p.error(str(e))
    return p, spec, base, args


def main(argv=None):
    p, spec, base, args = parse(argv)
    from mjx_assist.protocol.api import CheckpointError, env_for
    from mjx_assist.protocol.pipeline import run_protocol
    from mjx_assist.protocol.plan import describe, describe_evaluations, plan_runs

    try:
        if args.dry_run:
            print(describe(plan_runs(spec, base)))
            print(describe_evaluations(spec))
            return
        if args.only_run is not None:
            from mjx_assist.protocol.pipeline import train_one

            plan = plan_runs(spec, base)
            if not 0 <= args.only_run < len(plan):
                raise ValueError(f"--only-run {args.only_run}: the plan has runs 0 to {len(plan) - 1}")
            train_one(plan[args.only_run], None)  # train() builds the run's env from its config
            return
        env_cfg = base(spec.methods[0]).env  # human mode, angle form, backend: shared by every method

        @functools.cache  # one env per robot: its runs share it, and runs of one program share the trainer
        def env_factory(robot):
            # under MuJoCo Warp this is the evaluation's env, its buffer sized for one chunk; each run's
            # training builds its own (pipeline: an env serves a run only where it is sized for it)
            return env_for(dataclasses.replace(env_cfg, robot=robot),
                           spec.chunk_envs if env_cfg.impl == "warp" else None)

        result = run_protocol(spec, base, env_factory, figures_on=args.figures)
    except (ValueError, CheckpointError) as e:
        p.error(str(e).splitlines()[0] if str(e) else type(e).__name__)
    except KeyboardInterrupt:
        print("protocol: interrupted; the same command continues from the finished runs and evaluations",
              file=sys.stderr)
        return 130
    for name, path in result["outputs"].items():
        print(f"{name}: {path}")


if __name__ == "__main__":
    sys.exit(main())
