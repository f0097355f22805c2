"""Learning curves as PNG: the return of each episode and its moving mean.

Drawn on a bare matplotlib Figure (the Agg canvas: no display, no pyplot state) and written
atomically.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from learner_node.stats import smoothed
from worldmodel_node.atomic import atomic_path

DEFAULT_WINDOW = 10
"""Episodes in the moving mean."""


def moving_mean(values: Sequence[float], window: int) -> np.ndarray:
    """The mean of each value with up to ``window - 1`` values before it."""
    return smoothed(np.asarray(values, dtype=float), window)[0]


def learning_curve(episodes: Sequence[int], returns: Sequence[float], path: str | Path,
                   title: str, window: int = DEFAULT_WINDOW) -> Path:
    """Plot returns per episode with their moving mean into a PNG file; its path."""
    if len(episodes) != len(returns) or not returns:
        raise ValueError(f'need as many episodes as returns, at least one '
                         f'({len(episodes)} episodes, {len(returns)} returns)')
    fig = Figure(figsize=(8, 4.5), dpi=100)
    ax = fig.subplots()
    ax.plot(episodes, returns, '.', color='0.6', label='return of the episode')
    ax.plot(episodes, moving_mean(returns, window), '-', color='C0', linewidth=2,
            label=f'mean of the last {window}')
    return save_episode_plot(fig, ax, 'return', title, path)


def save_episode_plot(fig: Figure, ax: Axes, ylabel: str, title: str,
                      path: str | Path) -> Path:
    """Label a per-episode plot (episodes along x), add its legend, write it as PNG atomically."""
    ax.set_xlabel('episode')
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc='lower right')
    return save_png(fig, path)


def save_png(fig: Figure, path: str | Path) -> Path:
    """Lay a figure out and write it as PNG atomically; its path."""
    fig.tight_layout()
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format='png')
    return path
