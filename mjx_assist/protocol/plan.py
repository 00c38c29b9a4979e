"""Which training runs the protocol needs, and which of them already exist.

A run is reused when a directory under the run root stores a config equal to the one the protocol wants
(the run dir itself, the device count and the checkpoints kept aside). It is then done (its last epoch is
checkpointed), resumed (`train(cfg, resume=True)` from its newest checkpoint) or, if absent, trained."""

from __future__ import annotations

import dataclasses
import json
import os
import pathlib
from dataclasses import dataclass

from mjx_assist.protocol.api import KERNEL_FIELDS, CheckpointError, TrainConfig, latest_epoch, read_config
from mjx_assist.protocol.spec import ProtocolSpec

CAREGIVER, PARTNER = "caregiver", "partner"


@dataclass(frozen=True)
class PlannedRun:
    role: str
    """CAREGIVER (a method's run) or PARTNER (the population whose receivers form the test column)."""
    robot: str
    method: str
    cfg: TrainConfig
    """The config to train or resume with; cfg.run.run_dir is where the run is."""
    done_epochs: int
    """Epochs already checkpointed (0: train from scratch)."""
    stale: bool = False
    """The run's dir holds its config but no checkpoint (train() stopped before its first one): it is moved
    aside (RUN_DIR.no-checkpoint) before training, so that nothing is overwritten."""

    @property
    def dir(self) -> pathlib.Path:
        return pathlib.Path(self.cfg.run.run_dir)

    @property
    def status(self) -> str:
        if self.done_epochs >= self.cfg.num_epochs:
            return "done"
        return "resume" if self.done_epochs else "train"

    @property
    def steps_left(self) -> int:
        """Env steps still to train, over all seeds of the run."""
        return (self.cfg.num_epochs - self.done_epochs) * self.cfg.steps_per_epoch * self.cfg.run.num_seeds


def run_config(base, robot: str, method: str, seed: int, num_seeds: int, steps: int, run_dir) -> TrainConfig:
    """base: a TrainConfig every run derives from, or base(method) -> TrainConfig (the presets differ
    between the PPO and TD3 methods)."""
    base = base(method) if callable(base) else base
    cfg = dataclasses.replace(base, method=method, env=dataclasses.replace(base.env, robot=robot))
    return cfg.with_run(seed=seed, num_seeds=num_seeds, total_steps=steps, run_dir=str(run_dir))


def run_name(cfg: TrainConfig) -> str:
    r = cfg.run
    backend = "" if cfg.env.impl == "jax" else f"-{cfg.env.impl}"  # the JAX runs keep the names they had
    average = "-avg" if cfg.td3.average_polyak > 0 else ""  # a TD3 run that keeps its actor's average
    return f"{cfg.env.robot}-{cfg.method}{average}-s{r.seed}x{r.num_seeds}-{r.total_steps}{backend}"


def wanted_runs(spec: ProtocolSpec, base: TrainConfig) -> list[tuple[str, TrainConfig]]:
    """(role, config) of every run the protocol needs, in training order: per robot, the methods, then the
    partner population."""
    root = pathlib.Path(spec.run_root).absolute()
    out = []
    for robot in spec.robots:
        jobs = [(CAREGIVER, m, spec.seed, spec.seeds, spec.steps_for(m)) for m in spec.methods]
        jobs.append((PARTNER, spec.partner_method, spec.partner_seed, spec.partners, spec.partner_total_steps))
        for role, method, seed, n, steps in jobs:
            cfg = run_config(base, robot, method, seed, n, steps, "")
            if spec.actor_of(method, role) == "average":  # the run keeps the average that the evaluation plays
                cfg = dataclasses.replace(cfg, td3=dataclasses.replace(cfg.td3, average_polyak=spec.average_polyak))
            out.append((role, cfg.with_run(run_dir=str(root / run_name(cfg)))))
    return out


def plan_runs(spec: ProtocolSpec, base: TrainConfig) -> list[PlannedRun]:
    """The protocol's runs with what each still needs. One-line ValueError where a run's own directory
    holds a different run or cannot be resumed in place."""
    root = pathlib.Path(spec.run_root)
    others = sorted(d for d in root.iterdir() if (d / "config.json").is_file()) if root.is_dir() else []
    plan = []
    for role, cfg in wanted_runs(spec, base):
        found = _find(cfg, others)
        if found is None or found[2] is None:
            plan.append(PlannedRun(role, cfg.env.robot, cfg.method, cfg, 0, stale=found is not None))
            continue
        run_dir, stored, epochs = found
        # a resumed run keeps the stored cadence of its checkpoints and its actor's average, if it kept one
        # (train() checks the rest is equal)
        cfg = dataclasses.replace(cfg, td3=dataclasses.replace(cfg.td3, average_polyak=stored.td3.average_polyak))
        plan.append(PlannedRun(role, cfg.env.robot, cfg.method,
                               cfg.with_run(run_dir=stored.run.run_dir if epochs < cfg.num_epochs else str(run_dir),
                                            checkpoint_every=stored.run.checkpoint_every,
                                            full_checkpoint_every=stored.run.full_checkpoint_every),
                               epochs))
    return plan


