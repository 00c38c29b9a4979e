"""`run_protocol(spec, base, env_factory)`: train what is missing, evaluate what is not cached, write the
outputs. Every stage can be interrupted: finished runs and evaluations are reused by the next call."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

from mjx_assist.evaluation.behaviour import behaviour_fn
from mjx_assist.protocol import audit as audit_lib
from mjx_assist.protocol import crossplay, figures, report
from mjx_assist.protocol import diversity as diversity_lib
from mjx_assist.protocol.api import Engine, LoadedRun, TrainConfig, train
from mjx_assist.protocol.cache import Evaluator, ResultCache
from mjx_assist.protocol.files import write_json, write_text
from mjx_assist.protocol.plan import (
    CAREGIVER,
    PARTNER,
    PlannedRun,
    describe,
    describe_evaluations,
    plan_runs,
    set_aside,
)
from mjx_assist.protocol.spec import ProtocolSpec

PAPER_PARTNERS = "td3-td3"


def _stderr(message: str):
    print(message, file=sys.stderr, flush=True)


def run_protocol(spec: ProtocolSpec, base: TrainConfig, env_factory: Callable[[str], object], *,
                 train_fn=train, figures_on: bool = False, renderer=None, log=_stderr, on_evaluated=None) -> dict:
    """Train, evaluate and report; returns {"outputs": {name: path}, "plan": [...], "evaluated": n, "reused": n,
    "table": the table's dict}.

    base: the config every run derives from (preset, network and PPO settings), or base(method) -> config;
    its method, robot, seeds, steps and run dir are the protocol's. env_factory(robot): the env for that
    robot's runs (the tests' probe env, or the feeding env). train_fn: `train` (tests count its calls).
    renderer: with figures_on, a callable state -> RGB frame used instead of the MuJoCo renderer (tests).
    log(str): progress lines. on_evaluated(path): called after each new evaluation is stored. The tables
    are written after each robot, so that a long protocol shows its finished robots."""
    plan = plan_runs(spec, base)
    log(describe(plan))
    out = spec.out
    log(describe_evaluations(spec))
    envs = {}

    def env(robot):  # one env per robot, shared by its runs (building a feeding env takes seconds)
        if robot not in envs:
            envs[robot] = env_factory(robot)
        return envs[robot]

    _train_missing(plan, env, train_fn, log)

    cache = ResultCache(out, on_evaluated)
    outputs, parts, steps = {}, {"matrices": {}, "partners": {}, "audits": {}, "diversity": {}}, {}
    table = None
    for robot in spec.robots:
        t0 = time.perf_counter()
        matrix, partners, audit, diversity, files, trained = _evaluate_robot(spec, robot, plan, env(robot), cache,
                                                                             figures_on, renderer, log)
        log(f"protocol: {robot}: evaluated in {time.perf_counter() - t0:.0f} s")
        parts["matrices"][robot], parts["audits"][robot], parts["diversity"][robot] = matrix, audit, diversity
        parts["partners"][robot] = partners
        outputs.update(files)
        steps.update(trained)
        table = _write_tables(spec, plan, steps, parts, outputs)
        log(f"protocol: wrote {out / 'table.md'} ({', '.join(parts['matrices'])}; {spec.partner_label})")
    log(f"protocol: {cache.computed} evaluations computed, {cache.reused} reused from {cache.dir}")
    return {"outputs": outputs, "plan": table["runs"], "evaluated": cache.computed, "reused": cache.reused,
            "table": table}


def _evaluate_robot(spec, robot, plan, env, cache, figures_on, renderer, log):
    """The cross-play matrix, the z audit and the diversity of one robot's runs, evaluated as one batch,
    their figures, and the env steps in each run's checkpoint."""
    out, outputs = spec.out, {}
    runs = {r.method: LoadedRun(r.dir, env=env, actor=spec.actor_of(r.method)) for r in plan
            if r.robot == robot and r.role == CAREGIVER}
    partner_run = next(r for r in plan if r.robot == robot and r.role == PARTNER)
    pop = crossplay.Population(robot, runs, LoadedRun(partner_run.dir, env=env), spec.partner_label)
    trained = {str(run.dir): int(run.meta["env_steps"]) for run in (*runs.values(), pop.partners)}
    # the latent methods whose styles are evaluated (z audit, diversity); none under z_grid 0
    latent = {m: run for m, run in runs.items() if run.learners["human"].latent_dim > 0 and spec.z_grid}
    name, behaviour = behaviour_fn(env)
    engine = Engine(env, spec.episodes, behaviour=behaviour, chunk_envs=spec.chunk_envs)
    E, seed = spec.episodes, spec.eval_seed
    groups = {"cross": crossplay.requests(pop, E, seed, spec.matrix),
              "partners": crossplay.partner_requests(pop, E, seed),
              **{("audit", m): audit_lib.requests(run, spec.z_grid, E, seed) for m, run in latent.items()},
              **{("diversity", m): diversity_lib.requests(run, spec.z_corner, E, seed, name)
                 for m, run in latent.items()}}
    flat = [req for reqs in groups.values() for req in reqs]
    results = Evaluator(engine, cache, log).resolve(flat, f"{robot}: ")
    answers, k = {}, 0
    for g, reqs in groups.items():
        answers[g], k = results[k:k + len(reqs)], k + len(reqs)

    matrix = crossplay.assemble(pop, answers["cross"], E, seed, spec.matrix)
    partners = crossplay.partner_summary(pop, answers["partners"], matrix)
    outputs[f"crossplay_{robot}.png"] = out / f"crossplay_{robot}.png"
    figures.crossplay_heatmap(matrix, outputs[f"crossplay_{robot}.png"])
    audit = {"runs": {m: audit_lib.assemble(run, answers["audit", m], spec.z_grid, E) for m, run in latent.items()}}
    audit["comparisons"] = audit_lib.compare(audit["runs"])
    for m, a in audit["runs"].items():
        if len(a["worst"]["z"]) == 2:  # a heatmap needs two dimensions
            outputs[f"zaudit_{robot}_{m}.png"] = out / f"zaudit_{robot}_{m}.png"
            figures.audit_heatmap(a, robot, outputs[f"zaudit_{robot}_{m}.png"])
    diversity = {m: diversity_lib.assemble(run, answers["diversity", m], spec.z_corner, E, name)
                 for m, run in latent.items()}
    if figures_on:
        for m, run in latent.items():
            styles = diversity_lib.corners(spec.z_corner, run.learners["human"].latent_dim)
            mp4, png = out / "figures" / f"corners_{robot}_{m}.mp4", out / "figures" / f"corners_{robot}_{m}.png"
            figures.corner_figures(run, 0, styles, spec.eval_seed, robot, mp4, png, renderer=renderer)
            outputs[mp4.name], outputs[png.name] = mp4, png
            log(f"protocol: wrote {mp4} and {png}")
    return matrix, partners, audit, diversity, outputs, trained


