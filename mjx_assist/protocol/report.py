"""The paper's table from the cross-play matrices (JSON and markdown): mean ± std over caregiver seeds of
the training and test columns per method and robot (and the std over all episodes, the paper's), a paired
t-test of training against test (same caregiver seeds, same start states), unpaired t-tests against the
baseline, IQM with stratified-bootstrap
intervals, the test of the paper's ordering (plain < latent < latent + adversarial on the test column); beside
it the diversity numbers and the z audit's worst cases."""

from __future__ import annotations

import math

import numpy as np

from mjx_assist.protocol.api import METHODS
from mjx_assist.protocol.crossplay import columns
from mjx_assist.protocol.stats import ALPHA, iqm_ci, mean_std, paired_ttest, trend_test, ttest

COLUMNS = ("train", "test")


def baseline(method: str) -> str | None:
    """Plain co-optimisation with the method's caregiver learner (ppo-ppo for the PPO methods), if it is a
    registered method other than this one."""
    robot = METHODS[method].robot
    for name, m in METHODS.items():
        if (m.robot, m.human, m.adversarial) == (robot, robot, False):
            return None if name == method else name
    return None


def paper_orders(methods) -> list[tuple[str, list[str]]]:
    """(caregiver learner, its methods among these in the paper's order of robustness: plain co-optimisation,
    then the latent receiver, then latent with adversarial styles) for every family with two or more."""
    families = {}
    for m in methods:
        families.setdefault(METHODS[m].robot, []).append(m)
    rank = lambda m: (METHODS[m].human != METHODS[m].robot, METHODS[m].adversarial)
    return [(f, sorted(ms, key=rank)) for f, ms in families.items() if len(ms) > 1]


def build_table(matrices: dict[str, dict], methods, partner: dict, runs: list[dict], reps: int,
                bootstrap_seed: int) -> dict:
    """matrices: robot -> crossplay_matrix(); partner: the population's description; runs: the plan."""
    robots = list(matrices)
    cells, seed_scores = [], {m: {c: [] for c in COLUMNS} for m in methods}
    per = {}
    for robot, matrix in matrices.items():
        for method in methods:
            per[robot, method] = columns(matrix, method, matrix["partners"])
    for robot in robots:
        for method in methods:
            col = per[robot, method]
            cell = {"robot": robot, "method": method}
            for c in COLUMNS:
                cell[c] = {**mean_std(col[c]), "std_episodes": float(np.std(col[f"{c}_episodes"])),
                           "seeds": col[c].tolist()}
                seed_scores[method][c].append(col[c])
            cell["train_vs_test"] = paired_ttest(col["train"], col["test"])
            base = baseline(method)
            if base in methods:
                cell["vs_baseline"] = {"method": base, **{c: ttest(col[c], per[robot, base][c]) for c in COLUMNS}}
            cells.append(cell)
    ordering = []
    for family, order in paper_orders(methods):
        entry = {"family": family, "order": order, "column": "test",
                 "robots": {r: trend_test([[per[r, m]["test"] for m in order]]) for r in robots}}
        if len(robots) > 1:  # stratified: seeds permuted within each robot
            entry["all_robots"] = trend_test([[per[r, m]["test"] for m in order] for r in robots])
        ordering.append(entry)
    iqm = {}
    for method in methods:
        iqm[method] = {}
        for c in COLUMNS:
            scores = np.stack(seed_scores[method][c], axis=1)  # [seeds, robots]: robots are rliable's tasks
            iqm[method][c] = {"all_robots": iqm_ci(scores, reps, seed=bootstrap_seed),
                              **{r: iqm_ci(scores[:, k], reps, seed=bootstrap_seed) for k, r in enumerate(robots)}}
    return {"partners": partner["label"], "partner_population": partner, "robots": robots, "methods": list(methods),
            "episodes_per_pairing": next(iter(matrices.values()))["episodes"], "deterministic": True,
            "alpha": ALPHA, "cells": cells, "ordering": ordering, "iqm": iqm, "runs": runs}


def _cell_text(cell, column, significant_vs_train, significant_vs_base):
    """mean ± std over episodes (the paper's) [± std over seed means]."""
    v = cell[column]
    marks = ("†" if significant_vs_train else "") + ("*" if significant_vs_base else "")
    return f"{v['mean']:.1f} ± {_num(v['std_episodes'], 1)} [± {_num(v['std'], 1)}]{marks}"