# run fields that do not change what a run computes: where it is, how it is sharded, how often it is saved,
# and which GPU kernels it ran (deterministic, untuned or autotuned, their choices kept or not: float rounding
# only, as sharding changes)
_IGNORED = ("run_dir", "devices", "keep_checkpoints", "checkpoint_every", "full_checkpoint_every",
            *KERNEL_FIELDS)


def same_run(stored: TrainConfig, wanted: TrainConfig) -> bool:
    if stored.td3.average_polyak > 0 and wanted.td3.average_polyak == 0:
        # a TD3 run that kept the slow average of its actor trained exactly as one without it (the average
        # never acts; tests/test_td3.py): it serves a run wanted without the average, and plays its online actor
        stored = dataclasses.replace(stored, td3=dataclasses.replace(stored.td3, average_polyak=0.0))
    return stored.with_run(**{k: getattr(wanted.run, k) for k in _IGNORED}) == wanted


def _find(cfg: TrainConfig, others: list[pathlib.Path]):
    """(dir, stored config, checkpointed epochs) of an existing run of cfg, or None; epochs is None where
    the run's own dir has no checkpoint. The own dir is looked at first; another dir under the run root is
    taken if it holds the same run, has a checkpoint, and is complete or resumable where it is."""
    own = pathlib.Path(cfg.run.run_dir)
    if (own / "config.json").is_file():
        try:
            stored = read_config(own)
        except CheckpointError as e:
            raise ValueError(f"{e}; move it away or pass another run root") from None
        if not same_run(stored, cfg):
            raise ValueError(f"{own} holds a different run ({_difference(stored, cfg)}); move it away or pass "
                             "another run root")
        epochs = latest_epoch(own)
        if epochs is None:
            return own, stored, None
        if epochs < cfg.num_epochs and not _resumable_in_place(stored, own):
            raise ValueError(f"{own} was moved from {stored.run.run_dir} before it finished: train.py --resume "
                             "needs it where it was trained")
        return own, stored, epochs
    for d in others:
        if d.absolute() == own.absolute():
            continue
        try:
            stored = read_config(d)
        except CheckpointError:
            continue  # not ours to judge; only the run's own dir must read
        if not same_run(stored, cfg):
            continue
        epochs = latest_epoch(d)
        if epochs and (epochs >= cfg.num_epochs or _resumable_in_place(stored, d)):
            return d, stored, epochs
    return None


def _resumable_in_place(stored: TrainConfig, run_dir: pathlib.Path) -> bool:
    # train(resume=True) writes to the stored run dir: only safe where that is this very directory
    return pathlib.Path(stored.run.run_dir).absolute().resolve() == run_dir.absolute().resolve()


def set_aside(run_dir: pathlib.Path) -> pathlib.Path:
    """Move a run dir without checkpoints to RUN_DIR.no-checkpoint[-i]; returns where."""
    target, i = run_dir.with_name(run_dir.name + ".no-checkpoint"), 1
    while target.exists():
        target, i = run_dir.with_name(f"{run_dir.name}.no-checkpoint-{i}"), i + 1
    os.replace(run_dir, target)
    return target


def _difference(stored: TrainConfig, wanted: TrainConfig) -> str:
    a, b = _flat(json.loads(stored.to_json())), _flat(json.loads(wanted.to_json()))
    diffs = [f"{k}: {a.get(k)!r} there, {b.get(k)!r} wanted" for k in sorted(set(a) | set(b))
             if a.get(k) != b.get(k) and k.removeprefix("run.") not in _IGNORED]
    return "; ".join(diffs[:3]) + ("; ..." if len(diffs) > 3 else "")


def _flat(d, prefix=""):
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def describe(plan: list[PlannedRun]) -> str:
    """The up-front summary: how many runs are trained, resumed, reused, and the env steps still to do."""
    count = {s: sum(r.status == s for r in plan) for s in ("train", "resume", "done")}
    steps = sum(r.steps_left for r in plan)
    lines = [(f"protocol: {len(plan)} runs: {count['train']} to train, {count['resume']} to resume, "
             f"{count['done']} reused; {steps:,} env steps to do (all seeds)")]
    for r in plan:
        left = f", {r.steps_left:,} steps to do" if r.steps_left else ""
        left += " (its dir has no checkpoint: moved aside first)" if r.stale else ""
        lines.append(f"  {r.status:6s} {r.role:9s} {r.dir}{left}")
    return "\n".join(lines)


def describe_evaluations(spec: ProtocolSpec) -> str:
    rows = len(spec.methods) * spec.seeds
    per_robot = rows * (rows + spec.partners) if spec.matrix == "full" else rows * (1 + spec.partners)
    styles = (f", and per seed of each latent method a {spec.z_grid}^d z grid and the corner styles x "
              f"{spec.episodes} episodes" if spec.z_grid else " (no z audit nor diversity: --z-grid 0)")
    return (f"protocol: evaluations ({spec.matrix} matrix): {per_robot * len(spec.robots)} caregiver-receiver "
            f"pairings and {spec.partners * len(spec.robots)} partners' own pairs x {spec.episodes} episodes{styles}, "
            "one evaluation program per robot; cached under "
            f"{spec.out / 'evals'}")
