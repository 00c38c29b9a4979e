"""Evaluation requests and the cache of their results. Each request names what it evaluates (its cache key:
the policies' checkpoint ids, the episodes, the seed) and the pairings that answer it. `Evaluator.resolve`
serves the cached requests and plays the pairings of all the others in one engine run, so that a robot's
table pairings, z audit and diversity corners are one batch; an interrupted protocol computes nothing
twice. Every key also names the env's fingerprint and the code version: a result computed before the env,
the reward or the episode code changed is never served."""

from __future__ import annotations

import hashlib
import json
import pathlib
from collections.abc import Callable
from dataclasses import dataclass, field

from mjx_assist.evaluation import Pairing, checkpoint_id, episode_key
from mjx_assist.evaluation.fingerprint import code_version, env_fingerprint
from mjx_assist.protocol.files import jsonable, read_json, write_json


@dataclass
class Request:
    key: dict
    """What is evaluated; with the env and code added, the cache key."""
    pairings: list
    """The engine's pairings that answer it."""
    reduce: Callable[[list[dict]], dict]
    """Per-pairing results (numpy) -> the JSON-able result that is stored."""
    about: dict = field(default_factory=dict)
    """Provenance stored beside the result (run dirs), not part of the key."""


def style_requests(run, styles, key: dict, reduce, eval_seed: int) -> list[Request]:
    """One request per seed of a run with a latent receiver, its own caregiver and receiver playing one
    pairing per style, every style on the seed's start states. key: the request's fields beside the seed's
    checkpoint id ("run")."""
    return [Request({**key, "run": checkpoint_id(run, i), "eval_seed": eval_seed},
                    [Pairing(run, i, run, i, episode_key(eval_seed, i), z) for z in styles], reduce,
                    about={"run": str(run.dir)}) for i in range(run.num_seeds)]


class ResultCache:
    """One small JSON per finished evaluation under OUT/evals/, named by a hash of its key (which the file
    repeats, and which must match for the file to be used)."""

    def __init__(self, out_dir, on_evaluated=None):
        self.dir = pathlib.Path(out_dir) / "evals"
        self.on_evaluated = on_evaluated
        self.computed = 0
        self.reused = 0

    def path(self, key: dict) -> pathlib.Path:
        text = json.dumps(jsonable(key), sort_keys=True)
        return self.dir / f"{key['kind']}-{hashlib.sha1(text.encode()).hexdigest()[:20]}.json"

    def lookup(self, key: dict):
        """The stored result of key, or None."""
        path = self.path(key)
        if not path.is_file():
            return None
        try:
            stored = read_json(path)
        except (OSError, ValueError):
            return None  # unreadable: computed again
        return stored["result"] if isinstance(stored, dict) and stored.get("key") == jsonable(key) else None

    def store(self, key: dict, result: dict, about: dict | None = None) -> dict:
        result = jsonable(result)
        path = self.path(key)
        write_json(path, {"key": key, "about": about or {}, "result": result})
        self.computed += 1
        if self.on_evaluated is not None:
            self.on_evaluated(path)
        return result


class Evaluator:
    """Answers requests on one env through one engine and one cache."""

    def __init__(self, engine, cache: ResultCache, log=None):
        self.engine, self.cache, self.log = engine, cache, log
        self.env_id = {"env": env_fingerprint(engine.env), "code": code_version()}

    def resolve(self, requests: list[Request], label: str = "") -> list[dict]:
        keys = [{**r.key, **self.env_id} for r in requests]
        results = [self.cache.lookup(k) for k in keys]
        todo = [k for k, r in enumerate(results) if r is None]
        self.cache.reused += len(requests) - len(todo)
        if not todo:
            return results
        pairings = [p for k in todo for p in requests[k].pairings]
        if self.log is not None:
            self.log(f"protocol: {label}evaluating {len(todo)} of {len(requests)} results: {len(pairings)} "
                     f"pairings x {self.engine.episodes} episodes ({len(requests) - len(todo)} cached)")
        outs = self.engine.run(pairings, progress=self._progress(label))
        start = 0
        for k in todo:
            n = len(requests[k].pairings)
            results[k] = self.cache.store(keys[k], requests[k].reduce(outs[start:start + n]), requests[k].about)
            start += n
        return results

    def _progress(self, label):
        if self.log is None:
            return None

        def progress(done, total):
            episodes = total // self.engine.steps
            self.log(f"protocol: {label}{done / total:.0%} of {episodes:,} episodes played ({done:,} env steps)")

        return progress