def _p(test) -> str:
    p = test["p"]
    return "n/a" if p is None or (isinstance(p, float) and math.isnan(p)) else f"{p:.3g}" + (" (s)" if test["significant"] else "")


def markdown(table: dict, diversity: dict | None, audit: dict | None) -> str:
    partner = table["partner_population"]
    robots, methods = table["robots"], table["methods"]
    by = {(c["robot"], c["method"]): c for c in table["cells"]}
    seeds = by[robots[0], methods[0]]["train"]["n"]
    lines = [
        "# Cross-play robustness (the protocol of Osa & Harada, ICRA 2024, Table I)",
        "",
        f"**{table['partners']}**: the test column's care-receivers are a separately trained {partner['method']} "
        f"population ({partner['seeds']} seeds, base seed {partner['seed']}, {partner['steps']:,} steps per seed)"
        + (f"; the paper's are {partner['paper_method']}." if partner["method"] != partner["paper_method"] else "."),
        "",
        (f"Return per episode over {seeds} caregiver seeds ({table['episodes_per_pairing']} deterministic episodes "
         "per pairing): mean ± std over all episodes (what the paper reports) [± std over the seeds' means]; "
         "each cell is training column / test column. Training: each caregiver with the receiver it was "
         "trained with. Test: with every partner receiver, on the same start states."),
        "",
        *_actor_note(table.get("td3_actor")),
        "| method | " + " | ".join(robots) + " |",
        "|---|" + "---|" * len(robots),
    ]
    for m in methods:
        row = []
        for r in robots:
            c = by[r, m]
            base = c.get("vs_baseline")
            tr = _cell_text(c, "train", False, bool(base and base["train"]["significant"]))
            te = _cell_text(c, "test", c["train_vs_test"]["significant"], bool(base and base["test"]["significant"]))
            row.append(f"{tr} / {te}")
        lines.append(f"| {m} | " + " | ".join(row) + " |")
    lines += ["", (f"† the test column differs from the training column (paired t-test over seeds); * the column "
              f"differs from the plain co-optimisation baseline's (ppo-ppo for the PPO methods, td3-td3 for the "
              f"TD3 methods; unpaired t-test over seeds); p < {table['alpha']}."), "",
              "## t-tests (p-values; (s): p < 0.05)", "",
              "| robot | method | train vs test | vs baseline, train | vs baseline, test |", "|---|---|---|---|---|"]
    for r in robots:
        for m in methods:
            c = by[r, m]
            base = c.get("vs_baseline")
            b = (f"{_p(base['train'])} ({base['method']})", f"{_p(base['test'])} ({base['method']})") if base else ("", "")
            lines.append(f"| {r} | {m} | {_p(c['train_vs_test'])} | {b[0]} | {b[1]} |")
    if table.get("ordering"):
        lines += ["", "## The paper's ordering (test column)", "",
                  ("One-sided Jonckheere-Terpstra test over the caregivers' seed means that the test column rises "
                   "from plain co-optimisation to the latent receiver to latent + adversarial styles (the "
                   "paper's claim), per caregiver family; exact permutation p-values; all robots: stratified, "
                   "the seeds permuted within each robot. J counts the pairs of seeds (one from an earlier, one "
                   "from a later method) in the order's direction, ties one half."), "",
                  "| family | order | robots | J / max | p |", "|---|---|---|---|---|"]
        for o in table["ordering"]:
            tests = [*o["robots"].items()] + ([("all robots", o["all_robots"])] if "all_robots" in o else [])
            for r, t in tests:
                lines.append(f"| {o['family']} | {' < '.join(o['order'])} | {r} | {t['J']:g} / {t['J_max']} | {_p(t)} |")
    lines += ["", "## Interquartile mean, 95 % stratified-bootstrap intervals (seeds resampled within each robot)",
              "", "| method | train, all robots | test, all robots | " + " | ".join(f"test, {r}" for r in robots) + " |",
              "|---|---|---|" + "---|" * len(robots)]
    ci = lambda x: f"{x['iqm']:.1f} [{x['ci'][0]:.1f}, {x['ci'][1]:.1f}]"
    for m in methods:
        q = table["iqm"][m]
        lines.append(f"| {m} | {ci(q['train']['all_robots'])} | {ci(q['test']['all_robots'])} | "
                     + " | ".join(ci(q["test"][r]) for r in robots) + " |")
    lines += _partner_lines(table.get("partner_pairs"), table["episodes_per_pairing"])
    if diversity:
        lines += ["", "## Diversity of the receiver across styles", ""]
        names = {d["behaviour"] for per in diversity.values() for d in per.values()}
        lines += [(f"Behaviour vector: {', '.join(sorted(names))}. Diversity: mean pairwise distance between the "
                  "corner styles' mean vectors, mean ± std over seeds; within: spread of one style's episodes."), "",
                  "| robot | method | diversity | within |", "|---|---|---|---|"]
        for r, per in diversity.items():
            for m, d in per.items():
                lines.append(f"| {r} | {m} | {d['diversity']:.3f} ± {_num(d['diversity_std'])} | {d['within']:.3f} |")
    if audit:
        lines += ["", "## Worst-case style (z audit)", "",
                  "| robot | method | worst z of the seed-mean surface | its return | seeds' own worst case |",
                  "|---|---|---|---|---|"]
        for r, a in audit.items():
            for m, run in a["runs"].items():
                w, wc = run["worst"], run["worst_case"]
                lines.append(f"| {r} | {m} | ({', '.join(f'{v:+.2f}' for v in w['z'])}) | {w['return']:.1f} | "
                             f"{wc['mean']:.1f} ± {_num(wc['std'], 1)} |")
        comparisons = [(r, c) for r, a in audit.items() for c in a["comparisons"]]
        if comparisons:
            lines += ["", "| robot | adversarial vs uniform | verdict (seeds' own worst cases, unpaired t-test) |",
                      "|---|---|---|"]
            for r, c in comparisons:
                lines.append(f"| {r} | {c['adversarial']} vs {c['uniform']} | {c['verdict']} |")
    if table.get("z_audit") is False:
        lines += ["", "The latent receivers' z audit and diversity were not evaluated (`--z-grid 0`)."]
    lines += ["", "## Runs", "", "| role | robot | method | physics | seeds | env steps per seed (checkpoint evaluated) "
              "| run dir |", "|---|---|---|---|---|---|---|"]
    for run in table["runs"]:
        steps = "not evaluated" if run["env_steps"] is None else f"{run['env_steps']:,}"
        lines.append(f"| {run['role']} | {run['robot']} | {run['method']} | {run['impl']} | {run['seeds']} "
                     f"(base {run['seed']}) | {steps} | {run['dir']} |")
    return "\n".join(lines) + "\n"