def _write_tables(spec, plan, steps, parts, outputs) -> dict:
    """table.json / table.md and the JSON of every part, for the robots evaluated so far; returns the table."""
    out = spec.out
    matrices = parts["matrices"]
    # under z_grid 0 nothing was audited: no per-robot placeholders in the table, no audit or diversity file
    audits, diversity = (parts["audits"], parts["diversity"]) if spec.z_grid else ({}, {})
    partner = {"label": spec.partner_label, "method": spec.partner_method, "seeds": spec.partners,
               "seed": spec.partner_seed, "steps": spec.partner_total_steps, "paper_method": PAPER_PARTNERS}
    runs_info = [_run_info(r, steps) for r in plan]
    table = report.build_table(matrices, spec.methods, partner, runs_info, spec.bootstrap_reps, spec.eval_seed)
    table["td3_actor"] = {"actor": spec.actor,
                          "average_polyak": spec.average_polyak if spec.actor == "average" else None}
    table["partner_pairs"] = parts["partners"]
    table["z_audit"] = bool(spec.z_grid)
    table["diversity"] = {r: {m: {k: d[k] for k in ("behaviour", "diversity", "diversity_std", "within", "per_seed")}
                              for m, d in per.items()} for r, per in diversity.items()}
    table["audit"] = {r: {"worst": {m: {"z": a["worst"]["z"], "return": a["worst"]["return"],
                                        "worst_case": a["worst_case"]} for m, a in au["runs"].items()},
                          "comparisons": au["comparisons"]} for r, au in audits.items()}
    files = {
        "plan.json": {"partners": spec.partner_label, "runs": [{**info, "status_at_start": r.status}
                                                               for info, r in zip(runs_info, plan)]},
        "table.json": table,
        "crossplay.json": {"partners": spec.partner_label, "matrices": matrices},
        **({"audit.json": {"partners": spec.partner_label, "robots": audits},
            "diversity.json": {"partners": spec.partner_label, "robots": diversity}} if spec.z_grid else {}),
    }
    for name, obj in files.items():
        write_json(out / name, obj)
        outputs[name] = out / name
    write_text(out / "table.md", report.markdown(table, diversity, audits))
    outputs["table.md"] = out / "table.md"
    return table


def train_one(r: PlannedRun, env, train_fn=train, log=_stderr):
    """Train (or resume) one planned run; nothing when it is done."""
    if r.status != "done":
        _train_missing([r], lambda robot: env, train_fn, log)


def _train_missing(plan: list[PlannedRun], env, train_fn, log):
    todo = [r for r in plan if r.status != "done"]
    for k, r in enumerate(todo, 1):
        if r.stale:
            log(f"protocol: {r.dir} has no checkpoint; moved it to {set_aside(r.dir)}")
        log(f"protocol: training {k}/{len(todo)}: {r.dir.name} ({r.status}, {r.steps_left:,} env steps)")
        t0 = time.perf_counter()
        last = [t0]

        def progress(steps, metrics, r=r, last=last):
            if time.perf_counter() - last[0] > 30:  # a line every half minute at most
                last[0] = time.perf_counter()
                log(f"  {r.dir.name}: {steps:,}/{r.cfg.num_epochs * r.cfg.steps_per_epoch:,} steps per seed, "
                    f"return {metrics.get('train/episode_return', float('nan')):.2f}")

        train_fn(r.cfg, env=serving(env(r.robot), r.cfg), progress_fn=progress, resume=r.status == "resume")
        log(f"protocol: trained {r.dir.name} in {time.perf_counter() - t0:.0f} s")


def serving(env, cfg: TrainConfig):
    """env where it can train cfg's run, else None (train() then builds the run's own env): a feeding env of
    another backend cannot, nor a MuJoCo Warp env whose buffers are sized for another batch than the run's.
    An env without a backend (the tests' probe task) is the caller's choice."""
    impl = getattr(env, "impl", None)
    if impl is None:
        return env
    if impl != cfg.env.impl or (impl == "warp" and getattr(env, "worlds", None) != cfg.env_worlds):
        return None
    return env


def _run_info(r: PlannedRun, steps: dict) -> dict:
    """steps: run dir -> env steps per seed in the checkpoint evaluated (None: not evaluated yet)."""
    return {"role": r.role, "robot": r.robot, "method": r.method, "seed": r.cfg.run.seed, "seeds": r.cfg.run.num_seeds,
            "env_steps": steps.get(str(r.dir)), "budget_steps": r.cfg.num_epochs * r.cfg.steps_per_epoch,
            "impl": r.cfg.env.impl, "dir": str(r.dir)}
