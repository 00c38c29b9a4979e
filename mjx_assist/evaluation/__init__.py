"""Evaluation of trained policies: one jitted program for any set of caregiver-receiver pairings
(engine.py), the runs it reloads (runs.py), the behaviour vector (behaviour.py), what a cached result was
computed with (fingerprint.py) and eval.py's command line (cli.py)."""

from mjx_assist.evaluation.engine import Engine, Pairing, episode_key, policy_action
from mjx_assist.evaluation.runs import LoadedRun, checkpoint_id, seed_params

__all__ = ["Engine", "LoadedRun", "Pairing", "checkpoint_id", "episode_key", "policy_action", "seed_params"]