def _partner_lines(pairs: dict | None, episodes: int) -> list[str]:
    """The partner population with itself: each partner seed's own pair, and what the table's caregivers
    score with its receiver (a test column is only as high as its partners let it be)."""
    if not pairs:
        return []
    lines = ["", "## The partner population", "",
             (f"Each partner seed's caregiver with its own receiver, the pair it was trained as ({episodes} "
              "deterministic episodes on that seed's start states), and the mean return of the table's "
              "caregivers (every seed of every method) with its receiver."), "",
             "| robot | partner seed | own pair: return | task success | the table's caregivers with its receiver |",
             "|---|---|---|---|---|"]
    for r, p in pairs.items():
        for j, (own, ok, cg) in enumerate(zip(p["own"], p["own_task_success"], p["with_caregivers"])):
            lines.append(f"| {r} | {j} | {own:.1f} | {ok:.2f} | {cg:.1f} |")
        own, cg = mean_std(np.asarray(p["own"])), mean_std(np.asarray(p["with_caregivers"]))
        lines.append(f"| {r} | all | {own['mean']:.1f} ± {_num(own['std'], 1)} | {np.mean(p['own_task_success']):.2f} "
                     f"| {cg['mean']:.1f} ± {_num(cg['std'], 1)} |")
    return lines


def _actor_note(actor) -> list[str]:
    if not actor or actor["actor"] == "online":
        return []
    return [(f"The TD3 methods' caregivers and their own receivers play the slow average of their actors' iterates "
             f"(td3.average_polyak = {actor['average_polyak']}), not their online actors (the paper's); the "
             "partners play their online actors."), ""]


def _num(x, digits=3):
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"
