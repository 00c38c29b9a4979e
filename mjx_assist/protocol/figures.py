"""The protocol's pictures: the cross-play heatmap per robot, the z-audit heatmap per method and robot, and
(--figures) stills and an MP4 of the receiver at the corner styles, one panel per corner."""

from __future__ import annotations

import numpy as np

from mjx_assist.evaluation import Pairing, episode_key
from mjx_assist.protocol.api import Engine, state_renderer, write_video
from mjx_assist.protocol.files import write_with


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path):
    plt = _plt()
    write_with(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)


def crossplay_heatmap(matrix: dict, path):
    """Mean return of every caregiver seed (rows) with every receiver seed (columns); lines separate the
    groups, and each method's own block carries its training pairings on the diagonal."""
    plt = _plt()
    mean = np.asarray(matrix["mean"])
    rows, cols = matrix["rows"], matrix["cols"]
    fig, ax = plt.subplots(figsize=(2 + 0.32 * len(cols), 1.8 + 0.32 * len(rows)))
    im = ax.imshow(mean, cmap="viridis", aspect="auto")
    fig.colorbar(im, ax=ax, label="mean return per episode")
    ax.set_xticks(range(len(cols)), [f"{label} #{j}" for label, j in cols], rotation=90, fontsize=7)
    ax.set_yticks(range(len(rows)), [f"{m} #{i}" for m, i in rows], fontsize=7)
    for labels, line in ((rows, ax.axhline), (cols, ax.axvline)):
        for k in range(1, len(labels)):
            if labels[k][0] != labels[k - 1][0]:
                line(k - 0.5, color="white", lw=1.5)
    ax.set_xlabel("care-receiver (method, seed)")
    ax.set_ylabel("caregiver (method, seed)")
    ax.set_title(f"{matrix['robot']}: population cross-play, {matrix['episodes']} episodes per cell\n"
                 f"({matrix['partners']})", fontsize=9)
    fig.tight_layout()
    _save(fig, path)


def audit_heatmap(audit: dict, robot: str, path):
    """The seed-mean return over the 2-d z grid with the worst z marked."""
    plt = _plt()
    n = audit["points"]
    grid = np.asarray(audit["grid"])
    surface = np.asarray(audit["mean"]).reshape(n, n)  # [z0, z1]: z_grid varies the last dimension fastest
    fig, ax = plt.subplots(figsize=(4.8, 4))
    lo, hi = grid.min(0), grid.max(0)
    half = (hi - lo) / (n - 1) / 2  # cells centred on the grid's points
    im = ax.imshow(surface.T, origin="lower", extent=(lo[0] - half[0], hi[0] + half[0], lo[1] - half[1],
                                                      hi[1] + half[1]), cmap="viridis", aspect="equal")
    fig.colorbar(im, ax=ax, label="mean return (seeds x episodes)")
    wz = audit["worst"]["z"]
    ax.plot(wz[0], wz[1], "rx", ms=12, mew=2)
    ax.set_xlabel("z[0]")
    ax.set_ylabel("z[1]")
    ax.set_title(f"{robot} {audit['method']}: return over z\nworst z ({wz[0]:+.2f}, {wz[1]:+.2f}): "
                 f"{audit['worst']['return']:.1f}", fontsize=9)
    fig.tight_layout()
    _save(fig, path)


def corner_frames(run, seed: int, styles, key, renderer) -> list[list[np.ndarray]]:
    """[K][T] frames of one episode per style (the same start state for all), drawn by renderer(state)."""
    results = Engine(run.env, 1).run([Pairing(run, seed, run, seed, key, z) for z in np.asarray(styles)],
                                     record=True)
    return [[np.asarray(renderer(s)) for s in r["states"]] for r in results]


def panel(frames: list[np.ndarray]) -> np.ndarray:
    """Frames (same size) tiled 2 wide, row by row."""
    frames = list(frames) + [np.zeros_like(frames[0])] * (len(frames) % 2)
    return np.concatenate([np.concatenate(frames[k:k + 2], axis=1) for k in range(0, len(frames), 2)], axis=0)


def corner_figures(run, seed: int, styles, eval_seed: int, robot: str, mp4_path, png_path, renderer=None,
                   stills: int = 5, fps: int = 10):
    """An MP4 of the corner styles side by side (2 x 2 panels for d = 2) and a PNG of `stills` moments of
    each (rows: styles). renderer: a callable state -> RGB array (default StateRenderer at 320 x 240)."""
    own = renderer is None
    renderer = state_renderer(run.env, 320, 240) if own else renderer
    try:
        frames = corner_frames(run, seed, styles, episode_key(eval_seed, seed), renderer)
    finally:
        if own:
            renderer.close()
    steps = len(frames[0])
    write_with(mp4_path, lambda tmp: write_video([panel([f[t] for f in frames]) for t in range(steps)], tmp, fps=fps))
    times = np.linspace(0, steps - 1, stills).round().astype(int)
    plt = _plt()
    fig, axes = plt.subplots(len(styles), stills, figsize=(2.2 * stills, 1.8 * len(styles)), squeeze=False)
    for k, z in enumerate(np.asarray(styles)):
        for c, t in enumerate(times):
            ax = axes[k, c]
            ax.imshow(frames[k][t])
            ax.set_xticks([])
            ax.set_yticks([])
            if k == 0:
                ax.set_title(f"step {t + 1}", fontsize=8)
            if c == 0:
                ax.set_ylabel("z = (" + ", ".join(f"{v:+.1f}" for v in z) + ")", fontsize=8)
    fig.suptitle(f"{robot} {run.cfg.method}, seed {seed}: the receiver at the corner styles", fontsize=9)
    fig.tight_layout()
    _save(fig, png_path)
    return {"mp4": str(mp4_path), "png": str(png_path), "steps": steps, "styles": np.asarray(styles).tolist()}
