"""What a protocol run asks for: robots, methods, seeds, the partner population, budgets, evaluation."""

from __future__ import annotations

import pathlib
from dataclasses import dataclass

from mjx_assist.protocol.api import ACTORS, CHUNK_ENVS, METHODS, ROBOTS


@dataclass(frozen=True)
class ProtocolSpec:
    robots: tuple[str, ...] = tuple(ROBOTS)
    """Caregiver robots; each gets its own runs and its own partner population."""
    methods: tuple[str, ...] = tuple(METHODS)
    """Methods whose caregivers are evaluated (keys of mjx_assist.agents.methods.METHODS)."""
    seeds: int = 5
    """Seeds per method, trained together in one run (RunConfig.num_seeds)."""
    seed: int = 0
    """Base seed of the methods' runs."""
    partner_method: str = "td3-td3"
    """Method of the separately trained population whose receivers form the test column (the paper's:
    td3-td3); every output names it."""
    partners: int = 5
    """Seeds of the partner population."""
    partner_seed: int = 1000
    """Base seed of the partner population: seed i draws fold_in(PRNGKey(partner_seed), i), so a base seed
    other than `seed` gives seeds disjoint from the caregivers' runs."""
    steps: int | None = None
    """Env steps per seed of each method's run (None: the paper's evaluation point of each method, 6 M for
    the PPO methods and TD3-LTD3-adv, 2 M for TD3-TD3 and TD3-LTD3)."""
    partner_steps: int | None = None
    """Env steps per seed of the partner population (None: `steps` if given, else the partner method's
    evaluation point: 2 M for TD3-TD3)."""
    run_root: str = "runs"
    """Where the training runs live (and are looked for, to reuse)."""
    out_dir: str | None = None
    """Where the protocol's outputs go (None: RUN_ROOT/protocol)."""
    episodes: int = 10
    """Deterministic episodes (mean actions) per caregiver-receiver pairing."""
    eval_seed: int = 0
    """Seed of the evaluation episodes' start states and styles."""
    z_grid: int = 9
    """Points per latent dimension of the worst-case-z audit's grid over [-1, 1]^d; 0: no z audit and no
    diversity, only the table's columns (a sixth of a latent method's episodes: what a CPU can afford)."""
    z_corner: float = 0.9
    """The diversity measure's and the figures' styles: the corners (±z_corner, ..., ±z_corner)."""
    matrix: str = "table"
    """Which cross-play cells to evaluate: "table" (each caregiver seed with its own receiver and every
    partner: what the table reads) or "full" (also every method's receivers: the population heatmap)."""
    chunk_envs: int = CHUNK_ENVS
    """Most envs the evaluation program steps at once (pairings x episodes; larger batches run in chunks)."""
    bootstrap_reps: int = 50_000
    """Resamples of the stratified bootstrap (rliable's default)."""
    actor: str = "online"
    """What the TD3 methods' caregivers and receivers play: "online" (their actors, the paper's) or "average"
    (the slow average of each actor's iterates, td3.average_polyak: their runs then keep one, and are named
    ...-avg-...). The partners always play their online actors, as trained."""
    average_polyak: float = 0.9998
    """td3.average_polyak of the TD3 methods' runs under actor="average" (an average over about 1/(1 − p)
    actor steps: 5 000, a fast-preset run's last 10 of 245 epochs of 512 actor steps)."""

    def __post_init__(self):
        for name, values, valid in (("robot", self.robots, ROBOTS), ("method", self.methods, METHODS),
                                    ("partner method", (self.partner_method,), METHODS)):
            for v in values:
                _check(v in valid, f"unknown {name} {v!r}; valid: {', '.join(valid)}")
            _check(len(set(values)) == len(values), f"a {name} is named twice: {', '.join(values)}")
        _check(len(self.robots) > 0 and len(self.methods) > 0, "name at least one robot and one method")
        for name, value in (("seeds", self.seeds), ("partners", self.partners), ("episodes", self.episodes),
                            ("bootstrap reps", self.bootstrap_reps),
                            *([("steps", self.steps)] if self.steps is not None else []),
                            *([("partner steps", self.partner_steps)] if self.partner_steps is not None else [])):
            _check(isinstance(value, int) and value >= 1, f"{name} must be an integer of at least 1, got {value!r}")
        _check(self.matrix in ("table", "full"), f"unknown matrix {self.matrix!r}; valid: table, full")
        _check(self.actor in ACTORS, f"unknown actor {self.actor!r}; valid: {', '.join(ACTORS)}")
        _check(0 < self.average_polyak < 1, f"the average's polyak must be in (0, 1), got {self.average_polyak}")
        _check(isinstance(self.chunk_envs, int) and self.chunk_envs >= 1,
               f"chunk envs must be an integer of at least 1, got {self.chunk_envs!r}")
        _check(self.z_grid == 0 or self.z_grid >= 2,
               f"the z grid needs at least 2 points per dimension (0: no z audit), got {self.z_grid}")
        _check(0 < self.z_corner <= 1, f"the corner style must be in (0, 1], got {self.z_corner}")
        # equal base seeds would give the partners the very seeds (keys) of the caregivers' runs
        _check(self.partner_seed != self.seed,
               f"the partner population needs its own base seed (got {self.partner_seed} for both)")
        for name, path in (("run root", self.run_root), ("output dir", self.out_dir)):
            _check(path is None or not pathlib.Path(path).exists() or pathlib.Path(path).is_dir(),
                   f"the {name} {path} is not a directory")

    @property
    def out(self) -> pathlib.Path:
        return pathlib.Path(self.out_dir) if self.out_dir else pathlib.Path(self.run_root) / "protocol"

    def steps_for(self, method: str) -> int:
        """Env steps per seed of a method's run."""
        return self.steps or METHODS[method].paper_steps

    @property
    def partner_total_steps(self) -> int:
        return self.partner_steps or self.steps or METHODS[self.partner_method].paper_steps

    @property
    def partner_label(self) -> str:
        return f"partners: {self.partner_method}"

    def actor_of(self, method: str, role: str = "caregiver") -> str:
        """The actor that a run of `method` plays in the evaluation (role "partner": always the online one)."""
        return self.actor if role == "caregiver" and METHODS[method].off_policy else "online"


def _check(ok, message):
    if not ok:
        raise ValueError(message)
